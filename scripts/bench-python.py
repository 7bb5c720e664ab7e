#!/usr/bin/env python3
"""Python bindings' call overhead and batch throughput, measured back to
back with pinocchio's Python binding on the same URDF and joint values.

Usage: scripts/bench-python.py [ASSEMBLY]   (default puma6)

Needs the `mrr` wheel installed (pip install ./crates/python) and
pinocchio (pip install pin). Prints a Markdown table: the time of one
tool-pose call from Python (joint values in, 4 x 4 numpy array out), and
of fk_many over 1e6 configurations on one core (the call runs on the
calling thread only).
"""

import platform
import sys
import timeit

import numpy as np

import mrr

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None


def best(stmt, number, repeat=7):
    """Best time per call, ns, over `repeat` runs of `number` calls."""
    return min(timeit.repeat(stmt, number=number, repeat=repeat)) / number * 1e9


def main():
    aid = sys.argv[1] if len(sys.argv) > 1 else "puma6"
    cat = mrr.Catalog.embedded()
    m = mrr.Model(cat, aid)
    lo, hi = m.limits[:, 0], m.limits[:, 1]
    rng = np.random.default_rng(0)
    q = lo + (hi - lo) * rng.random(m.dof)
    rows = []
    rows.append(("mrr `Model.fk(q)` -> 4x4 ndarray", best(lambda: m.fk(q), 200_000)))
    ql = q.tolist()
    rows.append(("mrr `Model.fk(list)` -> 4x4 ndarray", best(lambda: m.fk(ql), 200_000)))
    if pin is not None:
        model = pin.buildModelFromXML(m.urdf())
        data = model.createData()
        tcp = model.getFrameId("tcp")

        def pin_pose():
            pin.framesForwardKinematics(model, data, q)
            return data.oMf[tcp].homogeneous

        assert np.abs(pin_pose() - m.fk(q)).max() < 1e-12
        rows.append(("pinocchio `framesForwardKinematics` + `oMf[tcp].homogeneous`",
                     best(pin_pose, 200_000)))
        rows.append(("pinocchio `forwardKinematics(model, data, q)` (no result)",
                     best(lambda: pin.forwardKinematics(model, data, q), 200_000)))
    n_batch = 1_000_000
    Q = lo + (hi - lo) * rng.random((n_batch, m.dof))
    t = min(timeit.repeat(lambda: m.fk_many(Q), number=1, repeat=5))
    print(f"# {aid} ({m.dof} joints), Python {platform.python_version()}, "
          f"numpy {np.__version__}, pinocchio {pin.__version__ if pin else 'absent'}")
    print()
    print("| call | time per call |")
    print("|---|---|")
    for name, ns in rows:
        print(f"| {name} | {ns:.0f} ns |")
    print(f"| mrr `Model.fk_many(Q)`, Q {n_batch} x {m.dof}, one thread | "
          f"{t:.3f} s ({t / n_batch * 1e9:.0f} ns per pose) |")


if __name__ == "__main__":
    main()
