//! Uncertainty sweeps over the 2^k vertices of a parameter box, ours next to Clarabel 0.11 in
//! one run, with the ratios printed. The targets: a 2^16-vertex LP sweep in under 1 s wall,
//! a 2^12-vertex Example 2 SDP sweep in under 1 s.
//!
//! The boxes: examples/thesis-lp.toml (Example 1, point-pyramid LP) and
//! examples/thesis-sdp.toml (Example 2, soft-finger elliptic model) with k `[[uncertain]]`
//! entries at `absolute = 0.001`, in this order: `contact.N.position.{x,y,z}` for N = 1..4,
//! then `wrench.force.{x,y,z}` and `wrench.torque.x`. Cases: LP k = 10, 12, 14, 16 and SDP
//! k = 10, 12, each cold (`WarmStart::Off`) and warm (`WarmStart::On`); note that
//! `SweepOptions::default()` (`WarmStart::Auto`) is cold for the LP but warm for the SDP.
//!
//! Per case, at tolerance 1e-9 on both sides (`ipm::Settings::default()`):
//! * ours parallel: `uncertainty::run` on rayon's global pool (wall time, vertices per second,
//!   iterations per vertex from the result's work counters);
//! * ours serial: cold rows a single-thread loop over `v in 0..2^k` of
//!   `b.grasp_at(&b.vertex_values(v))` and `grasp_model::solve`; warm rows
//!   `uncertainty::run` with `parallel = false` (the warm chains need the sweep);
//! * Clarabel serial: the same loop with Clarabel's LP (pyramid) / SOCP (elliptic) form of the
//!   grasp (`common::clarabel_ref::solve`, as `common::clarabel`), every vertex.
//!
//! `cargo bench --bench sweep` prints the markdown table (about two minutes on 2 cores).
//! Under `cargo test --release --benches` (no `--bench` flag) only the 2^10-vertex LP and SDP
//! boxes run, once, untimed, and the answers are checked: every vertex optimal, p* at every
//! 64th vertex equal to Clarabel's to 1e-6 relative, the sweep's bounds bracketing that
//! vertex's forces (and, for the SDP, whose optimum is unique, Clarabel's forces too).
mod common;

use std::hint::black_box;
use std::time::Instant;

use grasp_model::{Grasp, GraspOutcome};
use uncertainty::{SweepOptions, SweepResult, UncertainBox, WarmStart};

const LP_SPEC: &str = include_str!("../examples/thesis-lp.toml");
const SDP_SPEC: &str = include_str!("../examples/thesis-sdp.toml");

/// The uncertain parameters, in the order they are added.
const PARAMETERS: [&str; 16] = [
    "contact.1.position.x",
    "contact.1.position.y",
    "contact.1.position.z",
    "contact.2.position.x",
    "contact.2.position.y",
    "contact.2.position.z",
    "contact.3.position.x",
    "contact.3.position.y",
    "contact.3.position.z",
    "contact.4.position.x",
    "contact.4.position.y",
    "contact.4.position.z",
    "wrench.force.x",
    "wrench.force.y",
    "wrench.force.z",
    "wrench.torque.x",
];

/// Clarabel's tolerance: the same as `ipm::Settings::default()`'s.
const TOL: f64 = 1e-9;

/// The box of `spec` with the first `k` of [`PARAMETERS`] uncertain by ±0.001.
fn sweep_box(spec: &str, k: usize) -> UncertainBox {
    let mut text = spec.to_string();
    for p in &PARAMETERS[..k] {
        text += &format!("\n[[uncertain]]\nparameter = \"{p}\"\nabsolute = 0.001\n");
    }
    let (spec, params) = grasp_model::sweep::parse_sweep_spec(&text).expect("valid sweep spec");
    let b = UncertainBox::new(&spec, params).expect("valid box");
    assert_eq!(b.k(), k);
    b
}

fn grasp_at(b: &UncertainBox, v: u64) -> Grasp {
    b.grasp_at(&b.vertex_values(v)).expect("vertex grasp")
}

fn options(warm: WarmStart) -> SweepOptions {
    SweepOptions {
        warm_start: warm,
        ..SweepOptions::default()
    }
}

fn sweep(b: &UncertainBox, st: &ipm::Settings, warm: WarmStart, parallel: bool) -> SweepResult {
    uncertainty::run(b, st, &options(warm), parallel, &|_| {}).expect("sweep runs")
}

/// Our cold solve of one vertex: (p*, c), or `None` when not optimal.
/// Our answer at vertex `v` as the sweep reports it: values within the answer's zero
/// threshold of 0 are 0 (docs/interface.md §3).
fn ours_at(b: &UncertainBox, v: u64, st: &ipm::Settings) -> Option<(f64, Vec<f64>)> {
    use grasp_model::forces::{snap, zero_threshold};
    match grasp_model::solve(&grasp_at(b, v), st) {
        Ok(GraspOutcome::Optimal(s)) => {
            let zero = zero_threshold(&s, st);
            Some((
                snap(s.objective, zero),
                s.c.iter().map(|&x| snap(x, zero)).collect(),
            ))
        }
        _ => None,
    }
}

