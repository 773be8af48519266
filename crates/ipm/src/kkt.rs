//! The Newton system of the interior-point method, reduced to a small system (docs/ipm.md §4).
//!
//! The KKT system in `(Δx, Δz)` is
//!
//! ```text
//!     [ 0   Aᵀ ] [Δx]   [r_x]
//!     [ A  −H  ] [Δz] = [r_z]        H = WᵀW on cone blocks, H = 0 on Zero blocks.
//! ```
//!
//! Cone rows are eliminated, `Δz_K = H^{-1}(A_K Δx − r_{z,K})`, leaving
//!
//! ```text
//!     [ M      A_eqᵀ ] [Δx   ]   [ r_x + A_Kᵀ H^{-1} r_{z,K} ]
//!     [ A_eq   0     ] [Δz_eq] = [ r_{z,eq}                 ],    M = A_Kᵀ H^{-1} A_K,
//! ```
//!
//! with `M` assembled block by block: a NonNeg row `a` adds `a aᵀ / w_i²`; a PSD block adds
//! `M_ij = ⟨A_i, Q A_j Q⟩`. Two ways to solve it:
//!
//! * **Dense**: the saddle matrix is equilibrated (Ruiz), regularised (`±δ`) and factored
//!   `LDLᵀ` with dynamic regularisation (quasi-definite, as Clarabel/QDLDL).
//! * **Separable**: when every cone block touches its own group of variables (the
//!   full-space grasp problem: one group per contact), `M` is block diagonal; each group's
//!   block is factored on its own and the equality rows are solved through the small Schur
//!   complement `A_eq M^{-1} A_eqᵀ` (6 × 6 for a grasp, whatever the number of contacts).
//!
//! Either way each solve is refined against the full, unregularised KKT system. All storage
//! is allocated in [`Kkt::new`]; assembling, factoring and solving do not allocate (dense
//! factorisations above order [`DENSE_OWN`] go through faer with preallocated scratch).

use crate::ConeKind;
use crate::cones::Scaling;
use crate::data::{Data, dot, norm_inf};
use crate::dense;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt;
use faer::prelude::*;

/// Saddle matrices up to this order are factored by the hand-written `LDLᵀ`.
pub(crate) const DENSE_OWN: usize = 96;
/// Ruiz equilibration: at most this many passes, stopping when every factor is within
/// `RUIZ_TOL` of 1.
pub(crate) const RUIZ_PASSES: usize = 3;
pub(crate) const RUIZ_TOL: f64 = 0.1;
/// The separable method's equilibration, over the implicit saddle matrix, rarely gets within
/// `RUIZ_TOL` (its equality columns span all variables); two passes give the same iterations
/// as eight on the benchmark grasps (m = 16-256, cone and pyramid) for a quarter of the cost.
pub(crate) const SEPARABLE_RUIZ_PASSES: usize = 2;
/// `KktMethod::Auto` in the general kernel uses the separable method only above this saddle
/// order: the box grasps (orders 18-22) stay dense, 16 contacts (order 54) are a third cheaper
/// separable (callgrind: 6.2 M → 4.3 M instructions per solve, same iterations). The grouped
/// kernel (`grouped.rs`), which takes the grasp problems first, falls back to the dense system
/// at or below it.
pub(crate) const AUTO_SEPARABLE: usize = 32;
/// Dynamic regularisation: pivots below `EPS` (relative) become `±DELTA` (relative).
pub(crate) const EPS: f64 = 1e-13;
pub(crate) const DELTA: f64 = 1e-7;

/// Which reduced system to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum KktMethod {
    /// Separable when the structure allows it and it is cheaper, dense otherwise.
    #[default]
    Auto,
    /// Always the dense saddle system.
    Dense,
    /// The block-diagonal Schur complement (falls back to dense if the structure is absent).
    Separable,
}

/// A group of variables whose cone blocks touch no other variable.
#[derive(Clone, Debug)]
struct Group {
    vars: Vec<usize>,
    /// Offset of the group's `k × k` factor in `Kkt::mg`.
    off: usize,
}

