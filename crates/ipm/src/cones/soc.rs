//! The second-order cone `{(t, u) : ‖u‖₂ ≤ t}` (Vandenberghe, "The CVXOPT linear and
//! quadratic cone program solvers", §4; docs/ipm.md §3).
//!
//! With `J = diag(1, −I)` and `‖u‖_J = sqrt(u₀² − ‖u₁‖²)`: `s̄ = s/‖s‖_J`, `z̄ = z/‖z‖_J`,
//! `γ = sqrt((1 + s̄ᵀz̄)/2)`, the scaling point `w̄ = (s̄ + J z̄)/(2γ)` and
//! `η = sqrt(‖s‖_J/‖z‖_J)`; `W = η [[w̄₀, w̄₁ᵀ], [w̄₁, I + w̄₁w̄₁ᵀ/(1 + w̄₀)]]` (symmetric),
//! `W^{-1} = J W J / η²`, `H = W²`, `λ = W z`. The Newton system applies `W^{-1}` and
//! `W^{-T}` (equal, `W` being symmetric), never `H` itself: an explicit `H` loses the small
//! eigenvalue's direction near the boundary. The Jordan product is `u ∘ v = (uᵀv, u₀v₁ + v₀u₁)`.

use super::{BlockA, Cone};

pub(crate) struct SocCone {
    /// The scaling point `w̄`, `η`, `λ`.
    w: Vec<f64>,
    eta: f64,
    lambda: Vec<f64>,
    /// `‖λ‖_J² = ‖s‖_J ‖z‖_J`, from `s` and `z`.
    det: f64,
    /// Scratch of the block's order; the columns `W^{-1} a_j` for the Schur complement
    /// and their variables.
    tmp: Vec<f64>,
    cols: Vec<f64>,
    vars: Vec<usize>,
}

impl SocCone {
    pub fn new(dim: usize) -> Self {
        let mut c = SocCone {
            w: vec![0.0; dim],
            eta: 1.0,
            lambda: vec![0.0; dim],
            det: 1.0,
            tmp: vec![0.0; dim],
            cols: Vec::new(),
            vars: Vec::new(),
        };
        c.set_identity();
        c
    }

    /// `out = W u` (`inverse`: `W^{-1} u`), with `W` written out:
    /// `(W u)₀ = η (w̄₀ u₀ ± w̄₁ᵀu₁)`, `(W u)₁ = η (u₁ + (±u₀ + w̄₁ᵀu₁ / (1 + w̄₀)) w̄₁)`.
    fn apply(&self, u: &[f64], out: &mut [f64], inverse: bool) {
        apply_w(&self.w, self.eta, u, out, inverse);
    }
}

/// `W u` or `W^{-1} u` for the scaling point `w` and `η` ([`SocCone::apply`]). A grasp
/// contact's cone has order 3 or 4: the order as a constant lets the compiler unroll the
/// loops and drop the bounds checks (the same operations, so the same bits).
fn apply_w(w: &[f64], eta: f64, u: &[f64], out: &mut [f64], inverse: bool) {
    match w.len() {
        3 => apply_w_body(&w[..3], eta, &u[..3], &mut out[..3], inverse),
        4 => apply_w_body(&w[..4], eta, &u[..4], &mut out[..4], inverse),
        _ => apply_w_body(w, eta, u, out, inverse),
    }
}

