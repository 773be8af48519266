//! Grasps as grippers and hands make them, against the Clarabel reference of
//! `common::clarabel_ref` (written from docs/theory.md §3 independently of
//! `grasp_model::friction`, each contact under its own model, the normal-force limits as
//! orthant rows):
//!
//! * mixed hands: every contact draws its own model (or the hand's);
//! * normal-force limits: random `min_normal` / `max_normal` on random contacts;
//! * parallel-jaw pinches: two point contacts on a line (rank W = 5), loaded through the jaw
//!   line (balanceable: solved, the unresisted torque named) or with a torque about it (no
//!   solution: `RankDeficient` naming the load's component).
//!
//! Every optimum is within 1e-6 of Clarabel's and is checked here for equilibrium, friction
//! and limits; every infeasible answer comes with a verified certificate whose binding limits
//! exist on their contacts.

#![allow(non_snake_case)]

mod common;

use common::{box_point, clarabel_ref, rel, sphere_point};
use grasp_model::friction::RowKind;
use grasp_model::matrix::grasp_matrix;
use grasp_model::solve::{Formulation, GraspOutcome, solve_with};
use grasp_model::verify::{contact_margins, equilibrium_residual};
use grasp_model::{Contact, FrictionModel, Grasp, GraspError, InfeasibleGrasp};
use proptest::prelude::*;

fn model_of(k: usize) -> FrictionModel {
    FrictionModel::ALL[k % 4]
}

/// A random hand: 2–6 contacts on a sphere or a box, each with its own model (or the hand's),
/// friction, torsion and, on some contacts, normal-force limits.
fn random_hand() -> impl Strategy<Value = Grasp> {
    let contact = (
        (0.0..std::f64::consts::TAU, -0.9..0.9f64, 0..6usize),
        (-0.8..0.8f64, -0.8..0.8f64),
        (0.3..1.0f64, 0.05..0.5f64),
        (0..5usize, prop::option::weighted(0.3, 0.0..1.0f64)),
        prop::option::weighted(0.3, 0.5..6.0f64),
    );
    (
        0..4usize,
        any::<bool>(),
        prop::collection::vec(contact, 2..7),
        prop::array::uniform6(-1.0..1.0f64),
    )
        .prop_map(|(hand, on_sphere, raw, w)| {
            let contacts =
                raw.into_iter()
                    .map(|((theta, z, face), (u, v), (mu, mu_t), (own, lo), hi)| {
                        let (p, n) = if on_sphere {
                            sphere_point(theta, z, 0.1)
                        } else {
                            box_point(face, u, v, [0.1, 0.07, 0.05])
                        };
                        let mut c = Contact::new(p, n, mu).with_torsion(mu_t);
                        // own = 4: the hand's model; else a model of its own.
                        if own < 4 {
                            c = c.with_model(model_of(own));
                        }
                        let lo = lo.map(|lo| hi.map_or(lo, |hi: f64| lo.min(hi)));
                        c.with_normal_limits(lo, hi)
                    });
            let wrench = [w[0], w[1], w[2] - 1.0, 0.1 * w[3], 0.1 * w[4], 0.1 * w[5]];
            Grasp::builder(model_of(hand))
                .wrench(wrench)
                .contacts(contacts)
                .build()
                .unwrap()
        })
}

/// A parallel-jaw pinch: two point contacts of one model at `(±a, 0, 0)` with normals `∓x`
/// (rank W = 5: torque about the x axis is unresisted), a load `f` and a torque about the jaw
/// line `tx` (zero: balanceable).
fn pinch() -> impl Strategy<Value = (Grasp, bool)> {
    (
        prop_oneof![
            Just(FrictionModel::PointPyramid),
            Just(FrictionModel::PointCone)
        ],
        0.01..0.1f64,
        0.3..1.0f64,
        prop::array::uniform3(-1.0..1.0f64),
        prop::array::uniform2(-0.05..0.05f64),
        any::<bool>(),
        prop::option::weighted(0.3, 2.0..20.0f64),
    )
        .prop_map(|(model, a, mu, f, t, balanceable, hi)| {
            let tx = if balanceable { 0.0 } else { 0.02 };
            let grasp = Grasp::builder(model)
                .wrench([0.2 * f[0], 0.2 * f[1], f[2] - 1.0, tx, t[0], t[1]])
                .contact(
                    Contact::new([-a, 0.0, 0.0], [1.0, 0.0, 0.0], mu).with_normal_limits(None, hi),
                )
                .contact(
                    Contact::new([a, 0.0, 0.0], [-1.0, 0.0, 0.0], mu).with_normal_limits(None, hi),
                )
                .build()
                .unwrap();
            (grasp, balanceable)
        })
}

