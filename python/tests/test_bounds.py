"""grasp.bounds against the CLI's `grasp bounds --format json`."""

import numpy as np
import pytest

import grasp
from conftest import EXAMPLES, padded


def _components(ref, key="contacts"):
    rows = ref[key]
    lower = padded([[c["lower"] for c in r["components"]] for r in rows])
    upper = padded([[c["upper"] for c in r["components"]] for r in rows])
    if "signs" not in rows[0]["components"][0]["lower_at"]:
        return lower, upper  # sample bounds: attained at samples, not vertices
    lower_signs = [[c["lower_at"]["signs"] for c in r["components"]] for r in rows]
    upper_signs = [[c["upper_at"]["signs"] for c in r["components"]] for r in rows]
    lower_vertex = np.nan_to_num(padded([[c["lower_at"]["vertex"] for c in r["components"]] for r in rows]), nan=-1)
    upper_vertex = np.nan_to_num(padded([[c["upper_at"]["vertex"] for c in r["components"]] for r in rows]), nan=-1)
    return lower, upper, lower_signs, upper_signs, lower_vertex, upper_vertex


def _check_against(b, ref):
    assert b.vertices == ref["vertices"]
    assert b.feasible_vertices == ref["feasible_vertices"]
    assert b.infeasible_vertices == ref["infeasible_vertices"]
    assert b.unconverged_vertices == ref["unconverged_vertices"]
    assert b.bounds_over == ref["bounds_over"]
    assert b.model == ref["model"] and b.name == ref["name"]
    lower, upper, lower_signs, upper_signs, lower_vertex, upper_vertex = _components(ref)
    np.testing.assert_array_equal(b.lower, lower)
    np.testing.assert_array_equal(b.upper, upper)
    assert b.lower_signs == lower_signs and b.upper_signs == upper_signs
    np.testing.assert_array_equal(b.lower_vertex, lower_vertex)
    np.testing.assert_array_equal(b.upper_vertex, upper_vertex)
    assert b.objective["lower"] == ref["objective"]["lower"]
    assert b.objective["upper"] == ref["objective"]["upper"]
    assert b.objective["lower_at"] == ref["objective"]["lower_at"]
    assert b.objective["upper_at"] == ref["objective"]["upper_at"]
    assert b.objective_bounds == (ref["objective"]["lower"], ref["objective"]["upper"])
    assert b.parameters == ref["parameters"]
    assert b.nominal["status"] == ref["nominal"]["status"]
    assert b.nominal["objective"] == ref["nominal"]["objective"]
    contacts = ref["nominal"]["contacts"]
    np.testing.assert_array_equal(b.nominal["forces"], padded([c["force"] for c in contacts]))
    np.testing.assert_array_equal(b.nominal["forces_xyz"], [c["force_xyz"] for c in contacts])
    if any("torsion_moment" in c for c in contacts):
        np.testing.assert_array_equal(
            b.nominal["torsion_moments"], [c.get("torsion_moment", np.nan) for c in contacts])
    else:
        assert "torsion_moments" not in b.nominal
    assert b.work == ref["work"]
    # Every field: the CLI's JSON.
    assert b.to_dict() == ref


@pytest.mark.parametrize("name", ["thesis-table-4-1.toml", "thesis-table-3-1.toml"])
def test_table_matches_the_cli(name, cli_json):
    path = EXAMPLES / name
    code, ref = cli_json("bounds", path)
    assert code == 0
    b = grasp.bounds(grasp.Grasp.from_toml(path))
    assert b.status == "optimal"
    _check_against(b, ref)
    assert grasp.BOUNDS_TOL == 1e-11
    assert b.lower.shape == (4, 4 if "4-" in name else 3)
    assert b.face_lower is None and b.samples is None


