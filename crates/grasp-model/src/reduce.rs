//! The reduction to the free parameter `φ` (docs/theory.md §5) and the conic problems for `ipm`.
//!
//! With the SVD `W = U S Vᵀ` and `rank W = 6`, every solution of `W c = −f_ext` (2.1) is
//!
//! ```text
//!     c = c0 + V_η φ,    c0 = −W⁺ f_ext = −V_6 S⁻¹ Uᵀ f_ext,    V_η = V[:, 6..n]
//! ```
//!
//! and at `rank W = r < 6`, when the load lies in the range of `W` ([`RANGE_TOLERANCE`]), the
//! same with `r` in place of 6 (docs/theory.md §6).
//!
//! and the problems in `φ` are, in `ipm`'s form `min q'x s.t. A x + s = b, s ∈ K`:
//!
//! * LP (3.10): `min (V_ηᵀ w)ᵀ φ  s.t.  −A V_η φ ≤ A c0` (one NonNeg block, `A` of (3.3));
//! * SDP (4.7): `min (V_ηᵀ w)ᵀ φ  s.t.  P(c0) − ε I − Σ_j φ_j (−P(V_η[:, j])) ⪰ 0`, one PSD
//!   block per LMI block of [`crate::friction::lmi_blocks`], i.e. `B = P_i(c0) − ε I` and
//!   `A_j = −P_i(V_η[:, j])`, so that `B − Σ_j φ_j A_j = P_i(c0 + V_η φ) − ε I`.
//!
//! The back-map is `c* = c0 + V_η φ*` (3.11); the objective is `p = w'c0 + (V_ηᵀ w)'φ`.
//!
//! [`full_space_problem`] is the same optimum in the variables `c` themselves: a Zero block
//! `W c = −f_ext` and the friction blocks with `c0 = 0`, `V_η = I`.
//!
//! If `rank W < 6` the left null space of `W` (the last columns of `U`) holds the motions of the
//! object that no contact force opposes; [`GraspSvd::deficiency`] describes them in words,
//! [`GraspSvd::load_outside_range`] gives the load's component along them.

use faer::{Mat, MatRef};
use ipm::{Block, ConeKind, ConicProblem, Entry};

use crate::error::GraspError;
use crate::friction::{LinearRow, contact_rows, linear_rows, lmi_blocks};
use crate::model::{Grasp, contact_label};
use crate::vec3::{cross, dot, norm, scale, sub};
use crate::words;

/// The rank tolerance: `σ_i` counts when `σ_i > 1e-10 · σ_max · max(n, 6)`.
pub fn rank_tolerance(sigma_max: f64, n: usize) -> f64 {
    1e-10 * sigma_max * n.max(6) as f64
}

/// A grasp with `rank W < 6` is solved when the load's component outside the range of `W`,
/// `‖U_⊥ U_⊥ᵀ f_ext‖₂`, is at most `RANGE_TOLERANCE (1 + ‖f_ext‖₂)`; else no contact forces
/// balance it ([`GraspError::RankDeficient`]).
pub const RANGE_TOLERANCE: f64 = 1e-9;

