//! The zero cone `{0}` of equality rows `A_k x = b_k`: `s_k = 0`, `z_k` free. It has no
//! scaling; the Newton system keeps its rows as equality rows (docs/ipm.md §4).

use super::{BlockA, Cone, Schur};

pub(crate) struct ZeroCone;

impl ZeroCone {
    pub fn new(_dim: usize) -> Self {
        ZeroCone
    }
}

impl Cone for ZeroCone {
    fn set_identity(&mut self) {}
    fn update(&mut self, _s: &[f64], _z: &[f64]) -> bool {
        true
    }
    fn add_e(&self, _v: &mut [f64], _t: f64) {}
    fn min_eig(&mut self, _v: &[f64]) -> f64 {
        f64::INFINITY
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        out.fill(0.0);
    }
    fn lambda_div(&self, _u: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn w_inv_t(&mut self, _u: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn w_inv(&mut self, _u: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn max_step(&mut self, _delta: &[f64]) -> f64 {
        f64::INFINITY
    }
    fn jordan(&mut self, _u: &[f64], _v: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn add_schur(&mut self, _a: &BlockA, _m: &mut Schur) {}
}
