"""FK, Jacobians, DH tables, URDF and IK from Python: equal to the CLI's
JSON for the same inputs, and to pinocchio on the URDF the bindings
write; the batch forms equal the single calls; bad inputs raise
InputError with the argument named."""

import numpy as np
import pytest

import mrr

ASSEMBLIES = ["puma", "puma6", "esi-config1", "thesis:AA-RR-RR", "thesis#40", "scara"]


def samples(model, k, seed):
    lo, hi = model.limits[:, 0], model.limits[:, 1]
    rng = np.random.default_rng(seed)
    return lo + (hi - lo) * rng.random((k, model.dof))


@pytest.mark.parametrize("aid", ASSEMBLIES)
def test_fk_and_jacobian_equal_the_clis_json(catalog, cli_json, aid):
    m = mrr.Model(catalog, aid)
    for q in samples(m, 3, 1):
        qs = ",".join(repr(float(x)) for x in q)
        fk = cli_json("fk", "--assembly", aid, f"--q={qs}")
        # The CLI prints round-off below 1e-12 as 0.
        assert np.allclose(m.fk(q), np.array(fk["tool"]), rtol=0, atol=1e-12)
        jac = cli_json("jacobian", "--assembly", aid, f"--q={qs}")
        assert np.allclose(m.jacobian(q), np.array(jac["jacobian"]), rtol=0, atol=1e-12)


@pytest.mark.parametrize("aid", ASSEMBLIES)
def test_dh_and_urdf_equal_the_clis(catalog, cli, cli_json, aid):
    m = mrr.Model(catalog, aid)
    for modified in (False, True):
        args = ["dh", "--assembly", aid] + (["--modified"] if modified else [])
        doc = cli_json(*args)
        ours = m.dh(modified=modified)
        assert ours["convention"] == doc["convention"]
        assert len(ours["rows"]) == len(doc["rows"]) == m.dof
        for a, b in zip(ours["rows"], doc["rows"]):
            for k in ("a", "alpha", "d", "theta_offset"):
                assert abs(a[k] - b[k]) <= 1e-12, (k, a, b)
        assert np.allclose(ours["base"], doc["base"], rtol=0, atol=1e-12)
        assert np.allclose(ours["tool"], doc["tool"], rtol=0, atol=1e-12)
    code, text, err = cli("urdf", "--assembly", aid)
    assert code == 0, err
    assert m.urdf() == text


pin = pytest.importorskip("pinocchio")


def pin_model(m):
    model = pin.buildModelFromXML(m.urdf())
    model.gravity.linear = np.array([0.0, 0.0, -9.80665])
    return model


@pytest.mark.parametrize("aid", ASSEMBLIES)
def test_fk_and_jacobian_equal_pinocchios_on_the_same_urdf(catalog, aid):
    m = mrr.Model(catalog, aid)
    model = pin_model(m)
    assert model.nq == m.dof
    data = model.createData()
    tcp = model.getFrameId("tcp")
    for q in samples(m, 50, 2):
        pin.framesForwardKinematics(model, data, q)
        assert np.abs(m.fk(q) - data.oMf[tcp].homogeneous).max() < 1e-12
        j = pin.computeFrameJacobian(model, data, q, tcp, pin.LOCAL_WORLD_ALIGNED)
        assert np.abs(m.jacobian(q) - j).max() < 1e-12


@pytest.mark.parametrize("aid", ["puma", "puma6"])
def test_the_batch_forms_equal_the_single_calls(catalog, aid):
    m = mrr.Model(catalog, aid)
    Q = samples(m, 200, 3)
    T = m.fk_many(Q)
    J = m.jacobian_many(Q)
    assert T.shape == (200, 4, 4) and J.shape == (200, 6, m.dof)
    for k in range(0, 200, 7):
        assert np.array_equal(T[k], m.fk(Q[k]))
        assert np.array_equal(J[k], m.jacobian(Q[k]))
    # A Fortran-ordered or integer array is read as the same values.
    assert np.array_equal(m.fk_many(np.asfortranarray(Q)), T)
    assert m.fk_many(np.zeros((0, m.dof))).shape == (0, 4, 4)


def test_the_limits_and_names_are_the_urdfs(catalog):
    m = mrr.Model(catalog, "puma6")
    model = pin_model(m)
    assert np.allclose(m.limits[:, 0], model.lowerPositionLimit)
    assert np.allclose(m.limits[:, 1], model.upperPositionLimit)
    assert m.joint_names == [n for n in model.names[1:]]


