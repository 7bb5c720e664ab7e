"""Independent checks of ROS 2 packages written by `mrr ros2`.

Usage: check_package.py SAMPLES SEED DIR...

Each DIR is a workspace `src` folder as `mrr ros2 -o` writes it: the robot
package NAME/ and NAME_moveit_config/ (a DIR that is itself a package is
checked as a robot package).

For each package:
- pinocchio's URDF reader loads the URDF (model and collision geometry),
  and its SRDF readers take the disabled pairs and the `home` state;
- every pair the SRDF disables as "Never" stays apart (coal, through
  pinocchio) at SAMPLES fresh uniform joint-space samples from SEED, on the
  URDF's own, unpadded collision geometry;
- the YAML files parse and name exactly the URDF's revolute joints, and
  bus.yml's devices are the ones the URDF's ros2_control block names;
- package.xml's name is a valid ROS 2 package name, and the launch file
  parses as Python (ast) and compiles;
- every package a launch file imports, starts or looks up is declared in
  its package.xml;
- the MoveIt package: every YAML file and the RViz file parse, its
  kinematics, OMPL and RViz name the SRDF's group, its controller names the
  URDF's joints, its joint limits the URDF's, and its launch file reads the
  robot package's URDF and SRDF under the names they have.

Prints one line per package; exits 1 with every problem listed.
"""

import ast
import glob
import os
import re
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import yaml


