//! Grasps that cannot work: `rank W < 6` (docs/theory.md §6) and infeasible wrenches, with the
//! directions reported and verified.

#![allow(non_snake_case)]

mod common;

use common::clarabel_outcome;
use grasp_model::reduce::GraspSvd;
use grasp_model::solve::{Formulation, GraspOutcome, check, solve_with};
use grasp_model::{Contact, FrictionModel, Grasp, GraspError, InfeasibleGrasp, Reduction};

fn grasp(model: FrictionModel, contacts: Vec<Contact>, wrench: [f64; 6], eps: f64) -> Grasp {
    let contacts = contacts
        .into_iter()
        .map(|c| c.with_torsion(0.3))
        .collect::<Vec<_>>();
    Grasp::builder(model)
        .wrench(wrench)
        .margin(eps)
        .contacts(contacts)
        .build()
        .unwrap()
}

/// `W`'s rank and its deficiency (the directions no contact force opposes), whatever the load.
fn rank_deficiency(g: &Grasp) -> (usize, Vec<[f64; 6]>, String) {
    let svd = GraspSvd::new(g).unwrap();
    let (directions, description) = svd.deficiency(g).expect("rank < 6");
    (svd.rank, directions, description)
}

/// `‖Wᵀ u‖∞`: a left null vector of W moves no contact along any force direction.
fn wt_u(g: &Grasp, u: &[f64; 6]) -> f64 {
    let W = grasp_model::matrix::grasp_matrix(g);
    (0..W.ncols())
        .map(|j| (0..6).map(|r| W[(r, j)] * u[r]).sum::<f64>().abs())
        .fold(0.0, f64::max)
}

#[test]
fn two_point_contacts_cannot_resist_torque_about_their_line() {
    // A pinch: rotation about the line through both contacts is unopposed (rank 5).
    let pinch = vec![
        Contact::new([0.1, -0.05, 0.0], [0.0, 1.0, 0.0], 0.5),
        Contact::new([0.1, 0.05, 0.0], [0.0, -1.0, 0.0], 0.5),
    ];
    for model in FrictionModel::ALL {
        let g = grasp(model, pinch.clone(), [0.0, 0.0, -1.0, 0.0, 0.0, 0.0], 0.0);
        if model.is_soft() {
            // Soft fingers resist torsion about their normals, here the pinch line: full rank.
            assert!(Reduction::new(&g).is_ok(), "{model}");
            continue;
        }
        let (rank, dirs, description) = rank_deficiency(&g);
        assert_eq!(rank, 5);
        assert_eq!(
            description,
            "torque about the axis through contact 1 and contact 2"
        );
        assert_eq!(dirs.len(), 1);
        let u = dirs[0];
        assert!(wt_u(&g, &u) < 1e-12);
        // u = ±[q × ω; ω] with ω along y and q = (0.1, 0, 0): ∝ (0, 0, 0.1, 0, 1, 0).
        let s = u[4].signum() / (1.0f64 + 0.01).sqrt();
        let expect = [0.0, 0.0, 0.1 * s, 0.0, s, 0.0];
        assert!(
            u.iter().zip(&expect).all(|(a, b)| (a - b).abs() < 1e-12),
            "{u:?}"
        );
        // The load (gravity at the origin, 0.1 from the jaw line) has a torque about it.
        let Err(GraspError::RankDeficient { load_outside, .. }) = Reduction::new(&g) else {
            panic!("{model}: the load has a torque about the jaw line");
        };
        // U_⊥ U_⊥ᵀ f_ext = u (u · f_ext) with f_ext = (0, 0, −1, 0, 0, 0).
        let expect_outside = u.map(|x| x * -u[2]);
        assert!(
            load_outside
                .iter()
                .zip(&expect_outside)
                .all(|(a, b)| (a - b).abs() < 1e-12),
            "{load_outside:?}"
        );
        let msg = GraspError::RankDeficient {
            rank,
            directions: dirs,
            description,
            load_outside: [0.0, 0.0, -0.0099, 0.0, -0.099, 0.0],
        }
        .to_string();
        assert_eq!(
            msg,
            "the grasp matrix W has rank 5 < 6: the contacts cannot resist torque about the axis \
             through contact 1 and contact 2, and the external wrench has the component \
             (0, 0, -0.0099, 0, -0.099, 0) (force; torque) in these directions"
        );
    }
}

