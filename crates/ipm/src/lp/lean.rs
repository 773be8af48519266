//! The lean pass of the dense LP kernel (docs/ipm.md §4, "Kernels"): the same path-following
//! method on the same embedding — the measures, stopping tests and certificates of
//! `solver.rs`, Mehrotra's predictor and corrector, one step length — with the Newton systems
//! solved in their plainest form:
//!
//! * the normal equations `M = Aᵀ D A`, `D = diag(z ./ s)`, formed from `s` and `z` directly
//!   (on the orthant `W⁻² = D`, `λ∘λ = s∘z`, `W⁻ᵀΔs ∘ WΔz = Δs∘Δz`: no scaling vectors);
//! * for `n ≤ 6`, `M = Σ_i d_i (a_i a_iᵀ)` from each row's products, formed at the load
//!   ([`gram_terms`]: its sums fit in the registers);
//! * `M` scaled symmetrically by its diagonal (one pass, not Ruiz' three) and factored
//!   `LDLᵀ` with the kernel's static regularisation (a pivot its dynamic regularisation
//!   would replace hands the problem over);
//! * one refinement step per solve near the end, against the normal equations in product
//!   form `Aᵀ(D(A Δx))` (not the full KKT system with its own residual and second solve);
//! * the order `n` of `M` a constant (`n ≤ 12`, 15 or 18, [`lean_pass`]; the reduced grasp
//!   LP of m point contacts has `n = 3m − 6`) and `A` stored by rows of `n`: every product
//!   with `A` is one loop over the rows with its inner loop unrolled.
//!
//! The pass answers only when it ends optimal or with a certificate of infeasibility, by the
//! tests of the reference loop; anything else — a replaced pivot, a stall, a collapsed step,
//! a non-finite measure, more than [`LEAN_MAX_ITER`] iterations — hands the problem to the
//! dense LP
//! kernel, which solves it again from the start (`solver.rs`, `run`).

use crate::data::{dot, norm_inf};
use crate::kernel::{into_cone_shift, warm_shift};
use crate::kkt::{DELTA, EPS};
use crate::lanes::{F2, Lane};
use crate::solver::{Measures, Parts, Point, certificate, step_fraction};
use crate::{Info, NewtonSystem, Settings, Status};

/// Iterations after which the lean pass hands the problem to the dense LP kernel.
const LEAN_MAX_ITER: usize = 50;

/// Below this merit (or `μ` below it relative to the first `μ`) each solve is refined once,
/// as the reference loop refines (`REFINE_BELOW` of `solver.rs`).
const REFINE_BELOW: f64 = 1e-5;

/// The lean pass of one LP shape, behind the order `N` of its normal equations.
pub(crate) trait LeanPass {
    /// Takes over `A` (column-major `len × n`), `q` and `b` of an LP of this shape.
    fn load(&mut self, a: &[f64], q: &[f64], b: &[f64]);
    /// Runs the pass; `Some` only for an optimum or a certificate, whose point is then
    /// [`LeanPass::point`].
    fn run(&mut self, st: &Settings, warm: Option<&Point>) -> Option<(Status, Info)>;
    /// The last point, as the reference loop holds it.
    fn point(&self) -> Point;
}

/// The lean pass for `n` variables and `len` rows, if `n` has one.
pub(crate) fn lean_pass(n: usize, len: usize) -> Option<Box<dyn LeanPass>> {
    macro_rules! orders {
        ($($k:literal)*) => {
            match n {
                $($k => Some(Box::new(Lean::<$k>::new(len)) as Box<dyn LeanPass>),)*
                _ => None,
            }
        };
    }
    // every order up to 12, and the reduced LPs of 7 and 8 point contacts (3m − 6: the
    // reduced formulation's range, grasp_model::Formulation::auto)
    orders!(1 2 3 4 5 6 7 8 9 10 11 12 15 18)
}

/// The lean pass' data, iterate and buffers (allocated once, reused by every solve).
struct Lean<const N: usize> {
    len: usize,
    /// The rows of `A`.
    rows: Vec<[f64; N]>,
    /// The same rows two at a time, side by side: `pairs[j][p]` holds `A[2j][p]` and
    /// `A[2j + 1][p]` (an odd last row only in `rows`), for the products `A x`.
    pairs: Vec<[F2; N]>,
    /// Each row's columns in pairs (`A[i][2k]`, `A[i][2k + 1]`; an odd last beside a 0), for
    /// the products `Aᵀ y` and `M`.
    cols2: Vec<[F2; N]>,
    /// For `N ≤ TERMS_MAX_N`: each row's products `A[i][p] A[i][q]`, `q ≥ p`, two at a time
    /// ([`row_terms`]; `terms_len::<N>()` per row), from which [`gram_terms`] forms `M`.
    terms: Vec<F2>,
    q: [f64; N],
    b: Vec<f64>,
    n_b: f64,
    n_q: f64,
    // the iterate
    x: [f64; N],
    s: Vec<f64>,
    z: Vec<f64>,
    tau: f64,
    kappa: f64,
    /// `D = z ./ s`.
    d: Vec<f64>,
    /// `L` (below the diagonal) of `S M S + δI = L diag(dd) Lᵀ`, `S = diag(M)^{-1/2}`.
    l: [[f64; N]; N],
    dd: [f64; N],
    sc: [f64; N],
    /// Residuals `r_x = Aᵀz + qτ`, `r_z = A x + s − bτ`; `A x + s`.
    rx: [f64; N],
    rz: Vec<f64>,
    ax_s: Vec<f64>,
    /// The constant system's solution `K [x1; z1] = [−q; b]` and `A x1`.
    x1: [f64; N],
    z1: Vec<f64>,
    ax1: Vec<f64>,
    /// `qᵀx1 + bᵀz1 − κ/τ`, the denominator of both Newton directions' `Δτ` (set after
    /// the constant solve).
    den: f64,
    /// A Newton solve's `(x2, z2)` and `A x2`.
    x2: [f64; N],
    z2: Vec<f64>,
    ax2: Vec<f64>,
    /// The direction (affine, then combined) and the complementarity right-hand side `d_s`.
    dx: [f64; N],
    ds: Vec<f64>,
    dz: Vec<f64>,
    dtau: f64,
    dkappa: f64,
    d_s: Vec<f64>,
    /// A solve's row-space right-hand side.
    r2: Vec<f64>,
    refine: bool,
    /// Whether every `s_i` and `z_i` is positive ([`Lean::advance`], [`Lean::rescale`]).
    inside: bool,
}

