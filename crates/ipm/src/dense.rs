//! Hand-written kernels for the small dense matrices of the grasp problems (3×3 and 4×4
//! friction blocks, Schur complements of order 6-16), where faer's fixed cost per call
//! (about a microsecond, `notes/faer-small-matrix-costs.md`) exceeds the arithmetic. All
//! matrices are column-major slices; nothing here allocates. Larger matrices go to faer.

use crate::lanes::{F2, Lane};

/// Order up to which the hand-written kernels are used instead of faer.
pub(crate) const SMALL: usize = 12;

/// `c = a b` for `n × n` matrices.
pub(crate) fn matmul(a: &[f64], b: &[f64], c: &mut [f64], n: usize) {
    for j in 0..n {
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += a[i + k * n] * b[k + j * n];
            }
            c[i + j * n] = s;
        }
    }
}

/// `c = aᵀ b`.
pub(crate) fn matmul_tn(a: &[f64], b: &[f64], c: &mut [f64], n: usize) {
    for j in 0..n {
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += a[k + i * n] * b[k + j * n];
            }
            c[i + j * n] = s;
        }
    }
}

/// `c = a bᵀ`.
pub(crate) fn matmul_nt(a: &[f64], b: &[f64], c: &mut [f64], n: usize) {
    for j in 0..n {
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += a[i + k * n] * b[j + k * n];
            }
            c[i + j * n] = s;
        }
    }
}

/// Cholesky `a = L Lᵀ` in place (lower triangle; the strict upper triangle is zeroed).
/// Returns false when a pivot is not positive.
pub(crate) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[j + j * n] = d;
        for i in j + 1..n {
            let mut s = a[i + j * n];
            for k in 0..j {
                s -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = s / d;
        }
        for i in 0..j {
            a[i + j * n] = 0.0;
        }
    }
    true
}

/// Unpivoted `LDLᵀ` in place with dynamic regularisation: a pivot whose sign differs from
/// `sign(i)` or whose magnitude is below `eps` becomes `sign(i) · delta`. `L` (unit) is stored
/// below the diagonal, `D` on it (the strict upper triangle is left as it was). Right-looking,
/// column by column, so every inner loop runs over a contiguous column. Returns the number of
/// replaced pivots. Inlined, so that a caller's constant order picks its body.
#[inline]
pub(crate) fn ldlt(
    a: &mut [f64],
    n: usize,
    sign: impl Fn(usize) -> f64,
    eps: f64,
    delta: f64,
) -> usize {
    // The separable method factors one 3 × 3 or 4 × 4 block per contact and iteration: the
    // order as a constant lets the compiler unroll (3 × 3: 470 → 90 instructions); the same
    // operations, so the same bits.
    match n {
        3 => ldlt_lanes::<f64, 3>(a, sign, eps, delta),
        4 => ldlt_lanes::<f64, 4>(a, sign, eps, delta),
        _ => ldlt_body(a, n, sign, eps, delta),
    }
}

/// [`ldlt`] of order `N` in [`Lane`]s (`a` column-major `N × N`): one matrix or two side by
/// side, the operations of [`ldlt_body`] lane by lane (a pivot replaced and a zero
/// multiplier skipped per lane), so the same bits per matrix; the replaced pivots of all
/// lanes counted.
#[inline(always)]
pub(crate) fn ldlt_lanes<L: Lane, const N: usize>(
    a: &mut [L],
    sign: impl Fn(usize) -> f64,
    eps: f64,
    delta: f64,
) -> usize {
    let a = &mut a[..N * N];
    let mut count = 0;
    for j in 0..N {
        let (d, replaced) = L::pivot(a[j + j * N], sign(j), eps, delta);
        count += replaced;
        a[j + j * N] = d;
        let inv = L::splat(1.0) / d;
        for i in j + 1..N {
            a[i + j * N] = a[i + j * N] * inv;
        }
        // trailing update: column c (> j) loses L_cj · d · L_{·j} on and below its diagonal
        for c in j + 1..N {
            let f = a[c + j * N] * d;
            for i in c..N {
                a[i + c * N] = L::where_nonzero(f, a[i + c * N] - a[i + j * N] * f, a[i + c * N]);
            }
        }
    }
    count
}

