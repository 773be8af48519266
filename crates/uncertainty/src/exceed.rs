//! Where interior samples leave the vertex bounds.
//!
//! The vertex bounds of PROBLEM.md §5 are the extremes over the `2^k` corners of the box. The
//! optimum of an LP or SDP is not monotone in the parameters (contact positions enter `W`
//! nonlinearly), so a force at an interior point can lie outside them: the vertex bounds are an
//! inner approximation of the true range over the box. A sample whose force is below the
//! vertex lower bound (or above the upper) by more than the solver's accuracy,
//! [`SAMPLE_TOLERANCE`]` · (1 + |bound|)`, is reported, and the bound widened to it.

use serde::{Deserialize, Serialize};

use crate::bounds::{Extremum, Summary};

/// Relative tolerance below which a sample outside the vertex bounds is solver noise
/// (the solves are verified to about 1e-8).
pub const SAMPLE_TOLERANCE: f64 = 1e-6;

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
) {
    let tol = |x: f64| SAMPLE_TOLERANCE * (1.0 + x.abs());
    if s.lower.value < v.lower.value - tol(v.lower.value) {
        out.push(Exceedance {
            component,
            side: Side::Below,
            vertex: v.lower,
            sample: s.lower,
        });
    }
    if s.upper.value > v.upper.value + tol(v.upper.value) {
        out.push(Exceedance {
            component,
            side: Side::Above,
            vertex: v.upper,
            sample: s.upper,
        });
    }
}

/// The components (and the objective, last) whose sample extremes exceed the vertex bounds.
pub fn exceedances(vertex: &Summary, sample: &Summary) -> Vec<Exceedance> {
    let mut out = Vec::new();
    for (j, (v, s)) in vertex.components.iter().zip(&sample.components).enumerate() {
        check(&mut out, Some(j), v, s);
    }
    check(&mut out, None, &vertex.objective, &sample.objective);
    out
}

/// The vertex bounds widened by the samples.
pub fn widened(vertex: &Summary, sample: &Summary) -> Summary {
    vertex.clone().hull(sample.clone())
}
