//! `uncertainty`: interval uncertainty on grasp parameters (docs/theory.md §8, the thesis' §3.3 and
//! §4.3): the box of `k` intervals, a solve at each of its `2^k` vertices, and per contact and
//! force component the lower and upper bound over the vertices with the vertex attaining each.
//!
//! * [`vertices`]: the box and its vertices in Gray-code order;
//! * [`sweep`](mod@sweep): the chunked, warm-started, parallel sweep and the interior samples;
//! * [`bounds`]: exact, order-independent bounds and counts (serial = parallel = sharded);
//! * [`exceed`]: where interior samples leave the vertex bounds;
//! * [`shard`]: shard files for job arrays and their exact merge;
//! * [`track`]: one grasp solved again and again with new data (control loops, streams).
//!
//! The crate computes; it prints nothing (the `grasp bounds` command formats the results).
#![warn(missing_docs)]

pub mod bounds;
pub mod exceed;
pub mod shard;
pub mod sweep;
pub mod track;
pub mod vertices;

pub use bounds::{Extremum, Interval, Summary, Tally};
pub use shard::{ShardFile, merge};
pub use sweep::{
    FormulationChoice, Log, Nominal, PointLog, PointLogEnd, Shard, SweepOptions, SweepResult,
    WarmStart, run, run_logged, run_on, run_on_logged,
};
pub use track::{Tracked, Tracker, Update};
pub use vertices::UncertainBox;

use grasp_model::SpecError;

/// Why a sweep could not run or shards could not be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UncertaintyError {
    /// The spec or an interval is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// More parameters than vertex numbers can hold.
    #[error("{count} uncertain parameters: at most {max} are supported (2^{max} vertices)")]
    TooManyParameters {
        /// Parameters given.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// `--face` on a model that is not an LP.
    #[error(
        "--face computes the optimal face of an LP; the {0} model is an SDP, whose optimum is unique where it matters"
    )]
    FaceNeedsLp(String),
    /// Bad solver settings.
    #[error("invalid solver settings: {0}")]
    Settings(String),
    /// Bad sweep options.
    #[error("invalid sweep options: {0}")]
    Options(String),
    /// A bad shard specification.
    #[error("{0}")]
    Shard(String),
    /// Shard files that cannot be merged.
    #[error("cannot merge: {0}")]
    Merge(String),
}
