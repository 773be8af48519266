//! Criterion benchmarks of the whole solve, ours and Clarabel's side by side in each group
//! (`cargo bench --bench solve`). The ratio table is `cargo bench --bench compare`.
mod common;

use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let tol = 1e-9;
    let st = ipm::Settings {
        tol_feas: tol,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        ..ipm::Settings::default()
    };
    for (name, grasp) in common::cases()
        .into_iter()
        .filter(|(n, _)| n.starts_with("thesis") || n.ends_with("m=64"))
    {
        let mut g = c.benchmark_group(name);
        let mut solver = grasp_model::GraspSolver::new(&st);
        g.bench_function("ours", |b| b.iter(|| common::ours(&mut solver, &grasp)));
        g.bench_function("clarabel", |b| b.iter(|| common::clarabel(&grasp, tol)));
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