/// Equilibrium, friction and the normal-force limits of an answer, checked here.
fn assert_admissible(grasp: &Grasp, c: &[f64]) {
    let W = grasp_matrix(grasp);
    let scale = 1.0 + c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let eq = equilibrium_residual(grasp, W.as_ref(), c);
    assert!(eq <= 1e-7 * scale, "equilibrium residual {eq:e}");
    for (i, (m, r)) in contact_margins(grasp, c)
        .iter()
        .zip(grasp.ranges())
        .enumerate()
    {
        assert!(*m >= -1e-7 * scale, "contact {i}: margin {m:e}");
        let c1 = c[r.start];
        let contact = &grasp.contacts[i];
        if let Some(lo) = contact.min_normal {
            assert!(c1 >= lo - 1e-7 * scale, "contact {i}: c1 = {c1} < min {lo}");
        }
        if let Some(hi) = contact.max_normal {
            assert!(c1 <= hi + 1e-7 * scale, "contact {i}: c1 = {c1} > max {hi}");
        }
    }
}

/// A certificate's binding limits exist on their contacts, and its direction is unit.
fn assert_certificate(grasp: &Grasp, inf: &InfeasibleGrasp) {
    let w = inf.wrench_direction;
    assert!((w.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-12);
    assert!(inf.certificate_residual <= grasp_model::certificate::CERTIFICATE_TOLERANCE);
    for &(i, kind) in &inf.binding_limits {
        let c = &grasp.contacts[i];
        match kind {
            RowKind::MaxNormal => assert!(c.max_normal.is_some()),
            RowKind::MinNormal => assert!(c.min_normal.is_some()),
            RowKind::Pyramid => panic!("a pyramid row is not a limit"),
        }
    }
}

fn formulation_of(k: usize) -> Formulation {
    [
        Formulation::Reduced,
        Formulation::FullSpace,
        Formulation::Structured,
    ][k % 3]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Mixed hands with normal-force limits: our solver against Clarabel, every formulation.
    #[test]
    fn mixed_hands_with_limits_match_clarabel(grasp in random_hand(), f in 0..3usize) {
        let formulation = formulation_of(f);
        let reference = clarabel_ref::solve(&grasp, 1e-10);
        let ours = solve_with(&grasp, &ipm::Settings::default(), formulation);
        if reference.solved() {
            match ours {
                Ok(GraspOutcome::Optimal(sol)) => {
                    prop_assert!(rel(sol.objective, reference.objective) < 1e-6,
                        "{formulation:?}: ours {} vs Clarabel {}", sol.objective, reference.objective);
                    assert_admissible(&grasp, &sol.c);
                }
                // A rank-deficient hand whose load is outside the range of W: Clarabel, with
                // the dependent equality rows, may still call a nearby point optimal.
                Err(GraspError::RankDeficient { .. }) => {}
                other => prop_assert!(false, "{formulation:?}: Clarabel optimal ({}), ours {other:?}",
                    reference.objective),
            }
        } else if reference.infeasible() {
            match ours {
                Ok(GraspOutcome::Infeasible(inf)) => assert_certificate(&grasp, &inf),
                Err(GraspError::RankDeficient { .. }) => {}
                other => prop_assert!(false, "{formulation:?}: Clarabel infeasible, ours {other:?}"),
            }
        }
    }

    /// Parallel-jaw pinches: solved through the jaw line (the unresisted torque named),
    /// refused with a torque about it.
    #[test]
    fn pinches_balance_loads_through_the_jaw_line((grasp, balanceable) in pinch(), f in 0..3usize) {
        let formulation = formulation_of(f);
        let ours = solve_with(&grasp, &ipm::Settings::default(), formulation);
        if !balanceable {
            match ours {
                Err(GraspError::RankDeficient { rank: 5, load_outside, .. }) => {
                    // The load's torque about the jaw line (x axis) is what cannot be balanced.
                    prop_assert!((load_outside[3] - 0.02).abs() < 1e-9, "{load_outside:?}");
                }
                other => prop_assert!(false, "{formulation:?}: {other:?}"),
            }
            return Ok(());
        }
        let reference = clarabel_ref::solve(&grasp, 1e-10);
        match ours {
            Ok(GraspOutcome::Optimal(sol)) => {
                prop_assert!(reference.almost_solved(), "Clarabel: {:?}", reference.status);
                prop_assert!(rel(sol.objective, reference.objective) < 1e-6,
                    "{formulation:?}: ours {} vs Clarabel {}", sol.objective, reference.objective);
                assert_admissible(&grasp, &sol.c);
                let (dirs, description) = sol.unresisted.clone().expect("rank 5");
                prop_assert_eq!(dirs.len(), 1);
                prop_assert_eq!(description, "torque about the axis through contact 1 and contact 2");
            }
            Ok(GraspOutcome::Infeasible(inf)) => {
                prop_assert!(reference.infeasible(), "Clarabel: {:?}", reference.status);
                assert_certificate(&grasp, &inf);
            }
            Err(e) => prop_assert!(false, "{formulation:?}: {e}"),
        }
    }
}

/// A grasp that holds only because a limit is not binding becomes infeasible when it is, and
/// the certificate names that limit: the box grasp of examples/force-limits.toml.
#[test]
fn an_infeasible_answer_names_the_limits_that_bind() {
    let n = |y: f64| [0.0, -y.signum(), 0.0];
    let grasp = |fz: f64, hi2: f64| {
        let contacts = [(0.1, -0.1), (-0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]
            .into_iter()
            .enumerate()
            .map(|(i, (x, y))| {
                let hi = if i == 1 { hi2 } else { 3.0 };
                Contact::new([x, y, 0.0], n(y), 0.4).with_normal_limits(Some(0.2), Some(hi))
            });
        Grasp::builder(FrictionModel::PointCone)
            .force([0.3, 0.0, fz])
            .contacts(contacts)
            .build()
            .unwrap()
    };
    let st = ipm::Settings::default();
    // Feasible: finger 2 at its limit of 1 N (Clarabel: the same optimum).
    let g = grasp(-2.0, 1.0);
    let Ok(GraspOutcome::Optimal(sol)) = grasp_model::solve(&g, &st) else {
        panic!("feasible with finger 2 at its limit");
    };
    assert!((sol.forces[1][0] - 1.0).abs() < 1e-7, "{:?}", sol.forces[1]);
    let reference = clarabel_ref::solve(&g, 1e-10);
    assert!(rel(sol.objective, reference.objective) < 1e-7);
    assert_admissible(&g, &sol.c);
    // Heavier: infeasible, and the proof uses the upper limits.
    let g = grasp(-2.4, 1.0);
    assert!(clarabel_ref::solve(&g, 1e-10).infeasible());
    let Ok(GraspOutcome::Infeasible(inf)) = grasp_model::solve(&g, &st) else {
        panic!("infeasible");
    };
    assert_certificate(&g, &inf);
    assert!(
        inf.binding_limits.contains(&(1, RowKind::MaxNormal)),
        "{inf:?}"
    );
    assert!(
        inf.description.contains("max_normal = 1 of contact 2"),
        "{}",
        inf.description
    );
    // Without the limits the same load is held.
    let mut free = g.clone();
    for c in &mut free.contacts {
        c.max_normal = None;
    }
    assert!(matches!(
        grasp_model::solve(&free, &st),
        Ok(GraspOutcome::Optimal(_))
    ));
}
