//! Contact forces as a controller uses them (docs/theory.md §1–§2): the force each contact
//! applies as a vector in the object frame, its torsional moment, and the rule by which values
//! within the verification tolerance of zero are reported as zero.
//!
//! Contact `i` with the components `c_i = [c_i1, c_i2, c_i3(, c_i4)]` pushes on the object
//! with the force
//!
//! ```text
//!     f_i = c_i1 n_i + c_i2 t_i1 + c_i3 t_i2
//! ```
//!
//! and a soft finger also applies the moment `c_i4 s n_i` (`s = +1` for `torsion_axis =
//! "inward"`, `−1` for `"outward"`): `c_i4` is a moment about the torsion axis `s n_i`, by the
//! right-hand rule. The contact's wrench on the object is `[f_i; p_i × f_i + c_i4 s n_i]`, its
//! columns of `W` (2.1) applied to `c_i`.
//!
//! An answer is verified to residuals of `τ (1 + ‖f_ext‖∞ + ‖c‖∞)` ([`crate::verify`],
//! `τ` = [`crate::solve::answer_tolerance`]), so a value `v` of the answer with
//! `|v| ≤ τ ‖c‖∞` ([`zero_threshold`]) is zero to the accuracy the answer has; [`snap`] makes
//! it exactly zero.

use crate::model::{Contact, TorsionAxis};
use crate::solve::{GraspSolution, answer_tolerance};
use crate::vec3::norm_inf;

impl Contact {
    /// The force `c1 n + c2 t1 + c3 t2` in the object frame for the contact's components `c`
    /// (normal, tangent 1, tangent 2, then the torsion component of a soft finger, which does
    /// not enter the force). Its length is the slice's, not the grasp model's: 3 or 4
    /// components both work, and components missing from a shorter slice count as zero.
    ///
    /// ```
    /// use grasp_model::Contact;
    /// let c = Contact::new([0.1, -0.02, 0.0], [0.0, 1.0, 0.0], 0.4);
    /// // Default tangents for n = (0, 1, 0): t1 = (1, 0, 0), t2 = (0, 0, 1).
    /// assert_eq!(c.force_xyz(&[2.0, 0.5, -0.25]), [0.5, 2.0, -0.25]);
    /// assert_eq!(c.force_xyz(&[2.0, 0.5, -0.25, 0.1]), [0.5, 2.0, -0.25]);
    /// ```
    pub fn force_xyz(&self, c: &[f64]) -> [f64; 3] {
        let at = |k: usize| c.get(k).copied().unwrap_or(0.0);
        let (c1, c2, c3) = (at(0), at(1), at(2));
        std::array::from_fn(|r| c1 * self.normal[r] + c2 * self.t1[r] + c3 * self.t2[r])
    }

    /// The torsional moment `c4` about the torsion axis `s n` (module documentation) when the
    /// slice has a fourth component (a soft finger), else `None`.
    pub fn torsion_moment(&self, c: &[f64]) -> Option<f64> {
        c.get(3).copied()
    }

    /// The torsional moment as a vector in the object frame, `c4 s n`, when the slice has a
    /// fourth component, else `None`.
    pub fn torsion_moment_xyz(&self, c: &[f64], axis: TorsionAxis) -> Option<[f64; 3]> {
        let m = self.torsion_moment(c)? * axis.sign();
        Some(self.normal.map(|n| m * n))
    }
}

/// The largest magnitude reported as zero for `solution`: `τ ‖c*‖∞` with `τ` the tolerance
/// the answer was verified with ([`answer_tolerance`] of `settings` and the answer's status).
pub fn zero_threshold(solution: &GraspSolution, settings: &ipm::Settings) -> f64 {
    threshold_for(&solution.c, answer_tolerance(settings, solution.status))
}

/// `tol ‖c‖∞`: [`zero_threshold`] for the stacked forces `c` verified at `tol`.
pub fn threshold_for(c: &[f64], tol: f64) -> f64 {
    tol * norm_inf(c)
}

/// `v`, or 0 when `|v| ≤ threshold` (also turning `-0.0` into `0.0`).
pub fn snap(v: f64, threshold: f64) -> f64 {
    if v.abs() <= threshold { 0.0 } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::default_tangents;

    #[test]
    fn force_xyz_is_the_sum_along_the_contact_frame() {
        let n = [0.6, 0.0, 0.8];
        let (t1, t2) = default_tangents(n);
        let contact = Contact::new([0.0; 3], n, 0.5);
        let c = [2.0, -0.3, 0.7, 0.05];
        let f = contact.force_xyz(&c);
        for r in 0..3 {
            let want = 2.0 * n[r] - 0.3 * t1[r] + 0.7 * t2[r];
            assert!((f[r] - want).abs() < 1e-15, "{f:?}");
        }
        // Projected back on the frame: the components.
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        assert!((dot(f, n) - 2.0).abs() < 1e-14);
        assert!((dot(f, t1) + 0.3).abs() < 1e-14);
        assert!((dot(f, t2) - 0.7).abs() < 1e-14);
        // 3 and 4 components give the same force; only a 4-slice has a torsion moment.
        assert_eq!(contact.force_xyz(&c[..3]), f);
        assert_eq!(contact.torsion_moment(&c[..3]), None);
        assert_eq!(contact.torsion_moment(&c), Some(0.05));
        let m = contact
            .torsion_moment_xyz(&c, TorsionAxis::Outward)
            .unwrap();
        assert!((m[0] + 0.03).abs() < 1e-15 && m[1] == 0.0 && (m[2] + 0.04).abs() < 1e-15);
        // A short slice does not panic: missing components are zero.
        assert_eq!(contact.force_xyz(&[1.0]), n);
        assert_eq!(contact.force_xyz(&[]), [0.0; 3]);
    }

    #[test]
    fn snap_zeroes_values_within_the_threshold() {
        let t = threshold_for(&[3.7, -0.5, 2e-9], 1e-8);
        assert!((t - 3.7e-8).abs() < 1e-20);
        assert_eq!(snap(-3.8e-9, t), 0.0);
        assert!(snap(-0.0, t).is_sign_positive());
        assert_eq!(snap(4e-8, t), 4e-8);
        assert_eq!(snap(-2.5, t), -2.5);
    }
}