/// Where a solve writes.
#[derive(Clone, Copy)]
enum Out {
    Constant,
    Newton,
}

impl<const N: usize> Lean<N> {
    fn new(len: usize) -> Self {
        let v = || vec![0.0; len];
        Lean {
            len,
            rows: vec![[0.0; N]; len],
            pairs: vec![[F2::splat(0.0); N]; len / 2],
            cols2: vec![[F2::splat(0.0); N]; len],
            terms: vec![
                F2::splat(0.0);
                if N <= TERMS_MAX_N {
                    len * terms_len::<N>()
                } else {
                    0
                }
            ],
            q: [0.0; N],
            b: v(),
            n_b: 0.0,
            n_q: 0.0,
            x: [0.0; N],
            s: v(),
            z: v(),
            tau: 1.0,
            kappa: 1.0,
            d: v(),
            l: [[0.0; N]; N],
            dd: [0.0; N],
            sc: [0.0; N],
            rx: [0.0; N],
            rz: v(),
            ax_s: v(),
            x1: [0.0; N],
            z1: v(),
            ax1: v(),
            den: 0.0,
            x2: [0.0; N],
            z2: v(),
            ax2: v(),
            dx: [0.0; N],
            ds: v(),
            dz: v(),
            dtau: 0.0,
            dkappa: 0.0,
            d_s: v(),
            r2: v(),
            refine: false,
            inside: false,
        }
    }

    /// `M = Aᵀ D A` scaled by its diagonal, `+ δI`, factored; the number of replaced pivots.
    fn factor(&mut self, static_reg: f64) -> usize {
        let m = if N <= TERMS_MAX_N {
            gram_terms::<N>(&self.terms, &self.d)
        } else {
            gram_upper(&self.rows, &self.cols2, &self.d)
        };
        self.sc = diag_scaling(&m);
        // L D Lᵀ of the scaled matrix (left-looking, the lower triangle from m's upper one);
        // a pivot at or below EPS becomes DELTA, as `dense::ldlt` does. Its own loops on the
        // fixed-size array, not `dense::ldlt` and `ldlt_solve` on a flat copy: 13 k fewer
        // instructions per thesis LP solve (measured, session 6).
        let mut count = 0;
        for j in 0..N {
            let mut d = m[j][j] * self.sc[j] * self.sc[j] + static_reg;
            for k in 0..j {
                d -= self.l[j][k] * self.l[j][k] * self.dd[k];
            }
            if d.is_nan() || d <= EPS {
                d = DELTA;
                count += 1;
            }
            self.dd[j] = d;
            // column j of L below the diagonal, rows i and i + 1 in the two lanes of an `F2`
            // (each entry the scalar loop's operations in its order)
            let mut i = j + 1;
            while i + 1 < N {
                let sc = F2::new(self.sc[i], self.sc[i + 1]);
                let mut v = F2::new(m[j][i], m[j][i + 1]) * sc * F2::splat(self.sc[j]);
                for k in 0..j {
                    let lik = F2::new(self.l[i][k], self.l[i + 1][k]);
                    v = v - lik * F2::splat(self.l[j][k]) * F2::splat(self.dd[k]);
                }
                [self.l[i][j], self.l[i + 1][j]] = (v / F2::splat(d)).lanes();
                i += 2;
            }
            if i < N {
                let mut v = m[j][i] * self.sc[i] * self.sc[j];
                for k in 0..j {
                    v -= self.l[i][k] * self.l[j][k] * self.dd[k];
                }
                self.l[i][j] = v / d;
            }
        }
        count
    }