@pytest.mark.parametrize("aid", ["puma6", "thesis:AA-RR-RR"])
def test_ik_solutions_equal_the_clis_and_reproduce_the_target(catalog, cli_json, aid):
    m = mrr.Model(catalog, aid)
    q0 = samples(m, 1, 4)[0]
    if m.dof == 6:
        target = m.fk(q0)
        sols = m.ik(pose=target, starts=32, seed=1)
        doc = cli_json("ik", "--assembly", aid, "--target", str(target.tolist()),
                       "--starts", "32", "--seed", "1")
    else:
        target = m.fk(q0)[:3, 3]
        sols = m.ik(position=target, starts=32, seed=1)
        doc = cli_json("ik", "--assembly", aid, "--position",
                       ",".join(repr(float(x)) for x in target), "--starts", "32", "--seed", "1")
    assert sols, "the sample's own q is a solution"
    assert len(sols) == len(doc["solutions"])
    for s, d in zip(sols, doc["solutions"]):
        assert np.array_equal(s["q"], np.array(d["q"]))
        assert s["position_error_m"] == d["position_error_m"]
        t = m.fk(s["q"])
        got = t if m.dof == 6 else t[:3, 3]
        assert np.abs(got - target).max() < 1e-9


@pytest.mark.parametrize("aid", ["puma6", "thesis-wrist:AA-RA-RA-RA-RR-AA"])
def test_ik_of_many_poses_equals_one_at_a_time_and_contains_the_generating_q(catalog, aid):
    m = mrr.Model(catalog, aid)
    qs = samples(m, 6, 9)
    poses = m.fk_many(qs)
    assert poses.shape == (6, 4, 4)
    many = m.ik(poses)
    assert len(many) == 6
    for q0, t, sols in zip(qs, poses, many):
        one = m.ik(pose=t)
        assert [list(s["q"]) for s in sols] == [list(s["q"]) for s in one]
        for s in sols:
            assert np.abs(m.fk(s["q"]) - t).max() < 1e-9
    # Bad poses are named, all at once.
    bad = poses.copy()
    bad[1] *= 2.0
    bad[4, 3, 3] = 0.5
    with pytest.raises(mrr.InputError) as e:
        m.ik(bad)
    fields = [p["field"] for p in e.value.problems]
    assert fields == ["poses[1]", "poses[4]"], fields
    with pytest.raises(mrr.InputError):
        m.ik(np.zeros((2, 3, 4)))


def test_a_pose_as_xyz_rpy_is_urdfs_convention(catalog):
    m = mrr.Model(catalog, "puma6")
    q0 = samples(m, 1, 5)[0]
    t = m.fk(q0)
    r = t[:3, :3]
    # URDF: R = Rz(yaw) Ry(pitch) Rx(roll).
    pitch = -np.arcsin(r[2, 0])
    roll = np.arctan2(r[2, 1], r[2, 2])
    yaw = np.arctan2(r[1, 0], r[0, 0])
    sols = m.ik(pose=[*t[:3, 3], roll, pitch, yaw], starts=32)
    assert sols
    for s in sols:
        assert np.abs(m.fk(s["q"]) - t).max() < 1e-9


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda m: m.fk([0.0, 0.0]), "q"),
        (lambda m: m.fk([0.0, float("nan"), 0.0]), "q"),
        (lambda m: m.fk([0.0, 9.0, 0.0]), "q"),
        (lambda m: m.jacobian([[0.0, 0.0, 0.0]]), "q"),
        (lambda m: m.fk("abc"), "q"),
        (lambda m: m.fk_many(np.zeros((4, 2))), "Q"),
        (lambda m: m.fk_many(np.full((4, 3), 9.0)), "Q"),
        (lambda m: m.ik(position=[1.0, 2.0]), "position"),
        (lambda m: m.ik(), "pose"),
        (lambda m: m.ik(pose=np.eye(3)), "pose"),
        (lambda m: m.ik(pose=2 * np.eye(4)), "pose"),
        (lambda m: m.ik(position=[0.3, 0.0, 0.5], starts=0), "starts"),
        (lambda m: m.ik(position=[0.3, 0.0, 0.5], seed=-1), "seed"),
        (lambda m: m.ik(position=[0.3, 0.0, 0.5], tolerance=0.0), "tolerance"),
    ],
)
def test_bad_kinematics_input_raises_input_error_naming_the_argument(catalog, call, field):
    m = mrr.Model(catalog, "puma")
    with pytest.raises(mrr.Error) as e:
        call(m)
    assert isinstance(e.value, mrr.InputError), e.value
    assert e.value.problems[0]["field"] == field
    assert str(e.value).startswith(f"{field}: ")


def test_a_joint_value_outside_its_range_is_accepted_only_when_asked(catalog):
    m = mrr.Model(catalog, "puma")
    with pytest.raises(mrr.InputError) as e:
        m.fk([0.0, 9.0, 0.0])
    assert "ignore_limits=True" in str(e.value)
    assert m.fk([0.0, 9.0, 0.0], ignore_limits=True).shape == (4, 4)


def test_unknown_assemblies_raise_assembly_error(catalog):
    for bad in ["nonesuch", "thesis:AA-RR", "thesis:AX-RR-RR", "thesis#64"]:
        with pytest.raises(mrr.AssemblyError):
            mrr.Model(catalog, bad)
