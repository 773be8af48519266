//! The facade the CLI calls: grasp → conic problem → `ipm::solve` → verified answer.
//!
//! 1. [`Reduction::new`] forms `W`, decides its rank (at `rank W < 6` the load must lie in its
//!    range, docs/theory.md §6) and computes `c0`, `V_η`.
//! 2. A load below unit size is scaled up to it ([`load_scale`]): the friction constraints are
//!    cones, so `c*(f_ext / σ, ε / σ) = c*(f_ext, ε) / σ`, and the solver's stopping rules and
//!    the checks below, absolute below unit size, become relative.
//! 3. The problem is the reduced one in `φ` ((3.10) / (4.7)) or the full-space one in `c`.
//! 4. `ipm::solve`; its status decides the outcome:
//!    * `Optimal`: `c* = c0 + V_η φ*` (3.11); the residuals of [`crate::verify`] must be within
//!      tolerance, else the answer is [`GraspError::Unverified`], never reported;
//!    * `AlmostOptimal`: accepted only when it passes the same checks at the reduced
//!      tolerance it claims ([`answer_tolerance`]; the gap within `tol_reduced`), else
//!      [`GraspError::NotConverged`];
//!    * `PrimalInfeasible`: the certificate becomes a wrench direction
//!      ([`crate::certificate`]) and must verify, else [`GraspError::Unverified`];
//!    * `AlmostPrimalInfeasible` (a certificate to the reduced tolerance only): accepted when
//!      it passes the same verification, else [`GraspError::NotConverged`];
//!    * anything else: [`GraspError::NotConverged`].
//! 5. A scaled answer is scaled back (forces, objective, the certificate's bounds) and its
//!    residuals are computed, and checked once more, for the grasp as given.

use ipm::{ConeKind, ConicProblem, Settings, Solution, Status};

use crate::certificate::{InfeasibleGrasp, interpret_certificate};
use crate::error::GraspError;
use crate::model::{FrictionModel, Grasp};
use crate::reduce::{GraspSvd, Reduction, full_space_problem};
use crate::vec3::norm_inf;
use crate::verify::{Residuals, check_feasible, contact_margins, margins, residuals_with};

/// Which conic problem is handed to the solver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Formulation {
    /// The thesis' reduced problem in `φ` (docs/theory.md §5), the reference method.
    #[default]
    Reduced,
    /// The full-space problem in `c` with the equality block `W c = −f_ext`.
    FullSpace,
    /// The full-space problem with each friction LMI as its equivalent second-order cone
    /// ([`crate::structured`]): same `p*`, cost linear in the number of contacts.
    Structured,
}

/// A verified optimal force distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspSolution {
    /// Per contact, the force components in model order (normal first).
    pub forces: Vec<Vec<f64>>,
    /// The stacked force vector `c*`.
    pub c: Vec<f64>,
    /// `p* = Σ_i w_i c_i1`.
    pub objective: f64,
    /// Per contact, the friction margin `m_i` of [`crate::verify::contact_margins`].
    pub contact_margins: Vec<f64>,
    /// Solver iterations.
    pub iterations: usize,
    /// Residuals of `c*`.
    pub residuals: Residuals,
    /// Which formulation was solved.
    pub formulation: Formulation,
    /// The solver's status (`Optimal`, or `AlmostOptimal` that passed verification).
    pub status: Status,
    /// When `rank W < 6` and the load lies in the range of `W` (so it is balanced): the
    /// wrench directions the contacts cannot resist, as [`GraspError::RankDeficient`] gives
    /// them (an orthonormal basis and its description). `None` at full rank.
    pub unresisted: Option<(Vec<[f64; 6]>, String)>,
    /// The solver's summary; when the load was scaled ([`load_scale`]), its objectives, gap and
    /// `μ` are scaled back, its relative measures are those of the problem solved.
    pub info: ipm::Info,
}

/// The answer for a grasp: optimal forces, or a verified proof that none exist.
#[derive(Clone, Debug, PartialEq)]
pub enum GraspOutcome {
    /// The optimal force distribution.
    Optimal(GraspSolution),
    /// No contact forces within the friction limits balance the wrench.
    Infeasible(InfeasibleGrasp),
}