/// The serial loop of our cold solves; returns (seconds, vertices not optimal).
fn ours_serial(b: &UncertainBox, st: &ipm::Settings) -> (f64, u64) {
    let t = Instant::now();
    let mut bad = 0;
    for v in 0..b.vertex_count() {
        let g = grasp_at(b, v);
        match black_box(grasp_model::solve(&g, st)) {
            Ok(GraspOutcome::Optimal(_)) => {}
            _ => bad += 1,
        }
    }
    (t.elapsed().as_secs_f64(), bad)
}

/// The serial loop of Clarabel solves; returns (seconds, vertices not `Solved`, iterations).
fn clarabel_serial(b: &UncertainBox) -> (f64, u64, u64) {
    let t = Instant::now();
    let (mut bad, mut iterations) = (0, 0);
    for v in 0..b.vertex_count() {
        let g = grasp_at(b, v);
        let a = black_box(common::clarabel_ref::solve(&g, TOL));
        iterations += a.iterations as u64;
        if !a.solved() {
            bad += 1;
        }
    }
    (t.elapsed().as_secs_f64(), bad, iterations)
}

/// How far `x` lies outside `[lo, hi]`, relative to the size of the numbers (0 inside).
fn outside(x: f64, lo: f64, hi: f64) -> f64 {
    (lo - x).max(x - hi).max(0.0) / x.abs().max(1.0)
}

/// How far the forces of one vertex may stray, in the tests, from another solve of the same
/// vertex (Clarabel's, or our warm one): Example 2's objective grows only quadratically when
/// torsion moves between contacts 1 and 3 (reference_clarabel.rs), so at gap 1e-9 the
/// torsions are known to about √(1e-9 · p*) ≈ 1e-4 while p* is known to 1e-9.
const FORCE_TOL: f64 = 5e-4;

/// Test mode: one box, checked (module documentation).
fn check(name: &str, b: &UncertainBox, st: &ipm::Settings) {
    let n = b.vertex_count();
    let sdp = !b.nominal_grasp().unwrap().model.is_lp();
    let cold = sweep(b, st, WarmStart::Off, true);
    let warm = sweep(b, st, WarmStart::On, true);
    for (how, r) in [("cold", &cold), ("warm", &warm)] {
        assert_eq!(
            (r.vertex.optimal, r.vertex.infeasible, r.vertex.failed),
            (n, 0, 0),
            "{name} {how}: every vertex optimal (failed: {:?}, infeasible: {:?})",
            r.vertex.failed_points,
            r.vertex.infeasible_points
        );
    }
    // Largest relative p* difference to Clarabel; largest force difference to Clarabel (SDP);
    // largest excess over the bounds of our forces (cold sweep, warm sweep) and of Clarabel's.
    let (mut dp, mut dc) = (0f64, 0f64);
    let mut excess = [0f64; 3];
    let mut sampled = 0;
    for v in (0..n).step_by(64) {
        let (p, c) = ours_at(b, v, st).unwrap_or_else(|| panic!("{name}: vertex {v} optimal"));
        let a = common::clarabel_ref::solve(&grasp_at(b, v), TOL);
        assert!(a.solved(), "{name}: Clarabel at vertex {v}: {:?}", a.status);
        let rel = (p - a.objective).abs() / a.objective.abs().max(1.0);
        assert!(
            rel <= 1e-6,
            "{name}: vertex {v}: p* ours {p} vs Clarabel {}",
            a.objective
        );
        dp = dp.max(rel);
        // A cold sweep solves each vertex as `grasp_model::solve` does: its bounds hold our
        // forces up to rounding. A warm one ends elsewhere inside the solver's tolerance.
        for (i, how, r, slack) in [(0, "cold", &cold, 1e-9), (1, "warm", &warm, FORCE_TOL)] {
            let bounds = r.vertex.bounds.as_ref().expect("bounds");
            let o = &bounds.objective;
            assert!(
                outside(p, o.lower.value, o.upper.value) <= 1e-9,
                "{name} {how}: p* {p} at vertex {v} outside [{}, {}]",
                o.lower.value,
                o.upper.value
            );
            assert_eq!(bounds.components.len(), c.len());
            // The SDP's optimum is unique: Clarabel's forces are the same point and lie in
            // the bounds as well; the LP's optimal set is a face (docs/theory.md §9): ours only.
            let clarabel_c: &[f64] = if sdp { &a.c } else { &[] };
            for (j, iv) in bounds.components.iter().enumerate() {
                let (lo, hi) = (iv.lower.value, iv.upper.value);
                let e = outside(c[j], lo, hi);
                assert!(
                    e <= slack,
                    "{name} {how}: vertex {v}: c[{j}] = {} outside [{lo}, {hi}]",
                    c[j]
                );
                excess[i] = excess[i].max(e);
                if let Some(&x) = clarabel_c.get(j) {
                    let e = outside(x, lo, hi);
                    assert!(
                        e <= FORCE_TOL,
                        "{name} {how}: vertex {v}: Clarabel's c[{j}] = {x} outside [{lo}, {hi}]"
                    );
                    excess[2] = excess[2].max(e);
                }
            }
        }
        if sdp {
            let d = c
                .iter()
                .zip(&a.c)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(
                d <= FORCE_TOL,
                "{name}: vertex {v}: c ours {c:?} vs Clarabel {:?}",
                a.c
            );
            dc = dc.max(d);
        }
        sampled += 1;
    }
    let clarabel = if sdp {
        format!(
            "; forces = Clarabel's to {dc:.1e}, Clarabel's outside the bounds by at most {:.1e}",
            excess[2]
        )
    } else {
        String::new()
    };
    println!(
        "{name}: {n} vertices optimal (cold and warm); {sampled} sampled vertices: p* = \
         Clarabel's to {dp:.1e} relative; our forces outside the bounds by at most {:.1e} \
         (cold sweep), {:.1e} (warm sweep){clarabel}: ok",
        excess[0], excess[1]
    );
}

