//! The dense LP kernel (`lp.rs`, chosen by `KktMethod::Auto` for small dense pure-inequality
//! LPs) against the general block kernel (`KktMethod::Dense`): the same arithmetic in the
//! same order, so the same iterates, status and answer to the last bit — on optimal,
//! infeasible and unbounded LPs, one block or several, both variants, cold and warm.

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
        ..Settings::default()
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// `fast` (from the dense LP kernel) equal to `general` to the bit, the method name aside;
/// `general_kkt` is the method `general` must have been solved by.
fn assert_same_by(name: &str, fast: &Solution, general: &Solution, general_kkt: NewtonSystem) {
    assert_eq!(
        fast.info.kkt,
        Some(NewtonSystem::DenseLp),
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
    // to the bit, whatever ran in between.
    let st = with(KktMethod::Auto, Variant::Mehrotra);
    let p = random_lp(11, 5, 14, true);
    let q = random_lp(12, 5, 14, true);
    let r = random_lp(13, 3, 9, true);
    let first = ipm::solve(&p, &st).unwrap();
    assert_eq!(first.status, Status::Optimal);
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
    assert_same_by("P again", &again, &first, NewtonSystem::DenseLp);
    // and Q's answer is Q's own (the general kernel has no cache)
    let q_general = ipm::solve(&q, &with(KktMethod::Dense, Variant::Mehrotra)).unwrap();
    assert_same("Q", &q_cold, &q_general);
}
