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
//! The loop is written once over a [`Kernel`] (`kernel.rs`): the cone and KKT operations of
//! any problem block by block, or of a small dense LP in flat loops (`lp.rs`, same arithmetic).
//! A small dense LP first goes through that kernel's lean pass (`lp/lean.rs`): the same method
//! and tests ([`Measures`], [`certificate`], [`answer`] are shared with it) on the plain normal
//! equations, kept when it ends optimal or certified infeasible.
//!
//! Every buffer is allocated once in [`Work::new`] and the kernel's constructor; the
//! iterations themselves do not allocate for problems whose PSD blocks have order
//! ≤ `dense::SMALL` (all grasp models).

use crate::data::{Data, dot, norm_inf};
use crate::grouped::Grouped;
use crate::kernel::{General, Kernel};
use crate::lp::DenseLp;
use crate::settings::Variant;
use crate::{ConicProblem, Info, ProblemError, Settings, SettingsError, Solution, Status};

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
    Ok(run(problem, settings, None))
}

thread_local! {
    /// The last dense LP kernel and loop buffers of this thread, reused when the next LP has
    /// the same shape (the vertices of a sweep, the cycles of a control loop): only the data
    /// are reloaded, nothing is allocated but the [`Solution`]. Buffers only: every value
    /// the loop reads is set from the new problem (`DenseLp::load`, `Work::load`).
    static LP_CACHE: std::cell::RefCell<Option<(DenseLp, Work)>> =
        const { std::cell::RefCell::new(None) };
    /// The same for the grouped kernel (`grouped.rs`): the last grasp problem's shape.
    static GROUPED_CACHE: std::cell::RefCell<Option<(Grouped, Work)>> =
        const { std::cell::RefCell::new(None) };
}

/// A flat kernel kept per thread with the loop's buffers, for the next problem of its shape.
trait Cached: Kernel + Sized + 'static {
    /// The kernel for `problem` if it applies.
    fn build(problem: &ConicProblem, st: &Settings) -> Option<Self>;
    /// Takes over `problem` if it has this kernel's shape.
    fn reload(&mut self, problem: &ConicProblem, st: &Settings) -> bool;
}

impl Cached for DenseLp {
    fn build(problem: &ConicProblem, st: &Settings) -> Option<Self> {
        DenseLp::new(problem, st)
    }
    fn reload(&mut self, problem: &ConicProblem, st: &Settings) -> bool {
        self.load(problem, st)
    }
}

impl Cached for Grouped {
    fn build(problem: &ConicProblem, st: &Settings) -> Option<Self> {
        Grouped::new(problem, st)
    }
    fn reload(&mut self, problem: &ConicProblem, st: &Settings) -> bool {
        self.load(problem, st)
    }
}

/// Runs `f` on this thread's cached kernel of type `K`, reloaded with `problem` or built for
/// it; `None` if `K` does not apply (or the cache is in use, which the loop never does).
fn with_cached<K: Cached, R>(
    cache: &'static std::thread::LocalKey<std::cell::RefCell<Option<(K, Work)>>>,
    problem: &ConicProblem,
    st: &Settings,
    f: impl FnOnce(&mut K, &mut Work) -> R,
) -> Option<R> {
    cache.with(|cache| {
        let mut cache = cache.try_borrow_mut().ok()?;
        let fits = match cache.as_mut() {
            Some((k, w)) => {
                let ok = k.reload(problem, st);
                if ok {
                    w.load(k);
                }
                ok
            }
            None => false,
        };
        if !fits {
            let k = K::build(problem, st)?;
            let w = Work::new(&k);
            *cache = Some((k, w));
        }
        let (k, w) = cache.as_mut()?;
        Some(f(k, w))
    })
}

/// Iterations after which the grouped kernel's lean first pass hands the problem to the
/// equilibrated kernel: the fuzz corpus' grasps the pass answers take 5-30 (most 6-12); the
/// ones it cannot answer stall with the dual residual far from zero, some for 190
/// iterations.
const LEAN_MAX_ITER: usize = 30;

