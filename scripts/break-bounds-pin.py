#!/usr/bin/env python3
"""Try to break `mrr bounds`'s proven joint bounds with pinocchio.

An independent check of a bounds file: pinocchio builds the robot from the
URDF `mrr urdf` writes, and a seeded search (random starts, each followed
by a pattern search) climbs toward every joint's extreme of every bounded
quantity over the region the file says its bounds hold over. No number
of mrr's enters a value: the bounds file gives only the bounds, the joint
names and the region, and pinocchio's `crba`, `computeGeneralizedGravity`,
`nonLinearEffects` and `rnea` give every value.

The region (`mrr_control::Config::region`, `Tube::region`):

- angles: each joint's `range` (the catalog range; the position tube does
  not widen it), which must equal the URDF's limits;
- velocities: `|qd_j| <= motion.velocity + tube.velocity`, joint j's own;
- accelerations: `|qdd_j| <= a_j = motion.acceleration + tube.acceleration`;
- payload: a point mass of 0 to `payload_max_kg` at the tool centre point,
  the URDF's `tcp` frame, without inertia of its own (`Payload::point`,
  added to the last body as `Rigid::new` does it): here a `pin.Inertia` of
  that mass at the `tcp` frame's place in the last joint's frame, added to
  the last joint's body;
- gravity `(0, 0, -9.80665)` m/s^2 in the URDF's root frame
  (`mrr_dynamics::G0`; pinocchio's default is 9.81), and no rotor inertia
  (armature 0): the bounds are on the link side (eq. 4.8).

The quantities, per joint i (`JointBounds`, `joint_bounds`,
`crates/control/src/sound/`, and `value` in
`crates/control/tests/break_bounds.rs`), with M from `crba`, g from
`computeGeneralizedGravity` and c = `nonLinearEffects` - g, the Coriolis and
centrifugal torque `C(q, qd) qd` without gravity:

- `inertia_max`: `M_ii(q)`, must stay <= `inertia[1]`;
- `inertia_min`: `M_ii(q)`, must stay >= `inertia[0]`;
- `gravity`: `|g_i(q)|`, must stay <= `gravity`;
- `coupling`: `|sum_{j != i} M_ij qdd_j + c_i(q, qd)|`, must stay <=
  `coupling`. It is linear in qdd, so over the acceleration box its
  maximum is at the vertex `qdd_j = s sign(M_ij) a_j` (j != i, `qdd_i = 0`,
  `s = sign(c_i)`), where it is `sum_{j != i} |M_ij| a_j + |c_i|`. The
  search climbs that over (q, qd, payload); the reported value is
  recomputed at the vertex as `rnea(q, qd, qdd) - g` (with `qdd_i = 0`), and
  must agree with the crba form;
- `disturbance`: eq. 4.11's torque with the law's inertia model `J_max =
  inertia[1]`: `|sum_{j != i} M_ij qdd_j + c_i + (M_ii - J_max) qdd_i|`,
  must stay <= `disturbance`; at its vertex (`qdd_i = s sign(M_ii -
  J_max) a_i` as well) it is the coupling's plus `|M_ii - J_max| a_i`,
  recomputed as `rnea - g - J_max qdd_i`.

A value passes its bound when it exceeds it by more than 1e-9 of (1 + the
bound) (the smallest inertia: falls below it by that much).

Tightness: the worst value found over the bound, 1 where the search
reaches it (the bound over the smallest value found for `inertia_min`);
none where the bound is round-off (gravity about a vertical axis, bound
<= 1e-9). A joint's `tightness` is the lowest of its four searched bounds'
(the two inertias, gravity, coupling: the fields of mrr's own `Tightness`,
reported beside each as `mrr_tightness`), `tightest` the highest; the
disturbance, a sum of two extremes that need not meet, has its own.

The search: `--starts` seeded random starts per joint and quantity
(numpy `default_rng(--seed)`; angles uniform in the range, velocities at a
random vertex of their box or uniform in it, the payload at an end or
uniform), each climbed by a pattern search over the angles, the
velocities (for the coupling and the disturbance; the other quantities do
not depend on them) and the payload, inside the box: a step up and down
on each coordinate, repeated while it climbs, the steps halved when
nothing does. Every state evaluated counts for every joint and every
quantity computed there; the best state of each is climbed once more with
small steps at the end.

The bounds that are catalog arithmetic are checked against the catalog's
YAML (`--catalog`, default `modules-catalog/`), with each joint's
`friction_spread` s: `friction` = harmonic drive (Coulomb + Stribeck) x
(1 + s) and viscous x (1 + s), `motor_friction` the motor's likewise (each
at least that: below it is a break), `stiffness` = [k1, k3], `ratio`,
`motor_inertia` = rotor + wave generator, `torque_limit` = motor peak (each
equal), and `disturbance` = coupling + (J_max - J_min) a_i (equal).

Usage:
  mrr bounds --assembly puma6 --tube default --friction-spread 0.1 --format json > b.json
  mrr urdf --assembly puma6 -o puma6.urdf
  scripts/break-bounds-pin.py b.json puma6.urdf [--starts 16] [--seed 7]

Prints one JSON object; exits 1 when a value passes its bound or a
catalog figure differs, 0 otherwise (2 on unusable input).
"""

