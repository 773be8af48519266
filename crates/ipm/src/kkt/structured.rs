//! The saddle system of problems whose cones split the variables into groups (docs/ipm.md
//! §4): the full-space grasp problem has one friction cone per contact on the contact's own
//! 3 or 4 force components, and six equality rows `W c = −f_ext` over all of them.
//!
//! `M = A_Kᵀ H^{-1} A_K` is then block diagonal, one `k × k` block per group. With the
//! equality rows `E = A_eq`, the saddle system `[M Eᵀ; E 0][Δx; Δy] = [r1; r2]` is solved as
//!
//! ```text
//!     u = M^{-1} r1,    (E M^{-1} Eᵀ) Δy = E u − r2,    Δx = u − M^{-1} Eᵀ Δy,
//! ```
//!
//! every block factored on its own and the `m_eq × m_eq` Schur complement `E M^{-1} Eᵀ`
//! (6 × 6 for a grasp) dense: a cost linear in the number of groups. The implicit saddle
//! matrix is Ruiz-equilibrated first (variables by `R`, equality rows by `D`), as the dense
//! system is: without it the Schur complement loses the directions where `M` is small
//! (cones at their boundary).

use super::{DELTA, EPS, Saddle};
use crate::cones::{AnyCone, BlockA, Cone};
use crate::data::Data;
use crate::linalg::{self, dot, norm_inf};
use crate::problem::ConeKind;

/// Equilibration passes over the implicit saddle matrix: it rarely gets within 10 % of unit
/// row norms (its equality columns span all variables), and two passes give the iterations
/// of eight on the benchmark grasps.
const RUIZ_PASSES: usize = 2;

/// A group of variables whose cone blocks touch no other variable.
struct Group {
    vars: Vec<usize>,
    /// Offset of the group's `k × k` factor in `mg`.
    off: usize,
    /// The group's variables are consecutive, starting at `vars[0]`.
    contiguous: bool,
}

pub(crate) struct StructuredSaddle {
    n: usize,
    m_eq: usize,
    groups: Vec<Group>,
    /// Per variable `v` (local index `a` in a group of `k` at offset `off`): `(off + a, a k)`,
    /// so that `M_vw` sits at `mg[at[v].0 + at[w].1]` for `v`, `w` in one group.
    at: Vec<(usize, usize)>,
    /// Per-group factors, concatenated.
    mg: Vec<f64>,
    /// Ruiz scaling of the variables (`R`) and of the equality rows (`D`).
    js: Vec<f64>,
    ss: Vec<f64>,
    /// Equality rows, dense `m_eq × n` (row-major), when the data do not hold them so
    /// (`Data::eq_dense`), and their scaled copy `Ẽ = D E R`.
    e: Vec<f64>,
    es: Vec<f64>,
    /// `Y = M̃^{-1} Ẽᵀ`, `n × m_eq` (column `i` at `i n`), and the factor of `Ẽ Y + δI`.
    y: Vec<f64>,
    sch: Vec<f64>,
    u: Vec<f64>,
}

impl StructuredSaddle {
    /// The structured system of `data`, if its cones split the variables into at least two
    /// groups (and, unless `forced`, no group holds more than half of them).
    pub fn new(data: &Data, forced: bool) -> Option<StructuredSaddle> {
        let (n, m_eq) = (data.n, data.m_eq);
        let (groups, at) = find_groups(data)?;
        let kmax = groups.iter().map(|g| g.vars.len()).max().unwrap_or(0);
        if !forced && 2 * kmax > n {
            return None;
        }
        let size: usize = groups.iter().map(|g| g.vars.len().pow(2)).sum();
        let e = vec![0.0; m_eq * n];
        Some(StructuredSaddle {
            n,
            m_eq,
            groups,
            at,
            mg: vec![0.0; size],
            js: vec![1.0; n],
            ss: vec![1.0; m_eq],
            es: e.clone(),
            e,
            y: vec![0.0; n * m_eq],
            sch: vec![0.0; m_eq * m_eq],
            u: vec![0.0; n.max(m_eq)],
        })
    }

    /// `y ← M̃^{-1} y` with the per-group factors (`contiguous`: also the contiguous
    /// groups, else only the others).
    fn solve_m(groups: &[Group], mg: &[f64], y: &mut [f64], u: &mut [f64], contiguous: bool) {
        for g in groups {
            let k = g.vars.len();
            let f = &mg[g.off..g.off + k * k];
            if g.contiguous {
                if !contiguous {
                    continue;
                }
                let first = g.vars[0];
                linalg::ldlt_solve(f, k, &mut y[first..first + k]);
                continue;
            }
            let u = &mut u[..k];
            for (a, &v) in g.vars.iter().enumerate() {
                u[a] = y[v];
            }
            linalg::ldlt_solve(f, k, u);
            for (a, &v) in g.vars.iter().enumerate() {
                y[v] = u[a];
            }
        }
    }