    /// The factor of the last [`Lean::factor`].
    fn fac(&self) -> Factor<'_, N> {
        Factor {
            l: &self.l,
            dd: &self.dd,
            sc: &self.sc,
        }
    }

    /// `[0 Aᵀ; A −D⁻¹][x; z] = [r1; r2]` (`r2` in `self.r2`) through the normal equations
    /// `M x = r1 + Aᵀ D r2`, `z = D (A x − r2)`, with `A x`; refined once against
    /// `Aᵀ D A` in product form when `self.refine`.
    fn solve(&mut self, r1: [f64; N], out: Out) {
        let mut rhs = r1;
        let t = self.d.iter().zip(&self.r2).map(|(d, r2)| d * r2);
        rows_t_acc::<N, false>(&self.cols2, t, &mut rhs);
        let mut x = rhs;
        self.fac().solve(&mut x);
        let (xo, z, ax) = match out {
            Out::Constant => (&mut self.x1, &mut self.z1, &mut self.ax1),
            Out::Newton => (&mut self.x2, &mut self.z2, &mut self.ax2),
        };
        rows_dot_pairs(&self.pairs, &self.rows, &x, ax, |a, v| *a = v);
        if self.refine {
            // e = rhs − Aᵀ D (A x); x += M⁻¹ e and A x += A (M⁻¹ e).
            let mut e = rhs;
            let t = self.d.iter().zip(ax.iter()).map(|(d, a)| d * a);
            rows_t_acc::<N, true>(&self.cols2, t, &mut e);
            Factor {
                l: &self.l,
                dd: &self.dd,
                sc: &self.sc,
            }
            .solve(&mut e);
            for p in 0..N {
                x[p] += e[p];
            }
            rows_dot_pairs(&self.pairs, &self.rows, &e, ax, |a, v| *a += v);
        }
        *xo = x;
        for ((z, &a), (&d, &r2)) in z.iter_mut().zip(ax.iter()).zip(self.d.iter().zip(&self.r2)) {
            *z = d * (a - r2);
        }
    }

    /// The Newton direction of the embedding (`Ipm::newton` of `solver.rs`) for the
    /// right-hand sides `d_x = f r_x`, `d_z = f r_z`, `d_τ`, `d_s` (`self.d_s`), `d_κ`.
    fn newton(&mut self, f: f64, dtau: f64, dkappa: f64) {
        let len = self.len;
        let mut r1 = [0.0; N];
        for p in 0..N {
            r1[p] = -f * self.rx[p];
        }
        {
            // every slice cut to `len` once: the loops run without bounds checks
            let (r2, rz, d_s, z) = (
                &mut self.r2[..len],
                &self.rz[..len],
                &self.d_s[..len],
                &self.z[..len],
            );
            for i in 0..len {
                r2[i] = -f * rz[i] + d_s[i] / z[i];
            }
        }
        self.solve(r1, Out::Newton);
        let num = -dtau + dkappa / self.tau - row_dot(&self.q, &self.x2) - dot(&self.b, &self.z2);
        let t = num / self.den;
        self.dtau = t;
        for p in 0..N {
            self.dx[p] = self.x2[p] + t * self.x1[p];
        }
        let (dz, ds) = (&mut self.dz[..len], &mut self.ds[..len]);
        let (z1, z2, ax1, ax2) = (
            &self.z1[..len],
            &self.z2[..len],
            &self.ax1[..len],
            &self.ax2[..len],
        );
        let (rz, b) = (&self.rz[..len], &self.b[..len]);
        for i in 0..len {
            dz[i] = z2[i] + t * z1[i];
            // Δs from the primal equation, as the reference loop takes it.
            ds[i] = -f * rz[i] - (ax2[i] + t * ax1[i]) + b[i] * t;
        }
        self.dkappa = -(dkappa + self.kappa * t) / self.tau;
    }

    /// The largest step along the direction keeping `s, z, τ, κ` positive.
    fn max_step(&self) -> f64 {
        let len = self.len;
        let mut a = orthant_step(
            &self.s[..len],
            &self.z[..len],
            &self.ds[..len],
            &self.dz[..len],
        );
        if self.dtau < 0.0 {
            a = a.min(-self.tau / self.dtau);
        }
        if self.dkappa < 0.0 {
            a = a.min(-self.kappa / self.dkappa);
        }
        a
    }

    /// The measures at the current point (and `r_x`, `r_z`, `A x + s`), and the
    /// certificate's inputs `(b'z, ‖Aᵀz‖∞, q'x, ‖A x + s‖∞)`.
    fn measures(&mut self) -> (Measures, [f64; 4]) {
        let len = self.len;
        let mut atz = [0.0; N];
        // ‖A x‖∞, ‖r_z‖∞ and ‖A x + s‖∞: running maxima `|v| > m ? |v| : m`, which is
        // `f64::max(m, |v|)` (NaN ignored, and no −0 after `abs`) and MAXPD / MAXSD; two
        // rows at a time in the lanes of an `F2`, the lanes' maxima joined at the end (a
        // maximum does not depend on the order)
        let bigger = |m: f64, v: f64| {
            let v = v.abs();
            if v > m { v } else { m }
        };
        let (mut n_ax, mut n_rz, mut n_ax_s) = (0.0, 0.0, 0.0);
        rows_t_acc::<N, false>(&self.cols2, self.z.iter().copied(), &mut atz);
        let (s, b) = (&self.s[..len], &self.b[..len]);
        let (ax_s, rz) = (&mut self.ax_s[..len], &mut self.rz[..len]);
        rows_dot_pairs(&self.pairs, &self.rows, &self.x, ax_s, |a, v| *a = v);
        let (zero, tau) = (F2::splat(0.0), F2::splat(self.tau));
        let (mut m_ax, mut m_ax_s, mut m_rz) = (zero, zero, zero);
        let pair = |v: &[f64], i: usize| F2::new(v[i], v[i + 1]);
        for i in (0..len - len % 2).step_by(2) {
            let ax = pair(ax_s, i);
            m_ax = F2::gt_max(F2::abs(ax), m_ax);
            let axs = ax + pair(s, i);
            m_ax_s = F2::gt_max(F2::abs(axs), m_ax_s);
            let r = axs - pair(b, i) * tau;
            m_rz = F2::gt_max(F2::abs(r), m_rz);
            [ax_s[i], ax_s[i + 1]] = axs.lanes();
            [rz[i], rz[i + 1]] = r.lanes();
        }
        for (m, lanes) in [(&mut n_ax, m_ax), (&mut n_ax_s, m_ax_s), (&mut n_rz, m_rz)] {
            let [u, v] = lanes.lanes();
            *m = bigger(bigger(*m, u), v);
        }
        if len % 2 == 1 {
            let i = len - 1;
            let ax = ax_s[i];
            n_ax = bigger(n_ax, ax);
            ax_s[i] = ax + s[i];
            n_ax_s = bigger(n_ax_s, ax_s[i]);
            rz[i] = ax_s[i] - b[i] * self.tau;
            n_rz = bigger(n_rz, rz[i]);
        }
        for p in 0..N {
            self.rx[p] = atz[p] + self.q[p] * self.tau;
        }
        let parts = Parts {
            tau: self.tau,
            kappa: self.kappa,
            qx: row_dot(&self.q, &self.x),
            bz: dot(&self.b, &self.z),
            sz: dot(&self.s, &self.z),
            n_rx: norm_inf(&self.rx),
            n_rz,
            n_atz: norm_inf(&atz),
            n_ax,
            n_s: norm_inf(&self.s),
            n_b: self.n_b,
            n_q: self.n_q,
            degree: self.len,
        };
        let cert = [parts.bz, parts.n_atz, parts.qx, n_ax_s];
        (Measures::new(&parts), cert)
    }

    /// `D = z ./ s` and the predictor's `d_s = s ∘ z` at the current point, and whether it
    /// is inside the orthant.
    fn rescale(&mut self) {
        let mut inside = true;
        for i in 0..self.len {
            let (s, z) = (self.s[i], self.z[i]);
            inside &= s > 0.0 && z > 0.0;
            self.d[i] = z / s;
            self.d_s[i] = s * z;
        }
        self.inside = inside;
    }

    /// The step `s += α Δs`, `z += α Δz`, and [`Lean::rescale`] at the new point, in one
    /// pass.
    fn advance(&mut self, alpha: f64) {
        let len = self.len;
        let (sv, zv, d, d_s) = (
            &mut self.s[..len],
            &mut self.z[..len],
            &mut self.d[..len],
            &mut self.d_s[..len],
        );
        let (ds, dz) = (&self.ds[..len], &self.dz[..len]);
        let mut inside = true;
        for i in 0..len {
            let s = sv[i] + alpha * ds[i];
            let z = zv[i] + alpha * dz[i];
            (sv[i], zv[i]) = (s, z);
            inside &= s > 0.0 && z > 0.0;
            d[i] = z / s;
            d_s[i] = s * z;
        }
        self.inside = inside;
    }

    /// The starting point of the reference loop: the least-squares `s` of `A x + s = b` and
    /// `z` of `Aᵀz + q = 0` (the solves with `D = I`), each shifted into the orthant; false
    /// if `AᵀA` is singular to working precision.
    fn initial_point(&mut self, static_reg: f64) -> bool {
        self.d.fill(1.0);
        if self.factor(static_reg) > 0 {
            return false;
        }
        self.refine = false;
        self.r2.copy_from_slice(&self.b);
        self.solve([0.0; N], Out::Newton);
        self.x = self.x2;
        for i in 0..self.len {
            self.s[i] = -self.z2[i];
        }
        shift_into_orthant(&mut self.s);
        self.r2.fill(0.0);
        self.solve(self.q.map(|v| -v), Out::Newton);
        self.z.copy_from_slice(&self.z2);
        shift_into_orthant(&mut self.z);
        self.tau = 1.0;
        self.kappa = 1.0;
        true
    }
}

