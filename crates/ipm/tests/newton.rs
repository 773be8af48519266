//! The two Newton systems (docs/ipm.md §4) against each other, and the reusable solver:
//! the structured system (one factor per group of variables and the equality rows' Schur
//! complement) and the dense one give the same status and the same optimum to the solver's
//! tolerance on random problems of the full-space grasp shape (SOC blocks of order 3 and 4,
//! orthant blocks, two SOC blocks on one group) and on infeasible and unbounded ones; random
//! dense LPs end optimal or unbounded as built; a [`Solver`] updated to a problem gives the
//! fresh solve's answer to the bit, and warm starts reach the same optimum.

use ipm::{ConeKind, ConicProblem, KktMethod, NewtonSystem, Settings, Solution, Solver, Status};

/// A deterministic pseudo-random sequence in [-1, 1) (64-bit LCG, Knuth's constants).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The shape of one group: a cone block of order `d` on `k` variables of its own.
#[derive(Clone, Copy)]
enum Shape {
    Soc3,
    Soc4,
    Pyramid,
    /// Two SOC blocks of order 3 on the same four variables (the soft-linear model).
    SoftLinear,
}

impl Shape {
    fn dims(self) -> (ConeKind, usize, usize) {
        match self {
            Shape::Soc3 => (ConeKind::Soc, 3, 3),
            Shape::Soc4 => (ConeKind::Soc, 4, 4),
            Shape::Pyramid => (ConeKind::NonNeg, 5, 3),
            Shape::SoftLinear => (ConeKind::Soc, 3, 4),
        }
    }

    /// Cone blocks on the group's variables.
    fn blocks(self) -> usize {
        match self {
            Shape::SoftLinear => 2,
            _ => 1,
        }
    }
}

/// A point strictly inside the cone of order `d`.
fn interior(kind: ConeKind, d: usize, r: &mut Lcg) -> Vec<f64> {
    let mut v: Vec<f64> = (0..d).map(|_| r.next()).collect();
    match kind {
        ConeKind::Soc => {
            v[0] = 0.1 + r.next().abs() + v[1..].iter().map(|x| x * x).sum::<f64>().sqrt()
        }
        _ => v.iter_mut().for_each(|x| *x = 0.1 + x.abs()),
    }
    v
}

/// `m_eq` dense equality rows and one cone block per group, `A_g` random `d × k` on the
/// group's variables, built around a primal point `(x0, s0)` and a dual point `z0` strictly
/// inside: primal and dual feasible, so optimal.
fn random_grouped(seed: u64, shapes: &[Shape], m_eq: usize) -> ConicProblem {
    let mut r = Lcg(seed);
    let n: usize = shapes.iter().map(|s| s.dims().2).sum();
    let x0: Vec<f64> = (0..n).map(|_| r.next()).collect();
    let e: Vec<Vec<f64>> = (0..m_eq)
        .map(|_| (0..n).map(|_| r.next()).collect())
        .collect();
    let z_eq: Vec<f64> = (0..m_eq).map(|_| r.next()).collect();
    let mut q = vec![0.0; n];
    for (row, zi) in e.iter().zip(&z_eq) {
        for (qv, a) in q.iter_mut().zip(row) {
            *qv -= a * zi;
        }
    }
    let mut blocks = Vec::new();
    let mut var = 0;
    for &shape in shapes {
        let (kind, d, k) = shape.dims();
        for _ in 0..shape.blocks() {
            let a: Vec<Vec<f64>> = (0..d).map(|_| (0..k).map(|_| r.next()).collect()).collect();
            let (s0, z0) = (interior(kind, d, &mut r), interior(kind, d, &mut r));
            let mut rows = Vec::new();
            let mut b = Vec::new();
            for (i, ai) in a.iter().enumerate() {
                let mut row = vec![0.0; n];
                row[var..var + k].copy_from_slice(ai);
                let ax: f64 = ai.iter().zip(&x0[var..var + k]).map(|(u, v)| u * v).sum();
                b.push(ax + s0[i]);
                for c in 0..k {
                    q[var + c] -= ai[c] * z0[i];
                }
                rows.push(row);
            }
            blocks.push((kind, rows, b));
        }
        var += k;
    }
    let mut p = ConicProblem::new(q);
    let b_eq: Vec<f64> = e
        .iter()
        .map(|row| row.iter().zip(&x0).map(|(u, v)| u * v).sum())
        .collect();
    p.push_equalities(&e, &b_eq);
    for (kind, rows, b) in blocks {
        match kind {
            ConeKind::Soc => p.push_soc(&rows, &b),
            _ => p.push_inequalities(&rows, &b),
        }
    }
    p
}

