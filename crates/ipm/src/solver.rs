//! The path-following loop on the homogeneous self-dual embedding (docs/ipm.md §2, §5).
//!
//! Embedding of `min q'x s.t. A x + s = b, s ∈ K` and its dual (Ye, Todd & Mizuno 1994, in the
//! form used by CVXOPT and Clarabel):
//!
//! ```text
//!     r_x = Aᵀz + q τ = 0,    r_z = A x + s − b τ = 0,    r_τ = q'x + b'z + κ = 0,
//!     s ∈ K,  z ∈ K*,  τ, κ ≥ 0,   centred by  s ∘ z = μ e,  τ κ = μ.
//! ```
//!
//! A solution with `τ > 0` is an optimum `(x, s, z)/τ`; one with `κ > 0` is a certificate of
//! infeasibility. Each iteration linearises around the current point with the NT scaling
//! (`cones.rs`), solves the reduced KKT system (`kkt.rs`) for two right-hand sides and recovers
//! `Δτ` from the last two equations. Mehrotra predictor-corrector by default; the thesis' basic
//! method (fixed `σ`, Antoniou & Lu Algorithm 14.1) on request. One step length `α` for all
//! variables (the embedding couples them through `τ`), `α = min(1, γ α_max)`.
//!
//! Every buffer is allocated once in [`Work::new`]; the iterations themselves do not allocate
//! for problems whose PSD blocks have order ≤ `dense::SMALL` (all grasp models).

use crate::cones::{Scaling, jordan, min_eig};
use crate::data::{Data, dot, norm_inf};
use crate::kkt::Kkt;
use crate::settings::Variant;
use crate::{
    ConeKind, ConicProblem, Info, ProblemError, Settings, SettingsError, Solution, Status,
};

/// Why a solve could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The problem data are malformed.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// A setting is out of range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// A warm start whose sizes do not match the problem.
    #[error("warm start does not fit the problem: {0}")]
    WarmStart(String),
}

/// Solves `problem` and reports how the solve ended in [`Solution::status`].
///
/// ```
/// use ipm::{ConicProblem, Settings, Status};
/// // min x0 + x1  s.t.  x0 >= 1, x1 >= 2   (as  -x <= -[1, 2])
/// let mut p = ConicProblem::new(vec![1.0, 1.0]);
/// p.push_inequalities(&[vec![-1.0, 0.0], vec![0.0, -1.0]], &[-1.0, -2.0]);
/// let sol = ipm::solve(&p, &Settings::default()).unwrap();
/// assert_eq!(sol.status, Status::Optimal);
/// assert!((sol.info.primal_objective - 3.0).abs() < 1e-8);
/// ```
pub fn solve(problem: &ConicProblem, settings: &Settings) -> Result<Solution, SolveError> {
    problem.validate()?;
    settings.validate()?;
    let data = Data::new(problem);
    let mut ipm = Ipm::new(&data, settings);
    Ok(ipm.run(None))
}

/// Solves `problem` starting from a previous solution of a problem of the same shape (a
/// neighbouring vertex of an uncertainty sweep, the previous control cycle): `x`, `s` and `z`
/// are taken over and pushed back into the interior of the cone, `τ = κ = 1`. Falls back to
/// nothing: if the start does not fit, it is an error.
pub fn solve_warm(
    problem: &ConicProblem,
    settings: &Settings,
    start: &Solution,
) -> Result<Solution, SolveError> {
    problem.validate()?;
    settings.validate()?;
    let data = Data::new(problem);
    if start.x.len() != data.n
        || start.s.len() != data.blocks.len()
        || start.z.len() != data.blocks.len()
        || data
            .blocks
            .iter()
            .zip(&start.s)
            .any(|(b, s)| s.len() != b.len())
        || data
            .blocks
            .iter()
            .zip(&start.z)
            .any(|(b, z)| z.len() != b.len())
    {
        return Err(SolveError::WarmStart("sizes differ".into()));
    }
    let flat = |v: &[Vec<f64>]| v.iter().flatten().copied().collect::<Vec<f64>>();
    let p = Point {
        x: start.x.clone(),
        s: flat(&start.s),
        z: flat(&start.z),
        tau: 1.0,
        kappa: 1.0,
    };
    if !p.x.iter().chain(&p.s).chain(&p.z).all(|v| v.is_finite()) {
        return Err(SolveError::WarmStart("non-finite values".into()));
    }
    let mut ipm = Ipm::new(&data, settings);
    Ok(ipm.run(Some(p)))
}

