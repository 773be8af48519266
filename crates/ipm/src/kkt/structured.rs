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
use crate::cones::{AnyCone, BlockA, Cone, Schur};
use crate::data::Data;
use crate::linalg::{dot, ldlt, ldlt_solve, ruiz_factor, with_order};
use crate::problem::ConeKind;

/// Equilibration passes over the implicit saddle matrix: it rarely gets within 10 % of unit
/// row norms (its equality columns span all variables), and two passes give the iterations
/// of eight on the benchmark grasps.
const RUIZ_PASSES: usize = 2;

/// A group of variables whose cone blocks touch no other variable.
struct Group {
    vars: Vec<usize>,
    /// Offset of the group's `k × k` block of `M̃` (then its factor) in `mg`.
    off: usize,
}

pub(crate) struct StructuredSaddle {
    n: usize,
    m_eq: usize,
    groups: Vec<Group>,
    /// Per variable `v` (local index `a` in a group of `k` at offset `off`): `(off + a, a k)`,
    /// so that `M_vw` sits at `mg[at[v].0 + at[w].1]` for `v`, `w` in one group.
    at: Vec<(usize, usize)>,
    /// Per-group blocks, concatenated.
    mg: Vec<f64>,
    /// Ruiz scaling of the variables (`R`) and of the equality rows (`D`), and `D₂`, the
    /// rows' factors of the last pass: `Ẽ = D E R = D₂ E'` and `Y = M̃^{-1} Ẽᵀ = Z D₂` with
    /// `Z = M̃^{-1} E'ᵀ` (`D₂` applied where `Ẽ` and `Y` are used, not to the arrays).
    js: Vec<f64>,
    ss: Vec<f64>,
    d2: Vec<f64>,
    /// Equality rows, dense `m_eq × n` (row-major), when the data do not hold them so
    /// (`Data::eq_dense`), `E'` (the same layout) and `Z` (column `i` at `i n`).
    e: Vec<f64>,
    es: Vec<f64>,
    z: Vec<f64>,
    /// The factor of the Schur complement `Ẽ Y + δI = D₂ E' Z D₂ + δI`.
    sch: Vec<f64>,
    /// Scratch: a Ruiz pass's factors of the variables, a group's values, the rows' values.
    f: Vec<f64>,
    u: Vec<f64>,
    t: Vec<f64>,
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
        let size = groups.iter().map(|g| g.vars.len().pow(2)).sum();
        let e = vec![0.0; m_eq * n];
        Some(StructuredSaddle {
            n,
            m_eq,
            groups,
            at,
            mg: vec![0.0; size],
            js: vec![1.0; n],
            ss: vec![1.0; m_eq],
            d2: vec![1.0; m_eq],
            es: e.clone(),
            z: e.clone(),
            e,
            sch: vec![0.0; m_eq * m_eq],
            f: vec![0.0; n],
            u: vec![0.0; kmax],
            t: vec![0.0; m_eq],
        })
    }
}

/// One group's step of the Ruiz passes on its block `m` (`k × k`, `k = vars.len()`), with
/// the variables' factors `f` of the pass before: `M_g ← F L F` with `L` the lower
/// triangle mirrored (the cones put only the lower triangle), then either `f` ← the
/// max-norms of the columns of `M_g` (NaN kept) for the next pass, or (`last`: `δ`)
/// `M_g + δI` factored, returning the number of regularised pivots. Groups of 3 and 4
/// variables (a contact's forces) with the order as a constant.
fn group_step(m: &mut [f64], vars: &[usize], f: &mut [f64], last: Option<f64>) -> usize {
    #[inline(always)]
    fn body(k: usize, m: &mut [f64], vars: &[usize], f: &mut [f64], last: Option<f64>) -> usize {
        let (vars, m) = (&vars[..k], &mut m[..k * k]);
        for b in 0..k {
            for a in b..k {
                let v = m[a + b * k] * (f[vars[a]] * f[vars[b]]);
                (m[a + b * k], m[b + a * k]) = (v, v);
            }
        }
        if let Some(reg) = last {
            for b in 0..k {
                m[b + b * k] += reg;
            }
            return ldlt(m, k, |_| 1.0, EPS, DELTA);
        }
        for (col, &v) in m.chunks_exact(k).zip(vars) {
            f[v] = col.iter().fold(0.0f64, |r, x| {
                let a = x.abs();
                if a > r || a.is_nan() { a } else { r }
            });
        }
        0
    }
    with_order!(vars.len(), k => body(k, m, vars, f, last))
}

