"""grasp.Solver: the same answers as grasp.solve, new data per call, warm starts, threads."""

import threading

import numpy as np
import pytest

import grasp
from conftest import EXAMPLES

LP = EXAMPLES / "thesis-lp.toml"
SDP = EXAMPLES / "thesis-sdp.toml"


def _with(path, **arrays):
    """The grasp of `path` with some arrays replaced (a fresh Grasp from arrays)."""
    g = grasp.Grasp.from_toml(path)
    kwargs = dict(model=g.model, positions=g.positions, normals=g.normals, friction=g.friction,
                  wrench=g.wrench, tangents=g.tangents, torsion=g.torsion, weights=g.weights,
                  names=g.contact_names, name=g.name, torsion_axis=g.torsion_axis,
                  friction_law=g.friction_law, models=g.models, max_normal=g.max_normal,
                  min_normal=g.min_normal)
    kwargs.update(arrays)
    if "normals" in arrays and "tangents" not in arrays:
        kwargs["tangents"] = None
    return grasp.Grasp(**kwargs)


def _wrenches(n, seed=0):
    rng = np.random.default_rng(seed)
    base = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    return [base + 0.05 * rng.standard_normal(6) for _ in range(n)]


def test_cold_lp_solves_equal_grasp_solve_bit_for_bit():
    solver = grasp.Solver(grasp.Grasp.from_toml(LP))
    assert not solver.warm_start
    for w in _wrenches(5):
        s = solver.solve(wrench=w)
        ref = grasp.solve(_with(LP, wrench=w))
        assert s.start == "cold"
        assert s.to_dict() == ref.to_dict()
    np.testing.assert_array_equal(solver.wrench, w)


def test_no_arguments_solves_the_kept_grasp():
    g = grasp.Grasp.from_toml(LP)
    s = grasp.Solver(g).solve()
    assert s.objective == grasp.solve(g).objective


def test_sdp_solves_are_warm_started_and_agree():
    solver = grasp.Solver(grasp.Grasp.from_toml(SDP))
    assert solver.warm_start
    w0 = grasp.Grasp.from_toml(SDP).wrench
    starts = []
    for i in range(6):
        w = w0 * (1.0 + 0.01 * i)
        s = solver.solve(wrench=w)
        ref = grasp.solve(_with(SDP, wrench=w))
        starts.append(s.start)
        assert s.status == "optimal"
        # Scaling the wrench scales the optimum (the friction constraints are cones).
        assert s.objective == pytest.approx(6.3964687356 * (1.0 + 0.01 * i), rel=1e-8)
        assert s.objective == pytest.approx(ref.objective, rel=1e-8)
        np.testing.assert_allclose(s.forces[:, :3], ref.forces[:, :3], atol=1e-6)
        # The torsion split of fingers 1 and 3 is determined only to about the square root
        # of the gap at this degenerate optimum (README).
        np.testing.assert_allclose(s.forces[:, 3], ref.forces[:, 3], atol=1e-4)
    assert starts[0] == "cold" and "warm" in starts[1:]
    solver.reset()
    assert solver.solve(wrench=w0).start == "cold"


def test_warm_start_off_gives_the_cold_answers():
    solver = grasp.Solver(grasp.Grasp.from_toml(SDP), warm_start=False)
    w = grasp.Grasp.from_toml(SDP).wrench * 1.1
    assert solver.solve(wrench=w).to_dict() == grasp.solve(_with(SDP, wrench=w)).to_dict()


def test_positions_and_normals_update():
    g = grasp.Grasp.from_toml(LP)
    solver = grasp.Solver(g)
    p = g.positions.copy()
    p[:, 0] *= 1.1
    s = solver.solve(positions=p)
    assert s.to_dict() == grasp.solve(_with(LP, positions=p)).to_dict()
    # New normals get default tangents.
    n = g.normals.copy()
    n[0] = [0.0, np.cos(0.1), np.sin(0.1)]
    s = solver.solve(normals=n)
    ref = _with(LP, positions=p, normals=n)
    assert s.to_dict() == grasp.solve(ref).to_dict()
    np.testing.assert_allclose(s.forces_xyz.sum(axis=0), -g.wrench[:3], atol=1e-9)