/// The tolerance answers are verified with: `max(1e-8, 10 tol_feas)`, scaled by the data as
/// in [`crate::verify::check_feasible`].
pub fn verify_tolerance(settings: &Settings) -> f64 {
    (10.0 * settings.tol_feas).max(1e-8)
}

/// The tolerance an answer of `status` is verified with: [`verify_tolerance`] for an
/// optimum, at least the reduced tolerance `tol_reduced` for an almost-optimal answer (the
/// accuracy its status claims; ipm's reduced-accuracy rule, docs/ipm.md §6).
pub fn answer_tolerance(settings: &Settings, status: Status) -> f64 {
    if status == Status::AlmostOptimal {
        verify_tolerance(settings).max(settings.tol_reduced)
    } else {
        verify_tolerance(settings)
    }
}

impl Formulation {
    /// The name the CLI's `--formulation` uses.
    pub fn as_str(self) -> &'static str {
        match self {
            Formulation::Reduced => "reduced",
            Formulation::FullSpace => "full-space",
            Formulation::Structured => "structured",
        }
    }

    /// The faster formulation for `grasp` (measured by instruction counts on the box grasps,
    /// docs/performance.md): the structured SOC problem for the cone models (2-4x fewer
    /// instructions than the reduced SDP at m = 4, and linear in m), the thesis' reduced LP
    /// for the pyramid up to 8 contacts, the full-space LP (block-separable) beyond.
    pub fn auto(grasp: &Grasp) -> Formulation {
        if grasp.model.is_lp() && grasp.contacts.len() <= 8 {
            Formulation::Reduced
        } else {
            Formulation::Structured
        }
    }
}

impl Formulation {
    /// The formulation [`solve`] tries when `self` did not converge: the full-space LP after
    /// the reduced LP, the structured SOC problem after the reduced SDP, the reduced problem
    /// after either full-space one.
    pub fn fallback(self, grasp: &Grasp) -> Formulation {
        match self {
            Formulation::Reduced if grasp.model.is_lp() => Formulation::FullSpace,
            Formulation::Reduced => Formulation::Structured,
            Formulation::FullSpace | Formulation::Structured => Formulation::Reduced,
        }
    }
}

/// Solves the grasp with the formulation [`Formulation::auto`] picks; every formulation has
/// the same feasible set and `p*`. If that one does not converge (or its answer fails
/// verification), the grasp is solved once more with [`Formulation::fallback`], then with the
/// third formulation, and the first error is returned if all fail. The answer names the
/// formulation it came from.
///
/// The grasps where this matters are extreme ones (the fuzz finds in
/// `tests/stress.rs`: μ = 0.001 next to contacts 1e-3 apart, forces 1e6 times the load): the
/// reduced LP's dual residual stalls there while the full-space LP converges; on 5 of the
/// 13 fuzz-corpus grasps that neither the structured nor the reduced soft-linear problem
/// solves, the full-space one does (fuzz/README.md).
///
/// For many solves in a row, [`GraspSolver`] gives the same answers without setting up
/// its storage each time.
pub fn solve(grasp: &Grasp, settings: &Settings) -> Result<GraspOutcome, GraspError> {
    GraspSolver::new(settings).solve(grasp)
}

/// Solves the grasp with the chosen formulation, its load scaled to unit size first
/// ([`load_scale`]; module documentation).
pub fn solve_with(
    grasp: &Grasp,
    settings: &Settings,
    formulation: Formulation,
) -> Result<GraspOutcome, GraspError> {
    GraspSolver::with_formulation(settings, formulation).solve(grasp)
}

/// The storage one formulation keeps between solves: its conic problem and the
/// interior-point solver set up for it.
#[derive(Default)]
struct Part {
    problem: Option<ConicProblem>,
    ipm: Option<ipm::Solver>,
}

/// A grasp solver for many solves in a row: a control loop, a sweep over uncertain
/// parameters, `grasp solve --repeat`. It keeps the storage of its last solve — `W` and its
/// SVD, the scaled grasp and, per formulation, the conic problem and the [`ipm::Solver`] —
/// and fills it again for the next grasp; grasps of one shape (model and number of
/// contacts) then allocate little and set up no new Newton system. Besides storage only the
/// SVD of `W` is kept, while `W` is bit for bit that of the last grasp (a control loop whose
/// contacts stay put while the load changes); every other value is computed again and every
/// solve starts cold, so each answer is bit for bit that of [`solve`] (or [`solve_with`]) on
/// the same grasp.
pub struct GraspSolver {
    settings: Settings,
    /// `None`: [`Formulation::auto`] with its fallbacks, as [`solve`].
    formulation: Option<Formulation>,
    red: Option<Reduction>,
    unit: Option<Grasp>,
    parts: [Part; 3],
}

