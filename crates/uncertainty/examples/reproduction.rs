//! The thesis' eight uncertainty tables next to ours, as the Markdown tables of
//! docs/reproduction.md: `cargo run --release -p uncertainty --example reproduction`.
//!
//! Per table and finger: the published normal-force bounds (thesis Tables 3.1-3.4, 4.1-4.4),
//! the reference (Clarabel, docs/theory.md §12), ours (`grasp bounds examples/thesis-table-X-Y.toml`)
//! and, for the LP, ours over each vertex's whole optimal face (`--face`).

#[path = "../tests/common/tables.rs"]
mod tables;

use std::path::PathBuf;

use tables::{LP_TABLES, SDP_OBJECTIVE, SDP_TABLES, Table};
use uncertainty::{SweepOptions, SweepResult, UncertainBox};

fn sweep(table: &str, face: bool) -> (UncertainBox, SweepResult) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(format!("thesis-table-{table}.toml"));
    let text = std::fs::read_to_string(&path).expect("example spec");
    let (spec, params) = grasp_model::sweep::parse_sweep_spec(&text).expect("valid spec");
    let b = UncertainBox::new(&spec, params).expect("valid box");
    let o = SweepOptions {
        face,
        ..SweepOptions::default()
    };
    let r = uncertainty::run(&b, &ipm::Settings::default(), &o, true, &|_| {}).expect("sweep");
    (b, r)
}

fn pair(v: [f64; 2]) -> String {
    // Four decimals like the thesis; -0.0000 (solver noise around a zero force) as 0.0000.
    let f = |x: f64| format!("{:.4}", if x.abs() < 5e-5 { 0.0 } else { x });
    format!("[{}, {}]", f(v[0]), f(v[1]))
}

fn normal(s: &uncertainty::Summary, per_contact: usize, finger: usize) -> [f64; 2] {
    let iv = s.components[finger * per_contact];
    [iv.lower.value, iv.upper.value]
}

fn sigma(b: &UncertainBox) -> String {
    let nominal = b.nominal_values();
    b.parameters()
        .iter()
        .zip(nominal)
        .map(|(p, v)| format!("{}", ((p.upper - v) / v.abs() * 1000.0).round() / 1000.0))
        .collect::<Vec<_>>()
        .join(", ")
}

fn table(kind: &str, (table, published, reference): &Table, objective: Option<[f64; 2]>) -> f64 {
    let lp = kind == "LP";
    let (b, r) = sweep(table, false);
    let k = if lp { 3 } else { 4 };
    let ours = r.vertex.bounds.as_ref().expect("feasible vertices");
    let face = if lp {
        sweep(table, true).1.vertex.face_bounds
    } else {
        None
    };
    println!(
        "### Table {} ({kind}, sigma = {})\n",
        table.replace('-', "."),
        sigma(&b)
    );
    println!(
        "`grasp bounds examples/thesis-table-{table}.toml{}`: {} of {} vertices optimal.\n",
        if lp { " [--face]" } else { "" },
        r.vertex.optimal,
        r.vertices
    );
    print!("| finger | published | reference (Clarabel) | ours | ours - published |");
    if lp {
        print!(" ours, optimal faces |");
    }
    println!();
    println!("|---|---|---|---|---|{}", if lp { "---|" } else { "" });
    let mut worst: f64 = 0.0;
    for f in 0..4 {
        let o = normal(ours, k, f);
        let d = [o[0] - published[f][0], o[1] - published[f][1]];
        // LP: absolute; SDP: relative on fingers 1 and 3 (2 and 4 are the published residue).
        if lp {
            worst = worst.max(d[0].abs().max(d[1].abs()));
        } else if f % 2 == 0 {
            worst = worst.max(
                (d[0] / published[f][0])
                    .abs()
                    .max((d[1] / published[f][1]).abs()),
            );
        }
        print!(
            "| {} | {} | {} | {} | {:+.4} / {:+.4} |",
            f + 1,
            pair(published[f]),
            pair(reference[f]),
            pair(o),
            d[0],
            d[1]
        );
        if let Some(fb) = &face {
            print!(" {} |", pair(normal(fb, k, f)));
        }
        println!();
    }
    let p = ours.objective;
    match objective {
        None => println!(
            "\np* over the vertices: [{:.7}, {:.7}] (exact: 2.5 sqrt(2) = 3.5355339 at every vertex).\n",
            p.lower.value, p.upper.value
        ),
        Some(want) => println!(
            "\np* over the vertices: ours [{:.4}, {:.4}], reference [{:.4}, {:.4}].\n",
            p.lower.value, p.upper.value, want[0], want[1]
        ),
    }
    worst
}

fn main() {
    let mut lp_worst: f64 = 0.0;
    for t in &LP_TABLES {
        lp_worst = lp_worst.max(table("LP", t, None));
    }
    let mut sdp_worst: f64 = 0.0;
    for (t, obj) in SDP_TABLES.iter().zip(SDP_OBJECTIVE) {
        sdp_worst = sdp_worst.max(table("SDP", t, Some(obj)));
    }
    println!(
        "Largest difference to the published bounds: LP {lp_worst:.4} (absolute); SDP {:.2} % \
         (fingers 1 and 3, relative) and {:.4} (fingers 2 and 4, absolute: the published \
         residue).",
        100.0 * sdp_worst,
        SDP_TABLES
            .iter()
            .flat_map(|(_, p, _)| [p[1][1], p[3][1]])
            .fold(0.0, f64::max)
    );
}
