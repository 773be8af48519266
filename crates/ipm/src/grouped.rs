//! The grouped kernel (docs/ipm.md §4, "Kernels"): a problem of equality rows followed by
//! cone blocks (orthant or SOC), each cone block on its own run of consecutive variables —
//! the full-space grasp problem of many contacts: `W c = −f_ext` and one friction cone (or
//! pyramid) per contact on the contact's own force `c_i`.
//!
//! It solves the separable reduced system of the general kernel (`kkt.rs`, `Mode::Separable`):
//! `M = blockdiag(A_gᵀ H_g^{-1} A_g)` factored group by group, the equality rows through the
//! small Schur complement `Ẽ M̃^{-1} Ẽᵀ` (6 × 6 for a grasp), after the same Ruiz
//! equilibration of the implicit saddle matrix. What differs is the storage: every group's
//! `A_g` is a small dense `d × k` block, `E` a dense row-major `m_eq × n` matrix, and the
//! scalings are flat arrays (`w̄`, `η`, `λ`), so that each operation is one loop over the
//! groups with no per-block dispatch through `Scaling`, `Data` and closures, and the
//! per-group loops are compiled for the grasp shapes as constants (`with_shape!`). The
//! arithmetic is the general kernel's up to the order of some sums and of the Ruiz updates
//! (Jacobi here, in place there), so the iterates agree to rounding (tests
//! `crates/ipm/tests/grouped.rs`), not to the bit.
//!
//! A group may hold several blocks on the same run of variables (the soft-linear model's two
//! SOC blocks on a contact's four variables): `M_g` is then their sum. When every group is a
//! single block of one grasp shape (`Grouped::uniform`), the hot loops run over fixed-size
//! chunks instead (`with_uniform!`): the same operations in the same order, so the same bits
//! (unit tests below).

use crate::cones::{
    nonneg_scaling, nonneg_step, soc_lambda_div, soc_lambda_div_lanes, soc_lambda_sq, soc_max_step,
    soc_max_step_lanes, soc_min, soc_scaling, soc_scaling_lanes, soc_w, soc_w_lanes, soc_w2,
    soc_w2_lanes,
};
use crate::data::{add_rows_t, rows_dot};
use crate::dense;
use crate::kernel::{Kernel, split_into};
use crate::kkt::{DELTA, EPS, RUIZ_TOL, Reduced, Refined, Refinement, SEPARABLE_RUIZ_PASSES};
use crate::lanes::{F2, Lane, load_cols};
use crate::{ConeKind, ConicProblem, KktMethod, NewtonSystem, Settings};

/// Runs `$body` with `$D`, `$K` bound to a group's order and variable count, as literal
/// constants for the grasp shapes (point cone 3 × 3, soft-elliptic 4 × 4, pyramid 5 × 3,
/// and 6 × 4) so that the inlined loops unroll, and as the values otherwise.
macro_rules! with_shape {
    ($d:expr, $k:expr, |$D:ident, $K:ident| $body:expr) => {
        match ($d, $k) {
            (3, 3) => {
                let ($D, $K) = (3, 3);
                $body
            }
            (4, 4) => {
                let ($D, $K) = (4, 4);
                $body
            }
            (5, 3) => {
                let ($D, $K) = (5, 3);
                $body
            }
            (6, 4) => {
                let ($D, $K) = (6, 4);
                $body
            }
            ($D, $K) => $body,
        }
    };
}

/// `$body` with `$D` the SOC order `$d` as a literal for the grasp cones (3, 4), so that
/// the inlined SOC functions of `cones.rs` unroll; the same operations, so the same bits.
macro_rules! soc_order {
    ($d:expr, |$D:ident| $body:expr) => {
        match $d {
            3 => {
                let $D = 3;
                $body
            }
            4 => {
                let $D = 4;
                $body
            }
            $D => $body,
        }
    };
}

/// `Some($body)` with `$D`, `$K`, `$SOC` bound to the shape of a uniform kernel
/// ([`Grouped::uniform`]) as constants, `None` when the groups differ or have another shape.
macro_rules! with_uniform {
    (@shape $d:literal, $k:literal, $soc:literal, |$D:ident, $K:ident, $SOC:ident| $body:expr) => {{
        #[allow(dead_code)]
        const $D: usize = $d;
        #[allow(dead_code)]
        const $K: usize = $k;
        #[allow(dead_code)]
        const $SOC: bool = $soc;
        Some($body)
    }};
    ($u:expr, |$D:ident, $K:ident, $SOC:ident| $body:expr) => {
        match $u {
            Some((ConeKind::Soc, 3, 3)) => with_uniform!(@shape 3, 3, true, |$D, $K, $SOC| $body),
            Some((ConeKind::Soc, 4, 4)) => with_uniform!(@shape 4, 4, true, |$D, $K, $SOC| $body),
            Some((ConeKind::NonNeg, 5, 3)) => {
                with_uniform!(@shape 5, 3, false, |$D, $K, $SOC| $body)
            }
            _ => None,
        }
    };
}

/// The first and last variable of a cone block this kernel takes (orthant, or SOC up to
/// `SOC_MAX`, with at least one entry).
fn group_vars(blk: &crate::Block) -> Option<(usize, usize)> {
    let kind_ok = blk.kind == ConeKind::NonNeg || (blk.kind == ConeKind::Soc && blk.dim <= SOC_MAX);
    if !kind_ok {
        return None;
    }
    let lo = blk.a.iter().map(|e| e.var).min()?;
    let hi = blk.a.iter().map(|e| e.var).max()?;
    Some((lo, hi))
}

/// `out = A_gᵀ t` (`A_g` column-major `d × k`, `t` the group's rows); `out += A_gᵀ t` when
/// `add` (the second block on a run of variables). In [`Lane`]s: one group or two.
#[inline(always)]
fn at_group<L: Lane>(a: &[L], d: usize, k: usize, t: &[L], out: &mut [L], add: bool) {
    let (a, t) = (&a[..d * k], &t[..d]);
    for c in 0..k {
        // `Σ_r` from the first product: the bits of `.sum()`, whose `−0 + p` is `p`
        let v = (1..d).fold(a[c * d] * t[0], |s, r| s + a[r + c * d] * t[r]);
        out[c] = if add { out[c] + v } else { v };
    }
}

/// `out = A_g x` (`x` the group's variables), in [`Lane`]s.
#[inline(always)]
fn a_group<L: Lane>(a: &[L], d: usize, k: usize, x: &[L], out: &mut [L]) {
    let (a, x, out) = (&a[..d * k], &x[..k], &mut out[..d]);
    for r in 0..d {
        out[r] = (1..k).fold(a[r] * x[0], |s, c| s + a[r + c * d] * x[c]);
    }
}

/// `max(r, |e|)` as one comparison (no NaN rules: a NaN in the matrix fails the factor's
/// finiteness test).
#[inline(always)]
fn max_abs(r: f64, e: f64) -> f64 {
    let a = e.abs();
    if a > r { a } else { r }
}

/// One Ruiz pass over the `k × k` block `M_g`: `f` holds the max of each row's `Ẽ` column
/// on entry and the row's factor `1/sqrt(max)` on exit, `M_g ← F M_g F`; true if every
/// factor is within `RUIZ_TOL` of 1.
#[inline(always)]
fn ruiz_group(m: &mut [f64], k: usize, f: &mut [f64], fac: impl Fn(f64) -> f64) -> bool {
    let (m, f) = (&mut m[..k * k], &mut f[..k]);
    let mut done = true;
    for a in 0..k {
        let mut r = f[a];
        for b in 0..k {
            r = max_abs(r, m[a + b * k]);
        }
        f[a] = fac(r);
        done &= (f[a] - 1.0).abs() <= RUIZ_TOL;
    }
    for b in 0..k {
        for a in 0..k {
            m[a + b * k] *= f[a] * f[b];
        }
    }
    done
}

/// `M = BᵀB` (`B` column-major `d × k`, `M` `k × k`, both triangles); `M += BᵀB` when `add`.
#[inline(always)]
fn gram_group(B: &[f64], d: usize, k: usize, m: &mut [f64], add: bool) {
    let (B, m) = (&B[..d * k], &mut m[..k * k]);
    for p in 0..k {
        for q in 0..=p {
            let mut v: f64 = (0..d).map(|r| B[r + p * d] * B[r + q * d]).sum();
            if add {
                v += m[p + q * k];
            }
            m[p + q * k] = v;
            m[q + p * k] = v;
        }
    }
}

/// SOC blocks up to this order (the grasp cones have order 3 or 4); `W²u` then needs no
/// scratch beyond the stack.
const SOC_MAX: usize = 16;

