//! The vertex sweep (docs/theory.md §8): a solve at every vertex of the box, in Gray-code order,
//! in fixed chunks, and the bounds over the results.
//!
//! The `2^k` vertices are cut into chunks of [`SweepOptions::chunk`] consecutive vertex numbers.
//! Inside a chunk each solve may start from the previous vertex's answer (one parameter away,
//! [`grasp_model::sweep::solve_chained`]); a chunk's first vertex is solved cold. The chunks are
//! the unit of work: they are solved on any number of threads (rayon) or split across
//! machines ([`Shard`]), and since a vertex's warm-start chain depends only on its chunk, every
//! vertex gets the same answer, bit for bit, however the chunks are scheduled. The per-chunk
//! [`Tally`]s are combined exactly ([`crate::bounds`]).
//!
//! An answer's values within its [`grasp_model::forces::zero_threshold`] of 0 are tallied
//! (and the nominal answer kept) as 0, as `grasp solve` reports them.
//!
//! Memory is `O(k + n)` per worker: a chunk keeps one previous answer and one tally.
//!
//! Interior samples (`--samples`) are points `lo + u (hi − lo)` with `u` drawn uniformly in the
//! open unit cube from a SplitMix64 stream per sample (`seed`, sample number), solved cold; the
//! vertex bounds are only an inner approximation of the forces over the box (the optimum is not
//! monotone in the parameters), and the samples' bounds show where it falls short.

use grasp_model::GraspSolver;
use grasp_model::forces::{snap, zero_threshold};
use grasp_model::sweep::{ChainState, StartUsed, optimal_face, solve_chained};
use grasp_model::{Formulation, GraspError, GraspOutcome};
use ipm::Settings;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::UncertaintyError;
use crate::bounds::{Tally, Work};
use crate::vertices::UncertainBox;

/// The default chunk length: vertices per warm-start chain.
pub const DEFAULT_CHUNK: u64 = 64;

/// When a vertex's solve starts from the previous vertex's answer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarmStart {
    /// For the SDP models, not for the LP (the default). An LP's minimiser is not unique
    /// (docs/theory.md §9): a cold path-following solve ends near the analytic centre of the
    /// optimal face, a warm one near wherever the previous vertex's answer pointed, so warm
    /// starts would make the LP's per-force bounds depend on the chunking. An SDP grasp's
    /// optimum is unique, and a warm start only saves iterations.
    #[default]
    Auto,
    /// Always (inside a chunk).
    On,
    /// Never: every vertex is solved cold.
    Off,
}

impl WarmStart {
    /// Whether solves of `grasp` are warm started (`Auto`: unless it is an LP, every contact
    /// point-pyramid).
    pub fn applies(self, grasp: &grasp_model::Grasp) -> bool {
        match self {
            WarmStart::Auto => !grasp.is_lp(),
            WarmStart::On => true,
            WarmStart::Off => false,
        }
    }
}

/// Which conic problem each point is solved as (`grasp_model::Formulation`); every one has
/// the same feasible set and `p*`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FormulationChoice {
    /// `Formulation::auto` of the nominal grasp (as `grasp solve` does). The default.
    #[default]
    Auto,
    /// The thesis' reduced problem in `φ`.
    Reduced,
    /// The full-space problem in `c`.
    FullSpace,
    /// The full-space problem with second-order cones.
    Structured,
}

impl FormulationChoice {
    /// The formulation for `grasp`.
    pub fn resolve(self, grasp: &grasp_model::Grasp) -> Formulation {
        match self {
            FormulationChoice::Auto => Formulation::auto(grasp),
            FormulationChoice::Reduced => Formulation::Reduced,
            FormulationChoice::FullSpace => Formulation::FullSpace,
            FormulationChoice::Structured => Formulation::Structured,
        }
    }

    /// Solves `grasp` in this formulation; `Auto` is [`grasp_model::solve()`] (with its
    /// fallback formulation when the first does not converge).
    pub fn solve(
        self,
        grasp: &grasp_model::Grasp,
        settings: &Settings,
    ) -> Result<GraspOutcome, GraspError> {
        match self {
            FormulationChoice::Auto => grasp_model::solve(grasp, settings),
            other => grasp_model::solve_with(grasp, settings, other.resolve(grasp)),
        }
    }

