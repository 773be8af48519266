//! Bounds over a set of solved points (box vertices or samples), kept so that combining partial
//! results gives the same bits in any order.
//!
//! Every reduction here is exact: `min`/`max` of numbers (ties broken by the smaller point
//! number, so the attaining point is determined by the set alone, not by the order), integer
//! counts, and lists of the smallest point numbers. No floating-point sums. Hence a sweep split
//! into chunks, solved on any number of threads or machines and combined in any order gives
//! bit-identical bounds ([`Tally::combine`] is associative and commutative).

use std::cmp::Ordering;

use serde::{Deserialize, Serialize};

/// At most this many infeasible (or failed) points are listed; the counts are always exact.
pub const LIST_LIMIT: usize = 32;

/// A value and the number of the point (vertex or sample) that attains it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extremum {
    /// The value.
    pub value: f64,
    /// The point's number: for vertices its position in the Gray sequence
    /// ([`crate::vertices::gray`] gives the mask), for samples the sample number.
    pub point: u64,
}

impl Extremum {
    /// Orders by value, then by point number (a total order: [`f64::total_cmp`]).
    fn order(&self, other: &Extremum) -> Ordering {
        self.value
            .total_cmp(&other.value)
            .then(self.point.cmp(&other.point))
    }

    fn lesser(self, other: Extremum) -> Extremum {
        if other.order(&self) == Ordering::Less {
            other
        } else {
            self
        }
    }

    /// The greater value; among equal values the smaller point number.
    fn greater(self, other: Extremum) -> Extremum {
        match other.value.total_cmp(&self.value) {
            Ordering::Greater => other,
            Ordering::Less => self,
            Ordering::Equal => {
                if other.point < self.point {
                    other
                } else {
                    self
                }
            }
        }
    }
}

/// The lower and upper bound of one quantity and where each is attained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Least value.
    pub lower: Extremum,
    /// Greatest value.
    pub upper: Extremum,
}

impl Interval {
    /// The interval of a single value at `point`.
    pub fn point(value: f64, point: u64) -> Interval {
        let e = Extremum { value, point };
        Interval { lower: e, upper: e }
    }

    /// The interval from `lower` at `point` to `upper` at `point` (one point's range, e.g. over
    /// its optimal face).
    pub fn span(lower: f64, upper: f64, point: u64) -> Interval {
        Interval {
            lower: Extremum {
                value: lower,
                point,
            },
            upper: Extremum {
                value: upper,
                point,
            },
        }
    }

    /// The smallest interval holding both.
    pub fn hull(self, other: Interval) -> Interval {
        Interval {
            lower: self.lower.lesser(other.lower),
            upper: self.upper.greater(other.upper),
        }
    }
}

/// Bounds of every stacked force component and of the objective.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Per stacked component `c_j` (contact `i`'s components at `i·K .. i·K + K`).
    pub components: Vec<Interval>,
    /// The optimal objective `p*`.
    pub objective: Interval,
}

impl Summary {
    /// The summary of one point: forces `c`, objective `p`.
    pub fn point(c: &[f64], objective: f64, point: u64) -> Summary {
        Summary {
            components: c.iter().map(|&v| Interval::point(v, point)).collect(),
            objective: Interval::point(objective, point),
        }
    }

    /// Componentwise hull.
    pub fn hull(self, other: Summary) -> Summary {
        Summary {
            components: self
                .components
                .into_iter()
                .zip(other.components)
                .map(|(a, b)| a.hull(b))
                .collect(),
            objective: self.objective.hull(other.objective),
        }
    }
}

fn hull_opt(a: Option<Summary>, b: Option<Summary>) -> Option<Summary> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.hull(b)),
        (a, None) => a,
        (None, b) => b,
    }
}

/// A point that has no bounds to contribute, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Note {
    /// The point's number.
    pub point: u64,
    /// The reason in words.
    pub reason: String,
}

/// The smallest `LIST_LIMIT` notes of both lists, by point number.
fn merge_notes(mut a: Vec<Note>, b: Vec<Note>) -> Vec<Note> {
    a.extend(b);
    a.sort_by_key(|n| n.point);
    a.truncate(LIST_LIMIT);
    a
}

/// Solver work over a set of points (integer counts only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Work {
    /// Points solved.
    pub solves: u64,
    /// Interior-point iterations of those solves, discarded warm solves included.
    pub iterations: u64,
    /// Solves started from the previous point's answer and kept.
    pub warm_kept: u64,
    /// Warm solves that did not end in a verified optimum and were redone cold.
    pub warm_discarded: u64,
    /// Iterations of the optimal-face LPs (`--face`).
    pub face_iterations: u64,
}