/// One cone block and the variables it touches.
#[derive(Clone, Debug)]
struct Group {
    kind: ConeKind,
    /// Offset of the block's rows in the flat `s`/`z` space, and its order.
    row: usize,
    d: usize,
    /// First variable and number of variables.
    var: usize,
    k: usize,
    /// Offset of `A_g` (`d × k`, column-major) in `Grouped::a`, of `M_g` (`k × k`) in
    /// `Grouped::mg`.
    a_off: usize,
    m_off: usize,
    /// Whether this block is the first / the last on its run of variables (a soft-linear
    /// contact has two blocks on one run; they share `var`, `k` and `M_g`).
    first: bool,
    last: bool,
}

pub(crate) struct Grouped {
    n: usize,
    len: usize,
    /// Whether block 0 is the Zero block of the equality rows, and its order.
    has_eq: bool,
    m_eq: usize,
    degree: usize,
    q: Vec<f64>,
    b: Vec<f64>,
    groups: Vec<Group>,
    /// The groups' common shape `(kind, d, k)` when every group is a single block of the
    /// same kind and size (a grasp of one friction model other than soft-linear): the
    /// hottest loops then run over fixed-size chunks ([`Grouped::solve_uniform`]).
    uniform: Option<(ConeKind, usize, usize)>,
    a: Vec<f64>,
    /// The equality rows `E` (rows `0..m_eq` of the flat space), dense row-major
    /// `m_eq × n` (the grasp matrix `W`: six dense rows).
    e: Vec<f64>,
    /// NonNeg rows: `w = sqrt(s/z)`; SOC blocks: the scaling point `w̄`. `λ` on every cone
    /// row; `η` per group (1 on the orthant).
    w: Vec<f64>,
    lambda: Vec<f64>,
    eta: Vec<f64>,
    /// Per-group factors of the equilibrated `M̃_g + δI`, the variables' Ruiz scaling `R`,
    /// the scaled `Ẽ = D E R` and `Ỹᵀ = (M̃^{-1} Ẽᵀ)ᵀ` (both laid out as `e`), the factor of
    /// `Ẽ Ỹ + δI` and the equality rows' scaling `D`.
    mg: Vec<f64>,
    js: Vec<f64>,
    es: Vec<f64>,
    y: Vec<f64>,
    sch: Vec<f64>,
    ss: Vec<f64>,
    static_reg: f64,
    /// Whether `Ẽ = E` (the last factorisation ran no Ruiz pass): `Ẽ` is then read from
    /// `e`, and `es` is not kept up to date.
    es_is_e: bool,
    /// Whether `factor` runs the Ruiz passes (off for the lean first pass,
    /// `Settings::lean_pass`).
    equilibrate: bool,
    // buffers
    t: Vec<f64>,
    adx: Vec<f64>,
    veq: Vec<f64>,
    /// The Ruiz factors of one pass, per variable.
    fv: Vec<f64>,
    /// `d × k` (`W^{-1} A_g`) and one column of the largest group.
    bm: Vec<f64>,
    col: Vec<f64>,
    refinement: Refinement,
}

impl Grouped {
    /// The kernel for `problem` (validated) if the settings leave the method to the solver
    /// and the problem has the shape: an optional leading Zero block, then NonNeg/SOC blocks
    /// whose variables are consecutive runs `0..k₁, k₁..k₁+k₂, …` covering all variables.
    /// Any size; the solver falls back to the general kernel when this one ends without an
    /// answer (`solver.rs`, `run`).
    pub fn new(problem: &ConicProblem, st: &Settings) -> Option<Grouped> {
        if st.kkt != KktMethod::Auto || problem.blocks.is_empty() {
            return None;
        }
        let n = problem.n;
        let blocks = &problem.blocks;
        let has_eq = blocks[0].kind == ConeKind::Zero;
        let m_eq = if has_eq { blocks[0].dim } else { 0 };
        let cones = &blocks[usize::from(has_eq)..];
        if cones.is_empty() {
            return None;
        }
        let mut groups: Vec<Group> = Vec::with_capacity(cones.len());
        let (mut row, mut var, mut a_len, mut m_len, mut kmax, mut degree) = (m_eq, 0, 0, 0, 0, 0);
        for blk in cones {
            let (lo, hi) = group_vars(blk)?;
            let d = blk.dim;
            // another block on the run of the last one
            if let Some(prev) = groups
                .last_mut()
                .filter(|g| g.var == lo && g.var + g.k == hi + 1)
            {
                prev.last = false;
                let g = Group {
                    kind: blk.kind,
                    row,
                    d,
                    a_off: a_len,
                    first: false,
                    last: true,
                    ..prev.clone()
                };
                row += d;
                a_len += d * g.k;
                degree += blk.degree();
                groups.push(g);
                continue;
            }
            if lo != var {
                return None;
            }
            let k = hi + 1 - lo;
            groups.push(Group {
                kind: blk.kind,
                row,
                d,
                var,
                k,
                a_off: a_len,
                m_off: m_len,
                first: true,
                last: true,
            });
            row += d;
            var += k;
            a_len += d * k;
            m_len += k * k;
            kmax = kmax.max(k);
            degree += blk.degree();
        }
        if var != n {
            return None;
        }
        let len = row;
        let dmax = groups.iter().map(|g| g.d).max().unwrap_or(0);
        let g0 = &groups[0];
        let uniform = groups
            .iter()
            .all(|g| g.first && g.last && (g.kind, g.d, g.k) == (g0.kind, g0.d, g0.k))
            .then_some((g0.kind, g0.d, g0.k));
        let mut k = Grouped {
            n,
            len,
            has_eq,
            m_eq,
            degree,
            q: vec![0.0; n],
            b: vec![0.0; len],
            eta: vec![1.0; groups.len()],
            groups,
            uniform,
            a: vec![0.0; a_len],
            es: vec![0.0; n * m_eq],
            y: vec![0.0; n * m_eq],
            e: vec![0.0; n * m_eq],
            w: vec![1.0; len],
            lambda: vec![1.0; len],
            mg: vec![0.0; m_len],
            js: vec![1.0; n],
            sch: vec![0.0; m_eq * m_eq],
            ss: vec![1.0; m_eq],
            static_reg: st.static_reg,
            equilibrate: true,
            es_is_e: false,
            t: vec![0.0; len],
            adx: vec![0.0; len],
            veq: vec![0.0; m_eq],
            fv: vec![0.0; n],
            bm: vec![0.0; dmax * kmax],
            col: vec![0.0; dmax.max(kmax)],
            refinement: Refinement::new(n, len, st.refine_steps),
        };
        k.fill(problem, st);
        Some(k)
    }

    /// Takes over the data of `problem` if it has this kernel's shape (the same blocks on
    /// the same runs of variables) and the settings still leave the method to the solver;
    /// false (and the kernel unusable until the next successful load) otherwise. Allocates
    /// nothing: the per-thread cache of the solver (`solver.rs`) reuses the kernel for the
    /// next problem of the same grasp shape (the vertices of a sweep, a control loop).
    pub fn load(&mut self, problem: &ConicProblem, st: &Settings) -> bool {
        let blocks = &problem.blocks;
        let has_eq = blocks.first().is_some_and(|b| b.kind == ConeKind::Zero);
        let fits = st.kkt == KktMethod::Auto
            && problem.n == self.n
            && has_eq == self.has_eq
            && (!has_eq || blocks[0].dim == self.m_eq)
            && blocks.len() == self.groups.len() + usize::from(has_eq)
            && blocks[usize::from(has_eq)..]
                .iter()
                .zip(&self.groups)
                .all(|(blk, g)| {
                    blk.kind == g.kind
                        && blk.dim == g.d
                        && group_vars(blk) == Some((g.var, g.var + g.k - 1))
                });
        if fits {
            self.fill(problem, st);
        }
        fits
    }

    /// Copies `A`, `b`, `q` and the settings of `problem` (of this kernel's shape) in, and
    /// resets the scalings to `W = I`.
    fn fill(&mut self, problem: &ConicProblem, st: &Settings) {
        let (n, m_eq) = (self.n, self.m_eq);
        let blocks = &problem.blocks;
        self.a.fill(0.0);
        for (blk, g) in blocks[usize::from(self.has_eq)..].iter().zip(&self.groups) {
            for en in &blk.a {
                self.a[g.a_off + en.row + (en.var - g.var) * g.d] += en.val;
            }
            self.b[g.row..g.row + g.d].copy_from_slice(&blk.b);
        }
        self.e.fill(0.0);
        if self.has_eq {
            self.b[..m_eq].copy_from_slice(&blocks[0].b);
            for en in &blocks[0].a {
                self.e[en.row * n + en.var] += en.val;
            }
        }
        self.q.copy_from_slice(&problem.q);
        self.es_is_e = false;
        self.static_reg = st.static_reg;
        self.refinement.steps = st.refine_steps;
        self.refinement.on = true;
        self.equilibrate = true;
        self.set_identity();
    }

