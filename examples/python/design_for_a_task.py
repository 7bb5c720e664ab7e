"""From a layout to one robot for the back-seat task, in Python: load the
catalog, enumerate the port assemblies, screen them with the task's
payload, pick the accepted one with the best manipulability, check its
gravity torques at an IK solution of a task point, and plot its workspace
when matplotlib is installed.

    python examples/python/design_for_a_task.py [OUT.png]
"""

import sys

import numpy as np

import mrr

cat = mrr.Catalog.embedded()
ids = cat.enumerate("thesis")
print(f"{len(ids)} port assemblies, e.g. {ids[0]}")

s = mrr.screen(cat, "thesis", samples=512, payload=13.6)
accepted = [r for r in s.assemblies if r["verdict"] == "accept"]
print(f"accepted: {', '.join(r['id'] for r in accepted)}")
best = max(accepted, key=lambda r: r["manipulability"]["manipulability"]["median"])
print(f"best median manipulability: {best['id']}, warnings: {best['warnings']}")

model = mrr.Model(cat, best["id"])
points = cat.tasks["back-seat"]["points"]
name, xyz = next(iter(points.items()))
solutions = model.ik(position=xyz)
dyn = mrr.Dynamics(model, payload=13.6)
for sol in solutions:
    tau = dyn.gravity(sol["q"])
    print(f"{name}: q = {np.round(np.degrees(sol['q']), 1)} deg, "
          f"gravity torques {np.round(tau, 1)} N m")

rng = np.random.default_rng(0)
lo, hi = model.limits[:, 0], model.limits[:, 1]
Q = lo + (hi - lo) * rng.random((20_000, model.dof))
P = model.fk_many(Q)[:, :3, 3]
print(f"workspace sample: reach {np.linalg.norm(P, axis=1).max():.3f} m")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    fig, (side, top) = plt.subplots(1, 2, figsize=(10, 5))
    side.scatter(P[:, 0], P[:, 2], s=1, alpha=0.2)
    side.set(xlabel="x (m)", ylabel="z (m)", title=f"{model.id}: side", aspect="equal")
    top.scatter(P[:, 0], P[:, 1], s=1, alpha=0.2)
    top.set(xlabel="x (m)", ylabel="y (m)", title="top", aspect="equal")
    for ax, (i, j) in ((side, (0, 2)), (top, (0, 1))):
        pts = np.array(list(points.values()))
        ax.scatter(pts[:, i], pts[:, j], c="red", marker="x", label="back-seat screws")
    side.legend(loc="lower left")
    out = sys.argv[1] if len(sys.argv) > 1 else "workspace.png"
    fig.savefig(out, dpi=80)
    print(f"wrote {out}")
