#!/usr/bin/env python3
"""IK anchors: mrr's batch IK (`mrr ik --poses`), TRAC-IK and EAIK on the
same seeded poses, in one run, every solution checked by pinocchio's FK on
the URDF that `mrr urdf` writes.

For each assembly: N joint vectors uniform within the URDF's limits
(numpy's default_rng(SEED)), their `tcp` poses by pinocchio, then
- mrr: one `mrr --format json ik --assembly A --poses FILE --no-collision`
  process for all N: the child's CPU time over N (start-up, catalog and
  JSON output included; the wall time too, which a busy machine inflates);
- TRAC-IK (pytracik, Speed, epsilon 1e-6, a 20 ms budget, seeded at the
  middle of the limits): one solve per pose, its CPU time (process_time: TRAC-IK runs two solvers in two threads, both counted);
- EAIK (from its URDF parser; its end effector is the last joint's frame
  with the base's orientation, so each target is moved onto that frame):
  one `IK` per pose (CPU time), its solutions kept when within the URDF's limits
  (modulo whole turns) and not least-squares.
CPU times, not wall times: on a shared machine they do not count the
time another process had the core. The table's median for mrr is its
mean (one process for all poses).
A solution counts when pinocchio puts `tcp` within TOL (m and rad) of the
target; a pose is a success when it has one; "generating" is the share of
poses whose own joint vector (modulo whole turns, 1e-6 rad) is among
the counted solutions.

EAIK has no decomposition for the two arms whose last two axes meet
but not their last three (its families are closed forms); its row says so.
(ik-geo's PyPI package, 1.0.3, returned no solution on these arms even
where its forward kinematics agreed with pinocchio, so it is not run.)

Usage: scripts/ik-anchors.py [--mrr target/release/mrr] [--poses 1000]
       [--seed 31] [--tol 1e-5] [ASSEMBLY ...]
Needs: pin, pytracik, eaik (pip); prints one table, Markdown.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

DEFAULT = ["puma6", "thesis-wrist:AA-RA-RA-RA-RR-AA", "thesis-wrist:AA-RA-RR-RR-AA-RR"]


def wrapped_close(a, b, tol=1e-6):
    d = np.mod(np.asarray(a) - np.asarray(b), 2 * np.pi)
    return bool(np.all(np.minimum(d, 2 * np.pi - d) < tol))


class Checker:
    def __init__(self, urdf):
        self.model = pin.buildModelFromUrdf(urdf)
        self.data = self.model.createData()
        self.tcp = self.model.getFrameId("tcp")
        self.lo = self.model.lowerPositionLimit
        self.hi = self.model.upperPositionLimit

    def fk(self, q):
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[self.tcp].homogeneous.copy()

    def ok(self, q, target, tol):
        q = np.asarray(q, dtype=float)
        if np.any(q < self.lo - 1e-9) or np.any(q > self.hi + 1e-9):
            return False
        t = self.fk(q)
        pe = np.linalg.norm(t[:3, 3] - target[:3, 3])
        oe = np.linalg.norm(pin.log3(target[:3, :3] @ t[:3, :3].T))
        return pe < tol and oe < tol


def root_link(urdf):
    tree = ET.parse(urdf).getroot()
    links = {l.get("name") for l in tree.findall("link")}
    children = {j.find("child").get("link") for j in tree.findall("joint")}
    (root,) = links - children
    return root


def into_limits(q, lo, hi):
    out = []
    for x, l, h in zip(q, lo, hi):
        cands = [x + k * 2 * np.pi for k in (-2, -1, 0, 1, 2)]
        ins = [c for c in cands if l - 1e-9 <= c <= h + 1e-9]
        if not ins:
            return None
        out.append(min(ins, key=lambda c: abs(c - x)))
    return np.array(out)


def summary(name, times, sols_per_pose, found, n, extra=""):
    t = np.array(times) * 1e6
    succ = sum(1 for s in sols_per_pose if s > 0)
    mean_sols = float(np.mean(sols_per_pose))
    return (f"| {name} | {np.median(t):.1f} | {np.mean(t):.1f} | {100.0 * succ / n:.1f} % "
            f"| {100.0 * found / n:.1f} % | {mean_sols:.2f} |{extra}")


def run_assembly(args, aid, work):
    urdf = os.path.join(work, aid.replace(":", "_") + ".urdf")
    subprocess.run([args.mrr, "urdf", "--assembly", aid, "-o", urdf], check=True)
    chk = Checker(urdf)
    rng = np.random.default_rng(args.seed)
    n = args.poses
    qs = chk.lo + (chk.hi - chk.lo) * rng.random((n, chk.model.nq))
    targets = [chk.fk(q) for q in qs]
    rows = []

    # mrr: one process for every pose.
    poses = os.path.join(work, "poses.csv")
    with open(poses, "w") as f:
        for t in targets:
            f.write(",".join(repr(float(x)) for x in t.reshape(-1)) + "\n")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(
        [args.mrr, "--format", "json", "ik", "--assembly", aid, "--poses", poses, "--no-collision"],
        capture_output=True, text=True,
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if out.returncode not in (0, 5):
        sys.exit(f"mrr failed ({out.returncode}): {out.stderr}")
    docs = [json.loads(line) for line in out.stdout.splitlines()]
    assert len(docs) == n, (len(docs), n)
    counts, found, methods = [], 0, {}
    for q, t, d in zip(qs, targets, docs):
        good = [s["q"] for s in d["solutions"] if chk.ok(s["q"], t, args.tol)]
        bad = len(d["solutions"]) - len(good)
        if bad:
            sys.exit(f"{aid}: pinocchio refutes {bad} of mrr's solutions")
        counts.append(len(good))
        found += any(wrapped_close(g, q) for g in good)
        methods[d["method"]] = methods.get(d["method"], 0) + 1
    fam = docs[0]["family"]
    rows.append(summary(f"mrr batch ({fam}; {', '.join(f'{k} {v}' for k, v in methods.items())})",
                        [cpu / n] * n, counts, found, n,
                        f" wall {wall / n * 1e6:.1f} us/pose, one process"))

    # TRAC-IK.
    from trac_ik import TracIK

    tr = TracIK(root_link(urdf), "tcp", urdf, timeout=0.02, epsilon=1e-6, solver_type="Speed")
    seed = 0.5 * (chk.lo + chk.hi)
    times, counts, found = [], [], 0
    for q, t in zip(qs, targets):
        t0 = time.process_time()
        sol = tr.ik(t[:3, 3], t[:3, :3], seed)
        times.append(time.process_time() - t0)
        good = [sol] if sol is not None and chk.ok(sol, t, args.tol) else []
        counts.append(len(good))
        found += any(wrapped_close(g, q) for g in good)
    rows.append(summary("TRAC-IK (Speed, 20 ms, epsilon 1e-6)", times, counts, found, n))

    # EAIK.
    from eaik.IK_URDF import UrdfRobot

    bot = UrdfRobot(urdf)
    if not bot.hasKnownDecomposition():
        rows.append("| EAIK | - | - | - | - | - | no decomposition known for this arm")
        return rows
    # The tcp in EAIK's end-effector frame, which is fixed in the last link.
    x = np.linalg.inv(bot.fwdKin(np.zeros(chk.model.nq))) @ chk.fk(np.zeros(chk.model.nq))
    xinv = np.linalg.inv(x)
    times, counts, found = [], [], 0
    for q, t in zip(qs, targets):
        goal = t @ xinv
        t0 = time.process_time()
        sol = bot.IK(goal)
        times.append(time.process_time() - t0)
        good = []
        for qi, ls in zip(sol.Q, sol.is_LS):
            if ls:
                continue
            qi = into_limits(qi, chk.lo, chk.hi)
            if qi is not None and chk.ok(qi, t, args.tol) and not any(
                wrapped_close(qi, g) for g in good
            ):
                good.append(qi)
        counts.append(len(good))
        found += any(wrapped_close(g, q) for g in good)
    fam = bot.getKinematicFamily() if hasattr(bot, "getKinematicFamily") else "?"
    rows.append(summary(f"EAIK ({fam})", times, counts, found, n))
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--mrr", default="target/release/mrr")
    p.add_argument("--poses", type=int, default=1000)
    p.add_argument("--seed", type=int, default=31)
    p.add_argument("--tol", type=float, default=1e-5)
    p.add_argument("assemblies", nargs="*", default=DEFAULT)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as work:
        for aid in args.assemblies:
            print(f"\n**{aid}**, {args.poses} poses, seed {args.seed}, tolerance {args.tol}\n")
            print("| solver | median us/pose | mean us/pose | success | generating q found | mean solutions |")
            print("|---|---|---|---|---|---|")
            for row in run_assembly(args, aid, work):
                print(row)
            sys.stdout.flush()


if __name__ == "__main__":
    main()