import argparse
import json
import pathlib
import sys
import time

import numpy as np
import pinocchio as pin
import yaml

HERE = pathlib.Path(__file__).resolve().parent

# Standard gravity, as `mrr_dynamics::G0`.
G0 = 9.80665
# A value passes its bound beyond this relative margin (plus as much absolute).
TOL = 1e-9
# A bound this small is round-off (a zero term): it has no tightness.
ROUND_OFF = 1e-9

QUANTITIES = ["inertia_max", "inertia_min", "gravity", "coupling", "disturbance"]
# The bounds mrr's own search proves (`joint_bounds`); the disturbance is
# their sum.
SEARCHED = ["inertia_max", "inertia_min", "gravity", "coupling"]
# The quantities that depend on the velocities.
MOVING = {"coupling", "disturbance"}


def fail(why):
    print(json.dumps({"ok": False, "error": why}))
    sys.exit(2)


class Robot:
    """The URDF in pinocchio, its joints in the bounds file's order, with a
    point payload at the `tcp` frame that can be changed in place."""

    def __init__(self, urdf, names, tool="tcp"):
        model = pin.buildModelFromUrdf(str(urdf))
        n = len(names)
        if model.nq != n or model.nv != n:
            fail(f"{urdf}: {model.nq} positions for the file's {n} joints")
        ids = []
        for name in names:
            if not model.existJointName(name):
                fail(f"{urdf}: no joint `{name}`")
            ids.append(model.getJointId(name))
        for k, jid in enumerate(ids):
            j = model.joints[jid]
            if j.nq != 1 or not j.shortname().startswith(("JointModelR", "JointModelRevolute")):
                fail(f"{urdf}: joint `{names[k]}` is a {j.shortname()}, not revolute")
            if j.idx_q != k or j.idx_v != k:
                fail(f"{urdf}: joint `{names[k]}` is not joint {k} of the chain")
        if not model.existFrame(tool):
            fail(f"{urdf}: no `{tool}` frame")
        frame = model.frames[model.getFrameId(tool)]
        self.last = ids[-1]
        if frame.parentJoint != self.last:
            fail(f"{urdf}: `{tool}` does not move with the last joint")
        model.gravity = pin.Motion(np.array([0.0, 0.0, -G0]), np.zeros(3))
        model.armature = np.zeros(n)
        self.model, self.data, self.n = model, model.createData(), n
        self.lever = np.array(frame.placement.translation)
        self.body = model.inertias[self.last].copy()
        self.mass = None
        self.limits = np.array([model.lowerPositionLimit, model.upperPositionLimit]).T
        self.lower = np.tril_indices(n, -1)

    def payload(self, mass):
        if mass != self.mass:
            load = pin.Inertia(float(mass), self.lever, np.zeros((3, 3)))
            self.model.inertias[self.last] = self.body + load
            self.mass = mass

    def mass_matrix(self, q):
        m = np.array(pin.crba(self.model, self.data, q))
        # Symmetric from the upper triangle, whatever the lower holds.
        m[self.lower] = m.T[self.lower]
        return m

    def gravity(self, q):
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))

    def coriolis(self, q, qd, g):
        return np.array(pin.nonLinearEffects(self.model, self.data, q, qd)) - g

    def rnea(self, q, qd, qdd):
        return np.array(pin.rnea(self.model, self.data, q, qd, qdd))