    /// With or without the Ruiz equilibration of the saddle matrix in [`Kernel::factor`]
    /// (without: `Ẽ = E`, `M̃ = M`; the lean first pass of `solver.rs`).
    pub fn set_equilibrate(&mut self, on: bool) {
        self.equilibrate = on;
    }

    /// `out = H_g^{-1} u` (`inverse`) or `H_g u` on group `g`'s rows.
    fn h_group(&self, g: &Group, gi: usize, u: &[f64], out: &mut [f64], inverse: bool) {
        let r = g.row..g.row + g.d;
        match g.kind {
            ConeKind::NonNeg => {
                for ((o, &ui), &wi) in out[r.clone()].iter_mut().zip(&u[r.clone()]).zip(&self.w[r])
                {
                    *o = if inverse {
                        ui / (wi * wi)
                    } else {
                        ui * wi * wi
                    };
                }
            }
            _ => {
                let (w, eta) = (&self.w[..], self.eta[gi]);
                soc_order!(g.d, |D| soc_h((g.row, D, eta), w, u, out, inverse))
            }
        }
    }
}

impl Grouped {
    /// The equality rows of a reduced solve, `x̃ = M̃^{-1} x̃` given in `dx`:
    /// `S̃ Δỹ = Ẽ ũ − D r_eq`, `Δx̃ = ũ − Ỹ Δỹ`, `Δx = R Δx̃` (into `dx`), `Δz_eq = D Δỹ` and
    /// `(A Δx)_eq = E Δx`. Without equilibration `R = I` and the products by it are skipped.
    fn solve_equalities(&mut self, rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        let (n, m_eq) = (self.n, self.m_eq);
        let x = &mut dx[..n];
        let veq = &mut self.veq[..m_eq];
        let es = if self.es_is_e { &self.e } else { &self.es };
        rows_dot(es, n, x, veq);
        for ((v, r), s) in veq.iter_mut().zip(rz).zip(&self.ss) {
            *v -= r * s;
        }
        dense::ldlt_solve(&self.sch, m_eq, veq);
        // x −= Ỹ Δỹ, row after row (as x + Ỹᵢ(−Δỹᵢ): the same bits)
        for ((d, v), s) in dz.iter_mut().zip(veq.iter_mut()).zip(&self.ss) {
            *d = *v * s;
            *v = -*v;
        }
        add_rows_t(&self.y, n, veq, x);
        if self.equilibrate {
            for (xv, s) in x.iter_mut().zip(&self.js) {
                *xv *= s;
            }
        }
        rows_dot(&self.e, n, x, &mut self.adx[..m_eq]);
    }

    /// [`Reduced::solve_reduced`] for a uniform kernel ([`Grouped::uniform`]) of `K`
    /// variables and `D` rows per group, SOC or orthant: the same operations in the same
    /// order (so the same bits) over fixed-size chunks, without the per-group dispatch, two
    /// groups at a time in [`F2`] lanes (an odd last group alone).
    fn solve_uniform<const D: usize, const K: usize, const SOC: bool>(
        &mut self,
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        let (m_eq, n, ng) = (self.m_eq, self.n, self.groups.len());
        let rows = m_eq..m_eq + ng * D;
        let equilibrate = self.equilibrate;
        // taken out for the loops, which read the other buffers (moved, not copied)
        let (mut t_buf, mut adx_buf) = (std::mem::take(&mut self.t), std::mem::take(&mut self.adx));
        {
            let data = self.group_data::<D, K>();
            let t = &mut t_buf[rows.clone()];
            let (rz, rx, dx) = (&rz[rows.clone()], &rx[..n], &mut dx[..n]);
            let pairs = data
                .pairs()
                .zip(t.chunks_exact_mut(2 * D))
                .zip(rz.chunks_exact(2 * D).zip(rx.chunks_exact(2 * K)))
                .zip(dx.chunks_exact_mut(2 * K));
            for (((g, t), (rz, rx)), dx) in pairs {
                solve_groups::<F2, D, K, SOC>(&g, rz, rx, t, dx, equilibrate);
            }
            if ng % 2 == 1 {
                let (r, v) = ((ng - 1) * D..ng * D, (ng - 1) * K..ng * K);
                let g = data.group(ng - 1);
                solve_groups::<f64, D, K, SOC>(
                    &g,
                    &rz[r.clone()],
                    &rx[v.clone()],
                    &mut t[r],
                    &mut dx[v],
                    equilibrate,
                );
            }
        }
        self.adx = adx_buf;
        self.solve_equalities(rz, dx, dz);
        adx_buf = std::mem::take(&mut self.adx);
        let data = self.group_data::<D, K>();
        let (t, adx) = (&t_buf[rows.clone()], &mut adx_buf[rows.clone()]);
        let (dx, dz) = (&dx[..n], &mut dz[rows]);
        let pairs = data
            .pairs()
            .zip(t.chunks_exact(2 * D).zip(dx.chunks_exact(2 * K)))
            .zip(adx.chunks_exact_mut(2 * D).zip(dz.chunks_exact_mut(2 * D)));
        for ((g, (t, dx)), (adx, dz)) in pairs {
            finish_groups::<F2, D, K, SOC>(&g, t, dx, adx, dz);
        }
        if ng % 2 == 1 {
            let (r, v) = ((ng - 1) * D..ng * D, (ng - 1) * K..ng * K);
            let g = data.group(ng - 1);
            finish_groups::<f64, D, K, SOC>(
                &g,
                &t[r.clone()],
                &dx[v],
                &mut adx[r.clone()],
                &mut dz[r],
            );
        }
        (self.t, self.adx) = (t_buf, adx_buf);
    }