enum Mode {
    Dense {
        dim: usize,
        /// Factor of `S K S` (`L` below the diagonal, `D` on it).
        K: Vec<f64>,
        /// Ruiz equilibration.
        S: Vec<f64>,
        faer_mem: Option<MemBuffer>,
    },
    Separable {
        groups: Vec<Group>,
        /// `var → (group, local index)`.
        local: Vec<(usize, usize)>,
        /// Per-group factors, concatenated.
        mg: Vec<f64>,
        /// Ruiz scaling of the variables (`R`).
        js: Vec<f64>,
        /// Equality rows, dense `m_eq × n` (row-major), and their scaled copy `Ẽ = D E R`.
        E: Vec<f64>,
        Es: Vec<f64>,
        /// `Y = M^{-1} Eᵀ`, `n × m_eq` column-major.
        Y: Vec<f64>,
        /// Factor of `Ẽ M̃^{-1} Ẽᵀ + δI` (`m_eq × m_eq`) and the Ruiz scaling of the equality
        /// rows (`D`).
        sch: Vec<f64>,
        ss: Vec<f64>,
    },
}

pub(crate) struct Kkt {
    n: usize,
    m_eq: usize,
    mode: Mode,
    /// Pivots the last factorisation had to replace.
    pub regularised_pivots: usize,
    static_reg: f64,
    // buffers
    rhs: Vec<f64>,
    t: Vec<f64>,
    at: Vec<f64>,
    adx: Vec<f64>,
    refinement: Refinement,
    hz: Vec<f64>,
    tmp: Vec<f64>,
    T: Vec<f64>,
    Aj: Vec<f64>,
    QA: Vec<f64>,
    u: Vec<f64>,
}

/// Groups of variables connected through cone blocks (union-find), if every variable is in
/// some cone block and there are at least two groups.
/// Groups and, per variable, its `(group, local index)`.
type Grouping = (Vec<Group>, Vec<(usize, usize)>);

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
        let mut join = |v: usize, parent: &mut Vec<usize>| {
            covered[v] = true;
            match first {
                None => first = Some(v),
                Some(f) => {
                    let (a, b) = (root(parent, f), root(parent, v));
                    if a != b {
                        parent[a] = b;
                    }
                }
            }
        };
        for row in &blk.rows {
            for &(v, _) in row {
                join(v, &mut parent);
            }
        }
        for col in &blk.cols {
            join(col.var, &mut parent);
        }
    }
    if covered.iter().any(|c| !c) {
        return None;
    }
    let mut id = vec![usize::MAX; n];
    let mut groups: Vec<Group> = Vec::new();
    let mut local = vec![(0, 0); n];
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
        off += g.vars.len() * g.vars.len();
    }
    Some((groups, local))
}

