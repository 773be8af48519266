//! Inputs found by the fuzzers of `fuzz/` (see fuzz/README.md), minimised, each with the
//! failure it provokes in a reader without the guard it tests. The readers must turn every one
//! into a `ReadError` naming the line, or into a valid `ConicProblem`, without panicking or
//! exhausting memory.

use ipm::io::sdpa::{MAX_MATRIX_ENTRIES, parse_sdpa};

/// fuzz target `sdpa`, artifact crash-1943b3f5…: a block of order 200000 in a 400-byte file.
/// Unguarded, `to_conic` allocates its 4e10-entry right-hand side (320 GB) and aborts out of
/// memory; the reader rejects the header on the block-size line.
#[test]
fn sdpa_huge_block_is_rejected_before_allocation() {
    let e = parse_sdpa("1\n1\n200000\n1.0\n1 1 1 1 1.0\n").unwrap_err();
    assert_eq!(e.line, 3, "{e}");
    assert!(e.message.contains("more than the limit"), "{e}");
    // Many blocks that are each allowed but too large together.
    let e = parse_sdpa("1\n3\n5000 5000 5000\n1.0\n").unwrap_err();
    assert!(
        e.message
            .contains("blocks 1..=3 have 75000000 matrix entries"),
        "{e}"
    );
    // The largest single PSD block within the limit still reads, and so does a large diagonal
    // block.
    let order = (MAX_MATRIX_ENTRIES as f64).sqrt() as u64;
    let p = parse_sdpa(&format!("1\n1\n{order}\n1.0\n1 1 1 1 1.0\n")).unwrap();
    assert_eq!(p.block_sizes, vec![order as i64]);
    let p = parse_sdpa("1\n1\n-1000000\n1.0\n1 1 7 7 1.0\n").unwrap();
    let cp = p.to_conic();
    assert_eq!(cp.blocks[0].dim, 1_000_000);
    assert!(cp.validate().is_ok());
}
