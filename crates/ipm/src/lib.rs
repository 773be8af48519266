//! `ipm`: a primal-dual interior-point solver for LP and block-diagonal SDP, on `faer`.
//!
//! The solver knows nothing about grasps. It solves the conic problem of [`ConicProblem`]
//!
//! ```text
//!     min q'x   s.t.   A x + s = b,   s ∈ K = K_1 × … × K_r
//! ```
//!
//! with zero, nonnegative-orthant, second-order and PSD blocks, by a homogeneous self-dual embedding and a
//! path-following method (Mehrotra predictor-corrector by default, or the thesis' basic
//! method). See `docs/ipm.md` for the equations the code follows.
#![allow(non_snake_case)]
#![warn(missing_docs)]
// Index loops mirror the subscripts of the equations they implement.
#![allow(clippy::needless_range_loop)]

mod cones;
mod data;
pub mod io;
mod kkt;
mod linalg;
pub mod problem;
pub mod settings;
pub mod solution;
mod solver;

pub use kkt::KktMethod;
pub use linalg::{svd_jacobi, wide_svd};
pub use problem::{Block, ConeKind, ConicProblem, Entry, ProblemError};
pub use settings::{Settings, SettingsError, Variant};
pub use solution::{Attempt, Info, NewtonSystem, Solution, Status};
pub use solver::{SolveError, Solver, solve, solve_warm};