/// Runs the loop with the kernel that fits `problem` (validated).
fn run(problem: &ConicProblem, st: &Settings, mut warm: Option<Point>) -> Solution {
    if DenseLp::applies(problem, st) {
        // `None`: `A` not dense enough: the general kernel, whose arithmetic is the same.
        let cached = with_cached(&LP_CACHE, problem, st, |lp: &mut DenseLp, w| {
            let lean = (st.lean_pass && st.variant == Variant::Mehrotra)
                .then(|| lp.solve_lean(st, warm.as_ref()))
                .flatten();
            lean.unwrap_or_else(|| Ipm::new(lp, st).run(w, warm.take()))
        });
        if let Some(sol) = cached {
            return sol;
        }
    }
    let start = warm.clone();
    let answered = |s: &Solution| {
        matches!(
            s.status,
            Status::Optimal | Status::PrimalInfeasible | Status::DualInfeasible
        )
    };
    let grouped = with_cached(&GROUPED_CACHE, problem, st, |k: &mut Grouped, w| {
        // The lean first pass without the Ruiz equilibration (8-9 % of the solve on the
        // grasp problems), for at most LEAN_MAX_ITER iterations; without an answer, the
        // kernel with it, from the same start.
        if st.lean_pass {
            k.set_equilibrate(false);
            let lean = Settings {
                max_iter: st.max_iter.min(LEAN_MAX_ITER),
                ..st.clone()
            };
            let sol = Ipm::new(k, &lean).run(w, warm.clone());
            k.set_equilibrate(true);
            if answered(&sol) {
                return sol;
            }
            w.load(k);
        }
        Ipm::new(k, st).run(w, warm.take())
    });
    if let Some(sol) = grouped {
        // Without an answer (not optimal, not certified infeasible): solved again by the
        // general kernel, the reference — its dense saddle system on small problems, more
        // robust on badly scaled grasps (grasp-model tests/stress.rs, fuzz grasp 5b25e86f:
        // forces up to 8e6, where the Schur complement ends at reduced accuracy), and the
        // same separable system in its own rounding on large ones (the degenerate fuzz grasp
        // 16976b7d, soft-linear, p* = 0, verified there and not here).
        if answered(&sol) {
            return sol;
        }
        warm = start;
    }
    let data = Data::new(problem);
    let mut k = General::new(&data, st);
    let mut w = Work::new(&k);
    Ipm::new(&mut k, st).run(&mut w, warm)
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
    let blocks = &problem.blocks;
    if start.x.len() != problem.n
        || start.s.len() != blocks.len()
        || start.z.len() != blocks.len()
        || blocks.iter().zip(&start.s).any(|(b, s)| s.len() != b.len())
        || blocks.iter().zip(&start.z).any(|(b, z)| z.len() != b.len())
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
    Ok(run(problem, settings, Some(p)))
}

