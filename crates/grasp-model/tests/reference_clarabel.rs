//! The model checked against docs/theory.md §9–§11 with Clarabel as the solver (no `ipm` needed).
//!
//! Reference values: docs/theory.md §11's table of optima (Clarabel at 1e-11, cross-checked with
//! SCS and CVXOPT), Example 2's published point and true optimum (docs/theory.md §10).
#![allow(non_snake_case)]

mod common;

use common::{clarabel_outcome, clarabel_ref, cone_margin, objective, rel, slacks};
use grasp_model::reduce::full_space_problem;
use grasp_model::reference::{
    self, EXAMPLE1_WRENCH, EXAMPLE2_WRENCH, REFERENCE_MARGIN, REFERENCE_OPTIMA,
};
use grasp_model::solve::{Formulation, GraspOutcome};
use grasp_model::verify::{contact_margins, equilibrium_residual};
use grasp_model::{FrictionModel, Grasp, Reduction};

/// Every case of docs/theory.md §11's table: (grasp, reference p*).
fn table_cases() -> Vec<(Grasp, f64)> {
    let mut cases = Vec::new();
    for (model, p1, p2, p_eps) in REFERENCE_OPTIMA {
        cases.push((reference::box_grasp(model, EXAMPLE1_WRENCH, 0.0), p1));
        cases.push((reference::box_grasp(model, EXAMPLE2_WRENCH, 0.0), p2));
        if let Some(p) = p_eps {
            cases.push((
                reference::box_grasp(model, EXAMPLE2_WRENCH, REFERENCE_MARGIN),
                p,
            ));
        }
    }
    cases
}

#[test]
fn clarabel_on_our_grasps_reproduces_the_reference_table() {
    // docs/theory.md §11's table; Example 1's exact value 2.5·√2 (docs/theory.md §9).
    assert!((REFERENCE_OPTIMA[0].1 - 2.5 * 2f64.sqrt()).abs() < 1e-9);
    for (grasp, p_ref) in table_cases() {
        let ans = clarabel_ref::solve(&grasp, 1e-10);
        assert!(ans.solved(), "{}: {:?}", grasp.name, ans.status);
        assert!(
            rel(ans.objective, p_ref) < 1e-8,
            "{} eps={}: p = {} vs {}",
            grasp.name,
            grasp.margin,
            ans.objective,
            p_ref
        );
    }
}

#[test]
fn reduction_identities_hold() {
    // docs/theory.md §5: W V_η = 0, V_ηᵀ V_η = I, W c0 = −f_ext, c0 ⟂ null(W) (least norm).
    for model in FrictionModel::ALL {
        for wrench in [EXAMPLE1_WRENCH, EXAMPLE2_WRENCH] {
            let grasp = reference::box_grasp(model, wrench, 0.0);
            let red = Reduction::new(&grasp).unwrap();
            let n = grasp.components();
            assert_eq!(red.free_parameters(), n - 6);
            let WV = red.W() * red.V_eta();
            assert!(
                WV.norm_max() < 1e-14,
                "{model}: ‖W V_η‖ = {:e}",
                WV.norm_max()
            );
            let VtV = red.V_eta().transpose() * red.V_eta();
            let I = faer::Mat::<f64>::identity(n - 6, n - 6);
            assert!((&VtV - &I).norm_max() < 1e-14);
            assert!(equilibrium_residual(&grasp, red.W(), &red.c0) < 1e-14);
            assert!(red.phi_of(&red.c0).iter().all(|v| v.abs() < 1e-14));
        }
    }
}