impl Kkt {
    pub fn new(data: &Data, method: KktMethod, static_reg: f64, refine_steps: usize) -> Kkt {
        let n = data.n;
        let m_eq = data.m_eq;
        let dim = n + m_eq;
        let maxd = data
            .blocks
            .iter()
            .filter(|b| b.kind == ConeKind::Psd)
            .map(|b| b.dim)
            .max()
            .unwrap_or(0);
        // SOC blocks need `cols × dim` for W^{-1} A_k and `dim` for one column.
        let soc = data.blocks.iter().filter(|b| b.kind == ConeKind::Soc);
        let soc_t = soc.clone().map(|b| b.cols.len() * b.dim).max().unwrap_or(0);
        let soc_d = soc.map(|b| b.dim).max().unwrap_or(0);
        // Auto: separable only where the dense factorisation starts to cost (order above
        // AUTO_SEPARABLE): on small problems the dense saddle factorisation is as fast and,
        // when every cone sits at its boundary (Example 1's pure vertical load on the
        // point-cone box), more accurate: separable, the LMI full-space problem there ends
        // 2e-8 below p* (grasp-model tests/solve_ipm.rs), dense within 1e-10.
        let groups = match method {
            KktMethod::Dense => None,
            KktMethod::Auto if dim <= AUTO_SEPARABLE => None,
            KktMethod::Auto | KktMethod::Separable => find_groups(data).filter(|(g, _)| {
                let kmax = g.iter().map(|g| g.vars.len()).max().unwrap_or(0);
                method == KktMethod::Separable || 2 * kmax <= n
            }),
        };
        let mode = match groups {
            Some((groups, local)) => {
                let size: usize = groups.iter().map(|g| g.vars.len() * g.vars.len()).sum();
                let mut E = vec![0.0; m_eq * n];
                for blk in data.blocks.iter().filter(|b| b.kind == ConeKind::Zero) {
                    for (i, row) in blk.rows.iter().enumerate() {
                        for &(v, val) in row {
                            E[(blk.eq_off + i) * n + v] += val;
                        }
                    }
                }
                Mode::Separable {
                    groups,
                    local,
                    mg: vec![0.0; size],
                    js: vec![1.0; n],
                    Es: E.clone(),
                    E,
                    Y: vec![0.0; n * m_eq],
                    sch: vec![0.0; m_eq * m_eq],
                    ss: vec![1.0; m_eq],
                }
            }
            None => Mode::Dense {
                dim,
                K: vec![0.0; dim * dim],
                S: vec![1.0; dim],
                faer_mem: (dim > DENSE_OWN).then(|| {
                    MemBuffer::new(ldlt::factor::cholesky_in_place_scratch::<f64>(
                        dim,
                        Par::Seq,
                        Default::default(),
                    ))
                }),
            },
        };
        let len = data.len;
        Kkt {
            n,
            m_eq,
            mode,
            regularised_pivots: 0,
            static_reg,
            rhs: vec![0.0; dim],
            t: vec![0.0; len],
            at: vec![0.0; n],
            adx: vec![0.0; len],
            refinement: Refinement::new(n, len, refine_steps),
            hz: vec![0.0; len],
            tmp: vec![0.0; (maxd * maxd).max(soc_d)],
            T: vec![0.0; (maxd * maxd).max(soc_t)],
            Aj: vec![0.0; (maxd * maxd).max(soc_d)],
            QA: vec![0.0; (maxd * maxd).max(soc_d)],
            u: vec![0.0; dim],
        }
    }

    /// Whether the next solves refine (set by the solver each iteration; true initially).
    pub fn set_refine(&mut self, on: bool) {
        self.refinement.on = on;
    }

    /// True when the separable (block-diagonal) method is in use.
    pub fn is_separable(&self) -> bool {
        matches!(self.mode, Mode::Separable { .. })
    }