class Search:
    """Every quantity of every joint at a state `x = [q, qd, payload]`, and
    the best of each seen so far."""

    def __init__(self, robot, accel, j_max):
        self.robot, self.n = robot, robot.n
        self.accel, self.j_max = accel, j_max
        self.best = {k: np.full(self.n, -np.inf) for k in QUANTITIES}
        self.where = {k: [None] * self.n for k in QUANTITIES}
        self.evaluations = 0

    def values(self, x, moving):
        n, r = self.n, self.robot
        q = x[:n]
        r.payload(x[2 * n])
        m = r.mass_matrix(q)
        diag = np.diag(m).copy()
        g = r.gravity(q)
        out = {"inertia_max": diag, "inertia_min": -diag, "gravity": np.abs(g)}
        if moving:
            c = r.coriolis(q, x[n : 2 * n], g)
            off = np.abs(m) @ self.accel - np.abs(diag) * self.accel
            out["coupling"] = off + np.abs(c)
            out["disturbance"] = out["coupling"] + np.abs(diag - self.j_max) * self.accel
        self.evaluations += 1
        for k, v in out.items():
            better = v > self.best[k]
            if better.any():
                self.best[k] = np.where(better, v, self.best[k])
                for i in np.flatnonzero(better):
                    self.where[k][i] = x.copy()
        return out

    def objective(self, i, quantity):
        moving = quantity in MOVING
        return lambda x: self.values(x, moving)[quantity][i]


def climb(f, x, lo, hi, dims, step):
    """Pattern search from `x` inside `[lo, hi]` over the coordinates
    `dims`: on each, a step up or down, repeated while it climbs; the steps
    halve when a sweep finds nothing, until they are 1e-7 of the box. A
    climb is a gain of more than 1e-12 of (1 + the value): a term that is
    zero (gravity about a vertical axis) is round-off, and a walk through
    its noise would never end."""
    best = f(x)
    step = step.copy()
    floor = 1e-7 * (hi - lo)
    dims = [k for k in dims if hi[k] > lo[k]]
    while dims and any(step[k] > floor[k] for k in dims):
        moved = False
        for k in dims:
            for d in (1.0, -1.0):
                gained = False
                while True:
                    old = x[k]
                    x[k] = min(max(old + d * step[k], lo[k]), hi[k])
                    if x[k] == old:
                        break
                    v = f(x)
                    if v > best + 1e-12 * (1.0 + abs(best)):
                        best, gained = v, True
                    else:
                        x[k] = old
                        break
                if gained:
                    moved = True
                    break
        if not moved:
            step *= 0.5
    return best


def start(rng, lo, hi, n):
    """A random state: angles uniform, velocities at a vertex of their box
    or uniform in it, the payload at an end or uniform."""
    x = rng.uniform(lo, hi)
    if rng.random() < 0.5:
        x[n : 2 * n] = np.where(rng.random(n) < 0.5, lo[n : 2 * n], hi[n : 2 * n])
    u = rng.random()
    x[2 * n] = lo[2 * n] if u < 0.25 else hi[2 * n] if u < 0.5 else x[2 * n]
    return x


def vertex(m, c, accel, i, j_max=None):
    """The acceleration vertex where the coupling (with `j_max`: the
    disturbance) of joint i is largest: `qdd_j = s sign(M_ij) a_j`, `s =
    sign(c_i)`; `qdd_i` is 0 for the coupling and `s sign(M_ii - J_max)
    a_i` for the disturbance."""
    s = 1.0 if c[i] >= 0.0 else -1.0
    qdd = s * np.where(m[i] >= 0.0, 1.0, -1.0) * accel
    if j_max is None:
        qdd[i] = 0.0
    else:
        qdd[i] = s * (1.0 if m[i, i] - j_max >= 0.0 else -1.0) * accel[i]
    return qdd


