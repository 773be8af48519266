//! The box of uncertain parameters and its `2^k` vertices in Gray-code order.
//!
//! Parameter `j` lies in `[lo_j, hi_j]` (docs/theory.md §8). Vertex number `v` (`0 ≤ v < 2^k`, the
//! position in the sweep) has the mask `g(v) = v XOR (v >> 1)` (the reflected binary Gray code):
//! bit `j` of `g(v)` set means parameter `j` at `hi_j`, clear means `lo_j`. Consecutive vertices
//! differ in exactly one parameter (`g(v) XOR g(v+1)` has one bit: the lowest set bit of
//! `v + 1`), so a solve can start from its predecessor's answer. Vertex 0 has every parameter
//! at its lower end.

use grasp_model::spec::{Parameter, Spec, SpecError, UncertainParameter};
use grasp_model::{Grasp, GraspError};

use crate::UncertaintyError;

/// Vertex masks are `u64`: at most this many parameters.
pub const MAX_PARAMETERS: usize = 63;

/// The Gray-code mask of vertex number `v` (module documentation).
///
/// ```
/// use uncertainty::vertices::gray;
/// let masks: Vec<u64> = (0..8).map(gray).collect();
/// assert_eq!(masks, [0b000, 0b001, 0b011, 0b010, 0b110, 0b111, 0b101, 0b100]);
/// ```
pub fn gray(v: u64) -> u64 {
    v ^ (v >> 1)
}

/// The vertex number whose Gray mask is `mask` (the inverse of [`gray`]).
pub fn gray_inverse(mask: u64) -> u64 {
    let mut v = mask;
    let mut shift = 1;
    while shift < 64 {
        v ^= v >> shift;
        shift <<= 1;
    }
    v
}

/// The parameter box of a spec: the nominal spec and `k` intervals.
#[derive(Clone, Debug)]
pub struct UncertainBox {
    /// The spec at its nominal values, without `[[uncertain]]` entries.
    nominal: Spec,
    /// The intervals, in the spec's order.
    parameters: Vec<UncertainParameter>,
    /// The grasp of `nominal`, which [`UncertainBox::grasp_at`] moves to a point of the box.
    nominal_grasp: Grasp,
}

impl UncertainBox {
    /// The box of `spec`'s `[[uncertain]]` entries, resolved by
    /// [`Spec::uncertain_parameters`] (at most `grasp_model`'s limit of entries).
    pub fn from_spec(spec: &Spec) -> Result<UncertainBox, UncertaintyError> {
        let parameters = spec.uncertain_parameters()?;
        UncertainBox::new(spec, parameters)
    }

    /// The box of the given intervals around `spec` (e.g. from
    /// [`grasp_model::sweep::parse_sweep_spec`], which accepts any number of entries). The
    /// spec must validate once its `[[uncertain]]` entries are removed.
    pub fn new(
        spec: &Spec,
        parameters: Vec<UncertainParameter>,
    ) -> Result<UncertainBox, UncertaintyError> {
        if parameters.len() > MAX_PARAMETERS {
            return Err(UncertaintyError::TooManyParameters {
                count: parameters.len(),
                max: MAX_PARAMETERS,
            });
        }
        let mut nominal = spec.clone();
        nominal.uncertain.clear();
        nominal.validate()?;
        for p in &parameters {
            // Both ends must be values the parameter may take.
            let mut s = nominal.clone();
            s.set(p.parameter, p.lower)?;
            s.set(p.parameter, p.upper)?;
        }
        let nominal_grasp = Grasp::from_spec(&nominal)?;
        Ok(UncertainBox {
            nominal,
            parameters,
            nominal_grasp,
        })
    }

    /// The number of uncertain parameters `k`.
    pub fn k(&self) -> usize {
        self.parameters.len()
    }

    /// The number of vertices `2^k`.
    pub fn vertex_count(&self) -> u64 {
        1u64 << self.k()
    }

    /// The intervals.
    pub fn parameters(&self) -> &[UncertainParameter] {
        &self.parameters
    }

    /// The nominal spec (no `[[uncertain]]` entries).
    pub fn nominal_spec(&self) -> &Spec {
        &self.nominal
    }

    /// The parameter values at the nominal spec.
    pub fn nominal_values(&self) -> Vec<f64> {
        self.parameters
            .iter()
            .map(|p| self.nominal.get(p.parameter).unwrap_or(f64::NAN))
            .collect()
    }

    /// The parameter values of vertex number `v` (module documentation).
    pub fn vertex_values(&self, v: u64) -> Vec<f64> {
        let mask = gray(v);
        self.parameters
            .iter()
            .enumerate()
            .map(|(j, p)| if mask >> j & 1 == 1 { p.upper } else { p.lower })
            .collect()
    }

    /// The point of the box with the fractions `u_j ∈ [0, 1]` along each interval:
    /// `lo_j + u_j (hi_j − lo_j)`.
    pub fn interior_values(&self, u: &[f64]) -> Vec<f64> {
        self.parameters
            .iter()
            .zip(u)
            .map(|(p, &t)| (p.lower + t * (p.upper - p.lower)).clamp(p.lower, p.upper))
            .collect()
    }

    /// The spec with the parameters set to `values` (one per parameter, in order).
    pub fn spec_at(&self, values: &[f64]) -> Result<Spec, SpecError> {
        let mut s = self.nominal.clone();
        for (p, &v) in self.parameters.iter().zip(values) {
            s.set(p.parameter, v)?;
        }
        Ok(s)
    }

    /// The grasp with the parameters set to `values`: the nominal grasp with each value
    /// set on it ([`Grasp::set_parameter`], the same as building the grasp of
    /// [`UncertainBox::spec_at`]; tests/sweep.rs compares the two).
    pub fn grasp_at(&self, values: &[f64]) -> Result<Grasp, GraspError> {
        let mut g = self.nominal_grasp.clone();
        for (p, &v) in self.parameters.iter().zip(values) {
            g.set_parameter(p.parameter, v)?;
        }
        Ok(g)
    }

    /// The nominal grasp.
    pub fn nominal_grasp(&self) -> Result<Grasp, GraspError> {
        Ok(self.nominal_grasp.clone())
    }

    /// The parameters that belong to contact `i` (0-based), with their index in the box.
    pub fn contact_parameters(&self, i: usize) -> Vec<(usize, &UncertainParameter)> {
        self.parameters
            .iter()
            .enumerate()
            .filter(|(_, p)| {
                matches!(p.parameter,
                    Parameter::Position { contact, .. }
                    | Parameter::Friction { contact }
                    | Parameter::Torsion { contact }
                    | Parameter::Weight { contact }
                    | Parameter::MaxNormal { contact }
                    | Parameter::MinNormal { contact }
                    | Parameter::Tilt { contact, .. } if contact == i)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gray_neighbours_differ_in_one_bit_and_cover_every_mask() {
        for k in 0..=10u32 {
            let n = 1u64 << k;
            let mut seen = vec![false; n as usize];
            for v in 0..n {
                let g = gray(v);
                assert!(g < n);
                assert!(!seen[g as usize]);
                seen[g as usize] = true;
                assert_eq!(gray_inverse(g), v);
                if v + 1 < n {
                    assert_eq!((g ^ gray(v + 1)).count_ones(), 1);
                }
            }
        }
        assert_eq!(gray_inverse(gray(u64::MAX - 5)), u64::MAX - 5);
    }
}