fn norm6(v: &[f64; 6]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The grasp matrix and its SVD `W = U S Vᵀ` (full, or thin: only `V`'s first 6 columns).
#[derive(Clone, Debug)]
pub struct GraspSvd {
    /// `W`, `6 × n`.
    pub W: Mat<f64>,
    /// `U`, `6 × 6`.
    pub U: Mat<f64>,
    /// Singular values, nonincreasing, `min(6, n)` of them.
    pub sigma: Vec<f64>,
    /// `V`, `n × n` (thin: `n × min(6, n)`).
    pub V: Mat<f64>,
    /// Numerical rank ([`rank_tolerance`]).
    pub rank: usize,
    /// The tolerance the rank was decided with.
    pub tolerance: f64,
    /// Whether the full SVD was asked for ([`GraspSvd::new`]) rather than the thin one: with
    /// `W` it determines every other field.
    full: bool,
}

/// The SVD of the wide `6 × n` `W` (`n ≥ 6`) by [`ipm::wide_svd`] (its QR, then the Jacobi
/// SVD of the `6 × 6` `R`) into `U`, `sigma` (nonincreasing) and `V` (`full`: all `n`
/// columns; else the first 6), each resized. False when `n < 6`, when `R` is singular or the
/// sweeps do not converge.
fn wide_svd(
    W: &Mat<f64>,
    full: bool,
    U: &mut Mat<f64>,
    sigma: &mut Vec<f64>,
    V: &mut Mat<f64>,
) -> bool {
    const K: usize = 6;
    let n = W.ncols();
    if W.nrows() != K || n < K {
        return false;
    }
    let cols = if full { n } else { K };
    // Wᵀ (column-major: row i of W is column i of Wᵀ) and V's columns: on the stack for up
    // to 16 components (four point or soft-finger contacts), else on the heap.
    let (mut wt_stack, mut v_stack) = ([0.0; 16 * K], [0.0; 16 * 16]);
    let (mut wt_heap, mut v_heap);
    let (wt, v) = if n <= 16 {
        (&mut wt_stack[..n * K], &mut v_stack[..n * cols])
    } else {
        wt_heap = vec![0.0; n * K];
        v_heap = vec![0.0; n * cols];
        (&mut wt_heap[..], &mut v_heap[..])
    };
    for i in 0..n {
        for (k, &x) in W.col_as_slice(i).iter().enumerate() {
            wt[i + k * n] = x;
        }
    }
    let (mut u, mut sg) = ([0.0; K * K], [0.0; K]);
    if !ipm::wide_svd(wt, n, &mut u, &mut sg, v) {
        return false;
    }
    fill(U, &u, K);
    sigma.clear();
    sigma.extend_from_slice(&sg);
    fill(V, v, n);
    true
}

/// `M ←` the column-major `rows`-row `a`, in `M`'s storage when it has that shape.
fn fill(M: &mut Mat<f64>, a: &[f64], rows: usize) {
    let cols = a.len() / rows;
    if (M.nrows(), M.ncols()) == (rows, cols) {
        for (c, col) in a.chunks_exact(rows).enumerate() {
            M.col_as_slice_mut(c).copy_from_slice(col);
        }
    } else {
        *M = MatRef::from_column_major_slice(a, rows, cols).to_owned();
    }
}

impl GraspSvd {
    /// Forms `W` ([`crate::matrix::grasp_matrix`]) and its SVD.
    pub fn new(grasp: &Grasp) -> Result<GraspSvd, GraspError> {
        Self::compute(grasp, true)
    }

    /// [`GraspSvd::new`] without the null space of `W`: `V` is `n × 6` (the full SVD when
    /// `n < 6`). Enough for the rank,
    /// `W⁺` and the deficiency; the full `V` costs `O(n²)` memory and more than the rest of a
    /// full-space solve at m = 64 (measured with callgrind, docs/performance.md).
    pub fn thin(grasp: &Grasp) -> Result<GraspSvd, GraspError> {
        Self::compute(grasp, false)
    }

    fn compute(grasp: &Grasp, full: bool) -> Result<GraspSvd, GraspError> {
        Self::compute_in(grasp, full, None)
    }

    /// [`GraspSvd::compute`] in the storage of `spare` (an earlier `GraspSvd`) where it fits;
    /// `spare` itself when it is the same kind of SVD of the same `W`, bit for bit (a grasp
    /// whose load, limits, friction or weights changed, or the same grasp again).
    fn compute_in(
        grasp: &Grasp,
        full: bool,
        spare: Option<GraspSvd>,
    ) -> Result<GraspSvd, GraspError> {
        let (mut W, mut U, mut sigma, mut V) = match spare {
            Some(s) if s.full == full && crate::matrix::is_grasp_matrix(grasp, &s.W) => {
                return Ok(s);
            }
            Some(s) => (s.W, s.U, s.sigma, s.V),
            None => (Mat::new(), Mat::new(), Vec::new(), Mat::new()),
        };
        crate::matrix::fill_grasp_matrix(grasp, &mut W);
        // With fewer than 6 force components the thin `U` has only `n` columns and the left
        // null space that [`GraspSvd::deficiency`] names would be missing.
        let asked = full;
        let full = full || W.ncols() < 6;
        let err = |e| GraspError::LinearAlgebra(format!("SVD of W: {e:?}"));
        if wide_svd(&W, full, &mut U, &mut sigma, &mut V) {
            let tolerance = rank_tolerance(sigma[0], W.ncols());
            if sigma[5] > tolerance {
                return Ok(GraspSvd {
                    U,
                    V,
                    W,
                    sigma,
                    rank: 6,
                    tolerance,
                    full: asked,
                });
            }
        }
        // Rank-deficient (or the Jacobi sweeps failed): faer's SVD, whose `U` also names the
        // directions the grasp cannot resist.
        let (U, sigma, V) = if full {
            let svd = W.svd().map_err(err)?;
            let sigma: Vec<f64> = svd.S().column_vector().iter().copied().collect();
            (svd.U().to_owned(), sigma, svd.V().to_owned())
        } else {
            let svd = W.thin_svd().map_err(err)?;
            let sigma: Vec<f64> = svd.S().column_vector().iter().copied().collect();
            (svd.U().to_owned(), sigma, svd.V().to_owned())
        };
        let smax = sigma.first().copied().unwrap_or(0.0);
        let tolerance = rank_tolerance(smax, W.ncols());
        let rank = sigma.iter().filter(|&&s| s > tolerance).count();
        Ok(GraspSvd {
            U,
            V,
            W,
            sigma,
            rank,
            tolerance,
            full: asked,
        })
    }

    /// The part of the wrench `f` outside the range of `W`, `U_⊥ U_⊥ᵀ f` (zero at full rank).
    pub fn load_outside_range(&self, f: &[f64; 6]) -> [f64; 6] {
        let mut out = [0.0; 6];
        for k in self.rank..6 {
            let u = self.U.col_as_slice(k);
            let p: f64 = u.iter().zip(f).map(|(a, b)| a * b).sum();
            for (o, a) in out.iter_mut().zip(u) {
                *o += p * a;
            }
        }
        out
    }

    /// When `rank W < 6`: an orthonormal basis of the left null space of `W` (each `[v; ω]`)
    /// and its description in words; `None` when the rank is full.
    ///
    /// A left null vector `u = [v; ω]` satisfies `uᵀ[d; p × d] = d · (v + ω × p) = 0` for every
    /// wrench column: it is a rigid motion (velocity `v` of the centre of mass, angular velocity
    /// `ω`) that moves no contact along any of its force directions. The basis is rotated so
    /// that pure translations (`ω = 0`, "force along …") come apart from rotations ("torque
    /// about the axis …"); a rotation axis is named by the contacts it passes through.
    pub fn deficiency(&self, grasp: &Grasp) -> Option<(Vec<[f64; 6]>, String)> {
        if self.rank >= 6 {
            return None;
        }
        let k = 6 - self.rank;
        let N = self.U.as_ref().subcols(self.rank, k);
        // Split translations from rotations: the right singular vectors of N's ω rows.
        let Nw = N.subrows(3, 3).to_owned();
        let (rot_basis, sv) = match Nw.svd() {
            Ok(s) => (
                s.V().to_owned(),
                s.S().column_vector().iter().copied().collect::<Vec<_>>(),
            ),
            Err(_) => (Mat::<f64>::identity(k, k), vec![1.0; k.min(3)]),
        };
        let Y = N * &rot_basis;
        let mut directions = Vec::with_capacity(k);
        let mut rotations = Vec::new();
        let mut translations = Vec::new();
        for j in 0..k {
            let u: [f64; 6] = std::array::from_fn(|r| Y[(r, j)]);
            directions.push(u);
            if sv.get(j).copied().unwrap_or(0.0) > 1e-8 {
                rotations.push(u);
            } else {
                translations.push([u[0], u[1], u[2]]);
            }
        }
        let mut parts = describe_rotations(grasp, &rotations);
        match translations.len() {
            0 => {}
            1 => parts.push(format!(
                "force along {}",
                words::vec(&canonical_sign(unit(translations[0])))
            )),
            2 => {
                let n = unit(cross(translations[0], translations[1]));
                parts.push(format!(
                    "force in any direction perpendicular to {}",
                    words::vec(&canonical_sign(n))
                ));
            }
            _ => parts.push("force in any direction".to_string()),
        }
        Some((directions, parts.join("; ")))
    }
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = norm(&a);
    if l > 0.0 { scale(1.0 / l, a) } else { a }
}

/// Flips `a` so that its largest entry is positive (an axis has no preferred sign).
fn canonical_sign(a: [f64; 3]) -> [f64; 3] {
    let mut k = 0;
    for j in 1..3 {
        if a[j].abs() > a[k].abs() + 1e-12 {
            k = j;
        }
    }
    if a[k] < 0.0 { scale(-1.0, a) } else { a }
}

struct Axis {
    a: [f64; 3],
    point: [f64; 3],
    pitch: f64,
    on_axis: Vec<usize>,
}

fn describe_rotations(grasp: &Grasp, rotations: &[[f64; 6]]) -> Vec<String> {
    let scale_len = 1.0
        + grasp
            .contacts
            .iter()
            .map(|c| norm(&c.position))
            .fold(0.0, f64::max);
    let tol = 1e-6 * scale_len;
    let axes: Vec<Axis> = rotations
        .iter()
        .map(|u| {
            let (v, w) = ([u[0], u[1], u[2]], [u[3], u[4], u[5]]);
            let ww = dot(w, w);
            let a = canonical_sign(unit(w));
            let point = scale(1.0 / ww, cross(w, v));
            let pitch = dot(w, v) / ww;
            let on_axis = (0..grasp.contacts.len())
                .filter(|&i| norm(&cross(sub(grasp.contacts[i].position, point), a)) <= tol)
                .collect();
            Axis {
                a,
                point,
                pitch,
                on_axis,
            }
        })
        .collect();
    let names = |idx: &[usize]| -> String {
        let labels: Vec<String> = idx
            .iter()
            .map(|&i| contact_label(i, &grasp.contacts[i].name))
            .collect();
        words::and_list(&labels)
    };
    // Several rotations about axes through the same contacts: say so once.
    if axes.len() >= 2
        && axes
            .iter()
            .all(|x| x.pitch.abs() <= tol && !x.on_axis.is_empty() && x.on_axis == axes[0].on_axis)
    {
        let through = names(&axes[0].on_axis);
        return vec![if axes.len() == 3 {
            format!("torque about any axis through {through}")
        } else {
            let n = canonical_sign(unit(cross(axes[0].a, axes[1].a)));
            format!(
                "torque about any axis through {through} perpendicular to {}",
                words::vec(&n)
            )
        }];
    }
    axes.iter()
        .map(|x| {
            let dir = words::vec(&x.a);
            let place = match x.on_axis.len() {
                0 if norm(&x.point) <= tol => format!("the axis {dir} through the centre of mass"),
                0 => format!("the axis {dir} through the point {}", words::vec(&x.point)),
                1 => format!("the axis {dir} through {}", names(&x.on_axis)),
                _ => format!("the axis through {}", names(&x.on_axis)),
            };
            if x.pitch.abs() <= tol {
                format!("torque about {place}")
            } else {
                format!(
                    "torque about {place} combined with force along it (pitch {})",
                    words::num(x.pitch)
                )
            }
        })
        .collect()
}

/// The reduction of docs/theory.md §5 (§6 at `rank W < 6` with a load in the range of `W`).
#[derive(Clone, Debug)]
pub struct Reduction {
    /// `W` and its SVD.
    pub svd: GraspSvd,
    /// `c0 = −W⁺ f_ext`, the least-norm solution of (2.1).
    pub c0: Vec<f64>,
}

impl Reduction {
    /// Forms `W`, its SVD, `c0` and `V_η`; [`GraspError::RankDeficient`] when `rank W < 6` and
    /// the load has a component outside the range of `W`.
    pub fn new(grasp: &Grasp) -> Result<Reduction, GraspError> {
        Self::with_svd(grasp, GraspSvd::new(grasp)?)
    }

    /// The same without `V_η` (from [`GraspSvd::thin`]): what the full-space and structured
    /// formulations need (`W`, the rank check, `W⁺` for certificates). Not for
    /// [`Reduction::conic_problem`], [`Reduction::back_map`] or [`Reduction::phi_of`].
    pub fn thin(grasp: &Grasp) -> Result<Reduction, GraspError> {
        Self::with_svd(grasp, GraspSvd::thin(grasp)?)
    }

    /// [`Reduction::new`] for the reduced formulation, [`Reduction::thin`] otherwise,
    /// computed in the storage of `spare` (an earlier reduction) where it fits, with the SVD
    /// of `spare` itself when it is of the same kind and `W` is unchanged, bit for bit.
    pub fn for_formulation(
        grasp: &Grasp,
        formulation: crate::solve::Formulation,
        spare: Option<Reduction>,
    ) -> Result<Reduction, GraspError> {
        let full = formulation == crate::solve::Formulation::Reduced;
        let (svd, c0) = spare.map(|r| (r.svd, r.c0)).unzip();
        let svd = GraspSvd::compute_in(grasp, full, svd)?;
        Self::with_svd_in(grasp, svd, c0.unwrap_or_default())
    }

    fn with_svd(grasp: &Grasp, svd: GraspSvd) -> Result<Reduction, GraspError> {
        Self::with_svd_in(grasp, svd, Vec::new())
    }

    /// [`Reduction::with_svd`] with `c0` in the storage of `c0`; [`GraspError::RankDeficient`]
    /// when `rank W < 6` and the load has a component outside the range of `W`
    /// ([`RANGE_TOLERANCE`]).
    pub(crate) fn with_svd_in(
        grasp: &Grasp,
        svd: GraspSvd,
        c0: Vec<f64>,
    ) -> Result<Reduction, GraspError> {
        let r = svd.rank;
        if r < 6 {
            let outside = svd.load_outside_range(&grasp.wrench);
            let f_norm = norm6(&grasp.wrench);
            if norm6(&outside) > RANGE_TOLERANCE * (1.0 + f_norm) {
                let (directions, description) = svd
                    .deficiency(grasp)
                    .unwrap_or_else(|| (Vec::new(), String::new()));
                return Err(GraspError::RankDeficient {
                    rank: r,
                    directions,
                    description,
                    load_outside: outside,
                });
            }
        }
        Ok(Self::balancing_in(grasp, svd, c0))
    }

    /// The reduction whatever the load: `c0 = −W⁺ f_ext` balances the load's component in the
    /// range of `W` only (its sizes are those of a balanceable load's problems).
    pub(crate) fn balancing(grasp: &Grasp, svd: GraspSvd) -> Reduction {
        Self::balancing_in(grasp, svd, Vec::new())
    }

    fn balancing_in(grasp: &Grasp, svd: GraspSvd, mut c0: Vec<f64>) -> Reduction {
        let r = svd.rank;
        let n = svd.W.ncols();
        let f = &grasp.wrench;
        // c0 = −V_r S_r⁻¹ U_rᵀ f_ext
        let mut y = [0.0; 6];
        for (k, yk) in y.iter_mut().enumerate().take(r) {
            *yk = -(0..6).map(|row| svd.U[(row, k)] * f[row]).sum::<f64>() / svd.sigma[k];
        }
        // Σ_k V[i, k] y_k column by column, from −0 as `Iterator::sum`.
        c0.clear();
        c0.resize(n, -0.0);
        for (k, &yk) in y.iter().enumerate().take(r) {
            for (c, v) in c0.iter_mut().zip(svd.V.col_as_slice(k)) {
                *c += v * yk;
            }
        }
        Reduction { svd, c0 }
    }

    /// The directions the contacts cannot resist (`rank W < 6` with the load in the range of
    /// `W`, which is then solved), as [`GraspSvd::deficiency`] gives them; `None` at full rank.
    pub fn unresisted(&self, grasp: &Grasp) -> Option<(Vec<[f64; 6]>, String)> {
        self.svd.deficiency(grasp)
    }

    /// `V_η = V[:, r..n]` (`r = rank W`, 6 for a grasp that resists every wrench), an
    /// orthonormal basis of the null space of `W` (`n × 0` in a [`Reduction::thin`]).
    pub fn V_eta(&self) -> MatRef<'_, f64> {
        let V = self.svd.V.as_ref();
        let r = self.svd.rank;
        V.subcols(r, V.ncols() - r)
    }

    /// Column `j` of `V_η`.
    fn V_eta_col(&self, j: usize) -> &[f64] {
        self.svd.V.col_as_slice(self.svd.rank + j)
    }

    /// `W`.
    pub fn W(&self) -> MatRef<'_, f64> {
        self.svd.W.as_ref()
    }

    /// True for a [`Reduction::thin`] (no `V_η`) of a grasp with free parameters.
    pub fn is_thin(&self) -> bool {
        self.svd.V.ncols() < self.c0.len()
    }

    /// Number of free parameters `n − rank W` (`n − 6` for a grasp that resists every
    /// wrench).
    pub fn free_parameters(&self) -> usize {
        self.svd.V.ncols() - self.svd.rank
    }

    /// `c = c0 + V_η φ` (3.11).
    pub fn back_map(&self, phi: &[f64]) -> Vec<f64> {
        // Σ_j V_η[i, j] φ_j column by column, from −0 as `Iterator::sum` (so each sum has the
        // bits of `sum`), then c0 added (`+` commutes exactly).
        let mut c = vec![-0.0; self.c0.len()];
        for (j, &p) in phi.iter().enumerate().take(self.free_parameters()) {
            for (ci, v) in c.iter_mut().zip(self.V_eta_col(j)) {
                *ci += v * p;
            }
        }
        for (ci, c0) in c.iter_mut().zip(&self.c0) {
            *ci += c0;
        }
        c
    }

    /// `φ = V_ηᵀ (c − c0)`: the parameters of the point of the equilibrium set nearest `c`.
    pub fn phi_of(&self, c: &[f64]) -> Vec<f64> {
        let V_eta = self.V_eta();
        (0..V_eta.ncols())
            .map(|j| {
                (0..c.len())
                    .map(|i| V_eta[(i, j)] * (c[i] - self.c0[i]))
                    .sum()
            })
            .collect()
    }

    /// The least-squares `w` of `Wᵀ w ≈ g` in the range of `W`: `w = U_r S_r⁻¹ V_rᵀ g`.
    pub fn wrench_least_squares(&self, g: &[f64]) -> [f64; 6] {
        let svd = &self.svd;
        let r = svd.rank;
        let y: Vec<f64> = (0..r)
            .map(|k| (0..g.len()).map(|i| svd.V[(i, k)] * g[i]).sum::<f64>() / svd.sigma[k])
            .collect();
        std::array::from_fn(|row| (0..r).map(|k| svd.U[(row, k)] * y[k]).sum())
    }

    /// The reduced problem in `φ` (module documentation), in `ipm`'s form. The constraint
    /// blocks are: one NonNeg block of the linear rows ([`crate::friction::linear_rows`]:
    /// the pyramid rows of point-pyramid contacts and the normal-force limits) when there are
    /// any, then one PSD block per LMI block of [`crate::friction::lmi_blocks`], in that order.
    pub fn conic_problem(&self, grasp: &Grasp) -> ConicProblem {
        let mut problem = ConicProblem::new(Vec::new());
        self.conic_problem_in(grasp, &mut problem);
        problem
    }

    /// [`Reduction::conic_problem`] into `problem`, in its storage where it fits (the LP).
    pub fn conic_problem_in(&self, grasp: &Grasp, problem: &mut ConicProblem) {
        debug_assert!(
            !self.is_thin(),
            "the reduced problem needs V_η (Reduction::new)"
        );
        let k = self.free_parameters();
        let w = grasp.objective_vector();
        let q = (0..k).map(|j| self.V_eta_col(j).iter().zip(&w).map(|(v, w)| v * w).sum());
        let ranges = grasp.ranges();
        if grasp.is_lp() {
            problem.q.clear();
            problem.q.extend(q);
            problem.n = k;
            problem.blocks.truncate(1);
            let block = problem.blocks.pop();
            problem
                .blocks
                .push(self.linear_block(grasp, &ranges, block));
            return;
        }
        *problem = ConicProblem::new(q.collect());
        if (0..grasp.contacts.len()).any(|i| contact_rows(grasp, i).next().is_some()) {
            let block = self.linear_block(grasp, &ranges, None);
            problem.blocks.push(block);
        }
        for (i, lmi) in lmi_blocks(grasp) {
            let r = ranges[i].clone();
            let d = lmi.dim();
            let mut b = lmi.matrix(&self.c0[r.clone()]);
            for t in 0..d {
                b[t + t * d] -= grasp.margin;
            }
            let mut a = Vec::new();
            for j in 0..k {
                let col = &self.V_eta_col(j)[r.clone()];
                let m = lmi.matrix(col);
                for c in 0..d {
                    for row in 0..=c {
                        let v = m[row + c * d];
                        if v != 0.0 {
                            a.push(Entry {
                                row,
                                col: c,
                                var: j,
                                val: -v,
                            });
                        }
                    }
                }
            }
            problem.blocks.push(Block {
                kind: ConeKind::Psd,
                dim: d,
                b,
                a,
            });
        }
    }

    /// The NonNeg block of the linear rows in `φ` (in the storage of `spare` when given):
    /// row `coef · c_i ≥ rhs` with `c = c0 + V_η φ` is `s = (coef · c0_i − rhs) − (−coef ·
    /// V_η,i) φ ≥ 0`. Each entry reads only its contact's components, a sum of 3 products,
    /// not of `n`; the pyramid rows' zeros and ones (`[1, 0, 0]`, `[m, ±1, 0]`, `[m, 0, ±1]`)
    /// change only the sign of a zero, and zeros are left out.
    fn linear_block(
        &self,
        grasp: &Grasp,
        ranges: &[std::ops::Range<usize>],
        spare: Option<Block>,
    ) -> Block {
        let k = self.free_parameters();
        let (mut b, mut a) = match spare {
            Some(Block { mut b, mut a, .. }) => {
                b.clear();
                a.clear();
                (b, a)
            }
            None => (Vec::new(), Vec::new()),
        };
        // the rows once, with their contact's first component
        let rows: Vec<(usize, LinearRow)> = (0..grasp.contacts.len())
            .flat_map(|i| contact_rows(grasp, i))
            .map(|row| (ranges[row.contact].start, row))
            .collect();
        b.extend(rows.iter().map(|(start, row)| {
            let c0 = &self.c0[*start..];
            (0..3).map(|t| row.coef[t] * c0[t]).sum::<f64>() - row.rhs
        }));
        let dim = b.len();
        a.reserve(dim * k);
        for j in 0..k {
            let col = self.V_eta_col(j);
            for (r, (start, row)) in rows.iter().enumerate() {
                let v = &col[*start..];
                let g = (0..3).map(|t| row.coef[t] * v[t]).sum::<f64>();
                if g != 0.0 {
                    a.push(Entry {
                        row: r,
                        col: 0,
                        var: j,
                        val: -g,
                    });
                }
            }
        }
        Block {
            kind: ConeKind::NonNeg,
            dim,
            b,
            a,
        }
    }
}

