//! The second-order cone `{(t, u) : ‖u‖₂ ≤ t}` (Vandenberghe, "The CVXOPT linear and
//! quadratic cone program solvers", §4; docs/ipm.md §3).
//!
//! With `J = diag(1, −I)` and `‖u‖_J = sqrt(u₀² − ‖u₁‖²)`: `s̄ = s/‖s‖_J`, `z̄ = z/‖z‖_J`,
//! `γ = sqrt((1 + s̄ᵀz̄)/2)`, the scaling point `w̄ = (s̄ + J z̄)/(2γ)` and
//! `η = sqrt(‖s‖_J/‖z‖_J)`; `W = η [[w̄₀, w̄₁ᵀ], [w̄₁, I + w̄₁w̄₁ᵀ/(1 + w̄₀)]]` (symmetric),
//! `W^{-1} = J W J / η²`, `H = W²`, `λ = W z`. The Newton system applies `W^{-1}` and
//! `W^{-T}` (equal, `W` being symmetric), never `H` itself: an explicit `H` loses the small
//! eigenvalue's direction near the boundary. The Jordan product is `u ∘ v = (uᵀv, u₀v₁ + v₀u₁)`.

use super::{BlockA, Cone, Schur};
use crate::linalg::with_order;

/// A batch of `count` second-order cones of order `d` on consecutive rows (a grasp's
/// friction cones, one per contact): each cone's `d` entries after the previous cone's.
pub(crate) struct SocCone {
    d: usize,
    /// Per cone: the scaling point `w̄` and `λ` (`d` entries each), `η` and
    /// `‖λ‖_J² = ‖s‖_J ‖z‖_J`.
    w: Vec<f64>,
    lambda: Vec<f64>,
    eta: Vec<f64>,
    det: Vec<f64>,
    /// Scratch of order `d`; the columns `W^{-1} a_j` for the Schur complement and their
    /// variables.
    tmp: Vec<f64>,
    cols: Vec<f64>,
    vars: Vec<usize>,
}

impl SocCone {
    pub fn new(d: usize, count: usize) -> Self {
        let mut c = SocCone {
            d,
            w: vec![0.0; d * count],
            lambda: vec![0.0; d * count],
            eta: vec![1.0; count],
            det: vec![1.0; count],
            tmp: vec![0.0; d],
            cols: Vec::new(),
            vars: Vec::new(),
        };
        c.set_identity();
        c
    }

    /// `out = W^{-1} u` (`= W^{-T} u`, `W` being symmetric), cone by cone.
    fn apply_inv(&self, u: &[f64], out: &mut [f64]) {
        with_order!(self.d, d => {
            let per = self.w.chunks_exact(d).zip(&self.eta);
            for ((w, &eta), (u, o)) in per.zip(u.chunks_exact(d).zip(out.chunks_exact_mut(d))) {
                apply_w_inv(w, eta, u, o);
            }
        })
    }
}

/// `out = W^{-1} u` for one cone with scaling point `w` and `η`, with `W^{-1}` written out:
/// `(W^{-1} u)₀ = (w̄₀ u₀ − w̄₁ᵀu₁)/η`, `(W^{-1} u)₁ = (u₁ + (−u₀ + w̄₁ᵀu₁ / (1 + w̄₀)) w̄₁)/η`.
#[inline(always)]
fn apply_w_inv(w: &[f64], eta: f64, u: &[f64], out: &mut [f64]) {
    let d = w.len();
    let (u, out) = (&u[..d], &mut out[..d]);
    let w1u1: f64 = (1..d).map(|i| w[i] * u[i]).sum();
    let f = 1.0 / eta;
    out[0] = f * (w[0] * u[0] - w1u1);
    let c = -u[0] + w1u1 / (1.0 + w[0]);
    for i in 1..d {
        out[i] = f * (u[i] + c * w[i]);
    }
}

