//! SDPLIB 1.2 instances (tests/data/sdplib, B. Borchers 1999; see its README.md): acceptance
//! tests of `ipm::solve` on SDPs read by `ipm::io::sdpa` and mapped by `SdpaProblem::to_conic`.
//!
//! Reference values and expected statuses come from `tests/data/sdplib/optima.tsv`
//! (columns `published_optimal_value`, `status`, `suggested_rtol`: SDPLIB's published
//! optima). With the mapping of `ipm::io::sdpa` (SDPA's (P) is our primal) our
//! `primal_objective` is the published value with no sign change, infp1 is primal infeasible
//! and infd1 dual infeasible.
//!
//! Besides the status and objective, each test checks the returned point independently of
//! the solver's own residuals: for `Optimal` that `B − A x` is in the cone, and for the
//! infeasible instances the Farkas certificate (see `check_primal_certificate` and
//! `check_dual_certificate`).
use std::collections::HashMap;
use std::path::PathBuf;

use faer::{Mat, Side};
use ipm::io::sdpa::{SdpaProblem, read_sdpa};
use ipm::{ConeKind, ConicProblem, Settings, Solution, Status};

mod common;

fn data_dir() -> PathBuf {
    common::data_dir("sdplib")
}

/// The row of `optima.tsv` for `name`, as (column header → value).
fn optima_row(name: &str) -> HashMap<String, String> {
    common::optima_row("sdplib", name)
}

/// The expected status of `name`, from optima.tsv's `status` column.
fn expected_status(name: &str) -> Status {
    let s = optima_row(name)["status"].clone();
    [
        Status::Optimal,
        Status::PrimalInfeasible,
        Status::DualInfeasible,
    ]
    .into_iter()
    .find(|st| st.as_str() == s)
    .unwrap_or_else(|| panic!("{name}: unknown status '{s}' in optima.tsv"))
}

/// (published optimal value, suggested relative tolerance) from optima.tsv.
fn published(name: &str) -> (f64, f64) {
    let row = optima_row(name);
    let value = row["published_optimal_value"].parse().unwrap();
    // "1e-6 (hard: no dual interior)" → 1e-6
    let rtol = row["suggested_rtol"]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    (value, rtol)
}