/// The iterate of the embedding.
#[derive(Clone)]
pub(crate) struct Point {
    pub x: Vec<f64>,
    pub s: Vec<f64>,
    pub z: Vec<f64>,
    pub tau: f64,
    pub kappa: f64,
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

/// The largest step fraction [`step_fraction`] takes on an LP: `1 − 10⁻⁵`.
const LP_STEP_MAX: f64 = 1.0 - 1e-5;

/// The fraction of the largest feasible step an iteration takes (docs/ipm.md §5): `γ`, and
/// on an LP — every cone block an orthant (`orthant`), Mehrotra's method — at least `1 − σ`
/// (at most [`LP_STEP_MAX`]). Near the optimum the predictor reaches the boundary in a
/// nearly full step, `σ = (1 − α_aff)³` is tiny, and the corrector aims at `σμ`: a step to
/// `1 − σ` of the boundary leaves the blocking products near that target, where `γ = 0.99`
/// would leave them at 1 % of `μ` and cut the residuals by only 100 per iteration.
pub(crate) fn step_fraction(gamma: f64, sigma: f64, orthant: bool) -> f64 {
    if orthant {
        gamma.max((1.0 - sigma).min(LP_STEP_MAX))
    } else {
        gamma
    }
}

/// Residuals and objectives at the current point, normalised by τ.
#[derive(Default)]
pub(crate) struct Measures {
    pub rtau: f64,
    pub pobj: f64,
    pub dobj: f64,
    pub pres: f64,
    pub dres: f64,
    pub gap_abs: f64,
    pub gap_rel: f64,
    pub mu: f64,
}

/// The products and norms at a point from which its [`Measures`] follow (`‖·‖∞` norms).
pub(crate) struct Parts {
    pub tau: f64,
    pub kappa: f64,
    /// `q'x`, `b'z`, `s'z` (the orthant's and PSD blocks' inner product).
    pub qx: f64,
    pub bz: f64,
    pub sz: f64,
    /// `‖A'z + qτ‖`, `‖A x + s − bτ‖`, `‖A'z‖`, `‖A x‖`, `‖s‖`, `‖b‖`, `‖q‖`.
    pub n_rx: f64,
    pub n_rz: f64,
    pub n_atz: f64,
    pub n_ax: f64,
    pub n_s: f64,
    pub n_b: f64,
    pub n_q: f64,
    /// The cone's degree.
    pub degree: usize,
}

impl Measures {
    pub fn new(p: &Parts) -> Measures {
        // Residuals relative to the sizes of the terms that cancel in them (as SCS measures
        // them): `‖A'z + qτ‖ / (τ + ‖qτ‖ + ‖A'z‖)`, `‖Ax + s − bτ‖ / (τ + ‖bτ‖ + ‖Ax‖ + ‖s‖)`.
        // Not relative to `‖x‖ + ‖z‖`: a huge iterate then hides an `A'z + q` far from zero,
        // and the dual objective is no bound (issue 6: a grasp LP reported optimal 1.5e-4
        // above its optimum, with `z` near 1e6 and `A'z + q` at 2.7e-3).
        let pobj = p.qx / p.tau;
        let dobj = -p.bz / p.tau;
        let gap_abs = (pobj - dobj).abs();
        Measures {
            rtau: p.qx + p.bz + p.kappa,
            pobj,
            dobj,
            pres: p.n_rz / (p.tau * (1.0 + p.n_b) + p.n_ax + p.n_s),
            dres: p.n_rx / (p.tau * (1.0 + p.n_q) + p.n_atz),
            gap_abs,
            gap_rel: gap_abs / pobj.abs().min(dobj.abs()).max(1.0),
            mu: (p.sz + p.tau * p.kappa) / (p.degree as f64 + 1.0),
        }
    }

    /// Every measure finite.
    pub fn finite(&self) -> bool {
        [self.pobj, self.dobj, self.pres, self.dres, self.mu]
            .iter()
            .all(|v| v.is_finite())
    }

    /// The largest of the residuals and the gap (the smaller of absolute and relative).
    pub fn merit(&self) -> f64 {
        self.pres.max(self.dres).max(self.gap_rel.min(self.gap_abs))
    }

    /// The stopping test of an optimum.
    pub fn converged(&self, st: &Settings) -> bool {
        self.pres <= st.tol_feas
            && self.dres <= st.tol_feas
            && (self.gap_abs <= st.tol_gap_abs || self.gap_rel <= st.tol_gap_rel)
    }

