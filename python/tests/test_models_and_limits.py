"""Mixed hands, normal-force limits, the friction law, unresisted directions and the spec's
warnings, from the array constructor and from specs, against the CLI."""

import math
import warnings

import numpy as np
import pytest

import grasp
from conftest import EXAMPLES, padded


def _cli_solve(cli_json, g, tmp_path):
    """The CLI's `grasp solve --format json` of grasp g (written out as its TOML text)."""
    path = tmp_path / "spec.toml"
    path.write_text(g.to_toml())
    return cli_json("solve", path)


def _mixed_hand():
    return grasp.Grasp(
        "point-cone",
        positions=[[0.0, -0.03, 0.0], [0.02, 0.03, 0.0], [-0.02, 0.03, 0.0]],
        normals=[[0, 1, 0], [0, -1, 0], [0, -1, 0]],
        friction=[0.8, 0.5, 0.5],
        wrench=[0, 0, -1.962, 0, 0, 0],
        torsion=[0.01, np.nan, np.nan],
        models=["soft-linear", None, None],
        names=["thumb", "index", "middle"],
        name="Soft thumb and two point fingertips, 0.2 kg object",
    )


def test_mixed_hand_from_arrays_is_the_example(cli_json):
    g = _mixed_hand()
    example = grasp.Grasp.from_toml(EXAMPLES / "mixed-hand.toml")
    assert g.model == "point-cone"
    assert g.models == example.models == ["soft-linear", "point-cone", "point-cone"]
    assert g.components_per_contact == 4
    np.testing.assert_array_equal(g.torsion, [0.01, np.nan, np.nan])
    np.testing.assert_array_equal(g.torsion, example.torsion)
    assert g.warnings == []
    code, ref = cli_json("solve", EXAMPLES / "mixed-hand.toml")
    assert code == 0
    s = grasp.solve(g)
    assert s.to_dict() == ref
    # A point contact's row has NaN for the torsion it does not have.
    assert s.forces.shape == (3, 4)
    assert np.isnan(s.forces[1:, 3]).all() and not np.isnan(s.forces[0]).any()
    np.testing.assert_array_equal(s.forces, padded([c["force"] for c in ref["contacts"]]))
    np.testing.assert_array_equal(s.torsion_moments, [ref["contacts"][0]["torsion_moment"], np.nan, np.nan])
    assert ref["torsion_axis"] == "inward"


def test_mixed_hand_bounds_match_the_cli(cli_json, tmp_path):
    g = grasp.Grasp(
        "point-cone",
        contacts=[dict(c, name=n) for c, n in zip(
            [{"model": "soft-linear", "position": [0.0, -0.03, 0.0], "normal": [0, 1, 0],
              "friction": 0.8, "torsion": 0.01},
             {"position": [0.02, 0.03, 0.0], "normal": [0, -1, 0], "friction": 0.5},
             {"position": [-0.02, 0.03, 0.0], "normal": [0, -1, 0], "friction": 0.5}],
            ["thumb", "index", "middle"])],
        wrench=[0, 0, -1.962, 0, 0, 0],
        uncertain=[{"parameter": "wrench.force.z", "relative": 0.1},
                   {"parameter": "contact.2.friction", "absolute": 0.05}],
    )
    path = tmp_path / "mixed.toml"
    path.write_text(g.to_toml())
    code, ref = cli_json("bounds", path)
    assert code == 0
    b = grasp.bounds(g)
    assert b.status == "optimal" and b.vertices == ref["vertices"] == 4
    lower = padded([[c["lower"] for c in r["components"]] for r in ref["contacts"]])
    upper = padded([[c["upper"] for c in r["components"]] for r in ref["contacts"]])
    np.testing.assert_array_equal(b.lower, lower)
    np.testing.assert_array_equal(b.upper, upper)
    assert b.lower.shape == (3, 4) and np.isnan(b.lower[1:, 3]).all()
    assert list(b.lower_vertex[1:, 3]) == [-1, -1]
    assert [len(r) for r in b.lower_signs] == [4, 3, 3]
    assert b.lower_signs == [[c["lower_at"]["signs"] for c in r["components"]] for r in ref["contacts"]]
    nominal = ref["nominal"]["contacts"]
    np.testing.assert_array_equal(b.nominal["forces"], padded([c["force"] for c in nominal]))
    np.testing.assert_array_equal(b.nominal["forces_xyz"], [c["force_xyz"] for c in nominal])
    np.testing.assert_array_equal(b.nominal["torsion_moments"], [nominal[0]["torsion_moment"], np.nan, np.nan])
    assert b.to_dict() == ref


