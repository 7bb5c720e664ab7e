"""The catalog and enumeration: the same names and ids as the CLI, and
every mistake in a catalog file raised as a CatalogError with the CLI's
located message."""

import math
from pathlib import Path

import pytest

import mrr


def test_the_embedded_catalog_has_the_thesis_layout_and_named_assemblies(catalog, cli_json):
    assert "thesis" in catalog.layouts and "puma6" in catalog.assemblies
    assert {"small", "medium", "large"} <= set(catalog.modules)
    listed = cli_json("catalog", "list")
    for key in ["modules", "layouts", "assemblies"]:
        assert sorted(r["name"] for r in listed[key]) == getattr(catalog, key), key
    assert sorted(t["name"] for t in listed["tasks"]) == sorted(catalog.tasks)
    tasks = catalog.tasks
    assert "back-seat" in tasks and len(tasks["back-seat"]["points"]) == 4


def test_enumerate_gives_the_clis_ids_in_index_order(catalog, cli_json):
    ids = catalog.enumerate("thesis")
    assert len(ids) == 4**3 == len(set(ids))
    doc = cli_json("enumerate", "--layout", "thesis")
    assert ids == [a["id"] for a in doc["assemblies"]]
    # LAYOUT#INDEX names the same assembly.
    assert mrr.Model(catalog, "thesis#5").id == ids[5]


def test_a_tasks_payload_bases_and_obstacles_come_through(tmp_path, root):
    import shutil

    import numpy as np

    for f in (root / "modules-catalog").glob("*.yaml"):
        shutil.copy(f, tmp_path)
    (tmp_path / "raised.yaml").write_text(
        "tasks:\n  raised:\n    payload_kg: 2.5\n    bases:\n"
        "      - {name: wall, position_mm: [0, 0, 1000], rpy_deg: [90, 0, 0]}\n"
        "    obstacles:\n"
        "      - {name: post, shape: {cylinder: {diameter_mm: 100, length_mm: 800}},"
        " position_mm: [300, 200, 400], rpy_deg: [0, 90, 0]}\n"
        "    points:\n      - {name: p, position_mm: [500, 0, 1200]}\n"
    )
    t = mrr.Catalog.load(tmp_path).tasks["raised"]
    assert t["payload_kg"] == 2.5 and t["points"]["p"] == pytest.approx((0.5, 0.0, 1.2))
    wall = t["bases"]["wall"]
    assert np.allclose(wall[:3, 3], [0.0, 0.0, 1.0])
    # Roll 90 deg: the base's z axis along the task frame's -y.
    assert np.allclose(wall[:3, 2], [0.0, -1.0, 0.0])
    assert mrr.Catalog.embedded().tasks["back-seat"]["bases"] == {}
    post = t["obstacles"]["post"]
    assert post["shape"] == {"cylinder": pytest.approx((0.05, 0.8))}
    assert np.allclose(post["pose"][:3, 3], [0.3, 0.2, 0.4])
    # Pitch 90 deg: the post's axis (its z) along the task frame's x.
    assert np.allclose(post["pose"][:3, 2], [1.0, 0.0, 0.0])
    assert mrr.Catalog.embedded().tasks["back-seat"]["obstacles"] == {}


def test_an_unknown_layout_is_an_assembly_error(catalog):
    with pytest.raises(mrr.AssemblyError) as e:
        catalog.enumerate("nonesuch")
    assert "nonesuch" in str(e.value)
    assert isinstance(e.value, ValueError)


BAD = sorted(p.stem for p in (Path(__file__).resolve().parents[3] / "tests/fixtures/bad").glob("*.yaml"))


@pytest.mark.parametrize("name", BAD)
def test_each_bad_fixture_raises_the_clis_located_message(name, cli, root):
    path = f"tests/fixtures/bad/{name}.yaml"
    code, _, err = cli("--catalog", path, "catalog", "validate")
    assert code == 2
    with pytest.raises(mrr.CatalogError) as e:
        mrr.Catalog.load(root / path)
    # The message is the CLI's (which names the path as given).
    message = str(e.value).replace(str(root / path), path)
    assert err.startswith("error: ")
    assert message == err[len("error: "):].rstrip("\n"), name
    problems = e.value.problems
    assert problems, name
    for p in problems:
        assert p["file"].endswith(f"{name}.yaml") and p["line"] >= 1, p
        assert p["message"]


def test_every_problem_of_several_files_is_one_exception(tmp_path, root):
    mini = (root / "tests/fixtures/good/mini.yaml").read_text()
    two = mini.replace("    mass_kg: 1.5\n", "    mass_kg: -1.5\n").replace(
        "      ratio: 100\n", "      ratio: -100\n"
    )
    (tmp_path / "a.yaml").write_text(two)
    (tmp_path / "b.yaml").write_text("tasks: [unclosed\n")
    with pytest.raises(mrr.CatalogError) as e:
        mrr.Catalog.load(tmp_path)
    fields = {p["field"] for p in e.value.problems}
    assert {"links.tube.mass_kg", "joints.j.harmonic_drive.ratio"} <= fields
    assert len(e.value.problems) == 3
    assert str(e.value).startswith("3 problems in the catalog")
    files = {p["file"].rsplit("/", 1)[-1] for p in e.value.problems}
    assert files == {"a.yaml", "b.yaml"}


def test_a_missing_path_is_a_catalog_error(tmp_path):
    with pytest.raises(mrr.CatalogError) as e:
        mrr.Catalog.load(tmp_path / "nope.yaml")
    assert "nope.yaml" in str(e.value)
    assert e.value.problems[0]["line"] is None


def test_task_points_carry_their_tool_axes_and_tolerances():
    tasks = mrr.Catalog.embedded().tasks
    driven = tasks["back-seat-driven"]
    for name in driven["points"]:
        assert driven["axes"][name] == (0.0, 0.0, -1.0)
        position, angle = driven["tolerances"][name]
        assert abs(position - 5e-4) < 1e-15
        assert abs(angle - math.radians(2)) < 1e-15
    # The thesis's task: positions only, within 0.5 mm.
    assert all(a is None for a in tasks["back-seat"]["axes"].values())