#[inline(always)]
fn ldlt_body(a: &mut [f64], n: usize, sign: impl Fn(usize) -> f64, eps: f64, delta: f64) -> usize {
    let a = &mut a[..n * n];
    let mut count = 0;
    for j in 0..n {
        let (left, right) = a.split_at_mut((j + 1) * n);
        let colj = &mut left[j * n..];
        let mut d = colj[j];
        let sg = sign(j);
        if d.is_nan() || d * sg <= eps {
            d = sg * delta;
            count += 1;
        }
        colj[j] = d;
        let inv = 1.0 / d;
        for v in &mut colj[j + 1..] {
            *v *= inv;
        }
        let lj = &colj[j + 1..];
        // trailing update: column c (> j) loses L_cj · d · L_{·j} on and below its diagonal
        for (c, colc) in right.chunks_exact_mut(n).enumerate() {
            let c_abs = j + 1 + c;
            let f = lj[c] * d;
            if f != 0.0 {
                for (x, l) in colc[c_abs..].iter_mut().zip(&lj[c..]) {
                    *x -= l * f;
                }
            }
        }
    }
    count
}

/// `K += A_rᵀ diag(h) A_r` for the rows `rows` of a dense column-major `A` with `len` rows and
/// `n` columns, into the `dim × dim` matrix `K` (both triangles): per column `p`,
/// `t = h ∘ a_p` and then `K_qp += a_qᵀ t` for `q ≥ p` — contiguous loops over the rows
/// instead of a product per pair of entries (`h`, `t`: one entry per row of `rows`).
pub(crate) fn add_weighted_gram(
    a: &[f64],
    (len, n): (usize, usize),
    rows: std::ops::Range<usize>,
    h: &[f64],
    t: &mut [f64],
    K: &mut [f64],
    dim: usize,
) {
    for p in 0..n {
        let ap = &a[p * len..(p + 1) * len][rows.clone()];
        for ((ti, &v), &hi) in t.iter_mut().zip(ap).zip(h) {
            *ti = v * hi;
        }
        for q in p..n {
            let aq = &a[q * len..(q + 1) * len][rows.clone()];
            let m = crate::data::dot(aq, t);
            K[q + p * dim] += m;
            if q != p {
                K[p + q * dim] += m;
            }
        }
    }
}

/// Ruiz equilibration of the symmetric `dim × dim` matrix `K` (column-major) in place:
/// `K ← S K S` with `S = diag(s)` making every row's max-norm 1, in at most `passes` passes,
/// stopping when every factor of a pass is within `tol` of 1 (`f` is scratch of `dim`).
pub(crate) fn ruiz(
    K: &mut [f64],
    dim: usize,
    s: &mut [f64],
    f: &mut [f64],
    passes: usize,
    tol: f64,
) {
    s[..dim].fill(1.0);
    for _ in 0..passes {
        let mut done = true;
        for j in 0..dim {
            let mut r = 0.0f64;
            for v in &K[j * dim..(j + 1) * dim] {
                let a = v.abs();
                if a > r {
                    r = a;
                }
            }
            let fj = if r > 0.0 && r.is_finite() {
                1.0 / r.sqrt()
            } else {
                1.0
            };
            if (fj - 1.0).abs() > tol {
                done = false;
            }
            f[j] = fj;
            s[j] *= fj;
        }
        for j in 0..dim {
            let fj = f[j];
            for (v, fi) in K[j * dim..(j + 1) * dim].iter_mut().zip(f[..dim].iter()) {
                *v *= fi * fj;
            }
        }
        if done {
            break;
        }
    }
}

