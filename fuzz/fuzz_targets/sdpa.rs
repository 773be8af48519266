//! SDPA sparse text → `parse_sdpa` → `to_conic`: the reader's output must be a structurally
//! valid `ConicProblem` (only sums of repeated entries may overflow to a non-finite number).
//! Small problems are also solved (iteration limit 60): the solver must not panic, and an
//! `Optimal` status must come with finite numbers. Set `GRASP_FUZZ_NO_SOLVE=1` to fuzz the
//! reader alone.
#![no_main]

use std::sync::OnceLock;

use ipm::{ProblemError, Status};
use libfuzzer_sys::fuzz_target;

fn solve_too() -> bool {
    static SOLVE: OnceLock<bool> = OnceLock::new();
    *SOLVE.get_or_init(|| std::env::var_os("GRASP_FUZZ_NO_SOLVE").is_none())
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(sdpa) = ipm::io::sdpa::parse_sdpa(text) else {
        return;
    };
    // The reader accepts up to 2^26 matrix entries (`MAX_MATRIX_ENTRIES`, tested in
    // crates/ipm/tests/fuzz_regressions.rs); a 20-byte header can declare that many, and
    // filling and checking them takes seconds under the sanitizer. Convert only what is small.
    let entries: u64 = sdpa
        .block_sizes
        .iter()
        .map(|&s| s.unsigned_abs() * if s > 0 { s.unsigned_abs() } else { 1 })
        .sum();
    if entries > 1 << 20 {
        return;
    }
    let problem = sdpa.to_conic();
    match problem.validate() {
        Ok(()) => {}
        Err(ProblemError::NonFinite { .. }) => return,
        Err(e) => panic!("the reader built an invalid problem: {e}"),
    }
    let size: usize = problem.blocks.iter().map(|b| b.len()).sum();
    if !solve_too() || problem.n > 12 || size > 200 {
        return;
    }
    let settings = ipm::Settings {
        max_iter: 60,
        ..ipm::Settings::default()
    };
    let sol = ipm::solve(&problem, &settings).expect("a valid problem is accepted");
    if sol.status == Status::Optimal {
        assert!(sol.x.iter().all(|v| v.is_finite()), "{:?}", sol.x);
        assert!(sol.info.primal_objective.is_finite());
    }
});
