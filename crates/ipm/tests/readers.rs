//! Tests of the SDPA and MPS readers: every shipped instance parses with the sizes listed in
//! its `optima.tsv`, each format trap and each error on small inline inputs, and no input
//! makes a reader panic.
use std::path::PathBuf;

use ipm::io::mps::{RowKind, parse_mps, read_mps};
use ipm::io::sdpa::{SdpaEntry, parse_sdpa, read_sdpa};
use ipm::{ConeKind, Entry};
use proptest::prelude::*;

fn data_dir(sub: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(sub)
}

/// Rows of a tab-separated `optima.tsv` as (header → value) maps.
fn read_tsv(sub: &str) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(data_dir(sub).join("optima.tsv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split('\t')
        .map(String::from)
        .collect();
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split('\t').map(String::from))
                .collect()
        })
        .collect()
}

/// Expands the `blocks` column of sdplib/optima.tsv (`4x2 6` = sizes 4, 4, 6).
fn expand_blocks(spec: &str) -> Vec<i64> {
    let mut out = Vec::new();
    for t in spec.split_whitespace() {
        match t.split_once('x') {
            Some((size, count)) => {
                let size: i64 = size.parse().unwrap();
                for _ in 0..count.parse::<usize>().unwrap() {
                    out.push(size);
                }
            }
            None => out.push(t.parse().unwrap()),
        }
    }
    out
}

fn err_sdpa(text: &str) -> ipm::io::sdpa::ReadError {
    match parse_sdpa(text) {
        Ok(p) => panic!("expected an error, parsed {p:?}"),
        Err(e) => e,
    }
}

fn err_mps(text: &str) -> ipm::io::mps::ReadError {
    match parse_mps(text) {
        Ok(p) => panic!("expected an error, parsed {p:?}"),
        Err(e) => e,
    }
}

#[track_caller]
fn assert_err(e: &ipm::io::sdpa::ReadError, line: usize, fragment: &str) {
    assert_eq!(e.line, line, "wrong line in {e}");
    assert!(
        e.message.contains(fragment),
        "'{e}' does not mention '{fragment}'"
    );
    assert!(
        e.to_string().starts_with(&format!("line {line}: ")),
        "display: {e}"
    );
}

// ---------------------------------------------------------------------------------------
// SDPA: shipped instances
// ---------------------------------------------------------------------------------------