/// Solves `L D Lᵀ x = b` in place with the factor of [`ldlt`]. Inlined: where the caller
/// knows the order (the grouped kernel's per-contact blocks) the dispatch folds away.
#[inline]
pub(crate) fn ldlt_solve(f: &[f64], n: usize, x: &mut [f64]) {
    // The per-contact blocks of the separable method are 3 × 3 or 4 × 4 and solved many
    // times per iteration, the thesis' reduced problems are of order 6 and 10: fixed sizes
    // let the compiler unroll and drop the bounds checks (6 × 6: 800 → 200 instructions).
    match n {
        3 => return ldlt_solve_fixed::<3>(f, x),
        4 => return ldlt_solve_fixed::<4>(f, x),
        5 => return ldlt_solve_fixed::<5>(f, x),
        6 => return ldlt_solve_fixed::<6>(f, x),
        7 => return ldlt_solve_fixed::<7>(f, x),
        8 => return ldlt_solve_fixed::<8>(f, x),
        10 => return ldlt_solve_fixed::<10>(f, x),
        _ => {}
    }
    for j in 0..n {
        let xj = x[j];
        if xj != 0.0 {
            let col = &f[j * n + j + 1..(j + 1) * n];
            for (xi, l) in x[j + 1..n].iter_mut().zip(col) {
                *xi -= l * xj;
            }
        }
    }
    for j in 0..n {
        x[j] /= f[j + j * n];
    }
    for j in (0..n).rev() {
        let col = &f[j * n + j + 1..(j + 1) * n];
        let s: f64 = x[j + 1..n].iter().zip(col).map(|(xi, l)| xi * l).sum();
        x[j] -= s;
    }
}

/// [`ldlt_solve`] for a fixed order `N`.
#[inline]
fn ldlt_solve_fixed<const N: usize>(f: &[f64], x: &mut [f64]) {
    let x: &mut [f64; N] = (&mut x[..N]).try_into().expect("N entries");
    ldlt_solve_lanes(f, x);
}

/// [`ldlt_solve`] of order `N` in [`Lane`]s (`f` column-major `N × N`): one factor or two
/// side by side, the same bits per factor.
#[inline(always)]
pub(crate) fn ldlt_solve_lanes<L: Lane, const N: usize>(f: &[L], x: &mut [L; N]) {
    let f = &f[..N * N];
    for j in 0..N {
        let xj = x[j];
        for i in j + 1..N {
            x[i] = x[i] - f[i + j * N] * xj;
        }
    }
    for j in 0..N {
        x[j] = x[j] / f[j + j * N];
    }
    for j in (0..N).rev() {
        let mut s = L::splat(0.0);
        for i in j + 1..N {
            s = s + x[i] * f[i + j * N];
        }
        x[j] = x[j] - s;
    }
}

/// One-sided Jacobi SVD `b = U diag(σ) Vᵀ` of a square `n × n` matrix (Hestenes): rotations
/// orthogonalise the columns of `b`, which becomes `U diag(σ)`; `v` accumulates them. High
/// relative accuracy for tiny singular values, which the NT scaling of a block near its apex
/// needs. On return `b` holds `U`, `sigma` the singular values (unsorted). Returns false if
/// a singular value is zero or the sweeps did not converge. Public for the 6 × 6 SVD that
/// `grasp-model` reduces the grasp matrix to (one kernel, not two).
pub fn svd_jacobi(b: &mut [f64], v: &mut [f64], sigma: &mut [f64], n: usize) -> bool {
    // The grasp matrix' 6 × 6 and the friction blocks' 3 × 3 and 4 × 4: the order as a
    // constant lets the compiler unroll and drop the bounds checks; the same operations in
    // the same order, so the same bits.
    match n {
        3 => svd_jacobi_body(&mut b[..9], &mut v[..9], &mut sigma[..3], 3),
        4 => svd_jacobi_body(&mut b[..16], &mut v[..16], &mut sigma[..4], 4),
        6 => svd_jacobi_body(&mut b[..36], &mut v[..36], &mut sigma[..6], 6),
        _ => svd_jacobi_body(b, v, sigma, n),
    }
}

