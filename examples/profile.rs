//! Repeats one benchmark case's whole solve, for profilers (callgrind, perf):
//! `cargo run --release --example profile -- "point-cone m=64" 100`.
//! The case names are those of `benches/compare.rs` (`benches/common/mod.rs`), or a spec
//! file (`examples/thesis-sdp.toml`); a third
//! argument `clarabel` repeats Clarabel's solve instead (the reference, a dev-dependency).
//! Environment: `KKT=sep|dense` forces the Newton system, `FORM=reduced|full|structured` the
//! formulation (`grasp_model::GraspSolver::with_formulation`, no fallback).
#[path = "../benches/common/mod.rs"]
mod common;

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args
        .next()
        .unwrap_or_else(|| "thesis LP (Example 1)".to_string());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(100);
    let found = if name.ends_with(".toml") {
        let text = std::fs::read_to_string(&name).expect("readable spec");
        let spec = grasp_model::parse_spec(&text).expect("valid spec");
        Some(grasp_model::Grasp::from_spec(&spec).expect("valid grasp"))
    } else {
        common::cases()
            .into_iter()
            .find(|(c, _)| c.starts_with(&name))
            .map(|(_, g)| g)
    };
    let Some(grasp) = found else {
        eprintln!("no case named {name:?}; cases:");
        for (c, _) in common::cases() {
            eprintln!("  {c}");
        }
        std::process::exit(2);
    };
    let mut st = ipm::Settings::default();
    match std::env::var("KKT").as_deref() {
        Ok("sep") => st.kkt = ipm::KktMethod::Structured,
        Ok("dense") => st.kkt = ipm::KktMethod::Dense,
        _ => {}
    }
    st.verbose = std::env::var("VERBOSE").is_ok();
    if let Some(r) = std::env::var("REFINE").ok().and_then(|v| v.parse().ok()) {
        st.refine_steps = r;
    }
    let form = match std::env::var("FORM").as_deref() {
        Ok("reduced") => Some(grasp_model::Formulation::Reduced),
        Ok("full") => Some(grasp_model::Formulation::FullSpace),
        Ok("structured") => Some(grasp_model::Formulation::Structured),
        _ => None,
    };
    let clarabel = args.next().as_deref() == Some("clarabel");
    let mut p = 0.0;
    let mut solver = match form {
        Some(f) => grasp_model::GraspSolver::with_formulation(&st, f),
        None => grasp_model::GraspSolver::new(&st),
    };
    for _ in 0..n {
        p = if clarabel {
            common::clarabel(std::hint::black_box(&grasp), st.tol_gap_rel)
        } else {
            common::ours(&mut solver, std::hint::black_box(&grasp))
        };
    }
    let it = match grasp_model::solve(&grasp, &st) {
        Ok(grasp_model::GraspOutcome::Optimal(s)) => s.iterations,
        _ => 0,
    };
    println!("{name}: p* = {p:.10}, {it} iterations, {n} solves");
}
