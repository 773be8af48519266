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
    Ok(Ipm::new(&data, settings).run())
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

struct Ipm<'a> {
    data: &'a Data,
    st: &'a Settings,
}

/// Residuals and objectives at the current point, normalised by τ.
struct Measures {
    rx: Vec<f64>,
    rz: Vec<f64>,
    rtau: f64,
    pobj: f64,
    dobj: f64,
    pres: f64,
    dres: f64,
    gap_abs: f64,
    gap_rel: f64,
    mu: f64,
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
                ConeKind::Psd => {
                    for i in 0..d {
                        v[rng.start + i + i * d] += t;
                    }
                }
            }
        }
    }

    /// Smallest eigenvalue of `v` over the cone blocks (∞ when there are none).
    fn min_eig(&self, v: &[f64]) -> f64 {
        let mut m = f64::INFINITY;
        for (kind, d, rng) in self.kinds() {
            match kind {
                ConeKind::Zero => {}
                ConeKind::NonNeg => m = v[rng].iter().fold(m, |a, &x| a.min(x)),
                ConeKind::Psd => m = m.min(min_eig(&v[rng], d).unwrap_or(f64::NEG_INFINITY)),
            }
        }
        m
    }

    /// Pushes `v` into the interior of `K` the way CVXOPT does: if it is not clearly inside,
    /// add `(1 + t) e` with `t = −λ_min`.
    fn shift_into_cone(&self, v: &mut [f64]) {
        let t = -self.min_eig(v);
        if t.is_finite() && t >= -1e-8 * norm_inf(v).max(1.0) {
            self.add_identity(v, 1.0 + t);
        }
    }

    fn initial_point(&self) -> Option<Point> {
        let d = self.data;
        let scal: Vec<Scaling> = self
            .kinds()
            .map(|(k, dim, _)| Scaling::identity(k, dim))
            .collect();
        let kkt = Kkt::assemble(d, &scal, self.st.static_reg, self.st.refine_steps);
        let mut x = vec![0.0; d.n];
        let mut z = vec![0.0; d.len];
        // min ½‖s‖² s.t. A x + s = b:  [0 Aᵀ; A −I][x; z] = [0; b],  s = −z.
        kkt.solve(d, &scal, &vec![0.0; d.n], &d.b, &mut x, &mut z);
        let mut s: Vec<f64> = z.iter().map(|v| -v).collect();
        for (kind, _, rng) in self.kinds() {
            if kind == ConeKind::Zero {
                s[rng].fill(0.0);
            }
        }
        self.shift_into_cone(&mut s);
        // min ½‖z‖² s.t. Aᵀz + q = 0:  [0 Aᵀ; A −I][x; z] = [−q; 0].
        let mq: Vec<f64> = d.q.iter().map(|v| -v).collect();
        let mut xt = vec![0.0; d.n];
        kkt.solve(d, &scal, &mq, &vec![0.0; d.len], &mut xt, &mut z);
        self.shift_into_cone(&mut z);
        let ok = x.iter().chain(&s).chain(&z).all(|v| v.is_finite());
        ok.then_some(Point {
            x,
            s,
            z,
            tau: 1.0,
            kappa: 1.0,
        })
    }

    fn measures(&self, p: &Point) -> Measures {
        let d = self.data;
        let mut rx = vec![0.0; d.n];
        d.at_mul(&p.z, &mut rx);
        for i in 0..d.n {
            rx[i] += d.q[i] * p.tau;
        }
        let mut rz = vec![0.0; d.len];
        d.a_mul(&p.x, &mut rz);
        for i in 0..d.len {
            rz[i] += p.s[i] - d.b[i] * p.tau;
        }
        let qx = dot(&d.q, &p.x);
        let bz = dot(&d.b, &p.z);
        let rtau = qx + bz + p.kappa;
        let pobj = qx / p.tau;
        let dobj = -bz / p.tau;
        let (nx, ns, nz) = (
            norm_inf(&p.x) / p.tau,
            norm_inf(&p.s) / p.tau,
            norm_inf(&p.z) / p.tau,
        );
        let pres = norm_inf(&rz) / p.tau / (1.0 + norm_inf(&d.b) + nx + ns);
        let dres = norm_inf(&rx) / p.tau / (1.0 + norm_inf(&d.q) + nx + nz);
        let gap_abs = (pobj - dobj).abs();
        let gap_rel = gap_abs / pobj.abs().min(dobj.abs()).max(1.0);
        let mu = (dot(&p.s, &p.z) + p.tau * p.kappa) / (d.degree as f64 + 1.0);
        Measures {
            rx,
            rz,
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

    fn scalings(&self, p: &Point) -> Option<Vec<Scaling>> {
        self.kinds()
            .map(|(kind, d, rng)| match kind {
                ConeKind::Zero => Some(Scaling::Zero),
                ConeKind::NonNeg => Scaling::nonneg(&p.s[rng.clone()], &p.z[rng]).ok(),
                ConeKind::Psd => Scaling::psd(&p.s[rng.clone()], &p.z[rng], d).ok(),
            })
            .collect()
    }

    /// Solves the linearised embedding for the right-hand sides `(d_x, d_z, d_τ, d_s, d_κ)`:
    ///
    /// ```text
    ///   Aᵀ Δz + q Δτ = −d_x,   A Δx + Δs − b Δτ = −d_z,   q'Δx + b'Δz + Δκ = −d_τ,
    ///   λ ∘ (W Δz + W^{-T} Δs) = −d_s,   κ Δτ + τ Δκ = −d_κ.
    /// ```
    #[allow(clippy::too_many_arguments)]
    fn newton(
        &self,
        p: &Point,
        kkt: &Kkt,
        scal: &[Scaling],
        x1: &[f64],
        z1: &[f64],
        dx: &[f64],
        dzr: &[f64],
        dtau: f64,
        ds: &[f64],
        dkappa: f64,
        out: &mut Direction,
    ) {
        let d = self.data;
        // W ᵀ(λ \ d_s) per block.
        let mut wl = vec![0.0; d.len];
        let mut tmp = vec![0.0; d.len];
        let _ = &wl;
        for ((_, _, rng), sc) in self.kinds().zip(scal) {
            sc.lambda_div(&ds[rng.clone()], &mut tmp[rng.clone()]);
            sc.w_t(&tmp[rng.clone()], &mut wl[rng]);
        }
        let rx: Vec<f64> = dx.iter().map(|v| -v).collect();
        let rz: Vec<f64> = dzr.iter().zip(&wl).map(|(a, b)| -a + b).collect();
        let mut x2 = vec![0.0; d.n];
        let mut z2 = vec![0.0; d.len];
        kkt.solve(d, scal, &rx, &rz, &mut x2, &mut z2);
        let num = -dtau + dkappa / p.tau - dot(&d.q, &x2) - dot(&d.b, &z2);
        let den = dot(&d.q, x1) + dot(&d.b, z1) - p.kappa / p.tau;
        let t = num / den;
        out.tau = t;
        for i in 0..d.n {
            out.x[i] = x2[i] + t * x1[i];
        }
        for i in 0..d.len {
            out.z[i] = z2[i] + t * z1[i];
        }
        // Δs from the primal equation, Δs = −d_z − AΔx + bΔτ, rather than from the
        // complementarity row (−Wᵀ(λ \ d_s) − HΔz, equal in exact arithmetic): the primal
        // residual then shrinks exactly as the step says even when the KKT solve is inexact,
        // and the error goes into complementarity, which the next iteration re-centres
        // (as SDPT3 does for its dual slack).
        d.a_mul(&out.x, &mut tmp);
        for (kind, _, rng) in self.kinds() {
            for k in rng {
                out.s[k] = if kind == ConeKind::Zero {
                    0.0
                } else {
                    -dzr[k] - tmp[k] + d.b[k] * t
                };
            }
        }
        out.kappa = -(dkappa + p.kappa * t) / p.tau;
    }

    /// Scaled directions `W^{-T}Δs`, `WΔz` and the largest step keeping the point interior.
    fn max_step(
        &self,
        p: &Point,
        scal: &[Scaling],
        dir: &Direction,
        s_t: &mut [f64],
        z_t: &mut [f64],
    ) -> f64 {
        let mut a = f64::INFINITY;
        for ((kind, _, rng), sc) in self.kinds().zip(scal) {
            if kind == ConeKind::Zero {
                continue;
            }
            sc.w_inv_t(&dir.s[rng.clone()], &mut s_t[rng.clone()]);
            sc.w(&dir.z[rng.clone()], &mut z_t[rng.clone()]);
            a = a
                .min(sc.max_step(&s_t[rng.clone()]))
                .min(sc.max_step(&z_t[rng]));
        }
        if dir.tau < 0.0 {
            a = a.min(-p.tau / dir.tau);
        }
        if dir.kappa < 0.0 {
            a = a.min(-p.kappa / dir.kappa);
        }
        a
    }

    fn run(&self) -> Solution {
        let d = self.data;
        let st = self.st;
        let mut info = Info::default();
        let Some(mut p) = self.initial_point() else {
            return self.finish(None, Status::NumericalError, info);
        };
        if st.verbose {
            eprintln!(
                "ipm: n = {}, cone rows = {}, equality rows = {}, degree = {}, variant = {:?}",
                d.n, d.len, d.m_eq, d.degree, st.variant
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
        let mut dir = Direction::zeros(d.n, d.len);
        let mut aff = Direction::zeros(d.n, d.len);
        let (mut s_t, mut z_t) = (vec![0.0; d.len], vec![0.0; d.len]);
        let (mut s_ta, mut z_ta) = (vec![0.0; d.len], vec![0.0; d.len]);
        let mut ds = vec![0.0; d.len];
        let mut tmp = vec![0.0; d.len];
        let mut small_steps = 0;
        let mut best: Option<(f64, Point, Info)> = None;
        let (mut last_step, mut last_sigma) = (f64::NAN, f64::NAN);
        for iter in 0..=st.max_iter {
            let m = self.measures(&p);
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
                return self.give_up(best, Status::NumericalError, info);
            }
            let merit = m.pres.max(m.dres).max(m.gap_rel.min(m.gap_abs));
            if best.as_ref().is_none_or(|b| merit < b.0) {
                best = Some((merit, p.clone(), info.clone()));
            }
            if m.pres <= st.tol_feas
                && m.dres <= st.tol_feas
                && (m.gap_abs <= st.tol_gap_abs || m.gap_rel <= st.tol_gap_rel)
            {
                return self.finish(Some(p), Status::Optimal, info);
            }
            if let Some(status) = self.infeasibility(&p) {
                return self.finish(Some(p), status, info);
            }
            if iter == st.max_iter {
                break;
            }
            let Some(scal) = self.scalings(&p) else {
                return self.give_up(best, Status::NumericalError, info);
            };
            let kkt = Kkt::assemble(d, &scal, st.static_reg, st.refine_steps);
            if kkt.regularised_pivots > 0 {
                info.regularised_factorisations += 1;
            }
            // Constant system K [x1; z1] = [−q; b].
            let mq: Vec<f64> = d.q.iter().map(|v| -v).collect();
            let (mut x1, mut z1) = (vec![0.0; d.n], vec![0.0; d.len]);
            kkt.solve(d, &scal, &mq, &d.b, &mut x1, &mut z1);

            let mu = m.mu;
            let sigma;
            // λ ∘ λ per block.
            for ((_, _, rng), sc) in self.kinds().zip(&scal) {
                sc.lambda_sq(&mut ds[rng]);
            }
            match st.variant {
                Variant::Mehrotra => {
                    self.newton(
                        &p,
                        &kkt,
                        &scal,
                        &x1,
                        &z1,
                        &m.rx,
                        &m.rz,
                        m.rtau,
                        &ds,
                        p.tau * p.kappa,
                        &mut aff,
                    );
                    let a_aff = self
                        .max_step(&p, &scal, &aff, &mut s_ta, &mut z_ta)
                        .min(1.0);
                    sigma = (1.0 - a_aff).powi(3);
                    // d_s = λ∘λ + (W^{-T}Δs_a) ∘ (W Δz_a) − σ μ e
                    for (kind, dim, rng) in self.kinds() {
                        jordan(
                            kind,
                            dim,
                            &s_ta[rng.clone()],
                            &z_ta[rng.clone()],
                            &mut tmp[rng.clone()],
                        );
                        for k in rng {
                            ds[k] += tmp[k];
                        }
                    }
                    self.add_identity(&mut ds, -sigma * mu);
                    let f = 1.0 - sigma;
                    let rx: Vec<f64> = m.rx.iter().map(|v| f * v).collect();
                    let rz: Vec<f64> = m.rz.iter().map(|v| f * v).collect();
                    let dk = p.tau * p.kappa + aff.tau * aff.kappa - sigma * mu;
                    self.newton(
                        &p,
                        &kkt,
                        &scal,
                        &x1,
                        &z1,
                        &rx,
                        &rz,
                        f * m.rtau,
                        &ds,
                        dk,
                        &mut dir,
                    );
                }
                Variant::Basic { sigma: s } => {
                    sigma = s;
                    self.add_identity(&mut ds, -sigma * mu);
                    let f = 1.0 - sigma;
                    let rx: Vec<f64> = m.rx.iter().map(|v| f * v).collect();
                    let rz: Vec<f64> = m.rz.iter().map(|v| f * v).collect();
                    let dk = p.tau * p.kappa - sigma * mu;
                    self.newton(
                        &p,
                        &kkt,
                        &scal,
                        &x1,
                        &z1,
                        &rx,
                        &rz,
                        f * m.rtau,
                        &ds,
                        dk,
                        &mut dir,
                    );
                }
            }
            let a_max = self.max_step(&p, &scal, &dir, &mut s_t, &mut z_t);
            let alpha = (st.gamma * a_max).min(1.0);
            if !alpha.is_finite() || !dir.tau.is_finite() {
                return self.give_up(best, Status::NumericalError, info);
            }
            for i in 0..d.n {
                p.x[i] += alpha * dir.x[i];
            }
            for i in 0..d.len {
                p.s[i] += alpha * dir.s[i];
                p.z[i] += alpha * dir.z[i];
            }
            p.tau += alpha * dir.tau;
            p.kappa += alpha * dir.kappa;
            info.step = (alpha, alpha);
            last_step = alpha;
            last_sigma = sigma;
            small_steps = if alpha < 1e-8 { small_steps + 1 } else { 0 };
            if small_steps >= 5 {
                return self.give_up(best, Status::Stalled, info);
            }
        }
        self.give_up(best, Status::MaxIterations, info)
    }

    /// Ends a run that did not converge: returns the best point seen, `AlmostOptimal` if it
    /// meets the reduced tolerance, `status` otherwise (with the iteration count so far).
    fn give_up(&self, best: Option<(f64, Point, Info)>, status: Status, last: Info) -> Solution {
        match best {
            Some((merit, p, mut info)) => {
                info.iterations = last.iterations;
                info.regularised_factorisations = last.regularised_factorisations;
                let st = if merit <= self.st.tol_reduced {
                    Status::AlmostOptimal
                } else {
                    status
                };
                self.finish(Some(p), st, info)
            }
            None => self.finish(None, status, last),
        }
    }

    /// Tests the current point for a certificate of primal or dual infeasibility.
    fn infeasibility(&self, p: &Point) -> Option<Status> {
        let d = self.data;
        let tol = self.st.tol_infeas;
        let bz = dot(&d.b, &p.z);
        if bz < 0.0 {
            let mut atz = vec![0.0; d.n];
            d.at_mul(&p.z, &mut atz);
            if norm_inf(&atz) <= tol * -bz {
                return Some(Status::PrimalInfeasible);
            }
        }
        let qx = dot(&d.q, &p.x);
        if qx < 0.0 {
            let mut ax = vec![0.0; d.len];
            d.a_mul(&p.x, &mut ax);
            for i in 0..d.len {
                ax[i] += p.s[i];
            }
            if norm_inf(&ax) <= tol * -qx {
                return Some(Status::DualInfeasible);
            }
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