/// `x_g ← M̃_g^{-1} x_g` with a group's factor `m`, in every whole `stride` of `x` (one row
/// of `Z` each, or one right-hand side), the group's entries at `vars` (`u`: scratch of
/// their number). Orders 3 and 4 as constants.
#[inline(always)]
fn group_solve(m: &[f64], vars: &[usize], x: &mut [f64], stride: usize, u: &mut [f64]) {
    #[inline(always)]
    fn body(k: usize, m: &[f64], vars: &[usize], x: &mut [f64], stride: usize, u: &mut [f64]) {
        let (vars, m, u, first) = (&vars[..k], &m[..k * k], &mut u[..k], vars[0]);
        for x in x.chunks_exact_mut(stride) {
            // `vars` ascend: consecutive when the last is `first + k − 1`
            if vars[k - 1] == first + k - 1 {
                ldlt_solve(m, k, &mut x[first..first + k]);
                continue;
            }
            u.iter_mut().zip(vars).for_each(|(u, &v)| *u = x[v]);
            ldlt_solve(m, k, u);
            u.iter().zip(vars).for_each(|(u, &v)| x[v] = *u);
        }
    }
    with_order!(vars.len(), k => body(k, m, vars, x, stride, u))
}

/// `x ← x d F` (`f` the variables' factors, `d` the row's), returning the row's max-norm,
/// in four lanes (the row is finite).
fn scale_row(x: &mut [f64], f: &[f64], d: f64) -> f64 {
    let mut acc = [0.0f64; 4];
    let (head, tail) = x.split_at_mut(x.len() - x.len() % 4);
    for (x, f) in head.chunks_exact_mut(4).zip(f.chunks_exact(4)) {
        for k in 0..4 {
            x[k] = x[k] * d * f[k];
            acc[k] = if x[k].abs() > acc[k] {
                x[k].abs()
            } else {
                acc[k]
            };
        }
    }
    for (k, (x, f)) in tail.iter_mut().zip(&f[head.len()..]).enumerate() {
        *x = *x * d * f;
        acc[k] = if x.abs() > acc[k] { x.abs() } else { acc[k] };
    }
    acc[0].max(acc[1]).max(acc[2].max(acc[3]))
}

