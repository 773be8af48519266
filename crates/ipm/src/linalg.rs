//! Small dense kernels: matrix products, Cholesky, `LDLᵀ` with dynamic regularisation, Ruiz
//! equilibration, the one-sided Jacobi SVD and Jacobi eigenvalues (docs/ipm.md §4, §8).
//!
//! The grasp problems' matrices are tiny (3 × 3 and 4 × 4 friction blocks, Schur complements
//! of order 6-16), where faer's fixed cost per call (about a microsecond) exceeds the
//! arithmetic; larger matrices go to faer. All matrices are column-major slices; nothing here
//! allocates.

/// Order up to which the PSD cone's products and decompositions are the ones here.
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

/// `$body` with `$d` bound to the order `$order`, a constant for orders 3 and 4 (a grasp
/// contact's cones and force groups): the compiler unrolls the loops over the order and
/// drops their bounds checks (the same operations, so the same bits).
macro_rules! with_order {
    ($order:expr, $d:ident => $body:expr) => {
        match $order {
            3 => {
                let $d = 3;
                $body
            }
            4 => {
                let $d = 4;
                $body
            }
            $d => $body,
        }
    };
}
pub(crate) use with_order;

/// Ruiz' factor `1/sqrt(r)` for a row max-norm `r`, 1 when `r` is 0, infinite or NaN.
#[inline(always)]
pub(crate) fn ruiz_factor(r: f64) -> f64 {
    if r > 0.0 && r <= f64::MAX {
        1.0 / r.sqrt()
    } else {
        1.0
    }
}

/// `v ← (v + vᵀ)/2` for an `n × n` matrix (`lower`: the lower triangle mirrored).
pub(crate) fn symmetrise(v: &mut [f64], n: usize, lower: bool) {
    for c in 0..n {
        for r in 0..c {
            let m = if lower {
                v[c + r * n]
            } else {
                0.5 * (v[r + c * n] + v[c + r * n])
            };
            v[r + c * n] = m;
            v[c + r * n] = m;
        }
    }
}

/// `aᵀb` over the shorter of the two, in four interleaved partial sums (which the compiler
/// vectorises; one running sum is a chain it must keep in order).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

#[inline]
pub(crate) fn norm2(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

/// `‖v‖∞` (0 for an empty slice; NaN if any entry is NaN), in four running maxima and four
/// sums of `0 · x` (0, or NaN at a NaN or an infinity), which the compiler vectorises; only
/// a NaN sum takes the fold that propagates NaN, to tell a NaN from an infinity. Slices
/// shorter than 8 (a contact's rows of its cone block) take the fold directly: the lanes'
/// set-up and reduction cost more than its few comparisons.
pub(crate) fn norm_inf(v: &[f64]) -> f64 {
    if v.len() < 8 {
        return norm_inf_fold(v);
    }
    let (mut acc, mut chk) = ([0.0f64; 4], [0.0f64; 4]);
    let chunks = v.chunks_exact(4);
    for (k, &x) in chunks.remainder().iter().enumerate() {
        let a = x.abs();
        acc[k] = if a > acc[k] { a } else { acc[k] };
        chk[k] += 0.0 * x;
    }
    for c in chunks {
        for k in 0..4 {
            let a = c[k].abs();
            acc[k] = if a > acc[k] { a } else { acc[k] };
            chk[k] += 0.0 * c[k];
        }
    }
    if (chk[0] + chk[1] + chk[2] + chk[3]).is_nan() {
        return norm_inf_nan(v);
    }
    acc[0].max(acc[1]).max(acc[2].max(acc[3]))
}

#[cold]
fn norm_inf_nan(v: &[f64]) -> f64 {
    norm_inf_fold(v)
}

#[inline]
fn norm_inf_fold(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| {
        let a = x.abs();
        if a > m || a.is_nan() { a } else { m }
    })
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
/// `sign(i)` or whose magnitude is below `eps` becomes `sign(i) · delta` (Clarabel's and
/// QDLDL's rule for quasi-definite matrices). `L` (unit) is stored below the diagonal, `D`
/// on it. Right-looking, column by column, so every inner loop runs over a contiguous
/// column. Returns the number of replaced pivots. Inlined, so that the orders known at
/// compile time (a group's 3 or 4) unroll.
#[inline(always)]
pub(crate) fn ldlt(
    a: &mut [f64],
    n: usize,
    sign: impl Fn(usize) -> f64,
    eps: f64,
    delta: f64,
) -> usize {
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

/// Solves `L D Lᵀ x = b` in place with the factor of [`ldlt`] (inlined, as it is).
#[inline(always)]
pub(crate) fn ldlt_solve(f: &[f64], n: usize, x: &mut [f64]) {
    match n {
        6 => ldlt_solve_body(&f[..36], 6, &mut x[..6]),
        _ => ldlt_solve_body(f, n, x),
    }
}

#[inline(always)]
fn ldlt_solve_body(f: &[f64], n: usize, x: &mut [f64]) {
    let x = &mut x[..n];
    for j in 0..n {
        let xj = x[j];
        if xj != 0.0 {
            let col = &f[j * n + j + 1..(j + 1) * n];
            for (xi, l) in x[j + 1..].iter_mut().zip(col) {
                *xi -= l * xj;
            }
        }
    }
    for j in 0..n {
        x[j] /= f[j + j * n];
    }
    for j in (0..n).rev() {
        let col = &f[j * n + j + 1..(j + 1) * n];
        let s: f64 = x[j + 1..].iter().zip(col).map(|(xi, l)| xi * l).sum();
        x[j] -= s;
    }
}

/// Ruiz equilibration of the symmetric `dim × dim` matrix `K` in place: `K ← S K S` with
/// `S = diag(s)` making every row's max-norm 1, in at most `passes` passes, stopping when
/// every factor of a pass is within `tol` of 1 (`f` is scratch of `dim`).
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
            let r = norm_inf(&K[j * dim..(j + 1) * dim]);
            let fj = ruiz_factor(r);
            if (fj - 1.0).abs() > tol {
                done = false;
            }
            f[j] = fj;
            s[j] *= fj;
        }
        for j in 0..dim {
            let fj = f[j];
            for (v, fi) in K[j * dim..(j + 1) * dim].iter_mut().zip(&f[..dim]) {
                *v *= fi * fj;
            }
        }
        if done {
            break;
        }
    }
}