/// The factor of [`Lean::factor`], borrowed: `x ← M⁻¹ x` by [`Factor::solve`].
struct Factor<'a, const N: usize> {
    l: &'a [[f64; N]; N],
    dd: &'a [f64; N],
    sc: &'a [f64; N],
}

impl<const N: usize> Factor<'_, N> {
    fn solve(&self, x: &mut [f64; N]) {
        for i in 0..N {
            x[i] *= self.sc[i];
        }
        for i in 0..N {
            let mut v = x[i];
            for k in 0..i {
                v -= self.l[i][k] * x[k];
            }
            x[i] = v;
        }
        for i in 0..N {
            x[i] /= self.dd[i];
        }
        for i in (0..N).rev() {
            let mut v = x[i];
            for k in i + 1..N {
                v -= self.l[k][i] * x[k];
            }
            x[i] = v;
        }
        for i in 0..N {
            x[i] *= self.sc[i];
        }
    }
}

/// The largest `α` with `s + α Δs ≥ 0` and `z + α Δz ≥ 0` (∞ if no entry decreases).
#[inline(always)]
fn orthant_step(s: &[f64], z: &[f64], ds: &[f64], dz: &[f64]) -> f64 {
    let len = s.len();
    // The ratios `−s_i / Δs_i` of the entries with `Δs_i < 0` (and of `z`) are never NaN
    // and never −0 (`s, z > 0`), so their least is one value whatever the order: two
    // entries at a time in the lanes of an `F2`, without branches.
    let (inf, zero) = (F2::splat(f64::INFINITY), F2::splat(0.0));
    let mut a2 = inf;
    let pair = |v: &[f64]| F2::new(v[0], v[1]);
    for ((s2, z2), (ds2, dz2)) in s
        .chunks_exact(2)
        .zip(z.chunks_exact(2))
        .zip(ds.chunks_exact(2).zip(dz.chunks_exact(2)))
    {
        let (s2, z2, ds2, dz2) = (pair(s2), pair(z2), pair(ds2), pair(dz2));
        let rs = F2::sel_lt(ds2, zero, F2::neg(s2) / ds2, inf);
        a2 = F2::lt_min(rs, a2);
        let rz = F2::sel_lt(dz2, zero, F2::neg(z2) / dz2, inf);
        a2 = F2::lt_min(rz, a2);
    }
    let [a0, a1] = a2.lanes();
    let mut a = if a1 < a0 { a1 } else { a0 };
    if len % 2 == 1 {
        let i = len - 1;
        for r in [(ds[i], s[i]), (dz[i], z[i])]
            .into_iter()
            .filter(|&(d, _)| d < 0.0)
            .map(|(d, v)| -v / d)
        {
            if r < a {
                a = r;
            }
        }
    }
    a
}

/// `out[i] ← op(out[i], A[i] · x)` for each row `i`, each sum [`row_dot`]'s: the rows of a
/// pair in the two lanes of an `F2` (`pairs`), an odd last row (`rows`' last) alone.
#[inline(always)]
fn rows_dot_pairs<const N: usize>(
    pairs: &[[F2; N]],
    rows: &[[f64; N]],
    x: &[f64; N],
    out: &mut [f64],
    op: impl Fn(&mut f64, f64),
) {
    let xs = x.map(F2::splat);
    let mut chunks = out.chunks_exact_mut(2);
    for (pr, o) in pairs.iter().zip(&mut chunks) {
        let mut s = F2::splat(0.0);
        for p in 0..N {
            s = s + pr[p] * xs[p];
        }
        let [u, v] = s.lanes();
        op(&mut o[0], u);
        op(&mut o[1], v);
    }
    if let ([o], Some(r)) = (chunks.into_remainder(), rows.last()) {
        op(o, row_dot(r, x));
    }
}