impl GraspSolver {
    /// A solver that picks the formulation per grasp and falls back as [`solve`] does.
    pub fn new(settings: &Settings) -> GraspSolver {
        GraspSolver {
            settings: settings.clone(),
            formulation: None,
            red: None,
            unit: None,
            parts: Default::default(),
        }
    }

    /// A solver for one formulation, as [`solve_with`].
    pub fn with_formulation(settings: &Settings, formulation: Formulation) -> GraspSolver {
        GraspSolver {
            formulation: Some(formulation),
            ..GraspSolver::new(settings)
        }
    }

    /// The interior-point settings it solves with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Solves `grasp` (see [`solve`] and [`solve_with`]).
    pub fn solve(&mut self, grasp: &Grasp) -> Result<GraspOutcome, GraspError> {
        if let Some(f) = self.formulation {
            return self.solve_in(grasp, f);
        }
        let first = Formulation::auto(grasp);
        let second = first.fallback(grasp);
        let third = [
            Formulation::Reduced,
            Formulation::FullSpace,
            Formulation::Structured,
        ]
        .into_iter()
        .find(|f| *f != first && *f != second)
        .expect("three formulations");
        let error = match self.solve_in(grasp, first) {
            Err(e) if e.is_solver_failure() => e,
            other => return other,
        };
        for f in [second, third] {
            match self.solve_in(grasp, f) {
                Err(e) if e.is_solver_failure() => {}
                // A rank or input error cannot come from the second attempt after the first
                // got as far as the solver; report the first failure then.
                Err(_) => return Err(error),
                other => return other,
            }
        }
        Err(error)
    }

    /// One formulation: reduce, scale the load, solve, interpret, scale back.
    fn solve_in(
        &mut self,
        grasp: &Grasp,
        formulation: Formulation,
    ) -> Result<GraspOutcome, GraspError> {
        grasp.validate()?;
        let mut red = self.reduce(grasp, formulation)?;
        let sigma = load_scale(grasp, &red);
        let outcome = self.prepare(grasp, &mut red, sigma, formulation).map(|p| {
            let solution = p.solver.solve();
            let structured_infeasible = formulation == Formulation::Structured
                && matches!(
                    solution.status,
                    Status::PrimalInfeasible | Status::AlmostPrimalInfeasible
                );
            let outcome = interpret(p.unit, &red, formulation, &solution, p.settings);
            (structured_infeasible, outcome)
        });
        let outcome = match outcome {
            // Rare and not time-critical: an LMI formulation yields the certificate that
            // `crate::certificate` turns into a wrench direction and verifies. The
            // full-space one, in the same variables as the SOC problem: on the degenerate
            // grasps of the fuzzer (several contacts at one point, μ = 0.001) it proves
            // infeasibility in 4-14 iterations where the reduced one runs to its iteration
            // limit (`tests/stress.rs`), and `solve` would then try the reduced one again as
            // its fallback.
            Ok((true, _)) => {
                self.red = Some(red);
                return self.solve_in(grasp, Formulation::FullSpace);
            }
            Ok((false, outcome)) => scale_back(grasp, red.W(), sigma, outcome, &self.settings),
            Err(e) => Err(e),
        };
        self.red = Some(red);
        outcome
    }

    /// `W`, its SVD and `c0` for `formulation`, in the storage of the last reduction (its SVD
    /// kept when `W` is that of the last one).
    pub(crate) fn reduce(
        &mut self,
        grasp: &Grasp,
        formulation: Formulation,
    ) -> Result<Reduction, GraspError> {
        Reduction::for_formulation(grasp, formulation, self.red.take())
    }

    /// Hands a reduction's storage back for the next solve.
    pub(crate) fn keep(&mut self, red: Reduction) {
        self.red = Some(red);
    }