/// `‖u‖_J` (0 when `u` is outside the cone), as `sqrt((u₀ − ‖u₁‖)(u₀ + ‖u₁‖))` for accuracy
/// near the boundary.
pub(crate) fn jnorm(u: &[f64]) -> f64 {
    let n1 = u[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
    let p = (u[0] - n1) * (u[0] + n1);
    if p > 0.0 { p.sqrt() } else { 0.0 }
}

/// The largest `α` with `x + α y` in the cone for `x` in its interior: the smallest positive
/// root of `‖x + αy‖_J² = a α² + b α + c` (`a = ‖y‖_J²`, `b = 2 xᵀJy`, `c = ‖x‖_J²`), if the
/// first component stays positive.
#[inline(always)]
fn max_step(x: &[f64], y: &[f64]) -> f64 {
    let d = x.len();
    let y = &y[..d];
    if y.iter().any(|v| v.is_nan()) {
        return 0.0;
    }
    let a = y[0] * y[0] - (1..d).map(|i| y[i] * y[i]).sum::<f64>();
    let b = 2.0 * (x[0] * y[0] - (1..d).map(|i| x[i] * y[i]).sum::<f64>());
    let c = jnorm(x).powi(2);
    let lin = if y[0] < 0.0 {
        -x[0] / y[0]
    } else {
        f64::INFINITY
    };
    let disc = b * b - 4.0 * a * c;
    let quad = if c <= 0.0 {
        0.0
    } else if a.abs() <= 1e-300 {
        if b < 0.0 { -c / b } else { f64::INFINITY }
    } else if disc < 0.0 {
        f64::INFINITY
    } else {
        let t = -(b + b.signum() * disc.sqrt()) / 2.0;
        let (r1, r2) = (t / a, if t != 0.0 { c / t } else { f64::INFINITY });
        [r1, r2]
            .into_iter()
            .filter(|r| *r > 0.0)
            .fold(f64::INFINITY, f64::min)
    };
    quad.min(lin)
}

impl Cone for SocCone {
    fn set_identity(&mut self) {
        self.w.fill(0.0);
        self.lambda.fill(0.0);
        self.eta.fill(1.0);
        self.det.fill(1.0);
        for k in (0..self.w.len()).step_by(self.d.max(1)) {
            (self.w[k], self.lambda[k]) = (1.0, 1.0);
        }
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        with_order!(self.d, d => {
            let pts = s.chunks_exact(d).zip(z.chunks_exact(d));
            let scal = self.w.chunks_exact_mut(d).zip(self.lambda.chunks_exact_mut(d));
            let per = scal.zip(self.eta.iter_mut().zip(&mut self.det));
            let mut ok = true;
            for ((s, z), ((w, l), (eta, det))) in pts.zip(per) {
                ok &= update_one(s, z, w, l, eta, det);
            }
            ok
        })
    }
    fn add_e(&self, v: &mut [f64], t: f64) {
        for k in (0..v.len()).step_by(self.d.max(1)) {
            v[k] += t;
        }
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        let eig = |u: &[f64]| u[0] - u[1..].iter().map(|x| x * x).sum::<f64>().sqrt();
        v.chunks_exact(self.d.max(1))
            .map(eig)
            .fold(
                f64::INFINITY,
                |m, e| if e < m || e.is_nan() { e } else { m },
            )
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        with_order!(self.d, d => {
            for (l, o) in self.lambda.chunks_exact(d).zip(out.chunks_exact_mut(d)) {
                o[0] = l.iter().map(|x| x * x).sum();
                for i in 1..d {
                    o[i] = 2.0 * l[0] * l[i];
                }
            }
        })
    }
    fn lambda_div(&self, u: &[f64], out: &mut [f64]) {
        with_order!(self.d, d => {
            let per = self.lambda.chunks_exact(d).zip(&self.det);
            for ((l, det), (u, o)) in per.zip(u.chunks_exact(d).zip(out.chunks_exact_mut(d))) {
                let l1u1: f64 = (1..d).map(|i| l[i] * u[i]).sum();
                let x0 = (l[0] * u[0] - l1u1) / det;
                o[0] = x0;
                for i in 1..d {
                    o[i] = (u[i] - x0 * l[i]) / l[0];
                }
            }
        })
    }
    fn w_inv_t(&mut self, u: &[f64], out: &mut [f64]) {
        self.apply_inv(u, out);
    }
    fn w_inv(&mut self, u: &[f64], out: &mut [f64]) {
        self.apply_inv(u, out);
    }
    fn max_step(&mut self, delta: &[f64]) -> f64 {
        with_order!(self.d, d => {
            let per = self.lambda.chunks_exact(d).zip(delta.chunks_exact(d));
            per.map(|(l, y)| max_step(l, y)).fold(f64::INFINITY, f64::min)
        })
    }
    fn jordan(&mut self, u: &[f64], v: &[f64], out: &mut [f64]) {
        with_order!(self.d, d => {
            for ((u, v), o) in u.chunks_exact(d).zip(v.chunks_exact(d)).zip(out.chunks_exact_mut(d)) {
                o[0] = (0..d).map(|i| u[i] * v[i]).sum();
                for i in 1..d {
                    o[i] = u[0] * v[i] + v[0] * u[i];
                }
            }
        })
    }
    /// `(W^{-1} A_k)ᵀ (W^{-1} A_k)` per cone `k` of the batch (the problem's blocks from
    /// `first`), column by column: the columns `W^{-1} a_j`, then their inner products.
    fn add_schur(&mut self, a: &BlockA, sink: &mut Schur) {
        let blocks = &a.data.blocks[a.info.first..a.info.first + self.eta.len()];
        with_order!(self.d, d => {
            let per = self.w.chunks_exact(d).zip(&self.eta);
            for (blk, (w, &eta)) in blocks.iter().zip(per) {
                let cols = a.data.cols(blk);
                let (b, vars) = (&mut self.cols, &mut self.vars);
                b.resize(cols.len() * d, 0.0);
                vars.clear();
                let t = &mut self.tmp[..d];
                for (col, bc) in cols.zip(b.chunks_exact_mut(d)) {
                    t.fill(0.0);
                    for &(row, _, v) in col.entries {
                        t[row] += v;
                    }
                    apply_w_inv(w, eta, t, bc);
                    vars.push(col.var);
                }
                for (ci, (bi, &vi)) in b.chunks_exact(d).zip(vars.iter()).enumerate() {
                    let before = b.chunks_exact(d).zip(vars.iter()).take(ci + 1);
                    for (bj, &vj) in before {
                        sink.add(vi, vj, (0..d).map(|k| bi[k] * bj[k]).sum());
                    }
                }
            }
        })
    }
}

/// The NT scaling of one cone at `(s, z)` into `w`, `λ`, `η` and `det`; false if either
/// point is not in the interior.
#[inline(always)]
fn update_one(
    s: &[f64],
    z: &[f64],
    w: &mut [f64],
    lambda: &mut [f64],
    eta: &mut f64,
    det: &mut f64,
) -> bool {
    let d = w.len();
    let (ns, nz) = (jnorm(s), jnorm(z));
    if !(ns > 0.0 && nz > 0.0 && s[0] > 0.0 && z[0] > 0.0) {
        return false;
    }
    let dot_sz: f64 = (0..d).map(|i| s[i] * z[i]).sum::<f64>() / (ns * nz);
    let gamma = ((1.0 + dot_sz) / 2.0).sqrt();
    w[0] = (s[0] / ns + z[0] / nz) / (2.0 * gamma);
    for i in 1..d {
        w[i] = (s[i] / ns - z[i] / nz) / (2.0 * gamma);
    }
    *eta = (ns / nz).sqrt();
    if !(eta.is_finite() && w.iter().all(|v| v.is_finite())) {
        return false;
    }
    // λ = W z from the normalised points rather than by the product (CVXOPT's
    // `compute_scaling`): λ̄ = (γ, ((γ + z̄₀) s̄₁ + (γ + s̄₀) z̄₁) / (s̄₀ + z̄₀ + 2γ)),
    // λ = sqrt(‖s‖_J ‖z‖_J) λ̄. Near the boundary the product cancels in `λ₁`.
    let (s0, z0) = (s[0] / ns, z[0] / nz);
    let scale = (ns * nz).sqrt();
    let dd = s0 + z0 + 2.0 * gamma;
    lambda[0] = scale * gamma;
    for i in 1..d {
        lambda[i] = scale * ((gamma + z0) * s[i] / ns + (gamma + s0) * z[i] / nz) / dd;
    }
    *det = ns * nz;
    lambda.iter().all(|v| v.is_finite())
}
