//! One grasp solved again and again with new data: a control loop, `grasp solve --stream`,
//! the Python `grasp.Solver`.
//!
//! A [`Tracker`] keeps the grasp and one [`GraspSolver`]'s storage. Each [`Tracker::solve`]
//! replaces what an [`Update`] gives (the wrench, contact positions, normals, tangents),
//! validates the grasp, and solves it from the previous optimum where the sweep warm-starts
//! ([`WarmStart::applies`]: the SDP models by default), through
//! [`grasp_model::sweep::solve_chained`]: a warm start that does not end in a verified
//! optimum is redone cold, so every answer is verified as [`grasp_model::solve()`]'s. Data
//! that do not validate are not kept.

use grasp_model::model::default_tangents;
use grasp_model::sweep::{ChainState, StartUsed, solve_chained};
use grasp_model::{Grasp, GraspError, GraspOutcome, GraspSolver, SpecError};
use ipm::Settings;
use serde::Deserialize;

use crate::sweep::{FormulationChoice, WarmStart};

/// New data for the tracked grasp; `None` keeps the current values.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Update {
    /// The external wrench `[force; torque]`.
    pub wrench: Option<[f64; 6]>,
    /// Every contact's position, in contact order.
    pub positions: Option<Vec<[f64; 3]>>,
    /// Every contact's inward normal; without `tangents`, each contact gets the default
    /// tangents of its new normal.
    pub normals: Option<Vec<[f64; 3]>>,
    /// Every contact's tangents `[t1, t2]`.
    pub tangents: Option<Vec<[[f64; 3]; 2]>>,
}

/// The answer of one [`Tracker::solve`].
#[derive(Clone, Debug)]
pub struct Tracked {
    /// The outcome, verified.
    pub outcome: Result<GraspOutcome, GraspError>,
    /// How it was started.
    pub start: StartUsed,
    /// Iterations of every solve made for it (a discarded warm start included).
    pub iterations: usize,
}

/// A grasp kept and solved with new data (module documentation).
pub struct Tracker {
    grasp: Grasp,
    solver: GraspSolver,
    choice: FormulationChoice,
    warm: bool,
    chain: Option<ChainState>,
}

impl Tracker {
    /// A tracker of `grasp` solved with `settings` in `choice`, warm-started as `warm` says.
    pub fn new(
        grasp: Grasp,
        settings: &Settings,
        choice: FormulationChoice,
        warm: WarmStart,
    ) -> Tracker {
        Tracker {
            solver: choice.solver(&grasp, settings),
            warm: warm.applies(&grasp),
            grasp,
            choice,
            chain: None,
        }
    }

    /// The grasp as last solved (or as given, before the first solve).
    pub fn grasp(&self) -> &Grasp {
        &self.grasp
    }

    /// Whether solves start from the previous answer.
    pub fn warm(&self) -> bool {
        self.warm
    }

    /// Forgets the previous answer: the next solve starts cold.
    pub fn reset(&mut self) {
        self.chain = None;
    }

    /// Applies `update` and solves (module documentation). An update of the wrong shape, or
    /// one that makes the grasp invalid, is an error and leaves the grasp as it was.
    pub fn solve(&mut self, update: &Update) -> Tracked {
        let before = self.grasp.clone();
        if let Err(e) = self.apply(update).and_then(|()| self.grasp.validate()) {
            self.grasp = before;
            return Tracked {
                outcome: Err(GraspError::Spec(e)),
                start: StartUsed::Cold,
                iterations: 0,
            };
        }
        self.run()
    }