    /// The grasp with its load divided by `sigma` ([`divide_load`]; `red` changed to match),
    /// its conic problem in `formulation`, and the interior-point solver set up for that
    /// problem — updated in place when the last one of this formulation had its shape.
    pub(crate) fn prepare<'s>(
        &'s mut self,
        grasp: &'s Grasp,
        red: &mut Reduction,
        sigma: f64,
        formulation: Formulation,
    ) -> Result<Prepared<'s>, GraspError> {
        let unit = divide_load(grasp, red, sigma, &mut self.unit);
        let part = &mut self.parts[formulation as usize];
        let problem = part
            .problem
            .get_or_insert_with(|| ConicProblem::new(Vec::new()));
        build_problem_in(unit, red, formulation, problem);
        let updated = match &mut part.ipm {
            Some(solver) => solver.update(problem).is_ok(),
            None => false,
        };
        if !updated {
            part.ipm = Some(ipm::Solver::new(problem, &self.settings)?);
        }
        let solver = part.ipm.as_mut().expect("set up above");
        // The log shows p of `grasp`: σ times the unit grasp's objective, which in φ is
        // w'c0 plus the problem's.
        let dropped = match formulation {
            Formulation::Reduced => unit.objective(&red.c0),
            Formulation::FullSpace | Formulation::Structured => 0.0,
        };
        solver.set_log_objective(sigma, sigma * dropped);
        Ok(Prepared {
            unit,
            solver,
            settings: &self.settings,
        })
    }
}

/// What [`GraspSolver::prepare`] set up for one solve.
pub(crate) struct Prepared<'s> {
    /// The grasp with its load scaled.
    pub unit: &'s Grasp,
    /// The interior-point solver set up for its conic problem.
    pub solver: &'s mut ipm::Solver,
    pub settings: &'s Settings,
}

/// The factor `σ` the load (wrench, margin and normal-force limits) is divided by before
/// solving: the power of two at or below the size of the forces it asks for,
/// `max(‖c0‖∞, ε, max_i min_normal_i)` with `c0 = −W⁺ f_ext` the least-norm balancing forces,
/// when that is below 1; else 1 (nothing to scale: above unit
/// size the tolerances are relative already, and a zero load has the answer `c = 0`).
///
/// Why: the solver stops on `|p − d| ≤ 1e-9 + 1e-9 |p|` and [`check_feasible`] accepts
/// residuals of `1e-8 (1 + ‖f_ext‖∞ + ‖c‖∞)`, both absolute for a load of 1e-6, where `p*`
/// came out 9e-4 off relative (`tests/stress.rs`). The friction constraints are cones and `W`
/// does not depend on the load, so the grasp with `f_ext / σ`, `ε / σ` has the optimum
/// `c* / σ` and the same infeasibility certificates. A power of two makes the scaling and its
/// undoing exact in floating point.
pub fn load_scale(grasp: &Grasp, red: &Reduction) -> f64 {
    let least = grasp
        .contacts
        .iter()
        .filter_map(|c| c.min_normal)
        .fold(0.0, f64::max);
    let size = norm_inf(&red.c0).max(grasp.margin).max(least);
    if size > 0.0 && size < 1.0 {
        // f64::MIN_EXP keeps σ a normal number and 1/σ finite.
        2f64.powi((size.log2().floor() as i32).max(f64::MIN_EXP))
    } else {
        1.0
    }
}

/// The grasp with its load divided by `sigma` ([`load_scale`]), and `red` changed to match
/// (`c0 / σ`; `W`, its SVD and `V_η` do not depend on the load): `grasp` itself when
/// `sigma = 1`, else a copy made in `storage`.
pub(crate) fn divide_load<'g>(
    grasp: &'g Grasp,
    red: &mut Reduction,
    sigma: f64,
    storage: &'g mut Option<Grasp>,
) -> &'g Grasp {
    if sigma == 1.0 {
        return grasp;
    }
    red.c0.iter_mut().for_each(|x| *x /= sigma);
    let unit = match storage {
        Some(u) => {
            u.clone_from(grasp);
            u
        }
        None => storage.insert(grasp.clone()),
    };
    unit.wrench = grasp.wrench.map(|f| f / sigma);
    unit.margin = grasp.margin / sigma;
    for c in &mut unit.contacts {
        c.min_normal = c.min_normal.map(|v| v / sigma);
        c.max_normal = c.max_normal.map(|v| v / sigma);
    }
    unit
}

