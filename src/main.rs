//! `grasp`: the command line over the grasp model and the interior-point solver.
//!
//! The binary holds no math: it reads files, calls `grasp-model` / `ipm`, prints through
//! [`report`] and maps outcomes to the exit statuses of docs/interface.md §2:
//! 0 success, 1 no solution (infeasible grasp or problem), 2 bad input or usage,
//! 3 the solver failed to converge.

mod bounds_report;
mod report;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use grasp_model::{Grasp, GraspError, GraspOutcome};
use uncertainty::{
    FormulationChoice, Nominal, Shard, ShardFile, SweepOptions, SweepResult, UncertainBox,
    WarmStart,
};

/// Optimal contact forces for a multi-fingered grasp, and the LP/SDP solver behind them.
#[derive(Parser, Debug)]
#[command(
    name = "grasp",
    version,
    about,
    propagate_version = true,
    after_help = CONVENTIONS
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Units and conventions, printed by `--help` (docs/interface.md §1 in full).
const CONVENTIONS: &str = "\
Units and conventions (docs/interface.md §1):
  Any consistent units; the examples use SI: positions in m, forces, max_normal and min_normal
  in N, torques and the torsional moment in N m, tilts in rad. Vectors are in the object frame;
  the wrench's torque is about its origin. [wrench] is f_ext, what everything but the contacts
  applies to the object (1 kg under gravity along -z: force = [0, 0, -9.81]); the contacts
  supply W c = -f_ext. Normals point into the object.