/// `x −= Σ_i w_i z_i` for the rows `z_i` of `z` (`x.len()` each), in order, three rows per
/// pass over `x`.
fn sub_rows(x: &mut [f64], z: &[f64], w: &[f64]) {
    let n = x.len();
    for (z, w) in z.chunks(3 * n).zip(w.chunks(3)) {
        if let &[wa, wb, wc] = w {
            let (a, rest) = z.split_at(n);
            let (b, c) = rest.split_at(n);
            for ((x, a), (b, c)) in x.iter_mut().zip(a).zip(b.iter().zip(c)) {
                *x = ((*x - a * wa) - b * wb) - c * wc;
            }
            continue;
        }
        for (z, &w) in z.chunks_exact(n).zip(w) {
            x.iter_mut().zip(z).for_each(|(x, z)| *x -= z * w);
        }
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
            let (at, mg) = (&self.at[..], &mut self.mg[..]);
            for (info, c) in data.runs.iter().zip(cones.iter_mut()) {
                let a = BlockA {
                    data,
                    info,
                    dense: None,
                    n,
                };
                c.add_schur(&a, &mut Schur::Groups(mg, at));
            }
        }
        // Ruiz equilibration of the implicit saddle matrix `[M Eᵀ; E 0]`: per pass, each
        // variable's row max-norm (its column of `M_g`, then of `D_p es`, `D_p` the rows'
        // factors of the pass before, the rows of `es` read contiguously), the variables'
        // factors `F`, then `es ← D_p es F` and the rows' factors. Each group's scaling by a
        // pass's factors (1 before the first) is one step with its next max-norms, the last
        // with its factor.
        let (js, ss, d2, f) = (&mut self.js, &mut self.ss, &mut self.d2, &mut self.f);
        let es = &mut self.es;
        for v in [&mut js[..], &mut ss[..], &mut d2[..], &mut f[..]] {
            v.fill(1.0);
        }
        es.copy_from_slice(e_now);
        self.e = e;
        let mut count = 0;
        for pass in 0..=RUIZ_PASSES {
            let last = (pass == RUIZ_PASSES).then_some(static_reg);
            for g in &self.groups {
                count += group_step(&mut self.mg[g.off..], &g.vars, f, last);
            }
            if last.is_some() {
                break;
            }
            // a NaN in `M` stays NaN (its factor 1); `E` is finite
            for (row, &d) in es.chunks_exact(n).zip(d2.iter()) {
                for (r, &x) in f.iter_mut().zip(row) {
                    let a = (x * d).abs();
                    *r = if a > *r { a } else { *r };
                }
            }
            for (r, j) in f.iter_mut().zip(js.iter_mut()) {
                *r = ruiz_factor(*r);
                *j *= *r;
            }
            for ((row, s), d) in es.chunks_exact_mut(n).zip(ss.iter_mut()).zip(d2.iter_mut()) {
                *d = ruiz_factor(scale_row(row, f, *d));
                *s *= *d;
            }
        }
        // Z = M̃^{-1} E'ᵀ group by group, then S̃ = D₂ E' Z D₂ + δI, symmetric: each entry
        // computed once.
        self.z.copy_from_slice(es);
        for g in &self.groups {
            group_solve(&self.mg[g.off..], &g.vars, &mut self.z, n, &mut self.u);
        }
        let sch = &mut self.sch;
        for j in 0..m_eq {
            for i in j..m_eq {
                let v = dot(&es[i * n..(i + 1) * n], &self.z[j * n..(j + 1) * n]);
                let v = v * d2[i] * d2[j];
                sch[i + j * m_eq] = v;
                sch[j + i * m_eq] = v;
            }
            sch[j + j * m_eq] += static_reg;
        }
        count + ldlt(sch, m_eq, |_| 1.0, EPS, DELTA)
    }

    fn solve(&mut self, v: &mut [f64]) {
        let (n, m_eq) = (self.n, self.m_eq);
        // Scaled: ũ = M̃^{-1} R r1;  S̃ Δỹ = D₂ E' ũ − D r2;  Δx = R (ũ − Z D₂ Δỹ);
        // Δy = D Δỹ.
        let (x, y) = v.split_at_mut(n);
        x.iter_mut().zip(&self.js).for_each(|(xk, j)| *xk *= j);
        for g in &self.groups {
            group_solve(&self.mg[g.off..], &g.vars, x, n, &mut self.u);
        }
        let (y, t) = (&mut y[..m_eq], &mut self.t[..]);
        t.iter_mut()
            .zip(self.es.chunks_exact(n))
            .for_each(|(t, e)| *t = dot(e, x));
        for (((yi, ti), s), d) in y.iter_mut().zip(t.iter_mut()).zip(&self.ss).zip(&self.d2) {
            *yi = d * *ti - s * *yi;
        }
        ldlt_solve(&self.sch, m_eq, y);
        for (((yi, ti), s), d) in y.iter_mut().zip(t.iter_mut()).zip(&self.ss).zip(&self.d2) {
            *ti = d * *yi;
            *yi *= s;
        }
        sub_rows(x, &self.z, t);
        x.iter_mut().zip(&self.js).for_each(|(xk, j)| *xk *= j);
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
    }
    let at = local
        .iter()
        .map(|&(g, a)| (groups[g].off + a, a * groups[g].vars.len()));
    let at = at.collect();
    Some((groups, at))
}