    /// The per-group data of a uniform kernel, for [`GroupData::pairs`] and
    /// [`GroupData::group`].
    fn group_data<const D: usize, const K: usize>(&self) -> GroupData<'_, D, K> {
        let (m_eq, ng) = (self.m_eq, self.groups.len());
        GroupData {
            w: &self.w[m_eq..m_eq + ng * D],
            eta: &self.eta[..ng],
            a: &self.a[..ng * D * K],
            mg: &self.mg[..ng * K * K],
            js: &self.js[..ng * K],
        }
    }

    /// `out = H u` on the cone rows of a uniform kernel (the refinement's residual), two
    /// groups at a time in [`F2`] lanes.
    fn h_uniform<const D: usize, const SOC: bool>(&self, u: &[f64], out: &mut [f64]) {
        let (m_eq, ng) = (self.m_eq, self.groups.len());
        let rows = m_eq..m_eq + ng * D;
        let (w, eta) = (&self.w[rows.clone()], &self.eta[..ng]);
        let (u, out) = (&u[rows.clone()], &mut out[rows]);
        let pairs = w
            .chunks_exact(2 * D)
            .zip(eta.chunks_exact(2))
            .zip(u.chunks_exact(2 * D).zip(out.chunks_exact_mut(2 * D)));
        for ((w, eta), (u, o)) in pairs {
            h_groups::<F2, D, SOC>(w, eta, u, o);
        }
        if ng % 2 == 1 {
            let (g, r) = (ng - 1, (ng - 1) * D..ng * D);
            h_groups::<f64, D, SOC>(&w[r.clone()], &eta[g..], &u[r.clone()], &mut out[r]);
        }
    }

    /// [`Kernel::update`] of a uniform kernel (SOC blocks two at a time in [`F2`] lanes).
    fn update_uniform<const D: usize, const SOC: bool>(&mut self, s: &[f64], z: &[f64]) -> bool {
        let (m_eq, ng) = (self.m_eq, self.groups.len());
        let rows = m_eq..m_eq + ng * D;
        let (s, z) = (&s[rows.clone()], &z[rows.clone()]);
        let (w, lambda) = (&mut self.w[rows.clone()], &mut self.lambda[rows]);
        if !SOC {
            return nonneg_scaling(s, z, w, lambda).is_ok();
        }
        let eta = &mut self.eta[..ng];
        let pairs = s
            .chunks_exact(2 * D)
            .zip(z.chunks_exact(2 * D))
            .zip(
                w.chunks_exact_mut(2 * D)
                    .zip(lambda.chunks_exact_mut(2 * D)),
            )
            .zip(eta.chunks_exact_mut(2));
        for (((s, z), (w, l)), eta) in pairs {
            if !scaling_groups::<F2, D>((s, z), (w, l), eta) {
                return false;
            }
        }
        if ng % 2 == 1 {
            let (g, r) = (ng - 1, (ng - 1) * D..ng * D);
            let (sz, wl) = (
                (&s[r.clone()], &z[r.clone()]),
                (&mut w[r.clone()], &mut lambda[r]),
            );
            return scaling_groups::<f64, D>(sz, wl, &mut eta[g..]);
        }
        true
    }

    /// [`Kernel::scaled_max_step`] of a uniform kernel.
    fn max_step_uniform<const D: usize, const SOC: bool>(
        &self,
        ds: &[f64],
        dz: &[f64],
        s_t: &mut [f64],
        z_t: &mut [f64],
    ) -> f64 {
        let m_eq = self.m_eq;
        if !SOC {
            // every cone row is an orthant row: one pass, the same minima in the same order
            let r = m_eq..self.len;
            let scaling = (&self.w[r.clone()], &self.lambda[r.clone()]);
            let (s_r, z_r) = (&mut s_t[r.clone()], &mut z_t[r.clone()]);
            return nonneg_step(scaling, (&ds[r.clone()], &dz[r]), s_r, z_r);
        }
        // two groups at a time in `F2` lanes: the scaled directions and each group's step;
        // the minimum then group after group (soc_step's operations, in its order)
        let ng = self.groups.len();
        let rows = m_eq..m_eq + ng * D;
        let (w, eta, l) = (
            &self.w[rows.clone()],
            &self.eta[..ng],
            &self.lambda[rows.clone()],
        );
        let (ds, dz) = (&ds[rows.clone()], &dz[rows.clone()]);
        let (s_t, z_t) = (&mut s_t[rows.clone()], &mut z_t[rows]);
        let pairs = w
            .chunks_exact(2 * D)
            .zip(eta.chunks_exact(2).zip(l.chunks_exact(2 * D)))
            .zip(ds.chunks_exact(2 * D).zip(dz.chunks_exact(2 * D)))
            .zip(s_t.chunks_exact_mut(2 * D).zip(z_t.chunks_exact_mut(2 * D)));
        let mut a = f64::INFINITY;
        for (((w, (eta, l)), d), t) in pairs {
            let step = step_groups::<F2, D>((w, eta, l), d, t);
            F2::each(step, |v| a = a.min(v));
        }
        if ng % 2 == 1 {
            let (g, r) = (ng - 1, (ng - 1) * D..ng * D);
            let (d, t) = (
                (&ds[r.clone()], &dz[r.clone()]),
                (&mut s_t[r.clone()], &mut z_t[r.clone()]),
            );
            a = a.min(step_groups::<f64, D>(
                (&w[r.clone()], &eta[g..], &l[r]),
                d,
                t,
            ));
        }
        a
    }

    /// `M_g = BᵀB` with `B = W_g^{-1} A_g` for every group of a uniform kernel (the first
    /// loop of [`Kernel::factor`]), two groups at a time in [`F2`] lanes.
    fn gram_uniform<const D: usize, const K: usize, const SOC: bool>(&mut self) {
        let (m_eq, ng) = (self.m_eq, self.groups.len());
        let (w, eta) = (&self.w[m_eq..m_eq + ng * D], &self.eta[..ng]);
        let (a, mg) = (&self.a[..ng * D * K], &mut self.mg[..ng * K * K]);
        let pairs = w.chunks_exact(2 * D).zip(eta.chunks_exact(2)).zip(
            a.chunks_exact(2 * D * K)
                .zip(mg.chunks_exact_mut(2 * K * K)),
        );
        for ((w, eta), (a, m)) in pairs {
            gram_groups::<F2, D, K, SOC>(w, eta, a, m);
        }
        if ng % 2 == 1 {
            let g = ng - 1;
            let (w, a) = (&w[g * D..], &a[g * D * K..]);
            gram_groups::<f64, D, K, SOC>(w, &eta[g..], a, &mut mg[g * K * K..]);
        }
    }

    /// `M̃_g + δI` factored and `Ỹ`'s rows solved for every group of a uniform kernel (the
    /// last group loop of [`Kernel::factor`]), two groups at a time in [`F2`] lanes; the
    /// count of replaced pivots.
    fn factor_uniform<const K: usize>(&mut self) -> usize {
        let ng = self.groups.len();
        let fac = FactorData {
            n: self.n,
            m_eq: self.m_eq,
            reg: self.static_reg,
            es: if self.es_is_e { &self.e } else { &self.es },
        };
        let (mg, y) = (&mut self.mg[..ng * K * K], &mut self.y);
        let mut count = 0;
        for (p, m) in mg.chunks_exact_mut(2 * K * K).enumerate() {
            count += fac.groups::<F2, K>(2 * p, m, y);
        }
        if ng % 2 == 1 {
            let g = ng - 1;
            count += fac.groups::<f64, K>(g, &mut mg[g * K * K..], y);
        }
        count
    }
}

/// The per-group data of a uniform kernel of `D` rows and `K` variables per group, cut to
/// the groups: one group's or two groups' chunks at a time, each of a length the compiler
/// knows (no bounds checks inside the loops).
struct GroupData<'a, const D: usize, const K: usize> {
    w: &'a [f64],
    eta: &'a [f64],
    a: &'a [f64],
    mg: &'a [f64],
    js: &'a [f64],
}

impl<'a, const D: usize, const K: usize> GroupData<'a, D, K> {
    /// Groups `2i, 2i + 1` for every `i` (the last group left out when their number is odd).
    fn pairs(&self) -> impl Iterator<Item = GroupData<'a, D, K>> + use<'a, D, K> {
        let (w, eta) = (self.w.chunks_exact(2 * D), self.eta.chunks_exact(2));
        let (a, mg, js) = (
            self.a.chunks_exact(2 * D * K),
            self.mg.chunks_exact(2 * K * K),
            self.js.chunks_exact(2 * K),
        );
        w.zip(eta)
            .zip(a.zip(mg).zip(js))
            .map(|((w, eta), ((a, mg), js))| GroupData { w, eta, a, mg, js })
    }

    /// Group `g` alone.
    fn group(&self, g: usize) -> GroupData<'a, D, K> {
        GroupData {
            w: &self.w[g * D..(g + 1) * D],
            eta: &self.eta[g..g + 1],
            a: &self.a[g * D * K..(g + 1) * D * K],
            mg: &self.mg[g * K * K..(g + 1) * K * K],
            js: &self.js[g * K..(g + 1) * K],
        }
    }

    /// `H_g^{-1} u` on these groups.
    #[inline(always)]
    fn h_inv<L: Lane, const SOC: bool>(&self, u: &[L; D]) -> [L; D] {
        let w: [L; D] = L::load(self.w, 0, D);
        if SOC {
            let [eta] = L::load::<1>(self.eta, 0, 1);
            soc_w2_lanes(&w, eta, u, true)
        } else {
            std::array::from_fn(|r| u[r] / (w[r] * w[r]))
        }
    }
}

/// `M_g = BᵀB`, `B = W_g^{-1} A_g`, of one group's or two groups' chunks (`L`) into `m`.
#[inline(always)]
fn gram_groups<L: Lane, const D: usize, const K: usize, const SOC: bool>(
    w: &[f64],
    eta: &[f64],
    a: &[f64],
    m: &mut [f64],
) {
    let w: [L; D] = L::load(w, 0, D);
    let a = load_cols::<L, D, K>(a, 0, D * K);
    let B: [[L; D]; K] = if SOC {
        let [eta] = L::load::<1>(eta, 0, 1);
        a.map(|col| soc_w_lanes(&w, eta, &col, true))
    } else {
        a.map(|col| std::array::from_fn(|r| col[r] / w[r]))
    };
    let mut cols = [[L::splat(0.0); K]; K];
    for p in 0..K {
        for q in 0..=p {
            // `Σ_r` from the first product, as `gram_group`'s `.sum()`
            let v = (1..D).fold(B[p][0] * B[q][0], |s, r| s + B[p][r] * B[q][r]);
            cols[q][p] = v;
            cols[p][q] = v;
        }
    }
    for (c, col) in cols.iter().enumerate() {
        L::store(col, m, c * K, K * K);
    }
}

