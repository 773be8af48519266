//! Free MPS text → `parse_mps` → `to_conic`: the reader's output must be a structurally
//! valid `ConicProblem` (no non-finite number can reach it: row bounds that overflow are
//! infinite and dropped).
//! Small problems are also solved (iteration limit 60): the solver must not panic, and an
//! `Optimal` status must come with finite numbers. Set `GRASP_FUZZ_NO_SOLVE=1` to fuzz the
//! reader alone.
#![no_main]

use std::sync::OnceLock;

use ipm::Status;
use libfuzzer_sys::fuzz_target;

fn solve_too() -> bool {
    static SOLVE: OnceLock<bool> = OnceLock::new();
    *SOLVE.get_or_init(|| std::env::var_os("GRASP_FUZZ_NO_SOLVE").is_none())
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mps) = ipm::io::mps::parse_mps(text) else {
        return;
    };
    let problem = mps.to_conic();
    if let Err(e) = problem.validate() {
        panic!("the reader built an invalid problem: {e}");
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