/// Multiplies the numbers of the solver's summary that carry the load's unit (objectives,
/// gap, `μ`) by `sigma`; the relative measures stay those of the scaled problem.
fn scale_info(info: &mut ipm::Info, sigma: f64) {
    info.primal_objective *= sigma;
    info.dual_objective *= sigma;
    info.gap_abs *= sigma;
    info.mu *= sigma;
}

/// Undoes [`divide_load`] on an outcome of the scaled grasp (module documentation): forces,
/// objective and the certificate's bounds times `sigma`; the residuals and margins of the
/// forces computed for `grasp` itself and checked against it as [`interpret`] checks them.
/// Messages of a failure name the scaling.
pub(crate) fn scale_back(
    grasp: &Grasp,
    W: faer::MatRef<'_, f64>,
    sigma: f64,
    outcome: Result<GraspOutcome, GraspError>,
    settings: &Settings,
) -> Result<GraspOutcome, GraspError> {
    if sigma == 1.0 {
        return outcome;
    }
    let scaled_by = || format!(" (solved with the wrench and margin divided by {sigma:e})");
    match outcome {
        Ok(GraspOutcome::Optimal(mut sol)) => {
            // The answer's vectors reused: `c` and the forces times σ in place (the same
            // products as from a fresh `c`), the margins computed again for `grasp`.
            scale_info(&mut sol.info, sigma);
            sol.c.iter_mut().for_each(|x| *x *= sigma);
            let c = &sol.c;
            for (m, v) in sol.contact_margins.iter_mut().zip(margins(grasp, c)) {
                *m = v;
            }
            let res = residuals_with(grasp, W, c, &sol.contact_margins, sol.info.gap_abs);
            let tol = answer_tolerance(settings, sol.status);
            if let Err(reason) = check_feasible(grasp, c, &res, tol) {
                return Err(GraspError::Unverified {
                    status: sol.status,
                    reason: reason + &scaled_by(),
                    info: Box::new(sol.info),
                });
            }
            sol.forces.iter_mut().flatten().for_each(|x| *x *= sigma);
            sol.objective = grasp.objective(c);
            sol.residuals = res;
            Ok(GraspOutcome::Optimal(sol))
        }
        Ok(GraspOutcome::Infeasible(cert)) => {
            let mut cert = cert.scaled_back(grasp, sigma);
            scale_info(&mut cert.info, sigma);
            Ok(GraspOutcome::Infeasible(cert))
        }
        Err(mut e) => {
            if let GraspError::NotConverged { reason, info, .. }
            | GraspError::Unverified { reason, info, .. } = &mut e
            {
                reason.push_str(&scaled_by());
                scale_info(info, sigma);
            }
            Err(e)
        }
    }
}

/// The conic problem of `formulation` ([`Reduction::conic_problem`] or
/// [`crate::reduce::full_space_problem`]).
pub fn build_problem(grasp: &Grasp, red: &Reduction, formulation: Formulation) -> ConicProblem {
    let mut problem = ConicProblem::new(Vec::new());
    build_problem_in(grasp, red, formulation, &mut problem);
    problem
}

/// [`build_problem`] into `problem` (in its storage where the builder reuses it).
pub(crate) fn build_problem_in(
    grasp: &Grasp,
    red: &Reduction,
    formulation: Formulation,
    problem: &mut ConicProblem,
) {
    match formulation {
        Formulation::Reduced => red.conic_problem_in(grasp, problem),
        Formulation::FullSpace => *problem = full_space_problem(grasp, red),
        Formulation::Structured => *problem = crate::structured::structured_problem(grasp, red),
    }
}