/// `out = A_gᵀ z` on one group's or two groups' chunks (`L`).
#[inline(always)]
fn at_groups<L: Lane, const D: usize, const K: usize>(a: &[f64], z: &[f64], out: &mut [f64]) {
    let a = load_cols::<L, D, K>(a, 0, D * K);
    let mut x = [L::splat(0.0); K];
    at_group(
        a.as_flattened(),
        D,
        K,
        &L::load::<D>(z, 0, D),
        &mut x,
        false,
    );
    L::store(&x, out, 0, K);
}

/// The NT scaling of one SOC group's or two groups' chunks (`L`): `w̄`, `λ` and `η`; false
/// unless every block is interior.
#[inline(always)]
fn scaling_groups<L: Lane, const D: usize>(
    (s, z): (&[f64], &[f64]),
    (w_out, l_out): (&mut [f64], &mut [f64]),
    eta_out: &mut [f64],
) -> bool {
    let (s, z): ([L; D], [L; D]) = (L::load(s, 0, D), L::load(z, 0, D));
    let (mut w, mut l) = ([L::splat(0.0); D], [L::splat(0.0); D]);
    let Some(eta) = soc_scaling_lanes(&s, &z, &mut w, &mut l) else {
        return false;
    };
    L::store(&w, w_out, 0, D);
    L::store(&l, l_out, 0, D);
    L::store(&[eta], eta_out, 0, 1);
    true
}

/// The scaled directions `W^{-T}Δs`, `WΔz` of one SOC group's or two groups' chunks (`L`),
/// and each group's step to the boundary `min(step(λ, W^{-T}Δs), step(λ, WΔz))`.
#[inline(always)]
fn step_groups<L: Lane, const D: usize>(
    (w, eta, l): (&[f64], &[f64], &[f64]),
    (ds, dz): (&[f64], &[f64]),
    (s_t, z_t): (&mut [f64], &mut [f64]),
) -> L {
    let (w, l): ([L; D], [L; D]) = (L::load(w, 0, D), L::load(l, 0, D));
    let [eta] = L::load::<1>(eta, 0, 1);
    let s = soc_w_lanes(&w, eta, &L::load(ds, 0, D), true);
    let z = soc_w_lanes(&w, eta, &L::load(dz, 0, D), false);
    L::store(&s, s_t, 0, D);
    L::store(&z, z_t, 0, D);
    L::min(soc_max_step_lanes(&l, &s), soc_max_step_lanes(&l, &z))
}

/// `Wᵀ(λ \ d)` on one group's or two groups' chunks (`L`).
#[inline(always)]
fn lambda_div_groups<L: Lane, const D: usize, const SOC: bool>(
    (l, w, eta): (&[f64], &[f64], &[f64]),
    ds: &[f64],
    out: &mut [f64],
) {
    let (l, w, d): ([L; D], [L; D], [L; D]) =
        (L::load(l, 0, D), L::load(w, 0, D), L::load(ds, 0, D));
    let o = if SOC {
        let [eta] = L::load::<1>(eta, 0, 1);
        soc_w_lanes(&w, eta, &soc_lambda_div_lanes(&l, &d), false)
    } else {
        std::array::from_fn(|r| d[r] / l[r] * w[r])
    };
    L::store(&o, out, 0, D);
}

/// `H u` on one group's or two groups' chunks (`L`).
#[inline(always)]
fn h_groups<L: Lane, const D: usize, const SOC: bool>(
    w: &[f64],
    eta: &[f64],
    u: &[f64],
    out: &mut [f64],
) {
    let (w, u): ([L; D], [L; D]) = (L::load(w, 0, D), L::load(u, 0, D));
    let o = if SOC {
        let [eta] = L::load::<1>(eta, 0, 1);
        soc_w2_lanes(&w, eta, &u, false)
    } else {
        std::array::from_fn(|r| u[r] * w[r] * w[r])
    };
    L::store(&o, out, 0, D);
}

/// What the factorisation of the groups of a uniform kernel reads besides `M_g`.
struct FactorData<'a> {
    n: usize,
    m_eq: usize,
    reg: f64,
    es: &'a [f64],
}

impl FactorData<'_> {
    /// `M̃_g + δI` of group `g` (and `g + 1`, lanes `L`) factored in place in `m`, and its
    /// rows of `Ỹᵀ = M̃^{-1} Ẽᵀ` into `y`; the count of replaced pivots.
    #[inline(always)]
    fn groups<L: Lane, const K: usize>(&self, g: usize, m: &mut [f64], y: &mut [f64]) -> usize {
        let mut cols = load_cols::<L, K, K>(m, 0, K * K);
        for (b, col) in cols.iter_mut().enumerate() {
            col[b] = col[b] + L::splat(self.reg);
        }
        let count = dense::ldlt_lanes::<L, K>(cols.as_flattened_mut(), |_| 1.0, EPS, DELTA);
        for (c, col) in cols.iter().enumerate() {
            L::store(col, m, c * K, K * K);
        }
        for i in 0..self.m_eq {
            let at = i * self.n + g * K;
            let mut row: [L; K] = L::load(self.es, at, K);
            dense::ldlt_solve_lanes(cols.as_flattened(), &mut row);
            L::store(&row, y, at, K);
        }
        count
    }
}

/// The group part of a uniform reduced solve on one group's or two groups' chunks (`L`):
/// `t = H^{-1} r_z`, `x̃ = R (r_x + Aᵀ t)`, `ũ = M̃^{-1} x̃` into `dx`.
#[inline(always)]
fn solve_groups<L: Lane, const D: usize, const K: usize, const SOC: bool>(
    g: &GroupData<'_, D, K>,
    rz: &[f64],
    rx: &[f64],
    t_out: &mut [f64],
    dx: &mut [f64],
    equilibrate: bool,
) {
    let t = g.h_inv::<L, SOC>(&L::load(rz, 0, D));
    L::store(&t, t_out, 0, D);
    let a = load_cols::<L, D, K>(g.a, 0, D * K);
    let mut x = [L::splat(0.0); K];
    at_group(a.as_flattened(), D, K, &t, &mut x, false);
    let rxg: [L; K] = L::load(rx, 0, K);
    if equilibrate {
        let js: [L; K] = L::load(g.js, 0, K);
        for c in 0..K {
            x[c] = (rxg[c] + x[c]) * js[c];
        }
    } else {
        // R = I: the same values without the products by 1
        for c in 0..K {
            x[c] = x[c] + rxg[c];
        }
    }
    let m = load_cols::<L, K, K>(g.mg, 0, K * K);
    dense::ldlt_solve_lanes(m.as_flattened(), &mut x);
    L::store(&x, dx, 0, K);
}

/// The rest of a uniform reduced solve on one group's or two groups' chunks:
/// `Δz_g = H_g^{-1}(A_g Δx_g) − t_g`, with `A_g Δx_g` into `adx`.
#[inline(always)]
fn finish_groups<L: Lane, const D: usize, const K: usize, const SOC: bool>(
    g: &GroupData<'_, D, K>,
    t: &[f64],
    dx: &[f64],
    adx: &mut [f64],
    dz: &mut [f64],
) {
    let a = load_cols::<L, D, K>(g.a, 0, D * K);
    let mut ax = [L::splat(0.0); D];
    a_group(a.as_flattened(), D, K, &L::load::<K>(dx, 0, K), &mut ax);
    L::store(&ax, adx, 0, D);
    let mut dzg = g.h_inv::<L, SOC>(&ax);
    let t: [L; D] = L::load(t, 0, D);
    for r in 0..D {
        dzg[r] = dzg[r] - t[r];
    }
    L::store(&dzg, dz, 0, D);
}

/// `v[at..at + N]` as an array (one bounds check for the chunk).
#[inline(always)]
fn fixed<const N: usize>(v: &[f64], at: usize) -> &[f64; N] {
    v[at..at + N].try_into().expect("chunk of N")
}

/// `v[at..at + N]` as a mutable array.
#[inline(always)]
fn fixed_mut<const N: usize>(v: &mut [f64], at: usize) -> &mut [f64; N] {
    (&mut v[at..at + N]).try_into().expect("chunk of N")
}

