"""Independent FK of `mrr ik` solutions: pinocchio loads the URDF and puts
every solution's `tcp` frame on the target.

Usage: check_ik.py URDF IK_JSON TOLERANCE
Prints the largest errors; exits 1 when a solution misses the target.
"""

import json
import sys

import numpy as np
import pinocchio as pin


def main():
    urdf, doc, tol = sys.argv[1], json.load(open(sys.argv[2])), float(sys.argv[3])
    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    tcp = model.getFrameId("tcp")
    target = np.array(doc["target"], dtype=float)
    worst_p = worst_o = 0.0
    for s in doc["solutions"]:
        q = np.array(s["q"], dtype=float)
        pin.framesForwardKinematics(model, data, q)
        m = data.oMf[tcp]
        if doc["kind"] == "pose":
            worst_p = max(worst_p, float(np.linalg.norm(m.translation - target[:3, 3])))
            worst_o = max(worst_o, float(np.linalg.norm(pin.log3(target[:3, :3] @ m.rotation.T))))
        else:
            worst_p = max(worst_p, float(np.linalg.norm(m.translation - target)))
        lo, hi = model.lowerPositionLimit, model.upperPositionLimit
        if np.any(q < lo) or np.any(q > hi):
            print(f"solution {q} is outside the URDF's limits")
            sys.exit(1)
    print(f"{len(doc['solutions'])} solutions, worst errors {worst_p:.3e} m, {worst_o:.3e} rad")
    sys.exit(0 if worst_p < tol and worst_o < tol and doc["solutions"] else 1)


if __name__ == "__main__":
    main()