fn load(name: &str) -> SdpaProblem {
    read_sdpa(&data_dir().join(format!("{name}.dat-s"))).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `A x` per block: `dim` values for vector blocks, the dense symmetric `dim × dim` matrix
/// `Σ_j x_j A_{k,j}` (column-major, both triangles) for PSD blocks.
fn apply_a(p: &ConicProblem, x: &[f64]) -> Vec<Vec<f64>> {
    p.blocks
        .iter()
        .map(|blk| {
            let mut out = vec![0.0; blk.len()];
            for e in &blk.a {
                let v = e.val * x[e.var];
                match blk.kind {
                    ConeKind::Psd => {
                        out[e.row + e.col * blk.dim] += v;
                        if e.row != e.col {
                            out[e.col + e.row * blk.dim] += v;
                        }
                    }
                    _ => out[e.row] += v,
                }
            }
            out
        })
        .collect()
}

/// `A'z` (length `n`): `Σ_k ⟨A_{k,j}, z_k⟩` with the trace inner product on PSD blocks, where
/// an upper entry `(r, c)`, `r < c`, stands for both `(r, c)` and `(c, r)`.
fn apply_at(p: &ConicProblem, z: &[Vec<f64>]) -> Vec<f64> {
    let mut out = vec![0.0; p.n];
    for (blk, zk) in p.blocks.iter().zip(z) {
        for e in &blk.a {
            out[e.var] += e.val
                * match blk.kind {
                    ConeKind::Psd if e.row != e.col => {
                        zk[e.row + e.col * blk.dim] + zk[e.col + e.row * blk.dim]
                    }
                    ConeKind::Psd => zk[e.row + e.col * blk.dim],
                    _ => zk[e.row],
                };
        }
    }
    out
}

/// `b'z` with the trace inner product (`b` and `z` both store full PSD matrices).
fn b_dot(p: &ConicProblem, z: &[Vec<f64>]) -> f64 {
    p.blocks
        .iter()
        .zip(z)
        .map(|(blk, zk)| dot(&blk.b, zk))
        .sum()
}

/// Smallest eigenvalue of the symmetric part of a column-major `d × d` matrix.
fn min_eigenvalue(m: &[f64], d: usize) -> f64 {
    let a = Mat::from_fn(d, d, |i, j| 0.5 * (m[i + j * d] + m[j + i * d]));
    let ev = a
        .as_ref()
        .self_adjoint_eigenvalues(Side::Lower)
        .expect("eigenvalues");
    ev.into_iter().fold(f64::INFINITY, f64::min)
}

/// Asserts `v_k ∈ K_k` for each block, to `tol` (absolute): Zero blocks must vanish (only when
/// `zero_must_vanish`; in the dual cone they are free), NonNeg ≥ −tol, PSD λ_min ≥ −tol.
#[track_caller]
fn assert_in_cone(p: &ConicProblem, v: &[Vec<f64>], tol: f64, zero_must_vanish: bool, what: &str) {
    assert_eq!(v.len(), p.blocks.len(), "{what}: number of blocks");
    for (k, (blk, vk)) in p.blocks.iter().zip(v).enumerate() {
        assert_eq!(vk.len(), blk.len(), "{what}: block {k} length");
        match blk.kind {
            ConeKind::Zero => {
                if zero_must_vanish {
                    assert!(
                        norm_inf(vk) <= tol,
                        "{what}: block {k} (zero) has {}",
                        norm_inf(vk)
                    );
                }
            }
            ConeKind::NonNeg => {
                let min = vk.iter().copied().fold(f64::INFINITY, f64::min);
                assert!(
                    min >= -tol,
                    "{what}: block {k} (nonneg) min {min:e} < -{tol:e}"
                );
            }
            ConeKind::Soc => {
                let min = vk[0] - vk[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
                assert!(
                    min >= -tol,
                    "{what}: block {k} (soc) margin {min:e} < -{tol:e}"
                );
            }
            ConeKind::Psd => {
                let min = min_eigenvalue(vk, blk.dim);
                assert!(
                    min >= -tol,
                    "{what}: block {k} (psd) λ_min {min:e} < -{tol:e}"
                );
            }
        }
    }
}

/// Largest coefficient magnitude of `A` (at least 1).
fn a_scale(p: &ConicProblem) -> f64 {
    p.blocks
        .iter()
        .flat_map(|b| &b.a)
        .fold(1.0f64, |m, e| m.max(e.val.abs()))
}

/// `PrimalInfeasible`: `z ∈ K*`, `A'z ≈ 0` and `b'z < 0` (Farkas). `z` is normalised to
/// `b'z = −1` before the relative checks.
fn check_primal_certificate(p: &ConicProblem, sol: &Solution) {
    let bz = b_dot(p, &sol.z);
    assert!(bz < 0.0, "b'z = {bz:e} must be negative");
    let z: Vec<Vec<f64>> = sol
        .z
        .iter()
        .map(|zk| zk.iter().map(|v| v / -bz).collect())
        .collect();
    let scale = z.iter().map(|zk| norm_inf(zk)).fold(1.0f64, f64::max);
    assert_in_cone(p, &z, 1e-7 * scale, false, "certificate z");
    let atz = norm_inf(&apply_at(p, &z));
    assert!(
        atz <= 1e-6 * scale * a_scale(p),
        "‖A'z‖∞ = {atz:e} with b'z = −1, ‖z‖∞ = {scale:e}"
    );
}

/// `DualInfeasible`: `s = −A x ∈ K` and `q'x < 0`. `x` is normalised to `q'x = −1` before the
/// relative checks.
fn check_dual_certificate(p: &ConicProblem, sol: &Solution) {
    let qx = dot(&p.q, &sol.x);
    assert!(qx < 0.0, "q'x = {qx:e} must be negative");
    let x: Vec<f64> = sol.x.iter().map(|v| v / -qx).collect();
    let s: Vec<Vec<f64>> = apply_a(p, &x)
        .into_iter()
        .map(|v| v.into_iter().map(|a| -a).collect())
        .collect();
    let scale = s.iter().map(|sk| norm_inf(sk)).fold(1.0f64, f64::max);
    assert_in_cone(
        p,
        &s,
        1e-7 * scale.max(norm_inf(&x) * a_scale(p)),
        true,
        "certificate −A x",
    );
}

/// `B − A x ∈ K` to a tolerance relative to the data and `A x`.
fn check_primal_feasible(p: &ConicProblem, x: &[f64]) {
    let ax = apply_a(p, x);
    let s: Vec<Vec<f64>> = p
        .blocks
        .iter()
        .zip(&ax)
        .map(|(blk, axk)| blk.b.iter().zip(axk).map(|(b, a)| b - a).collect())
        .collect();
    let scale = p
        .blocks
        .iter()
        .map(|b| norm_inf(&b.b))
        .chain(ax.iter().map(|a| norm_inf(a)))
        .fold(1.0f64, f64::max);
    assert_in_cone(p, &s, 1e-6 * scale, true, "slack B − A x");
}

fn solve(name: &str) -> (ConicProblem, Solution) {
    solve_with(name, &Settings::default())
}

fn solve_with(name: &str, st: &Settings) -> (ConicProblem, Solution) {
    let cp = load(name).to_conic();
    let sol = ipm::solve(&cp, st).unwrap_or_else(|e| panic!("{name}: {e}"));
    (cp, sol)
}

fn check_optimal(name: &str) {
    check_solved(name, &Settings::default(), &[Status::Optimal]);
}

/// Solved with `st`: a status among `statuses`, the published objective to the instance's
/// tolerance and a primal-feasible point.
fn check_solved(name: &str, st: &Settings, statuses: &[Status]) {
    assert_eq!(expected_status(name), Status::Optimal, "{name}: optima.tsv");
    let (value, rtol) = published(name);
    let (cp, sol) = solve_with(name, st);
    assert!(
        statuses.contains(&sol.status),
        "{name}: status {:?} ({:?})",
        sol.status,
        sol.info
    );
    let got = sol.info.primal_objective;
    let err = (got - value).abs() / value.abs().max(1.0);
    assert!(
        err <= rtol,
        "{name}: primal objective {got:.9e}, published {value:e}, rel. error {err:.2e} > {rtol:e}"
    );
    check_primal_feasible(&cp, &sol.x);
}

#[test]
fn sdplib_truss1() {
    check_optimal("truss1");
}

#[test]
fn sdplib_truss3() {
    check_optimal("truss3");
}

#[test]
fn sdplib_theta1() {
    check_optimal("theta1");
}

#[test]
fn sdplib_mcp100() {
    check_optimal("mcp100");
}

#[test]
fn sdplib_qap5() {
    check_optimal("qap5");
}

/// hinf1 is ill-posed (optima.tsv: "published value has 5 digits only"): neither the primal
/// nor the dual has a strictly feasible point, and τ and κ go to zero together. The run
/// reaches the default 1e-9 (the refined Newton directions stay accurate while the scaling
/// degenerates) or ends `AlmostOptimal` at the reduced tolerance; either way with the
/// published objective and a primal-feasible point.
#[test]
fn sdplib_hinf1() {
    check_solved(
        "hinf1",
        &Settings::default(),
        &[Status::Optimal, Status::AlmostOptimal],
    );
}

/// control1 has no strictly feasible dual point (optima.tsv); optimal at the default 1e-9.
#[test]
fn sdplib_control1() {
    check_optimal("control1");
}

/// `grasp sdp`'s default tolerance (Clarabel's), at which the instances below are run.
fn conic_tol() -> Settings {
    let tol = 1e-8;
    Settings {
        tol_feas: tol,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        ..Settings::default()
    }
}

/// One instance of each family that ends short of its digits without an accurate Newton
/// system (arch, control, gpp, hinf, qap, truss: docs/ipm.md §4), solved to its published
/// digits at `grasp sdp`'s tolerance. qap7 has no interior, as hinf1.
#[test]
fn sdplib_arch2_control3_gpp124_1_hinf4_qap7_truss5_optimal() {
    for name in ["arch2", "control3", "gpp124-1", "hinf4", "qap7", "truss5"] {
        check_solved(name, &conic_tol(), &[Status::Optimal]);
    }
}

/// hinf10 is ill-posed (published to 3 digits): whatever the run ends with, it is never an
/// optimum off the published value, and a returned point is primal feasible.
#[test]
fn sdplib_hinf10_never_a_wrong_optimum() {
    let (value, rtol) = published("hinf10");
    let (cp, sol) = solve_with("hinf10", &conic_tol());
    assert!(
        !matches!(
            sol.status,
            Status::PrimalInfeasible | Status::DualInfeasible
        ),
        "{:?}",
        sol.info
    );
    if sol.status == Status::Optimal {
        let got = sol.info.primal_objective;
        assert!(
            (got - value).abs() / value.abs().max(1.0) <= rtol,
            "objective {got}"
        );
    }
    if sol.x.iter().all(|v| v.is_finite()) {
        check_primal_feasible(&cp, &sol.x);
    }
}

#[test]
fn sdplib_infp1_primal_infeasible() {
    let expected = expected_status("infp1");
    assert_eq!(expected, Status::PrimalInfeasible, "optima.tsv");
    let (cp, sol) = solve("infp1");
    assert_eq!(sol.status, expected, "infp1: status ({:?})", sol.info);
    check_primal_certificate(&cp, &sol);
}

#[test]
fn sdplib_infd1_dual_infeasible() {
    let expected = expected_status("infd1");
    assert_eq!(expected, Status::DualInfeasible, "optima.tsv");
    let (cp, sol) = solve("infd1");
    assert_eq!(sol.status, expected, "infd1: status ({:?})", sol.info);
    check_dual_certificate(&cp, &sol);
}

// Checks of the helpers themselves on hand-made data, so a failure above is the solver's.

#[test]
fn helpers_trace_inner_product_counts_off_diagonal_twice() {
    // One 2×2 block, A_0 = [[1, 2], [2, 3]] given as the upper triangle.
    let mut p = ConicProblem::new(vec![0.0]);
    p.push_lmi(2, &[0.0; 4], &[vec![1.0, 2.0, 2.0, 3.0]]);
    assert_eq!(apply_a(&p, &[2.0]), vec![vec![2.0, 4.0, 4.0, 6.0]]);
    // ⟨A_0, Z⟩ with Z = [[1, 1], [1, 1]] is 1 + 2 + 2 + 3 = 8.
    assert_eq!(apply_at(&p, &[vec![1.0; 4]]), vec![8.0]);
    assert!((min_eigenvalue(&[2.0, 1.0, 1.0, 2.0], 2) - 1.0).abs() < 1e-12);
}

#[test]
fn helpers_sdpa_mapping_on_a_tiny_sdp() {
    // SDPA (P): min x s.t. x·I − [[0, 1], [1, 0]] ⪰ 0, optimum x = 1 (published-value sign).
    let text = "1\n1\n2\n1.0\n0 1 1 2 1.0\n1 1 1 1 1.0\n1 1 2 2 1.0\n";
    let cp = ipm::io::sdpa::parse_sdpa(text).unwrap().to_conic();
    check_primal_feasible(&cp, &[1.0]);
    assert_eq!(dot(&cp.q, &[1.0]), 1.0);
    // Dual (D): max ⟨F_0, Y⟩ s.t. tr Y = 1: Y = [[.5, .5], [.5, .5]] gives 1 = our −b'z.
    let y = vec![vec![0.5, 0.5, 0.5, 0.5]];
    assert!((-b_dot(&cp, &y) - 1.0).abs() < 1e-15);
    assert!(
        (apply_at(&cp, &y)[0] + cp.q[0]).abs() < 1e-15,
        "A'z + q = 0"
    );
}
