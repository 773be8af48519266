//! The thesis' eight uncertainty tables (examples/thesis-table-*.toml) against PROBLEM.md §6:
//! the published bounds (thesis Tables 3.1-3.4, 4.1-4.4) and the reference bounds (Clarabel,
//! same method, corrected wrench), as transcribed in PROBLEM.md §6 and the example files.

mod common;

use common::{example_box, normal_bounds, sweep};
use uncertainty::SweepOptions;

/// (table, published [lower, upper] per finger, reference [lower, upper] per finger), PROBLEM.md §6.
type Table = (&'static str, [[f64; 2]; 4], [[f64; 2]; 4]);

#[rustfmt::skip]
const LP_TABLES: [Table; 4] = [
    (
        "3-1",
        [[0.9741, 1.1438], [0.6239, 0.7937], [0.9111, 1.0849], [0.6828, 0.8566]],
        [[0.9731, 1.1428], [0.6249, 0.7947], [0.9087, 1.0829], [0.6849, 0.8590]],
    ),
    (
        "3-2",
        [[0.8250, 1.2535], [0.5143, 0.9428], [0.5605, 1.3518], [0.4159, 1.2073]],
        [[0.8224, 1.2529], [0.5149, 0.9454], [0.5588, 1.3473], [0.4204, 1.2090]],
    ),
    (
        "3-3",
        [[0.7908, 1.4324], [0.3354, 0.9769], [0.2090, 1.7094], [0.0584, 1.5588]],
        [[0.7822, 1.4340], [0.3337, 0.9856], [0.2094, 1.6903], [0.0774, 1.5583]],
    ),
    (
        "3-4",
        [[0.6960, 1.5865], [0.1813, 1.0717], [0.3953, 1.3719], [0.3959, 1.3724]],
        [[0.6935, 1.5856], [0.1822, 1.0742], [0.3788, 1.3706], [0.3972, 1.3890]],
    ),
];

#[rustfmt::skip]
const SDP_TABLES: [Table; 4] = [
    (
        "4-1",
        [[2.4649, 2.9898], [0.0010, 0.0054], [3.4623, 3.9828], [0.0012, 0.0140]],
        [[2.4609, 2.9801], [0.0, 0.0], [3.4609, 3.9801], [0.0, 0.0]],
    ),
    (
        "4-2",
        [[2.1101, 3.6529], [0.0010, 0.0075], [3.1083, 4.6428], [0.0012, 0.0365]],
        [[2.1082, 3.6379], [0.0, 0.0], [3.1082, 4.6379], [0.0, 0.0]],
    ),
    (
        "4-3",
        [[1.5278, 7.5072], [0.0010, 0.0077], [2.5262, 8.5014], [0.0013, 0.1075]],
        [[1.5266, 7.4722], [0.0, 0.0], [2.5266, 8.4722], [0.0, 0.0]],
    ),
    (
        "4-4",
        [[1.6741, 6.3584], [0.0011, 0.0085], [2.6702, 7.3538], [0.0013, 0.0241]],
        [[1.6720, 6.3273], [0.0, 0.0], [2.6720, 7.3273], [0.0, 0.0]],
    ),
];

/// Optimal objective ranges over the vertices of Tables 4.1-4.4 (reference, PROBLEM.md §6).
const SDP_OBJECTIVE: [[f64; 2]; 4] = [
    [5.9217, 6.9602],
    [5.2164, 8.2758],
    [4.0532, 15.9443],
    [4.3440, 13.6546],
];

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
        // early-stop residue (PROBLEM.md §6).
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
    let exact = 2.5 * 2f64.sqrt(); // PROBLEM.md §3: p* = 2.5 sqrt(2), whatever the a_j
    for (table, published, _) in LP_TABLES {
        let b = example_box(&format!("thesis-table-{table}.toml"));
        let r = sweep(&b, &SweepOptions::default(), true);
        assert_eq!((r.vertices, r.vertex.optimal), (16, 16), "Table {table}");
        let ours = normal_bounds(&r, 3);
        for f in 0..4 {
            for e in 0..2 {
                // Within 0.03: the LP minimiser is not unique (PROBLEM.md §3, §6).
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