#[test]
fn sdplib_instances_parse_with_published_sizes() {
    let rows = read_tsv("sdplib");
    assert_eq!(rows.len(), 16);
    for r in &rows {
        let name = &r["name"];
        let p = read_sdpa(&data_dir("sdplib").join(format!("{name}.dat-s")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let m: usize = r["m"].parse().unwrap();
        let n: i64 = r["n"].parse().unwrap();
        let blocks = expand_blocks(&r["blocks(size x count; negative = diagonal block)"]);
        assert_eq!(p.m, m, "{name}: m");
        assert_eq!(p.c.len(), m, "{name}: c");
        assert_eq!(p.block_sizes, blocks, "{name}: blocks");
        assert_eq!(
            p.block_sizes.iter().map(|s| s.abs()).sum::<i64>(),
            n,
            "{name}: n"
        );
        assert!(!p.entries.is_empty(), "{name}: entries");
        assert!(
            p.entries.iter().all(|e| e.i <= e.j),
            "{name}: upper triangle"
        );
        let cp = p.to_conic();
        cp.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(cp.n, m);
        assert_eq!(cp.blocks.len(), blocks.len());
    }
}

#[test]
fn sdplib_qap5_header_comment_and_mcp100_braces() {
    let qap5 = read_sdpa(&data_dir("sdplib").join("qap5.dat-s")).unwrap();
    assert_eq!((qap5.m, qap5.block_sizes.as_slice()), (136, &[26][..]));
    assert_eq!(qap5.c[0], 25.0);
    let mcp = read_sdpa(&data_dir("sdplib").join("mcp100.dat-s")).unwrap();
    assert!(mcp.c.iter().all(|&v| v == 1.0));
    assert_eq!(
        mcp.entries[0],
        SdpaEntry {
            mat: 0,
            block: 0,
            i: 0,
            j: 0,
            val: 1.75
        }
    );
}

// ---------------------------------------------------------------------------------------
// SDPA: format traps
// ---------------------------------------------------------------------------------------

#[test]
fn sdpa_header_comments_trailing_text_and_punctuation() {
    let text = "\"a comment line\n* another comment\n\n2 =mdim\n2 = nBLOCK\n{2, -3} = bLOCKsTRUCT\n\
                {+1.0, -.5}\n0 1 1 1 1.0E+00\n(1, 2, 3, 3, 2.5)\n2 1 1 2 -1\n";
    let p = parse_sdpa(text).unwrap();
    assert_eq!(p.m, 2);
    assert_eq!(p.block_sizes, vec![2, -3]);
    assert_eq!(p.c, vec![1.0, -0.5]);
    assert_eq!(
        p.entries,
        vec![
            SdpaEntry {
                mat: 0,
                block: 0,
                i: 0,
                j: 0,
                val: 1.0
            },
            SdpaEntry {
                mat: 1,
                block: 1,
                i: 2,
                j: 2,
                val: 2.5
            },
            SdpaEntry {
                mat: 2,
                block: 0,
                i: 0,
                j: 1,
                val: -1.0
            },
        ]
    );
}

#[test]
fn sdpa_glued_trailing_text_and_objective_over_lines() {
    let p = parse_sdpa("2=mdim\n1=nblocks\n3\n1.0\n2.0 trailing\n1 1 1 1 1\n").unwrap();
    assert_eq!(
        (p.m, p.block_sizes.clone(), p.c.clone()),
        (2, vec![3], vec![1.0, 2.0])
    );
}

#[test]
fn sdpa_crlf_and_fortran_exponent() {
    let p = parse_sdpa("1\r\n1\r\n2\r\n1.0D+00\r\n1 1 1 2 2.5d-1\r\n").unwrap();
    assert_eq!(p.c, vec![1.0]);
    assert_eq!(p.entries[0].val, 0.25);
}

#[test]
fn sdpa_lower_triangle_entries_are_normalised() {
    let p = parse_sdpa("1\n1\n3\n1\n1 1 3 1 4.0\n0 1 2 1 1.0\n").unwrap();
    assert_eq!(
        p.entries[0],
        SdpaEntry {
            mat: 1,
            block: 0,
            i: 0,
            j: 2,
            val: 4.0
        }
    );
    assert_eq!(
        p.entries[1],
        SdpaEntry {
            mat: 0,
            block: 0,
            i: 0,
            j: 1,
            val: 1.0
        }
    );
}

#[test]
fn sdpa_to_conic_signs_and_diagonal_blocks() {
    // min x1 s.t. x1 I − F0 ⪰ 0 with F0 = [[0, 1], [1, 0]], and the diagonal block x1 − 2 ≥ 0.
    let text = "1\n2\n2 -1\n1\n0 1 1 2 1\n1 1 1 1 1\n1 1 2 2 1\n1 2 1 1 1\n0 2 1 1 2\n";
    let cp = parse_sdpa(text).unwrap().to_conic();
    assert_eq!(cp.n, 1);
    assert_eq!(cp.q, vec![1.0]);
    let psd = &cp.blocks[0];
    assert_eq!((psd.kind, psd.dim), (ConeKind::Psd, 2));
    assert_eq!(psd.b, vec![0.0, -1.0, -1.0, 0.0], "b = -F0, both triangles");
    assert_eq!(
        psd.a,
        vec![
            Entry {
                row: 0,
                col: 0,
                var: 0,
                val: -1.0
            },
            Entry {
                row: 1,
                col: 1,
                var: 0,
                val: -1.0
            }
        ]
    );
    let diag = &cp.blocks[1];
    assert_eq!((diag.kind, diag.dim), (ConeKind::NonNeg, 1));
    assert_eq!(diag.b, vec![-2.0]);
    assert_eq!(
        diag.a,
        vec![Entry {
            row: 0,
            col: 0,
            var: 0,
            val: -1.0
        }]
    );
    cp.validate().unwrap();
}

#[test]
fn sdpa_repeated_positions_sum_in_conversion() {
    let cp = parse_sdpa("1\n1\n2\n1\n0 1 1 2 1\n0 1 2 1 2\n1 1 1 1 0\n")
        .unwrap()
        .to_conic();
    assert_eq!(cp.blocks[0].b, vec![0.0, -3.0, -3.0, 0.0]);
    assert!(cp.blocks[0].a.is_empty(), "zero values are dropped");
}

// ---------------------------------------------------------------------------------------
// SDPA: errors
// ---------------------------------------------------------------------------------------

#[test]
fn sdpa_error_empty_and_missing_counts() {
    assert_err(&err_sdpa(""), 1, "missing number of constraint matrices");
    assert_err(
        &err_sdpa("\"only a comment\n* and another\n"),
        2,
        "missing number",
    );
    assert_err(&err_sdpa("x\n1\n2\n"), 1, "not an integer");
    assert_err(&err_sdpa("2.5\n1\n2\n"), 1, "not an integer");
    assert_err(&err_sdpa("0\n1\n2\n"), 1, "at least 1");
    assert_err(&err_sdpa("-3\n1\n2\n"), 1, "at least 1");
    assert_err(&err_sdpa("1\n"), 1, "number of blocks");
    assert_err(&err_sdpa("1\nfoo\n2\n"), 2, "invalid number of blocks");
    assert_err(&err_sdpa("1\n0\n2\n"), 2, "at least 1");
}

#[test]
fn sdpa_error_block_sizes() {
    assert_err(&err_sdpa("1\n2\n2 0\n1\n"), 3, "block size 0");
    assert_err(&err_sdpa("1\n2\n2 x\n1\n"), 3, "invalid block size 'x'");
    assert_err(&err_sdpa("1\n1\n99999999999\n1\n"), 3, "too large");
}

#[test]
fn sdpa_error_truncated() {
    assert_err(
        &err_sdpa("1\n3\n2 2\n"),
        3,
        "expected 3 block sizes, found 2",
    );
    assert_err(
        &err_sdpa("3\n1\n2\n1 2\n"),
        4,
        "expected 3 numbers, found 2",
    );
    assert_err(
        &err_sdpa("1\n1\n2\n1\n1 1 1 1 1\n1 1 2\n"),
        6,
        "truncated entry",
    );
}

#[test]
fn sdpa_error_indices_out_of_range() {
    let head = "2\n2\n2 -2\n1 1\n";
    assert_err(
        &err_sdpa(&format!("{head}3 1 1 1 1\n")),
        5,
        "matrix index 3 out of range 0..=2",
    );
    assert_err(
        &err_sdpa(&format!("{head}-1 1 1 1 1\n")),
        5,
        "matrix index -1",
    );
    assert_err(
        &err_sdpa(&format!("{head}1 1 1 1 1\n1 3 1 1 1\n")),
        6,
        "block index 3 out of range",
    );
    assert_err(&err_sdpa(&format!("{head}1 0 1 1 1\n")), 5, "block index 0");
    assert_err(
        &err_sdpa(&format!("{head}1 1 3 1 1\n")),
        5,
        "row index 3 out of range 1..=2",
    );
    assert_err(
        &err_sdpa(&format!("{head}1 1 1 0 1\n")),
        5,
        "column index 0",
    );
    assert_err(
        &err_sdpa(&format!("{head}1 2 1 2 1\n")),
        5,
        "off-diagonal entry (1, 2) in diagonal block 2",
    );
    assert_err(
        &err_sdpa(&format!("{head}1.5 1 1 1 1\n")),
        5,
        "bad matrix index '1.5'",
    );
    assert_err(
        &err_sdpa(&format!("{head}1 1 1 1 1 1\n")),
        5,
        "expected 5 fields",
    );
}

#[test]
fn sdpa_error_bad_and_non_finite_numbers() {
    assert_err(&err_sdpa("1\n1\n2\nnan\n"), 4, "non-finite");
    assert_err(&err_sdpa("1\n1\n2\n1\n1 1 1 1 inf\n"), 5, "non-finite");
    assert_err(&err_sdpa("1\n1\n2\n1\n1 1 1 1 1e999\n"), 5, "non-finite");
    assert_err(
        &err_sdpa("1\n1\n2\n1\n1 1 1 1 1.0.0\n"),
        5,
        "bad number '1.0.0'",
    );
    assert_err(&err_sdpa("2\n1\n2\n1 abc\n"), 4, "bad number 'abc'");
}

// ---------------------------------------------------------------------------------------
// MPS: shipped instances
// ---------------------------------------------------------------------------------------

#[test]
fn netlib_instances_parse_with_published_sizes() {
    let rows = read_tsv("netlib");
    assert_eq!(rows.len(), 7);
    for r in &rows {
        let name = &r["name"];
        let path = data_dir("netlib").join(format!("{name}.mps"));
        let raw = std::fs::read_to_string(&path).unwrap();
        assert!(raw.contains("\r\n"), "{name}: the shipped files are CRLF");
        let p = read_mps(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let rows_incl_obj: usize = r["rows_incl_obj"].parse().unwrap();
        let cols: usize = r["cols"].parse().unwrap();
        assert_eq!(p.rows.len() + 1, rows_incl_obj, "{name}: rows");
        assert_eq!(p.columns.len(), cols, "{name}: cols");
        assert_eq!(p.name, r["netlib_name"], "{name}: NAME");
        let offset: f64 = r["obj_offset_in_file"].parse().unwrap();
        assert_eq!(p.objective_offset(), offset, "{name}: offset");
        let cp = p.to_conic();
        cp.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(cp.n, cols);
        assert!(cp.blocks.iter().all(|b| b.kind != ConeKind::Psd));
    }
}

#[test]
fn netlib_objective_row_not_first_and_kb2_bounds() {
    let afiro = read_mps(&data_dir("netlib").join("afiro.mps")).unwrap();
    assert_eq!(afiro.objective_name, "COST");
    assert!(afiro.rows.iter().all(|r| r.name != "COST"));
    assert_eq!(afiro.rows[0].name, "R09");
    let kb2 = read_mps(&data_dir("netlib").join("kb2.mps")).unwrap();
    assert!(kb2.rows.iter().all(|r| r.rhs == 0.0), "empty RHS section");
    let bhc = kb2.columns.iter().find(|c| c.name == "BHC.3EBW").unwrap();
    assert_eq!((bhc.lower, bhc.upper), (0.0, 10.0));
}

// ---------------------------------------------------------------------------------------
// MPS: format traps
// ---------------------------------------------------------------------------------------

const SMALL: &str = "\
NAME          SMALL
ROWS
 L  LIM1
 N  COST
 G  LIM2
 N  FREE
 E  MYEQN
COLUMNS
    X1        COST         1.0   LIM1         1.0
    X1        LIM2         1.0   FREE         9.0
    X2        COST         2.0   LIM1         1.0
    X2        MYEQN       -1.0
    MARKER                 'MARKER'                 'INTORG'
    X3        COST        -1.0   MYEQN        1.0
    MARKER                 'MARKER'                 'INTEND'
    X4        LIM2         1.0
RHS
    RHS       COST        -3.5
    RHS       LIM1         4.0   LIM2         1.0
    RHS       MYEQN        7.0
ENDATA
";

#[test]
fn mps_objective_first_n_row_markers_and_offset() {
    let p = parse_mps(SMALL).unwrap();
    assert_eq!(p.name, "SMALL");
    assert_eq!(p.objective_name, "COST");
    let names: Vec<&str> = p.rows.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        ["LIM1", "LIM2", "MYEQN"],
        "N rows are not constraints"
    );
    assert_eq!(p.rows[1].kind, RowKind::G);
    assert_eq!(p.columns.len(), 4);
    assert_eq!(
        p.columns[0].entries,
        vec![(0, 1.0), (1, 1.0)],
        "free row FREE dropped"
    );
    assert_eq!(
        p.columns.iter().map(|c| c.integer).collect::<Vec<_>>(),
        [false, false, true, false]
    );
    assert_eq!(
        p.columns.iter().map(|c| c.cost).collect::<Vec<_>>(),
        [1.0, 2.0, -1.0, 0.0]
    );
    assert_eq!(
        p.objective_offset(),
        3.5,
        "RHS on the objective row is minus the constant"
    );
    assert_eq!(
        p.rows.iter().map(|r| r.rhs).collect::<Vec<_>>(),
        [4.0, 1.0, 7.0]
    );
}

#[test]
fn mps_crlf_and_two_pairs() {
    let p = parse_mps(&SMALL.replace('\n', "\r\n")).unwrap();
    assert_eq!(p, parse_mps(SMALL).unwrap());
}

#[test]
fn mps_to_conic_layout() {
    let cp = parse_mps(SMALL).unwrap().to_conic();
    assert_eq!(cp.n, 4);
    assert_eq!(cp.q, vec![1.0, 2.0, -1.0, 0.0]);
    assert_eq!(cp.blocks.len(), 2);
    let z = &cp.blocks[0];
    assert_eq!((z.kind, z.dim, z.b.clone()), (ConeKind::Zero, 1, vec![7.0]));
    assert_eq!(
        z.a,
        vec![
            Entry {
                row: 0,
                col: 0,
                var: 1,
                val: -1.0
            },
            Entry {
                row: 0,
                col: 0,
                var: 2,
                val: 1.0
            }
        ]
    );
    let nn = &cp.blocks[1];
    // LIM1 ≤ 4; LIM2 ≥ 1 as −a'x ≤ −1; then −x_j ≤ 0 for the four default lower bounds.
    assert_eq!((nn.kind, nn.dim), (ConeKind::NonNeg, 6));
    assert_eq!(nn.b, vec![4.0, -1.0, 0.0, 0.0, 0.0, 0.0]);
    let mut a = nn.a.clone();
    a.sort_by_key(|e| (e.row, e.var));
    assert_eq!(
        a,
        vec![
            Entry {
                row: 0,
                col: 0,
                var: 0,
                val: 1.0
            },
            Entry {
                row: 0,
                col: 0,
                var: 1,
                val: 1.0
            },
            Entry {
                row: 1,
                col: 0,
                var: 0,
                val: -1.0
            },
            Entry {
                row: 1,
                col: 0,
                var: 3,
                val: -1.0
            },
            Entry {
                row: 2,
                col: 0,
                var: 0,
                val: -1.0
            },
            Entry {
                row: 3,
                col: 0,
                var: 1,
                val: -1.0
            },
            Entry {
                row: 4,
                col: 0,
                var: 2,
                val: -1.0
            },
            Entry {
                row: 5,
                col: 0,
                var: 3,
                val: -1.0
            },
        ]
    );
    cp.validate().unwrap();
}

fn lp(rows: &str, columns: &str, tail: &str) -> String {
    format!("NAME T\nROWS\n N  OBJ\n{rows}COLUMNS\n{columns}{tail}ENDATA\n")
}

#[test]
fn mps_ranges_standard_semantics() {
    let text = lp(
        " E  EP\n E  EM\n L  L1\n G  G1\n E  E0\n",
        "    X  OBJ 1  EP 1\n    X  EM 1  L1 1\n    X  G1 1  E0 1\n",
        "RHS\n    R  EP 1  EM 1\n    R  L1 1  G1 1\n    R  E0 1\n\
         RANGES\n    RNG  EP 2  EM -2\n    RNG  L1 2  G1 -2\n    RNG  E0 0\n",
    );
    let p = parse_mps(&text).unwrap();
    let b: Vec<(f64, f64)> = p.rows.iter().map(|r| r.bounds()).collect();
    assert_eq!(
        b,
        vec![(1.0, 3.0), (-1.0, 1.0), (-1.0, 1.0), (1.0, 3.0), (1.0, 1.0)]
    );
    // E0 (range 0) is an equality; the four others give two inequalities each, plus x ≥ 0.
    let cp = p.to_conic();
    assert_eq!((cp.blocks[0].kind, cp.blocks[0].dim), (ConeKind::Zero, 1));
    assert_eq!((cp.blocks[1].kind, cp.blocks[1].dim), (ConeKind::NonNeg, 9));
    assert_eq!(
        cp.blocks[1].b,
        vec![3.0, -1.0, 1.0, 1.0, 1.0, 1.0, 3.0, -1.0, 0.0]
    );
}

#[test]
fn mps_bound_types() {
    let cols: String = ["A", "B", "C", "D", "E", "F", "G", "H", "I", "J", "K", "L"]
        .iter()
        .map(|c| format!("    {c}  OBJ 1\n"))
        .collect();
    let bounds = [
        "BOUNDS",
        " UP BND A 4",
        " LO BND B -2",
        " FX BND C 3.5",
        " FR BND D",
        " MI BND E",
        " UP BND F 5",
        " PL BND F",
        " BV BND G",
        " LI BND H -3",
        " UI BND I 7",
        " UP BND J -2",
        " LO BND K -5",
        " UP BND K -1",
        " UP BND L 1e30",
        "",
    ]
    .join("\n");
    let p = parse_mps(&lp("", &cols, &bounds)).unwrap();
    let get = |n: &str| p.columns.iter().find(|c| c.name == n).unwrap();
    let inf = f64::INFINITY;
    assert_eq!((get("A").lower, get("A").upper), (0.0, 4.0));
    assert_eq!((get("B").lower, get("B").upper), (-2.0, inf));
    assert_eq!((get("C").lower, get("C").upper), (3.5, 3.5));
    assert_eq!((get("D").lower, get("D").upper), (-inf, inf));
    assert_eq!(
        (get("E").lower, get("E").upper),
        (-inf, inf),
        "MI leaves the upper bound"
    );
    assert_eq!((get("F").lower, get("F").upper), (0.0, inf));
    assert_eq!(
        (get("G").lower, get("G").upper, get("G").integer),
        (0.0, 1.0, true)
    );
    assert_eq!(
        (get("H").lower, get("H").upper, get("H").integer),
        (-3.0, inf, true)
    );
    assert_eq!(
        (get("I").lower, get("I").upper, get("I").integer),
        (0.0, 7.0, true)
    );
    assert_eq!(
        (get("J").lower, get("J").upper),
        (-inf, -2.0),
        "negative UP on lower 0"
    );
    assert_eq!(
        (get("K").lower, get("K").upper),
        (-5.0, -1.0),
        "explicit lower kept"
    );
    assert_eq!(
        (get("L").lower, get("L").upper),
        (0.0, inf),
        "1e30 is infinite"
    );
    assert!(!get("A").integer);

    // Conversion: C fixed → one equality; bounds as −x ≤ −l and x ≤ u.
    let cp = p.to_conic();
    let z = &cp.blocks[0];
    assert_eq!((z.kind, z.b.clone()), (ConeKind::Zero, vec![3.5]));
    assert_eq!(
        z.a,
        vec![Entry {
            row: 0,
            col: 0,
            var: 2,
            val: 1.0
        }]
    );
    let nn = &cp.blocks[1];
    assert_eq!(nn.kind, ConeKind::NonNeg);
    // A: 2 rows, B: 1, D: 0, E: 0, F: 1, G: 2, H: 1, I: 2, J: 1, K: 2, L: 1.
    assert_eq!(nn.dim, 13);
    assert_eq!(
        nn.b,
        vec![
            0.0, 4.0, 2.0, 0.0, 0.0, 1.0, 3.0, 0.0, 7.0, -2.0, 5.0, -1.0, 0.0
        ]
    );
}

#[test]
fn mps_bounds_and_rhs_without_set_names() {
    let text = lp(
        " L  R1\n",
        "    X  OBJ 1  R1 1\n",
        "RHS\n    R1 5\nBOUNDS\n UP X 3\n MI X\n",
    );
    let p = parse_mps(&text).unwrap();
    assert_eq!(p.rows[0].rhs, 5.0);
    assert_eq!(
        (p.columns[0].lower, p.columns[0].upper),
        (f64::NEG_INFINITY, 3.0)
    );
}

#[test]
fn mps_only_first_rhs_set_is_used() {
    let text = lp(
        " L  R1\n",
        "    X  OBJ 1  R1 1\n",
        "RHS\n    S1 R1 5\n    S2 R1 9\n",
    );
    assert_eq!(parse_mps(&text).unwrap().rows[0].rhs, 5.0);
}

#[test]
fn mps_empty_rhs_comments_and_blank_lines() {
    let text = "* comment\nNAME\nROWS\n N obj\n\n G c1\nCOLUMNS\n* inside\n    x obj 1 c1 2\nRHS\nENDATA\n";
    let p = parse_mps(text).unwrap();
    assert_eq!(p.name, "");
    assert_eq!(p.rows[0].rhs, 0.0);
    assert_eq!(p.columns[0].entries, vec![(0, 2.0)]);
}

#[test]
fn mps_objsense_min_accepted() {
    let text = "NAME T\nOBJSENSE\n    MIN\nROWS\n N obj\nCOLUMNS\n    x obj 1\nENDATA\n";
    assert_eq!(parse_mps(text).unwrap().columns.len(), 1);
    let text = "NAME T\nOBJSENSE MAX\nROWS\n N obj\nCOLUMNS\n    x obj 1\nENDATA\n";
    assert_err(&err_mps(text), 2, "MAX is not supported");
}

// ---------------------------------------------------------------------------------------
// MPS: errors
// ---------------------------------------------------------------------------------------

#[test]
fn mps_error_unknown_row_and_column() {
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1  R2 1\n", ""));
    assert_err(&e, 6, "unknown row 'R2'");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "RHS\n    RHS R9 1\n"));
    assert_err(&e, 8, "unknown row 'R9'");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "BOUNDS\n UP BND Y 1\n"));
    assert_err(&e, 8, "unknown column 'Y'");
}