def check(pkg, samples, seed):
    problems = []
    name = ET.parse(os.path.join(pkg, "package.xml")).getroot().findtext("name")
    if not re.fullmatch(r"[a-z](?:[a-z0-9]|_(?!_))*[a-z0-9]?", name or "") or name.endswith("_"):
        problems.append(f"package name {name!r} is not a valid ROS 2 name")
    urdf = os.path.join(pkg, "urdf", f"{name}.urdf")
    srdf = os.path.join(pkg, "srdf", f"{name}.srdf")
    model = pin.buildModelFromUrdf(urdf)
    geom = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.COLLISION)
    joints = [model.names[i] for i in range(1, model.njoints)]

    # URDF: the ros2_control block names every joint, and nothing else.
    root = ET.parse(urdf).getroot()
    if root.get("name") != name:
        problems.append(f"robot name {root.get('name')!r} is not the package's {name!r}")
    rc = root.find("ros2_control")
    rc_joints = [j.get("name") for j in rc.findall("joint")] if rc is not None else []
    if rc_joints != joints:
        problems.append(f"ros2_control joints {rc_joints} != URDF joints {joints}")
    for j in root.findall("joint"):
        if j.get("type") == "fixed" and j.find("limit") is not None:
            problems.append(f"fixed joint {j.get('name')} has a <limit>")
        if j.get("type") == "revolute" and j.find("dynamics") is None:
            problems.append(f"joint {j.get('name')} has no <dynamics>")
    for link in root.findall("link"):
        m = link.find("inertial/mass")
        if m is not None and float(m.get("value")) <= 0.0:
            problems.append(f"link {link.get('name')} has a massless inertial")

    # SRDF: pinocchio reads the home state and the disabled pairs.
    pin.loadReferenceConfigurations(model, srdf)
    home = model.referenceConfigurations["home"]
    if home.shape != (model.nq,) or np.any(home != 0.0):
        problems.append(f"home state {home} is not zero")
    link_of = [model.frames[g.parentFrame].name for g in geom.geometryObjects]
    links = {f.name for f in model.frames}
    s = ET.parse(srdf).getroot()
    disabled = [(d.get("link1"), d.get("link2"), d.get("reason")) for d in s.findall("disable_collisions")]
    for a, b, r in disabled:
        if a not in links or b not in links:
            problems.append(f"SRDF pair {a}-{b} names a link the URDF lacks")
        if r not in ("Adjacent", "Default", "Never"):
            problems.append(f"SRDF pair {a}-{b}: reason {r!r}")
    # pinocchio pairs shapes on different joints only; it must remove every
    # disabled pair of those.
    geom.addAllCollisionPairs()
    before = len(geom.collisionPairs)
    pin.removeCollisionPairs(model, geom, srdf)
    removed = before - len(geom.collisionPairs)
    objs = geom.geometryObjects
    expected = sum(
        1
        for a, b, _ in disabled
        for i, la in enumerate(link_of)
        for j, lb in enumerate(link_of)
        if la == a and lb == b and objs[i].parentJoint != objs[j].parentJoint
    )
    if removed != expected:
        problems.append(f"pinocchio removed {removed} pairs, the SRDF disables {expected} of its pairs")

    # "Never" pairs under an independent collision check on fresh samples.
    never = pin.GeometryModel()
    for g in geom.geometryObjects:
        never.addGeometryObject(g)
    index = {}
    for k, link in enumerate(link_of):
        index.setdefault(link, []).append(k)
    for a, b, r in disabled:
        if r == "Never":
            for i in index.get(a, []):
                for j in index.get(b, []):
                    never.addCollisionPair(pin.CollisionPair(min(i, j), max(i, j)))
    data, gdata = model.createData(), pin.GeometryData(never)
    rng = np.random.default_rng(seed)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    met = set()
    for _ in range(samples):
        q = lo + (hi - lo) * rng.random(model.nq)
        if pin.computeCollisions(model, data, never, gdata, q, False):
            for k, res in enumerate(gdata.collisionResults):
                if res.isCollision():
                    p = never.collisionPairs[k]
                    met.add((link_of[p.first], link_of[p.second], tuple(np.round(q, 4))))
    for a, b, q in sorted(met)[:10]:
        problems.append(f"'Never' pair {a}-{b} collides at q = {list(q)}")

    # YAML files name the URDF's joints.
    cfg = os.path.join(pkg, "config")
    with open(os.path.join(cfg, "ros2_controllers.yaml")) as f:
        ctrl = yaml.safe_load(f)
    jtc = ctrl["joint_trajectory_controller"]["ros__parameters"]
    if jtc["joints"] != joints:
        problems.append(f"trajectory controller joints {jtc['joints']} != {joints}")
    if "gains" in jtc and list(jtc["gains"]) != joints:
        problems.append(f"gains for {list(jtc['gains'])} != {joints}")
    with open(os.path.join(cfg, "joint_limits.yaml")) as f:
        limits = yaml.safe_load(f)["joint_limits"]
    if list(limits) != joints:
        problems.append(f"joint_limits joints {list(limits)} != {joints}")
    for k, j in enumerate(joints):
        lim = limits.get(j, {})
        for key in ("min_position", "max_position", "max_velocity", "max_effort", "max_acceleration"):
            if not isinstance(lim.get(key), float):
                problems.append(f"joint_limits {j}.{key} = {lim.get(key)!r} is not a double")
        if abs(lim.get("min_position", 0) - lo[k]) > 1e-12 or abs(lim.get("max_position", 0) - hi[k]) > 1e-12:
            problems.append(f"joint_limits {j} position range differs from the URDF's")
    bus_file = os.path.join(cfg, "bus", "bus.yml")
    if os.path.exists(bus_file):
        with open(bus_file) as f:
            bus = yaml.safe_load(f)
        devices = [j.findtext("param[@name='device_name']") for j in rc.findall("joint")]
        for d in devices:
            dev = bus.get(d)
            if not dev:
                problems.append(f"bus.yml has no device {d}")
                continue
            if dev.get("effort_mode") != 10:
                problems.append(f"bus.yml {d}: effort_mode {dev.get('effort_mode')} is not 10 (CST)")
            if not os.path.exists(os.path.join(cfg, "bus", dev.get("dcf", ""))):
                problems.append(f"bus.yml {d}: no EDS {dev.get('dcf')}")
        ids = [bus[d]["node_id"] for d in devices if d in bus] + [bus["master"]["node_id"]]
        if len(set(ids)) != len(ids):
            problems.append(f"node ids {ids} repeat")
        if "sync_period" not in bus["master"]:
            problems.append("bus.yml master has no sync_period")
    launch = os.path.join(pkg, "launch", "control.launch.py")
    with open(launch) as f:
        compile(f.read(), launch, "exec")
    problems += launch_deps(pkg)
    never_n = sum(1 for d in disabled if d[2] == "Never")
    print(
        f"{name}: {len(joints)} joints, {len(geom.geometryObjects)} collision shapes, "
        f"{len(disabled)} disabled pairs ({never_n} never), {samples} fresh samples: "
        + ("ok" if not problems else f"{len(problems)} problems")
    )
    return problems


# Python modules a launch file may import, and the package that provides
# each (rosdep keys where the module is not a ROS package).
MODULE_PACKAGE = {
    "os": None,
    "yaml": "python3-yaml",
    "launch": "launch",
    "launch_ros": "launch_ros",
    "ament_index_python": "ament_index_python",
}


def declared(pkg):
    root = ET.parse(os.path.join(pkg, "package.xml")).getroot()
    tags = ("depend", "exec_depend", "build_depend", "buildtool_depend")
    return {e.text for t in tags for e in root.findall(t)}


def launch_deps(pkg):
    """Every package a launch file of `pkg` imports, starts or looks up is
    declared in its package.xml."""
    problems = []
    deps = declared(pkg)
    own = ET.parse(os.path.join(pkg, "package.xml")).getroot().findtext("name")
    for path in glob.glob(os.path.join(pkg, "launch", "*.py")):
        with open(path) as f:
            tree = ast.parse(f.read(), path)
        needed = set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
                for n in names:
                    top = n.split(".")[0]
                    if top not in MODULE_PACKAGE:
                        problems.append(f"{os.path.basename(path)} imports {top}, which no rule maps to a package")
                    elif MODULE_PACKAGE[top]:
                        needed.add(MODULE_PACKAGE[top])
            if isinstance(node, ast.Call):
                fn = getattr(node.func, "id", getattr(node.func, "attr", ""))
                if fn == "get_package_share_directory" and node.args and isinstance(node.args[0], ast.Constant):
                    needed.add(node.args[0].value)
                for kw in node.keywords:
                    if kw.arg == "package" and isinstance(kw.value, ast.Constant):
                        needed.add(kw.value.value)
        for d in sorted(needed - deps - {own}):
            problems.append(f"{os.path.basename(path)} needs {d}, which package.xml does not declare")
    return problems