/// `acc ← acc ± Σ_i t_i A[i]` in row order (`SUB` subtracts), each entry's sum its own: the
/// entries two at a time in the lanes of an `F2` (`cols2`: each row's columns in pairs,
/// an odd last one beside a 0).
#[inline(always)]
fn rows_t_acc<const N: usize, const SUB: bool>(
    cols2: &[[F2; N]],
    t: impl Iterator<Item = f64>,
    acc: &mut [f64; N],
) {
    let h = N.div_ceil(2);
    let mut a2 = [F2::splat(0.0); N];
    for k in 0..h {
        a2[k] = F2::new(acc[2 * k], if 2 * k + 1 < N { acc[2 * k + 1] } else { 0.0 });
    }
    for (r, ti) in cols2.iter().zip(t) {
        let tt = F2::splat(ti);
        for k in 0..h {
            let y = tt * r[k];
            a2[k] = if SUB { a2[k] - y } else { a2[k] + y };
        }
    }
    for k in 0..h {
        let [u, v] = a2[k].lanes();
        acc[2 * k] = u;
        if 2 * k + 1 < N {
            acc[2 * k + 1] = v;
        }
    }
}

/// The upper triangle (`q ≥ p`) of `M = Aᵀ D A`, each entry summed in row order
/// (`m[p][q] += (d_i A[i][p]) A[i][q]`); two entries of a row of `M` at a time in the lanes of
/// an `F2` (from the even column at or left of `p`; `cols2` as in [`rows_t_acc`]). Below the
/// diagonal: partial, not read.
#[inline(always)]
fn gram_upper<const N: usize>(rows: &[[f64; N]], cols2: &[[F2; N]], d: &[f64]) -> [[f64; N]; N] {
    let h = N.div_ceil(2);
    let mut m2 = [[F2::splat(0.0); N]; N];
    for ((r, r2), &d) in rows.iter().zip(cols2).zip(d) {
        for p in 0..N {
            let tt = F2::splat(d * r[p]);
            for k in p / 2..h {
                m2[p][k] = m2[p][k] + tt * r2[k];
            }
        }
    }
    let mut m = [[0.0; N]; N];
    for p in 0..N {
        for k in p / 2..h {
            let [u, v] = m2[p][k].lanes();
            m[p][2 * k] = u;
            if 2 * k + 1 < N {
                m[p][2 * k + 1] = v;
            }
        }
    }
    m
}

/// `S = diag(M)^{-1/2}`: `1/√M_pp` where `0 < M_pp < ∞` (false for NaN), 1 elsewhere; two
/// entries at a time in the lanes of an `F2` (√ and ÷ correctly rounded, as in `f64`).
#[inline(always)]
fn diag_scaling<const N: usize>(m: &[[f64; N]; N]) -> [f64; N] {
    let (one, zero, inf) = (F2::splat(1.0), F2::splat(0.0), F2::splat(f64::INFINITY));
    let mut sc = [1.0; N];
    for k in 0..N.div_ceil(2) {
        let (p, q) = (2 * k, (2 * k + 1).min(N - 1));
        let d = F2::new(m[p][p], m[q][q]);
        let r = F2::sel_gt(d, zero, F2::sel_lt(d, inf, one / F2::sqrt(d), one), one);
        [sc[p], sc[q]] = r.lanes();
    }
    sc
}

/// The orders up to which `M` is formed from each row's products ([`gram_terms`]): their
/// `N(N+1)/2 ≤ 21` sums fit in the registers, where [`gram_upper`] spills (6: the thesis LP).
const TERMS_MAX_N: usize = 6;

/// The number of `F2`s holding one row's `N(N+1)/2` products.
const fn terms_len<const N: usize>() -> usize {
    (N * (N + 1) / 2).div_ceil(2)
}

/// Row `r`'s products `r[p] r[q]`, `q ≥ p`, in the order of `M`'s upper triangle by rows,
/// two to an `F2` (an odd last beside a 0).
fn row_terms<const N: usize>(r: &[f64; N], out: &mut [F2]) {
    let mut flat = [0.0; 22];
    let mut k = 0;
    for p in 0..N {
        for q in p..N {
            flat[k] = r[p] * r[q];
            k += 1;
        }
    }
    for (o, pair) in out.iter_mut().zip(flat.chunks_exact(2)) {
        *o = F2::new(pair[0], pair[1]);
    }
}

/// The upper triangle of `M = Aᵀ D A` from the rows' products ([`row_terms`]):
/// `m[p][q] = Σ_i d_i (A[i][p] A[i][q])`, each sum in row order, all of them at once in the
/// lanes of `terms_len::<N>()` `F2`s (`N ≤ TERMS_MAX_N`). Below the diagonal: 0, not read.
#[inline(always)]
fn gram_terms<const N: usize>(terms: &[F2], d: &[f64]) -> [[f64; N]; N] {
    let t = terms_len::<N>();
    let mut acc = [F2::splat(0.0); 11];
    for (row, &di) in terms.chunks_exact(t).zip(d) {
        let dd = F2::splat(di);
        for k in 0..t {
            acc[k] = acc[k] + dd * row[k];
        }
    }
    let mut flat = [0.0; 22];
    for k in 0..t {
        let [u, v] = acc[k].lanes();
        flat[2 * k] = u;
        flat[2 * k + 1] = v;
    }
    let mut m = [[0.0; N]; N];
    let mut k = 0;
    for p in 0..N {
        for q in p..N {
            m[p][q] = flat[k];
            k += 1;
        }
    }
    m
}