    /// Adds the cone blocks' contributions to `M`; `put(i, j, v)` adds `v` at `M_ij`.
    /// `skip_nonneg`: the NonNeg blocks are left to [`Kkt::accumulate_nonneg_dense`].
    fn accumulate_m(
        data: &Data,
        scalings: &[Scaling],
        bufs: (&mut [f64], &mut [f64], &mut [f64]),
        skip_nonneg: bool,
        mut put: impl FnMut(usize, usize, f64),
    ) {
        let (T, Aj, QA) = bufs;
        for (blk, sc) in data.blocks.iter().zip(scalings) {
            match blk.kind {
                ConeKind::Zero => {}
                ConeKind::NonNeg if skip_nonneg => {}
                ConeKind::NonNeg => {
                    for (i, row) in blk.rows.iter().enumerate() {
                        let h = 1.0 / sc.w2(i);
                        for &(p, ap) in row {
                            for &(q, aq) in row {
                                put(p, q, h * ap * aq);
                            }
                        }
                    }
                }
                ConeKind::Soc => {
                    // M += (W^{-1} A_k)ᵀ (W^{-1} A_k), column by column.
                    let d = blk.dim;
                    let nc = blk.cols.len();
                    let B = &mut T[..nc * d];
                    for (c, col) in blk.cols.iter().enumerate() {
                        let a = &mut Aj[..d];
                        a.fill(0.0);
                        for &(row, _, v) in &col.entries {
                            a[row] += v;
                        }
                        sc.w_inv_t(a, &mut B[c * d..(c + 1) * d], QA);
                    }
                    for (ci, coli) in blk.cols.iter().enumerate() {
                        for (cj, colj) in blk.cols.iter().enumerate() {
                            let m: f64 = (0..d).map(|k| B[ci * d + k] * B[cj * d + k]).sum();
                            put(coli.var, colj.var, m);
                        }
                    }
                }
                ConeKind::Psd => {
                    let d = blk.dim;
                    let Q = &sc.Q;
                    let (T, Aj, QA) = (&mut T[..d * d], &mut Aj[..d * d], &mut QA[..d * d]);
                    for cj in &blk.cols {
                        // T = Q A_j Q, by rank-2 updates when A_j is sparse.
                        if cj.entries.len() < d {
                            T.fill(0.0);
                            for &(k, l, v) in &cj.entries {
                                for c in 0..d {
                                    let (qlc, qkc) = (Q[l + c * d], Q[k + c * d]);
                                    for r in 0..d {
                                        T[r + c * d] += v * Q[r + k * d] * qlc;
                                        if k != l {
                                            T[r + c * d] += v * Q[r + l * d] * qkc;
                                        }
                                    }
                                }
                            }
                        } else {
                            Aj.fill(0.0);
                            for &(k, l, v) in &cj.entries {
                                Aj[k + l * d] += v;
                                if k != l {
                                    Aj[l + k * d] += v;
                                }
                            }
                            if d <= dense::SMALL {
                                dense::matmul(Q, Aj, QA, d);
                                dense::matmul(QA, Q, T, d);
                            } else {
                                use crate::cones::{mat_mut, mat_ref};
                                use faer::Accum;
                                use faer::linalg::matmul::matmul;
                                matmul(
                                    mat_mut(QA, d),
                                    Accum::Replace,
                                    mat_ref(Q, d),
                                    mat_ref(Aj, d),
                                    1.0,
                                    Par::Seq,
                                );
                                matmul(
                                    mat_mut(T, d),
                                    Accum::Replace,
                                    mat_ref(QA, d),
                                    mat_ref(Q, d),
                                    1.0,
                                    Par::Seq,
                                );
                            }
                        }
                        for ci in &blk.cols {
                            let mut m = 0.0;
                            for &(k, l, v) in &ci.entries {
                                m += if k == l {
                                    v * T[k + l * d]
                                } else {
                                    v * (T[k + l * d] + T[l + k * d])
                                };
                            }
                            put(ci.var, cj.var, m);
                        }
                    }
                }
            }
        }
    }

    /// `K += A_kᵀ W_k^{-2} A_k` for the NonNeg blocks from the dense column-major `A`
    /// (`len × n`) into the `dim × dim` matrix `K` ([`dense::add_weighted_gram`]).
    fn accumulate_nonneg_dense(
        data: &Data,
        a: &[f64],
        scalings: &[Scaling],
        (h, t): (&mut [f64], &mut [f64]),
        K: &mut [f64],
        dim: usize,
    ) {
        let (n, len) = (data.n, data.len);
        for (blk, sc) in data.blocks.iter().zip(scalings) {
            if blk.kind != ConeKind::NonNeg {
                continue;
            }
            let rows = blk.off..blk.off + blk.dim;
            let (h, t) = (&mut h[..blk.dim], &mut t[..blk.dim]);
            for (i, hi) in h.iter_mut().enumerate() {
                *hi = 1.0 / sc.w2(i);
            }
            dense::add_weighted_gram(a, (len, n), rows, h, t, K, dim);
        }
    }