/// Turns a solver answer for [`build_problem`]`(grasp, red, formulation)` into an outcome,
/// verifying it (module documentation).
pub fn interpret(
    grasp: &Grasp,
    red: &Reduction,
    formulation: Formulation,
    solution: &Solution,
    settings: &Settings,
) -> Result<GraspOutcome, GraspError> {
    let info = &solution.info;
    let unverified = |reason: String| GraspError::Unverified {
        status: solution.status,
        reason,
        info: Box::new(info.clone()),
    };
    let not_converged = |reason: String| GraspError::NotConverged {
        status: solution.status,
        reason,
        info: Box::new(info.clone()),
    };
    match solution.status {
        Status::Optimal => optimal(grasp, red, formulation, solution, settings)
            .map(GraspOutcome::Optimal)
            .map_err(unverified),
        // Reduced accuracy by the solver's own measure: accepted only if it passes the same
        // verification as an optimum; otherwise it did not converge.
        Status::AlmostOptimal => optimal(grasp, red, formulation, solution, settings)
            .map(GraspOutcome::Optimal)
            .map_err(|why| {
                not_converged(format!(
                    "the solver reached only its reduced accuracy after {} iterations, and the \
                     answer fails verification: {why}",
                    info.iterations
                ))
            }),
        // A certificate at reduced accuracy (a grasp infeasible by less than the rounding of
        // `A'z`): accepted only when it verifies as a certificate to the solver's tolerance
        // does; otherwise it did not converge.
        Status::PrimalInfeasible | Status::AlmostPrimalInfeasible => {
            let almost = solution.status == Status::AlmostPrimalInfeasible;
            let flat;
            let cones = match formulation {
                Formulation::Reduced => &solution.z[..],
                Formulation::FullSpace => solution.z.get(1..).unwrap_or(&[]),
                // Without cones the structured problem is the full-space LP with one orthant
                // block per contact: together, the rows of the full-space one.
                Formulation::Structured if grasp.is_lp() => {
                    flat = [solution.z.get(1..).unwrap_or(&[]).concat()];
                    &flat[..]
                }
                // The certificate is in SOC form; `solve_with` re-solves with the LMI
                // formulation to state and verify it.
                Formulation::Structured => {
                    return Err(unverified(
                        "an infeasibility certificate of the structured (SOC) problem is \
                         verified through the LMI formulation"
                            .to_string(),
                    ));
                }
            };
            let mut cert = interpret_certificate(grasp, red, cones).map_err(|why| {
                if almost {
                    not_converged(format!(
                        "the solver found an infeasibility certificate only to its reduced \
                         accuracy after {} iterations, and it fails verification: {why}",
                        info.iterations
                    ))
                } else {
                    unverified(why)
                }
            })?;
            cert.iterations = info.iterations;
            cert.info = info.clone();
            Ok(GraspOutcome::Infeasible(cert))
        }
        Status::DualInfeasible => Err(not_converged(
            "the solver reports the objective unbounded below, impossible with weights >= 0 and \
             nonnegative normal forces: numerical trouble"
                .to_string(),
        )),
        Status::MaxIterations => Err(not_converged(format!(
            "iteration limit reached after {} iterations (relative gap {:e}, primal residual {:e}, dual residual {:e})",
            info.iterations, info.gap_rel, info.primal_residual, info.dual_residual
        ))),
        Status::Stalled => Err(not_converged(format!(
            "progress stalled after {} iterations (step lengths collapsed; relative gap {:e})",
            info.iterations, info.gap_rel
        ))),
        Status::NumericalError => Err(not_converged(format!(
            "numerical error after {} iterations (a linear system could not be solved)",
            info.iterations
        ))),
    }
}

/// Builds and verifies the optimal answer from `solution.x` (module documentation).
fn optimal(
    grasp: &Grasp,
    red: &Reduction,
    formulation: Formulation,
    solution: &Solution,
    settings: &Settings,
) -> Result<GraspSolution, String> {
    let info = &solution.info;
    let expected = match formulation {
        Formulation::Reduced => red.free_parameters(),
        Formulation::FullSpace | Formulation::Structured => grasp.components(),
    };
    if solution.x.len() != expected {
        return Err(format!(
            "x has {} entries, expected {expected}",
            solution.x.len()
        ));
    }
    let c = match formulation {
        Formulation::Reduced => red.back_map(&solution.x),
        Formulation::FullSpace | Formulation::Structured => solution.x.clone(),
    };
    let objective = grasp.objective(&c);
    let margins = contact_margins(grasp, &c);
    let res = residuals_with(grasp, red.W(), &c, &margins, info.gap_abs);
    check_feasible(grasp, &c, &res, answer_tolerance(settings, solution.status))?;
    let reduced = solution.status == Status::AlmostOptimal;
    let scale = 1f64
        .max(info.primal_objective.abs())
        .max(info.dual_objective.abs())
        .max(objective.abs());
    let gap_tol = if reduced {
        settings.tol_reduced * scale
    } else {
        10.0 * (settings.tol_gap_abs + settings.tol_gap_rel * scale)
    };
    if info.gap_abs.is_nan() || info.gap_abs > gap_tol {
        return Err(format!(
            "duality gap {:e} exceeds {gap_tol:e}",
            info.gap_abs
        ));
    }
    Ok(GraspSolution {
        forces: grasp.split_forces(&c),
        contact_margins: margins,
        c,
        objective,
        iterations: info.iterations,
        residuals: res,
        formulation,
        status: solution.status,
        unresisted: red.unresisted(grasp),
        info: info.clone(),
    })
}