Friction coefficients: `friction` (mu) is a Coulomb coefficient for point-pyramid (inscribed
  pyramid |c2|, |c3| <= mu/sqrt(2) c1), point-cone and soft-linear, whose `torsion` (mu_t) is a
  length (|c4| <= mu_t c1). soft-elliptic reads the thesis' coefficients by default (tangential
  <= sqrt(mu) c1, |c4| <= sqrt(mu_t) c1, mu_t an area); friction_law = \"coulomb\" reads Coulomb
  coefficients (tangential <= mu c1, mu_t a length).";

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve a grasp spec: the optimal force distribution.
    Solve {
        /// The grasp spec (TOML, see docs/interface.md §1); `-` reads it from standard input.
        /// Several specs, or a directory (its `*.toml` files, in name order), are solved in one
        /// process: one JSON line each (with `--format table`, each table after a `# FILE`
        /// line), the exit status the worst of them.
        #[arg(required = true, value_name = "SPEC")]
        specs: Vec<PathBuf>,
        /// Keep the grasp loaded and solve it for every JSON line on standard input
        /// (`{"wrench": [...]}`, optionally "positions", "normals", "tangents"): one JSON line
        /// out per line in, flushed, warm-started from the previous answer where sweeps are
        /// (the SDP models); a bad line gives an error line and the stream goes on.
        #[arg(long, conflicts_with = "repeat")]
        stream: bool,
        /// With --stream: warm starts `auto` (SDP models), `on` or `off`.
        #[arg(long, value_enum, default_value_t = WarmStartArg::Auto, requires = "stream")]
        warm_start: WarmStartArg,
        #[command(flatten)]
        out: OutputArgs,
        #[command(flatten)]
        solver: SolverArgs,
        /// Solve N times in-process and report the median and minimum time of the whole solve
        /// (model, reduction, interior-point method, back-map; one solver, which keeps the SVD
        /// of the unchanged grasp matrix) in the output.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
        repeat: Option<u32>,
        /// Which conic problem to solve: `auto` picks the faster; `reduced` is the thesis'
        /// method (the free parameter phi); `full-space` the LMIs in the forces themselves;
        /// `structured` the same with each friction LMI as its second-order cone. All give
        /// the same p*.
        #[arg(long, value_enum, default_value_t = FormulationArg::Auto)]
        formulation: FormulationArg,
    },
    /// Validate a grasp spec; print W's rank and the reduced problem's size.
    Check {
        /// The grasp spec (TOML); `-` reads it from standard input.
        spec: PathBuf,
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Solve an LP in free MPS format (the objective is minimised).
    Lp {
        /// The MPS file.
        file: PathBuf,
        #[command(flatten)]
        out: OutputArgs,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Solve an SDP in SDPA sparse format (.dat-s); the objective is SDPA's primal `c'x`.
    Sdp {
        /// The SDPA file.
        file: PathBuf,
        #[command(flatten)]
        out: OutputArgs,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Uncertainty bounds: a solve at each of the 2^k vertices of the spec's `[[uncertain]]` box;
    /// per contact and component the lower and upper bound and the vertex attaining each.
    Bounds(Box<BoundsArgs>),
    /// Merge the shard files of `grasp bounds --shard I/N` into the unsharded result.
    Merge(MergeArgs),
}

#[derive(Args, Debug)]
struct OutputArgs {
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    Table,
    Json,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum BoundsFormat {
    /// The thesis' table (finger, nominal c*, sigma, lower, upper) and every component.
    Table,
    /// One JSON object (docs/interface.md §3).
    Json,
    /// One row per contact and component.
    Csv,
}

#[derive(Args, Debug)]
struct BoundsOutput {
    /// Output format [default: table].
    #[arg(long, value_enum)]
    format: Option<BoundsFormat>,
    /// Also draw the normal-force bounds per finger as an SVG chart (the thesis' Figures
    /// 3.3-3.6) into this file.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Write the report (or the shard file) here instead of to stdout.
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum WarmStartArg {
    /// For the SDP models only: an LP's returned point would depend on the chain.
    Auto,
    /// Always, inside a chunk.
    On,
    /// Never.
    Off,
}

impl WarmStartArg {
    fn choice(self) -> WarmStart {
        match self {
            WarmStartArg::Auto => WarmStart::Auto,
            WarmStartArg::On => WarmStart::On,
            WarmStartArg::Off => WarmStart::Off,
        }
    }
}

#[derive(Args, Debug)]
struct BoundsArgs {
    /// The grasp spec (TOML) with `[[uncertain]]` entries; `-` reads it from standard input.
    spec: PathBuf,
    #[command(flatten)]
    show: BoundsOutput,
    /// Also solve N interior points of the box (uniform, seeded) and report any force outside
    /// the vertex bounds, with the widened bounds.
    #[arg(long, value_name = "N", default_value_t = 0)]
    samples: u64,
    /// Seed of the interior samples.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// LP models: at each vertex also the least and greatest value of every force over the
    /// whole optimal face (2n extra LPs per vertex).
    #[arg(long)]
    face: bool,
    /// Run part I of N of the sweep (1 <= I <= N) and write a shard file for `grasp merge`.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Refuse sweeps of more vertices than this (the default is 2^24).
    #[arg(long, value_name = "N", default_value_t = 1 << 24)]
    max_vertices: u64,
    /// Start each solve from the previous vertex's answer.
    #[arg(long, value_enum, default_value_t = WarmStartArg::Auto)]
    warm_start: WarmStartArg,
    /// Which conic problem each vertex is solved as (as for `grasp solve`; auto picks it
    /// from the nominal grasp).
    #[arg(long, value_enum, default_value_t = FormulationArg::Auto)]
    formulation: FormulationArg,
    /// Vertices per warm-start chain (part of the result's definition: shards must agree).
    #[arg(long, value_name = "N", default_value_t = uncertainty::sweep::DEFAULT_CHUNK,
          value_parser = clap::value_parser!(u64).range(1..))]
    chunk: u64,
    /// Worker threads (1: serial; default: one per core). The result does not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=4096))]
    threads: Option<u64>,
    #[command(flatten)]
    solver: SolverArgs,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// The shard files, all N of them, in any order.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    #[command(flatten)]
    show: BoundsOutput,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum FormulationArg {
    Auto,
    Reduced,
    FullSpace,
    Structured,
}

impl FormulationArg {
    fn choice(self) -> FormulationChoice {
        match self {
            FormulationArg::Auto => FormulationChoice::Auto,
            FormulationArg::Reduced => FormulationChoice::Reduced,
            FormulationArg::FullSpace => FormulationChoice::FullSpace,
            FormulationArg::Structured => FormulationChoice::Structured,
        }
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum VariantArg {
    /// Mehrotra predictor-corrector (default).
    Mehrotra,
    /// The thesis' basic method: fixed centring sigma, step fraction gamma.
    Basic,
}

#[derive(Args, Debug)]
struct SolverArgs {
    /// Path-following variant.
    #[arg(long, value_enum, default_value_t = VariantArg::Mehrotra)]
    variant: VariantArg,
    /// Fixed centring parameter of the basic variant (0 <= sigma < 1).
    #[arg(long, default_value_t = 0.3)]
    sigma: f64,
    /// Fraction of the largest feasible step (0 < gamma < 1; default 0.99; on an LP Mehrotra's
    /// method takes at least 1 - sigma of the iteration, docs/ipm.md §5).
    #[arg(long)]
    gamma: Option<f64>,
    /// Relative gap and residual tolerance (default 1e-11 for `solve` and `bounds`, 1e-8 for
    /// `lp`/`sdp`).
    #[arg(long)]
    tol: Option<f64>,
    /// Iteration limit.
    #[arg(long)]
    max_iter: Option<usize>,
    /// Print the interior-point iteration log to stderr (`bounds`: one line per solved vertex
    /// and sample, and the nominal answer).
    #[arg(long, short)]
    verbose: bool,
}

impl SolverArgs {
    /// The settings with `tol` as the tolerance unless `--tol` gives one.
    fn settings(&self, tol: f64) -> Result<ipm::Settings, Failure> {
        let mut st = match self.variant {
            VariantArg::Mehrotra => ipm::Settings::default(),
            VariantArg::Basic => ipm::Settings::basic(self.sigma, 0.9),
        };
        if let Some(g) = self.gamma {
            st.gamma = g;
        }
        st.tol_gap_rel = tol;
        st.tol_gap_abs = tol;
        st.tol_feas = tol;
        if let Some(t) = self.tol {
            // A looser tolerance lets the starting point pass as an optimum (negative normal
            // forces, p* below the optimum), so it is refused as bad usage.
            if !(t > 0.0 && t <= MAX_TOL) {
                return Err(Failure::usage(format!(
                    "invalid --tol {t}: must be > 0 and <= {MAX_TOL:e} (a looser tolerance would \
                     not give an answer worth reporting)"
                )));
            }
            st.tol_gap_rel = t;
            st.tol_gap_abs = t;
            st.tol_feas = t;
        }
        if let Some(m) = self.max_iter {
            st.max_iter = m;
        }
        st.verbose = self.verbose;
        st.validate().map_err(|e| Failure::usage(e.to_string()))?;
        Ok(st)
    }
}

/// A failed command: the exit status and the one-line message for stderr.
#[derive(Debug)]
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn usage(message: String) -> Self {
        Failure { code: 2, message }
    }
}

/// The loosest `--tol` accepted.
const MAX_TOL: f64 = 1e-5;

/// Default tolerance of `grasp solve` and `grasp bounds`. Grasp problems are small: one or
/// two more iterations than at 1e-9 buy p* to the ten digits the table prints.
const GRASP_TOL: f64 = 1e-11;

/// Default tolerance of `grasp lp` and `grasp sdp`, Clarabel's: SDPLIB's LMI problems reach
/// 1e-8 on the residuals relative to the iterate (docs/ipm.md §6) where 1e-9 is often below
/// the rounding floor of their Newton directions.
const CONIC_TOL: f64 = 1e-8;

/// How messages name an input: its path, or `<stdin>` for `-`.
fn label(path: &Path) -> String {
    if is_stdin(path) {
        "<stdin>".to_string()
    } else {
        path.display().to_string()
    }
}

/// `-` names standard input.
fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The text of the file at `path`, or of standard input for `-`.
fn read_text(path: &Path) -> Result<String, Failure> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    let read = if is_stdin(path) {
        std::io::stdin().lock().read_to_end(&mut bytes).map(|_| ())
    } else {
        std::fs::read(path).map(|b| bytes = b)
    };
    read.map_err(|e| Failure::usage(format!("{}: cannot read: {e}", label(path))))?;
    String::from_utf8(bytes).map_err(|e| {
        Failure::usage(format!(
            "{}: not UTF-8 text (byte {})",
            label(path),
            e.utf8_error().valid_up_to()
        ))
    })
}

/// The spec read from `path` (`-`: standard input) and its grasp.
fn load_grasp(path: &Path) -> Result<(grasp_model::Spec, Grasp), Failure> {
    let text = read_text(path)?;
    let spec = grasp_model::parse_spec(&text)
        .map_err(|e| Failure::usage(format!("{}: {e}", label(path))))?;
    warn(path, &spec);
    let grasp =
        Grasp::from_spec(&spec).map_err(|e| Failure::usage(format!("{}: {e}", label(path))))?;
    Ok((spec, grasp))
}

/// Prints the spec's warnings ([`grasp_model::Spec::warnings`]) on stderr.
fn warn(path: &Path, spec: &grasp_model::Spec) {
    for w in spec.warnings() {
        eprintln!("{}: warning: {w}", label(path));
    }
}

/// Exit status for a grasp-layer error: 3 when the solver failed, 1 when the grasp cannot
/// hold the object at all (rank-deficient W), 2 for bad data.
fn grasp_failure(path: &Path, e: &GraspError) -> Failure {
    let code = if e.is_solver_failure() {
        3
    } else if matches!(e, GraspError::RankDeficient { .. }) {
        1
    } else {
        2
    };
    Failure {
        code,
        message: format!("{}: {e}", label(path)),
    }
}

/// `grasp solve SPEC`: the answer as a table or one JSON object.
fn solve_one(
    spec: &Path,
    out: &OutputArgs,
    st: &ipm::Settings,
    formulation: FormulationChoice,
    repeat: Option<u32>,
) -> Result<(), Failure> {
    let (spec_data, grasp) = load_grasp(spec)?;
    let outcome = formulation.solve(&grasp, st);
    let timing = match (&outcome, repeat) {
        (Ok(GraspOutcome::Optimal(_)), Some(n)) => {
            Some(time_solves(&spec_data, st, n, formulation)?)
        }
        _ => None,
    };
    let json = out.format == Format::Json;
    if json {
        print!(
            "{}",
            to_pretty(&outcome_json(&grasp, &outcome, st, timing.as_ref()))
        );
    } else if let Ok(GraspOutcome::Optimal(sol)) = &outcome {
        let zero = grasp_model::forces::zero_threshold(sol, st);
        print!(
            "{}",
            report::solution(&grasp, sol, zero, false, timing.as_ref())
        );
    }
    outcome_failure(spec, &outcome).map_or(Ok(()), Err)
}

/// The JSON object of an outcome (docs/interface.md §3).
fn outcome_json(
    grasp: &Grasp,
    outcome: &Result<GraspOutcome, GraspError>,
    st: &ipm::Settings,
    timing: Option<&report::Timing>,
) -> serde_json::Value {
    match outcome {
        Ok(GraspOutcome::Optimal(sol)) => {
            let zero = grasp_model::forces::zero_threshold(sol, st);
            report::solution_json(grasp, sol, zero, timing)
        }
        Ok(GraspOutcome::Infeasible(inf)) => report::infeasible_value(grasp, inf),
        Err(e) => report::error_value(grasp, e),
    }
}

/// The exit status and message of an outcome without an optimum.
fn outcome_failure(spec: &Path, outcome: &Result<GraspOutcome, GraspError>) -> Option<Failure> {
    match outcome {
        Ok(GraspOutcome::Optimal(_)) => None,
        Ok(GraspOutcome::Infeasible(inf)) => Some(Failure {
            code: 1,
            message: format!("{}: infeasible: {}", label(spec), inf.description),
        }),
        Err(e) => Some(grasp_failure(spec, e)),
    }
}

fn to_pretty(v: &serde_json::Value) -> String {
    let mut s = serde_json::to_string_pretty(v).expect("JSON values always serialise");
    s.push('\n');
    s
}

/// The spec files of `grasp solve`'s arguments: files as given, a directory's `*.toml` files
/// in name order.
fn spec_files(specs: &[PathBuf]) -> Result<Vec<PathBuf>, Failure> {
    let mut files = Vec::new();
    for p in specs {
        if p.is_dir() {
            let entries = std::fs::read_dir(p)
                .map_err(|e| Failure::usage(format!("{}: cannot read: {e}", p.display())))?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && f.extension().is_some_and(|x| x == "toml"))
                .collect();
            if found.is_empty() {
                return Err(Failure::usage(format!(
                    "{}: a directory without *.toml specs",
                    p.display()
                )));
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(p.clone());
        }
    }
    Ok(files)
}

/// `grasp solve A.toml B.toml ...`: one JSON line per spec (with its `file`), or each table
/// after a `# FILE` line; the exit status the worst of them (3 > 2 > 1 > 0), each failure's
/// message on stderr.
fn solve_many(
    files: &[PathBuf],
    out: &OutputArgs,
    st: &ipm::Settings,
    formulation: FormulationChoice,
) -> Result<(), Failure> {
    use std::io::Write as _;
    let mut worst: Option<Failure> = None;
    let mut failed = 0;
    let mut stdout = std::io::stdout().lock();
    for file in files {
        let name = label(file);
        let (line, failure) = match load_grasp(file) {
            Err(f) => (
                serde_json::json!({ "file": name, "status": "error", "reason": f.message }),
                Some(f),
            ),
            Ok((_, grasp)) => {
                let outcome = formulation.solve(&grasp, st);
                let failure = outcome_failure(file, &outcome);
                if out.format == Format::Table {
                    let _ = writeln!(stdout, "# {name}");
                    if let Ok(GraspOutcome::Optimal(sol)) = &outcome {
                        let zero = grasp_model::forces::zero_threshold(sol, st);
                        let _ = write!(
                            stdout,
                            "{}",
                            report::solution(&grasp, sol, zero, false, None)
                        );
                    }
                }
                let mut v = outcome_json(&grasp, &outcome, st, None);
                v["file"] = serde_json::json!(name);
                (v, failure)
            }
        };
        if out.format == Format::Json {
            let _ = writeln!(stdout, "{line}");
        }
        let _ = stdout.flush();
        if let Some(f) = failure {
            failed += 1;
            eprintln!("grasp: {}", f.message);
            if worst.as_ref().is_none_or(|w| f.code > w.code) {
                worst = Some(f);
            }
        }
    }
    match worst {
        None => Ok(()),
        Some(w) => Err(Failure {
            code: w.code,
            message: format!(
                "{failed} of {} specs without an answer (exit status {}, the worst)",
                files.len(),
                w.code
            ),
        }),
    }
}

/// `grasp solve SPEC --stream` (docs/interface.md §2): one JSON line out per JSON line in.
fn stream_solves(
    spec: &Path,
    st: &ipm::Settings,
    formulation: FormulationChoice,
    warm: WarmStart,
) -> Result<(), Failure> {
    use std::io::{BufRead as _, Write as _};
    if is_stdin(spec) {
        return Err(Failure::usage(
            "--stream reads its updates from standard input: give the spec as a file".to_string(),
        ));
    }
    let (_, grasp) = load_grasp(spec)?;
    let mut tracker = uncertainty::Tracker::new(grasp, st, formulation, warm);
    let stdin = std::io::stdin().lock();
    let mut stdout = std::io::stdout().lock();
    for (n, line) in stdin.lines().enumerate() {
        let line = line.map_err(|e| Failure::usage(format!("<stdin>: cannot read: {e}")))?;
        if line.trim().is_empty() {
            continue;
        }
        let step = n + 1;
        let v = match serde_json::from_str::<uncertainty::Update>(&line) {
            Err(e) => serde_json::json!({
                "step": step,
                "status": "error",
                "reason": format!("line {step}: {e}"),
            }),
            Ok(update) => {
                let t = std::time::Instant::now();
                let r = tracker.solve(&update);
                let solve_us = t.elapsed().as_secs_f64() * 1e6;
                let mut v = outcome_json(tracker.grasp(), &r.outcome, st, None);
                if let Err(GraspError::Spec(e)) = &r.outcome {
                    v["status"] = serde_json::json!("error");
                    v["reason"] = serde_json::json!(format!("line {step}: {e}"));
                }
                v["step"] = serde_json::json!(step);
                v["start"] = serde_json::json!(match r.start {
                    grasp_model::sweep::StartUsed::Cold => "cold",
                    grasp_model::sweep::StartUsed::Warm => "warm",
                    grasp_model::sweep::StartUsed::WarmDiscarded { .. } => "warm_discarded",
                });
                v["total_iterations"] = serde_json::json!(r.iterations);
                v["solve_us"] = serde_json::json!(solve_us);
                v
            }
        };
        writeln!(stdout, "{v}")
            .and_then(|()| stdout.flush())
            .map_err(|e| Failure::usage(format!("cannot write: {e}")))?;
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Solve {
            specs,
            out,
            solver,
            repeat,
            formulation,
            stream,
            warm_start,
        } => {
            let st = solver.settings(GRASP_TOL)?;
            let formulation = formulation.choice();
            if stream {
                let [spec] = &specs[..] else {
                    return Err(Failure::usage(
                        "--stream solves one spec: give exactly one".to_string(),
                    ));
                };
                return stream_solves(spec, &st, formulation, warm_start.choice());
            }
            let files = spec_files(&specs)?;
            if let [spec] = &files[..]
                && !specs[0].is_dir()
            {
                return solve_one(spec, &out, &st, formulation, repeat);
            }
            if repeat.is_some() {
                return Err(Failure::usage(
                    "--repeat times one spec: give exactly one".to_string(),
                ));
            }
            solve_many(&files, &out, &st, formulation)
        }
        Command::Check { spec, out } => {
            let (spec_data, grasp) = load_grasp(&spec)?;
            let rep = grasp_model::check(&grasp).map_err(|e| grasp_failure(&spec, &e))?;
            let given: Vec<bool> = spec_data
                .contacts
                .iter()
                .map(|c| c.tangents.is_some())
                .collect();
            print!(
                "{}",
                report::check(&grasp, &rep, &given, out.format == Format::Json)
            );
            if let (Some((_, description)), Some(outside)) = (&rep.deficiency, rep.load_outside) {
                return Err(Failure {
                    code: 1,
                    message: format!(
                        "{}: the grasp matrix W has rank {} < 6: the contacts cannot resist \
                         {description}, and the external wrench has the component {} (force; \
                         torque) there",
                        label(&spec),
                        rep.rank,
                        grasp_model::words::vec(&outside)
                    ),
                });
            }
            Ok(())
        }
        Command::Lp { file, out, solver } => {
            let text = read_text(&file)?;
            let mps = ipm::io::mps::parse_mps(&text)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            let st = solver.settings(CONIC_TOL)?;
            let sol = ipm::solve(&mps.to_conic(), &st)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            let objective = sol.info.primal_objective + mps.objective_offset();
            finish_conic(&file, &sol, objective, out.format == Format::Json)
        }
        Command::Sdp { file, out, solver } => {
            let text = read_text(&file)?;
            let sdpa = ipm::io::sdpa::parse_sdpa(&text)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            let st = solver.settings(CONIC_TOL)?;
            let sol = ipm::solve(&sdpa.to_conic(), &st)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            // SDPA's (P) is our primal: the primal objective is SDPLIB's published value.
            let objective = sol.info.primal_objective;
            finish_conic(&file, &sol, objective, out.format == Format::Json)
        }
        Command::Bounds(args) => bounds(&args),
        Command::Merge(args) => merge(&args),
    }
}

/// Times `n` whole solves of `spec` (parse excluded: model, reduction, IPM, back-map and
/// verification included) by one [`grasp_model::GraspSolver`], in microseconds.
fn time_solves(
    spec: &grasp_model::Spec,
    st: &ipm::Settings,
    n: u32,
    formulation: FormulationChoice,
) -> Result<report::Timing, Failure> {
    let quiet = ipm::Settings {
        verbose: false,
        ..st.clone()
    };
    let mut times = Vec::with_capacity(n as usize);
    // One solver for all `n`: its storage is reused and the SVD of `W` kept (as in a control
    // loop whose contacts stay put), every other value is computed again and every solve
    // starts cold.
    let first = Grasp::from_spec(spec).map_err(|e| Failure::usage(e.to_string()))?;
    let mut solver = formulation.solver(&first, &quiet);
    for _ in 0..n {
        let t = std::time::Instant::now();
        let grasp = Grasp::from_spec(spec).map_err(|e| Failure::usage(e.to_string()))?;
        let r = solver.solve(&grasp);
        let dt = t.elapsed();
        std::hint::black_box(&r);
        times.push(dt.as_secs_f64() * 1e6);
    }
    times.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        times[times.len() / 2]
    } else {
        0.5 * (times[times.len() / 2 - 1] + times[times.len() / 2])
    };
    Ok(report::Timing {
        repeats: n,
        median_us: median,
        min_us: times[0],
    })
}

fn finish_conic(
    file: &Path,
    sol: &ipm::Solution,
    objective: f64,
    json: bool,
) -> Result<(), Failure> {
    print!("{}", report::conic(file, sol, objective, json));
    match sol.status {
        ipm::Status::Optimal => Ok(()),
        ipm::Status::PrimalInfeasible | ipm::Status::DualInfeasible => Err(Failure {
            code: 1,
            message: format!("{}: {}", file.display(), report::status_words(sol.status)),
        }),
        s => Err(Failure {
            code: 3,
            message: format!(
                "{}: the solver did not converge: {} after {} iterations",
                file.display(),
                report::status_words(s),
                sol.info.iterations
            ),
        }),
    }
}

/// A bounds sweep's input: the spec text as read, the spec, its box and the nominal grasp.
struct SweepInput {
    text: String,
    spec: grasp_model::Spec,
    b: UncertainBox,
    grasp: Grasp,
}

fn sweep_input(label: &str, text: String) -> Result<SweepInput, Failure> {
    let bad = |e: &dyn std::fmt::Display| Failure::usage(format!("{label}: {e}"));
    let (spec, params) = grasp_model::sweep::parse_sweep_spec(&text).map_err(|e| bad(&e))?;
    let b = UncertainBox::new(&spec, params).map_err(|e| bad(&e))?;
    let grasp = b.nominal_grasp().map_err(|e| bad(&e))?;
    for w in spec.warnings() {
        eprintln!("{label}: warning: {w}");
    }
    Ok(SweepInput {
        text,
        spec,
        b,
        grasp,
    })
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, synced, then
/// renamed over `path`; after an error no file (and no half file) is left.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    use std::io::Write as _;
    let fail = |e: &dyn std::fmt::Display| {
        Failure::usage(format!("{}: cannot write: {e}", path.display()))
    };
    let name = path
        .file_name()
        .ok_or_else(|| fail(&"not a file name"))?
        .to_string_lossy()
        .into_owned();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(&e)
    })
}