def test_parallel_jaw_pinch_is_solved_with_its_unresisted_torque(cli_json):
    g = grasp.Grasp(
        "point-cone",
        positions=[[0.0, -0.04, 0.0], [0.0, 0.04, 0.0]],
        normals=[[0, 1, 0], [0, -1, 0]],
        friction=0.6,
        wrench=[0, 0, -4.905, 0, 0, 0],
        max_normal=20.0,
        names=["left pad", "right pad"],
        name="Parallel-jaw gripper, 0.5 kg box held at its centre of mass",
    )
    np.testing.assert_array_equal(g.max_normal, [20.0, 20.0])
    assert g.min_normal is None
    code, ref = cli_json("solve", EXAMPLES / "parallel-jaw.toml")
    assert code == 0 and ref["status"] == "optimal"
    s = grasp.solve(g)
    assert s.status == "optimal" and s.ok
    assert s.to_dict() == ref
    # docs: p* = m g / mu = 8.175 N; rank W = 5, the torque about the jaw line (y) unresisted.
    assert s.objective == pytest.approx(4.905 / 0.6, abs=1e-8)
    assert "torque about the axis through contact 1" in s.unresisted["description"]
    assert s.unresisted["directions"].shape == (1, 6)
    np.testing.assert_allclose(np.abs(s.unresisted["directions"][0]), [0, 0, 0, 0, 1, 0], atol=1e-12)
    assert s.rank is None and s.unresisted_directions is None
    # The tangential components of 0 within the zero threshold are exactly 0.
    assert s.zero_threshold == ref["zero_threshold"] > 0
    assert s.forces[0, 1] == 0.0 and s.forces_xyz[0, 0] == 0.0


def test_a_pinch_with_a_torque_about_the_jaw_line_is_rank_deficient(cli_json, tmp_path):
    g = grasp.Grasp(
        "point-cone",
        positions=[[0.0, -0.04, 0.0], [0.0, 0.04, 0.0]],
        normals=[[0, 1, 0], [0, -1, 0]],
        friction=0.6,
        wrench=[0, 0, -4.905, 0, 0.05, 0],
    )
    code, ref = _cli_solve(cli_json, g, tmp_path)
    assert code == 1 and ref["status"] == "rank_deficient"
    s = grasp.solve(g)
    assert s.status == "rank_deficient" and s.unresisted is None
    assert s.to_dict() == ref
    np.testing.assert_array_equal(s.load_outside, ref["load_outside"])
    assert abs(s.load_outside[4]) == pytest.approx(0.05, abs=1e-12)


def _limited(force):
    return grasp.Grasp(
        "point-cone",
        positions=[[0.1, -0.1, 0], [-0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]],
        normals=[[0, 1, 0], [0, 1, 0], [0, -1, 0], [0, -1, 0]],
        friction=0.4,
        wrench=[*force, 0, 0, 0],
        min_normal=0.2,
        max_normal=[3.0, 1.0, 3.0, 3.0],
        names=[f"finger {i}" for i in range(1, 5)],
        name="Box grasp with normal-force limits",
    )


def test_force_limits_bind(cli_json):
    g = _limited([0.3, 0.0, -2.0])
    np.testing.assert_array_equal(g.min_normal, [0.2] * 4)
    np.testing.assert_array_equal(g.max_normal, [3.0, 1.0, 3.0, 3.0])
    code, ref = cli_json("solve", EXAMPLES / "force-limits.toml")
    assert code == 0
    s = grasp.solve(g)
    assert s.to_dict() == ref
    # Finger 2 at its limit of 1 N; every finger within [0.2, 3].
    assert s.forces[1, 0] == pytest.approx(1.0, abs=1e-8)
    assert (s.forces[:, 0] >= 0.2 - 1e-9).all() and (s.forces[:, 0] <= 3.0 + 1e-9).all()


def test_force_limits_make_a_grasp_infeasible_and_the_certificate_names_them(cli_json, tmp_path):
    g = _limited([0.3, 0.0, -2.4])
    code, ref = _cli_solve(cli_json, g, tmp_path)
    assert code == 1 and ref["status"] == "infeasible"
    s = grasp.solve(g)
    assert s.status == "infeasible"
    assert s.to_dict() == ref
    assert s.binding_limits == [(0, "max_normal"), (1, "max_normal"), (2, "min_normal"), (3, "min_normal")]
    for i, kind in s.binding_limits:
        assert f'{kind} = ' in s.reason and f'("finger {i + 1}")' in s.reason
    assert [(d["contact"], d["limit"], d["value"]) for d in s.to_dict()["binding_limits"]] == [
        ("finger 1", "max_normal", 3.0), ("finger 2", "max_normal", 1.0),
        ("finger 3", "min_normal", 0.2), ("finger 4", "min_normal", 0.2)]
    # Without the limits the grasp holds: the certificate relies on them.
    free = grasp.solve(grasp.Grasp(g.model, positions=g.positions, normals=g.normals,
                                   friction=g.friction, wrench=g.wrench))
    assert free.ok and free.binding_limits is None
    assert grasp.solve(_limited([0.3, 0.0, -2.0])).binding_limits is None


