//! Where interior samples leave the vertex bounds.
//!
//! The vertex bounds of docs/theory.md §8 are the extremes over the `2^k` corners of the box. The
//! optimum of an LP or SDP is not monotone in the parameters (contact positions enter `W`
//! nonlinearly), so a force at an interior point can lie outside them: the vertex bounds are an
//! inner approximation of the true range over the box. A sample whose force is below the
//! vertex lower bound (or above the upper) by more than the solver's accuracy is reported, and
//! the bound widened to it.
//!
//! The accuracy is [`SAMPLE_TOLERANCE`]` · (1 + F)`, `F` the largest force magnitude in the
//! vertex bounds. Not `tol_gap`: where a friction cone is degenerate at the optimum (a soft
//! finger's torsion at 0, where the elliptic cone is quadratic in it) `p*` is flat to second
//! order and the component is determined only to about `√tol_gap · F` (measured on the thesis'
//! Tables 4.1-4.4 with 1000 samples each: finger 1's torsion scatters by up to 2e-4 at
//! `F` = 4.6-8.5, while no normal force leaves its vertex bounds by more than 1.1e-8).

use serde::{Deserialize, Serialize};

use crate::bounds::{Extremum, Summary};

/// Below `SAMPLE_TOLERANCE · (1 + F)` a sample outside the vertex bounds is solver noise
/// (module documentation).
pub const SAMPLE_TOLERANCE: f64 = 1e-4;

/// Which bound a sample exceeded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Below the vertex lower bound.
    Below,
    /// Above the vertex upper bound.
    Above,
}

/// A quantity whose sampled extreme lies outside its vertex bound.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exceedance {
    /// The stacked component index, or `None` for the objective.
    pub component: Option<usize>,
    /// Which side.
    pub side: Side,
    /// The vertex bound (value, vertex number).
    pub vertex: Extremum,
    /// The sample's value and sample number: the widened bound.
    pub sample: Extremum,
}

fn check(
    out: &mut Vec<Exceedance>,
    component: Option<usize>,
    v: &crate::bounds::Interval,
    s: &crate::bounds::Interval,
    tol: f64,
) {
    if s.lower.value < v.lower.value - tol {
        out.push(Exceedance {
            component,
            side: Side::Below,
            vertex: v.lower,
            sample: s.lower,
        });
    }
    if s.upper.value > v.upper.value + tol {
        out.push(Exceedance {
            component,
            side: Side::Above,
            vertex: v.upper,
            sample: s.upper,
        });
    }
}

/// The largest magnitude of a bound.
fn scale<'a>(intervals: impl Iterator<Item = &'a crate::bounds::Interval>) -> f64 {
    intervals.fold(0.0, |m: f64, iv| {
        m.max(iv.lower.value.abs()).max(iv.upper.value.abs())
    })
}

/// The components (and the objective, last) whose sample extremes exceed the vertex bounds
/// by more than the tolerance of the module documentation.
pub fn exceedances(vertex: &Summary, sample: &Summary) -> Vec<Exceedance> {
    let mut out = Vec::new();
    let tol = SAMPLE_TOLERANCE * (1.0 + scale(vertex.components.iter()));
    for (j, (v, s)) in vertex.components.iter().zip(&sample.components).enumerate() {
        check(&mut out, Some(j), v, s, tol);
    }
    let tol = SAMPLE_TOLERANCE * (1.0 + scale(std::iter::once(&vertex.objective)));
    check(&mut out, None, &vertex.objective, &sample.objective, tol);
    out
}

/// The vertex bounds widened by the samples.
pub fn widened(vertex: &Summary, sample: &Summary) -> Summary {
    vertex.clone().hull(sample.clone())
}