    /// A [`GraspSolver`] that solves grasps like `grasp` as [`FormulationChoice::solve`]
    /// does, keeping its storage from one solve to the next.
    pub fn solver(self, grasp: &grasp_model::Grasp, settings: &Settings) -> GraspSolver {
        match self {
            FormulationChoice::Auto => GraspSolver::new(settings),
            other => GraspSolver::with_formulation(settings, other.resolve(grasp)),
        }
    }
}

/// Part `index` (0-based) of `count` equal parts of a sweep's vertices (in whole chunks when
/// a chunk is a warm-start chain, [`SweepOptions::shard_unit`]) and of its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based part number, `< count`.
    pub index: u64,
    /// Number of parts, `≥ 1`.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` with `1 ≤ I ≤ N` (1-based, as Slurm's `--array=1-N` and GNU parallel's
    /// `{#}` count).
    ///
    /// ```
    /// use uncertainty::Shard;
    /// assert_eq!(Shard::parse("2/8").unwrap(), Shard { index: 1, count: 8 });
    /// assert!(Shard::parse("0/8").is_err());
    /// assert!(Shard::parse("9/8").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Shard, UncertaintyError> {
        let bad = |why: &str| UncertaintyError::Shard(format!("--shard {text}: {why}"));
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, e.g. 3/16"))?;
        let i: u64 = i
            .trim()
            .parse()
            .map_err(|_| bad("I is not a whole number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if i == 0 || i > n {
            return Err(bad(
                "I must be between 1 and N (shards are numbered from 1)",
            ));
        }
        Ok(Shard {
            index: i - 1,
            count: n,
        })
    }

    /// This part of `0..total`: `[⌊index·total/count⌋, ⌊(index+1)·total/count⌋)`.
    pub fn range(&self, total: u64) -> (u64, u64) {
        let at = |i: u64| ((i as u128 * total as u128) / self.count as u128) as u64;
        (at(self.index), at(self.index + 1))
    }

    /// This part of `0..total` in whole units of `unit` (the last unit may be short): the
    /// units [`Shard::range`] gives this part of the `⌈total/unit⌉` units. Each part holds at
    /// most `⌈total/count⌉` rounded up to a whole unit.
    pub fn range_in_units(&self, total: u64, unit: u64) -> (u64, u64) {
        let unit = unit.max(1);
        let (a, z) = self.range(total.div_ceil(unit));
        (
            a.saturating_mul(unit).min(total),
            z.saturating_mul(unit).min(total),
        )
    }
}

/// What a sweep computes. Every field is part of the result's definition: two runs with equal
/// options give equal results, serial or parallel; shards must agree on all but `shard` to be
/// merged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepOptions {
    /// Vertices per warm-start chain ([`DEFAULT_CHUNK`]).
    pub chunk: u64,
    /// Whether each solve of a chunk (but the first) starts from the previous vertex's answer.
    pub warm_start: WarmStart,
    /// The conic problem solved at each point.
    pub formulation: FormulationChoice,
    /// For LP grasps: also the range of each component over every vertex's optimal face.
    pub face: bool,
    /// Interior sample points to solve as well.
    pub samples: u64,
    /// Seed of the samples.
    pub seed: u64,
    /// Which part of the sweep to run.
    pub shard: Shard,
}

impl SweepOptions {
    /// The vertices a shard's part is made of whole numbers of, for a sweep of `grasp`: a
    /// chunk when its solves are one warm-start chain ([`WarmStart::applies`]), so that no
    /// chain is cut; one vertex when every vertex is solved cold and its answer depends on
    /// no other.
    pub fn shard_unit(&self, grasp: &grasp_model::Grasp) -> u64 {
        if self.warm_start.applies(grasp) {
            self.chunk
        } else {
            1
        }
    }

    /// The vertices `[start, end)` of `0..vertices` that the shard `self.shard` solves, for a
    /// sweep of `grasp` ([`SweepOptions::shard_unit`]).
    pub fn shard_vertices(&self, vertices: u64, grasp: &grasp_model::Grasp) -> (u64, u64) {
        self.shard.range_in_units(vertices, self.shard_unit(grasp))
    }
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            chunk: DEFAULT_CHUNK,
            warm_start: WarmStart::Auto,
            formulation: FormulationChoice::Auto,
            face: false,
            samples: 0,
            seed: 0,
            shard: Shard::WHOLE,
        }
    }
}