#[test]
fn collinear_contacts_and_single_contacts_are_described() {
    let line = vec![
        Contact::new([0.0, 0.0, -0.1], [0.0, 0.0, 1.0], 0.5),
        Contact::new([0.0, 0.0, 0.1], [0.0, 0.0, -1.0], 0.5),
        Contact::new([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.5).named("palm"),
    ];
    let g = grasp(FrictionModel::PointCone, line, [0.0; 6], 0.0);
    let (rank, _, description) = rank_deficiency(&g);
    assert_eq!(rank, 5);
    assert_eq!(
        description,
        "torque about the axis through contact 1, contact 2 and contact 3 (\"palm\")"
    );

    let single = vec![Contact::new([0.0, 0.0, -0.1], [0.0, 0.0, 1.0], 0.5)];
    let g = grasp(FrictionModel::PointPyramid, single.clone(), [0.0; 6], 0.0);
    let (rank, dirs, description) = rank_deficiency(&g);
    assert_eq!((rank, dirs.len()), (3, 3));
    assert_eq!(description, "torque about any axis through contact 1");
    assert!(dirs.iter().all(|u| wt_u(&g, u) < 1e-12));

    let g = grasp(FrictionModel::SoftElliptic, single, [0.0; 6], 0.0);
    let (rank, _, description) = rank_deficiency(&g);
    assert_eq!(rank, 4);
    assert_eq!(
        description,
        "torque about any axis through contact 1 perpendicular to (0, 0, 1)"
    );
}

#[test]
fn a_pinch_balances_a_load_through_its_jaw_line_and_refuses_one_with_torque_about_it() {
    // A parallel-jaw pinch: rank 5, torque about the jaw line (the y axis) is unresisted.
    let pinch = vec![
        Contact::new([0.0, -0.05, 0.0], [0.0, 1.0, 0.0], 0.5),
        Contact::new([0.0, 0.05, 0.0], [0.0, -1.0, 0.0], 0.5),
    ];
    for model in [FrictionModel::PointPyramid, FrictionModel::PointCone] {
        for formulation in [
            Formulation::Reduced,
            Formulation::FullSpace,
            Formulation::Structured,
        ] {
            // Gravity through the jaw line: balanced by friction, half the load per finger.
            let g = grasp(model, pinch.clone(), [0.0, 0.0, -1.0, 0.0, 0.0, 0.0], 0.0);
            let Ok(GraspOutcome::Optimal(sol)) =
                solve_with(&g, &ipm::Settings::default(), formulation)
            else {
                panic!("{model} {formulation:?}: the pinch holds a load through its jaw line");
            };
            // Each finger carries 0.5 along z with tangential force ≤ μ' c1, μ' = μ (cone)
            // or μ/√2 (pyramid): the least total normal force is 1/μ'.
            let mu_eff = if model.is_lp() {
                0.5 / 2f64.sqrt()
            } else {
                0.5
            };
            assert!(
                (sol.objective - 1.0 / mu_eff).abs() < 1e-7,
                "{model} {formulation:?}: p* = {}",
                sol.objective
            );
            assert!(sol.residuals.equilibrium < 1e-9);
            let (dirs, description) = sol.unresisted.expect("rank 5");
            assert_eq!(dirs.len(), 1);
            assert_eq!(
                description,
                "torque about the axis through contact 1 and contact 2"
            );
            // A torque about the jaw line: no contact force balances it.
            let g = grasp(model, pinch.clone(), [0.0, 0.0, -1.0, 0.0, 0.2, 0.0], 0.0);
            let e = solve_with(&g, &ipm::Settings::default(), formulation).unwrap_err();
            let GraspError::RankDeficient {
                rank, load_outside, ..
            } = e
            else {
                panic!("{model} {formulation:?}: {e}");
            };
            assert_eq!(rank, 5);
            assert!(
                (load_outside[4] - 0.2).abs() < 1e-12
                    && load_outside
                        .iter()
                        .enumerate()
                        .all(|(k, x)| k == 4 || x.abs() < 1e-12),
                "{load_outside:?}"
            );
        }
    }
    let g = grasp(
        FrictionModel::PointCone,
        pinch.clone(),
        [0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
        0.0,
    );
    let report = check(&g).unwrap();
    assert_eq!(report.rank, 5);
    assert!(report.load_outside.is_none());
    // 6 components, rank 5: one free parameter, two 3×3 blocks; full space 5 equality rows.
    let reduced = report.reduced.clone().unwrap();
    assert_eq!(
        (reduced.variables, reduced.psd_orders.clone()),
        (1, vec![3, 3])
    );
    assert_eq!(report.full_space.equalities, 5);
    let g = grasp(
        FrictionModel::PointCone,
        pinch,
        [0.0, 0.0, -1.0, 0.0, 0.2, 0.0],
        0.0,
    );
    let report = check(&g).unwrap();
    assert!(report.reduced.is_none() && report.load_outside.is_some());
    let (_, description) = report.deficiency.unwrap();
    assert_eq!(
        description,
        "torque about the axis through contact 1 and contact 2"
    );

    // Example 2 (docs/theory.md §5, §10): n = 16, 10 free parameters, four 4×4 blocks.
    let report = check(&grasp_model::reference::example2()).unwrap();
    assert_eq!((report.rank, report.components), (6, 16));
    let reduced = report.reduced.unwrap();
    assert_eq!(
        (
            reduced.variables,
            reduced.equalities,
            reduced.psd_orders.clone()
        ),
        (10, 0, vec![4; 4])
    );
    assert_eq!(
        (report.full_space.variables, report.full_space.equalities),
        (16, 6)
    );
    let report = check(&grasp_model::reference::example1()).unwrap();
    assert_eq!(report.reduced.unwrap().inequalities, 20);
}

/// Three contacts under the object, pushing up (inward normal +z).
fn floor(model: FrictionModel, wrench: [f64; 6], eps: f64) -> Grasp {
    let n = [0.0, 0.0, 1.0];
    let contacts = vec![
        Contact::new([0.1, 0.0, -0.05], n, 0.5),
        Contact::new([-0.05, 0.08, -0.05], n, 0.5),
        Contact::new([-0.05, -0.08, -0.05], n, 0.5),
    ];
    grasp(model, contacts, wrench, eps)
}

/// The load pulls the object up; floor contacts can only push: no solution.
const PULL_UP: [f64; 6] = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];

fn assert_pull_up_certificate(model: FrictionModel, inf: &InfeasibleGrasp) {
    let w = inf.wrench_direction;
    assert!((w.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-12);
    assert!(inf.load > 0.0, "{model}: {inf:?}");
    assert!(inf.certificate_residual <= grasp_model::certificate::CERTIFICATE_TOLERANCE);
    assert!(w[2] > 0.5, "{model}: w = {w:?}");
    assert!(
        inf.description
            .starts_with("the contacts cannot resist the external wrench along force ("),
        "{}",
        inf.description
    );
}

#[test]
fn floor_grasp_pulled_up_is_infeasible_with_a_verified_direction_clarabel() {
    for model in FrictionModel::ALL {
        for formulation in [Formulation::Reduced, Formulation::FullSpace] {
            let (ans, out) = clarabel_outcome(&floor(model, PULL_UP, 0.0), formulation, 1e-10);
            assert!(ans.infeasible(), "{model}: {:?}", ans.status);
            match out {
                Ok(GraspOutcome::Infeasible(inf)) => assert_pull_up_certificate(model, &inf),
                other => panic!("{model} {formulation:?}: {other:?}"),
            }
        }
    }
}

#[test]
fn a_hand_made_certificate_reads_as_the_floor() {
    // Z_i = I/(3μ) on each point-cone block gives ⟨P_i(c), Z_i⟩ = c_i1, so g = Σ e_{i1} = Wᵀ e_z:
    // w = (0, 0, 1, 0, 0, 0) exactly.
    let g = floor(FrictionModel::PointCone, PULL_UP, 0.0);
    let red = Reduction::new(&g).unwrap();
    let z: Vec<Vec<f64>> = (0..3)
        .map(|_| {
            (0..9)
                .map(|k| if k % 4 == 0 { 1.0 / 1.5 } else { 0.0 })
                .collect()
        })
        .collect();
    let inf = grasp_model::certificate::interpret_certificate(&g, &red, &z).unwrap();
    let e = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    assert!(
        inf.wrench_direction
            .iter()
            .zip(&e)
            .all(|(a, b)| (a - b).abs() < 1e-12),
        "{inf:?}"
    );
    assert!((inf.load - 1.0).abs() < 1e-12);
    assert!(inf.certificate_residual < 1e-12);
    assert_eq!(
        inf.description,
        "the contacts cannot resist the external wrench along force (0, 0, 1): with these friction limits \
         their wrench has no negative component along it, but balancing the external wrench needs -1"
    );
    // A certificate of the wrong sign is refused.
    let neg: Vec<Vec<f64>> = z.iter().map(|b| b.iter().map(|v| -v).collect()).collect();
    assert!(grasp_model::certificate::interpret_certificate(&g, &red, &neg).is_err());
    // So is the same functional against a wrench it does not contradict (gravity).
    let down = floor(
        FrictionModel::PointCone,
        [0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
        0.0,
    );
    let red = Reduction::new(&down).unwrap();
    assert!(grasp_model::certificate::interpret_certificate(&down, &red, &z).is_err());
}

#[test]
fn margin_alone_can_make_a_grasp_infeasible_clarabel() {
    // No load: the forces must be zero, but the margin needs λ_min(P_i) ≥ ε > 0.
    for model in [
        FrictionModel::PointCone,
        FrictionModel::SoftLinear,
        FrictionModel::SoftElliptic,
    ] {
        let (ans, out) =
            clarabel_outcome(&floor(model, [0.0; 6], 0.05), Formulation::FullSpace, 1e-10);
        assert!(ans.infeasible(), "{model}: {:?}", ans.status);
        match out {
            Ok(GraspOutcome::Infeasible(inf)) => {
                assert!(inf.margin_bound > 0.0 && inf.load.abs() < 1e-9, "{inf:?}");
                assert!(
                    inf.description.starts_with("with the margin eps = 0.05"),
                    "{}",
                    inf.description
                );
            }
            other => panic!("{model}: {other:?}"),
        }
    }
}

#[test]
fn floor_grasp_pulled_up_is_infeasible_with_our_solver() {
    let settings = ipm::Settings::default();
    for model in FrictionModel::ALL {
        for formulation in [
            Formulation::Reduced,
            Formulation::FullSpace,
            Formulation::Structured,
        ] {
            match solve_with(&floor(model, PULL_UP, 0.0), &settings, formulation) {
                Ok(GraspOutcome::Infeasible(inf)) => assert_pull_up_certificate(model, &inf),
                other => panic!("{model} {formulation:?}: {other:?}"),
            }
        }
    }
}

#[test]
fn floor_grasp_under_gravity_is_feasible_with_our_solver() {
    // Gravity through the centroid of the three contacts' projection: each normal force is
    // determined by statics, p* = 1 (total normal force = weight).
    let settings = ipm::Settings::default();
    for model in FrictionModel::ALL {
        match solve_with(
            &floor(model, [0.0, 0.0, -1.0, 0.0, 0.0, 0.0], 0.0),
            &settings,
            Formulation::Reduced,
        ) {
            Ok(GraspOutcome::Optimal(sol)) => assert!(
                (sol.objective - 1.0).abs() < 1e-8,
                "{model}: {}",
                sol.objective
            ),
            other => panic!("{model}: {other:?}"),
        }
    }
}
