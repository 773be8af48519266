//! Measures what warm starts save: iterations and wall time of a sweep with and without them,
//! serial and parallel. `cargo run --release -p uncertainty --example warm_start -- SPEC...`
//! (default: the thesis' Tables 3.1 and 4.1).

use std::time::Instant;

use uncertainty::{SweepOptions, UncertainBox, WarmStart};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() {
        args = vec![
            "examples/thesis-table-3-1.toml".into(),
            "examples/thesis-table-4-1.toml".into(),
        ];
    }
    let settings = ipm::Settings::default();
    for path in args {
        let text = std::fs::read_to_string(&path).expect("readable spec");
        let (spec, params) = grasp_model::sweep::parse_sweep_spec(&text).expect("valid spec");
        let b = UncertainBox::new(&spec, params).expect("valid box");
        println!("{path}: k = {}, {} vertices", b.k(), b.vertex_count());
        for parallel in [false, true] {
            for warm in [false, true] {
                let o = SweepOptions {
                    warm_start: if warm { WarmStart::On } else { WarmStart::Off },
                    ..SweepOptions::default()
                };
                let t = Instant::now();
                let r = uncertainty::run(&b, &settings, &o, parallel, &|_| {}).expect("sweep runs");
                let dt = t.elapsed().as_secs_f64();
                let w = r.vertex.work;
                println!(
                    "  warm start {:<3} {:<8}: {:>9} iterations ({:.2} per vertex), {} warm kept, {} discarded, {} optimal, {} infeasible, {} failed, {:.3} s",
                    if warm { "on" } else { "off" },
                    if parallel { "parallel" } else { "serial" },
                    w.iterations,
                    w.iterations as f64 / w.solves as f64,
                    w.warm_kept,
                    w.warm_discarded,
                    r.vertex.optimal,
                    r.vertex.infeasible,
                    r.vertex.failed,
                    dt
                );
            }
        }
    }
}