struct Row {
    case: String,
    vertices: u64,
    parallel: f64,
    serial: f64,
    clarabel: f64,
    iterations: f64,
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let st = ipm::Settings::default();
    assert_eq!(
        (st.tol_gap_abs, st.tol_gap_rel, st.tol_feas),
        (TOL, TOL, TOL)
    );
    if !bench {
        let t = Instant::now();
        check("LP k=10", &sweep_box(LP_SPEC, 10), &st);
        check("SDP k=10", &sweep_box(SDP_SPEC, 10), &st);
        println!("sweep checks: {:.1} s", t.elapsed().as_secs_f64());
        return;
    }
    let threads = uncertainty::sweep::thread_count(None);
    let cases = [
        ("LP", LP_SPEC, 10),
        ("LP", LP_SPEC, 12),
        ("LP", LP_SPEC, 14),
        ("LP", LP_SPEC, 16),
        ("SDP", SDP_SPEC, 10),
        ("SDP", SDP_SPEC, 12),
    ];
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for (model, spec, k) in cases {
        let b = sweep_box(spec, k);
        let n = b.vertex_count();
        eprintln!("{model} k={k}: {n} vertices ...");
        let (clarabel, c_bad, c_iter) = clarabel_serial(&b);
        if c_bad > 0 {
            notes.push(format!(
                "{model} k={k}: Clarabel not Solved at {c_bad} vertices"
            ));
        }
        let (serial, o_bad) = ours_serial(&b, &st);
        if o_bad > 0 {
            notes.push(format!(
                "{model} k={k}: ours (serial loop) not optimal at {o_bad} vertices"
            ));
        }
        notes.push(format!(
            "{model} k={k}: Clarabel {:.2} iterations per vertex",
            c_iter as f64 / n as f64
        ));
        for warm in [WarmStart::Off, WarmStart::On] {
            let t = Instant::now();
            let r = black_box(sweep(&b, &st, warm, true));
            let parallel = t.elapsed().as_secs_f64();
            let v = &r.vertex;
            if v.optimal != n {
                notes.push(format!(
                    "{model} k={k} {warm:?}: {} optimal, {} infeasible, {} failed of {n}",
                    v.optimal, v.infeasible, v.failed
                ));
            }
            let serial = if warm == WarmStart::Off {
                serial
            } else {
                let t = Instant::now();
                black_box(sweep(&b, &st, warm, false));
                t.elapsed().as_secs_f64()
            };
            let label = if warm == WarmStart::Off {
                "cold"
            } else {
                "warm"
            };
            rows.push(Row {
                case: format!("{model} k={k} {label}"),
                vertices: n,
                parallel,
                serial,
                clarabel,
                iterations: v.work.iterations as f64 / v.work.solves as f64,
            });
        }
    }
    println!(
        "ours parallel: uncertainty::run on {threads} threads; serial columns: 1 thread; \
         tolerance 1e-9 both sides; every vertex solved by both (no scaling)\n"
    );
    println!(
        "| case | vertices | ours parallel wall (s) | ours parallel vertices/s | ours serial (s) | \
         Clarabel serial (s) | Clarabel / ours serial | Clarabel / ours parallel | \
         iterations per vertex |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {:.3} | {:.0} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} |",
            r.case,
            r.vertices,
            r.parallel,
            r.vertices as f64 / r.parallel,
            r.serial,
            r.clarabel,
            r.clarabel / r.serial,
            r.clarabel / r.parallel,
            r.iterations
        );
    }
    println!(
        "\ncold: WarmStart::Off; warm: WarmStart::On (chains of 64 vertices). Ours serial: cold \
         rows a loop of grasp_at + grasp_model::solve, warm rows uncertainty::run serially. \
         Iterations per vertex: ours, from the parallel sweep's work counters."
    );
    for n in notes {
        println!("- {n}");
    }
}