    /// Assembles and factors the reduced system at the given scalings.
    pub fn factor(&mut self, data: &Data, scalings: &[Scaling]) {
        let (n, m_eq) = (self.n, self.m_eq);
        let bufs = (&mut self.T[..], &mut self.Aj[..], &mut self.QA[..]);
        let reg = self.static_reg;
        match &mut self.mode {
            Mode::Dense {
                dim,
                K,
                S,
                faer_mem,
            } => {
                let dim = *dim;
                let ruiz = &mut self.u[..dim];
                K.fill(0.0);
                for blk in data.blocks.iter().filter(|b| b.kind == ConeKind::Zero) {
                    for (i, row) in blk.rows.iter().enumerate() {
                        let r = n + blk.eq_off + i;
                        for &(var, val) in row {
                            K[r + var * dim] += val;
                            K[var + r * dim] += val;
                        }
                    }
                }
                if let Some(a) = &data.dense {
                    let bufs = (&mut self.hz[..], &mut self.t[..]);
                    Self::accumulate_nonneg_dense(data, a, scalings, bufs, K, dim);
                }
                let skip = data.dense.is_some();
                Self::accumulate_m(data, scalings, bufs, skip, |i, j, v| K[i + j * dim] += v);
                for c in 0..n {
                    for r in 0..c {
                        let m = 0.5 * (K[r + c * dim] + K[c + r * dim]);
                        K[r + c * dim] = m;
                        K[c + r * dim] = m;
                    }
                }
                // Ruiz equilibration: S K S with unit row max-norms. Near the end the Schur
                // complement mixes entries of order 1/μ (blocks at their apex) with entries
                // of order 1; regularisation thresholds only mean something after it.
                dense::ruiz(K, dim, S, ruiz, RUIZ_PASSES, RUIZ_TOL);
                for i in 0..dim {
                    K[i + i * dim] += if i < n { reg } else { -reg };
                }
                self.regularised_pivots = match faer_mem {
                    None => dense::ldlt(K, dim, |i| if i < n { 1.0 } else { -1.0 }, EPS, DELTA),
                    Some(mem) => {
                        let signs: Vec<i8> = (0..dim).map(|i| if i < n { 1 } else { -1 }).collect();
                        let info = ldlt::factor::cholesky_in_place(
                            MatMut::from_column_major_slice_mut(K, dim, dim),
                            ldlt::factor::LdltRegularization {
                                dynamic_regularization_signs: Some(&signs),
                                dynamic_regularization_delta: DELTA,
                                dynamic_regularization_epsilon: EPS,
                            },
                            Par::Seq,
                            MemStack::new(mem),
                            Default::default(),
                        );
                        info.map(|i| i.dynamic_regularization_count).unwrap_or(dim)
                    }
                };
            }
            Mode::Separable {
                groups,
                local,
                mg,
                js,
                E,
                Es,
                Y,
                sch,
                ss,
            } => {
                mg.fill(0.0);
                let (groups, local) = (&*groups, &*local);
                Self::accumulate_m(data, scalings, bufs, false, |i, j, v| {
                    let ((g, a), (_, b)) = (local[i], local[j]);
                    let k = groups[g].vars.len();
                    mg[groups[g].off + a + b * k] += v;
                });
                // Ruiz equilibration of the (implicit) saddle matrix [M Eᵀ; E 0], as in the
                // dense mode: variables scaled by `js`, equality rows by `ss`, so that every
                // row of the scaled saddle matrix has unit max-norm. Without it the Schur
                // complement loses the directions where M is small (cones at their boundary).
                js.fill(1.0);
                ss.fill(1.0);
                Es.copy_from_slice(E);
                for _ in 0..SEPARABLE_RUIZ_PASSES {
                    let mut done = true;
                    let mut fix = |f: f64| {
                        if (f - 1.0).abs() > RUIZ_TOL {
                            done = false;
                        }
                    };
                    // variable rows: max over M_g's row and E's column
                    for g in groups {
                        let k = g.vars.len();
                        let m = &mut mg[g.off..g.off + k * k];
                        for a in 0..k {
                            let v = g.vars[a];
                            let mut r = (0..k).fold(0.0f64, |acc, b| acc.max(m[a + b * k].abs()));
                            for i in 0..m_eq {
                                r = r.max(Es[i * n + v].abs());
                            }
                            let f = if r > 0.0 && r.is_finite() {
                                1.0 / r.sqrt()
                            } else {
                                1.0
                            };
                            fix(f);
                            js[v] *= f;
                            for b in 0..k {
                                m[a + b * k] *= f;
                                m[b + a * k] *= f;
                            }
                            for i in 0..m_eq {
                                Es[i * n + v] *= f;
                            }
                        }
                    }
                    for i in 0..m_eq {
                        let row = &mut Es[i * n..(i + 1) * n];
                        let r = row.iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
                        let f = if r > 0.0 && r.is_finite() {
                            1.0 / r.sqrt()
                        } else {
                            1.0
                        };
                        fix(f);
                        ss[i] *= f;
                        row.iter_mut().for_each(|x| *x *= f);
                    }
                    if done {
                        break;
                    }
                }
                let mut count = 0;
                for g in groups {
                    let k = g.vars.len();
                    let m = &mut mg[g.off..g.off + k * k];
                    for b in 0..k {
                        m[b + b * k] += reg;
                    }
                    count += dense::ldlt(m, k, |_| 1.0, EPS, DELTA);
                }
                // Ỹ = M̃^{-1} Ẽᵀ, then S̃ = Ẽ Ỹ (+ δ I).
                for i in 0..m_eq {
                    let y = &mut Y[i * n..(i + 1) * n];
                    y.copy_from_slice(&Es[i * n..(i + 1) * n]);
                    Self::solve_m(groups, mg, y, &mut self.u);
                }
                for j in 0..m_eq {
                    for i in 0..m_eq {
                        let e = &Es[i * n..(i + 1) * n];
                        sch[i + j * m_eq] = dot(e, &Y[j * n..(j + 1) * n]);
                    }
                    sch[j + j * m_eq] += reg;
                }
                count += dense::ldlt(sch, m_eq, |_| 1.0, EPS, DELTA);
                self.regularised_pivots = count;
            }
        }
    }