/// The objective `wᵀc` and the equality block of the full-space problems (this one and the
/// structured one), without their cones: `W c = −f_ext` at full rank; at rank `r < 6` the `r`
/// independent rows `U_rᵀ W c = −U_rᵀ f_ext` (the load lies in the range of `W`, so the rows
/// dropped hold for every `c`, and the equality block keeps full row rank).
pub(crate) fn equilibrium_problem(grasp: &Grasp, red: &Reduction) -> ConicProblem {
    let r = red.svd.rank;
    if r >= 6 {
        let e: Vec<f64> = grasp.wrench.iter().map(|f| -f).collect();
        return equality_problem(grasp, red.W(), e);
    }
    let U_r = red.svd.U.as_ref().subcols(0, r);
    let E = U_r.transpose() * red.W();
    let e = (0..r)
        .map(|k| {
            -(0..6)
                .map(|row| U_r[(row, k)] * grasp.wrench[row])
                .sum::<f64>()
        })
        .collect();
    equality_problem(grasp, E.as_ref(), e)
}

/// `min wᵀc s.t. E c = e` (a Zero block), the cones to be added.
fn equality_problem(grasp: &Grasp, E: MatRef<'_, f64>, e: Vec<f64>) -> ConicProblem {
    let n = grasp.components();
    let rows = E.nrows();
    let mut problem = ConicProblem::new(grasp.objective_vector());
    let mut a = Vec::with_capacity(rows * n);
    for j in 0..n {
        for r in 0..rows {
            if E[(r, j)] != 0.0 {
                a.push(Entry {
                    row: r,
                    col: 0,
                    var: j,
                    val: E[(r, j)],
                });
            }
        }
    }
    problem.blocks.push(Block {
        kind: ConeKind::Zero,
        dim: rows,
        b: e,
        a,
    });
    problem
}