/// The iterate of the embedding.
#[derive(Clone)]
struct Point {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
    tau: f64,
    kappa: f64,
}

/// A search direction.
struct Direction {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
    tau: f64,
    kappa: f64,
}

impl Direction {
    fn zeros(n: usize, len: usize) -> Self {
        Direction {
            x: vec![0.0; n],
            s: vec![0.0; len],
            z: vec![0.0; len],
            tau: 0.0,
            kappa: 0.0,
        }
    }
}

/// Iterative refinement of the KKT solves starts once the largest of the relative residuals
/// and gap, or μ relative to the first μ, is below this (or whenever a factorisation needed
/// regularisation).
const REFINE_BELOW: f64 = 1e-5;

/// Residuals and objectives at the current point, normalised by τ.
#[derive(Default)]
struct Measures {
    rtau: f64,
    pobj: f64,
    dobj: f64,
    pres: f64,
    dres: f64,
    gap_abs: f64,
    gap_rel: f64,
    mu: f64,
}

/// All buffers of one solve.
struct Work {
    scal: Vec<Scaling>,
    kkt: Kkt,
    rx: Vec<f64>,
    rz: Vec<f64>,
    /// `Aᵀz` and `A x + s` at the current point (from [`Ipm::measures`], for the
    /// infeasibility test).
    atz: Vec<f64>,
    ax_s: Vec<f64>,
    /// `A x1`, the constant system's `A Δx` (for `Δs` in [`Ipm::newton`]).
    ax1: Vec<f64>,
    x1: Vec<f64>,
    z1: Vec<f64>,
    x2: Vec<f64>,
    z2: Vec<f64>,
    mq: Vec<f64>,
    srx: Vec<f64>,
    srz: Vec<f64>,
    wl: Vec<f64>,
    tmp: Vec<f64>,
    tmp2: Vec<f64>,
    ds: Vec<f64>,
    s_t: Vec<f64>,
    z_t: Vec<f64>,
    blk: Vec<f64>,
    dir: Direction,
    aff: Direction,
    best: Point,
    best_info: Info,
    best_merit: f64,
}

impl Work {
    fn new(data: &Data, st: &Settings) -> Work {
        let (n, len) = (data.n, data.len);
        let maxd = data
            .blocks
            .iter()
            .filter(|b| b.kind != ConeKind::Zero)
            .map(|b| b.dim)
            .max()
            .unwrap_or(0);
        let z = || vec![0.0; len];
        Work {
            scal: data
                .blocks
                .iter()
                .map(|b| Scaling::new(b.kind, b.dim))
                .collect(),
            kkt: Kkt::new(data, st.kkt, st.static_reg, st.refine_steps),
            rx: vec![0.0; n],
            rz: z(),
            atz: vec![0.0; n],
            ax_s: z(),
            ax1: z(),
            x1: vec![0.0; n],
            z1: z(),
            x2: vec![0.0; n],
            z2: z(),
            mq: data.q.iter().map(|v| -v).collect(),
            srx: vec![0.0; n],
            srz: z(),
            wl: z(),
            tmp: z(),
            tmp2: z(),
            ds: z(),
            s_t: z(),
            z_t: z(),
            blk: vec![0.0; maxd * maxd],
            dir: Direction::zeros(n, len),
            aff: Direction::zeros(n, len),
            best: Point {
                x: vec![0.0; n],
                s: z(),
                z: z(),
                tau: 1.0,
                kappa: 1.0,
            },
            best_info: Info::default(),
            best_merit: f64::INFINITY,
        }
    }
}

struct Ipm<'a> {
    data: &'a Data,
    st: &'a Settings,
}

impl<'a> Ipm<'a> {
    fn new(data: &'a Data, st: &'a Settings) -> Self {
        Ipm { data, st }
    }

