"""grasp.solve and grasp.Grasp against the CLI's `grasp solve --format json`."""

import pickle

import numpy as np
import pytest

import grasp
from conftest import EXAMPLES, padded

ALL_EXAMPLES = sorted(EXAMPLES.glob("*.toml"))


def test_examples_exist():
    assert len(ALL_EXAMPLES) >= 10


@pytest.mark.parametrize("path", ALL_EXAMPLES, ids=lambda p: p.name)
def test_every_example_matches_the_cli(path, cli_json):
    code, ref = cli_json("solve", path)
    g = grasp.Grasp.from_toml(path)
    s = grasp.solve(g)
    assert s.status == ref["status"]
    assert s.model == ref["model"] == g.model
    if ref["status"] == "optimal":
        assert code == 0
        # The same code path as the CLI: the same numbers.
        assert s.objective == ref["objective"]
        assert s.iterations == ref["iterations"]
        assert s.formulation == ref["formulation"]
        assert s.solver_status == ref["solver_status"]
        forces = padded([c["force"] for c in ref["contacts"]])
        np.testing.assert_array_equal(s.forces, forces)
        assert s.forces.shape == (g.num_contacts, g.components_per_contact)
        np.testing.assert_array_equal(s.forces_xyz, [c["force_xyz"] for c in ref["contacts"]])
        assert s.residuals == ref["residuals"]
        assert s.contact_names == [c["name"] for c in ref["contacts"]]
        assert s.models == [c["model"] for c in ref["contacts"]] == g.models
        assert s.zero_threshold == ref["zero_threshold"]
        if "unresisted" in ref:
            assert s.unresisted["description"] == ref["unresisted"]["description"]
            np.testing.assert_array_equal(s.unresisted["directions"], ref["unresisted"]["directions"])
        else:
            assert s.unresisted is None
    elif ref["status"] == "infeasible":
        assert code == 1
        np.testing.assert_array_equal(s.wrench_direction, ref["wrench_direction"])
        assert s.reason == ref["reason"]
        assert s.objective is None and s.forces is None
    elif ref["status"] == "rank_deficient":
        assert code == 1
        assert s.rank == ref["rank"]
        np.testing.assert_array_equal(s.unresisted_directions, ref["unresisted_directions"])
        np.testing.assert_array_equal(s.wrench_direction, ref["unresisted_directions"][0])
        np.testing.assert_array_equal(s.load_outside, ref["load_outside"])
    # Every field, of every status: the CLI's JSON.
    assert s.to_dict() == ref


def test_thesis_lp_optimum_and_its_reference_value():
    s = grasp.solve(grasp.Grasp.from_toml(EXAMPLES / "thesis-lp.toml"))
    assert s.ok and s.status == "optimal"
    # docs/theory.md §9: p* = 2.5 sqrt(2).
    assert abs(s.objective - 2.5 * np.sqrt(2.0)) < 1e-9
    assert s.forces.dtype == np.float64


def test_thesis_sdp_optimum():
    s = grasp.solve(grasp.Grasp.from_toml(EXAMPLES / "thesis-sdp.toml"))
    # docs/theory.md §10-§11 (README): p* = 6.3964687356.
    assert abs(s.objective - 6.3964687356) < 1e-9
    assert s.forces.shape == (4, 4)


@pytest.mark.parametrize("name", ["thesis-lp.toml", "thesis-sdp.toml", "box-point-cone.toml"])
def test_forces_xyz_balance_the_wrench(name):
    g = grasp.Grasp.from_toml(EXAMPLES / name)
    s = grasp.solve(g)
    f = s.forces_xyz
    assert f.shape == (g.num_contacts, 3)
    expected = s.forces[:, :1] * g.normals + s.forces[:, 1:2] * g.tangents[:, 0] + s.forces[:, 2:3] * g.tangents[:, 1]
    np.testing.assert_allclose(f, expected, rtol=0, atol=1e-15)
    # W c = -f_ext: the contact forces cancel the external force, and with the torsional
    # moments about the normals (soft fingers, s = +1 inward) its torque.
    np.testing.assert_allclose(f.sum(axis=0), -g.wrench[:3], atol=1e-9)
    torque = np.cross(g.positions, f).sum(axis=0)
    if g.components_per_contact == 4:
        sign = 1.0 if g.torsion_axis == "inward" else -1.0
        torque = torque + sign * (s.forces[:, 3:4] * g.normals).sum(axis=0)
    np.testing.assert_allclose(torque, -g.wrench[3:], atol=1e-9)


@pytest.mark.parametrize("formulation", ["reduced", "full-space", "structured"])
def test_formulations_agree(formulation, cli_json):
    path = EXAMPLES / "thesis-sdp.toml"
    _, ref = cli_json("solve", path, "--formulation", formulation)
    s = grasp.solve(grasp.Grasp.from_toml(path), formulation=formulation)
    assert s.formulation == formulation == ref["formulation"]
    assert s.objective == ref["objective"]
    assert abs(s.objective - 6.3964687356) < 1e-8


def test_tolerance_matches_the_cli_option(cli_json):
    path = EXAMPLES / "thesis-sdp.toml"
    _, ref = cli_json("solve", path, "--tol", "1e-7")
    s = grasp.solve(grasp.Grasp.from_toml(path), tol=1e-7)
    assert s.objective == ref["objective"]
    assert s.iterations == ref["iterations"]
    assert grasp.GRASP_TOL == 1e-11


def test_not_converged_is_a_status():
    s = grasp.solve(grasp.Grasp.from_toml(EXAMPLES / "thesis-sdp.toml"), formulation="reduced", max_iter=2)
    assert s.status == "not_converged"
    assert s.solver_status == "max_iterations"
    assert s.objective is None and s.forces is None
    assert "did not converge" in s.reason


