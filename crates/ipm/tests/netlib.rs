//! Netlib LP instances (tests/data/netlib, D. M. Gay's lp/data collection; see its README.md).
//!
//! Reference values come from `tests/data/netlib/optima.tsv`, column
//! `optimal_value_netlib_readme` (the Netlib readme's optimal values, all minima).
//!
//! * `mps_conversion_matches_clarabel_*` check the MPS reader and `MpsProblem::to_conic`
//!   independently of our solver: the converted problem is solved by Clarabel and
//!   `q'x + offset` must match the Netlib value, with `x` feasible for the rows and bounds
//!   as read from the file.
//! * `solver_*` are the acceptance tests of `ipm::solve` on the same problems.
use std::collections::HashMap;
use std::path::PathBuf;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use ipm::io::mps::{MpsProblem, read_mps};
use ipm::{ConeKind, ConicProblem, Settings, Status};

mod common;

fn data_dir() -> PathBuf {
    common::data_dir("netlib")
}

/// The row of `optima.tsv` for `name`, as (column header → value).
fn optima_row(name: &str) -> HashMap<String, String> {
    common::optima_row("netlib", name)
}

/// The Netlib readme's optimal value for `name` (from optima.tsv).
fn netlib_optimum(name: &str) -> f64 {
    optima_row(name)["optimal_value_netlib_readme"]
        .parse()
        .unwrap()
}