fn with(kkt: KktMethod) -> Settings {
    Settings {
        kkt,
        ..Settings::default()
    }
}

/// `a` (structured) against `b` (dense): the systems that ran, the same status, and when
/// optimal the same objective to the tolerance.
fn assert_agree(name: &str, a: &Solution, b: &Solution) {
    assert_eq!(a.info.kkt, Some(NewtonSystem::Structured), "{name}");
    assert_eq!(b.info.kkt, Some(NewtonSystem::Dense), "{name}");
    assert_eq!(a.status, b.status, "{name}: status");
    if a.status == Status::Optimal {
        let (p, q) = (a.info.primal_objective, b.info.primal_objective);
        assert!(
            (p - q).abs() <= 1e-7 * (1.0 + q.abs()),
            "{name}: p* {p} against {q}"
        );
    }
}

/// Problem `seed` of the sample: 2 to 40 groups of one shape or of all four mixed, 6
/// equality rows (a grasp's wrench) or 3.
fn sample_problem(seed: u64) -> ConicProblem {
    let all = [Shape::Soc3, Shape::Soc4, Shape::Pyramid, Shape::SoftLinear];
    let m = 2 + (seed as usize * 7) % 39;
    let shapes: Vec<Shape> = (0..m)
        .map(|i| {
            if seed % 5 == 4 {
                all[i % 4]
            } else {
                all[seed as usize % 4]
            }
        })
        .collect();
    let m_eq = if seed % 7 == 6 { 3 } else { 6 };
    random_grouped(seed, &shapes, m_eq)
}

#[test]
fn structured_and_dense_systems_agree() {
    for seed in 0..30u64 {
        let p = sample_problem(seed);
        let a = ipm::solve(&p, &with(KktMethod::Structured)).unwrap();
        let b = ipm::solve(&p, &with(KktMethod::Dense)).unwrap();
        assert_eq!(a.status, Status::Optimal, "seed {seed}");
        assert_agree(&format!("seed {seed}"), &a, &b);
    }
}

/// `x_g ∈ SOC` for 12 groups of three variables (`s = 0 − (−I) x_g`), with equality rows on
/// the sum of the first components and on the sum of the second ones.
fn cones_with_sums(q: Vec<f64>, first_sum: f64) -> ConicProblem {
    let n = 36;
    let mut p = ConicProblem::new(q);
    let mut rows = vec![vec![0.0; n]; 2];
    for g in 0..12 {
        rows[0][3 * g] = 1.0;
        rows[1][3 * g + 1] = 1.0;
    }
    p.push_equalities(&rows, &[first_sum, 0.5]);
    for g in 0..12 {
        let mut a = vec![vec![0.0; n]; 3];
        for (i, row) in a.iter_mut().enumerate() {
            row[3 * g + i] = -1.0;
        }
        p.push_soc(&a, &[0.0; 3]);
    }
    p
}

/// `Σ x_g0 = −1` with every `x_g0 ≥ ‖x_g1‖ ≥ 0`: primal infeasible.
fn infeasible_cones() -> ConicProblem {
    cones_with_sums(vec![1.0; 36], -1.0)
}

/// `min −x_01` with only `Σ x_g1 = 0.5`: `x_01 = t`, `x_11 = 0.5 − t`, `x_00 = t`,
/// `x_10 = |0.5 − t|` is feasible for every `t`, the objective `−t` unbounded below.
fn unbounded_cones() -> ConicProblem {
    let mut q = vec![0.0; 36];
    q[1] = -1.0;
    let mut p = cones_with_sums(q, 0.0);
    p.blocks[0].a.retain(|e| e.row == 1);
    p.blocks[0].a.iter_mut().for_each(|e| e.row = 0);
    p.blocks[0].dim = 1;
    p.blocks[0].b = vec![0.5];
    p
}