def test_arrays_give_the_grasp_of_the_spec():
    ref = grasp.Grasp.from_toml(EXAMPLES / "thesis-sdp.toml")
    g = grasp.Grasp(
        model=ref.model,
        positions=ref.positions,
        normals=ref.normals,
        friction=ref.friction,
        wrench=ref.wrench,
        tangents=ref.tangents,
        torsion=ref.torsion,
        weights=ref.weights,
        names=ref.contact_names,
        name=ref.name,
        torsion_axis=ref.torsion_axis,
        friction_law=ref.friction_law,
    )
    assert grasp.solve(g).to_dict() == grasp.solve(ref).to_dict()
    np.testing.assert_array_equal(g.tangents, ref.tangents)


def test_arrays_accept_lists_scalars_and_defaults():
    g = grasp.Grasp(
        "point-cone",
        positions=[[-0.1, -0.02, 0], [0.1, 0.02, 0]],
        normals=[[0, 1, 0], [0, -1, 0]],
        friction=0.5,
        wrench=[0, 0, -1, 0, 0, 0],
    )
    assert g.num_contacts == len(g) == 2
    assert g.contact_names == ["contact 1", "contact 2"]
    np.testing.assert_array_equal(g.friction, [0.5, 0.5])
    np.testing.assert_array_equal(g.weights, [1.0, 1.0])
    assert g.torsion is None
    # Default tangents are orthonormal with the normal.
    for n, (t1, t2) in zip(g.normals, g.tangents):
        np.testing.assert_allclose([n @ t1, n @ t2, t1 @ t2], 0, atol=1e-15)
        np.testing.assert_allclose([t1 @ t1, t2 @ t2], 1, atol=1e-15)


def test_every_spec_key_is_reachable():
    g = grasp.Grasp(
        "soft-linear",
        margin=0.01,
        name="all keys",
        torsion_axis="outward",
        wrench=np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]),
        defaults={"friction": 0.5, "torsion": 0.3, "weight": 2.0},
        contacts=[
            {"name": "a", "position": [-0.1, -0.02, 0], "normal": [0, 1, 0],
             "tangents": [[1, 0, 0], [0, 0, 1]]},
            {"name": "b", "position": [0.1, 0.02, 0], "normal": [0, -1, 0], "friction": 0.6,
             "torsion": 0.2, "weight": 1.5},
        ],
        uncertain=[{"parameter": "contact.1.position.x", "relative": 0.1},
                   {"parameter": "wrench.force.z", "interval": [-1.1, -0.9]},
                   {"parameter": "contact.2.friction", "absolute": 0.05}],
    )
    text = g.to_toml()
    for key in ["margin", "torsion_axis", "[defaults]", "tangents", "torsion = 0.2", "weight = 1.5",
                "relative", "absolute", "interval", 'name = "all keys"']:
        assert key in text
    again = grasp.Grasp.from_toml(text)
    assert again.to_toml() == text
    np.testing.assert_array_equal(g.friction, [0.5, 0.6])
    np.testing.assert_array_equal(g.torsion, [0.3, 0.2])
    np.testing.assert_array_equal(g.weights, [2.0, 1.5])
    assert g.margin == 0.01 and g.torsion_axis == "outward"
    assert [u["parameter"] for u in g.uncertain] == [
        "contact.1.position.x", "wrench.force.z", "contact.2.friction"]
    assert g.uncertain[0]["lower"] == pytest.approx(-0.11)
    assert g.uncertain[1]["upper"] == -0.9


def test_contact_dicts_override_the_arrays():
    g = grasp.Grasp(
        "point-pyramid",
        positions=[[-0.1, -0.02, 0], [0.1, 0.02, 0]],
        normals=[[0, 1, 0], [0, -1, 0]],
        friction=0.5,
        contacts=[{"name": "left"}, {"name": "right", "friction": 0.7}],
    )
    assert g.contact_names == ["left", "right"]
    np.testing.assert_array_equal(g.friction, [0.5, 0.7])


def test_from_toml_reads_text_paths_and_pathlike(tmp_path):
    text = (EXAMPLES / "thesis-lp.toml").read_text()
    by_text = grasp.Grasp.from_toml(text)
    by_path = grasp.Grasp.from_toml(EXAMPLES / "thesis-lp.toml")
    by_str = grasp.Grasp.from_toml(str(EXAMPLES / "thesis-lp.toml"))
    assert by_text.to_toml() == by_path.to_toml() == by_str.to_toml()
    other = tmp_path / "spec.txt"
    other.write_text(text)
    assert grasp.Grasp.from_toml(str(other)).to_toml() == by_text.to_toml()


def test_properties():
    g = grasp.Grasp.from_toml(EXAMPLES / "thesis-sdp.toml")
    assert g.model == "soft-elliptic"
    assert g.num_contacts == 4 and g.components_per_contact == 4
    assert g.component_names == ("normal", "tangent 1", "tangent 2", "torsion")
    assert g.wrench.shape == (6,) and g.positions.shape == (4, 3)
    assert g.normals.shape == (4, 3) and g.tangents.shape == (4, 2, 3)
    assert g.torsion.shape == (4,)
    assert repr(g) == f"Grasp(model='soft-elliptic', contacts=4, name='{g.name}')"
    s = grasp.solve(g)
    assert repr(s).startswith("Solution(status='optimal', objective=6.39646873")


def test_pickle_round_trip():
    g = grasp.Grasp.from_toml(EXAMPLES / "thesis-table-4-1.toml")
    h = pickle.loads(pickle.dumps(g))
    assert h.to_toml() == g.to_toml()
    assert grasp.solve(h).objective == grasp.solve(g).objective