    /// Ruiz equilibration of the implicit saddle matrix `[M Eᵀ; E 0]`: variables scaled by
    /// `js`, equality rows by `ss`, towards unit row max-norms. Each pass takes every
    /// variable's row max-norm (its row of `M`, then its column of `E`, the rows of `E` read
    /// contiguously), scales all variables at once, then the equality rows.
    fn equilibrate(&mut self, e: &[f64]) {
        let n = self.n;
        self.js.fill(1.0);
        self.ss.fill(1.0);
        self.es.copy_from_slice(e);
        let f = &mut self.u[..n];
        for _ in 0..RUIZ_PASSES {
            // a variable's row of `M` is its column (`M` is symmetric); a NaN stays NaN
            // (its factor 1); `E` is finite
            for g in &self.groups {
                group_pass(&mut self.mg[g.off..], &g.vars, f, false);
            }
            for row in self.es.chunks_exact(n) {
                for (r, &x) in f.iter_mut().zip(row) {
                    let a = x.abs();
                    *r = if a > *r { a } else { *r };
                }
            }
            for (r, j) in f.iter_mut().zip(&mut self.js) {
                *r = ruiz_factor(*r);
                *j *= *r;
            }
            for g in &self.groups {
                group_pass(&mut self.mg[g.off..], &g.vars, f, true);
            }
            for (row, s) in self.es.chunks_exact_mut(n).zip(&mut self.ss) {
                row.iter_mut().zip(f.iter()).for_each(|(x, fv)| *x *= fv);
                let fr = ruiz_factor(norm_inf(row));
                *s *= fr;
                row.iter_mut().for_each(|x| *x *= fr);
            }
        }
    }
}

/// One group's part of a Ruiz pass on its block `M_g` (the first `k²` entries of `m`, `k`
/// the number of its variables `vars`): `f[v]` = the max-norm of `v`'s row (`scale`:
/// false; NaN kept), or `M_g ← F M_g F` with the factors `f[v]` (`scale`: true). Groups of
/// 3 and 4 variables (a contact's forces) with the order as a constant, as in `linalg::ldlt`.
fn group_pass(m: &mut [f64], vars: &[usize], f: &mut [f64], scale: bool) {
    #[inline(always)]
    fn body(m: &mut [f64], vars: &[usize], f: &mut [f64], scale: bool) {
        let k = vars.len();
        let m = &mut m[..k * k];
        for b in 0..k {
            let fb = f[vars[b]];
            let mut r = 0.0f64;
            for a in 0..k {
                let x = &mut m[a + b * k];
                if scale {
                    *x *= f[vars[a]] * fb;
                } else {
                    let v = x.abs();
                    r = if v > r || v.is_nan() { v } else { r };
                }
            }
            if !scale {
                f[vars[b]] = r;
            }
        }
    }
    match vars.len() {
        3 => body(m, &vars[..3], f, scale),
        4 => body(m, &vars[..4], f, scale),
        _ => body(m, vars, f, scale),
    }
}

/// Ruiz' factor `1/sqrt(r)` for a row max-norm `r`, 1 when `r` is 0, infinite or NaN.
#[inline(always)]
fn ruiz_factor(r: f64) -> f64 {
    if r > 0.0 && r <= f64::MAX {
        1.0 / r.sqrt()
    } else {
        1.0
    }
}