/// The answer at the nominal parameter values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Nominal {
    /// The optimal forces, as `grasp solve` gives them.
    Optimal {
        /// Per contact, its components (normal first), those within the answer's
        /// [`grasp_model::forces::zero_threshold`] of 0 set to 0.
        forces: Vec<Vec<f64>>,
        /// `p*` (0 within the same threshold).
        objective: f64,
        /// Solver iterations.
        iterations: u64,
    },
    /// The grasp cannot hold at the nominal values.
    Infeasible {
        /// Why.
        reason: String,
    },
    /// The solver gave no trustworthy answer.
    Failed {
        /// Why.
        reason: String,
    },
}

/// The result of a sweep (or of one shard of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// Number of uncertain parameters `k`.
    pub k: usize,
    /// All vertices of the box, `2^k` (not only this shard's).
    pub vertices: u64,
    /// The options the sweep ran with.
    pub options: SweepOptions,
    /// The vertex numbers covered, `[start, end)`.
    pub vertex_range: (u64, u64),
    /// The sample numbers covered, `[start, end)`.
    pub sample_range: (u64, u64),
    /// The nominal answer.
    pub nominal: Nominal,
    /// The vertices.
    pub vertex: Tally,
    /// The interior samples (empty without samples).
    pub sample: Tally,
}

/// How one point ended.
enum PointEnd {
    Optimal {
        c: Vec<f64>,
        objective: f64,
        face: Option<(Vec<f64>, Vec<f64>)>,
    },
    Infeasible(String),
    Failed(String),
}

/// An error at a point: an unresistable wrench (`rank W < 6`) means the grasp cannot hold
/// there (infeasible); anything else is a failure.
fn classify(e: GraspError) -> PointEnd {
    match e {
        GraspError::RankDeficient { .. } => PointEnd::Infeasible(e.to_string()),
        other => PointEnd::Failed(other.to_string()),
    }
}

/// Solves the point `values` from `warm`; returns how it ended, the work, the next state.
fn solve_point(
    solver: &mut GraspSolver,
    b: &UncertainBox,
    values: &[f64],
    how: &How,
    warm: Option<&ChainState>,
) -> (PointEnd, Work, Option<ChainState>) {
    let mut work = Work {
        solves: 1,
        ..Work::default()
    };
    let grasp = match b.grasp_at(values) {
        Ok(g) => g,
        Err(e) => return (classify(e), work, None),
    };
    let r = solve_chained(solver, &grasp, how.formulation, warm);
    work.iterations = r.iterations as u64;
    match r.start {
        StartUsed::Warm => work.warm_kept = 1,
        StartUsed::WarmDiscarded { .. } => work.warm_discarded = 1,
        StartUsed::Cold => {}
    }
    let end = match r.outcome {
        Ok(GraspOutcome::Optimal(sol)) => {
            let face = if how.face {
                match optimal_face(&grasp, sol.objective, solver.settings()) {
                    Ok(f) => {
                        work.face_iterations = f.iterations as u64;
                        Some((f.min, f.max))
                    }
                    Err(e) => return (PointEnd::Failed(e.to_string()), work, None),
                }
            } else {
                None
            };
            let zero = zero_threshold(&sol, solver.settings());
            PointEnd::Optimal {
                c: sol.c.iter().map(|v| snap(*v, zero)).collect(),
                objective: snap(sol.objective, zero),
                face,
            }
        }
        Ok(GraspOutcome::Infeasible(inf)) => PointEnd::Infeasible(inf.description),
        Err(e) => classify(e),
    };
    (end, work, r.next)
}

fn record(tally: &mut Tally, point: u64, end: PointEnd, work: Work) {
    tally.add_work(work);
    match end {
        PointEnd::Optimal { c, objective, face } => {
            tally.add_optimal(point, &c, objective);
            if let Some((lo, hi)) = face {
                tally.add_face(point, &lo, &hi, objective);
            }
        }
        PointEnd::Infeasible(why) => tally.add_infeasible(point, why),
        PointEnd::Failed(why) => tally.add_failed(point, why),
    }
}

