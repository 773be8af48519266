//! The nonnegative orthant `s ≥ 0` (LP inequality rows, SDPA's diagonal blocks).
//!
//! NT scaling `W = diag(w)`, `w = sqrt(s ./ z)`, `λ = sqrt(s .* z)`; `H = diag(w²)`; the
//! Jordan product is the entrywise product. Its part of the Schur complement is
//! `Σ_i a_i a_iᵀ / w_i²` over the block's rows `a_i`.

use super::{BlockA, Cone, Schur};
use crate::linalg::dot;

pub(crate) struct NonNegCone {
    w: Vec<f64>,
    lambda: Vec<f64>,
    /// `1 / w²`, and a row's `h ∘ a_p` for the dense Schur complement.
    hinv: Vec<f64>,
    t: Vec<f64>,
}

impl NonNegCone {
    pub fn new(dim: usize) -> Self {
        NonNegCone {
            w: vec![1.0; dim],
            lambda: vec![1.0; dim],
            hinv: vec![1.0; dim],
            t: vec![0.0; dim],
        }
    }
}

impl Cone for NonNegCone {
    fn set_identity(&mut self) {
        self.w.fill(1.0);
        self.lambda.fill(1.0);
        self.hinv.fill(1.0);
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        // One pass without an early exit, which the compiler vectorises.
        let mut interior = true;
        for i in 0..self.w.len() {
            let (si, zi) = (s[i], z[i]);
            interior &= si.is_finite() & zi.is_finite() & (si > 0.0) & (zi > 0.0);
            self.w[i] = (si / zi).sqrt();
            self.lambda[i] = (si * zi).sqrt();
            self.hinv[i] = zi / si;
        }
        interior
    }
    fn add_e(&self, v: &mut [f64], t: f64) {
        v.iter_mut().for_each(|x| *x += t);
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        v.iter().fold(
            f64::INFINITY,
            |m, &x| if x < m || x.is_nan() { x } else { m },
        )
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        for (o, l) in out.iter_mut().zip(&self.lambda) {
            *o = l * l;
        }
    }
    fn lambda_div(&self, u: &[f64], out: &mut [f64]) {
        for ((o, u), l) in out.iter_mut().zip(u).zip(&self.lambda) {
            *o = u / l;
        }
    }
    fn w_inv_t(&mut self, u: &[f64], out: &mut [f64]) {
        for ((o, u), w) in out.iter_mut().zip(u).zip(&self.w) {
            *o = u / w;
        }
    }
    fn w_inv(&mut self, u: &[f64], out: &mut [f64]) {
        self.w_inv_t(u, out);
    }
    fn max_step(&mut self, delta: &[f64]) -> f64 {
        let mut a = f64::INFINITY;
        for (d, l) in delta.iter().zip(&self.lambda) {
            if *d < 0.0 {
                a = a.min(-l / d);
            } else if d.is_nan() {
                return 0.0;
            }
        }
        a
    }
    fn jordan(&mut self, u: &[f64], v: &[f64], out: &mut [f64]) {
        for ((o, u), v) in out.iter_mut().zip(u).zip(v) {
            *o = u * v;
        }
    }
    fn add_schur(&mut self, a: &BlockA, sink: &mut Schur) {
        let info = a.info;
        match a.dense {
            // Column by column: `t = h ∘ a_p`, then `M_qp += a_qᵀ t` — contiguous loops.
            Some((dense, len)) => {
                let rows = info.off..info.off + info.dim;
                let col = |p: usize| &dense[p * len..(p + 1) * len][rows.clone()];
                for p in 0..a.n {
                    for ((t, &v), &h) in self.t.iter_mut().zip(col(p)).zip(&self.hinv) {
                        *t = v * h;
                    }
                    for q in p..a.n {
                        sink.add(q, p, dot(col(q), &self.t));
                    }
                }
            }
            None => {
                for (row, h) in a.rows().zip(&self.hinv) {
                    for (t, &(p, ap)) in row.iter().enumerate() {
                        let f = h * ap;
                        for &(q, aq) in &row[..=t] {
                            sink.add(p, q, f * aq);
                        }
                    }
                }
            }
        }
    }
}
