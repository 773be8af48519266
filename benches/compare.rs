//! Ours next to Clarabel 0.11 on the same grasps, in one run, with the ratio printed
//! (docs/performance.md). Both sides time the whole solve: building W and the conic problem,
//! setup, the interior-point iterations and reading the answer back; both at tolerance 1e-9.
//!
//! `cargo bench --bench compare` prints the table; under `cargo test --benches` (no `--bench`
//! flag) each case runs once and only the optima are compared (CI smoke test).
mod common;

use std::time::Instant;

/// The medians of `a`'s and `b`'s times per call (us) and their last values, measured in
/// alternating rounds of about 10 ms each until `budget_s` is spent: the host's speed drifts
/// over seconds (a shared virtual machine), and rounds this short let both sides see the
/// same drift instead of one side a fast second and the other a slow one.
fn paired_medians(
    mut a: impl FnMut() -> f64,
    mut b: impl FnMut() -> f64,
    budget_s: f64,
) -> ((f64, f64), (f64, f64)) {
    // warm up and size the rounds
    let per_call = |f: &mut dyn FnMut() -> f64| {
        let t = Instant::now();
        let p = f();
        (t.elapsed().as_secs_f64().max(1e-7), p)
    };
    let (once_a, mut pa) = per_call(&mut a);
    let (once_b, mut pb) = per_call(&mut b);
    let round_s = 0.01;
    let reps = |once: f64| ((round_s / once) as usize).clamp(1, 2_000);
    let (ra, rb) = (reps(once_a), reps(once_b));
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < budget_s || ta.len() < 5 || tb.len() < 5 {
        for _ in 0..ra {
            let t = Instant::now();
            pa = std::hint::black_box(a());
            ta.push(t.elapsed().as_secs_f64() * 1e6);
        }
        for _ in 0..rb {
            let t = Instant::now();
            pb = std::hint::black_box(b());
            tb.push(t.elapsed().as_secs_f64() * 1e6);
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    ((median(ta), pa), (median(tb), pb))
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let tol = 1e-9;
    let st = ipm::Settings {
        tol_feas: tol,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        ..ipm::Settings::default()
    };
    if bench {
        println!(
            "| problem | ours (us, median) | Clarabel (us, median) | Clarabel / ours | p* ours | p* Clarabel |"
        );
        println!("|---|---|---|---|---|---|");
    }
    let mut cone_times = Vec::new();
    for (name, grasp) in common::cases() {
        let mut solver = grasp_model::GraspSolver::new(&st);
        if !bench {
            let (a, b) = (
                common::ours(&mut solver, &grasp),
                common::clarabel(&grasp, tol),
            );
            assert!(
                (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                "{name}: ours {a} vs Clarabel {b}"
            );
            println!("{name}: p* {a:.9} (Clarabel {b:.9}) ok");
            continue;
        }
        // ours and Clarabel in alternating rounds of about 10 ms, 1.2 s in all
        let ((o, pa), (c, pb)) = paired_medians(
            || common::ours(&mut solver, &grasp),
            || common::clarabel(&grasp, tol),
            1.2,
        );
        println!(
            "| {name} | {o:.1} | {c:.1} | {:.2} | {pa:.9} | {pb:.9} |",
            c / o
        );
        if let Some(m) = name.strip_prefix("point-cone m=") {
            cone_times.push((m.parse::<f64>().unwrap(), o));
        }
    }
    if bench {
        // log-log slope of our time against m from m = 16 to m = 256 (least squares)
        let pts: Vec<(f64, f64)> = cone_times
            .iter()
            .filter(|(m, _)| *m >= 16.0)
            .map(|(m, t)| (m.ln(), t.ln()))
            .collect();
        let n = pts.len() as f64;
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        let (mx, my) = (sx / n, sy / n);
        let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        println!("\nlog-log slope of our time vs m (point-cone, m = 16..256): {slope:.2}");
    }
}
