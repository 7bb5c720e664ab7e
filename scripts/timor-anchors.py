#!/usr/bin/env python3
"""Timor and mrr side by side on the same database, space and work.

For every assembly of Timor's Science2019 space: enumerate it, build its
robot, and compute the tool pose at N Halton samples within the joint
limits (mrr's `sample_within`: radical inverses in the first primes,
sample k uses index k + 1, unlimited sides clamped to +-pi). Timor does it
with its iterator, `to_pin_robot` and `fk`; mrr with
`mrr enumerate --fk-poses N`. Both report assemblies per second and the
sum of every tool position's coordinates, which must agree where both
built the same robots.

Timor takes 0.1-0.3 s per robot, so it walks the first --timor-limit
assemblies of the space (default 200) and its rate is taken from them;
mrr walks the whole space. When Timor walks the whole space too, the two
checksums are compared (`checksums_agree`). mrr models no prismatic joint:
it skips those assemblies (`built` counts the rest), and Timor's checksum
counts the same all-revolute ones.

Usage:
  scripts/timor-anchors.py --db IMPROV --min-dof 6 --max-dof 6 --max-links-between 1
  MRR=target/release/mrr MRR_TIMOR_PYTHON=python3 scripts/timor-anchors.py ...
"""
import argparse
import json
import math
import os
import pathlib
import platform
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

PRIMES = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89]


def radical_inverse(i, b):
    f, r = 1.0, 0.0
    inv = 1.0 / b
    while i > 0:
        f *= inv
        r += f * (i % b)
        i //= b
    return r


def sample_within(k, limits):
    q = []
    for d, (lo, hi) in enumerate(limits):
        lo, hi = max(lo, -math.pi), min(hi, math.pi)
        q.append(lo + (hi - lo) * radical_inverse(k + 1, PRIMES[d]))
    return q


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--db", default="IMPROV", help="a Timor database name or a modules.json")
    ap.add_argument("--min-dof", type=int, default=6)
    ap.add_argument("--max-dof", type=int, default=6)
    ap.add_argument("--max-links-between", type=int, default=1)
    ap.add_argument("--max-links-after", type=int, default=0)
    ap.add_argument("--poses", type=int, default=10)
    ap.add_argument("--timor-limit", type=int, default=200)
    ap.add_argument("--mrr", default=os.environ.get("MRR", str(HERE.parent / "target/debug/mrr")))
    a = ap.parse_args()

    from timor_reference import stub_schema_download
    stub_schema_download()
    import logging
    logging.disable(logging.CRITICAL)
    import numpy as np
    import timor
    from timor.Module import ModulesDB
    from timor.configuration_search.LiuIterator import Science2019
    from timor.utilities.file_locations import get_module_db_files

    db_file = pathlib.Path(a.db) if a.db.endswith(".json") else pathlib.Path(get_module_db_files(a.db))
    db = ModulesDB.from_json_file(db_file, validate=False)

    # Timor: enumerate + build + FK, over the first --timor-limit assemblies.
    t0 = time.perf_counter()
    it = Science2019(db, min_dof=a.min_dof, max_dof=a.max_dof,
                     max_links_between_joints=a.max_links_between,
                     max_links_after_last_joint=a.max_links_after)
    total = len(it)
    done, built, checksum = 0, 0, 0.0
    for assembly in it:
        done += 1
        robot = assembly.to_pin_robot()
        if all(robot.model.joints[i].shortname() == "JointModelRZ" for i in range(1, robot.model.njoints)):
            built += 1
            limits = list(zip(robot.joint_limits[0], robot.joint_limits[1]))
            for k in range(a.poses):
                p = robot.fk(np.asarray(sample_within(k, limits))).translation
                checksum += float(p[0] + p[1] + p[2])
        else:
            for k in range(a.poses):
                robot.fk(np.zeros(robot.dof))
        if done >= a.timor_limit:
            break
    t_timor = time.perf_counter() - t0

    # mrr: the same work over the same prefix (for the checksum) and over
    # the whole space (for the rate), each one process run.
    def run_mrr(extra):
        cmd = [a.mrr, "--catalog", str(db_file), "--format", "json", "enumerate",
               "--min-dof", str(a.min_dof), "--max-dof", str(a.max_dof),
               "--max-links-between", str(a.max_links_between),
               "--max-links-after", str(a.max_links_after),
               "--fk-poses", str(a.poses)] + extra
        t = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        return json.loads(out), time.perf_counter() - t

    whole, t_mrr = run_mrr([])
    doc = {
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
        "timor_python": timor.__file__,
        "database": db_file.parent.name,
        "settings": {"min_dof": a.min_dof, "max_dof": a.max_dof,
                     "max_links_between": a.max_links_between, "max_links_after": a.max_links_after},
        "space": total,
        "poses_per_assembly": a.poses,
        "timor": {"assemblies": done, "built": built, "seconds": t_timor,
                  "assemblies_per_s": done / t_timor, "checksum": checksum},
        "mrr": {"assemblies": whole["fk"]["assemblies"], "built": whole["fk"]["built"], "seconds": t_mrr,
                "assemblies_per_s": whole["fk"]["assemblies"] / t_mrr,
                "checksum_whole_space": whole["fk"]["checksum"]},
    }
    doc["speedup"] = doc["mrr"]["assemblies_per_s"] / doc["timor"]["assemblies_per_s"]
    if done == total:
        doc["checksums_agree"] = abs(checksum - whole["fk"]["checksum"]) <= 1e-9 * max(1.0, doc["timor"]["built"] * a.poses)
    json.dump(doc, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