def report(robot, accel, j_max, i, quantity, x):
    """The quantity at the best state `x`, recomputed on its own: the
    coupling and the disturbance by `rnea` at their acceleration vertex,
    checked against the crba form. (value, state, identity error)."""
    n = robot.n
    q, qd, mass = x[:n].copy(), x[n : 2 * n].copy(), float(x[2 * n])
    robot.payload(mass)
    m = robot.mass_matrix(q)
    g = robot.gravity(q)
    state = {"q": q.tolist(), "payload_kg": mass}
    if quantity in ("inertia_max", "inertia_min"):
        return float(m[i, i]), state, 0.0
    if quantity == "gravity":
        return float(abs(g[i])), state, 0.0
    c = robot.coriolis(q, qd, g)
    jm = j_max[i] if quantity == "disturbance" else None
    qdd = vertex(m, c, accel, i, jm)
    tau = robot.rnea(q, qd, qdd) - g
    value = tau[i] - (jm * qdd[i] if jm is not None else 0.0)
    closed = sum(abs(m[i, j]) * accel[j] for j in range(n) if j != i) + abs(c[i])
    if jm is not None:
        closed += abs(m[i, i] - jm) * accel[i]
    state.update(qd=qd.tolist(), qdd=qdd.tolist())
    return float(abs(value)), state, abs(abs(value) - closed) / (1.0 + closed)


def catalog_modules(root):
    """Every joint module of the catalog's YAML files, by name."""
    modules = {}
    for path in sorted(pathlib.Path(root).glob("*.yaml")):
        doc = yaml.safe_load(path.read_text()) or {}
        modules.update(doc.get("joints") or {})
    return modules