/// One-sided Jacobi SVD `b = U diag(σ) Vᵀ` of a square `n × n` matrix (Hestenes): rotations
/// orthogonalise the columns of `b`, which becomes `U diag(σ)`; `v` accumulates them. High
/// relative accuracy for tiny singular values, which the NT scaling of a block near its apex
/// needs. On return `b` holds `U`, `sigma` the singular values (unsorted). Returns false if
/// a singular value is zero or the sweeps did not converge. Public for the 6 × 6 SVD that
/// `grasp-model` reduces the grasp matrix to (one kernel, not two).
pub fn svd_jacobi(b: &mut [f64], v: &mut [f64], sigma: &mut [f64], n: usize) -> bool {
    if b.len() < n * n || v.len() < n * n || sigma.len() < n {
        return false;
    }
    // The grasp matrix' 6 × 6 and the friction LMIs' 3 × 3 and 4 × 4: the order as a
    // constant lets the compiler unroll and drop the bounds checks (the same bits).
    match n {
        3 => svd_jacobi_body(&mut b[..9], &mut v[..9], &mut sigma[..3], 3),
        4 => svd_jacobi_body(&mut b[..16], &mut v[..16], &mut sigma[..4], 4),
        6 => svd_jacobi_body(&mut b[..36], &mut v[..36], &mut sigma[..6], 6),
        _ => svd_jacobi_body(b, v, sigma, n),
    }
}