def test_bad_data_raise_and_are_not_kept():
    g = grasp.Grasp.from_toml(LP)
    solver = grasp.Solver(g)
    with pytest.raises(grasp.SpecError, match=r"wrench: an array of shape \(6\)"):
        solver.solve(wrench=[1, 2, 3])
    with pytest.raises(grasp.SpecError, match="normals"):
        solver.solve(normals=np.zeros((3, 3)))
    with pytest.raises(grasp.SpecError, match="normal"):
        solver.solve(normals=np.zeros((4, 3)), wrench=[0, 0, -5, 0, 0, 0])
    with pytest.raises(grasp.SpecError, match="finite"):
        solver.solve(wrench=[0, 0, np.nan, 0, 0, 0])
    # The last good data are still there.
    s = solver.solve()
    assert s.objective == grasp.solve(g).objective
    np.testing.assert_array_equal(solver.wrench, g.wrench)


def test_infeasible_and_rank_deficient_are_statuses():
    g = grasp.Grasp.from_toml(LP)
    solver = grasp.Solver(g)
    # Pulling the object out between the fingers (+y on y-facing contacts pushes no harder)...
    s = solver.solve(wrench=[0, 0, -50, 0, 0, 0])
    assert s.status == "optimal"
    s = grasp.Solver(grasp.Grasp.from_toml(EXAMPLES / "infeasible-floor.toml")).solve()
    assert s.status == "infeasible" and s.wrench_direction.shape == (6,)
    s = grasp.Solver(grasp.Grasp.from_toml(EXAMPLES / "rank-deficient-two-fingers.toml")).solve()
    assert s.status == "rank_deficient" and s.rank == 5


def _expected(path, wrenches):
    return [grasp.solve(_with(path, wrench=w)).to_dict() for w in wrenches]


@pytest.mark.parametrize("path", [LP, SDP], ids=["lp", "sdp"])
def test_threads_with_their_own_solvers(path):
    wrenches = _wrenches(12, seed=1)
    expected = _expected(path, wrenches)
    results = {}
    errors = []

    def work(t):
        try:
            solver = grasp.Solver(grasp.Grasp.from_toml(path), warm_start=False)
            results[t] = [solver.solve(wrench=w).to_dict() for w in wrenches]
        except Exception as e:  # reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(t,)) for t in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for t in range(4):
        assert results[t] == expected


def test_threads_calling_grasp_solve_and_sharing_a_solver():
    wrenches = _wrenches(8, seed=2)
    grasps = [_with(LP, wrench=w) for w in wrenches]
    expected = [grasp.solve(g).to_dict() for g in grasps]
    shared = grasp.Solver(grasp.Grasp.from_toml(LP))
    out = {"solve": [], "shared": []}
    lock = threading.Lock()

    def by_function():
        r = [grasp.solve(g).to_dict() for g in grasps]
        with lock:
            out["solve"].append(r)

    def by_shared_solver():
        # One Solver answers one call at a time; the kept wrench is the one passed.
        r = [shared.solve(wrench=w).to_dict() for w in wrenches]
        with lock:
            out["shared"].append(r)

    threads = [threading.Thread(target=f) for f in [by_function, by_shared_solver] * 3]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(out["solve"]) == 3 and len(out["shared"]) == 3
    for r in out["solve"] + out["shared"]:
        assert r == expected


def test_solve_releases_the_gil():
    # The main thread counts while a worker is inside one long call (1000 interior samples,
    # about 0.1 s): it can count only if the call released the GIL.
    g = grasp.Grasp.from_toml(EXAMPLES / "thesis-table-4-1.toml")
    ticks = [0]
    window = {}
    done = threading.Event()

    def work():
        window["before"] = ticks[0]
        b = grasp.bounds(g, samples=1000, threads=1)
        window["after"] = ticks[0]
        window["ok"] = b.samples["optimal"]
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks[0] += 1
    t.join()
    assert window["ok"] == 1000
    assert window["after"] - window["before"] > 1000