def check_catalog(joints, modules):
    """The catalog-arithmetic bounds of every joint against the YAML:
    (number of figures checked, problems)."""
    problems, checked = [], 0

    def same(joint, field, got, want, at_least=False):
        nonlocal checked
        checked += 1
        margin = TOL * (1.0 + abs(want))
        if got < want - margin or (not at_least and got > want + margin):
            rel = "at least " if at_least else ""
            problems.append(f"{joint}: {field} is {got}, the catalog gives {rel}{want}")

    for b in joints:
        name, mod = b["joint"], modules.get(b["module"])
        if mod is None:
            problems.append(f"{name}: module `{b['module']}` is not in the catalog's YAML")
            continue
        motor, drive = mod["motor"], mod["harmonic_drive"]
        spread = 1.0 + b.get("friction_spread", 0.0)
        for field, side in (("friction", drive), ("motor_friction", motor)):
            breakaway = side["coulomb_friction_nm"] + side.get("stribeck_friction_nm", 0.0)
            same(name, f"{field}.coulomb", b[field]["coulomb"], breakaway * spread, True)
            same(name, f"{field}.viscous", b[field]["viscous"], side["viscous_friction_nms"] * spread, True)
        same(name, "stiffness[0]", b["stiffness"][0], drive["stiffness_k1_nm_per_rad"])
        same(name, "stiffness[1]", b["stiffness"][1], drive["stiffness_k3_nm_per_rad3"])
        same(name, "ratio", b["ratio"], drive["ratio"])
        same(name, "motor_inertia", b["motor_inertia"], motor["rotor_inertia_kgm2"] + drive["inertia_kgm2"])
        same(name, "torque_limit", b["torque_limit"], motor["peak_torque_nm"])
        a = b["motion"]["acceleration"] + b.get("tube", {}).get("acceleration", 0.0)
        j_lo, j_hi = b["inertia"]
        same(name, "disturbance", b["disturbance"], b["coupling"] + (j_hi - j_lo) * a)
    return checked, problems


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("bounds", help="`mrr bounds --format json` output")
    p.add_argument("urdf", help="`mrr urdf` of the same assembly")
    p.add_argument("--starts", type=int, default=16, help="random starts per joint and quantity")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--catalog", default=str(HERE.parent / "modules-catalog"))
    a = p.parse_args()
    t0 = time.perf_counter()
    doc = json.loads(pathlib.Path(a.bounds).read_text())
    joints = doc["joints"]
    n = len(joints)
    robot = Robot(a.urdf, [b["joint"] for b in joints])

    # The region.
    ranges = np.array([b.get("range") or robot.limits[k] for k, b in enumerate(joints)], dtype=float)
    if np.abs(ranges - robot.limits).max() > 1e-9:
        fail(f"the file's joint ranges {ranges.tolist()} are not the URDF's {robot.limits.tolist()}")
    velocity = np.array([b["motion"]["velocity"] + b.get("tube", {}).get("velocity", 0.0) for b in joints])
    accel = np.array([b["motion"]["acceleration"] + b.get("tube", {}).get("acceleration", 0.0) for b in joints])
    payload = float(doc["payload_max_kg"])
    j_max = np.array([b["inertia"][1] for b in joints])
    lo = np.concatenate([ranges[:, 0], -velocity, [0.0]])
    hi = np.concatenate([ranges[:, 1], velocity, [payload]])
    fixed = list(range(n)) + [2 * n]
    every = list(range(2 * n + 1))

    search = Search(robot, accel, j_max)
    rng = np.random.default_rng(a.seed)
    for i in range(n):
        for quantity in QUANTITIES:
            f = search.objective(i, quantity)
            dims = every if quantity in MOVING else fixed
            for _ in range(a.starts):
                climb(f, start(rng, lo, hi, n), lo, hi, dims, 0.25 * (hi - lo))
    # Each best state, wherever it was found, climbed once more.
    for i in range(n):
        for quantity in QUANTITIES:
            x = search.where[quantity][i].copy()
            dims = every if quantity in MOVING else fixed
            climb(search.objective(i, quantity), x, lo, hi, dims, 0.02 * (hi - lo))

    out_joints, broken, identity = [], [], 0.0
    for i, b in enumerate(joints):
        bounds = {
            "inertia_max": b["inertia"][1],
            "inertia_min": b["inertia"][0],
            "gravity": b["gravity"],
            "coupling": b["coupling"],
            "disturbance": b["disturbance"],
        }
        theirs = b.get("tightness") or {}
        entry = {}
        for quantity in QUANTITIES:
            value, state, err = report(robot, accel, j_max, i, quantity, search.where[quantity][i])
            identity = max(identity, err)
            bound = bounds[quantity]
            margin = TOL * (1.0 + abs(bound))
            if quantity == "inertia_min":
                passes = value < bound - margin
                ratio = bound / value if bound > ROUND_OFF and value > 0.0 else None
            else:
                passes = value > bound + margin
                ratio = value / bound if bound > ROUND_OFF else None
            entry[quantity] = {
                "value": value,
                "bound": bound,
                "ratio": ratio,
                "mrr_tightness": theirs.get(quantity),
                "state": state,
            }
            if passes:
                broken.append({"joint": b["joint"], "quantity": quantity, "value": value, "bound": bound, **state})
        ratios = [e["ratio"] for q, e in entry.items() if q in SEARCHED and e["ratio"] is not None]
        out_joints.append(
            {
                "joint": b["joint"],
                "module": b["module"],
                "tightness": min(ratios) if ratios else None,
                "tightest": max(ratios) if ratios else None,
                "quantities": entry,
            }
        )
    # The crba form and the rnea form of the coupling must agree: else the
    # values above are not what they claim to be.
    if identity > 1e-9:
        broken.append({"quantity": "rnea identity", "error": identity})
    checked, problems = check_catalog(joints, catalog_modules(a.catalog))
    result = {
        "ok": not broken and not problems,
        "assembly": doc.get("assembly"),
        "payload_max_kg": payload,
        "region": {"velocity": velocity.tolist(), "acceleration": accel.tolist(), "range": ranges.tolist()},
        "seed": a.seed,
        "starts": a.starts,
        "evaluations": search.evaluations,
        "seconds": round(time.perf_counter() - t0, 3),
        "rnea_identity_error": identity,
        "joints": out_joints,
        "broken": broken,
        "catalog": {"checked": checked, "problems": problems},
    }
    print(json.dumps(result))
    sys.exit(0 if result["ok"] else 1)


if __name__ == "__main__":
    main()
