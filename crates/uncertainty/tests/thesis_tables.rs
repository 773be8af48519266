//! The thesis' eight uncertainty tables (examples/thesis-table-*.toml) against docs/theory.md §12:
//! the published bounds (thesis Tables 3.1-3.4, 4.1-4.4) and the reference bounds (Clarabel,
//! same method, corrected wrench), as transcribed in docs/theory.md §12 and the example files.

mod common;

use common::tables::{LP_TABLES, SDP_OBJECTIVE, SDP_TABLES};
use common::{example_box, normal_bounds, sweep};
use uncertainty::SweepOptions;

#[test]
fn sdp_tables_4_1_to_4_4() {
    for ((table, published, reference), objective) in SDP_TABLES.iter().zip(SDP_OBJECTIVE) {
        let b = example_box(&format!("thesis-table-{table}.toml"));
        let r = sweep(&b, &SweepOptions::default(), true);
        assert_eq!((r.vertices, r.vertex.optimal), (16, 16), "Table {table}");
        let ours = normal_bounds(&r, 4);
        for f in [0, 2] {
            for e in 0..2 {
                let rel = (ours[f][e] - published[f][e]).abs() / published[f][e];
                assert!(
                    rel < 0.01,
                    "Table {table} finger {}: ours {:?}, published {:?}",
                    f + 1,
                    ours[f],
                    published[f]
                );
                // The reference has 4 decimals.
                assert!(
                    (ours[f][e] - reference[f][e]).abs() < 1e-4,
                    "Table {table} finger {}: ours {:?}, reference {:?}",
                    f + 1,
                    ours[f],
                    reference[f]
                );
            }
        }
        // Fingers 2 and 4 carry nothing at the true optimum; the published 0.001-0.1 are
        // early-stop residue (docs/theory.md §12, docs/errata.md §2).
        for f in [1, 3] {
            assert!(
                ours[f][0].abs() < 1e-6 && ours[f][1].abs() < 1e-6,
                "Table {table} finger {}: {:?}",
                f + 1,
                ours[f]
            );
        }
        let p = r.vertex.bounds.as_ref().unwrap().objective;
        assert!(
            (p.lower.value - objective[0]).abs() < 1e-4
                && (p.upper.value - objective[1]).abs() < 1e-4,
            "Table {table}: objective [{}, {}], reference {objective:?}",
            p.lower.value,
            p.upper.value
        );
    }
}

#[test]
fn lp_tables_3_1_to_3_4() {
    let exact = 2.5 * 2f64.sqrt(); // docs/theory.md §9, §11: p* = 2.5 sqrt(2), whatever the a_j
    for (table, published, _) in LP_TABLES {
        let b = example_box(&format!("thesis-table-{table}.toml"));
        let r = sweep(&b, &SweepOptions::default(), true);
        assert_eq!((r.vertices, r.vertex.optimal), (16, 16), "Table {table}");
        let ours = normal_bounds(&r, 3);
        for f in 0..4 {
            for e in 0..2 {
                // Within 0.03: the LP minimiser is not unique (docs/theory.md §9, §12).
                assert!(
                    (ours[f][e] - published[f][e]).abs() < 0.03,
                    "Table {table} finger {}: ours {:?}, published {:?}",
                    f + 1,
                    ours[f],
                    published[f]
                );
            }
        }
        let p = r.vertex.bounds.as_ref().unwrap().objective;
        for v in [p.lower.value, p.upper.value] {
            assert!((v - exact).abs() < 1e-7, "Table {table}: p* = {v}");
        }
    }
}

/// `--face`: per vertex the range of every force over the optimal face. The published and the
/// reference bounds are both bounds of some optimal point at each vertex, so the face bounds
/// must enclose them (to their 4 printed decimals).
#[test]
fn lp_face_bounds_enclose_published_and_reference() {
    for (table, published, reference) in LP_TABLES {
        let b = example_box(&format!("thesis-table-{table}.toml"));
        let o = SweepOptions {
            face: true,
            ..SweepOptions::default()
        };
        let r = sweep(&b, &o, true);
        assert_eq!(r.vertex.optimal, 16);
        let face = r.vertex.face_bounds.as_ref().expect("face bounds");
        let point = r.vertex.bounds.as_ref().unwrap();
        for f in 0..4 {
            let fb = face.components[3 * f];
            let pb = point.components[3 * f];
            assert!(fb.lower.value <= pb.lower.value + 1e-9);
            assert!(fb.upper.value >= pb.upper.value - 1e-9);
            for other in [published[f], reference[f]] {
                assert!(
                    fb.lower.value <= other[0] + 5e-5 && fb.upper.value >= other[1] - 5e-5,
                    "Table {table} finger {}: face [{}, {}] does not enclose {other:?}",
                    f + 1,
                    fb.lower.value,
                    fb.upper.value
                );
            }
        }
    }
}