    /// The measures into `info` (at iteration `iter`).
    pub fn record(&self, iter: usize, info: &mut Info) {
        info.iterations = iter;
        info.primal_objective = self.pobj;
        info.dual_objective = self.dobj;
        info.gap_abs = self.gap_abs;
        info.gap_rel = self.gap_rel;
        info.primal_residual = self.pres;
        info.dual_residual = self.dres;
        info.mu = self.mu;
    }
}

/// A certificate of infeasibility at a point: `b'z < 0` with `‖A'z‖ ≤ tol·(−b'z)` (primal
/// infeasible), or `q'x < 0` with `‖A x + s‖ ≤ tol·(−q'x)` (dual infeasible).
pub(crate) fn certificate(bz: f64, n_atz: f64, qx: f64, n_ax_s: f64, tol: f64) -> Option<Status> {
    if bz < 0.0 && n_atz <= tol * -bz {
        return Some(Status::PrimalInfeasible);
    }
    if qx < 0.0 && n_ax_s <= tol * -qx {
        return Some(Status::DualInfeasible);
    }
    None
}

/// The answer at `p` for `status`: `(x, s, z)/τ`, or the normalised certificate
/// (`z/(−b'z)`, `(x, s)/(−q'x)`) with the other part NaN, in `p`'s vectors; `split` cuts a
/// flat cone vector into its blocks.
pub(crate) fn answer(
    p: Option<Point>,
    status: Status,
    info: Info,
    (b, q): (&[f64], &[f64]),
    split: impl Fn(Vec<f64>) -> Vec<Vec<f64>>,
) -> Solution {
    let (n, len) = (q.len(), b.len());
    let Some(mut p) = p else {
        return Solution {
            status,
            x: vec![f64::NAN; n],
            s: vec![],
            z: vec![],
            info,
        };
    };
    let scale = |v: &mut Vec<f64>, f: f64| v.iter_mut().for_each(|a| *a *= f);
    match status {
        Status::PrimalInfeasible => {
            let f = -1.0 / dot(b, &p.z);
            scale(&mut p.z, f);
            p.x.fill(f64::NAN);
            p.s.fill(f64::NAN);
        }
        Status::DualInfeasible => {
            let f = -1.0 / dot(q, &p.x);
            scale(&mut p.x, f);
            scale(&mut p.s, f);
            p.z.fill(f64::NAN);
        }
        _ => {
            let f = 1.0 / p.tau;
            scale(&mut p.x, f);
            scale(&mut p.s, f);
            scale(&mut p.z, f);
        }
    }
    debug_assert_eq!((p.x.len(), p.s.len(), p.z.len()), (n, len, len));
    Solution {
        status,
        x: p.x,
        s: split(p.s),
        z: split(p.z),
        info,
    }
}

/// All buffers of one solve.
struct Work {
    /// `b` (a copy: it is a right-hand side of the kernel's solves).
    b: Vec<f64>,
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
    tmp2: Vec<f64>,
    ds: Vec<f64>,
    s_t: Vec<f64>,
    z_t: Vec<f64>,
    dir: Direction,
    aff: Direction,
    best: Point,
    best_info: Info,
    best_merit: f64,
}

impl Work {
    fn new(k: &impl Kernel) -> Work {
        let (n, len) = (k.n(), k.len());
        let z = || vec![0.0; len];
        Work {
            b: k.b().to_vec(),
            rx: vec![0.0; n],
            rz: z(),
            atz: vec![0.0; n],
            ax_s: z(),
            ax1: z(),
            x1: vec![0.0; n],
            z1: z(),
            x2: vec![0.0; n],
            z2: z(),
            mq: k.q().iter().map(|v| -v).collect(),
            srx: vec![0.0; n],
            srz: z(),
            wl: z(),
            tmp2: z(),
            ds: z(),
            s_t: z(),
            z_t: z(),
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

    /// Takes over the right-hand sides of a kernel of the same shape and forgets the best
    /// point of the last run (the other buffers are written before they are read).
    fn load(&mut self, k: &impl Kernel) {
        self.b.copy_from_slice(k.b());
        for (m, q) in self.mq.iter_mut().zip(k.q()) {
            *m = -q;
        }
        self.best_info = Info::default();
        self.best_merit = f64::INFINITY;
    }
}

struct Ipm<'s, K: Kernel> {
    k: &'s mut K,
    st: &'s Settings,
}

impl<'s, K: Kernel> Ipm<'s, K> {
    fn new(k: &'s mut K, st: &'s Settings) -> Self {
        Ipm { k, st }
    }

