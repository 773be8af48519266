//! Numerical stress: wrenches from 1e-6 to 1e6, millimetres against metres, friction
//! coefficients from 1e-3 to 10, nearly collinear contacts (W almost rank-deficient), and grasps
//! just inside and just outside their friction threshold.
//!
//! Every outcome is classified, and every answer reported optimal is re-checked here with
//! equilibrium and friction computed from the contact data alone (not with the crate's `W` or
//! LMI code): a solve may fail with a clear status, but an optimum outside tolerance would be a
//! wrong answer. Where the exact answer is known the test asserts it; the sources are named at
//! each case. Run with `--nocapture` to see the table of outcomes.

mod common;

use common::clarabel_ref;
use grasp_model::reference::{self, REFERENCE_OPTIMA};
use grasp_model::solve::{Formulation, solve_with};
use grasp_model::{Contact, FrictionModel, Grasp, GraspError, GraspOutcome, TorsionAxis};

/// The verification tolerance of `grasp_model::solve` with default settings
/// (`max(1e-8, 10 tol_feas)`), scaled like `verify::check_feasible`.
const TOL: f64 = 1e-8;

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// `(‖W c + f_ext‖∞, max friction violation)` from the contact data (docs/theory.md §2–§3): the
/// wrench of contact `i` is `[f; p × f + s c4 n]` with `f = c1 n + c2 t1 + c3 t2`, and the
/// friction margins are the closed forms of §3's table (each equals `λ_min` of its LMI block).
fn independent_residuals(grasp: &Grasp, c: &[f64]) -> (f64, f64) {
    let k = grasp.components_per_contact();
    let s = grasp.torsion_axis.sign();
    let mut total = grasp.wrench;
    let mut violation: f64 = 0.0;
    for (i, ct) in grasp.contacts.iter().enumerate() {
        let ci = &c[i * k..(i + 1) * k];
        let f: [f64; 3] =
            std::array::from_fn(|r| ci[0] * ct.normal[r] + ci[1] * ct.t1[r] + ci[2] * ct.t2[r]);
        let mut tq = cross(ct.position, f);
        if k == 4 {
            for (t, n) in tq.iter_mut().zip(ct.normal) {
                *t += s * ci[3] * n;
            }
        }
        for r in 0..3 {
            total[r] += f[r];
            total[3 + r] += tq[r];
        }
        let (c1, tang) = (ci[0], ci[1].hypot(ci[2]));
        let mu = ct.mu;
        let margin = match grasp.model {
            FrictionModel::PointPyramid => {
                let b = mu / 2f64.sqrt() * c1;
                c1.min(b - ci[1].abs()).min(b - ci[2].abs())
            }
            FrictionModel::PointCone => mu * c1 - tang,
            FrictionModel::SoftLinear => {
                let mt = ct.mu_t.unwrap();
                (mu * (c1 + ci[3] / mt) - tang).min(mu * (c1 - ci[3] / mt) - tang)
            }
            FrictionModel::SoftElliptic => {
                let mt = ct.mu_t.unwrap();
                c1 - ((ci[1] * ci[1] + ci[2] * ci[2]) / mu + ci[3] * ci[3] / mt).sqrt()
            }
        };
        violation = violation.max(grasp.margin - margin);
    }
    (inf_norm(&total), violation.max(0.0))
}

/// What a solve gave, coarsely.
#[derive(Debug, Clone, PartialEq)]
enum Class {
    /// Verified optimum: `p*` and the forces.
    Optimal(f64, Vec<f64>),
    /// Verified infeasibility certificate.
    Infeasible,
    /// `rank W < 6` (exit 1 in the CLI).
    RankDeficient,
    /// The solver did not deliver (exit 3); the message.
    SolverFailure(String),
}