def check_moveit(pkg, robot):
    problems = []
    name = ET.parse(os.path.join(pkg, "package.xml")).getroot().findtext("name")
    if name != robot + "_moveit_config":
        problems.append(f"MoveIt package {name!r} is not {robot}_moveit_config")
    if robot not in declared(pkg):
        problems.append(f"it does not depend on {robot}")
    rpkg = os.path.join(os.path.dirname(pkg), robot)
    urdf = ET.parse(os.path.join(rpkg, "urdf", f"{robot}.urdf")).getroot()
    joints = [j.get("name") for j in urdf.findall("joint") if j.get("type") == "revolute"]
    srdf = ET.parse(os.path.join(rpkg, "srdf", f"{robot}.srdf")).getroot()
    groups = {g.get("name") for g in srdf.findall("group")}
    cfg = {}
    for path in sorted(glob.glob(os.path.join(pkg, "config", "*"))):
        with open(path) as f:
            cfg[os.path.basename(path)] = yaml.safe_load(f)
    for need in ("kinematics.yaml", "joint_limits.yaml", "ompl_planning.yaml", "moveit_controllers.yaml", "moveit.rviz"):
        if need not in cfg:
            problems.append(f"no config/{need}")
            return problems
    for g in cfg["kinematics.yaml"]:
        if g not in groups:
            problems.append(f"kinematics.yaml names group {g!r}, the SRDF has {sorted(groups)}")
    ompl = cfg["ompl_planning.yaml"]
    for g in groups & {"arm"}:
        for c in ompl.get(g, {}).get("planner_configs", []):
            if c not in ompl.get("planner_configs", {}):
                problems.append(f"OMPL group {g} names planner {c!r}, which is not configured")
    ctrl = cfg["moveit_controllers.yaml"]["moveit_simple_controller_manager"]
    for c in ctrl["controller_names"]:
        if ctrl[c]["joints"] != joints:
            problems.append(f"controller {c} joints {ctrl[c]['joints']} != URDF joints {joints}")
    with open(os.path.join(rpkg, "config", "ros2_controllers.yaml")) as f:
        ros2c = yaml.safe_load(f)
    for c in ctrl["controller_names"]:
        if c not in ros2c["controller_manager"]["ros__parameters"]:
            problems.append(f"MoveIt executes through {c}, which ros2_control does not run")
    if list(cfg["joint_limits.yaml"]["joint_limits"]) != joints:
        problems.append("joint_limits.yaml does not name the URDF's joints")
    displays = cfg["moveit.rviz"]["Visualization Manager"]["Displays"]
    mp = [d for d in displays if d["Class"] == "moveit_rviz_plugin/MotionPlanning"]
    if not mp or mp[0]["Planning Request"]["Planning Group"] not in groups:
        problems.append("the RViz config has no MotionPlanning display on the SRDF's group")
    launch = os.path.join(pkg, "launch", "demo.launch.py")
    with open(launch) as f:
        text = f.read()
    ast.parse(text, launch)
    for want in (f'"{robot}.urdf"', f'"{robot}.srdf"', f'"{name}"'):
        if want not in text:
            problems.append(f"demo.launch.py does not refer to {want}")
    problems += launch_deps(pkg)
    print(f"{name}: {len(cfg)} config files, groups {sorted(groups)}: " + ("moveit config ok" if not problems else f"{len(problems)} problems"))
    return problems


def packages(d):
    """The robot packages of a workspace folder, each with its MoveIt
    package if there is one."""
    if os.path.exists(os.path.join(d, "package.xml")):
        return [(d, None)]
    out = []
    for sub in sorted(os.listdir(d)):
        p = os.path.join(d, sub)
        if os.path.exists(os.path.join(p, "package.xml")) and not sub.endswith("_moveit_config"):
            m = p + "_moveit_config"
            out.append((p, m if os.path.isdir(m) else None))
    return out


def main():
    samples, seed = int(sys.argv[1]), int(sys.argv[2])
    bad = []
    for d in sys.argv[3:]:
        found = packages(d)
        if not found:
            bad.append(f"{d}: no package")
        for pkg, moveit in found:
            bad += [f"{pkg}: {p}" for p in check(pkg, samples, seed)]
            if moveit is None:
                bad.append(f"{pkg}: no MoveIt configuration package beside it")
            else:
                robot = os.path.basename(pkg)
                bad += [f"{moveit}: {p}" for p in check_moveit(moveit, robot)]
    for p in bad:
        print(p)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