def test_thesis_table_4_1_reference_values():
    b = grasp.bounds(grasp.Grasp.from_toml(EXAMPLES / "thesis-table-4-1.toml"))
    # README: p* over the vertices [5.9217488, 6.9601565] at --++ and +--+; finger 1's
    # normal force in [2.460874, 2.980078].
    assert b.objective["lower"] == pytest.approx(5.9217488, abs=1e-7)
    assert b.objective["upper"] == pytest.approx(6.9601565, abs=1e-7)
    assert b.objective["lower_at"]["signs"] == "--++"
    assert b.objective["upper_at"]["signs"] == "+--+"
    assert b.lower[0, 0] == pytest.approx(2.460874, abs=1e-6)
    assert b.upper[0, 0] == pytest.approx(2.980078, abs=1e-6)


def test_face_and_samples_match_the_cli(cli_json):
    path = EXAMPLES / "thesis-table-3-1.toml"
    code, ref = cli_json("bounds", path, "--face", "--samples", "6", "--seed", "3")
    b = grasp.bounds(grasp.Grasp.from_toml(path), face=True, samples=6, seed=3)
    _check_against(b, ref)
    face_lower, face_upper, *_ = _components(ref["face"])
    np.testing.assert_array_equal(b.face_lower, face_lower)
    np.testing.assert_array_equal(b.face_upper, face_upper)
    s, rs = b.samples, ref["samples"]
    assert (s["count"], s["seed"], s["optimal"]) == (rs["count"], rs["seed"], rs["optimal"])
    sample_lower, sample_upper, *_ = _components(rs["bounds"])
    np.testing.assert_array_equal(s["lower"], sample_lower)
    np.testing.assert_array_equal(s["upper"], sample_upper)
    assert len(s["beyond_vertex_bounds"]) == len(rs["beyond_vertex_bounds"])
    np.testing.assert_array_equal(s["widened_lower"], [[c["lower"] for c in r] for r in rs["widened"]["contacts"]])


def test_uncertain_argument_adds_to_the_grasp(cli_json):
    table = grasp.Grasp.from_toml(EXAMPLES / "thesis-table-4-1.toml")
    entries = [{k: v for k, v in u.items() if k not in ("lower", "upper")} for u in table.uncertain]
    assert len(entries) == 4
    text = table.to_toml()
    bare = grasp.Grasp.from_toml(text[: text.index("[[uncertain]]")])
    assert bare.uncertain == []
    added = grasp.bounds(bare, uncertain=entries)
    whole = grasp.bounds(table)
    np.testing.assert_array_equal(added.lower, whole.lower)
    np.testing.assert_array_equal(added.upper, whole.upper)
    assert added.lower_signs == whole.lower_signs
    # Added after the grasp's own entries: one more parameter, twice the vertices.
    more = grasp.bounds(table, uncertain=[{"parameter": "wrench.force.z", "relative": 0.05}])
    assert more.vertices == 2 * whole.vertices == 32
    assert more.parameters[-1]["parameter"] == "wrench.force.z"


def test_threads_do_not_change_the_result():
    g = grasp.Grasp.from_toml(EXAMPLES / "thesis-table-4-1.toml")
    serial = grasp.bounds(g, threads=1, chunk=4)
    parallel = grasp.bounds(g, threads=2, chunk=4)
    np.testing.assert_array_equal(serial.lower, parallel.lower)
    np.testing.assert_array_equal(serial.upper_vertex, parallel.upper_vertex)
    assert serial.work == parallel.work