/// The NonNeg block of linear rows (the grasp's, [`linear_rows`], or one contact's) in the
/// full-space variables `c`: `s = A c − rhs ≥ 0`, i.e. `b = −rhs`, entries `−A`, column by
/// column.
/// `None` without linear rows.
pub(crate) fn linear_block_full(
    rows: &[LinearRow],
    ranges: &[std::ops::Range<usize>],
) -> Option<Block> {
    if rows.is_empty() {
        return None;
    }
    let mut a = Vec::with_capacity(rows.len() * 3);
    for (r, row) in rows.iter().enumerate() {
        let off = ranges[row.contact].start;
        for (t, &v) in row.coef.iter().enumerate() {
            if v != 0.0 {
                a.push(Entry {
                    row: r,
                    col: 0,
                    var: off + t,
                    val: -v,
                });
            }
        }
    }
    a.sort_by_key(|e| (e.var, e.row));
    Some(Block {
        kind: ConeKind::NonNeg,
        dim: rows.len(),
        b: rows.iter().map(|row| 0.0 - row.rhs).collect(), // +0 without a right-hand side
        a,
    })
}

/// The full-space problem in `c` (module documentation): block 0 is the Zero block of
/// equilibrium (`equilibrium_problem`); then the friction blocks in the order of
/// [`Reduction::conic_problem`].
pub fn full_space_problem(grasp: &Grasp, red: &Reduction) -> ConicProblem {
    let mut problem = equilibrium_problem(grasp, red);
    let ranges = grasp.ranges();
    let rows = linear_rows(grasp);
    problem.blocks.extend(linear_block_full(&rows, &ranges));
    for (i, lmi) in lmi_blocks(grasp) {
        let off = ranges[i].start;
        let d = lmi.dim();
        let mut b = vec![0.0; d * d];
        for r in 0..d {
            b[r + r * d] = -grasp.margin;
        }
        let mut a = Vec::new();
        for (t, &coef) in lmi.diag().iter().enumerate() {
            if coef != 0.0 {
                a.extend((0..d).map(|r| Entry {
                    row: r,
                    col: r,
                    var: off + t,
                    val: -coef,
                }));
            }
        }
        for (r, row) in lmi.arm().enumerate() {
            for (t, &coef) in row.iter().enumerate() {
                if coef != 0.0 {
                    a.push(Entry {
                        row: r,
                        col: d - 1,
                        var: off + t,
                        val: -coef,
                    });
                }
            }
        }
        problem.blocks.push(Block {
            kind: ConeKind::Psd,
            dim: d,
            b,
            a,
        });
    }
    problem
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The QR + Jacobi SVD against faer's SVD on wide matrices of the grasp shapes (6 × 12,
    /// 6 × 16, 6 × 7, 6 × 48, a badly scaled one): the same singular values, `U Σ Vᵀ = W`,
    /// orthonormal `U` and `V`, and `W V_η = 0`.
    #[test]
    fn wide_svd_is_an_svd() {
        let mut seed = 12345u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (n, row_scale) in [(12, 1.0), (16, 1.0), (7, 1.0), (48, 1.0), (12, 1e-3)] {
            let W = Mat::from_fn(6, n, |r, _| rnd() * if r >= 3 { row_scale } else { 1.0 });
            for full in [true, false] {
                let (mut U, mut sigma, mut V) = (Mat::new(), Vec::new(), Mat::new());
                assert!(
                    wide_svd(&W, full, &mut U, &mut sigma, &mut V),
                    "full-rank W"
                );
                assert_eq!(V.ncols(), if full { n } else { 6 });
                let reference = W.svd().unwrap();
                for (k, s) in sigma.iter().enumerate() {
                    let r = reference.S().column_vector()[k];
                    assert!((s - r).abs() <= 1e-13 * sigma[0], "sigma {k}: {s} vs {r}");
                }
                let S = Mat::from_fn(6, 6, |r, c| if r == c { sigma[r] } else { 0.0 });
                let back = &U * &S * V.subcols(0, 6).transpose();
                let err = (&back - &W).norm_max();
                assert!(err <= 1e-14 * sigma[0] * n as f64, "U S V' − W: {err}");
                let eye = |k: usize| Mat::<f64>::identity(k, k);
                assert!((U.transpose() * &U - eye(6)).norm_max() <= 1e-14);
                assert!((V.transpose() * &V - eye(V.ncols())).norm_max() <= 1e-14 * n as f64);
                if full {
                    let null = (&W * V.subcols(6, n - 6)).norm_max();
                    assert!(null <= 1e-14 * sigma[0] * n as f64, "W V_eta: {null}");
                }
            }
        }
    }

    /// Rank-deficient or too narrow: no fast SVD, the caller falls back to faer's.
    #[test]
    fn wide_svd_declines_singular_and_narrow_matrices() {
        let mut W = Mat::from_fn(6, 12, |r, c| ((r * 7 + c * 3) % 5) as f64 - 2.0);
        for c in 0..12 {
            W[(5, c)] = 0.0;
        }
        let refused = |W: &Mat<f64>| {
            let (mut U, mut sigma, mut V) = (Mat::new(), Vec::new(), Mat::new());
            !wide_svd(W, true, &mut U, &mut sigma, &mut V)
        };
        assert!(refused(&W));
        assert!(refused(&Mat::from_fn(6, 5, |r, c| (r + c) as f64)));
    }
}