#[inline(always)]
fn svd_jacobi_body(b: &mut [f64], v: &mut [f64], sigma: &mut [f64], n: usize) -> bool {
    v.fill(0.0);
    for i in 0..n {
        v[i + i * n] = 1.0;
    }
    let mut converged = false;
    // Each column's `Σ_i b_ip²` (from 0, in row order), kept while the column is not rotated:
    // the same sum computed again would have the same bits (orders up to 32).
    const CACHED: usize = 32;
    let mut norm2 = [0.0f64; CACHED];
    let mut fresh = [false; CACHED];
    let cache = n <= CACHED;
    let col_norm2 = |b: &[f64], j: usize, norm2: &mut [f64; CACHED], fresh: &mut [bool; CACHED]| {
        if cache && fresh[j] {
            return norm2[j];
        }
        let mut a = 0.0;
        for i in 0..n {
            a += b[i + j * n] * b[i + j * n];
        }
        if cache {
            (norm2[j], fresh[j]) = (a, true);
        }
        a
    };
    for _sweep in 0..60 {
        let mut off = 0.0f64;
        for p in 0..n {
            for q in p + 1..n {
                let alpha = col_norm2(b, p, &mut norm2, &mut fresh);
                let beta = col_norm2(b, q, &mut norm2, &mut fresh);
                let mut gamma = 0.0;
                for i in 0..n {
                    gamma += b[i + p * n] * b[i + q * n];
                }
                if gamma == 0.0 {
                    continue;
                }
                let c0 = gamma.abs() / (alpha * beta).sqrt();
                off = off.max(c0);
                if c0 <= 1e-15 {
                    continue;
                }
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let t = if zeta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                if cache {
                    (fresh[p], fresh[q]) = (false, false);
                }
                for i in 0..n {
                    let (x, y) = (b[i + p * n], b[i + q * n]);
                    b[i + p * n] = c * x - s * y;
                    b[i + q * n] = s * x + c * y;
                    let (x, y) = (v[i + p * n], v[i + q * n]);
                    v[i + p * n] = c * x - s * y;
                    v[i + q * n] = s * x + c * y;
                }
            }
        }
        if off <= 1e-15 {
            converged = true;
            break;
        }
    }
    for j in 0..n {
        let nrm = (0..n)
            .map(|i| b[i + j * n] * b[i + j * n])
            .sum::<f64>()
            .sqrt();
        sigma[j] = nrm;
        if nrm.is_nan() || nrm <= 0.0 {
            return false;
        }
        for i in 0..n {
            b[i + j * n] /= nrm;
        }
    }
    converged
}

/// The SVD `W = U diag(σ) Vᵀ` of a wide `6 × n` matrix (`n ≥ 6`) through its QR
/// factorisation: Householder `Wᵀ = Q R` (`Q` is `n × n`, `R` is `6 × 6` upper triangular),
/// the one-sided Jacobi SVD ([`svd_jacobi`]) of the small `Rᵀ = U_R Σ V_Rᵀ`, and then
/// `W = Rᵀ Q₁ᵀ = U_R Σ (Q₁ V_R)ᵀ`: `U = U_R` and `V = Q [V_R 0; 0 I]` (its last `n − 6`
/// columns, the null space of `W`, are those of `Q`). About 5 k flops for the thesis' 6 × 12
/// `W`, where a general SVD (bidiagonalisation, implicit QR) costs ten times as many
/// instructions.
///
/// `wt` is `Wᵀ`, column-major `n × 6`, and is overwritten (the reflectors and `R`); `u`
/// receives `U` (column-major), `sigma` the singular values, nonincreasing, and `v` (column-
/// major, `n` rows) `V`'s first `v.len() / n` columns: 6 for the thin SVD, `n` for the full
/// one. False when `R` is singular or the sweeps do not converge. Public for `grasp-model`'s
/// grasp matrix, as [`svd_jacobi`].
pub fn wide_svd(
    wt: &mut [f64],
    n: usize,
    u: &mut [f64; 36],
    sigma: &mut [f64; 6],
    v: &mut [f64],
) -> bool {
    // Four point or soft-finger contacts (the thesis' grasps, every sweep vertex): the order
    // as a constant lets the compiler unroll; the same operations, so the same bits.
    match n {
        12 => wide_svd_body(wt, 12, u, sigma, v, true),
        16 => wide_svd_body(wt, 16, u, sigma, v, true),
        n => wide_svd_body(wt, n, u, sigma, v, n <= 16),
    }
}