def test_infeasible_vertices_are_counted(tmp_path, cli_json):
    floor = grasp.Grasp.from_toml(EXAMPLES / "infeasible-floor.toml")
    box = [{"parameter": "wrench.force.z", "interval": [-1.0, 1.0]}]
    b = grasp.bounds(floor, uncertain=box)
    # Pushed onto the floor (z = -1) the grasp holds; pulled off it (z = +1, also the
    # nominal value) it cannot.
    assert (b.vertices, b.feasible_vertices, b.infeasible_vertices) == (2, 1, 1)
    assert b.status == "infeasible"
    assert b.nominal["status"] == "infeasible"
    assert b.infeasible[0]["signs"] == "+" and b.infeasible[0]["values"] == [1.0]
    assert b.lower_signs == [["-"] * 3] * 4
    np.testing.assert_allclose(b.lower[:, 0].sum(), 1.0, atol=1e-9)
    spec = tmp_path / "floor-box.toml"
    text = floor.to_toml() + '\n[[uncertain]]\nparameter = "wrench.force.z"\ninterval = [-1.0, 1.0]\n'
    spec.write_text(text)
    code, ref = cli_json("bounds", spec)
    assert code == 1
    assert b.bounds_over == ref["bounds_over"]
    assert b.infeasible[0]["reason"] == ref["infeasible"][0]["reason"]
    lower, upper, *_ = _components(ref)
    np.testing.assert_array_equal(b.lower, lower)
    np.testing.assert_array_equal(b.upper, upper)


def test_no_feasible_vertex_gives_no_bounds():
    floor = grasp.Grasp.from_toml(EXAMPLES / "infeasible-floor.toml")
    b = grasp.bounds(floor, uncertain=[{"parameter": "wrench.force.z", "interval": [0.5, 1.0]}])
    assert b.feasible_vertices == 0 and b.infeasible_vertices == 2
    assert b.lower is None and b.upper is None and b.objective is None
    assert b.objective_bounds is None
    assert b.bounds_over.startswith("no vertex")


def test_bad_uncertain_entries_raise_spec_error():
    g = grasp.Grasp.from_toml(EXAMPLES / "thesis-lp.toml")
    with pytest.raises(grasp.SpecError, match="unknown field `relativ`"):
        grasp.bounds(g, uncertain=[{"parameter": "contact.1.friction", "relativ": 0.1}])
    with pytest.raises(grasp.SpecError, match="lo <= hi"):
        grasp.bounds(g, uncertain=[{"parameter": "contact.1.friction", "interval": [0.5, 0.3]}])
    with pytest.raises(grasp.SpecError, match="a list of dicts"):
        grasp.bounds(g, uncertain=3)


UNCERTAIN_EXAMPLES = sorted(p for p in EXAMPLES.glob("*.toml") if "[[uncertain]]" in p.read_text())


@pytest.mark.parametrize("path", UNCERTAIN_EXAMPLES, ids=lambda p: p.name)
def test_every_example_with_uncertain_entries_matches_the_cli(path, cli_json):
    code, ref = cli_json("bounds", path)
    b = grasp.bounds(grasp.Grasp.from_toml(path))
    assert b.to_dict() == ref
    assert (code == 0) == (b.status == "optimal")


def test_infeasible_vertices_and_samples_match_the_cli(cli_json, tmp_path):
    # Force limits that some vertices of the load's interval exceed (examples/force-limits.toml
    # is infeasible at force z = -2.4).
    text = (EXAMPLES / "force-limits.toml").read_text()
    text += '\n[[uncertain]]\nparameter = "wrench.force.z"\ninterval = [-2.6, -1.8]\n'
    text += '\n[[uncertain]]\nparameter = "contact.2.max_normal"\nabsolute = 0.2\n'
    path = tmp_path / "limits.toml"
    path.write_text(text)
    code, ref = cli_json("bounds", path, "--samples", "20", "--seed", "5")
    b = grasp.bounds(grasp.Grasp.from_toml(path), samples=20, seed=5)
    assert b.status == "infeasible" and code != 0
    assert 0 < b.infeasible_vertices < b.vertices
    assert b.to_dict() == ref
    assert [v["reason"] for v in b.infeasible] == [v["reason"] for v in ref["infeasible"]]
    # to_dict() is a fresh copy each call.
    d = b.to_dict()
    d["parameters"].clear()
    assert b.to_dict() == ref and b.parameters == ref["parameters"]
