//! The corpus of barely feasible grasps (`tests/common/boundary.rs`): generates the cases,
//! solves each as `grasp solve` does (`grasp_model::solve`, default settings with the CLI's
//! tolerance 1e-11), compares with Clarabel and prints the summary tables.
//!
//! ```text
//! cargo run --release -p grasp-model --example boundary_corpus -- --count 1000 --seed 1
//!     [--dump DIR]      write every case without an answer or with a wrong one as a TOML
//!                       spec into DIR (`grasp solve DIR/case-….toml` replays it)
//!     [--records FILE]  write one tab-separated line per case into FILE
//!     [--tol T]         gap and feasibility tolerance (default 1e-11, as `grasp solve`)
//!     [--library-default]  ipm::Settings::default() instead (tolerance 1e-9)
//! ```
//!
//! The exit status is 1 when an answer is wrong, 0 otherwise (cases without an answer are
//! counted, not failed).

#[path = "../tests/common/mod.rs"]
mod common;

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use common::boundary::{
    CASES_PER_GROUP, RECORD_HEADER, Summary, Verdict, cli_settings, dump, group, record_line,
    run_case,
};

struct Options {
    count: usize,
    seed: u64,
    dump: Option<PathBuf>,
    records: Option<PathBuf>,
    settings: ipm::Settings,
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        count: 1000,
        seed: 1,
        dump: None,
        records: None,
        settings: cli_settings(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--count" => o.count = value()?.parse().map_err(|e| format!("--count: {e}"))?,
            "--seed" => o.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--dump" => o.dump = Some(PathBuf::from(value()?)),
            "--records" => o.records = Some(PathBuf::from(value()?)),
            "--tol" => {
                let t: f64 = value()?.parse().map_err(|e| format!("--tol: {e}"))?;
                o.settings.tol_gap_rel = t;
                o.settings.tol_gap_abs = t;
                o.settings.tol_feas = t;
            }
            "--library-default" => o.settings = ipm::Settings::default(),
            "--help" | "-h" => {
                return Err(
                    "usage: boundary_corpus [--count N] [--seed S] [--dump DIR] \
                            [--records FILE] [--tol T] [--library-default]"
                        .to_string(),
                );
            }
            other => return Err(format!("unknown argument {other} (try --help)")),
        }
    }
    Ok(o)
}

fn main() -> ExitCode {
    let o = match parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let mut cases = Vec::with_capacity(o.count);
    let mut records = Vec::with_capacity(o.count);
    let groups = o.count.div_ceil(CASES_PER_GROUP);
    for g in 0..groups {
        for case in group(o.seed, g) {
            if cases.len() == o.count {
                break;
            }
            records.push(run_case(&case, &o.settings));
            cases.push(case);
        }
        if (g + 1) % 25 == 0 || g + 1 == groups {
            eprintln!("{} of {} cases", cases.len(), o.count);
        }
    }
    let summary = Summary {
        cases: &cases,
        records: &records,
        settings: &o.settings,
    };
    println!("seed {}", o.seed);
    print!("{summary}");
    if let Some(path) = &o.records {
        let mut text = format!("{RECORD_HEADER}\n");
        for (c, r) in cases.iter().zip(&records) {
            text.push_str(&record_line(c, r));
            text.push('\n');
        }
        if let Err(e) = std::fs::write(path, text) {
            eprintln!("{}: {e}", path.display());
            return ExitCode::from(2);
        }
    }
    if let Some(dir) = &o.dump {
        let mut written = 0;
        for (c, r) in cases.iter().zip(&records) {
            if !(r.verdict == Verdict::NoAnswer || r.verdict.is_wrong()) {
                continue;
            }
            match dump(dir, c, r) {
                Ok(_) => written += 1,
                Err(e) => {
                    eprintln!("{}: {e}", dir.display());
                    return ExitCode::from(2);
                }
            }
        }
        println!("{written} specs written to {}", dir.display());
    }
    let _ = std::io::stdout().flush();
    if summary.wrong().is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