impl Reduced for Grouped {
    /// One solve of the separable reduced system (no refinement); `A Δx` into `self.adx`.
    fn solve_reduced(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        if with_uniform!(self.uniform, |D, K, SOC| {
            self.solve_uniform::<D, K, SOC>(rx, rz, dx, dz)
        })
        .is_some()
        {
            return;
        }
        let n = self.n;
        let groups = std::mem::take(&mut self.groups);
        let mut t = std::mem::take(&mut self.t);
        // t = H^{-1} r_z on the cone rows; x̃ = R (r_x + Aᵀ t); ũ = M̃^{-1} x̃ group by group.
        for (gi, g) in groups.iter().enumerate() {
            self.h_group(g, gi, rz, &mut t, true);
            let (a, tg) = (&self.a[g.a_off..], &t[g.row..]);
            let x = &mut dx[g.var..g.var + g.k];
            let add = !g.first;
            if add {
                with_shape!(g.d, g.k, |D, K| at_group(a, D, K, tg, x, true));
            } else {
                with_shape!(g.d, g.k, |D, K| at_group(a, D, K, tg, x, false));
            }
            if !g.last {
                continue;
            }
            for c in 0..g.k {
                x[c] = (rx[g.var + c] + x[c]) * self.js[g.var + c];
            }
            let m = &self.mg[g.m_off..];
            with_shape!(g.k, g.k, |K, _K| dense::ldlt_solve(m, K, x));
        }
        self.solve_equalities(rz, dx, dz);
        let x = &dx[..n];
        // Δz_g = H_g^{-1}(A_g Δx_g) − t_g on the cone rows.
        for (gi, g) in groups.iter().enumerate() {
            let (a, xg) = (&self.a[g.a_off..], &x[g.var..]);
            let adx = &mut self.adx[g.row..g.row + g.d];
            with_shape!(g.d, g.k, |D, K| a_group(a, D, K, xg, adx));
            self.h_group(g, gi, &self.adx, dz, true);
            for (o, tv) in dz[g.row..g.row + g.d].iter_mut().zip(&t[g.row..]) {
                *o -= tv;
            }
        }
        self.t = t;
        self.groups = groups;
    }
    fn adx(&self) -> &[f64] {
        &self.adx
    }
    fn at_mul(&self, z: &[f64], out: &mut [f64]) {
        Kernel::at_mul(self, z, out);
    }
    fn h(&mut self, u: &[f64], out: &mut [f64]) {
        out[..self.m_eq].fill(0.0);
        if with_uniform!(self.uniform, |D, K, SOC| self.h_uniform::<D, SOC>(u, out)).is_some() {
            return;
        }
        for (gi, g) in self.groups.iter().enumerate() {
            self.h_group(g, gi, u, out, false);
        }
    }
}

impl Refined for Grouped {
    fn refinement(&mut self) -> &mut Refinement {
        &mut self.refinement
    }
}

