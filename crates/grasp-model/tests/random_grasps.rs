//! Random grasps (3–12 contacts on a sphere or a box, all four models) against the Clarabel
//! reference of `common::clarabel_ref`: optima to 1e-6 relative, equilibrium and cone
//! feasibility of every optimal answer, and every infeasibility certificate re-checked
//! independently with Clarabel ([`clarabel_ref::min_separation`]).

#![allow(non_snake_case)]

mod common;

use common::{box_point, clarabel_outcome, clarabel_ref, rel, sphere_point};
use grasp_model::friction::min_normal_force;
use grasp_model::matrix::grasp_matrix;
use grasp_model::solve::{Formulation, GraspOutcome, solve_with};
use grasp_model::verify::{contact_margins, equilibrium_residual};
use grasp_model::{Contact, FrictionModel, Grasp, GraspError, InfeasibleGrasp, Reduction};
use proptest::prelude::*;

/// One random contact: on the unit-ish sphere (`θ`, `z`) or on a box face (`face`, `u`, `v`).
#[derive(Clone, Debug)]
struct RawContact {
    theta: f64,
    z: f64,
    face: usize,
    u: f64,
    v: f64,
    mu: f64,
    mu_t: f64,
}

fn raw_contact() -> impl Strategy<Value = RawContact> {
    (
        0.0..std::f64::consts::TAU,
        -1.0..1.0f64,
        0..6usize,
        -1.0..1.0f64,
        -1.0..1.0f64,
        0.2..1.0f64,
        0.2..1.0f64,
    )
        .prop_map(|(theta, z, face, u, v, mu, mu_t)| RawContact {
            theta,
            z,
            face,
            u,
            v,
            mu,
            mu_t,
        })
}

fn build(
    model: FrictionModel,
    on_sphere: bool,
    size: [f64; 3],
    raw: &[RawContact],
    wrench: [f64; 6],
    margin: bool,
) -> Grasp {
    let contacts = raw.iter().map(|r| {
        let (p, n) = if on_sphere {
            sphere_point(r.theta, r.z, size[0])
        } else {
            box_point(r.face, r.u, r.v, size)
        };
        Contact::new(p, n, r.mu).with_torsion(r.mu_t)
    });
    let eps = if margin && !model.is_lp() { 0.02 } else { 0.0 };
    Grasp::builder(model)
        .wrench(wrench)
        .margin(eps)
        .contacts(contacts)
        .build()
        .unwrap()
}

fn random_grasp() -> impl Strategy<Value = Grasp> {
    (
        prop::sample::select(FrictionModel::ALL.to_vec()),
        any::<bool>(),
        (0.05..0.2f64, 0.05..0.2f64, 0.05..0.2f64),
        prop::collection::vec(raw_contact(), 3..=12),
        prop::array::uniform6(-1.0..1.0f64),
        any::<bool>(),
    )
        .prop_map(|(model, sphere, (a, b, c), raw, wrench, margin)| {
            build(model, sphere, [a, b, c], &raw, wrench, margin)
        })
}

/// Checks an optimal answer's equilibrium and cone feasibility from scratch.
fn assert_feasible(grasp: &Grasp, c: &[f64]) {
    let W = grasp_matrix(grasp);
    let cmax = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(equilibrium_residual(grasp, W.as_ref(), c) <= 1e-8 * (1.0 + cmax));
    let margins = contact_margins(grasp, c);
    assert!(
        margins.iter().all(|&m| m >= -1e-8 * (1.0 + cmax)),
        "{margins:?}"
    );
}

/// Re-checks an infeasibility direction with Clarabel: over the friction cones with a bound
/// on the total normal force, `w'(W c) + w'f_ext` stays positive, so nothing balances.
fn assert_certificate(grasp: &Grasp, inf: &InfeasibleGrasp) {
    let c1min: f64 = grasp
        .contacts
        .iter()
        .map(|c| min_normal_force(grasp.model, c, grasp.margin))
        .sum();
    let sep = clarabel_ref::min_separation(grasp, &inf.wrench_direction, 100.0 * (1.0 + c1min));
    assert!(sep.almost_solved(), "{:?}", sep.status);
    assert!(
        sep.objective > 0.0,
        "separation {} for {inf:?}",
        sep.objective
    );
}

fn deficient(grasp: &Grasp) -> bool {
    matches!(Reduction::new(grasp), Err(GraspError::RankDeficient { .. }))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Clarabel's answers, passed through `grasp_model::solve::interpret`, verify: the model
    /// (W, LMIs, reduction, certificate reading) agrees with an independent SOC formulation.
    #[test]
    fn clarabel_answers_verify_in_our_model(grasp in random_grasp(), full in any::<bool>()) {
        prop_assume!(!deficient(&grasp));
        let formulation = if full { Formulation::FullSpace } else { Formulation::Reduced };
        let (ans, out) = clarabel_outcome(&grasp, formulation, 1e-9);
        if ans.solved() {
            match out {
                Ok(GraspOutcome::Optimal(sol)) => {
                    prop_assert!(rel(sol.objective, ans.objective) < 1e-7);
                    assert_feasible(&grasp, &sol.c);
                }
                other => prop_assert!(false, "{other:?}"),
            }
        } else if ans.infeasible() {
            match out {
                Ok(GraspOutcome::Infeasible(inf)) => assert_certificate(&grasp, &inf),
                other => prop_assert!(false, "{other:?}"),
            }
        }
    }

    /// Our solver against Clarabel.
    #[test]
    fn our_solver_matches_clarabel(grasp in random_grasp(), full in any::<bool>()) {
        prop_assume!(!deficient(&grasp));
        let formulation = if full { Formulation::FullSpace } else { Formulation::Reduced };
        let reference = clarabel_ref::solve(&grasp, 1e-10);
        let ours = solve_with(&grasp, &ipm::Settings::default(), formulation);
        if reference.almost_solved() {
            match ours {
                Ok(GraspOutcome::Optimal(sol)) => {
                    prop_assert!(rel(sol.objective, reference.objective) < 1e-6,
                        "ours {} vs Clarabel {}", sol.objective, reference.objective);
                    assert_feasible(&grasp, &sol.c);
                }
                other => prop_assert!(false, "Clarabel optimal ({}), ours {other:?}", reference.objective),
            }
        } else if reference.infeasible() {
            match ours {
                Ok(GraspOutcome::Infeasible(inf)) => assert_certificate(&grasp, &inf),
                other => prop_assert!(false, "Clarabel infeasible, ours {other:?}"),
            }
        }
    }
}
