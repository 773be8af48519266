//! Placeholder; the real solver lands next.
use crate::{ConicProblem, ProblemError, Settings, SettingsError, Solution};

/// Why a solve could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The problem data are malformed.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// A setting is out of range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
}

/// Solves `problem`.
pub fn solve(problem: &ConicProblem, settings: &Settings) -> Result<Solution, SolveError> {
    problem.validate()?;
    settings.validate()?;
    todo!()
}