impl Saddle for StructuredSaddle {
    fn factor(&mut self, data: &Data, cones: &mut [AnyCone], static_reg: f64) -> usize {
        let (n, m_eq) = (self.n, self.m_eq);
        // E from the data as they are now (a `Solver` may have been updated): their dense
        // equality rows, else assembled from the sparse rows.
        let mut e = std::mem::take(&mut self.e);
        let e_now: &[f64] = match &data.eq_dense {
            Some((_, dense)) => dense,
            None => {
                e.fill(0.0);
                for blk in data.runs.iter().filter(|b| b.kind == ConeKind::Zero) {
                    for (i, row) in data.rows(blk).enumerate() {
                        for &(v, val) in row {
                            e[(blk.eq_off + i) * n + v] += val;
                        }
                    }
                }
                &e
            }
        };
        self.mg.fill(0.0);
        {
            let (at, mg) = (&self.at, &mut self.mg);
            for (info, c) in data.runs.iter().zip(cones.iter_mut()) {
                let a = BlockA {
                    data,
                    info,
                    dense: None,
                    n,
                };
                // the lower triangle (a group's variables are in increasing order)
                c.add_schur(&a, &mut |i, j, v| mg[at[i.max(j)].0 + at[i.min(j)].1] += v);
            }
        }
        for g in &self.groups {
            let k = g.vars.len();
            linalg::symmetrise(&mut self.mg[g.off..g.off + k * k], k, true);
        }
        self.equilibrate(e_now);
        self.e = e;
        let mut count = 0;
        for g in &self.groups {
            let k = g.vars.len();
            let m = &mut self.mg[g.off..g.off + k * k];
            for b in 0..k {
                m[b + b * k] += static_reg;
            }
            count += linalg::ldlt(m, k, |_| 1.0, EPS, DELTA);
        }
        // Y = M̃^{-1} Ẽᵀ, group by group (a contiguous group's columns solved in place),
        // then the Schur complement Ẽ Y (+ δ I), symmetric: each entry computed once.
        self.y.copy_from_slice(&self.es);
        for g in &self.groups {
            if !g.contiguous {
                continue;
            }
            let (k, first) = (g.vars.len(), g.vars[0]);
            let f = &self.mg[g.off..g.off + k * k];
            linalg::ldlt_solve_cols(f, k, &mut self.y, n, first);
        }
        if self.groups.iter().any(|g| !g.contiguous) {
            for y in self.y.chunks_exact_mut(n) {
                Self::solve_m(&self.groups, &self.mg, y, &mut self.u, false);
            }
        }
        for j in 0..m_eq {
            for i in j..m_eq {
                let e = &self.es[i * n..(i + 1) * n];
                let v = dot(e, &self.y[j * n..(j + 1) * n]);
                self.sch[i + j * m_eq] = v;
                self.sch[j + i * m_eq] = v;
            }
            self.sch[j + j * m_eq] += static_reg;
        }
        count + linalg::ldlt(&mut self.sch, m_eq, |_| 1.0, EPS, DELTA)
    }

    fn solve(&mut self, v: &mut [f64]) {
        let (n, m_eq) = (self.n, self.m_eq);
        // Scaled: ũ = M̃^{-1} R r1;  S̃ Δỹ = Ẽ ũ − D r2;  Δx̃ = ũ − Y Δỹ;
        // then Δx = R Δx̃, Δy = D Δỹ.
        let (x, y) = v.split_at_mut(n);
        for (xk, j) in x.iter_mut().zip(&self.js) {
            *xk *= j;
        }
        Self::solve_m(&self.groups, &self.mg, x, &mut self.u, true);
        for i in 0..m_eq {
            y[i] = dot(&self.es[i * n..(i + 1) * n], x) - y[i] * self.ss[i];
        }
        linalg::ldlt_solve(&self.sch, m_eq, &mut y[..m_eq]);
        for i in 0..m_eq {
            let yi = y[i];
            let col = &self.y[i * n..(i + 1) * n];
            for (xk, c) in x.iter_mut().zip(col) {
                *xk -= c * yi;
            }
            y[i] *= self.ss[i];
        }
        for (xk, j) in x.iter_mut().zip(&self.js) {
            *xk *= j;
        }
    }
}

/// The groups, and per variable its `(off + a, a k)` (`StructuredSaddle::at`).
type Grouping = (Vec<Group>, Vec<(usize, usize)>);

/// Groups of variables connected through cone blocks (union-find), and per variable its
/// `(off + a, a k)`: if every variable is in some cone block and there are at least
/// two groups.
fn find_groups(data: &Data) -> Option<Grouping> {
    let n = data.n;
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut covered = vec![false; n];
    for blk in data.blocks.iter().filter(|b| b.kind != ConeKind::Zero) {
        let mut first: Option<usize> = None;
        let vars = (data.rows(blk).flat_map(|r| r.iter().map(|&(v, _)| v)))
            .chain(data.cols(blk).map(|c| c.var));
        for v in vars {
            covered[v] = true;
            match first {
                None => first = Some(v),
                Some(f) => {
                    let (a, b) = (root(&mut parent, f), root(&mut parent, v));
                    if a != b {
                        parent[a] = b;
                    }
                }
            }
        }
    }
    if covered.iter().any(|c| !c) {
        return None;
    }
    let mut id = vec![usize::MAX; n];
    let mut groups: Vec<Group> = Vec::new();
    let mut local = vec![(0, 0); n]; // (group, local index)
    for v in 0..n {
        let r = root(&mut parent, v);
        if id[r] == usize::MAX {
            id[r] = groups.len();
            groups.push(Group {
                vars: Vec::new(),
                off: 0,
                contiguous: true,
            });
        }
        let g = id[r];
        local[v] = (g, groups[g].vars.len());
        groups[g].vars.push(v);
    }
    if groups.len() < 2 {
        return None;
    }
    let mut off = 0;
    for g in &mut groups {
        g.off = off;
        off += g.vars.len().pow(2);
        g.contiguous = g.vars.windows(2).all(|w| w[1] == w[0] + 1);
    }
    let at = local
        .iter()
        .map(|&(g, a)| (groups[g].off + a, a * groups[g].vars.len()));
    let at = at.collect();
    Some((groups, at))
}