    fn initial_point(&mut self, w: &mut Work) -> Option<Point> {
        let k = &mut *self.k;
        k.set_identity();
        k.factor();
        let mut x = vec![0.0; k.n()];
        let mut z = vec![0.0; k.len()];
        // min ½‖s‖² s.t. A x + s = b:  [0 Aᵀ; A −I][x; z] = [0; b],  s = −z.
        w.srx.fill(0.0);
        k.solve(&w.srx, &w.b, &mut x, &mut z);
        let mut s: Vec<f64> = z.iter().map(|v| -v).collect();
        k.clear_eq(&mut s);
        k.shift_into_cone(&mut s);
        // min ½‖z‖² s.t. Aᵀz + q = 0:  [0 Aᵀ; A −I][x; z] = [−q; 0].
        w.srz.fill(0.0);
        k.solve(&w.mq, &w.srz, &mut w.x2, &mut z);
        k.shift_into_cone(&mut z);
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
        let k = &*self.k;
        let (q, b) = (k.q(), &w.b);
        k.at_mul(&p.z, &mut w.atz);
        for ((r, a), qi) in rx.iter_mut().zip(&w.atz).zip(q) {
            *r = a + qi * p.tau;
        }
        k.a_mul(&p.x, &mut w.ax_s);
        let n_ax = norm_inf(&w.ax_s);
        for (((r, ax), si), bi) in rz.iter_mut().zip(&mut w.ax_s).zip(&p.s).zip(b) {
            *ax += si;
            *r = *ax - bi * p.tau;
        }
        Measures::new(&Parts {
            tau: p.tau,
            kappa: p.kappa,
            qx: dot(q, &p.x),
            bz: dot(b, &p.z),
            sz: dot(&p.s, &p.z),
            n_rx: norm_inf(rx),
            n_rz: norm_inf(rz),
            n_atz: norm_inf(&w.atz),
            n_ax,
            n_s: norm_inf(&p.s),
            n_b: norm_inf(b),
            n_q: norm_inf(q),
            degree: k.degree(),
        })
    }

    /// Solves the linearised embedding for the right-hand sides `(d_x, d_z, d_τ, d_s, d_κ)`
    /// (`w.srx`, `w.srz`, `dtau`, `w.ds`, `dkappa`) into `out`:
    ///
    /// ```text
    ///   Aᵀ Δz + q Δτ = −d_x,   A Δx + Δs − b Δτ = −d_z,   q'Δx + b'Δz + Δκ = −d_τ,
    ///   λ ∘ (W Δz + W^{-T} Δs) = −d_s,   κ Δτ + τ Δκ = −d_κ.
    /// ```
    fn newton(&mut self, p: &Point, w: &mut Work, dtau: f64, dkappa: f64, affine: bool) {
        let k = &mut *self.k;
        // r_z = −d_z + Wᵀ(λ \ d_s), r_x = −d_x.
        k.w_t_lambda_div(&w.ds, &mut w.wl);
        for ((t, r), l) in w.tmp2.iter_mut().zip(&w.srz).zip(&w.wl) {
            *t = -r + l;
        }
        w.srx.iter_mut().for_each(|r| *r = -*r);
        k.solve(&w.srx, &w.tmp2, &mut w.x2, &mut w.z2);
        w.srx.iter_mut().for_each(|r| *r = -*r);
        let (q, b) = (k.q(), &w.b);
        let num = -dtau + dkappa / p.tau - dot(q, &w.x2) - dot(b, &w.z2);
        let den = dot(q, &w.x1) + dot(b, &w.z1) - p.kappa / p.tau;
        let t = num / den;
        let out = if affine { &mut w.aff } else { &mut w.dir };
        out.tau = t;
        for ((o, x2), x1) in out.x.iter_mut().zip(&w.x2).zip(&w.x1) {
            *o = x2 + t * x1;
        }
        for ((o, z2), z1) in out.z.iter_mut().zip(&w.z2).zip(&w.z1) {
            *o = z2 + t * z1;
        }
        // Δs from the primal equation, Δs = −d_z − AΔx + bΔτ, rather than from the
        // complementarity row (−Wᵀ(λ \ d_s) − HΔz, equal in exact arithmetic): the primal
        // residual then shrinks exactly as the step says even when the KKT solve is inexact,
        // and the error goes into complementarity, which the next iteration re-centres
        // (as SDPT3 does for its dual slack).
        // AΔx = A x2 + t A x1, both from the KKT solves.
        let ax2 = k.a_dx();
        let rows = out.s.iter_mut().zip(&w.srz).zip(ax2).zip(&w.ax1).zip(b);
        for ((((o, r), a2), a1), bi) in rows {
            *o = -r - (a2 + t * a1) + bi * t;
        }
        k.clear_eq(&mut out.s);
        out.kappa = -(dkappa + p.kappa * t) / p.tau;
    }