#[test]
fn structured_and_dense_systems_agree_on_infeasible_and_unbounded_problems() {
    let p = infeasible_cones();
    let a = ipm::solve(&p, &with(KktMethod::Auto)).unwrap();
    let b = ipm::solve(&p, &with(KktMethod::Dense)).unwrap();
    assert_eq!(a.status, Status::PrimalInfeasible);
    assert_agree("infeasible", &a, &b);
    let p = unbounded_cones();
    let a = ipm::solve(&p, &with(KktMethod::Auto)).unwrap();
    let b = ipm::solve(&p, &with(KktMethod::Dense)).unwrap();
    assert_eq!(a.status, Status::DualInfeasible);
    assert_agree("unbounded", &a, &b);
}

#[test]
fn auto_picks_the_structured_system_for_the_grasp_shape() {
    let kkt = |p: &ConicProblem| ipm::solve(p, &Settings::default()).unwrap().info.kkt;
    // two contacts: saddle order 12, dense
    assert_eq!(
        kkt(&random_grouped(1, &[Shape::Soc3; 2], 6)),
        Some(NewtonSystem::Dense)
    );
    let big = random_grouped(2, &[Shape::Soc3; 14], 6);
    assert_eq!(kkt(&big), Some(NewtonSystem::Structured));
    let mut shared = big.clone();
    shared.blocks[3].a[0].var = 12; // block 3 (group 2, variables 6..9) reaches into group 4
    let sol = ipm::solve(&shared, &Settings::default()).unwrap();
    assert!(
        sol.info
            .attempts
            .iter()
            .all(|a| a.newton == NewtonSystem::Structured)
    );
    let mut uncovered = big.clone();
    uncovered.n += 1;
    uncovered.q.push(0.0);
    assert_eq!(kkt(&uncovered), Some(NewtonSystem::Dense));
}

/// `m` dense random rows `a x ≤ a x0 + slack` around a feasible `x0` in one block, and the box
/// `|x_i| ≤ 10` as a second block when `boxed` (bounded then; without it, maybe unbounded).
fn random_lp(seed: u64, n: usize, m: usize, boxed: bool) -> ConicProblem {
    let mut r = Lcg(seed);
    let x0: Vec<f64> = (0..n).map(|_| r.next()).collect();
    let q: Vec<f64> = (0..n).map(|_| r.next()).collect();
    let mut p = ConicProblem::new(q);
    let rows: Vec<Vec<f64>> = (0..m).map(|_| (0..n).map(|_| r.next()).collect()).collect();
    let b: Vec<f64> = rows
        .iter()
        .map(|a| a.iter().zip(&x0).map(|(u, v)| u * v).sum::<f64>() + 0.1 + r.next().abs())
        .collect();
    p.push_inequalities(&rows, &b);
    if boxed {
        let mut rows = Vec::new();
        for i in 0..n {
            for sign in [1.0, -1.0] {
                let mut a = vec![0.0; n];
                a[i] = sign;
                rows.push(a);
            }
        }
        p.push_inequalities(&rows, &vec![10.0; 2 * n]);
    }
    p
}

fn violation(p: &ConicProblem, x: &[f64]) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for blk in &p.blocks {
        let mut ax = vec![0.0; blk.dim];
        for e in &blk.a {
            ax[e.row] += e.val * x[e.var];
        }
        for (v, b) in ax.iter().zip(&blk.b) {
            worst = worst.max(v - b);
        }
    }
    worst
}

