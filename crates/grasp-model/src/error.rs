//! Errors of the grasp layer: bad data, an under-ranked grasp, a solver that did not deliver.

use crate::spec::SpecError;
use crate::words;

/// Why a grasp could not be solved (an infeasible grasp is an answer, not an error:
/// see [`crate::GraspOutcome::Infeasible`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraspError {
    /// The grasp data are invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// `rank W < 6` (docs/theory.md §6) and the load has a component that no contact force can
    /// balance (a load within the range of `W` is solved: [`crate::GraspSolution::unresisted`]
    /// names the directions then).
    #[error(
        "the grasp matrix W has rank {rank} < 6: the contacts cannot resist {description}, and the \
         external wrench has the component {} (force; torque) in these directions",
        words::vec(load_outside)
    )]
    RankDeficient {
        /// Numerical rank of `W`.
        rank: usize,
        /// Orthonormal basis of the left null space of `W`, each `[v; ω]`: a motion of the
        /// object (velocity of the centre of mass, angular velocity) that no contact force
        /// opposes.
        directions: Vec<[f64; 6]>,
        /// The directions in plain words, e.g. `torque about the axis through contact 1 and
        /// contact 2`.
        description: String,
        /// The part of `f_ext` in these directions, `U_⊥ U_⊥ᵀ f_ext` (its norm is above
        /// [`crate::reduce::RANGE_TOLERANCE`]` (1 + ‖f_ext‖₂)`).
        load_outside: [f64; 6],
    },
    /// A dense factorisation (SVD, eigen) did not converge.
    #[error("linear algebra failed: {0}")]
    LinearAlgebra(String),
    /// The solver refused the problem (a bug in the problem construction or bad settings).
    #[error("the solver could not start: {0}")]
    Solver(#[from] ipm::SolveError),
    /// The solver stopped without an answer (iteration limit, stall, numerical trouble).
    /// Nothing it returned may be reported as a result.
    #[error("the solver did not converge ({status}): {reason}")]
    NotConverged {
        /// The solver's status.
        status: ipm::Status,
        /// What happened, in words.
        reason: String,
        /// The solver's summary (boxed: it is most of the error's size).
        info: Box<ipm::Info>,
    },
    /// The solver claimed an answer (optimal or infeasible) that failed this crate's own
    /// checks; it is not reported.
    #[error("the solver's answer ({status}) failed verification: {reason}")]
    Unverified {
        /// The status the solver claimed.
        status: ipm::Status,
        /// Which check failed, with the numbers.
        reason: String,
        /// The solver's summary (boxed: it is most of the error's size).
        info: Box<ipm::Info>,
    },
}

impl GraspError {
    /// True when the solver failed to produce a trustworthy answer (the CLI's exit status 3):
    /// [`GraspError::NotConverged`] and [`GraspError::Unverified`].
    pub fn is_solver_failure(&self) -> bool {
        matches!(
            self,
            GraspError::NotConverged { .. } | GraspError::Unverified { .. }
        )
    }
}