    /// Scaled directions `W^{-T}Δs`, `WΔz` (into `w.s_t`, `w.z_t`) and the largest step
    /// keeping the point interior.
    fn max_step(&mut self, p: &Point, w: &mut Work, affine: bool) -> f64 {
        let dir = if affine { &w.aff } else { &w.dir };
        let mut a = self
            .k
            .scaled_max_step(&dir.s, &dir.z, &mut w.s_t, &mut w.z_t);
        if dir.tau < 0.0 {
            a = a.min(-p.tau / dir.tau);
        }
        if dir.kappa < 0.0 {
            a = a.min(-p.kappa / dir.kappa);
        }
        a
    }

    fn run(&mut self, w: &mut Work, warm: Option<Point>) -> Solution {
        let st = self.st;
        let (n, len) = (self.k.n(), self.k.len());
        let mut info = Info {
            kkt: Some(self.k.method()),
            ..Info::default()
        };
        let start = match warm {
            Some(mut p) => {
                self.k.clear_eq(&mut p.s);
                self.k.recentre_warm(&mut p.s);
                self.k.recentre_warm(&mut p.z);
                Some(p)
            }
            None => self.initial_point(w),
        };
        let Some(mut p) = start else {
            return self.finish(None, Status::NumericalError, info);
        };
        if st.verbose {
            eprintln!(
                "ipm: n = {}, cone rows = {}, equality rows = {}, degree = {}, variant = {:?}, kkt = {}",
                n,
                len,
                self.k.m_eq(),
                self.k.degree(),
                st.variant,
                self.k.method().as_str()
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
        // an LP: the cone blocks are orthants (each of degree its dimension)
        let orthant = self.k.degree() + self.k.m_eq() == len;
        let mehrotra = st.variant == Variant::Mehrotra;
        for iter in 0..=st.max_iter {
            let m = self.measures(&p, w);
            m.record(iter, &mut info);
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
            if !m.finite() {
                return self.give_up(w, have_best, Status::NumericalError, info);
            }
            let merit = m.merit();
            if merit < w.best_merit {
                w.best_merit = merit;
                clone_point(&p, &mut w.best);
                w.best_info = info.clone();
                have_best = true;
            }
            if m.converged(st) {
                return self.finish(Some(p), Status::Optimal, info);
            }
            if let Some(status) = self.infeasibility(&p, w) {
                return self.finish(Some(p), status, info);
            }
            if iter == st.max_iter {
                break;
            }
            if !self.k.update(&p.s, &p.z) {
                return self.give_up(w, have_best, Status::NumericalError, info);
            }
            let regularised = self.k.factor() > 0;
            if regularised {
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
            self.k
                .set_refine(regularised || merit <= REFINE_BELOW || m.mu <= REFINE_BELOW * mu0);
            // Constant system K [x1; z1] = [−q; b].
            self.k.solve(&w.mq, &w.b, &mut w.x1, &mut w.z1);
            w.ax1.copy_from_slice(self.k.a_dx());

            let mu = m.mu;
            // d_s = λ ∘ λ per block.
            self.k.lambda_sq(&mut w.ds);
            let sigma = match st.variant {
                Variant::Mehrotra => {
                    w.srx.copy_from_slice(&w.rx);
                    w.srz.copy_from_slice(&w.rz);
                    self.newton(&p, w, m.rtau, p.tau * p.kappa, true);
                    let a_aff = self.max_step(&p, w, true).min(1.0);
                    let sigma = (1.0 - a_aff).powi(3);
                    // d_s = λ∘λ + (W^{-T}Δs_a) ∘ (W Δz_a) − σ μ e
                    self.k.jordan_add(&w.s_t, &w.z_t, &mut w.ds);
                    self.k.add_identity(&mut w.ds, -sigma * mu);
                    let dk = p.tau * p.kappa + w.aff.tau * w.aff.kappa - sigma * mu;
                    self.combined(&p, w, &m, sigma, dk);
                    sigma
                }
                Variant::Basic { sigma } => {
                    self.k.add_identity(&mut w.ds, -sigma * mu);
                    let dk = p.tau * p.kappa - sigma * mu;
                    self.combined(&p, w, &m, sigma, dk);
                    sigma
                }
            };
            let a_max = self.max_step(&p, w, false);
            let fraction = step_fraction(st.gamma, sigma, mehrotra && orthant);
            let alpha = (fraction * a_max).min(1.0);
            if !alpha.is_finite() || !w.dir.tau.is_finite() {
                return self.give_up(w, have_best, Status::NumericalError, info);
            }
            for (x, d) in p.x.iter_mut().zip(&w.dir.x) {
                *x += alpha * d;
            }
            for (s, d) in p.s.iter_mut().zip(&w.dir.s) {
                *s += alpha * d;
            }
            for (z, d) in p.z.iter_mut().zip(&w.dir.z) {
                *z += alpha * d;
            }
            p.tau += alpha * w.dir.tau;
            p.kappa += alpha * w.dir.kappa;
            info.step = (alpha, alpha);
            last_step = alpha;
            last_sigma = sigma;
            small_steps = if alpha < 1e-8 { small_steps + 1 } else { 0 };
            if small_steps >= 5 {
                return self.give_up(w, have_best, Status::Stalled, info);
            }
        }
        self.give_up(w, have_best, Status::MaxIterations, info)
    }

    /// The direction towards `σμ` with residuals scaled by `1 − σ` into `w.dir`.
    fn combined(&mut self, p: &Point, w: &mut Work, m: &Measures, sigma: f64, dkappa: f64) {
        let f = 1.0 - sigma;
        for (s, r) in w.srx.iter_mut().zip(&w.rx) {
            *s = f * r;
        }
        for (s, r) in w.srz.iter_mut().zip(&w.rz) {
            *s = f * r;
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
        let (bz, qx) = (dot(&w.b, &p.z), dot(self.k.q(), &p.x));
        certificate(
            bz,
            norm_inf(&w.atz),
            qx,
            norm_inf(&w.ax_s),
            self.st.tol_infeas,
        )
    }

    fn finish(&self, p: Option<Point>, status: Status, info: Info) -> Solution {
        let k = &*self.k;
        answer(p, status, info, (k.b(), k.q()), |v| k.split(v))
    }
}

fn clone_point(from: &Point, to: &mut Point) {
    to.x.copy_from_slice(&from.x);
    to.s.copy_from_slice(&from.s);
    to.z.copy_from_slice(&from.z);
    to.tau = from.tau;
    to.kappa = from.kappa;
}
