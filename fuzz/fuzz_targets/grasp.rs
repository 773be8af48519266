//! Structure-aware: bytes → a valid `Grasp` directly (no TOML), 1–8 contacts, any model, a
//! margin now and then → `solve_with` for the reduced, the full-space and the auto
//! formulation. Each answer must pass its own checks (as in the `spec` target), and two
//! verified answers must not contradict each other: one optimal and one infeasible, or two
//! optima (status Optimal) whose `p*` differ by more than `P_TOL` relative (see `P_TOL`).
#![no_main]

use grasp_model::certificate::CERTIFICATE_TOLERANCE;
use grasp_model::matrix::grasp_matrix;
use grasp_model::solve::{Formulation, solve_with, verify_tolerance};
use grasp_model::verify::{check_feasible, residuals};
use grasp_model::{Contact, FrictionModel, Grasp, GraspOutcome, TorsionAxis};
use ipm::Status;
use libfuzzer_sys::fuzz_target;

/// Largest relative difference of two Optimal p* accepted. The solver stops at a gap of 1e-9
/// relative and the answers are verified to 1e-8 relative to the data, so two formulations'
/// p* agree to about 1e-8; 1e-6 leaves room and still catches a suboptimal "optimum" (the two
/// in `crates/grasp-model/tests/stress.rs` would be 2.4e-4 and 1.5e-4 off). Relative to `max(|p1|, |p2|, w_max c_max)`:
/// errors of `c` of 1e-8 `c_max` move `p` by up to `w_max` times that even when `p` itself is
/// small (weights near 0 on the contacts that carry the load).
const P_TOL: f64 = 1e-6;

/// Reads numbers off the input, 2 bytes each; zeros once it runs out.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u16(&mut self) -> u16 {
        let v = match self.0 {
            [a, b, rest @ ..] => {
                let v = u16::from_le_bytes([*a, *b]);
                self.0 = rest;
                v
            }
            _ => 0,
        };
        v
    }
    /// A number in `[lo, hi]`.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * f64::from(self.u16()) / f64::from(u16::MAX)
    }
    /// A number in `[lo, hi]` on a log scale.
    fn log(&mut self, lo: f64, hi: f64) -> f64 {
        self.range(lo.ln(), hi.ln()).exp()
    }
}

fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (n > 1e-3).then(|| v.map(|x| x / n))
}

fn build(data: &[u8]) -> Option<Grasp> {
    let mut b = Bytes(data);
    let head = b.u16();
    let model = FrictionModel::ALL[usize::from(head % 4)];
    let m = 1 + usize::from((head >> 2) % 8);
    let scale = b.log(1e-3, 1e3);
    let mut contacts = Vec::with_capacity(m);
    for _ in 0..m {
        let p = [0; 3].map(|_| b.range(-1.0, 1.0) * scale);
        let n = unit([0; 3].map(|_| b.range(-1.0, 1.0)))?;
        let mu = b.log(1e-3, 10.0);
        let mu_t = b.log(1e-4, 10.0) * scale;
        let w = if b.u16() % 4 == 0 {
            b.range(0.0, 3.0)
        } else {
            1.0
        };
        contacts.push(Contact::new(p, n, mu).with_torsion(mu_t).with_weight(w));
    }
    let load = b.log(1e-3, 1e3);
    let mut wrench = [0.0; 6].map(|_| b.range(-1.0, 1.0) * load);
    for t in &mut wrench[3..] {
        *t *= scale;
    }
    let flags = b.u16();
    let margin = if !model.is_lp() && flags % 5 == 0 {
        b.range(0.0, 0.1) * load
    } else {
        0.0
    };
    let axis = if flags & 8 == 0 {
        TorsionAxis::Inward
    } else {
        TorsionAxis::Outward
    };
    Grasp::builder(model)
        .torsion_axis(axis)
        .wrench(wrench)
        .margin(margin)
        .contacts(contacts)
        .build()
        .ok()
}

fuzz_target!(|data: &[u8]| {
    let Some(grasp) = build(data) else {
        return;
    };
    let settings = ipm::Settings::default();
    let mut optimum: Option<(Formulation, f64, f64)> = None;
    let mut infeasible: Option<Formulation> = None;
    for formulation in [
        Formulation::Reduced,
        Formulation::FullSpace,
        Formulation::auto(&grasp),
    ] {
        match solve_with(&grasp, &settings, formulation) {
            Ok(GraspOutcome::Optimal(sol)) => {
                assert!(sol.c.iter().all(|x| x.is_finite()), "{:?}", sol.c);
                let w_mat = grasp_matrix(&grasp);
                let res = residuals(&grasp, w_mat.as_ref(), &sol.c, sol.info.gap_abs);
                check_feasible(&grasp, &sol.c, &res, verify_tolerance(&settings))
                    .unwrap_or_else(|e| panic!("{formulation:?}: optimum fails its checks: {e}"));
                // An AlmostOptimal answer is accepted on its own checks (above) but may be
                // off by more than the tolerance, as the solver says: p* is compared only
                // between answers the solver called Optimal.
                let w_max = grasp.contacts.iter().fold(0.0f64, |m, c| m.max(c.weight));
                let c_max = sol.c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                if let (Some((f, p, c_prev)), Status::Optimal) = (optimum, sol.status) {
                    let scale = p
                        .abs()
                        .max(sol.objective.abs())
                        .max(w_max * c_max.max(c_prev));
                    assert!(
                        (p - sol.objective).abs() <= P_TOL * scale,
                        "p* {p} ({f:?}) vs {} ({formulation:?}): difference {:e}, tolerance {:e}",
                        sol.objective,
                        (p - sol.objective).abs(),
                        P_TOL * scale
                    );
                }
                if let Some(f) = infeasible {
                    panic!("{f:?} proved infeasible, {formulation:?} found an optimum");
                }
                if sol.status == Status::Optimal {
                    optimum = Some((formulation, sol.objective, c_max));
                }
            }
            Ok(GraspOutcome::Infeasible(inf)) => {
                assert!(inf.certificate_residual <= CERTIFICATE_TOLERANCE);
                if let Some((f, p, _)) = optimum {
                    panic!("{f:?} found an optimum {p}, {formulation:?} proved infeasible");
                }
                infeasible = Some(formulation);
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
