"""Independent checks of ROS 2 packages written by `mrr ros2`.

Usage: check_package.py SAMPLES SEED PACKAGE_DIR...

For each package:
- pinocchio's URDF reader loads the URDF (model and collision geometry),
  and its SRDF readers take the disabled pairs and the `home` state;
- every pair the SRDF disables as "Never" stays apart (coal, through
  pinocchio) at SAMPLES fresh uniform joint-space samples from SEED, on the
  URDF's own, unpadded collision geometry;
- the YAML files parse and name exactly the URDF's revolute joints, and
  bus.yml's devices are the ones the URDF's ros2_control block names;
- package.xml's name is a valid ROS 2 package name, and the launch file
  compiles.

Prints one line per package; exits 1 with every problem listed.
"""

import os
import py_compile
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
    py_compile.compile(os.path.join(pkg, "launch", "control.launch.py"), doraise=True)
    never_n = sum(1 for d in disabled if d[2] == "Never")
    print(
        f"{name}: {len(joints)} joints, {len(geom.geometryObjects)} collision shapes, "
        f"{len(disabled)} disabled pairs ({never_n} never), {samples} fresh samples: "
        + ("ok" if not problems else f"{len(problems)} problems")
    )
    return problems


def main():
    samples, seed = int(sys.argv[1]), int(sys.argv[2])
    bad = []
    for pkg in sys.argv[3:]:
        bad += [f"{pkg}: {p}" for p in check(pkg, samples, seed)]
    for p in bad:
        print(p)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