    fn apply(&mut self, u: &Update) -> Result<(), SpecError> {
        let m = self.grasp.contacts.len();
        let count = |key: &str, len: usize| {
            if len == m {
                Ok(())
            } else {
                Err(SpecError::invalid(
                    key,
                    format!("{len} entries"),
                    format!("give one per contact ({m})"),
                ))
            }
        };
        if let Some(w) = u.wrench {
            self.grasp.wrench = w;
        }
        if let Some(p) = &u.positions {
            count("positions", p.len())?;
            for (c, p) in self.grasp.contacts.iter_mut().zip(p) {
                c.position = *p;
            }
        }
        if let Some(n) = &u.normals {
            count("normals", n.len())?;
            for (c, n) in self.grasp.contacts.iter_mut().zip(n) {
                c.normal = *n;
                (c.t1, c.t2) = default_tangents(*n);
                c.tilt = None;
            }
        }
        if let Some(t) = &u.tangents {
            count("tangents", t.len())?;
            for (c, [t1, t2]) in self.grasp.contacts.iter_mut().zip(t) {
                (c.t1, c.t2) = (*t1, *t2);
                c.tilt = None;
            }
        }
        Ok(())
    }

    /// One solve of the kept grasp: chained from the previous optimum when warm, else cold
    /// (with `auto`'s fallback formulations).
    fn run(&mut self) -> Tracked {
        if !self.warm {
            let outcome = self.solver.solve(&self.grasp);
            let iterations = iterations(&outcome);
            return Tracked {
                outcome,
                start: StartUsed::Cold,
                iterations,
            };
        }
        let formulation = self.choice.resolve(&self.grasp);
        let r = solve_chained(
            &mut self.solver,
            &self.grasp,
            formulation,
            self.chain.as_ref(),
        );
        self.chain = r.next;
        match r.outcome {
            // As `solve` with `auto`: the other formulations when the first one fails.
            Err(e) if e.is_solver_failure() && self.choice == FormulationChoice::Auto => {
                let outcome = self.solver.solve(&self.grasp);
                let iterations = r.iterations + iterations(&outcome);
                Tracked {
                    outcome,
                    start: StartUsed::Cold,
                    iterations,
                }
            }
            outcome => Tracked {
                outcome,
                start: r.start,
                iterations: r.iterations,
            },
        }
    }
}

/// The solver iterations an outcome reports.
fn iterations(outcome: &Result<GraspOutcome, GraspError>) -> usize {
    match outcome {
        Ok(GraspOutcome::Optimal(s)) => s.iterations,
        Ok(GraspOutcome::Infeasible(i)) => i.iterations,
        Err(GraspError::NotConverged { info, .. } | GraspError::Unverified { info, .. }) => {
            info.iterations
        }
        Err(_) => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Warm-started answers equal cold ones to the tolerance, bad updates are refused and
    /// not kept.
    #[test]
    fn a_tracked_grasp_follows_its_wrench() {
        let g = grasp_model::reference::example2();
        let st = Settings {
            tol_gap_abs: 1e-11,
            tol_gap_rel: 1e-11,
            tol_feas: 1e-11,
            ..Settings::default()
        };
        let mut t = Tracker::new(g.clone(), &st, FormulationChoice::Auto, WarmStart::Auto);
        assert!(t.warm());
        let mut warm_steps = 0;
        for k in 0..20 {
            let s = k as f64 * 0.01;
            let w = [1.0 + s, 1.0, -1.0 - s, 0.0, 0.5, 0.5 - s];
            let r = t.solve(&Update {
                wrench: Some(w),
                ..Update::default()
            });
            let mut cold = g.clone();
            cold.wrench = w;
            let (Ok(GraspOutcome::Optimal(a)), Ok(GraspOutcome::Optimal(b))) =
                (r.outcome, grasp_model::solve(&cold, &st))
            else {
                panic!("step {k}: both optimal");
            };
            assert!(
                (a.objective - b.objective).abs() <= 1e-9 * b.objective,
                "step {k}"
            );
            warm_steps += usize::from(r.start == StartUsed::Warm);
        }
        assert!(warm_steps >= 15, "{warm_steps} of 20 warm");
        let before = t.grasp().clone();
        let r = t.solve(&Update {
            positions: Some(vec![[0.0; 3]; 2]),
            ..Update::default()
        });
        assert!(matches!(r.outcome, Err(GraspError::Spec(_))));
        let r = t.solve(&Update {
            normals: Some(vec![[0.0, 2.0, 0.0]; 4]),
            ..Update::default()
        });
        assert!(matches!(r.outcome, Err(GraspError::Spec(_))));
        assert_eq!(t.grasp(), &before);
    }
}