def test_nan_limits_are_no_limit_and_round_trip():
    g = _limited([0.3, 0.0, -2.0])
    h = grasp.Grasp(g.model, positions=g.positions, normals=g.normals, friction=g.friction,
                    wrench=g.wrench, max_normal=[np.nan, 1.0, np.nan, np.nan])
    np.testing.assert_array_equal(h.max_normal, [np.nan, 1.0, np.nan, np.nan])
    assert h.to_toml().count("max_normal") == 1
    again = grasp.Grasp(h.model, positions=h.positions, normals=h.normals, friction=h.friction,
                        wrench=h.wrench, max_normal=h.max_normal)
    assert again.to_toml() == h.to_toml()


def test_limit_keys_are_validated():
    with pytest.raises(grasp.SpecError, match="min_normal"):
        _limited_with(min_normal=-1.0)
    with pytest.raises(grasp.SpecError, match="max_normal"):
        _limited_with(max_normal=[1.0, 2.0, 3.0])
    with pytest.raises(grasp.SpecError, match="models"):
        _limited_with(models=["point-cone"])
    with pytest.raises(grasp.SpecError):
        _limited_with(models=["no-such-model", None])


def _limited_with(**kw):
    return grasp.Grasp("point-cone", positions=[[0, -0.1, 0], [0, 0.1, 0]],
                       normals=[[0, 1, 0], [0, -1, 0]], friction=0.5,
                       wrench=[0, 0, -1, 0, 0, 0], **kw)


def test_friction_law_coulomb_matches_the_cli(cli_json, tmp_path):
    kw = dict(positions=[[0, -0.1, 0], [0, 0.1, 0]], normals=[[0, 1, 0], [0, -1, 0]],
              friction=0.5, torsion=0.01, wrench=[0, 0, -1, 0, 0, 0])
    g = grasp.Grasp("soft-elliptic", friction_law="coulomb", **kw)
    assert g.friction_law == "coulomb" and g.warnings == []
    assert 'friction_law = "coulomb"' in g.to_toml()
    # The coefficients as given (the model uses their squares).
    np.testing.assert_array_equal(g.friction, [0.5, 0.5])
    np.testing.assert_array_equal(g.torsion, [0.01, 0.01])
    code, ref = _cli_solve(cli_json, g, tmp_path)
    assert code == 0
    s = grasp.solve(g)
    assert s.to_dict() == ref
    # Coulomb: tangential force <= 0.5 x normal force, so two fingers carrying 1 N need
    # 2 x 0.5 / 0.5 = 2 N of squeeze in all.
    assert s.objective == pytest.approx(2.0, abs=1e-7)
    thesis = grasp.solve(grasp.Grasp("soft-elliptic", friction_law="thesis", **kw))
    assert thesis.objective == pytest.approx(1.0 / math.sqrt(0.5), abs=1e-7)


def test_spec_warnings_are_the_clis(cli, tmp_path):
    kw = dict(positions=[[0, -0.1, 0], [0, 0.1, 0]], normals=[[0, 1, 0], [0, -1, 0]],
              friction=0.5, torsion=0.01, wrench=[0, 0, -1, 0, 0, 0])
    with pytest.warns(UserWarning, match="friction_law"):
        g = grasp.Grasp("soft-elliptic", **kw)
    assert len(g.warnings) == 1 and "friction_law" in g.warnings[0]
    path = tmp_path / "spec.toml"
    path.write_text(g.to_toml())
    _, _, err = cli("solve", path)
    assert err.splitlines()[0] == f"{path}: warning: {g.warnings[0]}"
    with pytest.warns(UserWarning) as record:
        h = grasp.Grasp.from_toml(path)
    assert [str(w.message) for w in record] == [f"{path}: {w}" for w in h.warnings]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert grasp.Grasp("soft-elliptic", friction_law="thesis", **kw).warnings == []


def test_tilt_and_the_new_uncertain_parameters_reach_bounds(cli_json, tmp_path):
    g = grasp.Grasp(
        "point-cone",
        contacts=[{"position": [0, -0.1, 0], "normal": [0, 1, 0], "tilt": [0.05, 0.0]},
                  {"position": [0, 0.1, 0], "normal": [0, -1, 0]}],
        friction=None,
        defaults={"friction": 0.5, "max_normal": 10.0},
        wrench=[0, 0, -1, 0, 0, 0.001],
        uncertain=[{"parameter": "contact.1.normal", "absolute": 0.02},
                   {"parameter": "contact.2.max_normal", "interval": [8.0, 12.0]}],
    )
    assert "tilt" in g.to_toml()
    path = tmp_path / "tilted.toml"
    path.write_text(g.to_toml())
    code, ref = cli_json("bounds", path)
    b = grasp.bounds(g)
    assert b.vertices == ref["vertices"] == 8
    assert b.parameters == ref["parameters"]
    assert b.to_dict() == ref
    if b.lower is not None:
        lower = padded([[c["lower"] for c in r["components"]] for r in ref["contacts"]])
        np.testing.assert_array_equal(b.lower, lower)
