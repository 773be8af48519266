//! The interior-point loop allocates nothing: every buffer is allocated when the `Solver` is
//! set up. A counting global allocator compares two solves of the same problem by one
//! solver, stopped by the iteration limit after 3 and after 4 iterations: both take the same
//! path in and out of the loop, so any allocation inside the loop would make the counts
//! differ; and a solve of a set-up solver allocates only its answer.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use ipm::{ConicProblem, Settings, Status};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations of a second `solver.solve()` and its status.
fn allocations_for(p: &ConicProblem, max_iter: usize, kkt: ipm::KktMethod) -> (usize, Status) {
    let tiny = 1e-300; // unreachable: every run ends by the iteration limit
    let st = Settings {
        max_iter,
        tol_feas: tiny,
        tol_gap_abs: tiny,
        tol_gap_rel: tiny,
        tol_reduced: tiny,
        kkt,
        ..Settings::default()
    };
    let mut solver = ipm::Solver::new(p, &st).unwrap();
    // a first solve sets up what a second attempt needs (the dense Newton system after the
    // structured one)
    solver.solve();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let s = solver.solve();
    (ALLOCATIONS.load(Ordering::Relaxed) - before, s.status)
}

/// Four 2×2 LMIs, a second-order cone problem, an LP with equalities, a block-angular
/// problem for the structured Newton system (forced), a dense LP and a problem of the
/// full-space grasp shape: every code path of the loop on small blocks.
fn problems() -> Vec<(&'static str, ConicProblem)> {
    let mut lmi = ConicProblem::new(vec![1.0, 1.0]);
    for k in 0..4 {
        let f = 1.0 + k as f64;
        // [[x0 + f, x1], [x1, x0 + 2]] ⪰ 0 written as B − Σ x_j A_j
        lmi.push_lmi(
            2,
            &[f, 0.0, 0.0, 2.0],
            &[vec![-1.0, 0.0, 0.0, -1.0], vec![0.0, -1.0, -1.0, 0.0]],
        );
    }
    let mut soc = ConicProblem::new(vec![1.0, 0.0, 0.0]);
    soc.push_equalities(&[vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0]], &[3.0, 4.0]);
    soc.push_soc(
        &[
            vec![-1.0, 0.0, 0.0],
            vec![0.0, -1.0, 0.0],
            vec![0.0, 0.0, -1.0],
        ],
        &[0.0; 3],
    );
    let mut lp = ConicProblem::new(vec![1.0, 2.0, 3.0]);
    lp.push_equalities(&[vec![1.0, 1.0, 1.0]], &[1.0]);
    lp.push_inequalities(
        &[
            vec![-1.0, 0.0, 0.0],
            vec![0.0, -1.0, 0.0],
            vec![0.0, 0.0, -1.0],
        ],
        &[0.0; 3],
    );
    // block-angular: four SOCs (t_i, u_i) on their own variables, linked by Σ u_i = 1
    let mut sep = ConicProblem::new(vec![1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
    sep.push_equalities(&[vec![0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0]], &[1.0]);
    for i in 0..4 {
        let mut rows = vec![vec![0.0; 8]; 2];
        rows[0][2 * i] = -1.0;
        rows[1][2 * i + 1] = -1.0;
        sep.push_soc(&rows, &[0.0; 2]);
    }
    // a dense pure-inequality LP: `A` stored as a dense matrix (`data.rs`), the LP step fraction
    let mut dense = ConicProblem::new(vec![1.0, 1.0]);
    dense.push_inequalities(
        &[vec![-1.0, -0.5], vec![-0.5, -1.0], vec![1.0, 1.0]],
        &[-1.0, -1.0, 10.0],
    );
    // the full-space grasp problem's shape, large enough for `KktMethod::Auto` to take the
    // structured Newton system (saddle order 38 > 32): twelve SOCs on three variables each,
    // linked by two dense equality rows
    let n = 36;
    let mut grouped =
        ConicProblem::new((0..n).map(|i| if i % 3 == 0 { 3.0 } else { 1.0 }).collect());
    grouped.push_equalities(
        &[
            (0..n).map(|i| 1.0 + 0.1 * i as f64).collect(),
            (0..n).map(|i| (i % 5) as f64 - 2.0).collect(),
        ],
        &[5.0, 1.0],
    );
    for g in 0..12 {
        let mut rows = vec![vec![0.0; n]; 3];
        for (i, row) in rows.iter_mut().enumerate() {
            row[3 * g + i] = -1.0;
        }
        grouped.push_soc(&rows, &[0.0; 3]);
    }
    vec![
        ("lmi", lmi),
        ("grouped", grouped),
        ("soc", soc),
        ("lp", lp),
        ("separable", sep),
        ("dense lp", dense),
    ]
}

#[test]
fn no_allocation_inside_the_iterations() {
    for (name, p) in problems() {
        let kkt = if name == "separable" {
            ipm::KktMethod::Structured
        } else {
            ipm::KktMethod::Auto
        };
        let (a3, s3) = allocations_for(&p, 3, kkt);
        // 4, not more: the LPs reach their optima exactly at 5 and 6, their steps being
        // nearly full at the end (solver.rs, `step_fraction`)
        let (a4, s4) = allocations_for(&p, 4, kkt);
        // both runs end by the iteration limit (tolerances unreachable), through the same exit
        assert_eq!(s3, Status::MaxIterations, "{name}");
        assert_eq!(s3, s4, "{name}: same exit path");
        assert_eq!(
            a3, a4,
            "{name}: {a3} allocations after 3 iterations, {a4} after 4"
        );
        // per run of the loop the starting point, the best point's copy and the `Solution`
        // (two runs when the structured system gives no answer): a few dozen at most
        assert!(a3 > 0 && a3 <= 100, "{name}: {a3} allocations");
    }
}