#[inline(always)]
fn row_dot<const N: usize>(r: &[f64; N], x: &[f64; N]) -> f64 {
    let mut s = 0.0;
    for p in 0..N {
        s += r[p] * x[p];
    }
    s
}

impl<const N: usize> LeanPass for Lean<N> {
    fn load(&mut self, a: &[f64], q: &[f64], b: &[f64]) {
        let len = self.len;
        for (i, r) in self.rows.iter_mut().enumerate() {
            for p in 0..N {
                r[p] = a[i + p * len];
            }
        }
        // the other two layouts from the rows
        for (r2, r) in self.cols2.iter_mut().zip(&self.rows) {
            for k in 0..N.div_ceil(2) {
                let hi = if 2 * k + 1 < N { r[2 * k + 1] } else { 0.0 };
                r2[k] = F2::new(r[2 * k], hi);
            }
        }
        for (pr, r) in self.pairs.iter_mut().zip(self.rows.chunks_exact(2)) {
            for p in 0..N {
                pr[p] = F2::new(r[0][p], r[1][p]);
            }
        }
        if N <= TERMS_MAX_N {
            let t = terms_len::<N>();
            for (out, r) in self.terms.chunks_exact_mut(t).zip(&self.rows) {
                row_terms(r, out);
            }
        }
        self.q.copy_from_slice(q);
        self.b.copy_from_slice(b);
        self.n_b = norm_inf(b);
        self.n_q = norm_inf(q);
    }

    fn run(&mut self, st: &Settings, warm: Option<&Point>) -> Option<(Status, Info)> {
        match warm {
            Some(w) => {
                self.x.copy_from_slice(&w.x);
                self.s.copy_from_slice(&w.s);
                self.z.copy_from_slice(&w.z);
                self.tau = w.tau;
                self.kappa = w.kappa;
                recentre_warm(&mut self.s);
                recentre_warm(&mut self.z);
            }
            None => {
                if !self.initial_point(st.static_reg) {
                    return None;
                }
            }
        }
        self.rescale();
        let mut info = Info {
            kkt: Some(NewtonSystem::LeanLp),
            ..Info::default()
        };
        let mut small_steps = 0;
        let mut mu0 = f64::INFINITY;
        for iter in 0..=st.max_iter.min(LEAN_MAX_ITER) {
            let (m, [bz, n_atz, qx, n_ax_s]) = self.measures();
            m.record(iter, &mut info);
            if !m.finite() {
                return None;
            }
            if m.converged(st) {
                return Some((Status::Optimal, info));
            }
            if let Some(status) = certificate(bz, n_atz, qx, n_ax_s, st.tol_infeas) {
                return Some((status, info));
            }
            if iter == st.max_iter.min(LEAN_MAX_ITER) {
                return None;
            }
            // (`D` and `d_s` at this point: the last `advance` or the start's `rescale`)
            if !self.inside {
                return None;
            }
            // A pivot replaced: `M` singular to working precision (`A` without full column
            // rank, an iterate at the edge): the kernel's regularised and refined solves.
            if self.factor(st.static_reg) > 0 {
                return None;
            }
            if iter == 0 {
                mu0 = m.mu;
            }
            self.refine = m.merit() <= REFINE_BELOW || m.mu <= REFINE_BELOW * mu0;
            // Constant system K [x1; z1] = [−q; b].
            self.r2.copy_from_slice(&self.b);
            self.solve(self.q.map(|v| -v), Out::Constant);
            self.den = row_dot(&self.q, &self.x1) + dot(&self.b, &self.z1) - self.kappa / self.tau;
            // Predictor: d_s = s∘z (set with `D`), d_κ = τκ.
            let tk = self.tau * self.kappa;
            self.newton(1.0, m.rtau, tk);
            let a_aff = self.max_step().min(1.0);
            let sigma = (1.0 - a_aff).powi(3);
            // Corrector: d_s = s∘z + Δs_a∘Δz_a − σμ, d_κ = τκ + Δτ_a Δκ_a − σμ.
            let smu = sigma * m.mu;
            for ((o, &ds), &dz) in self.d_s.iter_mut().zip(&self.ds).zip(&self.dz) {
                *o += ds * dz - smu;
            }
            let dk = tk + self.dtau * self.dkappa - smu;
            self.newton(1.0 - sigma, (1.0 - sigma) * m.rtau, dk);
            let alpha = (step_fraction(st.gamma, sigma, true) * self.max_step()).min(1.0);
            if !alpha.is_finite() || !self.dtau.is_finite() {
                return None;
            }
            for p in 0..N {
                self.x[p] += alpha * self.dx[p];
            }
            self.advance(alpha);
            self.tau += alpha * self.dtau;
            self.kappa += alpha * self.dkappa;
            info.step = (alpha, alpha);
            small_steps = if alpha < 1e-8 { small_steps + 1 } else { 0 };
            if small_steps >= 5 {
                return None;
            }
        }
        None
    }

    fn point(&self) -> Point {
        Point {
            x: self.x.to_vec(),
            s: self.s.clone(),
            z: self.z.clone(),
            tau: self.tau,
            kappa: self.kappa,
        }
    }
}

/// `Kernel::shift_into_cone` on the orthant.
fn shift_into_orthant(v: &mut [f64]) {
    let min = v.iter().fold(f64::INFINITY, |a, &x| a.min(x));
    if let Some(t) = into_cone_shift(min, norm_inf(v)) {
        v.iter_mut().for_each(|x| *x += t);
    }
}