#[test]
fn clarabel_optimum_is_feasible_and_optimal_in_our_conic_problems() {
    for (grasp, p_ref) in table_cases() {
        let ans = clarabel_ref::solve(&grasp, 1e-10);
        let red = Reduction::new(&grasp).unwrap();
        let c = &ans.c;
        // Friction margins in our LMI / LP form: the optimum sits on the boundary, not outside.
        let margins = contact_margins(&grasp, c);
        assert!(
            margins.iter().all(|&m| m > -1e-8),
            "{}: {margins:?}",
            grasp.name
        );
        // Reduced problem: φ = V_ηᵀ(c − c0) maps back to c, is feasible, has objective p*.
        let phi = red.phi_of(c);
        let back = red.back_map(&phi);
        assert!(back.iter().zip(c).all(|(a, b)| (a - b).abs() < 1e-9));
        let reduced = red.conic_problem(&grasp);
        reduced.validate().unwrap();
        for (k, s) in slacks(&reduced, &phi).iter().enumerate() {
            assert!(
                cone_margin(&reduced, k, s) > -1e-8,
                "{} block {k}",
                grasp.name
            );
        }
        let w = grasp.objective_vector();
        let offset: f64 = w.iter().zip(&red.c0).map(|(a, b)| a * b).sum();
        assert!(rel(objective(&reduced, &phi) + offset, p_ref) < 1e-8);
        // Full-space problem: the same point.
        let full = full_space_problem(&grasp, &red);
        full.validate().unwrap();
        for (k, s) in slacks(&full, c).iter().enumerate() {
            assert!(
                cone_margin(&full, k, s) > -1e-8,
                "{} full block {k}",
                grasp.name
            );
        }
        assert!(rel(objective(&full, c), p_ref) < 1e-8);
    }
}

#[test]
fn interpret_turns_clarabel_answers_into_verified_optima() {
    for formulation in [Formulation::Reduced, Formulation::FullSpace] {
        for (grasp, p_ref) in table_cases() {
            let (_, out) = clarabel_outcome(&grasp, formulation, 1e-10);
            match out {
                Ok(GraspOutcome::Optimal(sol)) => {
                    assert!(
                        rel(sol.objective, p_ref) < 1e-8,
                        "{}: {}",
                        grasp.name,
                        sol.objective
                    );
                    assert!(
                        sol.residuals.equilibrium < 1e-9 && sol.residuals.friction < 1e-8,
                        "{:?}",
                        sol.residuals
                    );
                    assert_eq!(sol.forces.len(), 4);
                    assert_eq!(sol.forces[0].len(), grasp.components_per_contact());
                }
                other => panic!("{} ({formulation:?}): {other:?}", grasp.name),
            }
        }
    }
}

#[test]
fn example_2_published_point_is_feasible_but_not_optimal() {
    // docs/theory.md §10, docs/errata.md §1: the thesis' c* balances the corrected wrench and satisfies the elliptic
    // LMI (to its 6 printed digits), with p = 6.418873 > p* = 6.3964687.
    let grasp = reference::example2();
    let c = [
        2.706396, -1.636606, 0.499748, -0.015208, //
        0.003041, -0.000633, 0.000252, -0.000172, //
        3.699481, 0.638543, 0.500059, -0.541217, //
        0.009955, -0.001303, -0.000059, 0.000907,
    ];
    let red = Reduction::new(&grasp).unwrap();
    assert!(equilibrium_residual(&grasp, red.W(), &c) < 5e-6);
    assert!(contact_margins(&grasp, &c).iter().all(|&m| m > -5e-6));
    assert!((grasp.objective(&c) - 6.418873).abs() < 1e-12);
    // With the printed wrench [1, −1, 1, 0, 0.5, 0.5] it does not balance (the erratum).
    let mut printed = grasp.clone();
    printed.wrench = [1.0, -1.0, 1.0, 0.0, 0.5, 0.5];
    assert!(equilibrium_residual(&printed, red.W(), &c) > 1.0);
}

#[test]
fn example_2_optimum_matches_problem_md() {
    // docs/theory.md §10–§11 (Clarabel, SCS, CVXOPT agree): C1* = (2.698234, −1.631621, 0.5, 0),
    // C2* = 0, C3* = (3.698234, 0.631621, 0.5, −0.525) with s = −1, C4* = 0.
    // The objective grows only quadratically when torsion moves between contacts 1 and 3
    // (c14 − c34 is fixed by the y-torque row), so c is known to ~√(gap) ≈ 1e-5 while p* is
    // known to 1e-10: compare c to 1e-5.
    let ans = clarabel_ref::solve(&reference::example2(), 1e-10);
    let expect = [
        [2.698234, -1.631621, 0.5, 0.0],
        [0.0; 4],
        [3.698234, 0.631621, 0.5, -0.525],
        [0.0; 4],
    ];
    for (k, (got, want)) in ans.c.iter().zip(expect.iter().flatten()).enumerate() {
        assert!((got - want).abs() < 1e-5, "c[{}][{}] = {got}", k / 4, k % 4);
    }
}