fn load(name: &str) -> MpsProblem {
    read_mps(&data_dir().join(format!("{name}.mps"))).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[track_caller]
fn assert_rel_close(got: f64, want: f64, rtol: f64, what: &str) {
    let err = (got - want).abs() / want.abs().max(1.0);
    assert!(
        err <= rtol,
        "{what}: got {got:.10e}, want {want:.10e} (rel. error {err:.2e} > {rtol:.0e})"
    );
}

/// Checks `x` against the rows and bounds exactly as read from the MPS file (not through
/// `to_conic`), to a tolerance relative to the size of each row.
#[track_caller]
fn assert_mps_feasible(p: &MpsProblem, x: &[f64], tol: f64, what: &str) {
    assert_eq!(x.len(), p.columns.len(), "{what}: x length");
    let mut act = vec![0.0; p.rows.len()];
    let mut size = vec![0.0f64; p.rows.len()];
    for (col, &xj) in p.columns.iter().zip(x) {
        for &(i, v) in &col.entries {
            act[i] += v * xj;
            size[i] = size[i].max((v * xj).abs());
        }
    }
    for (i, row) in p.rows.iter().enumerate() {
        let (lo, hi) = row.bounds();
        let t = tol * (1.0 + size[i].max(row.rhs.abs()));
        assert!(
            act[i] >= lo - t && act[i] <= hi + t,
            "{what}: row {} = {} not in [{lo}, {hi}]",
            row.name,
            act[i]
        );
    }
    for (col, &xj) in p.columns.iter().zip(x) {
        let t = tol * (1.0 + xj.abs());
        assert!(
            xj >= col.lower - t && xj <= col.upper + t,
            "{what}: column {} = {xj} not in [{}, {}]",
            col.name,
            col.lower,
            col.upper
        );
    }
}

/// Solves a `ConicProblem` with only Zero/NonNeg blocks by Clarabel (`P = 0`; Clarabel's
/// `A x + s = b, s ∈ K` is our form). Returns Clarabel's status and `x`.
fn solve_with_clarabel(p: &ConicProblem) -> (SolverStatus, Vec<f64>) {
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    for blk in &p.blocks {
        let offset = b.len();
        for e in &blk.a {
            rows.push(offset + e.row);
            cols.push(e.var);
            vals.push(e.val);
        }
        b.extend_from_slice(&blk.b);
        cones.push(match blk.kind {
            ConeKind::Zero => ZeroConeT(blk.dim),
            ConeKind::NonNeg => NonnegativeConeT(blk.dim),
            ConeKind::Soc => SecondOrderConeT(blk.dim),
            ConeKind::Psd => panic!("solve_with_clarabel handles Zero, NonNeg and Soc blocks only"),
        });
    }
    let a = CscMatrix::new_from_triplets(b.len(), p.n, rows, cols, vals);
    let pmat = CscMatrix::<f64>::zeros((p.n, p.n));
    let settings = DefaultSettings::<f64> {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&pmat, &p.q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    (solver.solution.status, solver.solution.x.clone())
}

fn check_conversion_with_clarabel(name: &str) {
    let p = load(name);
    let cp = p.to_conic();
    cp.validate().unwrap();
    let (status, x) = solve_with_clarabel(&cp);
    assert_eq!(status, SolverStatus::Solved, "{name}: Clarabel status");
    let obj = dot(&cp.q, &x) + p.objective_offset();
    assert_rel_close(
        obj,
        netlib_optimum(name),
        1e-6,
        &format!("{name} via Clarabel"),
    );
    assert_mps_feasible(&p, &x, 1e-6, &format!("{name} via Clarabel"));
}

fn check_our_solver(name: &str) {
    let p = load(name);
    let sol = ipm::solve(&p.to_conic(), &Settings::default()).unwrap();
    assert_eq!(
        sol.status,
        Status::Optimal,
        "{name}: status ({:?})",
        sol.info
    );
    let obj = sol.info.primal_objective + p.objective_offset();
    assert_rel_close(obj, netlib_optimum(name), 1e-6, name);
    assert_mps_feasible(&p, &sol.x, 1e-6, name);
}

#[test]
fn mps_conversion_matches_clarabel_afiro() {
    check_conversion_with_clarabel("afiro");
}

#[test]
fn mps_conversion_matches_clarabel_sc50a() {
    check_conversion_with_clarabel("sc50a");
}

#[test]
fn mps_conversion_matches_clarabel_sc50b() {
    check_conversion_with_clarabel("sc50b");
}

#[test]
fn mps_conversion_matches_clarabel_adlittle() {
    check_conversion_with_clarabel("adlittle");
}

#[test]
fn mps_conversion_matches_clarabel_blend() {
    check_conversion_with_clarabel("blend");
}

#[test]
fn mps_conversion_matches_clarabel_kb2() {
    check_conversion_with_clarabel("kb2");
}

#[test]
fn mps_conversion_matches_clarabel_share2b() {
    check_conversion_with_clarabel("share2b");
}

#[test]
fn mps_conversion_matches_clarabel_inline_offset_ranges_bounds() {
    // min x + 2y + 3 (objective constant via RHS on the objective row)
    // s.t. 1 ≤ x + y ≤ 4 (E row with range 3), y − x ≥ −1 (G), y ≤ 5, x ∈ [−2, 10]; the
    // optimum is x = 1, y = 0 → 1 + 3 = 4.
    let text = "NAME T\nROWS\n N obj\n E r1\n G r2\nCOLUMNS\n    x obj 1 r1 1\n    x r2 -1\n\
                \x20   y obj 2 r1 1\n    y r2 1\nRHS\n    rhs obj -3 r1 1\n    rhs r2 -1\n\
                RANGES\n    rng r1 3\nBOUNDS\n UP bnd y 5\n LO bnd x -2\n UP bnd x 10\nENDATA\n";
    let p = ipm::io::mps::parse_mps(text).unwrap();
    let cp = p.to_conic();
    let (status, x) = solve_with_clarabel(&cp);
    assert_eq!(status, SolverStatus::Solved);
    assert_rel_close(dot(&cp.q, &x) + p.objective_offset(), 4.0, 1e-7, "inline");
    assert_mps_feasible(&p, &x, 1e-7, "inline");
}

#[test]
fn solver_afiro() {
    check_our_solver("afiro");
}

#[test]
fn solver_sc50a() {
    check_our_solver("sc50a");
}

#[test]
fn solver_sc50b() {
    check_our_solver("sc50b");
}

#[test]
fn solver_adlittle() {
    check_our_solver("adlittle");
}

#[test]
fn solver_blend() {
    check_our_solver("blend");
}

#[test]
fn solver_kb2() {
    check_our_solver("kb2");
}

#[test]
fn solver_share2b() {
    check_our_solver("share2b");
}
