"""Bad input raises grasp.SpecError with the CLI's message; bad options raise ValueError."""

import numpy as np
import pytest

import grasp
from conftest import BAD_SPECS, EXAMPLES

# `grasp bounds` (and grasp.bounds) take any number of [[uncertain]] entries, with a limit on
# the vertices instead: these two are tested apart (tests/bad_input.rs does the same).
SWEEP_SIZE = {"vertices-2-21.toml", "vertices-2-40.toml"}
BAD = sorted(p for p in BAD_SPECS.iterdir() if p.is_file() and p.name not in SWEEP_SIZE)


def test_catalogue_exists():
    assert len(BAD) > 50


def test_spec_error_is_a_value_error():
    assert issubclass(grasp.SpecError, ValueError)


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.name)
def test_bad_spec_gets_the_cli_message(path, cli):
    code, out, err = cli("bounds", path)
    assert code == 2 and out == ""
    with pytest.raises(grasp.SpecError) as e:
        # A sweep (any number of [[uncertain]] entries) checks what `grasp bounds` checks.
        grasp.bounds(grasp.Grasp.from_toml(path))
    message = str(e.value)
    assert err.startswith("grasp: ")
    assert message == err[len("grasp: "):].rstrip("\n"), (message, err)
    assert message.startswith(str(path))
    assert e.value.path == str(path)


def test_vertex_limit():
    many = grasp.Grasp.from_toml(BAD_SPECS / "vertices-2-21.toml")
    assert len(many.uncertain) == 21
    with pytest.raises(ValueError, match=r"2\^21 = 2097152 vertices, more than max_vertices"):
        grasp.bounds(many, max_vertices=1 << 20)
    with pytest.raises(ValueError, match=r"40 uncertain parameters give 2\^40 = 1099511627776 vertices"):
        grasp.bounds(grasp.Grasp.from_toml(BAD_SPECS / "vertices-2-40.toml"))


def test_toml_error_has_line_and_column():
    with pytest.raises(grasp.SpecError) as e:
        grasp.Grasp.from_toml(BAD_SPECS / "not-toml.toml")
    assert "TOML parse error at line 2, column 6" in str(e.value)
    assert (e.value.line, e.value.column) == (2, 6)
    with pytest.raises(grasp.SpecError) as e:
        grasp.Grasp.from_toml('model = "point-cone"\nfriction = 1\n')
    assert "line 2, column 1" in str(e.value) and "unknown field `friction`" in str(e.value)
    assert (e.value.path, e.value.line, e.value.column) == (None, 2, 1)


def test_column_counts_characters():
    text = 'name = "Greifer für Würfel" x\n'
    with pytest.raises(grasp.SpecError) as e:
        grasp.Grasp.from_toml(text)
    where = f"line {e.value.line}, column {e.value.column}"
    assert where in str(e.value), (where, str(e.value))
    assert e.value.line == 1 and e.value.column == 29  # characters, not bytes (31)


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="cannot read"):
        grasp.Grasp.from_toml("no-such-spec.toml")


GOOD = dict(
    model="point-cone",
    positions=[[-0.1, -0.02, 0], [0.1, 0.02, 0]],
    normals=[[0, 1, 0], [0, -1, 0]],
    friction=0.5,
    wrench=[0, 0, -1, 0, 0, 0],
)


@pytest.mark.parametrize(
    "change, fragment",
    [
        (dict(friction=-0.4), "friction = -0.4: must be > 0"),
        (dict(friction=[0.5, 0.5, 0.5]), "friction: an array of shape (2) is expected"),
        (dict(positions=[[0, 0, 0, 0], [1, 1, 1, 1]]), "positions: an array of shape (m, 3)"),
        (dict(normals=[[0, 1, 0]]), "normals: an array of shape (2, 3)"),
        (dict(normals=[[0, 0, 0], [0, -1, 0]]), "normal"),
        (dict(wrench=[0, 0, -1]), "wrench: an array of shape (6)"),
        (dict(wrench=[0, 0, float("nan"), 0, 0, 0]), "finite"),
        (dict(model="point-pyramids"), "unknown variant `point-pyramids`"),
        (dict(torsion_axis="sideways"), "unknown variant `sideways`"),
        (dict(contacts=[{"frction": 1}, {}]), "unknown field `frction`"),
        (dict(contacts=[{}]), "contacts: 1 dicts for 2 contacts"),
        (dict(positions=None), "positions and normals go together"),
        (dict(tangents=np.zeros((2, 2, 3))), "tangent"),
        (dict(uncertain=[{"parameter": "contact.3.friction", "relative": 0.1}]), "contact 3 does not exist"),
        (dict(names=["a"]), "names: 1 names for 2 contacts"),
        (dict(positions="abc"), "positions"),
    ],
)
def test_bad_arrays_raise_spec_error(change, fragment):
    kwargs = {**GOOD, **change}
    with pytest.raises(grasp.SpecError) as e:
        grasp.Grasp(**kwargs)
    assert fragment in str(e.value)


def test_soft_model_needs_torsion():
    with pytest.raises(grasp.SpecError, match="torsion"):
        grasp.Grasp(**{**GOOD, "model": "soft-elliptic"})


def test_bad_options_raise_value_error():
    g = grasp.Grasp(**GOOD)
    with pytest.raises(ValueError, match="invalid tol"):
        grasp.solve(g, tol=1e-3)
    with pytest.raises(ValueError, match="formulation"):
        grasp.solve(g, formulation="dense")
    with pytest.raises(ValueError, match="warm_start"):
        grasp.Solver(g, warm_start="sometimes")
    with pytest.raises(TypeError):
        grasp.solve("not a grasp")
    lp = grasp.Grasp.from_toml(EXAMPLES / "thesis-table-3-1.toml")
    sdp = grasp.Grasp.from_toml(EXAMPLES / "thesis-table-4-1.toml")
    assert lp.model == "point-pyramid"
    with pytest.raises(ValueError, match="optimal face of an LP"):
        grasp.bounds(sdp, face=True)
    with pytest.raises(ValueError, match="max_vertices"):
        grasp.bounds(lp, max_vertices=2)