impl Kernel for Grouped {
    fn n(&self) -> usize {
        self.n
    }
    fn len(&self) -> usize {
        self.len
    }
    fn degree(&self) -> usize {
        self.degree
    }
    fn m_eq(&self) -> usize {
        self.m_eq
    }
    fn q(&self) -> &[f64] {
        &self.q
    }
    fn b(&self) -> &[f64] {
        &self.b
    }
    fn method(&self) -> NewtonSystem {
        if self.equilibrate {
            NewtonSystem::Grouped
        } else {
            NewtonSystem::GroupedLean
        }
    }
    fn a_mul(&self, x: &[f64], out: &mut [f64]) {
        let (n, m_eq) = (self.n, self.m_eq);
        rows_dot(&self.e, n, x, &mut out[..m_eq]);
        for g in &self.groups {
            let (a, xg) = (&self.a[g.a_off..], &x[g.var..]);
            let o = &mut out[g.row..g.row + g.d];
            with_shape!(g.d, g.k, |D, K| a_group(a, D, K, xg, o));
        }
    }
    fn at_mul(&self, z: &[f64], out: &mut [f64]) {
        let (n, m_eq) = (self.n, self.m_eq);
        let uniform = with_uniform!(self.uniform, |D, K, SOC| {
            // two groups at a time in `F2` lanes
            let ng = self.groups.len();
            let (a, z, o) = (
                &self.a[..ng * D * K],
                &z[m_eq..m_eq + ng * D],
                &mut out[..ng * K],
            );
            let pairs = a
                .chunks_exact(2 * D * K)
                .zip(z.chunks_exact(2 * D).zip(o.chunks_exact_mut(2 * K)));
            for (a, (z, o)) in pairs {
                at_groups::<F2, D, K>(a, z, o);
            }
            if ng % 2 == 1 {
                let g = ng - 1;
                at_groups::<f64, D, K>(&a[g * D * K..], &z[g * D..], &mut o[g * K..]);
            }
        });
        for g in self.groups.iter().filter(|_| uniform.is_none()) {
            let (a, zg) = (&self.a[g.a_off..], &z[g.row..]);
            let (o, add) = (&mut out[g.var..g.var + g.k], !g.first);
            if add {
                with_shape!(g.d, g.k, |D, K| at_group(a, D, K, zg, o, true));
            } else {
                with_shape!(g.d, g.k, |D, K| at_group(a, D, K, zg, o, false));
            }
        }
        add_rows_t(&self.e, n, &z[..m_eq], out);
    }
    fn clear_eq(&self, v: &mut [f64]) {
        v[..self.m_eq].fill(0.0);
    }
    fn add_identity(&self, v: &mut [f64], t: f64) {
        for g in &self.groups {
            match g.kind {
                ConeKind::NonNeg => v[g.row..g.row + g.d].iter_mut().for_each(|x| *x += t),
                _ => v[g.row] += t,
            }
        }
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        let mut m = f64::INFINITY;
        for g in &self.groups {
            let r = &v[g.row..g.row + g.d];
            m = match g.kind {
                ConeKind::NonNeg => r.iter().fold(m, |a, &x| a.min(x)),
                _ => m.min(soc_min(r)),
            };
        }
        m
    }
    fn set_identity(&mut self) {
        self.eta.fill(1.0);
        for g in &self.groups {
            let r = g.row..g.row + g.d;
            match g.kind {
                ConeKind::NonNeg => {
                    self.w[r.clone()].fill(1.0);
                    self.lambda[r].fill(1.0);
                }
                _ => {
                    // w̄ = λ = e = (1, 0)
                    self.w[r.clone()].fill(0.0);
                    self.lambda[r].fill(0.0);
                    self.w[g.row] = 1.0;
                    self.lambda[g.row] = 1.0;
                }
            }
        }
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        if let Some(ok) = with_uniform!(self.uniform, |D, K, SOC| {
            self.update_uniform::<D, SOC>(s, z)
        }) {
            return ok;
        }
        for (g, eta) in self.groups.iter().zip(&mut self.eta) {
            let ok = match g.kind {
                ConeKind::NonNeg => {
                    let r = g.row..g.row + g.d;
                    let (w, lambda) = (&mut self.w[r.clone()], &mut self.lambda[r.clone()]);
                    nonneg_scaling(&s[r.clone()], &z[r], w, lambda).is_ok()
                }
                _ => soc_order!(g.d, |D| {
                    let r = g.row..g.row + D;
                    let (w, lambda) = (&mut self.w[r.clone()], &mut self.lambda[r.clone()]);
                    match soc_scaling(&s[r.clone()], &z[r], w, lambda) {
                        Ok(e) => {
                            *eta = e;
                            true
                        }
                        Err(_) => false,
                    }
                }),
            };
            if !ok {
                return false;
            }
        }
        true
    }
    fn factor(&mut self) -> usize {
        let (n, m_eq, reg) = (self.n, self.m_eq, self.static_reg);
        // M_g = A_gᵀ H_g^{-1} A_g = BᵀB with B = W_g^{-1} A_g (column by column on the SOC,
        // row by row on the orthant).
        let uniform = with_uniform!(self.uniform, |D, K, SOC| self.gram_uniform::<D, K, SOC>());
        for (gi, g) in self.groups.iter().enumerate().filter(|_| uniform.is_none()) {
            let (d, k) = (g.d, g.k);
            let a = &self.a[g.a_off..g.a_off + d * k];
            let B = &mut self.bm[..d * k];
            match g.kind {
                ConeKind::NonNeg => {
                    let w = &self.w[g.row..g.row + d];
                    for c in 0..k {
                        for r in 0..d {
                            B[r + c * d] = a[r + c * d] / w[r];
                        }
                    }
                }
                _ => soc_order!(d, |D| {
                    let w = &self.w[g.row..g.row + D];
                    for c in 0..k {
                        let col = c * D..(c + 1) * D;
                        soc_w(w, self.eta[gi], &a[col.clone()], &mut B[col], true);
                    }
                }),
            }
            let (m, add) = (&mut self.mg[g.m_off..g.m_off + k * k], !g.first);
            if add {
                with_shape!(d, k, |D, K| gram_group(B, D, K, m, true));
            } else {
                with_shape!(d, k, |D, K| gram_group(B, D, K, m, false));
            }
        }
        // Ruiz equilibration of the implicit saddle matrix [M Eᵀ; E 0], as the general
        // kernel's separable mode: variables scaled by `js`, equality rows by `ss`, so that
        // the rows of the scaled saddle matrix have unit max-norm. Each pass takes every
        // variable's factor from the matrix as the pass found it (Jacobi order, so that the
        // passes over `Ẽ` run along its rows).
        self.js.fill(1.0);
        self.ss.fill(1.0);
        // Without the Ruiz passes `Ẽ = E`: read from `e` (`es_is_e`), not copied.
        if self.equilibrate {
            self.es.copy_from_slice(&self.e);
        }
        self.es_is_e = !self.equilibrate;
        let fac = |r: f64| {
            if r > 0.0 && r.is_finite() {
                1.0 / r.sqrt()
            } else {
                1.0
            }
        };
        let f = &mut self.fv;
        let passes = if self.equilibrate {
            SEPARABLE_RUIZ_PASSES
        } else {
            0
        };
        for _ in 0..passes {
            // variable rows: the max over M_g's row and Ẽ's column
            f.fill(0.0);
            for i in 0..m_eq {
                for (r, e) in f.iter_mut().zip(&self.es[i * n..(i + 1) * n]) {
                    *r = max_abs(*r, *e);
                }
            }
            let mut done = true;
            for g in self.groups.iter().filter(|g| g.first) {
                let m = &mut self.mg[g.m_off..];
                let fg = &mut f[g.var..];
                done &= with_shape!(g.k, g.k, |K, _K| ruiz_group(m, K, fg, fac));
            }
            for (j, fv) in self.js.iter_mut().zip(f.iter()) {
                *j *= fv;
            }
            // equality rows: Ẽ's columns scaled, then its row maxima
            for i in 0..m_eq {
                let row = &mut self.es[i * n..(i + 1) * n];
                let mut r = 0.0f64;
                for (e, fv) in row.iter_mut().zip(f.iter()) {
                    *e *= fv;
                    r = max_abs(r, *e);
                }
                let fi = fac(r);
                done &= (fi - 1.0).abs() <= RUIZ_TOL;
                self.ss[i] *= fi;
                row.iter_mut().for_each(|x| *x *= fi);
            }
            if done {
                break;
            }
        }
        // M̃_g + δI factored; Ỹ = M̃^{-1} Ẽᵀ (row i of Ỹᵀ: M̃^{-1} times row i of Ẽ, group
        // by group, in place); S̃ = Ẽ Ỹ + δI.
        let mut count = 0;
        let uniform = with_uniform!(self.uniform, |D, K, SOC| self.factor_uniform::<K>());
        if let Some(c) = uniform {
            count = c;
        } else {
            let es = if self.es_is_e { &self.e } else { &self.es };
            self.y.copy_from_slice(es);
        }
        for g in self.groups.iter().filter(|g| g.first && uniform.is_none()) {
            let k = g.k;
            let m = &mut self.mg[g.m_off..g.m_off + k * k];
            for b in 0..k {
                m[b + b * k] += reg;
            }
            count += dense::ldlt(m, k, |_| 1.0, EPS, DELTA);
            for i in 0..m_eq {
                let y = &mut self.y[i * n + g.var..i * n + g.var + k];
                with_shape!(k, k, |K, _K| dense::ldlt_solve(m, K, y));
            }
        }
        for j in 0..m_eq {
            // column j from row j down: Ẽᵢ · Ỹⱼ for i ≥ j
            let col = &mut self.sch[j + j * m_eq..(j + 1) * m_eq];
            let es = if self.es_is_e { &self.e } else { &self.es };
            rows_dot(&es[j * n..], n, &self.y[j * n..(j + 1) * n], col);
            for i in j + 1..m_eq {
                self.sch[j + i * m_eq] = self.sch[i + j * m_eq];
            }
            self.sch[j + j * m_eq] += reg;
        }
        count + dense::ldlt(&mut self.sch, m_eq, |_| 1.0, EPS, DELTA)
    }
    fn set_refine(&mut self, on: bool) {
        self.refinement.on = on;
    }
    fn solve(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        self.solve_refined(rx, rz, dx, dz);
    }
    fn a_dx(&self) -> &[f64] {
        &self.refinement.adx_sum
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        out[..self.m_eq].fill(0.0);
        let m_eq = self.m_eq;
        let uniform = with_uniform!(self.uniform, |D, K, SOC| {
            for g in 0..self.groups.len() {
                let row = m_eq + g * D;
                let (l, o): (&[f64; D], &mut [f64; D]) =
                    (fixed(&self.lambda, row), fixed_mut(out, row));
                if SOC {
                    soc_lambda_sq(l, o);
                } else {
                    for r in 0..D {
                        o[r] = l[r] * l[r];
                    }
                }
            }
        });
        for g in self.groups.iter().filter(|_| uniform.is_none()) {
            let r = g.row..g.row + g.d;
            match g.kind {
                ConeKind::NonNeg => {
                    for (o, l) in out[r.clone()].iter_mut().zip(&self.lambda[r]) {
                        *o = l * l;
                    }
                }
                _ => soc_order!(g.d, |D| {
                    let r = g.row..g.row + D;
                    soc_lambda_sq(&self.lambda[r.clone()], &mut out[r])
                }),
            }
        }
    }
    fn w_t_lambda_div(&mut self, ds: &[f64], out: &mut [f64]) {
        out[..self.m_eq].fill(0.0);
        let m_eq = self.m_eq;
        let uniform = with_uniform!(self.uniform, |D, K, SOC| {
            // two groups at a time in `F2` lanes
            let ng = self.groups.len();
            let rows = m_eq..m_eq + ng * D;
            let (l, w, eta) = (
                &self.lambda[rows.clone()],
                &self.w[rows.clone()],
                &self.eta[..ng],
            );
            let (ds, o) = (&ds[rows.clone()], &mut out[rows]);
            let pairs = l
                .chunks_exact(2 * D)
                .zip(w.chunks_exact(2 * D).zip(eta.chunks_exact(2)))
                .zip(ds.chunks_exact(2 * D).zip(o.chunks_exact_mut(2 * D)));
            for ((l, (w, eta)), (ds, o)) in pairs {
                lambda_div_groups::<F2, D, SOC>((l, w, eta), ds, o);
            }
            if ng % 2 == 1 {
                let (g, r) = (ng - 1, (ng - 1) * D..ng * D);
                let lwe = (&l[r.clone()], &w[r.clone()], &eta[g..]);
                lambda_div_groups::<f64, D, SOC>(lwe, &ds[r.clone()], &mut o[r]);
            }
        });
        for (gi, g) in self.groups.iter().enumerate().filter(|_| uniform.is_none()) {
            let r = g.row..g.row + g.d;
            match g.kind {
                ConeKind::NonNeg => {
                    for i in r {
                        out[i] = ds[i] / self.lambda[i] * self.w[i];
                    }
                }
                _ => soc_order!(g.d, |D| {
                    let (r, t) = (g.row..g.row + D, &mut self.col[..D]);
                    soc_lambda_div(&self.lambda[r.clone()], &ds[r.clone()], t);
                    soc_w(&self.w[r.clone()], self.eta[gi], t, &mut out[r], false);
                }),
            }
        }
    }
    fn scaled_max_step(&mut self, ds: &[f64], dz: &[f64], s_t: &mut [f64], z_t: &mut [f64]) -> f64 {
        if let Some(a) = with_uniform!(self.uniform, |D, K, SOC| {
            self.max_step_uniform::<D, SOC>(ds, dz, s_t, z_t)
        }) {
            return a;
        }
        let mut a = f64::INFINITY;
        for (gi, g) in self.groups.iter().enumerate() {
            let r = g.row..g.row + g.d;
            match g.kind {
                ConeKind::NonNeg => {
                    let scaling = (&self.w[r.clone()], &self.lambda[r.clone()]);
                    let (s_r, z_r) = (&mut s_t[r.clone()], &mut z_t[r.clone()]);
                    a = a.min(nonneg_step(scaling, (&ds[r.clone()], &dz[r]), s_r, z_r));
                }
                _ => {
                    let (row, eta) = (g.row, self.eta[gi]);
                    let v = (&self.w[..], &self.lambda[..], ds, dz);
                    let step = soc_order!(g.d, |D| soc_step((row, D, eta), v, s_t, z_t));
                    a = a.min(step);
                }
            }
        }
        a
    }
    fn jordan_add(&mut self, u: &[f64], v: &[f64], acc: &mut [f64]) {
        let m_eq = self.m_eq;
        let uniform = with_uniform!(self.uniform, |D, K, SOC| {
            for g in 0..self.groups.len() {
                let row = m_eq + g * D;
                let (u, v): (&[f64; D], &[f64; D]) = (fixed(u, row), fixed(v, row));
                let acc: &mut [f64; D] = fixed_mut(acc, row);
                if SOC {
                    acc[0] += u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
                    for i in 1..D {
                        acc[i] += u[0] * v[i] + v[0] * u[i];
                    }
                } else {
                    for i in 0..D {
                        acc[i] += u[i] * v[i];
                    }
                }
            }
        });
        for g in self.groups.iter().filter(|_| uniform.is_none()) {
            let r = g.row..g.row + g.d;
            match g.kind {
                ConeKind::NonNeg => {
                    for i in r {
                        acc[i] += u[i] * v[i];
                    }
                }
                _ => soc_order!(g.d, |D| {
                    let r = g.row..g.row + D;
                    let (u, v) = (&u[r.clone()], &v[r.clone()]);
                    let acc = &mut acc[r];
                    acc[0] += u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
                    for i in 1..D {
                        acc[i] += u[0] * v[i] + v[0] * u[i];
                    }
                }),
            }
        }
    }
    fn split(&self, v: Vec<f64>) -> Vec<Vec<f64>> {
        // the equality block first, then one per group
        let eq = self.has_eq.then_some(0..self.m_eq);
        split_into(
            v,
            eq.into_iter()
                .chain(self.groups.iter().map(|g| g.row..g.row + g.d)),
        )
    }
}