/// `Kernel::recentre_warm` on the orthant: a warm start's `s` or `z` moved into the interior.
fn recentre_warm(v: &mut [f64]) {
    let min = v.iter().fold(f64::INFINITY, |a, &x| a.min(x));
    if let Some(t) = warm_shift(min, norm_inf(v)) {
        v.iter_mut().for_each(|x| *x += t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic values in (−1, 1), with exact zeros and a few large and tiny ones.
    fn values(seed: u64, len: usize) -> Vec<f64> {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (0..len)
            .map(|i| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
                match i % 7 {
                    3 => 0.0,
                    5 => u * 1e12,
                    6 => u * 1e-12,
                    _ => u,
                }
            })
            .collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The lane loops against the per-row loops they replaced (session 8's lean pass), to
    /// the bit: `A x` by row pairs, `Aᵀ(t ∘ ·)` and `M = AᵀDA` by column pairs, for odd and
    /// even orders and row counts.
    fn lanes_match<const N: usize>(len: usize, seed: u64) {
        let a = values(seed, len * N);
        let rows: Vec<[f64; N]> = (0..len)
            .map(|i| std::array::from_fn(|p| a[i * N + p]))
            .collect();
        let mut lean = Lean::<N>::new(len);
        // `load` takes A column-major
        let col_major: Vec<f64> = (0..N * len).map(|k| rows[k % len][k / len]).collect();
        lean.load(&col_major, &[0.0; N], &vec![0.0; len]);
        let x: [f64; N] = std::array::from_fn(|p| values(seed + 1, N)[p]);
        let t: Vec<f64> = values(seed + 2, len).iter().map(|v| v.abs()).collect();

        let mut ax = vec![0.0; len];
        rows_dot_pairs(&lean.pairs, &lean.rows, &x, &mut ax, |o, v| *o = v);
        let want: Vec<f64> = rows.iter().map(|r| row_dot(r, &x)).collect();
        assert_eq!(bits(&ax), bits(&want), "A x, N = {N}, {len} rows");

        for sub in [false, true] {
            let mut acc = x;
            if sub {
                rows_t_acc::<N, true>(&lean.cols2, t.iter().copied(), &mut acc);
            } else {
                rows_t_acc::<N, false>(&lean.cols2, t.iter().copied(), &mut acc);
            }
            let mut want = x;
            for (r, &ti) in rows.iter().zip(&t) {
                for p in 0..N {
                    if sub {
                        want[p] -= ti * r[p];
                    } else {
                        want[p] += ti * r[p];
                    }
                }
            }
            assert_eq!(
                bits(&acc),
                bits(&want),
                "Aᵀ t, N = {N}, {len} rows, sub {sub}"
            );
        }

        let m = gram_upper(&lean.rows, &lean.cols2, &t);
        let mut want = [[0.0; N]; N];
        for (r, &d) in rows.iter().zip(&t) {
            for p in 0..N {
                let tp = d * r[p];
                for q in p..N {
                    want[p][q] += tp * r[q];
                }
            }
        }
        for p in 0..N {
            assert_eq!(
                bits(&m[p][p..]),
                bits(&want[p][p..]),
                "M row {p}, N = {N}, {len} rows"
            );
        }

        // the small orders' M from the rows' products, against Σ_i d_i (A[i][p] A[i][q])
        if N <= TERMS_MAX_N {
            let m = gram_terms::<N>(&lean.terms, &t);
            let mut want = [[0.0; N]; N];
            for (r, &d) in rows.iter().zip(&t) {
                for p in 0..N {
                    for q in p..N {
                        want[p][q] += d * (r[p] * r[q]);
                    }
                }
            }
            for p in 0..N {
                assert_eq!(
                    bits(&m[p][p..]),
                    bits(&want[p][p..]),
                    "M by products, row {p}, N = {N}, {len} rows"
                );
            }
        }
    }

    #[test]
    fn lane_row_loops_give_the_per_row_bits() {
        for len in [1, 2, 7, 20] {
            lanes_match::<1>(len, 1);
            lanes_match::<2>(len, 5);
            lanes_match::<5>(len, 2);
            lanes_match::<6>(len, 3);
            lanes_match::<18>(len, 4);
        }
    }

    /// `factor` against the scalar left-looking `LDLᵀ` of session 9 on the same `M`, to the
    /// bit: `L`, `D`, `S` and the count of replaced pivots (a zero column makes one).
    fn factor_matches<const N: usize>(len: usize, seed: u64, zero_col: bool) {
        let mut a = values(seed, len * N);
        if zero_col {
            (0..len).for_each(|i| a[i * N + N / 2] = 0.0);
        }
        let col_major: Vec<f64> = (0..N * len).map(|k| a[(k % len) * N + k / len]).collect();
        let mut lean = Lean::<N>::new(len);
        lean.load(&col_major, &[0.0; N], &vec![0.0; len]);
        lean.d = values(seed + 1, len)
            .iter()
            .map(|v| v.abs() + 0.1)
            .collect();
        let count = lean.factor(1e-13);
        let m = if N <= TERMS_MAX_N {
            gram_terms::<N>(&lean.terms, &lean.d)
        } else {
            gram_upper(&lean.rows, &lean.cols2, &lean.d)
        };
        let sc = diag_scaling(&m);
        let (mut l, mut dd, mut want_count) = ([[0.0; N]; N], [0.0; N], 0);
        for j in 0..N {
            let mut d = m[j][j] * sc[j] * sc[j] + 1e-13;
            for k in 0..j {
                d -= l[j][k] * l[j][k] * dd[k];
            }
            if d.is_nan() || d <= EPS {
                d = DELTA;
                want_count += 1;
            }
            dd[j] = d;
            for i in j + 1..N {
                let mut v = m[j][i] * sc[i] * sc[j];
                for k in 0..j {
                    v -= l[i][k] * l[j][k] * dd[k];
                }
                l[i][j] = v / d;
            }
        }
        assert_eq!(count, want_count, "N = {N}");
        assert_eq!(bits(&lean.sc), bits(&sc), "S, N = {N}");
        assert_eq!(bits(&lean.dd), bits(&dd), "D, N = {N}");
        for i in 0..N {
            assert_eq!(
                bits(&lean.l[i][..i]),
                bits(&l[i][..i]),
                "L row {i}, N = {N}"
            );
        }
    }

    /// The measures' residual pass (rows two at a time, running maxima in lanes) against
    /// the per-row loop: `r_z`, `A x + s`, the primal residual and `‖A x + s‖∞` to the bit,
    /// odd and even row counts, a NaN row among them.
    fn measures_match<const N: usize>(len: usize, seed: u64, nan_row: Option<usize>) {
        let a = values(seed, len * N);
        let col_major: Vec<f64> = (0..N * len).map(|k| a[(k % len) * N + k / len]).collect();
        let mut lean = Lean::<N>::new(len);
        let b = values(seed + 1, len);
        lean.load(&col_major, &values(seed + 2, N), &b);
        lean.x = std::array::from_fn(|p| values(seed + 3, N)[p]);
        lean.s = values(seed + 4, len).iter().map(|v| v.abs()).collect();
        lean.z = values(seed + 5, len).iter().map(|v| v.abs()).collect();
        if let Some(i) = nan_row {
            lean.s[i] = f64::NAN;
        }
        lean.tau = 0.75;
        let (m, cert) = lean.measures();
        let (mut n_ax, mut n_ax_s, mut n_rz) = (0.0f64, 0.0f64, 0.0f64);
        let mut rz = vec![0.0; len];
        let mut ax_s = vec![0.0; len];
        for i in 0..len {
            let ax = row_dot(&lean.rows[i], &lean.x);
            n_ax = n_ax.max(ax.abs());
            ax_s[i] = ax + lean.s[i];
            n_ax_s = n_ax_s.max(ax_s[i].abs());
            rz[i] = ax_s[i] - b[i] * 0.75;
            n_rz = n_rz.max(rz[i].abs());
        }
        let n_s = norm_inf(&lean.s);
        let pres = n_rz / (0.75 * (1.0 + norm_inf(&b)) + n_ax + n_s);
        let what = format!("N = {N}, {len} rows, NaN at {nan_row:?}");
        assert_eq!(bits(&lean.rz), bits(&rz), "r_z, {what}");
        assert_eq!(bits(&lean.ax_s), bits(&ax_s), "A x + s, {what}");
        assert_eq!(m.pres.to_bits(), pres.to_bits(), "primal residual, {what}");
        assert_eq!(cert[3].to_bits(), n_ax_s.to_bits(), "‖A x + s‖, {what}");
    }

    #[test]
    fn measures_are_the_per_row_ones() {
        for len in [1, 2, 7, 20] {
            measures_match::<3>(len, 21, None);
            measures_match::<6>(len, 22, None);
            measures_match::<6>(len, 23, Some(len / 2));
        }
    }

    #[test]
    fn factor_is_the_scalar_ldlt() {
        for (len, zero_col) in [(9, false), (20, false), (20, true)] {
            factor_matches::<1>(len, 11, zero_col);
            factor_matches::<2>(len, 12, zero_col);
            factor_matches::<5>(len, 13, zero_col);
            factor_matches::<6>(len, 14, zero_col);
            factor_matches::<7>(len, 15, zero_col);
            factor_matches::<12>(len, 16, zero_col);
        }
    }

    #[test]
    fn diagonal_scaling_is_the_scalar_ones() {
        // against `if 0 < d < ∞ { 1/√d } else { 1 }`, to the bit, at the edges (0, −0, a
        // negative, ∞, NaN, the smallest subnormal, the largest finite) and odd and even N
        let special = [
            0.0,
            -0.0,
            -2.5,
            f64::INFINITY,
            f64::NAN,
            f64::from_bits(1),
            f64::MAX,
            2.0,
            1e-300,
        ];
        fn check<const N: usize>(diag: &[f64]) {
            let mut m = [[0.0; N]; N];
            for p in 0..N {
                m[p][p] = diag[p % diag.len()];
            }
            let sc = diag_scaling(&m);
            for p in 0..N {
                let d = m[p][p];
                let want = if d > 0.0 && d < f64::INFINITY {
                    1.0 / d.sqrt()
                } else {
                    1.0
                };
                assert_eq!(sc[p].to_bits(), want.to_bits(), "N = {N}, d = {d:e}");
            }
        }
        for shift in 0..special.len() {
            let d: Vec<f64> = (0..special.len())
                .map(|i| special[(i + shift) % special.len()])
                .collect();
            check::<1>(&d);
            check::<5>(&d);
            check::<6>(&d);
            check::<9>(&d);
        }
    }

    #[test]
    fn lane_step_is_the_first_blocking_ratio() {
        // against the branchy loop it replaced, to the bit; rows where neither direction
        // decreases give ∞; the blocking entry placed at every row in turn (either lane of
        // a pair, or the odd last row), in `s` and in `z`
        let reference = |s: &[f64], z: &[f64], ds: &[f64], dz: &[f64]| {
            let mut want = f64::INFINITY;
            for i in 0..s.len() {
                for (d, v) in [(ds[i], s[i]), (dz[i], z[i])] {
                    if d < 0.0 && -v / d < want {
                        want = -v / d;
                    }
                }
            }
            want
        };
        for len in [1, 2, 5, 20] {
            let s: Vec<f64> = values(7, len).iter().map(|v| v.abs() + 1e-3).collect();
            let z: Vec<f64> = values(8, len).iter().map(|v| v.abs() + 1e-3).collect();
            let (ds, dz) = (values(9, len), values(10, len));
            for k in 0..=2 * len {
                let (mut ds, mut dz) = (ds.clone(), dz.clone());
                match k {
                    k if k < len => ds[k] = -1e9,
                    k if k < 2 * len => dz[k - len] = -1e9,
                    _ => {}
                }
                let want = reference(&s, &z, &ds, &dz);
                let got = orthant_step(&s, &z, &ds, &dz);
                assert_eq!(got.to_bits(), want.to_bits(), "{len} rows, case {k}");
            }
            let none = vec![1.0; len];
            assert_eq!(orthant_step(&s, &z, &none, &none), f64::INFINITY);
        }
    }
}