    /// `y ← M̃^{-1} y` with the per-group factors of the scaled `M̃` (`u` is scratch).
    fn solve_m(groups: &[Group], mg: &[f64], y: &mut [f64], u: &mut [f64]) {
        for g in groups {
            let k = g.vars.len();
            let f = &mg[g.off..g.off + k * k];
            // A contact's variables are consecutive in the grasp problems: solve in place.
            let first = g.vars[0];
            if g.vars[k - 1] == first + k - 1 {
                dense::ldlt_solve(f, k, &mut y[first..first + k]);
                continue;
            }
            let u = &mut u[..k];
            for (a, &v) in g.vars.iter().enumerate() {
                u[a] = y[v];
            }
            dense::ldlt_solve(f, k, u);
            for (a, &v) in g.vars.iter().enumerate() {
                y[v] = u[a];
            }
        }
    }

    /// Solves the reduced system in place: `v` holds `[r1; r2]` on entry, `[Δx; Δz_eq]` on exit.
    fn solve_saddle(&mut self, v: &mut [f64]) {
        let (n, m_eq) = (self.n, self.m_eq);
        match &mut self.mode {
            Mode::Dense { dim, K, S, .. } => {
                let dim = *dim;
                for i in 0..dim {
                    v[i] *= S[i];
                }
                if dim > DENSE_OWN {
                    let L = MatRef::from_column_major_slice(K, dim, dim);
                    ldlt::solve::solve_in_place(
                        L,
                        L.diagonal(),
                        MatMut::from_column_major_slice_mut(&mut v[..dim], dim, 1),
                        Par::Seq,
                        MemStack::new(&mut []),
                    );
                } else {
                    dense::ldlt_solve(K, dim, &mut v[..dim]);
                }
                for i in 0..dim {
                    v[i] *= S[i];
                }
            }
            Mode::Separable {
                groups,
                mg,
                js,
                Es,
                Y,
                sch,
                ss,
                ..
            } => {
                // Scaled: ũ = M̃^{-1} R r1;  S̃ Δỹ = Ẽ ũ − D r2;  Δx̃ = ũ − Ỹ Δỹ;
                // then Δx = R Δx̃, Δy = D Δỹ (R = diag(js), D = diag(ss)).
                let (x, y) = v.split_at_mut(n);
                for k in 0..n {
                    x[k] *= js[k];
                }
                Self::solve_m(groups, mg, x, &mut self.u);
                for i in 0..m_eq {
                    y[i] = dot(&Es[i * n..(i + 1) * n], x) - y[i] * ss[i];
                }
                dense::ldlt_solve(sch, m_eq, y);
                for i in 0..m_eq {
                    let yi = y[i];
                    let col = &Y[i * n..(i + 1) * n];
                    for k in 0..n {
                        x[k] -= col[k] * yi;
                    }
                    y[i] *= ss[i];
                }
                for k in 0..n {
                    x[k] *= js[k];
                }
            }
        }
    }

