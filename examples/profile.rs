//! Repeats one benchmark case's whole solve, for profilers (callgrind, perf):
//! `cargo run --release --example profile -- "point-cone m=64" 100`.
//! The case names are those of `benches/compare.rs` (`benches/common/mod.rs`); a third
//! argument `clarabel` repeats Clarabel's solve instead (the reference, a dev-dependency).
#[path = "../benches/common/mod.rs"]
mod common;

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args
        .next()
        .unwrap_or_else(|| "thesis LP (Example 1)".to_string());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(100);
    let Some((_, grasp)) = common::cases()
        .into_iter()
        .find(|(c, _)| c.starts_with(&name))
    else {
        eprintln!("no case named {name:?}; cases:");
        for (c, _) in common::cases() {
            eprintln!("  {c}");
        }
        std::process::exit(2);
    };
    let st = ipm::Settings::default();
    let clarabel = args.next().as_deref() == Some("clarabel");
    let mut p = 0.0;
    for _ in 0..n {
        p = if clarabel {
            common::clarabel(std::hint::black_box(&grasp), st.tol_gap_rel)
        } else {
            common::ours(std::hint::black_box(&grasp), &st)
        };
    }
    let it = match grasp_model::solve(&grasp, &st) {
        Ok(grasp_model::GraspOutcome::Optimal(s)) => s.iterations,
        _ => 0,
    };
    println!("{name}: p* = {p:.10}, {it} iterations, {n} solves");
}