/// [`wide_svd`]; `lanes`: `V`'s columns two at a time (`n ≤ 16`).
#[inline(always)]
fn wide_svd_body(
    a: &mut [f64],
    n: usize,
    u: &mut [f64; 36],
    sigma: &mut [f64; 6],
    v: &mut [f64],
    lanes: bool,
) -> bool {
    const K: usize = 6;
    let cols = v.len() / n.max(1);
    if n < K || a.len() != n * K || v.len() != n * cols || cols < K {
        return false;
    }
    // Reflector k (I − β v vᵀ) kept in a's column k below the diagonal with v_k = 1
    // implied, R on and above it.
    let mut beta = [0.0; K];
    for k in 0..K {
        let col = &a[k * n + k..(k + 1) * n];
        let norm = col.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            return false;
        }
        let x0 = col[0];
        let alpha = if x0 > 0.0 { -norm } else { norm };
        let v0 = x0 - alpha;
        // v = (x − α e₁) / v0, so that v₀ = 1; β = 2 / vᵀv = −v0 / α.
        for x in &mut a[k * n + k + 1..(k + 1) * n] {
            *x /= v0;
        }
        a[k * n + k] = alpha;
        beta[k] = -v0 / alpha;
        for j in k + 1..K {
            let (vk, aj) = {
                let (left, right) = a.split_at_mut(j * n);
                (&left[k * n + k + 1..(k + 1) * n], &mut right[k..n])
            };
            let t = beta[k] * (aj[0] + vk.iter().zip(&aj[1..]).map(|(v, x)| v * x).sum::<f64>());
            aj[0] -= t;
            for (x, v) in aj[1..].iter_mut().zip(vk) {
                *x -= t * v;
            }
        }
    }
    // B = Rᵀ (lower triangular), its SVD B = U_R Σ V_Rᵀ.
    let mut b = [0.0; K * K];
    for j in 0..K {
        for i in j..K {
            b[i + j * K] = a[j + i * n];
        }
    }
    let (mut vr, mut sig) = ([0.0; K * K], [0.0; K]);
    if !svd_jacobi(&mut b, &mut vr, &mut sig, K) {
        return false;
    }
    let mut order: [usize; K] = std::array::from_fn(|i| i);
    order.sort_by(|&x, &y| sig[y].total_cmp(&sig[x]));
    for c in 0..K {
        u[c * K..(c + 1) * K].copy_from_slice(&b[order[c] * K..(order[c] + 1) * K]);
        sigma[c] = sig[order[c]];
    }
    // V = H₀ H₁ … H₅ [V_R 0; 0 I] column by column ([`apply_reflectors`]). Short columns
    // (n ≤ 16: four point or soft-finger contacts) two at a time in the lanes of an F2, an
    // odd last one beside itself; the compiler's own vector code does better on long ones
    // (along the column), measured. The same operations per column either way.
    let initial = |c: usize, r: usize| match c {
        c if c < K => {
            if r < K {
                vr[r + order[c] * K]
            } else {
                0.0
            }
        }
        c => f64::from(u8::from(r == c)),
    };
    if lanes && n <= 16 {
        let mut x = [F2::splat(0.0); 16];
        let x = &mut x[..n];
        for c in (0..cols).step_by(2) {
            let d = (c + 1).min(cols - 1);
            for (r, xr) in x.iter_mut().enumerate() {
                *xr = F2::new(initial(c, r), initial(d, r));
            }
            apply_reflectors(x, a, &beta, n);
            for (r, xr) in x.iter().enumerate() {
                let [p, q] = xr.lanes();
                v[r + c * n] = p;
                if d > c {
                    v[r + d * n] = q;
                }
            }
        }
    } else {
        for (c, col) in v.chunks_exact_mut(n).enumerate() {
            for (r, y) in col.iter_mut().enumerate() {
                *y = initial(c, r);
            }
            apply_reflectors(col, a, &beta, n);
        }
    }
    true
}