#[test]
fn mps_error_sections() {
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\nFOO\nENDATA\n"),
        4,
        "unknown section 'FOO'",
    );
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\nCOLUMNS\n    X OBJ 1\nSOS\nENDATA\n"),
        6,
        "unsupported",
    );
    assert_err(
        &err_mps("NAME T\n N OBJ\nENDATA\n"),
        2,
        "outside any section",
    );
    assert_err(
        &err_mps("NAME T\nCOLUMNS\n    X OBJ 1\nENDATA\n"),
        2,
        "before ROWS",
    );
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\nCOLUMNS\nROWS\nENDATA\n"),
        5,
        "appears twice",
    );
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\nBOUNDS\nRHS\nENDATA\n"),
        5,
        "out of order",
    );
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\nCOLUMNS\n    X OBJ 1\n"),
        5,
        "missing ENDATA",
    );
    assert_err(&err_mps(""), 1, "missing ENDATA");
    assert_err(
        &err_mps("NAME T\nROWS\n E R1\nCOLUMNS\n    X R1 1\nENDATA\n"),
        5,
        "no objective",
    );
}

#[test]
fn mps_error_rows() {
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\n L R1\n G R1\nENDATA\n"),
        5,
        "duplicate row 'R1'",
    );
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\n X R1\nENDATA\n"),
        4,
        "unknown row type 'X'",
    );
    assert_err(
        &err_mps("NAME T\nROWS\n N OBJ\n L\nENDATA\n"),
        4,
        "found 1 fields",
    );
}

