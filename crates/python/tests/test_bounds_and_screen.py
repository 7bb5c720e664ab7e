"""Bounds and screening from Python: the same documents as `mrr bounds`
and `mrr screen` in JSON, every bad setting at once as a located
exception, and the GIL released while they run."""

import json
import sys
import threading
import time

import pytest

import mrr


def test_bounds_equal_the_clis_json(catalog, cli_json):
    m = mrr.Model(catalog, "puma")
    ours = mrr.bounds(m, catalog, "sine:60,8", 5.0, law="robust", rate=250.0)
    doc = cli_json("bounds", "--assembly", "puma", "--trajectory", "sine:60,8",
                   "--payload", "5", "--law", "robust", "--rate", "250")
    assert ours == doc
    assert len(ours["joints"]) == 3 and ours["controller"]["rate_hz"] == 250.0


def test_the_default_bounds_are_the_clis_defaults(catalog, cli_json):
    m = mrr.Model(catalog, "scara")
    assert mrr.bounds(m, catalog) == cli_json("bounds", "--assembly", "scara")


def test_every_bad_bounds_setting_is_reported_at_once(catalog):
    m = mrr.Model(catalog, "puma")
    with pytest.raises(mrr.BoundsError) as e:
        mrr.bounds(m, catalog, "ramp:1,2", -1.0, law="lqr", rate=0.0, work=0,
                   params="mine", delta_f="sideways", link_gain=float("nan"))
    fields = [p["field"] for p in e.value.problems]
    assert fields == ["trajectory", "law", "params", "delta_f",
                      "payload", "work", "link_gain", "rate"]
    for f in fields:
        assert f"{f}: " in str(e.value)
    assert isinstance(e.value, ValueError)


def cli_screen(cli_json, *args):
    return cli_json("screen", "--layout", "thesis", *args)


def test_screen_gives_the_clis_records(catalog, cli_json):
    ours = mrr.screen(catalog, "thesis", samples=128, payload=13.6)
    doc = cli_screen(cli_json, "--samples", "128", "--payload", "13.6")
    assert ours.to_dict() == doc
    assert ours.accepted() == [r["id"] for r in doc["assemblies"] if r["verdict"] == "accept"]
    # No collision, no task points, pose rows: the same again.
    ours = mrr.screen(catalog, "thesis", samples=64, task="pose", task_points="none",
                      collision=False)
    doc = cli_screen(cli_json, "--samples", "64", "--task", "pose", "--task-points", "none",
                     "--no-collision")
    assert ours.to_dict() == doc


def test_the_coarse_stage_is_the_clis(catalog, cli_json):
    ours = mrr.screen(catalog, "thesis", samples=64, coarse=0)
    assert ours.to_dict() == cli_screen(cli_json, "--samples", "64", "--coarse", "0")
    assert all(r["stage"] == "full" for r in ours.assemblies)
    fast = mrr.screen(catalog, "thesis", samples=64)
    assert any(r["stage"] == "coarse" for r in fast.assemblies)
    assert [r["verdict"] for r in fast.assemblies] == [r["verdict"] for r in ours.assemblies]


def test_the_key_twist_search_is_the_clis(catalog, cli_json):
    ours = mrr.screen(catalog, "thesis", samples=64, task_points="none", twist_search=True)
    doc = cli_screen(cli_json, "--samples", "64", "--task-points", "none", "--twist-search")
    assert ours.to_dict() == doc
    freed = [r for r in ours.assemblies if r["id"].startswith("thesis:AR-AR-AR@")]
    assert len(freed) == 1 and freed[0]["verdict"] == "accept"
    assert freed[0]["id"] in freed[0]["twists_that_work"]


def test_the_ranking_equals_the_clis(catalog, cli_json):
    ours = mrr.screen(catalog, "thesis", samples=64, payload=13.6, rank=True,
                      weights="torque=2,reach=0")
    doc = cli_screen(cli_json, "--samples", "64", "--payload", "13.6", "--rank",
                     "--weights", "torque=2,reach=0")
    assert ours.to_dict() == doc
    assert [e["id"] for e in ours.ranking["ranked"]] == ours.accepted()
    assert mrr.screen(catalog, "bench", samples=8).ranking is None


