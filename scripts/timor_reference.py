#!/usr/bin/env python3
"""Timor-python as an independent reference for mrr's Timor support.

Reads a request (JSON) on stdin and writes Timor's answers (JSON) to stdout:

  {"op": "paths"}
      -> {"IMPROV": ".../modules.json", "geometric_primitive_modules": ...}
  {"op": "robots", "db": PATH, "chains": [[ID, ...], ...], "qs": [[[q...], ...], ...]}
      -> per chain: the tcp pose (4x4), the tcp Jacobian (6 x n, world-aligned,
         linear rows first), the joint limits, and pinocchio's RNEA at (q, qd, qdd)
         drawn from the request's "qd", "qdd" when given
  {"op": "space", "db": PATH, "settings": {...}, "list": bool}
      -> Timor's Science2019 len() and, with "list", every assembly's module ids
         in the iterator's order

Timor fetches its JSON schemata from the CoBRA server when it is imported;
this script stubs that download (the schemata only validate, and every
database here is read by Timor itself), so it runs offline.
"""
import json
import pathlib
import sys
import tempfile
import types


def stub_schema_download():
    d = pathlib.Path(tempfile.mkdtemp(prefix="timor-schemata-"))
    paths = {}
    for s in ("PoseSchema", "TaskSchema", "ModuleSchema", "SolutionSchema"):
        p = d / (s + ".json")
        p.write_text(json.dumps({"$schema": "https://json-schema.org/draft/2020-12/schema",
                                 "$id": "local:" + s}))
        paths[s] = p
    m = types.ModuleType("timor.utilities.download_data")
    m.download_schemata = lambda schema_dir: dict(paths)
    m.download_additional_robots = lambda default_robot_dir, robots: None
    sys.modules["timor.utilities.download_data"] = m


def main():
    req = json.load(sys.stdin)
    stub_schema_download()
    import logging
    logging.disable(logging.CRITICAL)
    import numpy as np
    import pinocchio as pin
    import timor
    from timor.Module import ModuleAssembly, ModulesDB
    from timor.utilities.file_locations import get_module_db_files

    if req["op"] == "paths":
        out = {name: str(get_module_db_files(name)) for name in ("IMPROV", "geometric_primitive_modules")}
        out["timor"] = timor.__file__
        json.dump(out, sys.stdout)
        return

    # The schemata are stubs: Timor reads the database itself, unvalidated.
    db = ModulesDB.from_json_file(pathlib.Path(req["db"]), validate=False)
    if req["op"] == "robots":
        results = []
        for chain, qs in zip(req["chains"], req["qs"]):
            robot = ModuleAssembly.from_serial_modules(db, chain).to_pin_robot()
            # mrr's standard gravity (pinocchio's default is 9.81).
            robot.model.gravity.linear = np.array([0.0, 0.0, -9.80665])
            res = {"chain": chain, "dof": robot.dof, "tcp": [], "jacobian": [], "rnea": [],
                   "lower": robot.joint_limits[0].tolist(), "upper": robot.joint_limits[1].tolist(),
                   "names": [robot.model.names[i] for i in range(1, robot.model.njoints)]}
            for k, q in enumerate(qs):
                q = np.asarray(q, dtype=float)
                res["tcp"].append(robot.fk(q).homogeneous.tolist())
                pin.computeJointJacobians(robot.model, robot.data, q)
                pin.updateFramePlacements(robot.model, robot.data)
                J = pin.getFrameJacobian(robot.model, robot.data, robot.tcp, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                res["jacobian"].append(np.asarray(J).reshape(6, -1).tolist())
                qd = np.asarray(req.get("qd", [[0.0] * len(q)])[k % len(req.get("qd", [[0]]))], dtype=float)
                qdd = np.asarray(req.get("qdd", [[0.0] * len(q)])[k % len(req.get("qdd", [[0]]))], dtype=float)
                res["rnea"].append(pin.rnea(robot.model, robot.data, q, qd, qdd).tolist())
            results.append(res)
        json.dump(results, sys.stdout)
        return

    if req["op"] == "space":
        from timor.configuration_search.LiuIterator import Science2019
        s = req["settings"]
        it = Science2019(db, min_dof=s.get("min_dof", 0), max_dof=s.get("max_dof", 6),
                         min_links_between_joints=s.get("min_links_between", 0),
                         max_links_between_joints=s.get("max_links_between", 3),
                         max_links_before_first_joint=s.get("max_links_before", 0),
                         max_links_after_last_joint=s.get("max_links_after", 0))
        out = {"count": len(it)}
        if req.get("list"):
            # The iterator's own order and modules; building each robot is
            # left out (it is what takes Timor's time, and the list is the
            # point here).
            original = ModuleAssembly.from_serial_modules
            ModuleAssembly.from_serial_modules = classmethod(lambda cls, db, modules, **kw: list(modules))
            try:
                out["assemblies"] = [list(a) for a in it]
            finally:
                ModuleAssembly.from_serial_modules = original
        json.dump(out, sys.stdout)
        return
    raise SystemExit("unknown op " + req["op"])


if __name__ == "__main__":
    main()