#[test]
fn mps_error_bad_numbers_and_fields() {
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1  R1 abc\n", ""));
    assert_err(&e, 6, "bad number 'abc'");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ nan\n", ""));
    assert_err(&e, 6, "non-finite");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1 R1\n", ""));
    assert_err(&e, 6, "found 4 fields");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "RHS\n    RHS R1 1x\n"));
    assert_err(&e, 8, "bad number '1x'");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "RHS\n    A B C D E F\n"));
    assert_err(&e, 8, "found 6 fields");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "BOUNDS\n UP X\n"));
    assert_err(&e, 8, "found 2 fields");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "BOUNDS\n UP BND X zz\n"));
    assert_err(&e, 8, "bad number 'zz'");
}

#[test]
fn mps_error_bounds_and_ranges() {
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "BOUNDS\n XX BND X 1\n"));
    assert_err(&e, 8, "unknown bound type 'XX'");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "BOUNDS\n SC BND X 1\n"));
    assert_err(&e, 8, "not supported");
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1\n", "RANGES\n    RNG OBJ 1\n"));
    assert_err(&e, 8, "RANGES entry on objective");
    let e = err_mps(&lp(
        " L  R1\n",
        "    X  OBJ 1\n",
        "RANGES\n    RNG R1 1\n    RNG R1 2\n",
    ));
    assert_err(&e, 9, "duplicate range for row 'R1' (first on line 8)");
}