impl Work {
    fn add(self, o: Work) -> Work {
        Work {
            solves: self.solves + o.solves,
            iterations: self.iterations + o.iterations,
            warm_kept: self.warm_kept + o.warm_kept,
            warm_discarded: self.warm_discarded + o.warm_discarded,
            face_iterations: self.face_iterations + o.face_iterations,
        }
    }
}

/// Everything known about a set of solved points: how many were optimal, infeasible or
/// failed, the first ones of the latter two, and the bounds over the optimal ones.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Points with a verified optimum.
    pub optimal: u64,
    /// Points where the grasp cannot hold (verified infeasible, or `rank W < 6`).
    pub infeasible: u64,
    /// Points where the solver did not deliver a trustworthy answer (not converged or failed
    /// verification). Their numbers are in no bound.
    pub failed: u64,
    /// The first infeasible points (by number), at most [`LIST_LIMIT`].
    pub infeasible_points: Vec<Note>,
    /// The first failed points, at most [`LIST_LIMIT`].
    pub failed_points: Vec<Note>,
    /// Bounds of the optimal points' forces and objective (`None` if there are none).
    pub bounds: Option<Summary>,
    /// With `--face` (LP): bounds of each component over the optimal faces of the optimal
    /// points.
    pub face_bounds: Option<Summary>,
    /// Solver work.
    pub work: Work,
}

impl Tally {
    /// Records an optimal point.
    pub fn add_optimal(&mut self, point: u64, c: &[f64], objective: f64) {
        self.optimal += 1;
        let s = Summary::point(c, objective, point);
        self.bounds = hull_opt(self.bounds.take(), Some(s));
    }

    /// Records a point's face ranges (after [`Tally::add_optimal`] for it).
    pub fn add_face(&mut self, point: u64, min: &[f64], max: &[f64], objective: f64) {
        let s = Summary {
            components: min
                .iter()
                .zip(max)
                .map(|(&lo, &hi)| Interval::span(lo, hi, point))
                .collect(),
            objective: Interval::point(objective, point),
        };
        self.face_bounds = hull_opt(self.face_bounds.take(), Some(s));
    }

    /// Records an infeasible point.
    pub fn add_infeasible(&mut self, point: u64, reason: String) {
        self.infeasible += 1;
        if self.infeasible_points.len() < LIST_LIMIT {
            self.infeasible_points.push(Note { point, reason });
        }
    }

    /// Records a failed point.
    pub fn add_failed(&mut self, point: u64, reason: String) {
        self.failed += 1;
        if self.failed_points.len() < LIST_LIMIT {
            self.failed_points.push(Note { point, reason });
        }
    }

    /// Records solver work.
    pub fn add_work(&mut self, w: Work) {
        self.work = self.work.add(w);
    }

    /// The tally of the union of two disjoint point sets (associative, commutative, exact).
    pub fn combine(self, o: Tally) -> Tally {
        Tally {
            optimal: self.optimal + o.optimal,
            infeasible: self.infeasible + o.infeasible,
            failed: self.failed + o.failed,
            infeasible_points: merge_notes(self.infeasible_points, o.infeasible_points),
            failed_points: merge_notes(self.failed_points, o.failed_points),
            bounds: hull_opt(self.bounds, o.bounds),
            face_bounds: hull_opt(self.face_bounds, o.face_bounds),
            work: self.work.add(o.work),
        }
    }

    /// Points counted.
    pub fn points(&self) -> u64 {
        self.optimal + self.infeasible + self.failed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_the_smaller_point_in_any_order() {
        let a = Interval::point(1.0, 7);
        let b = Interval::point(1.0, 3);
        let c = Interval::point(2.0, 9);
        for x in [a.hull(b).hull(c), c.hull(b).hull(a), b.hull(c.hull(a))] {
            assert_eq!(
                x.lower,
                Extremum {
                    value: 1.0,
                    point: 3
                }
            );
            assert_eq!(
                x.upper,
                Extremum {
                    value: 2.0,
                    point: 9
                }
            );
        }
        let d = Interval::point(2.0, 4);
        assert_eq!(c.hull(d).upper.point, 4);
        assert_eq!(d.hull(c).upper.point, 4);
    }

    #[test]
    fn notes_keep_the_smallest_numbers() {
        let mut a = Tally::default();
        let mut b = Tally::default();
        for p in 0..40 {
            if p % 2 == 0 {
                a.add_infeasible(p, String::new());
            } else {
                b.add_infeasible(p, String::new());
            }
        }
        let t = a.clone().combine(b.clone());
        assert_eq!(t.infeasible, 40);
        assert_eq!(t, b.combine(a));
        let firsts: Vec<u64> = t.infeasible_points.iter().map(|n| n.point).collect();
        // a listed 0, 2, ..., 38 (20 of them), b 1, ..., 39: the first 32 of the union.
        assert_eq!(firsts, (0..32).collect::<Vec<_>>());
    }
}