@pytest.mark.parametrize(
    "kwargs",
    [{"rank": True, "weights": "speed=1"}, {"rank": True, "weights": "mass=-1"},
     {"weights": "mass=1"}],
)
def test_bad_ranking_weights_raise_screen_error(catalog, kwargs):
    with pytest.raises(mrr.ScreenError) as e:
        mrr.screen(catalog, "bench", samples=8, **kwargs)
    assert e.value.problems[0]["field"] == "weights"


def test_to_pandas_has_one_row_per_assembly(catalog):
    pd = pytest.importorskip("pandas")
    s = mrr.screen(catalog, "thesis", samples=32, collision=False, task_points="none")
    df = s.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert len(df) == 64 and list(df.index) == list(range(64))
    assert list(df["id"]) == [r["id"] for r in s.assemblies]
    assert "manipulability.manipulability.median" in df.columns


def test_to_pandas_without_pandas_says_what_to_install(catalog, monkeypatch):
    s = mrr.screen(catalog, "bench", samples=8, collision=False, task_points="none")
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        s.to_pandas()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"samples": 0}, "samples"),
        ({"samples": -5}, "samples"),
        ({"coarse": -1}, "coarse"),
        # Past 64 bits: still the setting's ScreenError, not a bare OverflowError.
        ({"samples": 2**63}, "samples"),
        ({"coarse": 2**70}, "coarse"),
        ({"voxel": 0.0}, "voxel"),
        ({"near_singular": 3.0}, "near_singular"),
        ({"task": "twist"}, "task"),
        ({"task_points": "moon"}, "task_points"),
    ],
)
def test_bad_screen_settings_raise_screen_error_naming_the_setting(catalog, kwargs, field):
    with pytest.raises(mrr.ScreenError) as e:
        mrr.screen(catalog, "thesis", **kwargs)
    assert e.value.problems[0]["field"] == field
    assert field in str(e.value)


def test_an_unknown_layout_raises_assembly_error(catalog):
    with pytest.raises(mrr.AssemblyError, match="nonesuch"):
        mrr.screen(catalog, "nonesuch")


def test_every_exception_is_named_where_users_import_it():
    # A traceback says `mrr.AssemblyError`, not the extension's module.
    for name in ["Error", "CatalogError", "AssemblyError", "ModelError",
                 "InputError", "BoundsError", "ScreenError"]:
        cls = getattr(mrr, name)
        assert cls.__module__ == "mrr", (name, cls.__module__)
        assert issubclass(cls, mrr.Error) and issubclass(cls, ValueError)


def spin_while(call):
    """Run `call` while a Python thread counts; returns the count per
    second of the call and per second of a run of the thread alone."""
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    time.sleep(0.2)
    c0, t0 = count[0], time.perf_counter()
    time.sleep(0.2)
    alone = (count[0] - c0) / (time.perf_counter() - t0)
    c1, t1 = count[0], time.perf_counter()
    call()
    during = (count[0] - c1) / (time.perf_counter() - t1)
    stop.set()
    t.join()
    return during, alone


def test_screen_and_bounds_release_the_gil(catalog):
    # With the GIL held for the whole call, the thread would count only in
    # the interpreter's switch interval before the call (5 ms of a call of
    # several hundred ms); released, it counts at a good share of its rate
    # alone, whatever the machine's speed.
    during, alone = spin_while(lambda: mrr.screen(catalog, "thesis", samples=2048))
    assert during > 0.1 * alone, (during, alone)
    m = mrr.Model(catalog, "puma6")
    during, alone = spin_while(lambda: mrr.bounds(m, catalog, work=4_000_000))
    assert during > 0.1 * alone, (during, alone)