/// The report to `output` (atomically) or to stdout.
fn emit(output: Option<&Path>, text: &str) -> Result<(), Failure> {
    match output {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// Runs `f` with a progress callback: a bar on stderr once the run has lasted a second, if
/// stderr is a terminal; nothing otherwise.
fn with_progress<T>(total: u64, f: impl FnOnce(&(dyn Fn(u64) + Sync)) -> T) -> T {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    use std::sync::atomic::{AtomicBool, Ordering};
    let tty = std::io::stderr().is_terminal();
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} solves, {elapsed} elapsed, ~{eta} left")
    {
        bar.set_style(style);
    }
    let start = std::time::Instant::now();
    let shown = AtomicBool::new(false);
    let progress = |n: u64| {
        bar.inc(n);
        if tty
            && !shown.load(Ordering::Relaxed)
            && start.elapsed() >= std::time::Duration::from_secs(1)
            && !shown.swap(true, Ordering::Relaxed)
        {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    };
    let out = f(&progress);
    bar.finish_and_clear();
    out
}

fn human_time(secs: f64) -> String {
    if secs < 120.0 {
        format!("{secs:.0} s")
    } else if secs < 7200.0 {
        format!("{:.0} min", secs / 60.0)
    } else if secs < 2.0 * 86400.0 {
        format!("{:.1} h", secs / 3600.0)
    } else if secs < 2.0 * 365.0 * 86400.0 {
        format!("{:.0} days", secs / 86400.0)
    } else {
        format!("{:.0} years", secs / (365.0 * 86400.0))
    }
}

/// Refuses a sweep of more than `max` vertices, with the time it would take: a nominal solve
/// timed (best of 3), times the solves per vertex, times the vertices, over the threads.
fn check_sweep_size(
    label: &str,
    input: &SweepInput,
    st: &ipm::Settings,
    options: &SweepOptions,
    threads: Option<usize>,
    max: u64,
) -> Result<(), Failure> {
    let v = input.b.vertex_count();
    if v <= max {
        return Ok(());
    }
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = std::time::Instant::now();
        std::hint::black_box(options.formulation.solve(&input.grasp, st).is_ok());
        best = best.min(t.elapsed().as_secs_f64());
    }
    let per_vertex = if options.face {
        best * (1 + 2 * input.grasp.components()) as f64
    } else {
        best
    };
    let n = uncertainty::sweep::thread_count(threads);
    let secs = per_vertex * v as f64 / n as f64;
    let shards = options.shard.count;
    let k = input.b.k();
    Err(Failure::usage(format!(
        "{}: {k} uncertain parameters give 2^{k} = {v} vertices, more than --max-vertices {max} \
         allows; at {:.0} us per vertex on {n} threads the sweep would take about {}{}. Pass \
         --max-vertices {v} to run it, or split it with --shard I/N",
        label,
        per_vertex * 1e6,
        human_time(secs),
        if shards > 1 {
            format!(
                " ({} per shard of {shards})",
                human_time(secs / shards as f64)
            )
        } else {
            String::new()
        }
    )))
}

/// The exit status of a complete sweep: 3 if any solve did not converge (vertex, sample or
/// nominal), else 1 if the grasp cannot hold somewhere in the box, else 0.
fn sweep_status(label: &str, input: &SweepInput, r: &SweepResult) -> Result<(), Failure> {
    let v = &r.vertex;
    let first = |notes: &[uncertainty::bounds::Note]| {
        notes
            .first()
            .map(|n| {
                format!(
                    " (first: vertex {} = {}: {})",
                    n.point,
                    bounds_report::short_list(&input.b.vertex_values(n.point)),
                    n.reason
                )
            })
            .unwrap_or_default()
    };
    let mut extra = Vec::new();
    let nominal_failed = matches!(r.nominal, Nominal::Failed { .. });
    if r.sample.failed > 0 {
        extra.push(format!("{} interior samples", r.sample.failed));
    }
    if nominal_failed {
        extra.push("the nominal values".to_string());
    }
    if v.failed > 0 || !extra.is_empty() {
        return Err(Failure {
            code: 3,
            message: format!(
                "{label}: the solver did not converge at {} of {} vertices{}{}; those answers are in no bound",
                v.failed,
                r.vertices,
                if extra.is_empty() {
                    String::new()
                } else {
                    format!(" and at {}", extra.join(" and "))
                },
                first(&v.failed_points)
            ),
        });
    }
    let mut extra = Vec::new();
    if r.sample.infeasible > 0 {
        extra.push(format!("{} interior samples", r.sample.infeasible));
    }
    if matches!(r.nominal, Nominal::Infeasible { .. }) {
        extra.push("the nominal values".to_string());
    }
    if v.infeasible > 0 || !extra.is_empty() {
        return Err(Failure {
            code: 1,
            message: format!(
                "{label}: infeasible: the grasp cannot hold at {} of {} vertices{}{}; the bounds are over the {}",
                v.infeasible,
                r.vertices,
                if extra.is_empty() {
                    String::new()
                } else {
                    format!(" and at {}", extra.join(" and "))
                },
                first(&v.infeasible_points),
                bounds_report::feasible_vertices(v.optimal)
            ),
        });
    }
    Ok(())
}

/// Prints (or writes) the report of a complete sweep and returns its exit status.
fn report_bounds(
    label: &str,
    input: &SweepInput,
    result: &SweepResult,
    show: &BoundsOutput,
) -> Result<(), Failure> {
    let view = bounds_report::View {
        spec: &input.spec,
        grasp: &input.grasp,
        b: &input.b,
        result,
    };
    let text = match show.format.unwrap_or(BoundsFormat::Table) {
        BoundsFormat::Table => bounds_report::table(&view),
        BoundsFormat::Json => bounds_report::json(&view),
        BoundsFormat::Csv => bounds_report::csv(&view),
    };
    if let Some(plot) = &show.plot {
        write_atomic(plot, bounds_report::svg(&view).as_bytes())?;
    }
    emit(show.output.as_deref(), &text)?;
    sweep_status(label, input, result)
}

/// `grasp bounds`.
fn bounds(a: &BoundsArgs) -> Result<(), Failure> {
    let label = label(&a.spec);
    let input = sweep_input(&label, read_text(&a.spec)?)?;
    // The tolerance of `grasp solve`: the nominal answer is then the one `grasp solve` prints.
    let mut st = a.solver.settings(GRASP_TOL)?;
    // --verbose: a line per solved point instead of an iteration log per solve (the settings,
    // which shards must share, do not depend on it).
    let verbose = std::mem::replace(&mut st.verbose, false);
    let shard = match &a.shard {
        Some(text) => Some(Shard::parse(text).map_err(|e| Failure::usage(e.to_string()))?),
        None => None,
    };
    if shard.is_some()
        && (a.show.plot.is_some() || matches!(a.show.format, Some(f) if f != BoundsFormat::Json))
    {
        return Err(Failure::usage(
            "--shard writes a shard file (JSON) for grasp merge; give --format and --plot to \
             grasp merge"
                .to_string(),
        ));
    }
    if a.face && !input.grasp.is_lp() {
        let e = uncertainty::UncertaintyError::FaceNeedsLp(input.grasp.model.to_string());
        return Err(Failure::usage(format!("{label}: {e}")));
    }
    let options = SweepOptions {
        chunk: a.chunk,
        warm_start: a.warm_start.choice(),
        formulation: a.formulation.choice(),
        face: a.face,
        samples: a.samples,
        seed: a.seed,
        shard: shard.unwrap_or(Shard::WHOLE),
    };
    let threads = a.threads.map(|n| n as usize);
    check_sweep_size(&label, &input, &st, &options, threads, a.max_vertices)?;
    let (v0, v1) = options.shard_vertices(input.b.vertex_count(), &input.grasp);
    if shard.is_some() && v0 == v1 {
        let v = input.b.vertex_count();
        let why = if options.shard_unit(&input.grasp) > 1 {
            let chains = v.div_ceil(options.chunk);
            format!(
                "the {v} vertices are {chains} warm-start chain{} of --chunk {} for {} shards \
                 (a smaller --chunk gives more chains)",
                if chains == 1 { "" } else { "s" },
                options.chunk,
                options.shard.count
            )
        } else {
            format!(
                "the {v} vertices are fewer than the {} shards",
                options.shard.count
            )
        };
        eprintln!(
            "grasp: {label}: shard {} holds no vertex: {why}",
            a.shard.as_deref().unwrap_or("")
        );
    }
    let (s0, s1) = options.shard.range(options.samples);
    let total = v1.saturating_sub(v0) + (s1 - s0);
    let log = |p: &uncertainty::PointLog| {
        eprintln!("grasp: {}", bounds_report::point_line(&input.b, p));
    };
    let result = with_progress(total, |progress| {
        let log: Option<uncertainty::Log> = if verbose { Some(&log) } else { None };
        uncertainty::run_on_logged(&input.b, &st, &options, threads, progress, log)
    })
    .map_err(|e| Failure::usage(format!("{label}: {e}")))?;
    if verbose {
        eprintln!("grasp: {}", bounds_report::nominal_line(&result.nominal));
    }
    if let Some(shard) = shard {
        let note = format!(
            "{label}: shard {}/{}: vertices {}..{}: {} optimal, {} infeasible, {} not converged",
            shard.index + 1,
            shard.count,
            result.vertex_range.0,
            result.vertex_range.1,
            result.vertex.optimal,
            result.vertex.infeasible,
            result.vertex.failed
        );
        let file = ShardFile::new(input.text, format!("{st:?}"), result);
        emit(a.show.output.as_deref(), &file.to_json())?;
        // The shard's file is written: its status is the merged result's (grasp merge).
        eprintln!("grasp: {note}");
        return Ok(());
    }
    report_bounds(&label, &input, &result, &a.show)
}

/// `grasp merge`.
fn merge(a: &MergeArgs) -> Result<(), Failure> {
    let mut files = Vec::with_capacity(a.files.len());
    for p in &a.files {
        let text = read_text(p)?;
        files.push(
            ShardFile::from_json(&text)
                .map_err(|e| Failure::usage(format!("{}: {e}", p.display())))?,
        );
    }
    let label = format!(
        "{}{}",
        a.files[0].display(),
        if a.files.len() > 1 { " ..." } else { "" }
    );
    let (spec, _settings, result) =
        uncertainty::merge(files).map_err(|e| Failure::usage(format!("{label}: {e}")))?;
    let input = sweep_input(&format!("{label} (its spec)"), spec)?;
    report_bounds(&label, &input, &result, &a.show)
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("grasp: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