/// `out = H u` or `H⁻¹ u` (`inverse`) on one SOC block of order `d` at `row`
/// (`Grouped::h_group`). Inlined, so that a constant `d` unrolls it.
#[inline(always)]
fn soc_h((row, d, eta): (usize, usize, f64), w: &[f64], u: &[f64], out: &mut [f64], inverse: bool) {
    let r = row..row + d;
    let mut tmp = [0.0; SOC_MAX];
    soc_w2(
        &w[r.clone()],
        eta,
        &u[r.clone()],
        &mut out[r],
        &mut tmp,
        inverse,
    )
}

type StepInputs<'a> = (&'a [f64], &'a [f64], &'a [f64], &'a [f64]);

/// The scaled directions `W⁻ᵀΔs`, `WΔz` of one SOC block of order `d` at `row` (into
/// `s_t`, `z_t`) and its largest step (`Grouped::scaled_max_step`). Inlined, so that a
/// constant `d` unrolls it.
#[inline(always)]
fn soc_step(
    (row, d, eta): (usize, usize, f64),
    (w, l, ds, dz): StepInputs,
    s_t: &mut [f64],
    z_t: &mut [f64],
) -> f64 {
    let r = row..row + d;
    let (w, l) = (&w[r.clone()], &l[r.clone()]);
    soc_w(w, eta, &ds[r.clone()], &mut s_t[r.clone()], true);
    soc_w(w, eta, &dz[r.clone()], &mut z_t[r.clone()], false);
    soc_max_step(l, &s_t[r.clone()]).min(soc_max_step(l, &z_t[r]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::test_random as lcg;

    /// Six dense equality rows and `groups` cone blocks of one shape, each on its own
    /// `k` variables with a random `A_g`.
    fn uniform_problem(
        kind: ConeKind,
        d: usize,
        k: usize,
        groups: usize,
        seed: u64,
    ) -> ConicProblem {
        let mut r = seed;
        let n = k * groups;
        let mut p = ConicProblem::new((0..n).map(|_| lcg(&mut r)).collect());
        let e: Vec<Vec<f64>> = (0..6)
            .map(|_| (0..n).map(|_| lcg(&mut r)).collect())
            .collect();
        p.push_equalities(&e, &[1.0; 6]);
        for g in 0..groups {
            let rows: Vec<Vec<f64>> = (0..d)
                .map(|_| {
                    let mut row = vec![0.0; n];
                    row[g * k..(g + 1) * k]
                        .iter_mut()
                        .for_each(|v| *v = lcg(&mut r));
                    row
                })
                .collect();
            let b: Vec<f64> = (0..d).map(|_| lcg(&mut r)).collect();
            match kind {
                ConeKind::Soc => p.push_soc(&rows, &b),
                _ => p.push_inequalities(&rows, &b),
            }
        }
        p
    }

    /// A point strictly inside every cone block of `k` (per group, as `update` takes it).
    fn interior(k: &Grouped, r: &mut u64) -> Vec<f64> {
        let mut v: Vec<f64> = (0..k.len).map(|_| lcg(r)).collect();
        for g in &k.groups {
            let blk = &mut v[g.row..g.row + g.d];
            match g.kind {
                ConeKind::Soc => {
                    blk[0] = 0.1 + blk[0].abs() + blk[1..].iter().map(|x| x * x).sum::<f64>().sqrt()
                }
                _ => blk.iter_mut().for_each(|x| *x = 0.1 + x.abs()),
            }
        }
        v
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The fixed-size loops of a uniform kernel (point cone, soft-elliptic, pyramid shapes)
    /// give the per-group loops' values to the bit, equilibrated and not: the scaling update,
    /// the factorisation, the reduced solve, `H u`, `Aᵀz`, the step length, `λ∘λ`,
    /// `Wᵀ(λ\d)` and the Jordan products — the uniform loops two groups at a time in `F2`
    /// lanes, the per-group loops one at a time. The test fails if either path is changed
    /// alone.
    #[test]
    fn uniform_loops_give_the_per_group_loops_bits() {
        let st = Settings::default();
        for (kind, d, kk) in [
            (ConeKind::Soc, 3, 3),
            (ConeKind::Soc, 4, 4),
            (ConeKind::NonNeg, 5, 3),
        ] {
            // 9 groups: four pairs in `F2` lanes and one alone; 8: pairs only
            for (seed, equilibrate, groups) in [(1u64, true, 9), (2, false, 9), (3, true, 8)] {
                let p = uniform_problem(kind, d, kk, groups, seed);
                let mut fast = Grouped::new(&p, &st).expect("grouped shape");
                assert_eq!(fast.uniform, Some((kind, d, kk)));
                let mut slow = Grouped::new(&p, &st).expect("grouped shape");
                slow.uniform = None;
                let mut r = seed * 7919;
                let (s, z) = (interior(&fast, &mut r), interior(&fast, &mut r));
                let (n, len) = (fast.n, fast.len);
                let u: Vec<f64> = (0..len).map(|_| lcg(&mut r)).collect();
                let v: Vec<f64> = (0..len).map(|_| lcg(&mut r)).collect();
                let rx: Vec<f64> = (0..n).map(|_| lcg(&mut r)).collect();
                let mut outs: Vec<Vec<Vec<u64>>> = Vec::new();
                for k in [&mut fast, &mut slow] {
                    k.set_equilibrate(equilibrate);
                    assert!(k.update(&s, &z));
                    let count = k.factor();
                    let (mut dx, mut dz) = (vec![0.0; n], vec![0.0; len]);
                    k.solve_reduced(&rx, &u, &mut dx, &mut dz);
                    let adx = k.adx.clone();
                    let mut hu = vec![0.0; len];
                    Reduced::h(k, &u, &mut hu);
                    let mut atz = vec![0.0; n];
                    Kernel::at_mul(k, &u, &mut atz);
                    let (mut s_t, mut z_t) = (vec![0.0; len], vec![0.0; len]);
                    let step = k.scaled_max_step(&u, &v, &mut s_t, &mut z_t);
                    let mut lsq = vec![0.0; len];
                    k.lambda_sq(&mut lsq);
                    let mut wl = vec![0.0; len];
                    k.w_t_lambda_div(&v, &mut wl);
                    let mut acc = v.clone();
                    k.jordan_add(&u, &s_t, &mut acc);
                    outs.push(vec![
                        vec![count as u64, step.to_bits()],
                        bits(&k.w),
                        bits(&k.lambda),
                        bits(&k.eta),
                        bits(&k.mg),
                        bits(&k.y),
                        bits(&k.sch),
                        bits(&dx),
                        bits(&dz),
                        bits(&adx),
                        bits(&hu),
                        bits(&atz),
                        bits(&s_t),
                        bits(&z_t),
                        bits(&lsq),
                        bits(&wl),
                        bits(&acc),
                    ]);
                }
                assert!(
                    outs[0][7].iter().any(|&b| b != 0),
                    "a solve that did something"
                );
                for (i, (a, b)) in outs[0].iter().zip(&outs[1]).enumerate() {
                    assert_eq!(a, b, "{kind:?} {d}×{kk} seed {seed}: output {i} differs");
                }
            }
        }
    }
}