/// The options resolved for the nominal grasp, and the log of each point.
struct How<'l> {
    formulation: Formulation,
    warm_start: bool,
    face: bool,
    log: Option<Log<'l>>,
}

/// What a sweep tells its log about each point it solved ([`run_logged`]).
pub type Log<'l> = &'l (dyn Fn(&PointLog<'_>) + Sync);

/// One solved point of a sweep, as [`run_logged`] reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct PointLog<'a> {
    /// True for an interior sample, false for a vertex.
    pub sample: bool,
    /// The vertex number (Gray-code sequence) or the sample number.
    pub point: u64,
    /// The parameter values solved at, in the order of the box's parameters.
    pub values: &'a [f64],
    /// How the solve ended.
    pub end: PointLogEnd<'a>,
    /// The solve's work: iterations (discarded warm solves included), whether a warm start
    /// was kept or discarded.
    pub work: Work,
}

/// How a point of [`PointLog`] ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PointLogEnd<'a> {
    /// A verified optimum `p*`.
    Optimal(f64),
    /// The grasp cannot hold there; why.
    Infeasible(&'a str),
    /// No trustworthy answer; why.
    Failed(&'a str),
}

impl PointEnd {
    fn logged(&self) -> PointLogEnd<'_> {
        match self {
            PointEnd::Optimal { objective, .. } => PointLogEnd::Optimal(*objective),
            PointEnd::Infeasible(why) => PointLogEnd::Infeasible(why),
            PointEnd::Failed(why) => PointLogEnd::Failed(why),
        }
    }
}

/// Tells `how.log` (if any) how the point ended.
fn log_point(how: &How, sample: bool, point: u64, values: &[f64], end: &PointEnd, work: Work) {
    if let Some(log) = how.log {
        log(&PointLog {
            sample,
            point,
            values,
            end: end.logged(),
            work,
        });
    }
}

/// Solves the vertices `[start, end)` as one warm-start chain.
fn vertex_chunk(b: &UncertainBox, settings: &Settings, how: &How, start: u64, end: u64) -> Tally {
    let mut tally = Tally::default();
    let mut solver = GraspSolver::new(settings);
    let mut prev: Option<ChainState> = None;
    for v in start..end {
        let values = b.vertex_values(v);
        let warm = if how.warm_start { prev.as_ref() } else { None };
        let (result, work, next) = solve_point(&mut solver, b, &values, how, warm);
        if next.is_some() {
            prev = next;
        }
        log_point(how, false, v, &values, &result, work);
        record(&mut tally, v, result, work);
    }
    tally
}

/// SplitMix64 (Steele, Lea & Flood 2014): a small, fixed, portable generator, so that a seed
/// gives the same samples everywhere.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in the open interval `(0, 1)`.
    fn open01(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
}

/// The fractions `u ∈ (0, 1)^k` of sample number `i` for `seed` (module documentation).
pub fn sample_fractions(seed: u64, i: u64, k: usize) -> Vec<f64> {
    let mut g = SplitMix64(seed ^ i.wrapping_mul(0xD1B5_4A32_D192_ED03));
    // Discard one output so that neighbouring streams decorrelate.
    g.next();
    (0..k).map(|_| g.open01()).collect()
}

fn sample_chunk(
    b: &UncertainBox,
    settings: &Settings,
    how: &How,
    seed: u64,
    start: u64,
    end: u64,
) -> Tally {
    let mut tally = Tally::default();
    let mut solver = GraspSolver::new(settings);
    for i in start..end {
        let values = b.interior_values(&sample_fractions(seed, i, b.k()));
        let (result, work, _) = solve_point(&mut solver, b, &values, how, None);
        log_point(how, true, i, &values, &result, work);
        record(&mut tally, i, result, work);
    }
    tally
}

/// Runs `each` over the chunks of `[start, end)` (serially or on rayon's pool), calls
/// `progress` with the points of each finished chunk, and combines the tallies.
fn over_chunks<F>(
    start: u64,
    end: u64,
    chunk: u64,
    parallel: bool,
    progress: &(dyn Fn(u64) + Sync),
    each: F,
) -> Tally
where
    F: Fn(u64, u64) -> Tally + Sync,
{
    let first = start / chunk;
    let last = end.div_ceil(chunk);
    let run = |c: u64| {
        let (a, z) = ((c * chunk).max(start), ((c + 1) * chunk).min(end));
        let t = each(a, z);
        progress(z - a);
        t
    };
    if parallel {
        (first..last)
            .into_par_iter()
            .map(run)
            .reduce(Tally::default, Tally::combine)
    } else {
        (first..last)
            .map(run)
            .fold(Tally::default(), Tally::combine)
    }
}

/// The nominal answer: a cold solve at the spec's own values in the formulation `choice`
/// resolves to.
pub fn nominal(b: &UncertainBox, settings: &Settings, choice: FormulationChoice) -> Nominal {
    let grasp = match b.nominal_grasp() {
        Ok(g) => g,
        Err(e) => {
            return Nominal::Failed {
                reason: e.to_string(),
            };
        }
    };
    match choice.solve(&grasp, settings) {
        Ok(GraspOutcome::Optimal(sol)) => {
            let zero = zero_threshold(&sol, settings);
            Nominal::Optimal {
                forces: sol
                    .forces
                    .iter()
                    .map(|f| f.iter().map(|v| snap(*v, zero)).collect())
                    .collect(),
                objective: snap(sol.objective, zero),
                iterations: sol.iterations as u64,
            }
        }
        Ok(GraspOutcome::Infeasible(inf)) => Nominal::Infeasible {
            reason: inf.description,
        },
        Err(e @ GraspError::RankDeficient { .. }) => Nominal::Infeasible {
            reason: e.to_string(),
        },
        Err(e) => Nominal::Failed {
            reason: e.to_string(),
        },
    }
}

/// Runs the sweep (or the shard `options.shard` of it): the nominal solve, the vertices of
/// the shard's chunks, the shard's samples; on rayon's thread pool when `parallel` (the
/// result is the same, bit for bit). `progress` is called with the number of points (vertices
/// and samples) each finished chunk held, from whichever thread finished it.
pub fn run(
    b: &UncertainBox,
    settings: &Settings,
    options: &SweepOptions,
    parallel: bool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<SweepResult, UncertaintyError> {
    run_logged(b, settings, options, parallel, progress, None)
}

/// [`run`], and `log` (if given) told of every point as it is solved, from whichever thread
/// solved it (in order within a chunk, in any order across chunks). The result does not
/// depend on `log`.
pub fn run_logged(
    b: &UncertainBox,
    settings: &Settings,
    options: &SweepOptions,
    parallel: bool,
    progress: &(dyn Fn(u64) + Sync),
    log: Option<Log<'_>>,
) -> Result<SweepResult, UncertaintyError> {
    settings
        .validate()
        .map_err(|e| UncertaintyError::Settings(e.to_string()))?;
    if options.chunk == 0 {
        return Err(UncertaintyError::Options(
            "the chunk length must be at least 1".into(),
        ));
    }
    if options.shard.count == 0 || options.shard.index >= options.shard.count {
        return Err(UncertaintyError::Shard(format!(
            "shard {} of {} does not exist",
            options.shard.index + 1,
            options.shard.count
        )));
    }
    let nominal_grasp = b.nominal_grasp().map_err(|e| {
        UncertaintyError::Spec(match e {
            GraspError::Spec(s) => s,
            other => grasp_model::SpecError::invalid("spec", "", other.to_string()),
        })
    })?;
    if options.face && !nominal_grasp.model.is_lp() {
        return Err(UncertaintyError::FaceNeedsLp(
            nominal_grasp.model.to_string(),
        ));
    }
    let how = How {
        formulation: options.formulation.resolve(&nominal_grasp),
        warm_start: options.warm_start.applies(&nominal_grasp),
        face: options.face,
        log,
    };
    let vertices = b.vertex_count();
    let vertex_range = options.shard_vertices(vertices, &nominal_grasp);
    let sample_range = options.shard.range(options.samples);
    let vertex = over_chunks(
        vertex_range.0,
        vertex_range.1,
        options.chunk,
        parallel,
        progress,
        |a, z| vertex_chunk(b, settings, &how, a, z),
    );
    let sample = over_chunks(
        sample_range.0,
        sample_range.1,
        options.chunk,
        parallel,
        progress,
        |a, z| sample_chunk(b, settings, &how, options.seed, a, z),
    );
    Ok(SweepResult {
        k: b.k(),
        vertices,
        options: options.clone(),
        vertex_range,
        sample_range,
        nominal: nominal(b, settings, options.formulation),
        vertex,
        sample,
    })
}

impl SweepResult {
    /// True when this result covers every vertex and sample (unsharded or merged).
    pub fn is_complete(&self) -> bool {
        self.vertex_range == (0, self.vertices) && self.sample_range == (0, self.options.samples)
    }
}

/// How many threads [`run_on`] uses for `threads` (`None`: rayon's global pool, one per core
/// unless `RAYON_NUM_THREADS` says otherwise).
pub fn thread_count(threads: Option<usize>) -> usize {
    match threads {
        Some(n) => n.max(1),
        None => rayon::current_num_threads(),
    }
}

/// [`run`] on `threads` threads: `Some(1)` serially, `Some(n)` on a pool of `n` threads,
/// `None` on rayon's global pool. The result does not depend on the choice.
pub fn run_on(
    b: &UncertainBox,
    settings: &Settings,
    options: &SweepOptions,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<SweepResult, UncertaintyError> {
    run_on_logged(b, settings, options, threads, progress, None)
}

/// [`run_on`] with the `log` of [`run_logged`].
pub fn run_on_logged(
    b: &UncertainBox,
    settings: &Settings,
    options: &SweepOptions,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
    log: Option<Log<'_>>,
) -> Result<SweepResult, UncertaintyError> {
    match threads {
        Some(0 | 1) => run_logged(b, settings, options, false, progress, log),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| UncertaintyError::Options(format!("cannot start {n} threads: {e}")))?
            .install(|| run_logged(b, settings, options, true, progress, log)),
        None => run_logged(b, settings, options, true, progress, log),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_any_range() {
        for count in 1..=9u64 {
            for total in [0u64, 1, 5, 16, 17, 100, u64::MAX] {
                let mut next = 0;
                for index in 0..count {
                    let (a, z) = Shard { index, count }.range(total);
                    assert_eq!(a, next, "shard {index}/{count} of {total}");
                    assert!(z >= a);
                    next = z;
                }
                assert_eq!(next, total);
            }
        }
    }

    #[test]
    fn shards_in_units_partition_and_balance() {
        for count in 1..=9u64 {
            for total in [0u64, 1, 5, 16, 17, 64, 100, 1 << 20] {
                for unit in [1u64, 3, 4, 64, 1000] {
                    let most = total.div_ceil(count).div_ceil(unit) * unit;
                    let mut next = 0;
                    for index in 0..count {
                        let (a, z) = Shard { index, count }.range_in_units(total, unit);
                        assert_eq!(a, next, "shard {index}/{count} of {total} in {unit}");
                        assert!(a == total || a % unit == 0);
                        assert!(z - a <= most, "shard {index}/{count} of {total} in {unit}");
                        next = z;
                    }
                    assert_eq!(next, total);
                }
            }
        }
        // 64 vertices in 3 shards: 21, 21 and 22 when solved cold; one chain of 64 is not
        // cut.
        let parts = |unit| {
            (0..3)
                .map(|index| {
                    let (a, z) = Shard { index, count: 3 }.range_in_units(64, unit);
                    z - a
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(parts(1), [21, 21, 22]);
        assert_eq!(parts(64), [0, 0, 64]);
        assert_eq!(parts(16), [16, 16, 32]);
    }

    #[test]
    fn samples_are_interior_and_reproducible() {
        let a = sample_fractions(42, 7, 5);
        assert_eq!(a, sample_fractions(42, 7, 5));
        assert_ne!(a, sample_fractions(42, 8, 5));
        assert_ne!(a, sample_fractions(43, 7, 5));
        for i in 0..1000 {
            for u in sample_fractions(0, i, 3) {
                assert!(u > 0.0 && u < 1.0);
            }
        }
    }
}