/// `m ≥ n` dense random rows around a feasible `x0`, each turned so that `a·d ≤ 0` for a
/// random direction `d`, and `q` with `q·d < 0`: `d` is a ray, the LP unbounded below.
fn ray_lp(seed: u64, n: usize, m: usize) -> ConicProblem {
    let mut r = Lcg(seed);
    let x0: Vec<f64> = (0..n).map(|_| r.next()).collect();
    let d: Vec<f64> = (0..n).map(|_| r.next()).collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(u, v)| u * v).sum::<f64>();
    let mut q: Vec<f64> = (0..n).map(|_| 0.1 * r.next()).collect();
    let qd = dot(&q, &d);
    let dd = dot(&d, &d);
    for (qi, di) in q.iter_mut().zip(&d) {
        *qi -= (qd + 1.0) / dd * di;
    }
    let mut p = ConicProblem::new(q);
    let rows: Vec<Vec<f64>> = (0..m)
        .map(|_| {
            let a: Vec<f64> = (0..n).map(|_| r.next()).collect();
            let sign = if dot(&a, &d) > 0.0 { -1.0 } else { 1.0 };
            a.iter().map(|v| sign * v).collect()
        })
        .collect();
    let b: Vec<f64> = rows
        .iter()
        .map(|a| dot(a, &x0) + 0.1 + r.next().abs())
        .collect();
    p.push_inequalities(&rows, &b);
    p
}

/// Random dense LPs: boxed ones optimal (the answer feasible, the gap closed), unboxed ray
/// LPs unbounded with a certificate `A x + s = 0, q'x = −1`.
#[test]
fn random_lps_end_as_built() {
    for seed in 0..40u64 {
        let (n, m) = (2 + seed as usize % 9, 10 + seed as usize % 30);
        let p = random_lp(seed, n, m, true);
        let sol = ipm::solve(&p, &Settings::default()).unwrap();
        assert_eq!(sol.status, Status::Optimal, "seed {seed}");
        assert!(violation(&p, &sol.x) <= 1e-8, "seed {seed}: feasible");
        assert!(sol.info.gap_rel <= 1e-8, "seed {seed}");
        let ray = ray_lp(seed, n, m.max(n));
        let sol = ipm::solve(&ray, &Settings::default()).unwrap();
        assert_eq!(sol.status, Status::DualInfeasible, "ray seed {seed}");
        let qx: f64 = ray.q.iter().zip(&sol.x).map(|(a, b)| a * b).sum();
        assert!((qx + 1.0).abs() < 1e-9, "ray seed {seed}: q'x = {qx}");
    }
}

fn bits(s: &Solution) -> Vec<u64> {
    s.x.iter()
        .chain(s.s.concat().iter())
        .chain(s.z.concat().iter())
        .map(|v| v.to_bits())
        .collect()
}

/// A solver updated from one problem to another answers as a fresh one does, to the bit
/// (sweeps promise serial = parallel answers, whichever thread's solver solves a vertex);
/// a warm start from a neighbour reaches the same optimum.
#[test]
fn an_updated_solver_answers_as_a_fresh_one() {
    let cases = [
        (
            random_grouped(3, &[Shape::Soc4; 12], 6),
            random_grouped(4, &[Shape::Soc4; 12], 6),
        ),
        (random_lp(5, 6, 20, true), random_lp(6, 6, 20, true)),
        (infeasible_cones(), cones_with_sums(vec![1.0; 36], 2.0)),
    ];
    for (i, (first, second)) in cases.iter().enumerate() {
        let st = Settings::default();
        let mut solver = Solver::new(first, &st).unwrap();
        let a = solver.solve();
        solver.update(second).unwrap();
        let b = solver.solve();
        let fresh = ipm::solve(second, &st).unwrap();
        assert_eq!(b.status, fresh.status, "case {i}");
        assert_eq!(bits(&b), bits(&fresh), "case {i}: updated = fresh");
        if a.status == Status::Optimal && b.status == Status::Optimal {
            let warm = solver.solve_warm(&a).unwrap();
            assert_eq!(warm.status, Status::Optimal, "case {i}");
            let (p, q) = (warm.info.primal_objective, b.info.primal_objective);
            assert!(
                (p - q).abs() <= 1e-7 * (1.0 + q.abs()),
                "case {i}: warm {p} vs {q}"
            );
        }
    }
    // another shape is refused
    let mut solver = Solver::new(&cases[0].0, &Settings::default()).unwrap();
    assert!(solver.update(&cases[1].0).is_err());
    assert!(solver.update_q(&[1.0]).is_err());
    assert!(solver.update_b(99, &[1.0]).is_err());
}