/// Solves and classifies; panics on a wrong answer: an optimum that fails the independent
/// check, or an error of a kind a valid grasp must never give.
fn run(label: &str, grasp: &Grasp) -> Class {
    let class = match grasp_model::solve(grasp, &ipm::Settings::default()) {
        Ok(GraspOutcome::Optimal(sol)) => {
            let (eq, fr) = independent_residuals(grasp, &sol.c);
            let scale = 1.0 + inf_norm(&grasp.wrench) + inf_norm(&sol.c);
            // An answer at the solver's reduced accuracy says so and is held to it.
            let tol = if sol.status == ipm::Status::AlmostOptimal {
                ipm::Settings::default().tol_reduced
            } else {
                TOL
            };
            assert!(
                eq <= tol * scale && fr <= tol * (1.0 + inf_norm(&sol.c)),
                "{label}: reported optimal with equilibrium residual {eq:e} (tolerance {:e}) and \
                 friction violation {fr:e} (tolerance {:e}): {:?}",
                tol * scale,
                tol * (1.0 + inf_norm(&sol.c)),
                sol.c
            );
            assert!(
                (sol.objective - grasp.objective(&sol.c)).abs()
                    <= 1e-12 * (1.0 + sol.objective.abs()),
                "{label}: objective {} does not match the forces",
                sol.objective
            );
            Class::Optimal(sol.objective, sol.c)
        }
        Ok(GraspOutcome::Infeasible(inf)) => {
            assert!(inf.certificate_residual <= grasp_model::certificate::CERTIFICATE_TOLERANCE);
            Class::Infeasible
        }
        Err(GraspError::RankDeficient { .. }) => Class::RankDeficient,
        Err(e) if e.is_solver_failure() => Class::SolverFailure(e.to_string()),
        Err(e) => panic!("{label}: a valid grasp gave {e}"),
    };
    let shown = match &class {
        Class::Optimal(p, _) => format!("optimal p* = {p:.10e}"),
        Class::SolverFailure(m) => format!("solver failure: {}", &m[..m.len().min(140)]),
        other => format!("{other:?}"),
    };
    println!("{label:<55} {shown}");
    class
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn expect_optimal(label: &str, class: &Class, reference: f64, tol: f64) {
    match class {
        Class::Optimal(p, _) => assert!(
            rel(*p, reference) <= tol,
            "{label}: p* = {p}, reference {reference} (relative error {:e})",
            rel(*p, reference)
        ),
        other => panic!("{label}: expected an optimum {reference}, got {other:?}"),
    }
}

/// The box grasp of docs/theory.md §9–§10 with its wrench scaled by `s`: the constraints are cones,
/// so `c*(s f) = s c*(f)` and `p*` scales by `s` (reference: docs/theory.md §11's table).
///
/// The solver's gap tolerance (1e-9) and the verification tolerance `1e-8 (1 + ‖f‖ + ‖c‖)` are
/// absolute below unit scale; `grasp_model::solve` therefore solves a load below unit size
/// scaled up to it (`solve::load_scale`), and `p*` is accurate to 1e-7 relative at every
/// scale (the next test looks closer below unit scale).
#[test]
fn wrench_scaled_from_1e_minus_6_to_1e6() {
    for (model, p1, p2, _) in REFERENCE_OPTIMA {
        for (wrench, p_ref) in [
            (reference::EXAMPLE1_WRENCH, p1),
            (reference::EXAMPLE2_WRENCH, p2),
        ] {
            for e in [-6, -3, 0, 3, 6] {
                let s = 10f64.powi(e);
                let grasp = reference::box_grasp(model, wrench.map(|x| x * s), 0.0);
                let label = format!("{model}, wrench {:?} x 1e{e}", &wrench[..3]);
                let class = run(&label, &grasp);
                expect_optimal(&label, &class, p_ref * s, 1e-7);
            }
        }
    }
}

/// Scaled-down wrenches keep their relative accuracy (`solve::load_scale`, docs/theory.md §5).
/// Solved unscaled with default settings, the solver's absolute tolerances would leave p* at
/// `s = 1e-6` off by up to about 1e-3 relative (point-pyramid, Example 1 wrench: 3.5323465e-6
/// for 3.5355339e-6), and at `s = 1e-3` by about 1e-9 / s. With the load solved at unit size
/// and scaled back, `p*(s) / s` must match docs/theory.md §11's table (given to 10 digits) to
/// 1e-7 relative and our own `p*(1)` to 1e-8, for `s` from 1e-6 to 1e-1 and at 1e-12 (far
/// below any sensible unit).
#[test]
fn wrench_scaled_down_keeps_relative_accuracy() {
    let mut wrong = Vec::new();
    let (mut worst_ref, mut worst_self) = (0f64, 0f64);
    for (model, p1, p2, _) in REFERENCE_OPTIMA {
        for (wrench, p_ref) in [
            (reference::EXAMPLE1_WRENCH, p1),
            (reference::EXAMPLE2_WRENCH, p2),
        ] {
            let unit = reference::box_grasp(model, wrench, 0.0);
            let Class::Optimal(p_unit, _) = run(&format!("{model}, wrench x 1"), &unit) else {
                panic!("{model}: the unit-size box grasp must solve");
            };
            for e in [-12, -6, -5, -4, -3, -2, -1] {
                let s = 10f64.powi(e);
                let grasp = reference::box_grasp(model, wrench.map(|x| x * s), 0.0);
                let label = format!("{model}, wrench {:?} x 1e{e}", &wrench[..3]);
                match run(&label, &grasp) {
                    Class::Optimal(p, _) => {
                        let (to_ref, to_self) = (rel(p, p_ref * s), rel(p, p_unit * s));
                        worst_ref = worst_ref.max(to_ref);
                        worst_self = worst_self.max(to_self);
                        if to_ref > 1e-7 || to_self > 1e-8 {
                            wrong.push(format!(
                                "{label}: relative error {to_ref:e} (to the table), {to_self:e} \
                                 (to p*(1) s)"
                            ));
                        }
                    }
                    other => wrong.push(format!("{label}: {other:?}")),
                }
            }
        }
    }
    println!(
        "largest relative error of p*(s): {worst_ref:e} to the table of docs/theory.md §11, {worst_self:e} to \
         p*(1) s"
    );
    assert!(wrong.is_empty(), "{wrong:#?}");
}

/// Beyond the tested range the solver may fail, but only with a clear status (it reports a
/// feasible scaled grasp as infeasible at 1e10 and the certificate check rejects that claim:
/// exit 3, not a wrong answer).
#[test]
fn wrench_beyond_1e6_fails_only_clearly() {
    for model in [FrictionModel::PointPyramid, FrictionModel::SoftElliptic] {
        for e in [8, 10, 12] {
            let s = 10f64.powi(e);
            let grasp = reference::box_grasp(model, reference::EXAMPLE2_WRENCH.map(|x| x * s), 0.0);
            let label = format!("{model}, Example 2 wrench x 1e{e}");
            match run(&label, &grasp) {
                Class::Optimal(..) | Class::SolverFailure(_) => {}
                other => panic!("{label}: the grasp is feasible at every scale, got {other:?}"),
            }
        }
    }
}

/// The same grasp in millimetres: positions x 1000, torques in N mm (x 1000), and for soft
/// fingers `μ_t` in its unit: a length in the linear model (`c4/μ_t` is a force), x 1000, but an
/// area in the elliptic one (`c4²/μ_t` with `μ_t` unsquared, docs/theory.md §1, §3), x 1e6. The same
/// normal and tangential forces balance it, the torsional moments c4 come out x 1000, `p*` and
/// the status do not change (docs/theory.md §11's table for the metre values).
/// The grasp with lengths in millimetres: positions and torques x 1000, the soft fingers' `μ_t`
/// x 1000 (linear model, a length) or x 1e6 (elliptic, an area).
fn to_millimetres(g: &mut Grasp) {
    let unit = if g.model == FrictionModel::SoftElliptic {
        1e6
    } else {
        1e3
    };
    for c in &mut g.contacts {
        c.position = c.position.map(|x| x * 1000.0);
        c.mu_t = c.mu_t.map(|t| t * unit);
    }
    for t in &mut g.wrench[3..] {
        *t *= 1000.0;
    }
}

#[test]
fn millimetres_and_metres_give_the_same_forces() {
    for (model, _, p2, _) in REFERENCE_OPTIMA {
        let metres = reference::box_grasp(model, reference::EXAMPLE2_WRENCH, 0.0);
        let mut mm = metres.clone();
        to_millimetres(&mut mm);
        let a = run(&format!("{model}, metres"), &metres);
        let b = run(&format!("{model}, millimetres"), &mm);
        expect_optimal(&format!("{model} m"), &a, p2, 1e-7);
        expect_optimal(&format!("{model} mm"), &b, p2, 1e-7);
        // The LP's minimiser is not unique (docs/theory.md §9): compare forces only for the SDPs.
        if let (false, Class::Optimal(_, ca), Class::Optimal(_, cb)) = (model.is_lp(), &a, &b) {
            let k = model.components();
            // A torsional moment is pinned down only to about the square root of the
            // tolerance where the elliptic constraint is flat in it (`c4²/μ_t`; finger 1's c4
            // is 1.1e-5 in metres and 1.9e-4 in millimetres around the exact 0).
            for (j, (x, y)) in ca.iter().zip(cb).enumerate() {
                let (y, tol) = if j % k == 3 {
                    (y / 1000.0, 1e-3)
                } else {
                    (*y, 1e-7)
                };
                assert!(
                    (x - y).abs() <= tol * (1.0 + x.abs()),
                    "{model}: component {j}: {x} m vs {y} mm"
                );
            }
        }
    }
}

/// Example 1's geometry and wrench `[0, 0, −1]` with every `μ` set to `mu`. The vertical load
/// must come from the tangential forces, each at most `k(μ) c_i1`: `k = μ/√2` (pyramid), `μ`
/// (cone, soft-linear), `√μ` (elliptic, `μ` unsquared), so `p* ≥ 1/k(μ)`, and the bound is
/// attained with no x-tangential force (normal forces 0.6/0.4 and 0.065/0.115, 0.05/0.115 of
/// each side's half balance every torque). So `p* = 1/k(μ)`: at `μ = 0.4` these are
/// the 3.535533906, 2.5, 2.5 and 1.581138830 of docs/theory.md §11.
#[test]
fn friction_from_1e_minus_3_to_10() {
    for model in FrictionModel::ALL {
        for mu in [1e-3, 1e-2, 0.1, 0.4, 1.0, 10.0] {
            let mut grasp = reference::box_grasp(model, reference::EXAMPLE1_WRENCH, 0.0);
            for c in &mut grasp.contacts {
                c.mu = mu;
            }
            let k = match model {
                FrictionModel::PointPyramid => mu / 2f64.sqrt(),
                FrictionModel::PointCone | FrictionModel::SoftLinear => mu,
                FrictionModel::SoftElliptic => mu.sqrt(),
            };
            let label = format!("{model}, mu = {mu}");
            let class = run(&label, &grasp);
            expect_optimal(&label, &class, 1.0 / k, 1e-7);
        }
    }
}

/// Three point contacts: a pinch along x at `(∓0.03, 0, 0)` (μ = 0.5) and a support from
/// below at `(0, δ, 0)`. Only the support's normal force makes torque about x (`+δ c1`), so
/// the smallest singular value of W is of order δ and W is rank 5 at δ = 0.
///
/// Closed forms (from the equilibrium equations): under gravity alone the support must carry
/// nothing (its torque has no counterpart), the pinch holds the weight by friction, `p* = 2`.
/// With an extra torque `−0.01` about x the support must push `0.01/δ` and the pinch makes up
/// the difference to the weight with friction: `p* = 0.01/δ + 2 |1 − 0.01/δ|`. With `+0.01`
/// nothing can balance it: infeasible.
fn near_collinear(delta: f64, torque_x: f64) -> Grasp {
    Grasp::builder(FrictionModel::PointCone)
        .force([0.0, 0.0, -1.0])
        .torque([torque_x, 0.0, 0.0])
        .contact(Contact::new([-0.03, 0.0, 0.0], [1.0, 0.0, 0.0], 0.5))
        .contact(Contact::new([0.03, 0.0, 0.0], [-1.0, 0.0, 0.0], 0.5))
        .contact(Contact::new([0.0, delta, 0.0], [0.0, 0.0, 1.0], 0.5))
        .build()
        .unwrap()
}

#[test]
fn nearly_collinear_contacts() {
    for e in [1, 2, 3, 4, 6, 8, 10, 12, 14] {
        let delta = 10f64.powi(-e);
        // Until the forces outgrow double precision the answers are exact; beyond, any clear
        // status (run() has already rejected a wrong optimum).
        let exact = e <= 6;
        let label = format!("near-collinear, delta = 1e-{e}, gravity");
        let class = run(&label, &near_collinear(delta, 0.0));
        // Once δ is below W's rank tolerance, W counts as rank 5 and the torque δ c1 of the
        // support as nothing: it then carries the weight alone (p* = 1), an answer whose
        // equilibrium residual δ is within the tolerance (run() has verified it).
        let rank = grasp_model::reduce::GraspSvd::new(&near_collinear(delta, 0.0))
            .unwrap()
            .rank;
        let p_gravity = if rank == 6 { 2.0 } else { 1.0 };
        match &class {
            Class::Optimal(p, _) => assert!(
                rel(*p, p_gravity) <= 1e-7,
                "{label}: p* = {p} (rank {rank})"
            ),
            Class::RankDeficient | Class::SolverFailure(_) if !exact => {}
            other => panic!("{label}: {other:?}"),
        }
        let label = format!("near-collinear, delta = 1e-{e}, torque -0.01 about x");
        let class = run(&label, &near_collinear(delta, -0.01));
        let p_ref = 0.01 / delta + 2.0 * (1.0 - 0.01 / delta).abs();
        match &class {
            Class::Optimal(p, _) if exact => assert!(
                rel(*p, p_ref) <= 1e-6,
                "{label}: p* = {p}, reference {p_ref}"
            ),
            Class::Optimal(..) | Class::RankDeficient | Class::SolverFailure(_) if !exact => {}
            other => panic!("{label}: {other:?}"),
        }
        let label = format!("near-collinear, delta = 1e-{e}, torque +0.01 about x");
        let class = run(&label, &near_collinear(delta, 0.01));
        match &class {
            Class::Infeasible => {}
            Class::RankDeficient | Class::SolverFailure(_) if !exact => {}
            other => panic!("{label}: {other:?}"),
        }
    }
    // δ = 0: rank 5, the support carries the weight (its torque about x is zero).
    match run("collinear, delta = 0", &near_collinear(0.0, 0.0)) {
        Class::Optimal(p, _) => assert!(rel(p, 1.0) <= 1e-9, "p* = {p}"),
        other => panic!("collinear, delta = 0: {other:?}"),
    }
    assert_eq!(
        run(
            "collinear, delta = 0, torque about x",
            &near_collinear(0.0, 0.01)
        ),
        Class::RankDeficient
    );
}

/// Four point contacts on a floor 0.05 below the centre of mass, at `(±0.1, ±0.1)`, normals
/// `+z`, carrying the weight `[0, 0, −1]` and a side push 0.5 along x. The contacts' net force
/// must be `(−0.5, 0, 1)` with tangential forces at most `k(μ)` times the normal ones, so the
/// grasp holds iff `0.5 ≤ k(μ)`: `μ* = 0.5` (cone, soft-linear), `0.5 √2` (pyramid, tangent 1
/// is x), `0.25` (elliptic, `k = √μ`). Tipping is no limit: the push's moment 0.025 is far
/// below the base's 0.1. Where it holds, `p* = 1` (the normal forces carry the weight).
fn floor(model: FrictionModel, mu: f64) -> Grasp {
    let contacts = [[0.1, 0.1], [0.1, -0.1], [-0.1, 0.1], [-0.1, -0.1]]
        .map(|[x, y]| Contact::new([x, y, -0.05], [0.0, 0.0, 1.0], mu).with_torsion(0.05));
    Grasp::builder(model)
        .torsion_axis(TorsionAxis::Inward)
        .force([0.5, 0.0, -1.0])
        .contacts(contacts)
        .build()
        .unwrap()
}

#[test]
fn just_feasible_and_just_infeasible() {
    for model in FrictionModel::ALL {
        let threshold = match model {
            FrictionModel::PointPyramid => 0.5 * 2f64.sqrt(),
            FrictionModel::PointCone | FrictionModel::SoftLinear => 0.5,
            FrictionModel::SoftElliptic => 0.25,
        };
        // 1e-1 … 1e-4 from the threshold the answer is exact; at 1e-6 a solver failure is
        // acceptable, and so is an answer at the solver's reduced accuracy 1e-6 (`run`
        // holds it to that: friction violations up to 1e-6 (1 + ‖c‖)); at 1e-8 the threshold
        // is inside the verification tolerance (friction violations up to 1e-8 (1 + ‖c‖) are
        // accepted), so either answer is right.
        for e in [1, 2, 3, 4, 6, 8] {
            let d = 10f64.powi(-e);
            let above = format!("{model}, floor, mu = mu* (1 + 1e-{e})");
            let class = run(&above, &floor(model, threshold * (1.0 + d)));
            match &class {
                Class::Optimal(p, _) => assert!(rel(*p, 1.0) <= 1e-7, "{above}: p* = {p}"),
                Class::SolverFailure(_) if e >= 6 => {}
                Class::Infeasible if e >= 8 => {}
                other => panic!("{above}: the grasp holds, got {other:?}"),
            }
            let below = format!("{model}, floor, mu = mu* (1 - 1e-{e})");
            let class = run(&below, &floor(model, threshold * (1.0 - d)));
            match &class {
                Class::Infeasible => {}
                Class::SolverFailure(_) if e >= 6 => {}
                Class::Optimal(p, _) if e >= 6 => {
                    assert!(rel(*p, 1.0) <= 1e-6, "{below}: p* = {p}")
                }
                other => panic!("{below}: the grasp cannot hold, got {other:?}"),
            }
        }
    }
}

/// How far the unit direction `w` is from proving that no contact can push the object along
/// `−w`: `Σ_i max(0, −d_i)` with `d_i` the least of `h_i'c_i / c_i1` over contact `i`'s friction
/// cone, `h_i = W_iᵀ w` from the contact data (`h_it = d_t · (w_f + w_τ × p_i)` for the force
/// directions `d = n, t1, t2`, `s n · w_τ` for the torsion). The minima are the dual cones of
/// docs/theory.md §3's constraints, worked out here: pyramid `h1 − μ/√2 (|h2| + |h3|)`, cone
/// `h1 − μ ‖(h2, h3)‖`, soft-linear `h1 − max(μ ‖(h2, h3)‖, μ_t |h4|)` (the cone is
/// `‖(c2, c3)‖ ≤ μ (c1 − |c4| / μ_t)`, linear in `|c4|` between its ends), elliptic
/// `h1 − ‖(√μ h2, √μ h3, √μ_t h4)‖`.
fn independent_dual_violation(grasp: &Grasp, w: &[f64; 6]) -> f64 {
    let (wf, wt) = ([w[0], w[1], w[2]], [w[3], w[4], w[5]]);
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut violation = 0.0;
    for ct in &grasp.contacts {
        let arm = cross(wt, ct.position);
        let lever = [wf[0] + arm[0], wf[1] + arm[1], wf[2] + arm[2]];
        let h = [
            dot(ct.normal, lever),
            dot(ct.t1, lever),
            dot(ct.t2, lever),
            grasp.torsion_axis.sign() * dot(ct.normal, wt),
        ];
        let (mu, mt) = (ct.mu, ct.mu_t.unwrap_or(0.0));
        let d = match grasp.model {
            FrictionModel::PointPyramid => h[0] - mu / 2f64.sqrt() * (h[1].abs() + h[2].abs()),
            FrictionModel::PointCone => h[0] - mu * h[1].hypot(h[2]),
            FrictionModel::SoftLinear => h[0] - (mu * h[1].hypot(h[2])).max(mt * h[3].abs()),
            FrictionModel::SoftElliptic => {
                let v = [mu.sqrt() * h[1], mu.sqrt() * h[2], mt.sqrt() * h[3]];
                h[0] - dot(v, v).sqrt()
            }
        };
        violation += (-d).max(0.0);
    }
    violation
}

/// The load scaling of `grasp_model::solve` (`solve::load_scale`) must keep every answer
/// right, not only optima without a margin:
///
/// * the floor grasp 1 % below its friction threshold (above) is infeasible at every scale of
///   its load, and the reported direction `w` is checked here from the contact data
///   ([`independent_dual_violation`]): `w'f_ext > 0` while every contact wrench has a
///   nonnegative component along `w`, up to a violation that would need forces 1e5 times the
///   load to matter (the direction itself is not unique and may differ between scales);
/// * with no load and only the margin `ε`, the margin alone makes it infeasible (the forces
///   must be 0 but `λ_min(P_i) ≥ ε > 0`), at every scale of `ε`;
/// * the box grasp with docs/theory.md §11's margin 0.05 (last column of its table), wrench and
///   margin both scaled by `s`, has `p* = s p*(1)` (the constraints `P(c) ⪰ ε I` are a cone
///   shifted by `ε`);
/// * the same in millimetres at `s = 1e-6` (lengths do not enter the load's scale).
#[test]
fn load_scaling_keeps_certificates_and_margins_right() {
    let settings = ipm::Settings::default();
    let scales = [1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6];
    let infeasible = |label: &str, grasp: &Grasp| match grasp_model::solve(grasp, &settings) {
        Ok(GraspOutcome::Infeasible(inf)) => {
            assert!(inf.certificate_residual <= grasp_model::certificate::CERTIFICATE_TOLERANCE);
            println!("{label:<55} infeasible, w = {:.6?}", inf.wrench_direction);
            inf
        }
        other => panic!("{label}: expected a verified infeasibility, got {other:?}"),
    };
    for model in FrictionModel::ALL {
        let threshold = match model {
            FrictionModel::PointPyramid => 0.5 * 2f64.sqrt(),
            FrictionModel::PointCone | FrictionModel::SoftLinear => 0.5,
            FrictionModel::SoftElliptic => 0.25,
        };
        let base = floor(model, threshold * 0.99);
        for s in scales {
            let mut g = base.clone();
            g.wrench = base.wrench.map(|f| f * s);
            let label = format!("{model}, floor, mu* - 1 %, load x {s:e}");
            let inf = infeasible(&label, &g);
            let w = inf.wrench_direction;
            let load: f64 = w.iter().zip(&g.wrench).map(|(a, b)| a * b).sum();
            assert!(
                rel(inf.load, load) <= 1e-12,
                "{label}: {} vs w'f_ext {load}",
                inf.load
            );
            let needs = independent_dual_violation(&g, &w) / load * inf_norm(&g.wrench);
            assert!(
                load > 0.0 && needs <= 1e-5,
                "{label}: w = {w:?} does not separate: w'f_ext = {load:e}, dual-cone violation \
                 x |f_ext| / w'f_ext = {needs:e}"
            );
        }
        if model.is_lp() {
            continue;
        }
        for s in scales {
            let mut g = base.clone();
            g.wrench = [0.0; 6];
            g.margin = 0.05 * s;
            let label = format!("{model}, floor, no load, margin {:e}", g.margin);
            let inf = infeasible(&label, &g);
            assert!(
                inf.load.abs() <= 1e-12 * s && inf.margin_bound > 0.0,
                "{label}: {inf:?}"
            );
            assert!(
                inf.description.starts_with("with the margin eps = "),
                "{label}: {}",
                inf.description
            );
        }
    }
    for (model, _, p2, with_margin) in REFERENCE_OPTIMA {
        if let Some(p_margin) = with_margin {
            for s in scales {
                let grasp = reference::box_grasp(
                    model,
                    reference::EXAMPLE2_WRENCH.map(|x| x * s),
                    reference::REFERENCE_MARGIN * s,
                );
                let label = format!("{model}, Example 2, margin 0.05, load x {s:e}");
                expect_optimal(&label, &run(&label, &grasp), p_margin * s, 1e-7);
            }
        }
        let s = 1e-6;
        let mut mm = reference::box_grasp(model, reference::EXAMPLE2_WRENCH.map(|x| x * s), 0.0);
        to_millimetres(&mut mm);
        let label = format!("{model}, Example 2 in millimetres, load x 1e-6");
        expect_optimal(&label, &run(&label, &mm), p2 * s, 1e-7);
    }
}

/// Found by the `grasp` fuzz target (fuzz/README.md, `crash-35ef2e3c…`): eight point-cone
/// contacts far from the centre (|p| up to 7.8) with `μ` as small as 0.001 and a load of 5e-3,
/// so p* ≈ 1173 is 2e5 times the load. The formulations must agree on p* with each other and
/// with Clarabel (1e-10), or fail clearly.
fn fuzz_grasp_35ef2e3c() -> Grasp {
    let (n1, n2) = ([-0.5773502691896257; 3], [0.5773502691896257; 3]);
    let (t1a, t2a) = (
        [
            0.816496580927726,
            -0.40824829046386296,
            -0.40824829046386296,
        ],
        [0.0, 0.7071067811865475, -0.7071067811865475],
    );
    let t2b = [0.0, -0.7071067811865475, 0.7071067811865475];
    let far = Contact::new([2.8265069963335354; 3], n2, 1.7036192903700818).with_tangents(t1a, t2b);
    let small = 0.0010749111034571374;
    Grasp::builder(FrictionModel::PointCone)
        .wrench([
            -0.0010969639731731149,
            -0.0010969639731731149,
            -0.0010969639731731149,
            -0.005035967948722348,
            -0.005035967948722348,
            -0.005035967948722348,
        ])
        .contact(
            Contact::new(
                [-2.77228715407816, 0.12139920753044683, 2.8738617939622615],
                [
                    -0.6777687509106102,
                    0.23921312441152626,
                    -0.6952744791795159,
                ],
                0.0010000000000000002,
            )
            .with_tangents(
                [0.16697906958569295, 0.9709670854922301, 0.17129188308562862],
                [
                    -0.7160639012053098,
                    2.7755575615628914e-17,
                    0.6980347336563077,
                ],
            )
            .with_weight(1.1829251544975967),
        )
        .contact(
            Contact::new(
                [1.2149027444896403, -2.56927797726152, -4.518810548278455],
                n1,
                small,
            )
            .with_tangents(t1a, t2a),
        )
        .contacts([far.clone(), far.clone(), far.clone(), far])
        .contact(
            Contact::new(
                [2.8265069963335354, -4.518810548278455, -4.518810548278455],
                n1,
                small,
            )
            .with_tangents(t1a, t2a),
        )
        .contact(Contact::new([-4.518810548278455; 3], n1, small).with_tangents(t1a, t2a))
        .build()
        .unwrap()
}

/// An answer that is either optimal with `p*` within 1e-7 of `p` or a solver failure (said on
/// stderr): never a wrong optimum, never an infeasibility claim.
fn right_or_failure(label: &str, outcome: Result<GraspOutcome, GraspError>, p: f64) {
    match outcome {
        Ok(GraspOutcome::Optimal(s)) => assert!(
            rel(s.objective, p) <= 1e-7,
            "{label}: reported optimal p* = {} ({:?}), optimum {p}",
            s.objective,
            s.status
        ),
        Err(e) if e.is_solver_failure() => eprintln!("{label}: {e}"),
        other => panic!("{label}: {:?}", other.map(|_| ())),
    }
}

/// Clarabel at tolerance `tol` solves `g` and gets the reference `p` to 1e-9 (the reference
/// values below came from it).
fn clarabel_confirms(g: &Grasp, tol: f64, p: f64) {
    let r = clarabel_ref::solve(g, tol);
    assert!(
        r.solved() && rel(r.objective, p) <= 1e-9,
        "Clarabel: {}",
        r.objective
    );
}

/// Clarabel at 1e-10 (tests/common/clarabel_ref.rs): p* = 1172.926932733, equilibrium
/// residual 1.9e-11.
const FUZZ_35EF2E3C_P: f64 = 1172.926932733265;

/// Clarabel solves this grasp, so at least one of the two full-space formulations must answer
/// it, with Clarabel's p*; the other may fail, but only clearly (`right_or_failure`).
#[test]
fn fuzz_grasp_full_space_and_structured_match_clarabel() {
    let g = fuzz_grasp_35ef2e3c();
    clarabel_confirms(&g, 1e-10, FUZZ_35EF2E3C_P);
    let mut answered = 0;
    for f in [Formulation::FullSpace, Formulation::Structured] {
        let label = format!("{f:?}");
        let outcome = solve_with(&g, &ipm::Settings::default(), f);
        answered += usize::from(matches!(outcome, Ok(GraspOutcome::Optimal(_))));
        right_or_failure(&label, outcome, FUZZ_35EF2E3C_P);
    }
    assert!(
        answered >= 1,
        "Clarabel solves the grasp, but neither full-space formulation does"
    );
}

/// The reduced formulation of the grasp above can reach a feasible point (residuals 5e-13
/// and 8e-14) with p* = 1173.2034596, 2.4e-4 above the optimum 1172.9269327, where the dual
/// `z` has eigenvalues up to 1.4e8: an `‖A'z + q‖∞` of 3.4 is then 2.5e-8 relative to
/// `1 + ‖q‖ + ‖x‖ + ‖z‖`, and the dual objective is no bound (`(A'z + q)'x* = −0.55` at
/// Clarabel's optimum). ipm measures the dual residual relative to `‖q‖ + ‖A'z‖` instead, so
/// the reduced formulation must be optimal with the right p* or fail clearly — never a wrong
/// optimum.
#[test]
fn fuzz_grasp_reduced_is_optimal_or_fails() {
    let g = fuzz_grasp_35ef2e3c();
    right_or_failure(
        "reduced",
        solve_with(&g, &ipm::Settings::default(), Formulation::Reduced),
        FUZZ_35EF2E3C_P,
    );
    // `solve` tries all three formulations (structured first), and at least one of them
    // answers (the test above), so it must answer, with the right p*.
    match grasp_model::solve(&g, &ipm::Settings::default()) {
        Ok(GraspOutcome::Optimal(s)) => assert!(
            rel(s.objective, FUZZ_35EF2E3C_P) <= 1e-7,
            "solve: p* = {} from {:?}",
            s.objective,
            s.formulation
        ),
        other => panic!("solve: {:?}", other.map(|_| ())),
    }
}

/// Found by the `grasp` fuzz target (fuzz/README.md, `crash-5b25e86f…`).
fn fuzz_grasp_5b25e86f() -> Grasp {
    let s3 = 0.5773502691896258;
    let (ta, tb) = (
        [0.8164965809277258, -0.4082482904638631, -0.4082482904638631],
        [0.0, 0.7071067811865475, -0.7071067811865475],
    );
    let (tc, td) = (
        [
            0.816496580927726,
            -0.40824829046386296,
            -0.40824829046386296,
        ],
        [0.0, -0.7071067811865475, 0.7071067811865475],
    );
    let q = 0.0004431372549019609;
    let mid = Contact::new([q; 3], [0.5773502691896257; 3], 0.7696167476107557)
        .with_tangents(tc, td)
        .with_weight(2.164705882352941);
    Grasp::builder(FrictionModel::PointPyramid)
        .wrench([
            9.461282885236661,
            9.461282885236661,
            9.461282885236661,
            0.009461282885236663,
            0.009461282885236663,
            0.009461282885236663,
        ])
        .contact(
            Contact::new(
                [-0.0010000000000000002; 3],
                [-0.5788479150103415, 0.5743432619752415, 0.5788479150103415],
                0.0010364878184875507,
            )
            .with_tangents(
                [
                    0.40612201527149505,
                    0.8186145719590135,
                    -0.40612201527149505,
                ],
                [0.7071067811865475, 0.0, 0.7071067811865475],
            )
            .with_weight(0.0),
        )
        .contact(
            Contact::new([-0.0010000000000000002; 3], [-s3; 3], 0.0010000000000000002)
                .with_tangents(ta, tb)
                .with_weight(3.0),
        )
        .contact(
            Contact::new(
                [
                    0.0010000000000000002,
                    0.0010000000000000002,
                    -0.000992217898832685,
                ],
                [-s3; 3],
                0.0010000000000000002,
            )
            .with_tangents(ta, tb)
            .with_weight(2.1562829022659646),
        )
        .contacts([mid.clone(), mid.clone(), mid])
        .contact(
            Contact::new(
                [q; 3],
                [0.5786205212190588, 0.5767140939946696, 0.5767140939946696],
                0.7696167476107557,
            )
            .with_tangents(
                [-0.4084708021628277, 0.8169460531686945, -0.4071249808014099],
                [0.705939017341187, 0.0, -0.7082726196849339],
            )
            .with_weight(2.164705882352941),
        )
        .build()
        .unwrap()
}

/// Clarabel at 1e-12 (tests/common/clarabel_ref.rs): p* = 42973077.5706, equilibrium
/// residual 6.5e-9; the full-space formulation agrees.
const FUZZ_5B25E86F_P: f64 = 42973077.570606455;

#[test]
fn fuzz_lp_full_space_matches_clarabel() {
    let g = fuzz_grasp_5b25e86f();
    clarabel_confirms(&g, 1e-12, FUZZ_5B25E86F_P);
    match solve_with(&g, &ipm::Settings::default(), Formulation::FullSpace) {
        Ok(GraspOutcome::Optimal(s)) => assert!(
            rel(s.objective, FUZZ_5B25E86F_P) <= 1e-8,
            "p* = {}",
            s.objective
        ),
        other => panic!("{:?}", other.map(|_| ())),
    }
}

/// `grasp solve` on this LP (seven pyramid contacts within 1.7e-3 of the centre, three of
/// them with μ = 0.001, a load of 9.5: forces up to 8.3e6, p* = 4.3e7) picks the reduced LP
/// (`Formulation::auto`, at most 8 contacts). Its iterates reach a feasible point with
/// p* = 42979603.73, 1.5e-4 above the optimum 42973077.57, whose `z` (entries up to 3.7e6)
/// has `‖A'z + q‖∞ = 2.7e-3`: only 3.5e-10 relative to `1 + ‖q‖ + ‖x‖ + ‖z‖` with
/// `‖x‖ ≈ 8e6`, while at Clarabel's optimum `(A'z + q)'x* = −6526.25`, exactly the excess of
/// that p*. Measured relative to `‖q‖ + ‖A'z‖`, as ipm does, the dual residual stalls at
/// 3.3e-4: the reduced LP says so (MaxIterations), and [`grasp_model::solve`] (the CLI's
/// `--formulation auto`) falls back to the full-space LP, which is optimal with the right p*.
#[test]
fn fuzz_lp_reduced_is_optimal_or_fails() {
    let g = fuzz_grasp_5b25e86f();
    for f in [Formulation::Reduced, Formulation::auto(&g)] {
        let label = format!("{f:?}");
        right_or_failure(
            &label,
            solve_with(&g, &ipm::Settings::default(), f),
            FUZZ_5B25E86F_P,
        );
    }
    match grasp_model::solve(&g, &ipm::Settings::default()) {
        Ok(GraspOutcome::Optimal(s)) => assert!(
            rel(s.objective, FUZZ_5B25E86F_P) <= 1e-7 && s.formulation == Formulation::FullSpace,
            "solve: p* = {} from {:?}",
            s.objective,
            s.formulation
        ),
        other => panic!("solve: {:?}", other.map(|_| ())),
    }
}

/// Found by the `grasp` fuzz target in its run on 9e949d0 (fuzz/README.md): three inputs that
/// ran over the 5 s limit, `timeout-21d8abae…`, `timeout-971ffbc5…` and `timeout-9bdfcd47…`,
/// all soft-linear grasps with several contacts at one point, `μ = 0.001`, `μ_t ≈ 1e-7` and a
/// load of 1e-3. This is 9bdfcd47 decoded (positions, normals, coefficients as the target
/// builds them) with the contacts that do not matter dropped. The contacts must supply the net
/// force `1e-3 (1, 1, 1)`, but every normal has a negative component along `(1, 1, 1)` (−0.32
/// and −1 per unit length) and `μ = 0.001` leaves almost no tangential force. Clarabel (tests/common/clarabel_ref.rs, 1e-10) and our full-space
/// formulation (4 iterations) prove it infeasible. The reduced formulation runs to its
/// 200-iteration limit, and the structured one, which `solve` picks, detects infeasibility
/// and re-derives its certificate through the full-space formulation (through the reduced one
/// it would run 2 x 200 iterations and end in "did not converge", exit 3).
const FUZZ_9BDFCD47: &str = r#"
model = "soft-linear"
torsion_axis = "inward"

[wrench]
force = [-0.0010000000000000002, -0.0010000000000000002, -0.0010000000000000002]
torque = [-1.0550055623058777e-06, -1.0550055623058777e-06, -1.0550055623058777e-06]

[[contact]]
position = [-0.0008984007845518287, -0.0003502840624126587, -0.0010508843839439287]
normal = [0.5908508740147149, -0.5443278986213225, -0.5954849985167912]
friction = 0.0010000000000000002
torsion = 1.0550055623058782e-07
weight = 0.0

[[contact]]
position = [-0.0010550055623058773, -0.0010550055623058773, -0.0010550055623058773]
normal = [-0.5773502691896258, -0.5773502691896258, -0.5773502691896258]
friction = 0.0010000000000000002
torsion = 1.0550055623058782e-07
weight = 0.0

[[contact]]
position = [-0.0010550055623058773, -0.0010550055623058773, -0.0010550055623058773]
normal = [-0.5773502691896258, -0.5773502691896258, -0.5773502691896258]
friction = 0.0010000000000000002
torsion = 1.0550055623058782e-07
weight = 0.0
"#;

#[test]
fn fuzz_degenerate_soft_grasp_is_proved_infeasible() {
    let spec = grasp_model::parse_spec(FUZZ_9BDFCD47).unwrap();
    let g = Grasp::from_spec(&spec).unwrap();
    let r = clarabel_ref::solve(&g, 1e-10);
    assert!(r.infeasible(), "Clarabel: {:?}", r.status);
    let settings = ipm::Settings::default();
    let proved = |label: &str, outcome| match outcome {
        Ok(GraspOutcome::Infeasible(inf)) => {
            let w = inf.wrench_direction;
            let load: f64 = w.iter().zip(&g.wrench).map(|(a, b)| a * b).sum();
            let needs = independent_dual_violation(&g, &w) / load * inf_norm(&g.wrench);
            assert!(
                load > 0.0 && needs <= 1e-5,
                "{label}: w = {w:?} does not separate ({load:e}, {needs:e})"
            );
        }
        other => panic!("{label}: expected a verified infeasibility, got {other:?}"),
    };
    proved(
        "full-space",
        solve_with(&g, &settings, Formulation::FullSpace),
    );
    proved(
        "structured",
        solve_with(&g, &settings, Formulation::Structured),
    );
    proved("solve", grasp_model::solve(&g, &settings));
    // The reduced formulation alone may still fail, but only clearly.
    match solve_with(&g, &settings, Formulation::Reduced) {
        Ok(GraspOutcome::Infeasible(_)) => {}
        Err(e) if e.is_solver_failure() => eprintln!("reduced: {e}"),
        other => panic!("reduced: {other:?}"),
    }
}

/// Found by the `spec` fuzz target (`crash-8aedc439…`, a one-contact point-cone spec): the
/// full-space and structured formulations use the thin SVD of `W`, whose `U` would have only
/// `n = 3` columns here, too few to name the rank deficiency, so the thin SVD is used only
/// with at least 6 force components. Every formulation must report the deficiency.
#[test]
fn fewer_than_six_components_are_rank_deficient_in_every_formulation() {
    let g = Grasp::builder(FrictionModel::PointCone)
        .wrench([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
        .contact(Contact::new([-1.03, 0.0, 0.0], [-1.0, 0.0, 0.0], 0.5))
        .build()
        .unwrap();
    for f in [
        Formulation::Reduced,
        Formulation::FullSpace,
        Formulation::Structured,
    ] {
        match solve_with(&g, &ipm::Settings::default(), f) {
            Err(GraspError::RankDeficient { rank, .. }) => assert_eq!(rank, 3, "{f:?}"),
            other => panic!("{f:?}: {:?}", other.map(|_| ())),
        }
    }
}

/// A soft-linear grasp from the fuzz corpus (spec target, file 241cbd6e; torsion
/// coefficients 1.6e-6 to 2e-5, one μ = 0.0015): at the CLI's tolerance 1e-11 the structured
/// and the reduced problems may end almost-optimal with a duality gap twice what verification
/// allows, while the full-space problem converges; `solve` therefore tries all three
/// formulations.
const FUZZ_241CBD6E: &str = r#"
model = "soft-linear"
torsion_axis = "outward"
margin = 0.06902430778289971

[wrench]
force = [-0.6113972751185694, 0.5937870450715704, 0.6184118763215009]
torque = [0.010928242107993907, 0.010962701810028942, 0.010962701810028942]

[[contact]]
position = [-0.01219672636162658, 0.00041999178939135636, 0.009942390744247234]
normal = [-0.9238720499795399, 0.3260733389303679, -0.20034124114970442]
friction = 0.3382785290854183
torsion = 2.0034461610270897e-05
weight = 2.9570611123826964

[[contact]]
position = [0.007516956336729227, -0.013125894578895172, -0.015791739751027278]
normal = [-0.6749031762785422, -0.32360543996643976, -0.6631630432052601]
friction = 0.1084089735284706
torsion = 5.01936188429111e-06
weight = 1.0

[[contact]]
position = [-0.0011664284375883464, -0.0028158595504548115, 0.0047003697375911065]
normal = [0.5757612355089496, 0.578143148227672, 0.578143148227672]
friction = 10.00000000000001
torsion = 1.5899128227511051e-06
weight = 3.0

[[contact]]
position = [0.015882378486879768, 0.015882378486879768, 0.008756331992209552]
normal = [-0.7310912160257633, 0.5951264393745925, -0.3336617374037515]
friction = 0.0014647854382038806
torsion = 2.5683781161728266e-06
weight = 1.0
"#;

/// Clarabel at 1e-10 (tests/common/clarabel_ref.rs) on FUZZ_241CBD6E (ours, full-space at
/// 1e-11: 14904.560852896959).
const FUZZ_241CBD6E_P: f64 = 14904.56085322846;

#[test]
fn fuzz_soft_grasp_is_solved_by_some_formulation() {
    let g = Grasp::from_spec(&grasp_model::parse_spec(FUZZ_241CBD6E).unwrap()).unwrap();
    clarabel_confirms(&g, 1e-10, FUZZ_241CBD6E_P);
    let tol = 1e-11; // `grasp solve`'s default
    let settings = ipm::Settings {
        tol_feas: tol,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        ..ipm::Settings::default()
    };
    for f in [
        Formulation::Reduced,
        Formulation::FullSpace,
        Formulation::Structured,
    ] {
        right_or_failure(
            &format!("{f:?}"),
            solve_with(&g, &settings, f),
            FUZZ_241CBD6E_P,
        );
    }
    match grasp_model::solve(&g, &settings) {
        Ok(GraspOutcome::Optimal(s)) => assert!(
            rel(s.objective, FUZZ_241CBD6E_P) <= 1e-8,
            "solve: p* = {} from {:?}",
            s.objective,
            s.formulation
        ),
        other => panic!("solve: {:?}", other.map(|_| ())),
    }
}