/// Sizes of a conic problem, for `grasp check`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ProblemSize {
    /// Number of variables.
    pub variables: usize,
    /// Equality rows (Zero blocks).
    pub equalities: usize,
    /// Inequality rows (NonNeg blocks).
    pub inequalities: usize,
    /// Orders of the PSD blocks.
    pub psd_orders: Vec<usize>,
    /// Dimensions of blocks of any other cone kind (none in the problems built here).
    pub other_cones: Vec<usize>,
}

impl ProblemSize {
    /// The sizes of `problem`.
    pub fn of(problem: &ConicProblem) -> ProblemSize {
        let mut s = ProblemSize {
            variables: problem.n,
            ..ProblemSize::default()
        };
        for b in &problem.blocks {
            match b.kind {
                ConeKind::Zero => s.equalities += b.dim,
                ConeKind::NonNeg => s.inequalities += b.dim,
                ConeKind::Psd => s.psd_orders.push(b.dim),
                // Cone kinds this crate does not build (e.g. second-order cones).
                #[allow(unreachable_patterns)]
                _ => s.other_cones.push(b.dim),
            }
        }
        s
    }
}

/// What `grasp check` prints: `W`'s rank and the problems' sizes.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// The hand's friction model (contacts may have their own: [`Grasp::contact_model`]).
    pub model: FrictionModel,
    /// Number of contacts `m`.
    pub contacts: usize,
    /// Number of force components `n`.
    pub components: usize,
    /// Numerical rank of `W`.
    pub rank: usize,
    /// Singular values of `W`, nonincreasing.
    pub singular_values: Vec<f64>,
    /// The rank tolerance used.
    pub rank_tolerance: f64,
    /// When `rank W < 6`: the unresisted directions and their description (see
    /// [`GraspError::RankDeficient`]).
    pub deficiency: Option<(Vec<[f64; 6]>, String)>,
    /// When `rank W < 6` and the load has a component in those directions (beyond
    /// [`crate::reduce::RANGE_TOLERANCE`]): that component, `U_⊥ U_⊥ᵀ f_ext`. No contact
    /// forces balance such a load; `solve` reports [`GraspError::RankDeficient`].
    pub load_outside: Option<[f64; 6]>,
    /// The reduced problem's size (`None` when the load cannot be balanced).
    pub reduced: Option<ProblemSize>,
    /// The full-space problem's size.
    pub full_space: ProblemSize,
}

/// Validates the grasp and reports `W`'s rank and the problem sizes, without solving.
pub fn check(grasp: &Grasp) -> Result<CheckReport, GraspError> {
    grasp.validate()?;
    let svd = GraspSvd::new(grasp)?;
    let deficiency = svd.deficiency(grasp);
    let (singular_values, rank, rank_tolerance) = (svd.sigma.clone(), svd.rank, svd.tolerance);
    let (red, load_outside) = match Reduction::with_svd_in(grasp, svd.clone(), Vec::new()) {
        Ok(red) => (red, None),
        Err(GraspError::RankDeficient { load_outside, .. }) => {
            (Reduction::balancing(grasp, svd), Some(load_outside))
        }
        Err(e) => return Err(e),
    };
    let full_space = ProblemSize::of(&full_space_problem(grasp, &red));
    let reduced = load_outside
        .is_none()
        .then(|| ProblemSize::of(&red.conic_problem(grasp)));
    Ok(CheckReport {
        model: grasp.model,
        contacts: grasp.contacts.len(),
        components: grasp.components(),
        rank,
        singular_values,
        rank_tolerance,
        deficiency,
        load_outside,
        reduced,
        full_space,
    })
}
