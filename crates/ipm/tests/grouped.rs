//! The grouped kernel (`grouped.rs`, chosen by `KktMethod::Auto` for equality rows followed by
//! cone blocks on their own runs of variables) against the general
//! kernel's separable method (`KktMethod::Separable`), which solves the same reduced system
//! block by block: the same status, and the same answer to rounding, on optimal, primal
//! infeasible and unbounded problems with SOC blocks of order 3 and 4, orthant blocks and
//! pairs of SOC blocks on one group (the full-space grasp problem's point cones, soft-finger
//! cones, pyramids and soft-linear cones).

use ipm::{ConeKind, ConicProblem, KktMethod, NewtonSystem, Settings, Solution, Status, Variant};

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

fn with(kkt: KktMethod, variant: Variant) -> Settings {
    Settings {
        kkt,
        variant,
        lean_pass: false,
        ..Settings::default()
    }
}

/// `fast` (the grouped kernel) against `general` (the separable method of the general
/// kernel): same status and, when optimal, the same objective and point to rounding.
fn assert_agree(name: &str, fast: &Solution, general: &Solution) {
    assert_eq!(
        fast.info.kkt,
        Some(NewtonSystem::Grouped),
        "{name}: the grouped kernel ran"
    );
    assert_eq!(
        general.info.kkt,
        Some(NewtonSystem::Separable),
        "{name}: the separable method ran"
    );
    assert_eq!(fast.status, general.status, "{name}: status");
    assert_eq!(fast.s.len(), general.s.len(), "{name}: blocks");
    let (i, j) = (fast.info.iterations, general.info.iterations);
    assert!(i.abs_diff(j) <= 1, "{name}: {i} iterations against {j}");
    if fast.status == Status::Optimal {
        let (p, g) = (fast.info.primal_objective, general.info.primal_objective);
        assert!(
            (p - g).abs() <= 1e-7 * (1.0 + g.abs()),
            "{name}: p* {p} against {g}"
        );
        let scale = 1.0 + general.x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (a, b) in fast.x.iter().zip(&general.x) {
            assert!((a - b).abs() <= 1e-5 * scale, "{name}: x {a} against {b}");
        }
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
fn grouped_kernel_matches_the_separable_method() {
    let mut statuses = Vec::new();
    for seed in 0..30u64 {
        let p = sample_problem(seed);
        for variant in [Variant::Mehrotra, Variant::Basic { sigma: 0.3 }] {
            let fast = ipm::solve(&p, &with(KktMethod::Auto, variant)).unwrap();
            let general = ipm::solve(&p, &with(KktMethod::Separable, variant)).unwrap();
            assert_agree(&format!("seed {seed} {variant:?}"), &fast, &general);
            statuses.push(fast.status);
        }
    }
    assert!(
        statuses.iter().all(|s| *s == Status::Optimal),
        "{statuses:?}"
    );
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
fn grouped_kernel_matches_on_infeasible_and_unbounded_problems() {
    let st = |k| with(k, Variant::Mehrotra);
    let p = infeasible_cones();
    let fast = ipm::solve(&p, &st(KktMethod::Auto)).unwrap();
    let general = ipm::solve(&p, &st(KktMethod::Separable)).unwrap();
    assert_eq!(fast.status, Status::PrimalInfeasible);
    assert_agree("infeasible", &fast, &general);
    let p = unbounded_cones();
    let fast = ipm::solve(&p, &st(KktMethod::Auto)).unwrap();
    let general = ipm::solve(&p, &st(KktMethod::Separable)).unwrap();
    assert_eq!(fast.status, Status::DualInfeasible);
    assert_agree("unbounded", &fast, &general);
}

#[test]
fn grouped_kernel_needs_its_shape() {
    // Any size with the shape (two contacts: saddle order 12), not with a group sharing a
    // variable with the next, a variable in no cone block, or an explicit method: then the
    // general kernel runs.
    let st = with(KktMethod::Auto, Variant::Mehrotra);
    let small = random_grouped(1, &[Shape::Soc3; 2], 6);
    let lean = |p: &ConicProblem| ipm::solve(p, &Settings::default()).unwrap().info.kkt;
    assert_eq!(lean(&small), Some(NewtonSystem::GroupedLean));
    let kkt = |p: &ConicProblem, st: &Settings| ipm::solve(p, st).unwrap().info.kkt;
    assert_eq!(kkt(&small, &st), Some(NewtonSystem::Grouped));
    let big = random_grouped(2, &[Shape::Soc3; 14], 6);
    assert_eq!(kkt(&big, &st), Some(NewtonSystem::Grouped));
    let mut shared = big.clone();
    shared.blocks[3].a[0].var = 12; // block 3 (group 2, variables 6..9) reaches into group 4
    assert_ne!(kkt(&shared, &st), Some(NewtonSystem::Grouped));
    let mut uncovered = big.clone();
    uncovered.n += 1;
    uncovered.q.push(0.0);
    assert_ne!(kkt(&uncovered, &st), Some(NewtonSystem::Grouped));
    let forced = with(KktMethod::Separable, Variant::Mehrotra);
    assert_eq!(kkt(&big, &forced), Some(NewtonSystem::Separable));
}

fn bits(s: &Solution) -> Vec<u64> {
    s.x.iter()
        .chain(s.s.concat().iter())
        .chain(s.z.concat().iter())
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn reused_grouped_buffers_carry_nothing_over() {
    // Solves on one thread reuse the last grouped kernel and loop buffers when the shape
    // matches (solver.rs, `GROUPED_CACHE`): P, then Q of P's shape (other data), R of another
    // shape, Q warm-started from P, P with other settings, then P again must give P's first
    // answer to the bit. With the lean first pass off and on (it switches the kernel's
    // equilibration off and back).
    for lean in [false, true] {
        let st = Settings {
            lean_pass: lean,
            ..with(KktMethod::Auto, Variant::Mehrotra)
        };
        let ran = if lean {
            NewtonSystem::GroupedLean
        } else {
            NewtonSystem::Grouped
        };
        let shapes = [Shape::Soc3, Shape::Pyramid, Shape::Soc4, Shape::SoftLinear].repeat(4);
        let p = random_grouped(31, &shapes, 6);
        let q = random_grouped(32, &shapes, 6);
        let r = random_grouped(33, &[Shape::Soc3; 9], 6);
        let first = ipm::solve(&p, &st).unwrap();
        assert_eq!(first.status, Status::Optimal);
        assert_eq!(first.info.kkt, Some(ran));
        let q_cold = ipm::solve(&q, &st).unwrap();
        ipm::solve(&r, &st).unwrap();
        ipm::solve_warm(&q, &st, &first).unwrap();
        let tight = Settings {
            tol_gap_rel: 1e-12,
            refine_steps: 1,
            ..st.clone()
        };
        ipm::solve(&p, &tight).unwrap();
        let again = ipm::solve(&p, &st).unwrap();
        assert_eq!(bits(&again), bits(&first), "P again, lean {lean}");
        assert_eq!(again.info, first.info, "P again: info, lean {lean}");
        // Q's own answer: Q solved on a fresh thread (an empty cache) gives the same bits.
        let q_fresh = std::thread::spawn(move || ipm::solve(&q, &st).unwrap())
            .join()
            .unwrap();
        assert_eq!(bits(&q_cold), bits(&q_fresh), "Q, lean {lean}");
    }
}

/// An optimum checked from the problem's data alone: `A x + s = b` and `Aᵀz + q = 0` to
/// 1e-7 relative, `s` and `z` in their cones (orthant, SOC, zero) to 1e-9 relative, and the
/// gap `q'x + b'z` to 1e-7.
fn assert_optimal_by_hand(name: &str, p: &ConicProblem, sol: &Solution) {
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut atz = p.q.clone();
    let mut bz = 0.0;
    for (k, blk) in p.blocks.iter().enumerate() {
        let (s, z) = (&sol.s[k], &sol.z[k]);
        let mut r: Vec<f64> = (0..blk.dim).map(|i| s[i] - blk.b[i]).collect();
        for e in &blk.a {
            r[e.row] += e.val * sol.x[e.var];
            atz[e.var] += e.val * z[e.row];
        }
        let scale = 1.0 + norm(&blk.b) + norm(s);
        assert!(
            norm(&r) <= 1e-7 * scale,
            "{name}: block {k}: A x + s − b = {r:?}"
        );
        bz += blk.b.iter().zip(z).map(|(b, z)| b * z).sum::<f64>();
        let inside = |v: &[f64]| match blk.kind {
            ConeKind::Zero => true,
            ConeKind::NonNeg => v.iter().all(|x| *x >= -1e-9 * (1.0 + norm(v))),
            _ => v[0] >= norm_2(&v[1..]) - 1e-9 * (1.0 + norm(v)),
        };
        if blk.kind == ConeKind::Zero {
            assert!(norm(s) <= 1e-9 * scale, "{name}: block {k}: s = {s:?}");
        }
        assert!(inside(s) && inside(z), "{name}: block {k} outside its cone");
    }
    let sx: f64 = p.q.iter().zip(&sol.x).map(|(q, x)| q * x).sum();
    assert!(
        norm(&atz) <= 1e-7 * (1.0 + norm(&p.q)),
        "{name}: A'z + q = {atz:?}"
    );
    assert!(
        (sx + bz).abs() <= 1e-7 * (1.0 + sx.abs()),
        "{name}: gap {}",
        sx + bz
    );
}

fn norm_2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn lean_pass_answers_as_the_equilibrated_kernel_does() {
    // The grouped kernel's lean first pass (no Ruiz equilibration; `Settings::lean_pass`, on
    // by default) against the kernel with it: on the 30 random problems of
    // `grouped_kernel_matches_the_separable_method`, badly scaled copies of them (equality
    // rows times 10^(seed mod 9), every third block's rows times 1e-3), an infeasible and an
    // unbounded problem: the lean pass itself answering, with the same status, p* within
    // 1e-7, in at most six more iterations (measured: at most two); where the equilibrated
    // kernel fails, an optimum checked here from the data; a problem handed over gets the
    // equilibrated kernel's answer to the bit.
    let mut problems = Vec::new();
    for seed in 0..30u64 {
        let p = sample_problem(seed);
        let mut scaled = p.clone();
        let f = 10f64.powi((seed % 9) as i32);
        for e in &mut scaled.blocks[0].a {
            e.val *= f;
        }
        for v in &mut scaled.blocks[0].b {
            *v *= f;
        }
        for blk in scaled.blocks.iter_mut().skip(3).step_by(3) {
            for e in &mut blk.a {
                e.val *= 1e-3;
            }
        }
        problems.push((format!("seed {seed}"), p));
        problems.push((format!("seed {seed} scaled by {f:e}"), scaled));
    }
    problems.push(("infeasible".into(), infeasible_cones()));
    problems.push(("unbounded".into(), unbounded_cones()));
    let (mut statuses, mut better, mut handed) = (Vec::new(), 0, 0);
    for (name, p) in &problems {
        let lean = ipm::solve(p, &Settings::default()).unwrap();
        let full = ipm::solve(p, &with(KktMethod::Auto, Variant::Mehrotra)).unwrap();
        if lean.info.kkt != Some(NewtonSystem::GroupedLean) {
            // handed over (not answered in LEAN_MAX_ITER iterations): the equilibrated
            // kernel's answer from the same start, to the bit
            assert_eq!(bits(&lean), bits(&full), "{name}: handed over");
            assert_eq!(lean.info, full.info, "{name}: handed over");
            handed += 1;
            continue;
        }
        if lean.status != full.status {
            // Only where the equilibrated kernel (and the general one after it) fails: then
            // the lean optimum must stand on its own.
            assert_eq!(lean.status, Status::Optimal, "{name}: status");
            assert!(!matches!(full.status, Status::Optimal), "{name}");
            assert_optimal_by_hand(name, p, &lean);
            better += 1;
        } else if lean.status == Status::Optimal {
            let (a, b) = (lean.info.primal_objective, full.info.primal_objective);
            assert!(
                (a - b).abs() <= 1e-7 * (1.0 + b.abs()),
                "{name}: p* {a} vs {b}"
            );
            let (i, j) = (lean.info.iterations, full.info.iterations);
            assert!(i <= j + 6, "{name}: lean {i} iterations, kernel {j}");
        }
        statuses.push(lean.status);
    }
    // measured: one that only the lean pass solves (seed 8 scaled by 1e8, where the kernels
    // end at the iteration limit), two handed over (seeds 11 and 15 scaled, 35 and 29
    // iterations in the equilibrated kernel)
    assert!(better <= 2, "{better} problems only the lean pass solves");
    assert!(handed <= 2, "{handed} of {} handed over", problems.len());
    for s in [
        Status::Optimal,
        Status::PrimalInfeasible,
        Status::DualInfeasible,
    ] {
        assert!(statuses.contains(&s), "{s} covered");
    }
}