#[test]
fn mps_error_duplicates_and_markers() {
    let e = err_mps(&lp(" L  R1\n", "    X  OBJ 1  R1 1\n    X  R1 2\n", ""));
    assert_err(&e, 7, "duplicate entry for column 'X' in row 'R1'");
    let e = err_mps(&lp(
        " L  R1\n",
        "    X  R1 1\n",
        "RHS\n    RHS R1 1\n    RHS R1 2\n",
    ));
    assert_err(&e, 9, "duplicate RHS");
    let e = err_mps(&lp(" L  R1\n", "    M 'MARKER' 'INTFOO'\n", ""));
    assert_err(&e, 6, "unknown marker");
}

// ---------------------------------------------------------------------------------------
// No panics on arbitrary input
// ---------------------------------------------------------------------------------------

/// Converts only when the dense PSD right-hand sides stay small.
fn convert_if_small(p: &ipm::io::sdpa::SdpaProblem) {
    let cells: i64 = p
        .block_sizes
        .iter()
        .map(|s| s.saturating_mul(*s))
        .fold(0, i64::saturating_add);
    if cells <= 1 << 16 {
        let _ = p.to_conic();
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn sdpa_never_panics_on_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        if let Ok(p) = parse_sdpa(&String::from_utf8_lossy(&bytes)) {
            convert_if_small(&p);
        }
    }

    #[test]
    fn sdpa_never_panics_on_strings(s in "\\PC*") {
        if let Ok(p) = parse_sdpa(&s) {
            convert_if_small(&p);
        }
    }

    #[test]
    fn sdpa_never_panics_on_near_valid_text(s in "[0-9 \\n\\-+.eE{},()=\"*a]{0,120}") {
        if let Ok(p) = parse_sdpa(&s) {
            convert_if_small(&p);
        }
    }

    #[test]
    fn sdpa_never_panics_on_mutated_instance(cut in 0usize..600, junk in "[0-9 \\n\\-.x]{0,8}") {
        let base = "2 =mdim\n2\n{2, -2}\n1 -.5\n0 1 1 1 1.0\n1 1 1 2 2\n2 2 2 2 +1.0E+00\n";
        let cut = cut % (base.len() + 1);
        let text = format!("{}{}{}", &base[..cut], junk, &base[cut..]);
        if let Ok(p) = parse_sdpa(&text) {
            convert_if_small(&p);
        }
    }

    #[test]
    fn mps_never_panics_on_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        if let Ok(p) = parse_mps(&String::from_utf8_lossy(&bytes)) {
            let _ = p.to_conic();
        }
    }

    #[test]
    fn mps_never_panics_on_strings(s in "\\PC*") {
        if let Ok(p) = parse_mps(&s) {
            let _ = p.to_conic();
        }
    }

    #[test]
    fn mps_never_panics_on_mutated_instance(cut in 0usize..2000, junk in "[A-Z0-9 \\n\\r.'\\-]{0,12}") {
        let cut = cut % (SMALL.len() + 1);
        let text = format!("{}{}{}", &SMALL[..cut], junk, &SMALL[cut..]);
        if let Ok(p) = parse_mps(&text) {
            let _ = p.to_conic();
        }
    }
}