    /// One solve through the reduced system (no refinement).
    fn solve_reduced(
        &mut self,
        data: &Data,
        scalings: &[Scaling],
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        let n = self.n;
        // t = H^{-1} r_z on cone blocks, 0 on Zero blocks.
        for (blk, sc) in data.blocks.iter().zip(scalings) {
            let rng = blk.off..blk.off + blk.len();
            if blk.kind == ConeKind::Zero {
                self.t[rng].fill(0.0);
            } else {
                sc.h_inv(&rz[rng.clone()], &mut self.t[rng], &mut self.tmp);
            }
        }
        data.at_mul(&self.t, &mut self.at);
        let mut rhs = std::mem::take(&mut self.rhs);
        for i in 0..n {
            rhs[i] = rx[i] + self.at[i];
        }
        for blk in data.blocks.iter().filter(|b| b.kind == ConeKind::Zero) {
            for i in 0..blk.dim {
                rhs[n + blk.eq_off + i] = rz[blk.off + i];
            }
        }
        self.solve_saddle(&mut rhs);
        dx.copy_from_slice(&rhs[..n]);
        data.a_mul(dx, &mut self.adx);
        for (blk, sc) in data.blocks.iter().zip(scalings) {
            let rng = blk.off..blk.off + blk.len();
            if blk.kind == ConeKind::Zero {
                for i in 0..blk.dim {
                    dz[blk.off + i] = rhs[n + blk.eq_off + i];
                }
            } else {
                sc.h_inv(&self.adx[rng.clone()], &mut dz[rng.clone()], &mut self.tmp);
                for k in rng {
                    dz[k] -= self.t[k];
                }
            }
        }
        self.rhs = rhs;
    }

    /// Solves the KKT system for `(Δx, Δz)` given `(r_x, r_z)` (flat `r_z`), refining the
    /// answer against the full, unregularised system when [`Kkt::set_refine`] asked for it.
    pub fn solve(
        &mut self,
        data: &Data,
        scalings: &[Scaling],
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        let mut refinement = std::mem::take(&mut self.refinement);
        let steps = refinement.steps_now();
        let mut system = Blocks {
            kkt: self,
            data,
            scalings,
        };
        refinement.solve(&mut system, steps, rx, rz, dx, dz);
        self.refinement = refinement;
    }

    /// `A Δx` for the `Δx` of the last [`Kkt::solve`].
    pub fn a_dx(&self) -> &[f64] {
        &self.refinement.adx_sum
    }
}

/// The general kernel's reduced system at given scalings, for [`Refinement`].
struct Blocks<'a> {
    kkt: &'a mut Kkt,
    data: &'a Data,
    scalings: &'a [Scaling],
}

impl Reduced for Blocks<'_> {
    fn solve_reduced(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        self.kkt
            .solve_reduced(self.data, self.scalings, rx, rz, dx, dz);
    }
    fn adx(&self) -> &[f64] {
        &self.kkt.adx
    }
    fn at_mul(&self, z: &[f64], out: &mut [f64]) {
        self.data.at_mul(z, out);
    }
    fn h(&mut self, u: &[f64], out: &mut [f64]) {
        for (blk, sc) in self.data.blocks.iter().zip(self.scalings) {
            let rng = blk.off..blk.off + blk.len();
            if blk.kind != ConeKind::Zero {
                sc.h(&u[rng.clone()], &mut out[rng], &mut self.kkt.tmp);
            } else {
                out[rng].fill(0.0);
            }
        }
    }
}