#[inline(always)]
fn svd_jacobi_body(b: &mut [f64], v: &mut [f64], sigma: &mut [f64], n: usize) -> bool {
    let (b, v, sigma) = (&mut b[..n * n], &mut v[..n * n], &mut sigma[..n]);
    v.fill(0.0);
    for i in 0..n {
        v[i + i * n] = 1.0;
    }
    let col_norm2 = |b: &[f64], j: usize| b[j * n..(j + 1) * n].iter().map(|x| x * x).sum::<f64>();
    let mut converged = false;
    for _sweep in 0..60 {
        let mut off = 0.0f64;
        for p in 0..n {
            for q in p + 1..n {
                let alpha = col_norm2(b, p);
                let beta = col_norm2(b, q);
                let gamma: f64 = (0..n).map(|i| b[i + p * n] * b[i + q * n]).sum();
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
        let nrm = col_norm2(b, j).sqrt();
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
/// `W`, a tenth of a general SVD's.
///
/// `wt` is `Wᵀ`, column-major `n × 6`, and is overwritten (the reflectors and `R`); `u`
/// receives `U` (column-major), `sigma` the singular values, nonincreasing, and `v` (column-
/// major, `n` rows) `V`'s first `v.len() / n` columns: 6 for the thin SVD, `n` for the full
/// one. False when `R` is singular or the sweeps do not converge.
pub fn wide_svd(
    wt: &mut [f64],
    n: usize,
    u: &mut [f64; 36],
    sigma: &mut [f64; 6],
    v: &mut [f64],
) -> bool {
    // Four point or soft-finger contacts (the thesis' grasps): the order as a constant, as
    // in `svd_jacobi`.
    match n {
        12 => wide_svd_body(wt, 12, u, sigma, v),
        16 => wide_svd_body(wt, 16, u, sigma, v),
        _ => wide_svd_body(wt, n, u, sigma, v),
    }
}

#[inline(always)]
fn wide_svd_body(
    a: &mut [f64],
    n: usize,
    u: &mut [f64; 36],
    sigma: &mut [f64; 6],
    v: &mut [f64],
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
        if norm == 0.0 || !norm.is_finite() {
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
    // V = H₀ H₁ … H₅ [V_R 0; 0 I], column by column.
    for (c, col) in v.chunks_exact_mut(n).enumerate() {
        for (r, y) in col.iter_mut().enumerate() {
            *y = match c {
                c if c < K && r < K => vr[r + order[c] * K],
                c if c < K => 0.0,
                c => f64::from(u8::from(r == c)),
            };
        }
        for k in (0..K).rev() {
            let vk = &a[k * n + k + 1..(k + 1) * n];
            let (head, tail) = col[k..].split_first_mut().expect("k < n");
            let s: f64 = vk.iter().zip(tail.iter()).map(|(v, y)| v * y).sum();
            let t = beta[k] * (*head + s);
            *head -= t;
            for (y, &v) in tail.iter_mut().zip(vk) {
                *y -= t * v;
            }
        }
    }
    true
}

/// Smallest eigenvalue of a symmetric `n × n` matrix by cyclic Jacobi rotations; `a` is
/// destroyed. NaN when `a` holds a NaN.
pub(crate) fn min_eig_jacobi(a: &mut [f64], n: usize) -> f64 {
    if n == 1 {
        return a[0];
    }
    let scale = norm_inf(&a[..n * n]);
    if scale == 0.0 {
        return 0.0;
    }
    if !scale.is_finite() {
        return f64::NAN;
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

    /// The unit tests' pseudo-random numbers in [−0.5, 0.5): a 64-bit LCG stepped in `seed`.
    fn random(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// The wide SVD is an SVD: `W = U Σ Vᵀ`, `V` orthogonal, `σ` nonincreasing, `W`'s null
    /// space in `V`'s last columns; a zero column of `Wᵀ` is refused.
    #[test]
    fn wide_svd_is_an_svd() {
        let mut seed = 12345u64;
        for n in [6, 7, 12, 13, 16, 17, 30] {
            let wt: Vec<f64> = (0..6 * n).map(|_| random(&mut seed)).collect();
            for cols in [6, n] {
                let (mut a, mut u, mut sg) = (wt.clone(), [0.0; 36], [0.0; 6]);
                let mut v = vec![0.0; n * cols];
                assert!(wide_svd(&mut a, n, &mut u, &mut sg, &mut v));
                assert!(
                    sg.windows(2).all(|w| w[0] >= w[1]) && sg[5] > 0.0,
                    "n = {n}"
                );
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
            &mut v
        ));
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

    /// `LDLᵀ` with dynamic regularisation: a tiny or wrong-signed pivot is replaced and
    /// counted, and the factor of a regular random quasi-definite matrix solves it.
    #[test]
    fn ldlt_regularises_bad_pivots_and_solves_random_systems() {
        let mut f = [1e-20, 0.0, 0.0, 1.0];
        assert_eq!(ldlt(&mut f, 2, |_| 1.0, 1e-13, 1e-7), 1);
        assert_eq!(f[0], 1e-7);
        let mut seed = 3u64;
        for n in [3usize, 4, 6, 9] {
            let mut a = vec![0.0; n * n];
            for j in 0..n {
                for i in j..n {
                    let v = random(&mut seed);
                    a[i + j * n] = v;
                    a[j + i * n] = v;
                }
                a[j + j * n] += if j < n - 1 { n as f64 } else { -(n as f64) };
            }
            let mut f = a.clone();
            let sign = |j: usize| if j < n - 1 { 1.0 } else { -1.0 };
            assert_eq!(ldlt(&mut f, n, sign, 1e-13, 1e-7), 0);
            let mut x: Vec<f64> = (0..n).map(|_| random(&mut seed)).collect();
            let b = x.clone();
            ldlt_solve(&f, n, &mut x);
            for i in 0..n {
                let r: f64 = (0..n).map(|j| a[i + j * n] * x[j]).sum();
                assert!((r - b[i]).abs() < 1e-13, "n = {n}");
            }
        }
    }
}