#[inline(always)]
fn apply_w_body(w: &[f64], eta: f64, u: &[f64], out: &mut [f64], inverse: bool) {
    let d = w.len();
    let (u, out) = (&u[..d], &mut out[..d]);
    let w1u1: f64 = (1..d).map(|i| w[i] * u[i]).sum();
    let (sign, f) = if inverse {
        (-1.0, 1.0 / eta)
    } else {
        (1.0, eta)
    };
    out[0] = f * (w[0] * u[0] + sign * w1u1);
    let c = sign * u[0] + w1u1 / (1.0 + w[0]);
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
pub(crate) fn max_step(x: &[f64], y: &[f64]) -> f64 {
    // orders 3 and 4 as constants, as in `apply_w`
    match x.len() {
        3 => max_step_body(&x[..3], &y[..3]),
        4 => max_step_body(&x[..4], &y[..4]),
        _ => max_step_body(x, y),
    }
}

#[inline(always)]
fn max_step_body(x: &[f64], y: &[f64]) -> f64 {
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
        self.eta = 1.0;
        self.det = 1.0;
        if let (Some(w), Some(l)) = (self.w.first_mut(), self.lambda.first_mut()) {
            *w = 1.0;
            *l = 1.0;
        }
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        let d = self.w.len();
        let (ns, nz) = (jnorm(s), jnorm(z));
        if !(ns > 0.0 && nz > 0.0 && s[0] > 0.0 && z[0] > 0.0) {
            return false;
        }
        let dot_sz: f64 = (0..d).map(|i| s[i] * z[i]).sum::<f64>() / (ns * nz);
        let gamma = ((1.0 + dot_sz) / 2.0).sqrt();
        self.w[0] = (s[0] / ns + z[0] / nz) / (2.0 * gamma);
        for i in 1..d {
            self.w[i] = (s[i] / ns - z[i] / nz) / (2.0 * gamma);
        }
        self.eta = (ns / nz).sqrt();
        if !(self.eta.is_finite() && self.w.iter().all(|v| v.is_finite())) {
            return false;
        }
        // λ = W z from the normalised points rather than by the product (CVXOPT's
        // `compute_scaling`): λ̄ = (γ, ((γ + z̄₀) s̄₁ + (γ + s̄₀) z̄₁) / (s̄₀ + z̄₀ + 2γ)),
        // λ = sqrt(‖s‖_J ‖z‖_J) λ̄. Near the boundary the product cancels in `λ₁`.
        let (s0, z0) = (s[0] / ns, z[0] / nz);
        let scale = (ns * nz).sqrt();
        let dd = s0 + z0 + 2.0 * gamma;
        self.lambda[0] = scale * gamma;
        for i in 1..d {
            self.lambda[i] = scale * ((gamma + z0) * s[i] / ns + (gamma + s0) * z[i] / nz) / dd;
        }
        self.det = ns * nz;
        self.lambda.iter().all(|v| v.is_finite())
    }
    fn add_e(&self, v: &mut [f64], t: f64) {
        v[0] += t;
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        v[0] - v[1..].iter().map(|x| x * x).sum::<f64>().sqrt()
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        let l = &self.lambda;
        out[0] = l.iter().map(|x| x * x).sum();
        for i in 1..l.len() {
            out[i] = 2.0 * l[0] * l[i];
        }
    }
    fn lambda_div(&self, u: &[f64], out: &mut [f64]) {
        let (l, d) = (&self.lambda, self.lambda.len());
        let l1u1: f64 = (1..d).map(|i| l[i] * u[i]).sum();
        let x0 = (l[0] * u[0] - l1u1) / self.det;
        out[0] = x0;
        for i in 1..d {
            out[i] = (u[i] - x0 * l[i]) / l[0];
        }
    }
    fn w_inv_t(&mut self, u: &[f64], out: &mut [f64]) {
        self.apply(u, out, true);
    }
    fn w_inv(&mut self, u: &[f64], out: &mut [f64]) {
        self.apply(u, out, true);
    }
    fn max_step(&mut self, delta: &[f64]) -> f64 {
        max_step(&self.lambda, delta)
    }
    fn jordan(&mut self, u: &[f64], v: &[f64], out: &mut [f64]) {
        let d = u.len();
        out[0] = (0..d).map(|i| u[i] * v[i]).sum();
        for i in 1..d {
            out[i] = u[0] * v[i] + v[0] * u[i];
        }
    }
    /// `(W^{-1} A_k)ᵀ (W^{-1} A_k)`, column by column (`W^{-1} = W^{-T}`: `W` is symmetric).
    fn add_schur(&mut self, a: &BlockA, put: &mut dyn FnMut(usize, usize, f64)) {
        // orders 3 and 4 as constants, as in `apply_w`
        match self.w.len() {
            3 => self.add_schur_body(a, put, 3),
            4 => self.add_schur_body(a, put, 4),
            d => self.add_schur_body(a, put, d),
        }
    }
}

impl SocCone {
    /// [`Cone::add_schur`] for order `d`: the columns `W^{-1} a_j`, then their inner
    /// products, each computed once and put at both `(i, j)` and `(j, i)`.
    #[inline(always)]
    fn add_schur_body(&mut self, a: &BlockA, put: &mut dyn FnMut(usize, usize, f64), d: usize) {
        let cols = a.cols();
        let nc = cols.len();
        let (b, vars) = (&mut self.cols, &mut self.vars);
        b.resize(nc * d, 0.0);
        vars.clear();
        let t = &mut self.tmp[..d];
        for (col, bc) in cols.zip(b.chunks_exact_mut(d)) {
            t.fill(0.0);
            for &(row, _, v) in col.entries {
                t[row] += v;
            }
            apply_w_body(&self.w[..d], self.eta, t, bc, true);
            vars.push(col.var);
        }
        for (ci, (bi, &vi)) in b.chunks_exact(d).zip(vars.iter()).enumerate() {
            for (cj, (bj, &vj)) in b.chunks_exact(d).zip(vars.iter()).enumerate().take(ci + 1) {
                let m: f64 = (0..d).map(|k| bi[k] * bj[k]).sum();
                put(vi, vj, m);
                if cj != ci {
                    put(vj, vi, m);
                }
            }
        }
    }
}
