//! The dense LP kernel (`lp.rs`, chosen by `KktMethod::Auto` for small dense pure-inequality
//! LPs) against the general block kernel (`KktMethod::Dense`): the same arithmetic in the
//! same order, so the same iterates, status and answer to the last bit — on optimal,
//! infeasible and unbounded LPs, one block or several, both variants, cold and warm. The
//! kernel's lean pass (`Settings::lean_pass`, tests/lean_pass.rs) is off here: it solves the
//! Newton systems differently and answers first when it converges.

use ipm::{ConicProblem, KktMethod, NewtonSystem, Settings, Solution, Status, Variant};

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

fn with(kkt: KktMethod, variant: Variant) -> Settings {
    Settings {
        kkt,
        variant,
        lean_pass: false,
        ..Settings::default()
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// `fast` (from the dense LP kernel) equal to `general` to the bit, the method name aside;
/// `general_kkt` is the method `general` must have been solved by.
fn assert_same_by(name: &str, fast: &Solution, general: &Solution, general_kkt: NewtonSystem) {
    assert!(
        matches!(
            fast.info.kkt,
            Some(NewtonSystem::DenseLp | NewtonSystem::LeanLp)
        ),
        "{name}: the fast kernel ran"
    );
    assert_eq!(
        general.info.kkt,
        Some(general_kkt),
        "{name}: the other kernel ran"
    );
    assert_eq!(fast.status, general.status, "{name}: status");
    let same_kkt = ipm::Info {
        kkt: general.info.kkt,
        ..fast.info.clone()
    };
    assert_eq!(same_kkt, general.info, "{name}: info");
    assert_eq!(bits(&fast.x), bits(&general.x), "{name}: x");
    let flat = |v: &[Vec<f64>]| bits(&v.concat());
    assert_eq!(flat(&fast.s), flat(&general.s), "{name}: s");
    assert_eq!(flat(&fast.z), flat(&general.z), "{name}: z");
    assert_eq!(fast.s.len(), general.s.len(), "{name}: blocks");
}

fn assert_same(name: &str, fast: &Solution, general: &Solution) {
    assert_same_by(name, fast, general, NewtonSystem::Dense);
}

#[test]
fn dense_lp_kernel_matches_the_general_one() {
    let mut statuses = Vec::new();
    for seed in 0..40u64 {
        // Boxed: m ≥ 2n rows keep A at least half full (the kernel's condition) next to the
        // box rows. Unboxed: fewer rows than variables, unbounded.
        let (n, boxed) = (2 + seed as usize % 7, seed % 4 != 3);
        let m = if boxed {
            2 * n + (seed as usize * 3) % 23
        } else {
            1 + n / 2
        };
        let p = random_lp(seed, n, m, boxed);
        for variant in [Variant::Mehrotra, Variant::Basic { sigma: 0.3 }] {
            let fast = ipm::solve(&p, &with(KktMethod::Auto, variant)).unwrap();
            let general = ipm::solve(&p, &with(KktMethod::Dense, variant)).unwrap();
            assert_same(&format!("seed {seed} {variant:?}"), &fast, &general);
            statuses.push(fast.status);
        }
    }
    // The sample covers what it claims to.
    assert!(statuses.contains(&Status::Optimal));
    assert!(statuses.contains(&Status::DualInfeasible));
}

#[test]
fn dense_lp_kernel_matches_on_infeasible_and_warm_started_lps() {
    // x ≤ -1 and -x ≤ -1 (x ≥ 1) with a dense second row: primal infeasible.
    let mut p = ConicProblem::new(vec![1.0, 1.0]);
    p.push_inequalities(&[vec![1.0, 0.5], vec![-1.0, -0.5]], &[-1.0, -1.0]);
    let st = |k| with(k, Variant::Mehrotra);
    let fast = ipm::solve(&p, &st(KktMethod::Auto)).unwrap();
    let general = ipm::solve(&p, &st(KktMethod::Dense)).unwrap();
    assert_eq!(fast.status, Status::PrimalInfeasible);
    assert_same("infeasible", &fast, &general);

    // A warm start from a neighbouring LP (right-hand side moved by 1 %).
    let p0 = random_lp(7, 6, 20, true);
    let start = ipm::solve(&p0, &st(KktMethod::Auto)).unwrap();
    assert_eq!(start.status, Status::Optimal);
    let mut p1 = p0.clone();
    for blk in &mut p1.blocks {
        blk.b.iter_mut().for_each(|v| *v *= 1.01);
    }
    let fast = ipm::solve_warm(&p1, &st(KktMethod::Auto), &start).unwrap();
    let general = ipm::solve_warm(&p1, &st(KktMethod::Dense), &start).unwrap();
    assert_eq!(fast.status, Status::Optimal);
    assert_same("warm", &fast, &general);
}

#[test]
fn reused_dense_lp_buffers_carry_nothing_over() {
    // Solves on one thread reuse the last dense LP's kernel and buffers when the shape
    // matches (solver.rs, `LP_CACHE`): P, then Q of the same shape (another A, b, q), a
    // differently shaped R, Q warm-started from P, then P again must give P's first answer
    // to the bit, whatever ran in between. With the lean pass off and on (its buffers are
    // cached with the kernel's).
    for lean in [false, true] {
        let st = Settings {
            lean_pass: lean,
            ..with(KktMethod::Auto, Variant::Mehrotra)
        };
        let ran = if lean {
            NewtonSystem::LeanLp
        } else {
            NewtonSystem::DenseLp
        };
        let p = random_lp(11, 5, 14, true);
        let q = random_lp(12, 5, 14, true);
        let r = random_lp(13, 3, 9, true);
        let first = ipm::solve(&p, &st).unwrap();
        assert_eq!(first.status, Status::Optimal);
        assert_eq!(first.info.kkt, Some(ran), "lean {lean}");
        let q_cold = ipm::solve(&q, &st).unwrap();
        ipm::solve(&r, &st).unwrap();
        ipm::solve_warm(&q, &st, &first).unwrap();
        // with a tighter tolerance in between: the settings are reloaded too
        let tight = Settings {
            tol_gap_rel: 1e-12,
            refine_steps: 1,
            ..st.clone()
        };
        ipm::solve(&p, &tight).unwrap();
        let again = ipm::solve(&p, &st).unwrap();
        assert_same_by(&format!("P again, lean {lean}"), &again, &first, ran);
        // and Q's answer is Q's own: the general kernel's (no cache) for the kernel; for the
        // lean pass that of a cache built afresh for Q (after R, of another shape)
        if lean {
            ipm::solve(&r, &st).unwrap();
            let q_fresh = ipm::solve(&q, &st).unwrap();
            assert_eq!(q_fresh.info.kkt, Some(ran));
            assert_eq!(bits(&q_fresh.x), bits(&q_cold.x), "Q, lean");
            assert_eq!(q_fresh.info, q_cold.info, "Q, lean");
        } else {
            let q_general = ipm::solve(&q, &with(KktMethod::Dense, Variant::Mehrotra)).unwrap();
            assert_same("Q", &q_cold, &q_general);
        }
    }
}

/// `max_i (A x − b)_i` over every block: how far `x` is outside the constraints.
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

#[test]
fn lean_pass_answers_as_the_kernel_does() {
    // The lean pass (lp/lean.rs, on by default) against the kernel alone (`lean_pass: false`,
    // the reference): the same status, p* within 1e-7, a feasible x, certificates that
    // certify — and the lean pass itself answering (`NewtonSystem::LeanLp`) in about as many
    // iterations, where `A` has full column rank: a broken lean pass would hand every problem
    // to the kernel and still agree. Where `A` has fewer rows than columns (`AᵀA` singular)
    // it hands over at once, and the answer is the kernel's to the bit.
    let mut statuses = Vec::new();
    for seed in 0..84u64 {
        // every order the pass has: 1..=12, 15, 18 (lp/lean.rs, `lean_pass`)
        let n = match seed % 14 {
            k @ 0..=11 => k as usize + 1,
            12 => 15,
            _ => 18,
        };
        let kind = seed % 6;
        let (p, m) = match kind {
            0..=3 => {
                let m = 2 * n + (seed as usize * 7) % 31;
                (random_lp(100 + seed, n, m, true), m + 2 * n)
            }
            4 => (ray_lp(100 + seed, n, 2 * n), 2 * n),
            _ => (random_lp(100 + seed, n, n / 2, false), n / 2),
        };
        if m == 0 {
            continue;
        }
        let name = format!("seed {seed}, n {n}, m {m}");
        let lean = ipm::solve(&p, &Settings::default()).unwrap();
        let full = ipm::solve(&p, &with(KktMethod::Auto, Variant::Mehrotra)).unwrap();
        assert_eq!(full.info.kkt, Some(NewtonSystem::DenseLp), "{name}");
        if m < n {
            assert_same_by(&name, &lean, &full, NewtonSystem::DenseLp);
            assert_eq!(
                lean.info.kkt,
                Some(NewtonSystem::DenseLp),
                "{name}: handed over"
            );
            statuses.push((kind, lean.status));
            continue;
        }
        assert_eq!(
            lean.info.kkt,
            Some(NewtonSystem::LeanLp),
            "{name}: lean answers"
        );
        assert_eq!(lean.status, full.status, "{name}: status");
        assert!(
            lean.info.iterations <= full.info.iterations + 2,
            "{name}: lean {} iterations, kernel {}",
            lean.info.iterations,
            full.info.iterations
        );
        match lean.status {
            Status::Optimal => {
                let (a, b) = (lean.info.primal_objective, full.info.primal_objective);
                assert!(
                    (a - b).abs() <= 1e-7 * (1.0 + b.abs()),
                    "{name}: p* {a} vs {b}"
                );
                assert!(violation(&p, &lean.x) <= 1e-7, "{name}: x infeasible");
            }
            Status::DualInfeasible => {
                // q'x = −1 along a ray: A x ≤ 0
                let qx: f64 = p.q.iter().zip(&lean.x).map(|(a, b)| a * b).sum();
                assert!((qx + 1.0).abs() < 1e-9, "{name}: q'x = {qx}");
                let mut ray = p.clone();
                for blk in &mut ray.blocks {
                    blk.b.fill(0.0);
                }
                assert!(violation(&ray, &lean.x) <= 1e-8, "{name}: not a ray");
            }
            s => panic!("{name}: {s}"),
        }
        statuses.push((kind, lean.status));
    }
    // The sample covers what it claims to: optima, certified rays, hand-overs.
    assert!(statuses.contains(&(0, Status::Optimal)));
    assert!(statuses.contains(&(4, Status::DualInfeasible)));
    assert!(statuses.iter().any(|&(k, _)| k == 5));
}

#[test]
fn lean_pass_certifies_infeasibility_and_warm_starts() {
    // x ≥ 1 and x ≤ −1 in a dense pair of rows: the certificate z ≥ 0, A'z = 0, b'z = −1.
    let mut p = ConicProblem::new(vec![1.0, 1.0]);
    p.push_inequalities(&[vec![1.0, 0.5], vec![-1.0, -0.5]], &[-1.0, -1.0]);
    let sol = ipm::solve(&p, &Settings::default()).unwrap();
    assert_eq!(sol.status, Status::PrimalInfeasible);
    assert_eq!(sol.info.kkt, Some(NewtonSystem::LeanLp));
    let z = sol.z.concat();
    assert!(z.iter().all(|v| *v >= 0.0));
    let (atz0, atz1) = (z[0] - z[1], 0.5 * z[0] - 0.5 * z[1]);
    assert!(
        atz0.abs() < 1e-9 && atz1.abs() < 1e-9,
        "A'z = ({atz0}, {atz1})"
    );
    assert!((-z[0] - z[1] + 1.0).abs() < 1e-9, "b'z = {}", -z[0] - z[1]);

    // Warm: a neighbouring LP (b moved by 1 %) from p0's answer: the same optimum as cold,
    // in fewer iterations.
    let p0 = random_lp(7, 6, 20, true);
    let start = ipm::solve(&p0, &Settings::default()).unwrap();
    assert_eq!(start.status, Status::Optimal);
    let mut p1 = p0.clone();
    for blk in &mut p1.blocks {
        blk.b.iter_mut().for_each(|v| *v *= 1.01);
    }
    let cold = ipm::solve(&p1, &Settings::default()).unwrap();
    let warm = ipm::solve_warm(&p1, &Settings::default(), &start).unwrap();
    assert_eq!(warm.status, Status::Optimal);
    assert_eq!(warm.info.kkt, Some(NewtonSystem::LeanLp));
    let (a, b) = (warm.info.primal_objective, cold.info.primal_objective);
    assert!(
        (a - b).abs() <= 1e-8 * (1.0 + b.abs()),
        "warm {a}, cold {b}"
    );
    assert!(
        warm.info.iterations < cold.info.iterations,
        "warm {} iterations, cold {}",
        warm.info.iterations,
        cold.info.iterations
    );
}

#[test]
fn lean_pass_without_an_answer_hands_over_to_the_kernel() {
    // Three iterations are too few for either: the lean pass gives up and the kernel ends
    // the solve, reporting the limit as it would alone (the same solution to the bit).
    let p = random_lp(7, 6, 20, true);
    let short = |lean| Settings {
        max_iter: 3,
        lean_pass: lean,
        ..Settings::default()
    };
    let handed = ipm::solve(&p, &short(true)).unwrap();
    let alone = ipm::solve(&p, &short(false)).unwrap();
    assert_eq!(handed.status, Status::MaxIterations);
    assert_same_by("handed over", &handed, &alone, NewtonSystem::DenseLp);
    assert_eq!(handed.info.kkt, Some(NewtonSystem::DenseLp));
}
