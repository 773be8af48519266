//! Residuals of an answer `c` in the original variables (docs/theory.md §2–§5), whichever
//! formulation produced it:
//!
//! * equilibrium: `‖W c + f_ext‖∞` (2.1);
//! * friction: the violation `max(0, −min_i m_i)` of the per-contact margins
//!   `m_i = min(A_i c_i)` (LP, (3.3)) or `m_i = λ_min(P_i(c_i)) − ε` (SDP);
//! * gap: the solver's `|primal − dual| / max(1, |p|)`.

use faer::MatRef;

use crate::friction::contact_margin;
use crate::matrix::contact_wrench;
use crate::model::Grasp;
use crate::vec3::norm_inf;

/// Residuals of an answer; all `≥ 0`, and 0 for an exact optimum.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Residuals {
    /// `‖W c + f_ext‖∞`.
    pub equilibrium: f64,
    /// Friction violation `max(0, −min_i m_i)` (module documentation).
    pub friction: f64,
    /// Relative duality gap `|primal − dual| / max(1, |p|)`.
    pub gap: f64,
}

/// `‖W c + f_ext‖∞`.
pub fn equilibrium_residual(grasp: &Grasp, W: MatRef<'_, f64>, c: &[f64]) -> f64 {
    let wc = contact_wrench(W, c);
    wc.iter()
        .zip(&grasp.wrench)
        .fold(0.0, |m: f64, (a, f)| m.max((a + f).abs()))
}

/// The per-contact margins `m_i` (negative = outside the friction constraint).
pub fn contact_margins(grasp: &Grasp, c: &[f64]) -> Vec<f64> {
    margins(grasp, c).collect()
}

/// [`contact_margins`] one by one.
pub(crate) fn margins<'a>(grasp: &'a Grasp, c: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
    let uniform = grasp.is_uniform().then(|| grasp.model.components());
    let ranges = if uniform.is_some() {
        Vec::new()
    } else {
        grasp.ranges()
    };
    (0..grasp.contacts.len()).map(move |i| {
        let r = match uniform {
            Some(k) => i * k..(i + 1) * k,
            None => ranges[i].clone(),
        };
        contact_margin(grasp, i, &c[r])
    })
}

/// `max(0, −min_i m_i)`.
pub fn friction_violation(grasp: &Grasp, c: &[f64]) -> f64 {
    margins(grasp, c).fold(0.0, |m: f64, x| m.max(-x))
}

/// All residuals of `c`, with the solver's absolute gap `gap_abs`.
pub fn residuals(grasp: &Grasp, W: MatRef<'_, f64>, c: &[f64], gap_abs: f64) -> Residuals {
    Residuals {
        friction: friction_violation(grasp, c),
        ..residuals_with(grasp, W, c, &[], gap_abs)
    }
}

/// [`residuals`] with `c`'s [`contact_margins`] given (the friction violation from them).
pub fn residuals_with(
    grasp: &Grasp,
    W: MatRef<'_, f64>,
    c: &[f64],
    margins: &[f64],
    gap_abs: f64,
) -> Residuals {
    Residuals {
        equilibrium: equilibrium_residual(grasp, W, c),
        friction: margins.iter().fold(0.0, |m: f64, x| m.max(-x)),
        gap: gap_abs / grasp.objective(c).abs().max(1.0),
    }
}

/// Checks equilibrium and friction against `tol` scaled to the data:
/// `equilibrium ≤ tol (1 + ‖f_ext‖∞ + ‖c‖∞)` and `friction ≤ tol (1 + ‖c‖∞)`.
/// Returns what failed, in words.
pub fn check_feasible(grasp: &Grasp, c: &[f64], r: &Residuals, tol: f64) -> Result<(), String> {
    let cmax = norm_inf(c);
    let eq_tol = tol * (1.0 + norm_inf(&grasp.wrench) + cmax);
    if r.equilibrium.is_nan() || r.equilibrium > eq_tol {
        return Err(format!(
            "equilibrium residual ‖W c + f_ext‖∞ = {:e} exceeds {:e}",
            r.equilibrium, eq_tol
        ));
    }
    let fr_tol = tol * (1.0 + cmax);
    if r.friction.is_nan() || r.friction > fr_tol {
        return Err(format!(
            "friction constraints violated by {:e} (tolerance {:e})",
            r.friction, fr_tol
        ));
    }
    Ok(())
}
