//! Spec text → parse → validate → model → check → solve, with the invariants a caller relies
//! on: a valid spec survives a TOML round trip, every vertex of its uncertainty box is a valid
//! spec, and an answer is never reported without passing its own checks (an optimum has finite
//! forces within the verification tolerance; an infeasibility certificate is a finite unit
//! direction within CERTIFICATE_TOLERANCE).
#![no_main]

use grasp_model::certificate::CERTIFICATE_TOLERANCE;
use grasp_model::matrix::grasp_matrix;
use grasp_model::solve::{Formulation, solve_with, verify_tolerance};
use grasp_model::verify::{check_feasible, residuals};
use grasp_model::{Grasp, GraspOutcome, parse_spec};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(spec) = parse_spec(text) else {
        return;
    };
    let toml = spec.to_toml().expect("a valid spec serialises");
    let again = parse_spec(&toml).unwrap_or_else(|e| panic!("round trip fails: {e}\n{toml}"));
    assert_eq!(again, spec, "round trip changes the spec:\n{toml}");

    let grasp = Grasp::from_spec(&spec).expect("a validated spec builds its grasp");
    for u in spec.uncertain_parameters().expect("validated") {
        for v in [u.lower, u.upper] {
            let mut vertex = spec.clone();
            vertex
                .set(u.parameter, v)
                .unwrap_or_else(|e| panic!("vertex {} = {v} rejected: {e}", u.parameter));
            Grasp::from_spec(&vertex)
                .unwrap_or_else(|e| panic!("vertex {} = {v} invalid: {e}", u.parameter));
        }
    }

    let _ = grasp_model::check(&grasp);
    let settings = ipm::Settings::default();
    // The thesis' reduced problem and whatever `solve` picks (the CLI's default).
    let mut formulations = vec![Formulation::Reduced, Formulation::auto(&grasp)];
    formulations.dedup();
    for formulation in formulations {
        check_outcome(&grasp, &settings, formulation);
    }
});

fn check_outcome(grasp: &Grasp, settings: &ipm::Settings, formulation: Formulation) {
    match solve_with(grasp, settings, formulation) {
        Ok(GraspOutcome::Optimal(sol)) => {
            assert!(sol.c.iter().all(|x| x.is_finite()), "{:?}", sol.c);
            assert!(sol.objective.is_finite());
            let w_mat = grasp_matrix(grasp);
            let res = residuals(grasp, w_mat.as_ref(), &sol.c, sol.info.gap_abs);
            check_feasible(grasp, &sol.c, &res, verify_tolerance(settings)).unwrap_or_else(|e| {
                panic!("{formulation:?}: optimal answer fails its checks: {e}")
            });
        }
        Ok(GraspOutcome::Infeasible(inf)) => {
            let w = inf.wrench_direction;
            let n = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-9, "direction not unit: {w:?}");
            assert!(inf.certificate_residual <= CERTIFICATE_TOLERANCE);
            assert!(inf.load.is_finite() && inf.margin_bound.is_finite());
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}