/// `x ← H₀ H₁ … H₅ x` for the reflectors of [`wide_svd`] (`a`'s columns below the
/// diagonal, `v_k = 1` implied; `H_k = I − β_k v vᵀ`), `H₅` first: one column (`f64`) or
/// two side by side (`F2`), with the same operations.
#[inline(always)]
fn apply_reflectors<L: Lane>(x: &mut [L], a: &[f64], beta: &[f64; 6], n: usize) {
    for k in (0..6).rev() {
        let vk = &a[k * n + k + 1..(k + 1) * n];
        let (head, tail) = x[k..].split_first_mut().expect("k < n");
        // vᵀx from −0, as `Iterator::sum`
        let mut s = L::splat(-0.0);
        for (&v, y) in vk.iter().zip(tail.iter()) {
            s = s + L::splat(v) * *y;
        }
        let t = L::splat(beta[k]) * (*head + s);
        *head = *head - t;
        for (y, &v) in tail.iter_mut().zip(vk) {
            *y = *y - t * L::splat(v);
        }
    }
}

/// Smallest eigenvalue of a symmetric `n × n` matrix by cyclic Jacobi rotations; `a` is
/// destroyed.
pub(crate) fn min_eig_jacobi(a: &mut [f64], n: usize) -> f64 {
    if n == 1 {
        return a[0];
    }
    let scale = (0..n * n).fold(0.0f64, |m, k| m.max(a[k].abs()));
    if scale == 0.0 {
        return 0.0;
    }
    for _sweep in 0..50 {
        let mut off = 0.0f64;
        for p in 0..n {
            for q in p + 1..n {
                off = off.max(a[p + q * n].abs());
            }
        }
        if off <= 1e-17 * scale {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p + q * n];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let theta = (a[q + q * n] - a[p + p * n]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k + p * n], a[k + q * n]);
                    a[k + p * n] = c * akp - s * akq;
                    a[k + q * n] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p + k * n], a[q + k * n]);
                    a[p + k * n] = c * apk - s * aqk;
                    a[q + k * n] = s * apk + c * aqk;
                }
            }
        }
    }
    (0..n).fold(f64::INFINITY, |m, i| m.min(a[i + i * n]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wide SVD is an SVD (`W = U Σ Vᵀ`, `U` and `V` orthogonal, `σ` nonincreasing, `W`'s
    /// null space in `V`'s last columns), and `V`'s columns two at a time in lanes have the
    /// bits of one column at a time; a zero column of `Wᵀ` is refused.
    #[test]
    fn wide_svd_is_an_svd_and_its_lanes_are_single_columns() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [6, 7, 12, 13, 16, 17, 30] {
            let wt: Vec<f64> = (0..6 * n).map(|_| next()).collect();
            for cols in [6, n] {
                let run = |lanes: bool| {
                    let (mut a, mut u, mut sg) = (wt.clone(), [0.0; 36], [0.0; 6]);
                    let mut v = vec![0.0; n * cols];
                    assert!(wide_svd_body(&mut a, n, &mut u, &mut sg, &mut v, lanes));
                    (u, sg, v)
                };
                let (u, sg, v) = run(true);
                let (u1, sg1, v1) = run(false);
                let bits = |x: &[f64]| x.iter().map(|y| y.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    (bits(&u), bits(&sg), bits(&v)),
                    (bits(&u1), bits(&sg1), bits(&v1))
                );
                assert!(
                    sg.windows(2).all(|w| w[0] >= w[1]) && sg[5] > 0.0,
                    "n = {n}"
                );
                // W[k][i] = wt[i + k n] = Σ_c U[k][c] σ_c V[i][c]
                for k in 0..6 {
                    for i in 0..n {
                        let usv: f64 = (0..6).map(|c| u[k + 6 * c] * sg[c] * v[i + n * c]).sum();
                        assert!((usv - wt[i + k * n]).abs() < 1e-13, "n = {n}: W = U Σ Vᵀ");
                    }
                }
                for c in 0..cols {
                    for d in 0..cols {
                        let vv: f64 = (0..n).map(|r| v[r + c * n] * v[r + d * n]).sum();
                        let want = if c == d { 1.0 } else { 0.0 };
                        assert!((vv - want).abs() < 1e-13, "n = {n}: VᵀV = I");
                        if c >= 6 && d < 6 {
                            // a null vector: W v = 0
                            let wv: f64 = (0..n).map(|r| wt[r + d * n] * v[r + c * n]).sum();
                            assert!(wv.abs() < 1e-13, "n = {n}: W V_η = 0");
                        }
                    }
                }
            }
        }
        let mut zero = vec![1.0; 6 * 8];
        zero[8..16].fill(0.0);
        let mut v = vec![0.0; 48];
        assert!(!wide_svd(
            &mut zero,
            8,
            &mut [0.0; 36],
            &mut [0.0; 6],
            &mut v[..48]
        ));
    }

    /// The `LDLᵀ` of orders 3 and 4 (`ldlt_lanes`, which `ldlt` uses there) gives
    /// `ldlt_body`'s bits: positive definite and indefinite matrices, exact zero multipliers
    /// (the skipped updates, which a signed zero tells apart), pivots replaced (tiny, negative, NaN), both signs of `sign`;
    /// and in `F2` lanes each matrix its bits alone.
    #[test]
    fn lane_ldlt_is_the_general_ldlt() {
        use crate::lanes::F2;
        fn check<const N: usize>(mats: &[Vec<f64>]) {
            let signs: [fn(usize) -> f64; 2] = [|_| 1.0, |j| if j % 2 == 0 { 1.0 } else { -1.0 }];
            for sign in signs {
                for a in mats {
                    let (mut body, mut lanes) = (a.clone(), a.clone());
                    let cb = ldlt_body(&mut body, N, sign, EPS_T, DELTA_T);
                    let cl = ldlt_lanes::<f64, N>(&mut lanes, sign, EPS_T, DELTA_T);
                    assert_eq!(cb, cl, "{a:?}");
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&body), bits(&lanes), "{a:?}");
                    for b in mats {
                        let mut pair: Vec<F2> =
                            a.iter().zip(b).map(|(x, y)| F2::new(*x, *y)).collect();
                        let cp = ldlt_lanes::<F2, N>(&mut pair, sign, EPS_T, DELTA_T);
                        let (mut one, mut two) = (a.clone(), b.clone());
                        let c1 = ldlt_body(&mut one, N, sign, EPS_T, DELTA_T);
                        let c2 = ldlt_body(&mut two, N, sign, EPS_T, DELTA_T);
                        assert_eq!(cp, c1 + c2);
                        let first: Vec<f64> = pair.iter().map(|p| p.lanes()[0]).collect();
                        let second: Vec<f64> = pair.iter().map(|p| p.lanes()[1]).collect();
                        assert_eq!(bits(&first), bits(&one), "{a:?}");
                        assert_eq!(bits(&second), bits(&two), "{b:?}");
                    }
                }
            }
        }
        const EPS_T: f64 = 1e-12;
        const DELTA_T: f64 = 1e-7;
        let mut seed = 3u64;
        let mut r = move || crate::data::test_random(&mut seed);
        fn sym(n: usize, f: &mut impl FnMut() -> f64) -> Vec<f64> {
            let mut a = vec![0.0; n * n];
            for j in 0..n {
                for i in j..n {
                    let v = f();
                    a[i + j * n] = v;
                    a[j + i * n] = v;
                }
                a[j + j * n] += n as f64;
            }
            a
        }
        for n in [3usize, 4] {
            let mut mats = vec![
                sym(n, &mut r),
                (0..n * n)
                    .map(|k| if k % (n + 1) == 0 { 2.0 } else { 0.0 })
                    .collect(), // diagonal
                (0..n * n).map(|_| r()).collect::<Vec<_>>(), // indefinite
                vec![0.0; n * n],                            // every pivot replaced
            ];
            let mut nan = sym(n, &mut r);
            nan[0] = f64::NAN;
            mats.push(nan);
            let mut tiny = sym(n, &mut r);
            tiny[n + 1] = 1e-300;
            mats.push(tiny);
            // a zero multiplier L₁₀ = 0 beside L₂₀ < 0 and a −0 entry below: the skipped
            // update keeps −0, an update by 0 · L₂₀ = −0 would make it +0
            let mut skip = sym(n, &mut r);
            (skip[1], skip[n]) = (0.0, 0.0);
            (skip[2], skip[2 * n]) = (-0.5, -0.5);
            (skip[2 + n], skip[1 + 2 * n]) = (-0.0, -0.0);
            mats.push(skip);
            // symmetric copies for the indefinite one
            let m = mats[2].clone();
            for j in 0..n {
                for i in 0..j {
                    mats[2][i + j * n] = m[j + i * n];
                }
            }
            if n == 3 {
                check::<3>(&mats);
            } else {
                check::<4>(&mats);
            }
        }
    }

    fn a_faer_min(a: &[f64], n: usize) -> f64 {
        faer::MatRef::from_column_major_slice(a, n, n)
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap()[0]
    }

    #[test]
    fn svd_reconstructs_and_min_eig_matches() {
        let n = 4;
        let b0: Vec<f64> = (0..16)
            .map(|k| ((k * 7 + 3) % 11) as f64 - 5.0 + if k % 5 == 0 { 9.0 } else { 0.0 })
            .collect();
        let mut u = b0.clone();
        let (mut v, mut s) = (vec![0.0; 16], vec![0.0; 4]);
        assert!(svd_jacobi(&mut u, &mut v, &mut s, n));
        let mut us = u.clone();
        for j in 0..n {
            for i in 0..n {
                us[i + j * n] *= s[j];
            }
        }
        let mut r = vec![0.0; 16];
        matmul_nt(&us, &v, &mut r, n);
        for k in 0..16 {
            assert!((r[k] - b0[k]).abs() < 1e-12, "{k}: {} vs {}", r[k], b0[k]);
        }
        // symmetric: a = b0 + b0ᵀ; compare with faer
        let mut a = vec![0.0; 16];
        for j in 0..n {
            for i in 0..n {
                a[i + j * n] = b0[i + j * n] + b0[j + i * n];
            }
        }
        let faer_min = a_faer_min(&a, n);
        let mut a2 = a.clone();
        assert!((min_eig_jacobi(&mut a2, n) - faer_min).abs() < 1e-12);
    }

    #[test]
    fn ldlt_solves_a_quasi_definite_system() {
        // [[4, 1, 1], [1, 3, 0], [1, 0, -2]] x = 1
        let a0 = [4.0, 1.0, 1.0, 1.0, 3.0, 0.0, 1.0, 0.0, -2.0];
        let mut f = a0;
        let count = ldlt(&mut f, 3, |i| if i < 2 { 1.0 } else { -1.0 }, 1e-13, 1e-7);
        assert_eq!(count, 0);
        let mut x = [1.0, 1.0, 1.0];
        ldlt_solve(&f, 3, &mut x);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a0[i + j * 3] * x[j]).sum();
            assert!((r - 1.0).abs() < 1e-14);
        }
    }
}
