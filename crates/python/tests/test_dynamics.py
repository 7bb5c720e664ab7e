"""Rigid-body dynamics from Python: equal to `mrr dynamics`'s JSON, and to
pinocchio's RNEA, CRBA, gravity and ABA on the URDF the bindings write;
forward and inverse dynamics invert each other."""

import numpy as np
import pytest

import mrr

ASSEMBLIES = ["puma", "puma6", "esi-config1", "thesis:AA-RR-RR", "thesis#40"]


def states(model, k, seed):
    lo, hi = model.limits[:, 0], model.limits[:, 1]
    rng = np.random.default_rng(seed)
    n = model.dof
    return [
        (lo + (hi - lo) * rng.random(n), rng.normal(size=n), rng.normal(size=n))
        for _ in range(k)
    ]


def csv(v):
    return ",".join(repr(float(x)) for x in v)


@pytest.mark.parametrize("aid", ASSEMBLIES)
@pytest.mark.parametrize("payload", [0.0, 13.6])
def test_dynamics_equal_the_clis_json(catalog, cli_json, aid, payload):
    m = mrr.Model(catalog, aid)
    d = mrr.Dynamics(m, payload=payload)
    for q, qd, qdd in states(m, 2, 1):
        doc = cli_json("dynamics", "--assembly", aid, f"--q={csv(q)}", f"--qd={csv(qd)}",
                       f"--qdd={csv(qdd)}", "--payload", repr(payload))
        # The CLI prints round-off below 1e-12 as 0.
        assert np.allclose(d.rnea(q, qd, qdd), doc["tau"], rtol=0, atol=1e-12)
        assert np.allclose(d.gravity(q), doc["gravity"], rtol=0, atol=1e-12)
        assert np.allclose(d.coriolis(q, qd), doc["coriolis"], rtol=0, atol=1e-12)
        assert np.allclose(d.mass_matrix(q), doc["mass_matrix"], rtol=0, atol=1e-12)


pin = pytest.importorskip("pinocchio")


@pytest.mark.parametrize("aid", ASSEMBLIES)
def test_dynamics_equal_pinocchios_on_the_same_urdf(catalog, aid):
    m = mrr.Model(catalog, aid)
    d = mrr.Dynamics(m)
    model = pin.buildModelFromXML(m.urdf())
    model.gravity.linear = np.array([0.0, 0.0, -9.80665])
    data = model.createData()
    for q, qd, qdd in states(m, 20, 2):
        tau = pin.rnea(model, data, q, qd, qdd)
        scale = 1.0 + np.abs(tau).max()
        assert np.abs(d.rnea(q, qd, qdd) - tau).max() < 1e-12 * scale
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        assert np.abs(d.mass_matrix(q) - M).max() < 1e-12 * (1.0 + np.abs(M).max())
        g = pin.computeGeneralizedGravity(model, data, q)
        assert np.abs(d.gravity(q) - g).max() < 1e-12 * (1.0 + np.abs(g).max())
        acc = pin.aba(model, data, q, qd, tau)
        ours = d.forward(q, qd, tau)
        assert np.abs(ours - acc).max() < 1e-8 * (1.0 + np.abs(acc).max())
        # And forward inverts inverse dynamics.
        assert np.abs(ours - qdd).max() < 1e-8 * (1.0 + np.abs(qdd).max())


def test_a_payload_adds_its_weight_at_the_tool(catalog):
    # At rest, the payload's torque is J_v^T (0, 0, m g): the Jacobian's
    # identity for a point mass at the tool centre point.
    m = mrr.Model(catalog, "puma6")
    q = states(m, 1, 3)[0][0]
    extra = mrr.Dynamics(m, payload=5.0).gravity(q) - mrr.Dynamics(m).gravity(q)
    jv = m.jacobian(q)[:3]
    assert np.abs(extra - jv.T @ np.array([0.0, 0.0, 5.0 * 9.80665])).max() < 1e-10


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda m: mrr.Dynamics(m, payload=-1.0), "payload"),
        (lambda m: mrr.Dynamics(m, payload=float("inf")), "payload"),
        (lambda m: mrr.Dynamics(m).rnea([0, 0, 0], [0, 0], [0, 0, 0]), "qd"),
        (lambda m: mrr.Dynamics(m).forward([0, 0, 0], [0, 0, 0], [0, float("nan"), 0]), "tau"),
        (lambda m: mrr.Dynamics(m).mass_matrix([0, 9, 0]), "q"),
    ],
)
def test_bad_dynamics_input_raises_input_error(catalog, call, field):
    m = mrr.Model(catalog, "puma")
    with pytest.raises(mrr.InputError) as e:
        call(m)
    assert e.value.problems[0]["field"] == field
