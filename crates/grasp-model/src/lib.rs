//! `grasp-model`: the grasp of docs/theory.md §2–§5 as data and as a conic problem for `ipm`.
//!
//! The modules follow the data flow of the project:
//!
//! * [`spec`]: the TOML spec of docs/interface.md §1, parsing and validation;
//! * [`model`]: contacts, friction models, the [`Grasp`];
//! * [`matrix`]: the grasp matrix `W` (2.1);
//! * [`friction`]: the friction constraints, LP rows `A c ≥ 0` (3.3) and LMI blocks `P_i(c)`;
//! * [`reduce`]: the reduction `c = c0 + V_η φ` and the `ipm::ConicProblem`s (§2);
//! * [`structured`]: the full-space problem with second-order cones (linear in the contacts);
//! * [`verify`]: residuals of an answer;
//! * [`certificate`]: an infeasibility certificate turned into a wrench direction;
//! * [`forces`]: each contact's force and torsional moment in the object frame, and the zeros
//!   of an answer;
//! * [`solve`](mod@solve): the facade the CLI calls;
//! * [`sweep`]: what an uncertainty sweep needs: specs with many `[[uncertain]]` entries,
//!   warm-started chained solves, the optimal face of an LP;
//! * [`reference`](mod@reference): the thesis' box grasps of docs/theory.md §9–§11.
//!
//! The crate knows nothing about how the solver iterates; it builds `ipm::ConicProblem`s and
//! reads `ipm::Solution`s.
#![allow(non_snake_case)]
#![warn(missing_docs)]

pub mod certificate;
pub mod error;
pub mod forces;
pub mod friction;
pub mod matrix;
pub mod model;
pub mod reduce;
pub mod reference;
pub mod solve;
pub mod spec;
pub mod structured;
pub mod sweep;
mod vec3;
pub mod verify;
pub mod words;

pub use certificate::InfeasibleGrasp;
pub use error::GraspError;
pub use model::{Contact, FrictionLaw, FrictionModel, Grasp, GraspBuilder, Tilt, TorsionAxis};
pub use reduce::{GraspSvd, Reduction};
pub use solve::{
    CheckReport, Formulation, GraspOutcome, GraspSolution, GraspSolver, check, solve, solve_with,
};
pub use spec::{Parameter, Spec, SpecError, parse_spec};
pub use verify::Residuals;
