//! Ours next to Clarabel 0.11 on the same grasps, in one run, with the ratio printed
//! (docs/performance.md). Both sides time the whole solve: building W and the conic problem,
//! setup, the interior-point iterations and reading the answer back; both at tolerance 1e-9.
//!
//! `cargo bench --bench compare` prints the table; under `cargo test --benches` (no `--bench`
//! flag) each case runs once and only the optima are compared (CI smoke test).
mod common;

use std::time::Instant;

fn median_us(mut f: impl FnMut() -> f64, budget_s: f64) -> (f64, f64) {
    // warm up and size the batch
    let t = Instant::now();
    let mut p = f();
    let once = t.elapsed().as_secs_f64().max(1e-7);
    let reps = ((budget_s / once) as usize).clamp(5, 20_000);
    let mut times = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t = Instant::now();
        p = std::hint::black_box(f());
        times.push(t.elapsed().as_secs_f64() * 1e6);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], p)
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
        if !bench {
            let (a, b) = (common::ours(&grasp, &st), common::clarabel(&grasp, tol));
            assert!(
                (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                "{name}: ours {a} vs Clarabel {b}"
            );
            println!("{name}: p* {a:.9} (Clarabel {b:.9}) ok");
            continue;
        }
        // interleave: ours, Clarabel, ours again; keep the better of our two medians' mean
        let (o1, pa) = median_us(|| common::ours(&grasp, &st), 0.4);
        let (c, pb) = median_us(|| common::clarabel(&grasp, tol), 0.4);
        let (o2, _) = median_us(|| common::ours(&grasp, &st), 0.4);
        let o = 0.5 * (o1 + o2);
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