/// A reduced KKT solver, as [`Refinement`] sees it: `[0 Aᵀ; A −H]` solved through its
/// reduced system without refinement, and the products the full system's residual needs.
pub(crate) trait Reduced {
    /// One solve through the reduced system; `A Δx` into [`Reduced::adx`].
    fn solve_reduced(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]);
    /// `A Δx` of the last [`Reduced::solve_reduced`].
    fn adx(&self) -> &[f64];
    /// `out = Aᵀ z`.
    fn at_mul(&self, z: &[f64], out: &mut [f64]);
    /// `out = H u` (0 on Zero blocks).
    fn h(&mut self, u: &[f64], out: &mut [f64]);
}

/// A reduced system that keeps its own [`Refinement`] buffers: the flat kernels' solves.
pub(crate) trait Refined: Reduced + Sized {
    /// The buffers and settings, taken out for the duration of a solve.
    fn refinement(&mut self) -> &mut Refinement;

    /// Solves `[0 Aᵀ; A −H][Δx; Δz] = [r_x; r_z]`, refined ([`Refinement::solve`]) when
    /// [`Refinement::on`].
    fn solve_refined(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        let mut refinement = std::mem::take(self.refinement());
        let steps = refinement.steps_now();
        refinement.solve(self, steps, rx, rz, dx, dz);
        *self.refinement() = refinement;
    }
}

/// Iterative refinement of a reduced solve against the full, unregularised KKT system, with
/// `A Δx` kept up to date through the corrections (`A(Δx + c) = AΔx + A c`, the reduced solves
/// form `A c` anyway): the residual needs no product with `A`, and the solver reads it for
/// `Δs` (docs/ipm.md §4). The general and the dense LP kernel both solve through it.
#[derive(Default)]
pub(crate) struct Refinement {
    /// `A Δx` of the last [`Refinement::solve`], refinement steps included.
    pub adx_sum: Vec<f64>,
    ex: Vec<f64>,
    ez: Vec<f64>,
    cx: Vec<f64>,
    cz: Vec<f64>,
    hz: Vec<f64>,
    /// At most this many steps per solve (`Settings::refine_steps`), and whether the solver
    /// asks for refinement at this iteration (true initially).
    pub steps: usize,
    pub on: bool,
}

impl Refinement {
    pub fn new(n: usize, len: usize, steps: usize) -> Self {
        Refinement {
            adx_sum: vec![0.0; len],
            ex: vec![0.0; n],
            ez: vec![0.0; len],
            cx: vec![0.0; n],
            cz: vec![0.0; len],
            hz: vec![0.0; len],
            steps,
            on: true,
        }
    }

    /// The steps the next solve may take: [`Refinement::steps`] while on, else 0.
    pub fn steps_now(&self) -> usize {
        if self.on { self.steps } else { 0 }
    }

    /// Solves for `(Δx, Δz)` with at most `steps` refinement steps; each stops at rounding
    /// level or when a step no longer halves the residual.
    pub fn solve(
        &mut self,
        sys: &mut impl Reduced,
        steps: usize,
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        sys.solve_reduced(rx, rz, dx, dz);
        self.adx_sum.copy_from_slice(sys.adx());
        let scale = 1.0 + norm_inf(rx).max(norm_inf(rz));
        let mut last = f64::INFINITY;
        for _ in 0..steps {
            // e_x = r_x − AᵀΔz,  e_z = r_z − (AΔx − HΔz)
            sys.at_mul(dz, &mut self.ex);
            for (e, r) in self.ex.iter_mut().zip(rx) {
                *e = r - *e;
            }
            sys.h(dz, &mut self.hz);
            for (((e, r), adx), hz) in self.ez.iter_mut().zip(rz).zip(&self.adx_sum).zip(&self.hz) {
                *e = r - (adx - hz);
            }
            let e = norm_inf(&self.ex).max(norm_inf(&self.ez));
            if e.is_nan() || e >= 0.5 * last || e <= 1e-14 * scale {
                break;
            }
            last = e;
            sys.solve_reduced(&self.ex, &self.ez, &mut self.cx, &mut self.cz);
            for (d, c) in dx.iter_mut().zip(&self.cx) {
                *d += c;
            }
            for (d, c) in dz.iter_mut().zip(&self.cz) {
                *d += c;
            }
            for (sum, a) in self.adx_sum.iter_mut().zip(sys.adx()) {
                *sum += a;
            }
        }
    }
}