    fn kinds(&self) -> impl Iterator<Item = (ConeKind, usize, std::ops::Range<usize>)> + '_ {
        self.data
            .blocks
            .iter()
            .map(|b| (b.kind, b.dim, b.off..b.off + b.len()))
    }

    /// Adds `t e` to every cone block of `v` (`e` = ones / identity).
    fn add_identity(&self, v: &mut [f64], t: f64) {
        for (kind, d, rng) in self.kinds() {
            match kind {
                ConeKind::Zero => {}
                ConeKind::NonNeg => v[rng].iter_mut().for_each(|x| *x += t),
                ConeKind::Soc => v[rng.start] += t,
                ConeKind::Psd => {
                    for i in 0..d {
                        v[rng.start + i + i * d] += t;
                    }
                }
            }
        }
    }

    /// Smallest eigenvalue of `v` over the cone blocks (∞ when there are none).
    fn min_eig(&self, v: &[f64], scratch: &mut [f64]) -> f64 {
        let mut m = f64::INFINITY;
        for (kind, d, rng) in self.kinds() {
            match kind {
                ConeKind::Zero => {}
                ConeKind::NonNeg => m = v[rng].iter().fold(m, |a, &x| a.min(x)),
                ConeKind::Soc => m = m.min(crate::cones::soc_min(&v[rng])),
                ConeKind::Psd => {
                    m = m.min(min_eig(&v[rng], d, scratch).unwrap_or(f64::NEG_INFINITY))
                }
            }
        }
        m
    }

    /// Pushes `v` into the interior of `K` the way CVXOPT does: if it is not clearly inside,
    /// add `(1 + t) e` with `t = −λ_min`.
    fn shift_into_cone(&self, v: &mut [f64], scratch: &mut [f64]) {
        let t = -self.min_eig(v, scratch);
        if t.is_finite() && t >= -1e-8 * norm_inf(v).max(1.0) {
            self.add_identity(v, 1.0 + t);
        }
    }

    /// Moves a warm start's `s` and `z` into the interior: `+ ω e` with `ω` a small fraction
    /// of their size, or more if they are outside.
    fn recentre_warm(&self, v: &mut [f64], scratch: &mut [f64]) {
        let omega = 1e-2 * (1.0 + norm_inf(v)).sqrt();
        let t = -self.min_eig(v, scratch);
        if t.is_finite() {
            self.add_identity(v, omega + t.max(0.0));
        }
    }

    fn initial_point(&self, w: &mut Work) -> Option<Point> {
        let d = self.data;
        for sc in &mut w.scal {
            sc.set_identity();
        }
        w.kkt.factor(d, &w.scal);
        let mut x = vec![0.0; d.n];
        let mut z = vec![0.0; d.len];
        // min ½‖s‖² s.t. A x + s = b:  [0 Aᵀ; A −I][x; z] = [0; b],  s = −z.
        w.srx.fill(0.0);
        w.kkt.solve(d, &w.scal, &w.srx, &d.b, &mut x, &mut z);
        let mut s: Vec<f64> = z.iter().map(|v| -v).collect();
        for (kind, _, rng) in self.kinds() {
            if kind == ConeKind::Zero {
                s[rng].fill(0.0);
            }
        }
        self.shift_into_cone(&mut s, &mut w.blk);
        // min ½‖z‖² s.t. Aᵀz + q = 0:  [0 Aᵀ; A −I][x; z] = [−q; 0].
        w.srz.fill(0.0);
        w.kkt.solve(d, &w.scal, &w.mq, &w.srz, &mut w.x2, &mut z);
        self.shift_into_cone(&mut z, &mut w.blk);
        let ok = x.iter().chain(&s).chain(&z).all(|v| v.is_finite());
        ok.then_some(Point {
            x,
            s,
            z,
            tau: 1.0,
            kappa: 1.0,
        })
    }

    fn measures(&self, p: &Point, w: &mut Work) -> Measures {
        let (rx, rz) = (&mut w.rx, &mut w.rz);
        let d = self.data;
        // Residuals relative to the sizes of the terms that cancel in them (as SCS measures
        // them): `‖A'z + qτ‖ / (τ + ‖qτ‖ + ‖A'z‖)`, `‖Ax + s − bτ‖ / (τ + ‖bτ‖ + ‖Ax‖ + ‖s‖)`.
        // Not relative to `‖x‖ + ‖z‖`: a huge iterate then hides an `A'z + q` far from zero,
        // and the dual objective is no bound (issue 6: a grasp LP reported optimal 1.5e-4
        // above its optimum, with `z` near 1e6 and `A'z + q` at 2.7e-3).
        d.at_mul(&p.z, &mut w.atz);
        let n_atz = norm_inf(&w.atz);
        for i in 0..d.n {
            rx[i] = w.atz[i] + d.q[i] * p.tau;
        }
        d.a_mul(&p.x, &mut w.ax_s);
        let n_ax = norm_inf(&w.ax_s);
        for i in 0..d.len {
            w.ax_s[i] += p.s[i];
            rz[i] = w.ax_s[i] - d.b[i] * p.tau;
        }
        let qx = dot(&d.q, &p.x);
        let bz = dot(&d.b, &p.z);
        let rtau = qx + bz + p.kappa;
        let pobj = qx / p.tau;
        let dobj = -bz / p.tau;
        let pres = norm_inf(rz) / (p.tau * (1.0 + norm_inf(&d.b)) + n_ax + norm_inf(&p.s));
        let dres = norm_inf(rx) / (p.tau * (1.0 + norm_inf(&d.q)) + n_atz);
        let gap_abs = (pobj - dobj).abs();
        let gap_rel = gap_abs / pobj.abs().min(dobj.abs()).max(1.0);
        let mu = (dot(&p.s, &p.z) + p.tau * p.kappa) / (d.degree as f64 + 1.0);
        Measures {
            rtau,
            pobj,
            dobj,
            pres,
            dres,
            gap_abs,
            gap_rel,
            mu,
        }
    }

    fn update_scalings(&self, p: &Point, scal: &mut [Scaling]) -> bool {
        self.kinds()
            .zip(scal)
            .all(|((_, _, rng), sc)| sc.update(&p.s[rng.clone()], &p.z[rng]).is_ok())
    }

    /// Solves the linearised embedding for the right-hand sides `(d_x, d_z, d_τ, d_s, d_κ)`
    /// (`w.srx`, `w.srz`, `dtau`, `w.ds`, `dkappa`) into `out`:
    ///
    /// ```text
    ///   Aᵀ Δz + q Δτ = −d_x,   A Δx + Δs − b Δτ = −d_z,   q'Δx + b'Δz + Δκ = −d_τ,
    ///   λ ∘ (W Δz + W^{-T} Δs) = −d_s,   κ Δτ + τ Δκ = −d_κ.
    /// ```
    fn newton(&self, p: &Point, w: &mut Work, dtau: f64, dkappa: f64, affine: bool) {
        let d = self.data;
        // r_z = −d_z + Wᵀ(λ \ d_s), r_x = −d_x.
        for ((_, _, rng), sc) in self.kinds().zip(&w.scal) {
            sc.lambda_div(&w.ds[rng.clone()], &mut w.tmp[rng.clone()]);
            sc.w_t(&w.tmp[rng.clone()], &mut w.wl[rng], &mut w.blk);
        }
        for k in 0..d.len {
            w.tmp2[k] = -w.srz[k] + w.wl[k];
        }
        for i in 0..d.n {
            w.srx[i] = -w.srx[i];
        }
        w.kkt
            .solve(d, &w.scal, &w.srx, &w.tmp2, &mut w.x2, &mut w.z2);
        for i in 0..d.n {
            w.srx[i] = -w.srx[i];
        }
        let num = -dtau + dkappa / p.tau - dot(&d.q, &w.x2) - dot(&d.b, &w.z2);
        let den = dot(&d.q, &w.x1) + dot(&d.b, &w.z1) - p.kappa / p.tau;
        let t = num / den;
        let out = if affine { &mut w.aff } else { &mut w.dir };
        out.tau = t;
        for i in 0..d.n {
            out.x[i] = w.x2[i] + t * w.x1[i];
        }
        for i in 0..d.len {
            out.z[i] = w.z2[i] + t * w.z1[i];
        }
        // Δs from the primal equation, Δs = −d_z − AΔx + bΔτ, rather than from the
        // complementarity row (−Wᵀ(λ \ d_s) − HΔz, equal in exact arithmetic): the primal
        // residual then shrinks exactly as the step says even when the KKT solve is inexact,
        // and the error goes into complementarity, which the next iteration re-centres
        // (as SDPT3 does for its dual slack).
        // AΔx = A x2 + t A x1, both from the KKT solves.
        let ax2 = w.kkt.a_dx();
        for (kind, _, rng) in self.kinds() {
            for k in rng {
                out.s[k] = if kind == ConeKind::Zero {
                    0.0
                } else {
                    -w.srz[k] - (ax2[k] + t * w.ax1[k]) + d.b[k] * t
                };
            }
        }
        out.kappa = -(dkappa + p.kappa * t) / p.tau;
    }

    /// Scaled directions `W^{-T}Δs`, `WΔz` (into `w.s_t`, `w.z_t`) and the largest step
    /// keeping the point interior.
    fn max_step(&self, p: &Point, w: &mut Work, affine: bool) -> f64 {
        let dir = if affine { &w.aff } else { &w.dir };
        let mut a = f64::INFINITY;
        for ((kind, _, rng), sc) in self.kinds().zip(&w.scal) {
            if kind == ConeKind::Zero {
                continue;
            }
            sc.w_inv_t(&dir.s[rng.clone()], &mut w.s_t[rng.clone()], &mut w.blk);
            sc.w(&dir.z[rng.clone()], &mut w.z_t[rng.clone()], &mut w.blk);
            a = a
                .min(sc.max_step(&w.s_t[rng.clone()], &mut w.blk))
                .min(sc.max_step(&w.z_t[rng], &mut w.blk));
        }
        if dir.tau < 0.0 {
            a = a.min(-p.tau / dir.tau);
        }
        if dir.kappa < 0.0 {
            a = a.min(-p.kappa / dir.kappa);
        }
        a
    }

    fn run(&mut self, warm: Option<Point>) -> Solution {
        let d = self.data;
        let st = self.st;
        let mut w = Work::new(d, st);
        let mut info = Info::default();
        let start = match warm {
            Some(mut p) => {
                for (kind, _, rng) in self.kinds() {
                    if kind == ConeKind::Zero {
                        p.s[rng].fill(0.0);
                    }
                }
                self.recentre_warm(&mut p.s, &mut w.blk);
                self.recentre_warm(&mut p.z, &mut w.blk);
                Some(p)
            }
            None => self.initial_point(&mut w),
        };
        let Some(mut p) = start else {
            return self.finish(None, Status::NumericalError, info);
        };
        if st.verbose {
            eprintln!(
                "ipm: n = {}, cone rows = {}, equality rows = {}, degree = {}, variant = {:?}, kkt = {}",
                d.n,
                d.len,
                d.m_eq,
                d.degree,
                st.variant,
                if w.kkt.is_separable() {
                    "separable"
                } else {
                    "dense"
                }
            );
            eprintln!(
                "{:>4} {:>14} {:>14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>7}",
                "iter",
                "pcost",
                "dcost",
                "gap",
                "pres",
                "dres",
                "tau",
                "kappa",
                "mu",
                "step",
                "sigma"
            );
        }
        let mut small_steps = 0;
        let mut have_best = false;
        let (mut last_step, mut last_sigma) = (f64::NAN, f64::NAN);
        let mut mu0 = f64::INFINITY;
        for iter in 0..=st.max_iter {
            let m = self.measures(&p, &mut w);
            info.iterations = iter;
            info.primal_objective = m.pobj;
            info.dual_objective = m.dobj;
            info.gap_abs = m.gap_abs;
            info.gap_rel = m.gap_rel;
            info.primal_residual = m.pres;
            info.dual_residual = m.dres;
            info.mu = m.mu;
            if st.verbose {
                eprintln!(
                    "{:>4} {:>14.7e} {:>14.7e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>7.4} {:>7.4}",
                    iter,
                    m.pobj,
                    m.dobj,
                    m.gap_abs,
                    m.pres,
                    m.dres,
                    p.tau,
                    p.kappa,
                    m.mu,
                    last_step,
                    last_sigma
                );
            }
            if ![m.pobj, m.dobj, m.pres, m.dres, m.mu]
                .iter()
                .all(|v| v.is_finite())
            {
                return self.give_up(&w, have_best, Status::NumericalError, info);
            }
            let merit = m.pres.max(m.dres).max(m.gap_rel.min(m.gap_abs));
            if merit < w.best_merit {
                w.best_merit = merit;
                clone_point(&p, &mut w.best);
                w.best_info = info.clone();
                have_best = true;
            }
            if m.pres <= st.tol_feas
                && m.dres <= st.tol_feas
                && (m.gap_abs <= st.tol_gap_abs || m.gap_rel <= st.tol_gap_rel)
            {
                return self.finish(Some(p), Status::Optimal, info);
            }
            if let Some(status) = self.infeasibility(&p, &w) {
                return self.finish(Some(p), status, info);
            }
            if iter == st.max_iter {
                break;
            }
            if !self.update_scalings(&p, &mut w.scal) {
                return self.give_up(&w, have_best, Status::NumericalError, info);
            }
            w.kkt.factor(d, &w.scal);
            if w.kkt.regularised_pivots > 0 {
                info.regularised_factorisations += 1;
            }
            // Refinement only where the directions must be accurate: near the end (every
            // measure, or μ relative to its start, below REFINE_BELOW: an infeasible
            // problem's residuals never get small, its μ does) or when the factorisation was
            // regularised. Early on an inexact direction costs nothing (the next iteration
            // starts from the true residuals), and skipping it halves the cost of the solves.
            if iter == 0 {
                mu0 = m.mu;
            }
            w.kkt.refine =
                w.kkt.regularised_pivots > 0 || merit <= REFINE_BELOW || m.mu <= REFINE_BELOW * mu0;
            // Constant system K [x1; z1] = [−q; b].
            w.kkt.solve(d, &w.scal, &w.mq, &d.b, &mut w.x1, &mut w.z1);
            w.ax1.copy_from_slice(w.kkt.a_dx());

            let mu = m.mu;
            // d_s = λ ∘ λ per block.
            for ((_, _, rng), sc) in self.kinds().zip(&w.scal) {
                sc.lambda_sq(&mut w.ds[rng]);
            }
            let sigma = match st.variant {
                Variant::Mehrotra => {
                    w.srx.copy_from_slice(&w.rx);
                    w.srz.copy_from_slice(&w.rz);
                    self.newton(&p, &mut w, m.rtau, p.tau * p.kappa, true);
                    let a_aff = self.max_step(&p, &mut w, true).min(1.0);
                    let sigma = (1.0 - a_aff).powi(3);
                    // d_s = λ∘λ + (W^{-T}Δs_a) ∘ (W Δz_a) − σ μ e
                    for (kind, dim, rng) in self.kinds() {
                        jordan(
                            kind,
                            dim,
                            &w.s_t[rng.clone()],
                            &w.z_t[rng.clone()],
                            &mut w.tmp[rng.clone()],
                            &mut w.blk,
                        );
                        for k in rng {
                            w.ds[k] += w.tmp[k];
                        }
                    }
                    self.add_identity(&mut w.ds, -sigma * mu);
                    let dk = p.tau * p.kappa + w.aff.tau * w.aff.kappa - sigma * mu;
                    self.combined(&p, &mut w, &m, sigma, dk);
                    sigma
                }
                Variant::Basic { sigma } => {
                    self.add_identity(&mut w.ds, -sigma * mu);
                    let dk = p.tau * p.kappa - sigma * mu;
                    self.combined(&p, &mut w, &m, sigma, dk);
                    sigma
                }
            };
            let a_max = self.max_step(&p, &mut w, false);
            let alpha = (st.gamma * a_max).min(1.0);
            if !alpha.is_finite() || !w.dir.tau.is_finite() {
                return self.give_up(&w, have_best, Status::NumericalError, info);
            }
            for i in 0..d.n {
                p.x[i] += alpha * w.dir.x[i];
            }
            for i in 0..d.len {
                p.s[i] += alpha * w.dir.s[i];
                p.z[i] += alpha * w.dir.z[i];
            }
            p.tau += alpha * w.dir.tau;
            p.kappa += alpha * w.dir.kappa;
            info.step = (alpha, alpha);
            last_step = alpha;
            last_sigma = sigma;
            small_steps = if alpha < 1e-8 { small_steps + 1 } else { 0 };
            if small_steps >= 5 {
                return self.give_up(&w, have_best, Status::Stalled, info);
            }
        }
        self.give_up(&w, have_best, Status::MaxIterations, info)
    }

    /// The direction towards `σμ` with residuals scaled by `1 − σ` into `w.dir`.
    fn combined(&self, p: &Point, w: &mut Work, m: &Measures, sigma: f64, dkappa: f64) {
        let f = 1.0 - sigma;
        for i in 0..self.data.n {
            w.srx[i] = f * w.rx[i];
        }
        for k in 0..self.data.len {
            w.srz[k] = f * w.rz[k];
        }
        self.newton(p, w, f * m.rtau, dkappa, false);
    }

    /// Ends a run that did not converge: returns the best point seen, `AlmostOptimal` if it
    /// meets the reduced tolerance, `status` otherwise (with the iteration count so far).
    fn give_up(&self, w: &Work, have_best: bool, status: Status, last: Info) -> Solution {
        if !have_best {
            return self.finish(None, status, last);
        }
        let mut info = w.best_info.clone();
        info.iterations = last.iterations;
        info.regularised_factorisations = last.regularised_factorisations;
        let st = if w.best_merit <= self.st.tol_reduced {
            Status::AlmostOptimal
        } else {
            status
        };
        self.finish(Some(w.best.clone()), st, info)
    }

    /// Tests the current point for a certificate of primal or dual infeasibility (with the
    /// products `Aᵀz`, `A x + s` that [`Ipm::measures`] formed at this point).
    fn infeasibility(&self, p: &Point, w: &Work) -> Option<Status> {
        let d = self.data;
        let tol = self.st.tol_infeas;
        let bz = dot(&d.b, &p.z);
        if bz < 0.0 && norm_inf(&w.atz) <= tol * -bz {
            return Some(Status::PrimalInfeasible);
        }
        let qx = dot(&d.q, &p.x);
        if qx < 0.0 && norm_inf(&w.ax_s) <= tol * -qx {
            return Some(Status::DualInfeasible);
        }
        None
    }

    fn finish(&self, p: Option<Point>, status: Status, info: Info) -> Solution {
        let d = self.data;
        let Some(p) = p else {
            return Solution {
                status,
                x: vec![f64::NAN; d.n],
                s: vec![],
                z: vec![],
                info,
            };
        };
        let split =
            |v: &[f64]| -> Vec<Vec<f64>> { self.kinds().map(|(_, _, r)| v[r].to_vec()).collect() };
        let (x, s, z) = match status {
            Status::PrimalInfeasible => {
                let f = -1.0 / dot(&d.b, &p.z);
                let z: Vec<f64> = p.z.iter().map(|v| v * f).collect();
                (vec![f64::NAN; d.n], vec![f64::NAN; d.len], z)
            }
            Status::DualInfeasible => {
                let f = -1.0 / dot(&d.q, &p.x);
                let x: Vec<f64> = p.x.iter().map(|v| v * f).collect();
                let s: Vec<f64> = p.s.iter().map(|v| v * f).collect();
                (x, s, vec![f64::NAN; d.len])
            }
            _ => {
                let f = 1.0 / p.tau;
                let sc = |v: &[f64]| v.iter().map(|a| a * f).collect::<Vec<f64>>();
                (sc(&p.x), sc(&p.s), sc(&p.z))
            }
        };
        Solution {
            status,
            x,
            s: split(&s),
            z: split(&z),
            info,
        }
    }
}

fn clone_point(from: &Point, to: &mut Point) {
    to.x.copy_from_slice(&from.x);
    to.s.copy_from_slice(&from.s);
    to.z.copy_from_slice(&from.z);
    to.tau = from.tau;
    to.kappa = from.kappa;
}
