//! `grasp`: the command line over the grasp model and the interior-point solver.
//!
//! The binary holds no math: it reads files, calls `grasp-model` / `ipm`, prints through
//! [`report`] and maps outcomes to the exit statuses of INTERFACE.md:
//! 0 success, 1 no solution (infeasible grasp or problem), 2 bad input or usage,
//! 3 the solver failed to converge.

mod report;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use grasp_model::{Grasp, GraspError, GraspOutcome};

/// Optimal contact forces for a multi-fingered grasp, and the LP/SDP solver behind them.
#[derive(Parser, Debug)]
#[command(name = "grasp", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve a grasp spec: the optimal force distribution.
    Solve {
        /// The grasp spec (TOML, see INTERFACE.md).
        spec: PathBuf,
        #[command(flatten)]
        out: OutputArgs,
        #[command(flatten)]
        solver: SolverArgs,
        /// Solve N times in-process and report the median and minimum time of the whole solve
        /// (model, reduction, interior-point method, back-map) in the output.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
        repeat: Option<u32>,
    },
    /// Validate a grasp spec; print W's rank and the reduced problem's size.
    Check {
        /// The grasp spec (TOML).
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
    /// Fraction of the largest feasible step (0 < gamma < 1).
    #[arg(long)]
    gamma: Option<f64>,
    /// Relative gap and residual tolerance.
    #[arg(long)]
    tol: Option<f64>,
    /// Iteration limit.
    #[arg(long)]
    max_iter: Option<usize>,
    /// Print the interior-point iteration log to stderr.
    #[arg(long, short)]
    verbose: bool,
}

impl SolverArgs {
    fn settings(&self) -> Result<ipm::Settings, Failure> {
        let mut st = match self.variant {
            VariantArg::Mehrotra => ipm::Settings::default(),
            VariantArg::Basic => ipm::Settings::basic(self.sigma, 0.9),
        };
        if let Some(g) = self.gamma {
            st.gamma = g;
        }
        if let Some(t) = self.tol {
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

fn read_text(path: &Path) -> Result<String, Failure> {
    let bytes = std::fs::read(path)
        .map_err(|e| Failure::usage(format!("{}: cannot read: {e}", path.display())))?;
    String::from_utf8(bytes).map_err(|e| {
        Failure::usage(format!(
            "{}: not UTF-8 text (byte {})",
            path.display(),
            e.utf8_error().valid_up_to()
        ))
    })
}

fn load_grasp(path: &Path) -> Result<Grasp, Failure> {
    let text = read_text(path)?;
    let spec = grasp_model::parse_spec(&text)
        .map_err(|e| Failure::usage(format!("{}: {e}", path.display())))?;
    Grasp::from_spec(&spec).map_err(|e| Failure::usage(format!("{}: {e}", path.display())))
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
        message: format!("{}: {e}", path.display()),
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Solve {
            spec,
            out,
            solver,
            repeat,
        } => {
            let grasp = load_grasp(&spec)?;
            let st = solver.settings()?;
            let outcome = grasp_model::solve(&grasp, &st);
            let timing = match (&outcome, repeat) {
                (Ok(GraspOutcome::Optimal(_)), Some(n)) => Some(time_solves(&spec, &st, n)?),
                _ => None,
            };
            match outcome {
                Ok(GraspOutcome::Optimal(sol)) => {
                    let json = out.format == Format::Json;
                    print!("{}", report::solution(&grasp, &sol, json, timing.as_ref()));
                    Ok(())
                }
                Ok(GraspOutcome::Infeasible(inf)) => {
                    if out.format == Format::Json {
                        print!("{}", report::infeasible_json(&grasp, &inf));
                    }
                    Err(Failure {
                        code: 1,
                        message: format!("{}: infeasible: {}", spec.display(), inf.description),
                    })
                }
                Err(e) => {
                    if out.format == Format::Json {
                        print!("{}", report::error_json(&grasp, &e));
                    }
                    Err(grasp_failure(&spec, &e))
                }
            }
        }
        Command::Check { spec, out } => {
            let grasp = load_grasp(&spec)?;
            let rep = grasp_model::check(&grasp).map_err(|e| grasp_failure(&spec, &e))?;
            print!(
                "{}",
                report::check(&grasp, &rep, out.format == Format::Json)
            );
            if let Some((_, description)) = &rep.deficiency {
                return Err(Failure {
                    code: 1,
                    message: format!(
                        "{}: the grasp matrix W has rank {} < 6: the contacts cannot resist {description}",
                        spec.display(),
                        rep.rank
                    ),
                });
            }
            Ok(())
        }
        Command::Lp { file, out, solver } => {
            let text = read_text(&file)?;
            let mps = ipm::io::mps::parse_mps(&text)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            let st = solver.settings()?;
            let sol = ipm::solve(&mps.to_conic(), &st)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            let objective = sol.info.primal_objective + mps.objective_offset();
            finish_conic(&file, &sol, objective, out.format == Format::Json)
        }
        Command::Sdp { file, out, solver } => {
            let text = read_text(&file)?;
            let sdpa = ipm::io::sdpa::parse_sdpa(&text)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            let st = solver.settings()?;
            let sol = ipm::solve(&sdpa.to_conic(), &st)
                .map_err(|e| Failure::usage(format!("{}: {e}", file.display())))?;
            // SDPA's (P) is our primal: the primal objective is SDPLIB's published value.
            let objective = sol.info.primal_objective;
            finish_conic(&file, &sol, objective, out.format == Format::Json)
        }
    }
}

/// Times `n` whole solves of the spec at `path` (parse excluded: model, reduction, IPM,
/// back-map and verification included), in microseconds.
fn time_solves(path: &Path, st: &ipm::Settings, n: u32) -> Result<report::Timing, Failure> {
    let text = read_text(path)?;
    let spec = grasp_model::parse_spec(&text)
        .map_err(|e| Failure::usage(format!("{}: {e}", path.display())))?;
    let quiet = ipm::Settings {
        verbose: false,
        ..st.clone()
    };
    let mut times = Vec::with_capacity(n as usize);
    for _ in 0..n {
        let t = std::time::Instant::now();
        let grasp = Grasp::from_spec(&spec).map_err(|e| Failure::usage(e.to_string()))?;
        let r = grasp_model::solve(&grasp, &quiet);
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
