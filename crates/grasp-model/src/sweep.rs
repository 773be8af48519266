//! What an uncertainty sweep (many solves of one grasp at nearby parameter values, docs/theory.md §8)
//! needs from this crate beyond [`crate::solve`](mod@crate::solve):
//!
//! * [`parse_sweep_spec`]: a spec with any number of `[[uncertain]]` entries (the sweep decides
//!   how many vertices it accepts, [`crate::spec::MAX_UNCERTAIN_PARAMETERS`] does not);
//! * [`solve_chained`]: a grasp solved from the answer at a neighbouring vertex. The
//!   neighbour's `c*` is the start itself in the full-space formulations; in the reduced one it
//!   is mapped to this grasp's `φ = V_ηᵀ (c − c0)` ([`Reduction::phi_of`]; `V_η` is not unique,
//!   so the neighbour's `φ` itself means nothing here). Its slacks and duals are reused: they
//!   live in blocks whose shapes do not change with the parameters (the slacks, like `c`, are
//!   kept in the grasp's units and divided by this grasp's [`crate::solve::load_scale`]). A
//!   warm start that does not end in a verified optimum is discarded and the grasp solved
//!   again from the solver's own starting point; only that cold answer counts (an infeasible
//!   vertex is always decided by a cold solve).
//! * [`optimal_face`]: for the LP model, the range of every force component over the whole
//!   optimal face `{c : W c = −f_ext, A c ≥ 0, w'c ≤ p* + δ}` (2n extra LPs, docs/theory.md §9: the
//!   minimiser is not unique, so the one point a solver returns says little about the others).

use ipm::{ConicProblem, Settings, Solution, Status};

use crate::error::GraspError;
use crate::model::Grasp;
use crate::reduce::Reduction;
use crate::solve::{
    Formulation, GraspOutcome, GraspSolver, interpret, load_scale, scale_back, verify_tolerance,
};
use crate::spec::{Spec, SpecError, UncertainParameter};
use crate::verify::{check_feasible, residuals};

/// Parses a spec like [`crate::parse_spec`] but accepts any number of `[[uncertain]]`
/// entries; every entry is validated as [`Spec::uncertain_parameters`] does (same messages,
/// same numbering). Returns the spec (entries kept) and the resolved intervals in order.
///
/// ```
/// let mut text = String::from("model = \"point-cone\"\n[wrench]\nforce = [0.0, 0.0, -1.0]\n");
/// let mut names = vec![];
/// for i in 1..=3 {
///     text += "[[contact]]\nposition = [0.0, -0.02, 0.0]\nnormal = [0.0, 1.0, 0.0]\nfriction = 0.5\n";
///     for p in ["position.x", "position.y", "position.z", "friction", "weight"] {
///         names.push(format!("contact.{i}.{p}"));
///     }
/// }
/// for a in ["x", "y", "z"] {
///     names.push(format!("wrench.force.{a}"));
///     names.push(format!("wrench.torque.{a}"));
/// }
/// for name in &names {
///     text += &format!("[[uncertain]]\nparameter = \"{name}\"\nabsolute = 0.01\n");
/// }
/// // 21 entries: more than parse_spec accepts.
/// assert!(grasp_model::parse_spec(&text).is_err());
/// let (_, params) = grasp_model::sweep::parse_sweep_spec(&text).unwrap();
/// assert_eq!(params.len(), names.len());
/// // The same parameter twice is still refused, with the entry's own number.
/// text += "[[uncertain]]\nparameter = \"contact.2.weight\"\nrelative = 0.1\n";
/// let e = grasp_model::sweep::parse_sweep_spec(&text).unwrap_err();
/// assert!(e.to_string().contains("uncertain 22: parameter"), "{e}");
/// ```
pub fn parse_sweep_spec(text: &str) -> Result<(Spec, Vec<UncertainParameter>), SpecError> {
    let spec: Spec = toml::from_str(text)?;
    let params = sweep_parameters(&spec)?;
    Ok((spec, params))
}

/// The checks of [`parse_sweep_spec`] on a spec already read (e.g. built in code): the spec
/// without its `[[uncertain]]` entries must validate, and every entry is resolved and
/// validated as [`Spec::uncertain_parameters`] does, in any number. Returns the intervals in
/// order.
pub fn sweep_parameters(spec: &Spec) -> Result<Vec<UncertainParameter>, SpecError> {
    let mut base = spec.clone();
    base.uncertain.clear();
    base.validate()?;
    let mut out: Vec<UncertainParameter> = Vec::with_capacity(spec.uncertain.len());
    for (j, entry) in spec.uncertain.iter().enumerate() {
        let mut one = base.clone();
        one.uncertain = vec![entry.clone()];
        for mut p in one.uncertain_parameters().map_err(|e| renumber(e, j + 1))? {
            if let Some(i) = out.iter().position(|o| o.parameter == p.parameter) {
                return Err(SpecError::invalid(
                    format!("uncertain {}: parameter", j + 1),
                    format!("\"{}\"", entry.parameter),
                    format!("already made uncertain by uncertain {}", out[i].entry + 1),
                ));
            }
            p.entry = j;
            out.push(p);
        }
    }
    Ok(out)
}

/// An error about the single entry of a one-entry spec, renumbered to entry `number`.
fn renumber(e: SpecError, number: usize) -> SpecError {
    match e {
        SpecError::Invalid {
            key,
            value,
            allowed,
        } => SpecError::Invalid {
            key: match key.strip_prefix("uncertain 1") {
                Some(rest) => format!("uncertain {number}{rest}"),
                None => key,
            },
            value,
            allowed,
        },
        other => other,
    }
}

/// The part of an optimal answer that starts the next solve of a chain: `c*` in the original
/// variables and the solver's slacks and duals on the friction blocks (the slacks in the
/// grasp's units, not divided by [`crate::solve::load_scale`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ChainState {
    /// The stacked optimal forces `c*`.
    pub c: Vec<f64>,
    /// Slacks per block of the reduced problem.
    pub s: Vec<Vec<f64>>,
    /// Duals per block of the reduced problem.
    pub z: Vec<Vec<f64>>,
}

/// How a chained solve started.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartUsed {
    /// From the solver's own starting point (no previous answer was given).
    Cold,
    /// From the previous answer, and that solve is the answer.
    Warm,
    /// From the previous answer, which did not end in a verified optimum after
    /// `warm_iterations`; the answer is the cold solve that followed.
    WarmDiscarded {
        /// Iterations spent on the discarded warm solve.
        warm_iterations: usize,
    },
}

/// The answer of [`solve_chained`].
#[derive(Clone, Debug)]
pub struct ChainedSolve {
    /// The outcome exactly as [`crate::solve()`] would report it (verified).
    pub outcome: Result<GraspOutcome, GraspError>,
    /// The state for the next solve of the chain, when the outcome is optimal.
    pub next: Option<ChainState>,
    /// Iterations of every solve made (a discarded warm solve included).
    pub iterations: usize,
    /// How the answer was started.
    pub start: StartUsed,
}

/// Solves `grasp` in `formulation` from `previous`, the state of an earlier solve of a grasp
/// of the same shape (same model, number of contacts and formulation), or cold when `None`
/// (module documentation), in `solver`'s storage (its settings; its formulation is not
/// used). Without `previous` the outcome equals
/// [`crate::solve_with`]`(grasp, settings, formulation)`'s.
pub fn solve_chained(
    solver: &mut GraspSolver,
    grasp: &Grasp,
    formulation: Formulation,
    previous: Option<&ChainState>,
) -> ChainedSolve {
    let failed = |e: GraspError| ChainedSolve {
        outcome: Err(e),
        next: None,
        iterations: 0,
        start: StartUsed::Cold,
    };
    if let Err(e) = grasp.validate() {
        return failed(e.into());
    }
    let mut red = match solver.reduce(grasp, formulation) {
        Ok(r) => r,
        Err(e) => return failed(e),
    };
    let chained = solve_reduced_chained(solver, grasp, formulation, previous, &mut red);
    solver.keep(red);
    chained
}

/// [`solve_chained`] once `W` is reduced.
fn solve_reduced_chained(
    solver: &mut GraspSolver,
    grasp: &Grasp,
    formulation: Formulation,
    previous: Option<&ChainState>,
    red: &mut Reduction,
) -> ChainedSolve {
    // As in `crate::solve_with`: the solver sees the load scaled to unit size.
    let sigma = load_scale(grasp, red);
    let settings = solver.settings().clone();
    let p = match solver.prepare(grasp, red, sigma, formulation) {
        Ok(p) => p,
        Err(e) => {
            return ChainedSolve {
                outcome: Err(e),
                next: None,
                iterations: 0,
                start: StartUsed::Cold,
            };
        }
    };
    let (unit, ipm_solver) = (p.unit, p.solver);
    let red = &*red;
    let finish = |sol: &Solution| {
        let outcome = interpret(unit, red, formulation, sol, &settings);
        scale_back(grasp, red.W(), sigma, outcome, &settings)
    };
    let next_state = |opt: &crate::solve::GraspSolution, sol: Solution| ChainState {
        c: opt.c.clone(),
        s: sol
            .s
            .into_iter()
            .map(|b| b.into_iter().map(|x| x * sigma).collect())
            .collect(),
        z: sol.z,
    };
    let mut spent = 0;
    if let Some(prev) = previous
        && prev.c.len() == grasp.components()
    {
        let c: Vec<f64> = prev.c.iter().map(|x| x / sigma).collect();
        let start = Solution {
            status: Status::Optimal,
            x: match formulation {
                Formulation::Reduced => red.phi_of(&c),
                Formulation::FullSpace | Formulation::Structured => c,
            },
            s: prev
                .s
                .iter()
                .map(|b| b.iter().map(|x| x / sigma).collect())
                .collect(),
            z: prev.z.clone(),
            info: ipm::Info::default(),
        };
        if let Ok(sol) = ipm_solver.solve_warm(&start) {
            let outcome = finish(&sol);
            if let Ok(GraspOutcome::Optimal(ref opt)) = outcome {
                let iterations = sol.info.iterations;
                return ChainedSolve {
                    next: Some(next_state(opt, sol)),
                    iterations,
                    start: StartUsed::Warm,
                    outcome,
                };
            }
            spent = sol.info.iterations;
        }
    }
    let start = if previous.is_some() {
        StartUsed::WarmDiscarded {
            warm_iterations: spent,
        }
    } else {
        StartUsed::Cold
    };
    let sol = ipm_solver.solve();
    if formulation == Formulation::Structured && sol.status == Status::PrimalInfeasible {
        // As in `crate::solve_with`: the SOC certificate is stated and verified through
        // the LMI formulation.
        let outcome = crate::solve_with(grasp, &settings, Formulation::FullSpace);
        let again = match &outcome {
            Ok(GraspOutcome::Optimal(o)) => o.iterations,
            Ok(GraspOutcome::Infeasible(i)) => i.iterations,
            Err(GraspError::NotConverged { info, .. } | GraspError::Unverified { info, .. }) => {
                info.iterations
            }
            Err(_) => 0,
        };
        return ChainedSolve {
            outcome,
            next: None,
            iterations: spent + sol.info.iterations + again,
            start,
        };
    }
    let outcome = finish(&sol);
    let iterations = spent + sol.info.iterations;
    let next = match &outcome {
        Ok(GraspOutcome::Optimal(opt)) => Some(next_state(opt, sol)),
        _ => None,
    };
    ChainedSolve {
        outcome,
        next,
        iterations,
        start,
    }
}

/// The range of each force component over the optimal face of an LP grasp.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceRanges {
    /// Per stacked component, its least value on the face.
    pub min: Vec<f64>,
    /// Per stacked component, its greatest value on the face.
    pub max: Vec<f64>,
    /// The objective slack `δ` the face was taken with.
    pub slack: f64,
    /// Iterations of all `2n` LPs.
    pub iterations: usize,
}

/// The objective slack of [`optimal_face`]: `δ = 1e-7 max(1, |p*|)`. The solver's `p*` is
/// accurate to about `tol_gap` ≈ 1e-9; fixing `w'c = p*` exactly would leave an LP with an empty
/// interior (or, for a `p*` a hair low, none at all), so the face is `w'c ≤ p* + δ`. The ranges
/// are then wider than the exact face's by `O(δ)` times the face's conditioning.
pub fn face_slack(objective: f64) -> f64 {
    1e-7 * objective.abs().max(1.0)
}

/// For the LP model (the pyramid): at the optimum `objective = p*` of `grasp`, the least and
/// greatest value of every force component `c_j` over `{c : W c = −f_ext, A c ≥ 0, w'c ≤ p* + δ}`
/// ([`face_slack`]). Each of the `2n` LPs is the reduced LP (3.10) with the objective row added
/// as one more inequality and the objective `± e_jᵀ (c0 + V_η φ)`. Every answer is checked for
/// equilibrium and friction like [`crate::solve()`]'s; a solve that is not `Optimal` or fails the
/// check is [`GraspError::NotConverged`] or [`GraspError::Unverified`].
pub fn optimal_face(
    grasp: &Grasp,
    objective: f64,
    settings: &Settings,
) -> Result<FaceRanges, GraspError> {
    if !grasp.model.is_lp() {
        return Err(GraspError::Spec(SpecError::invalid(
            "model",
            grasp.model,
            "the optimal face is computed for the LP model (point-pyramid) only",
        )));
    }
    grasp.validate()?;
    let red = Reduction::new(grasp)?;
    let base = red.conic_problem(grasp);
    let n = grasp.components();
    let kf = red.free_parameters();
    let slack = face_slack(objective);
    // w'(c0 + V_η φ) ≤ p* + δ  ⇔  (V_ηᵀ w)'φ ≤ p* + δ − w'c0.
    let w = grasp.objective_vector();
    let wc0: f64 = w.iter().zip(&red.c0).map(|(a, b)| a * b).sum();
    let mut faced: ConicProblem = base.clone();
    faced.push_inequalities(std::slice::from_ref(&base.q), &[objective + slack - wc0]);
    let tol = verify_tolerance(settings);
    let mut out = FaceRanges {
        min: vec![0.0; n],
        max: vec![0.0; n],
        slack,
        iterations: 0,
    };
    // One solver for the 2n LPs: they differ in the objective only.
    let mut solver = ipm::Solver::new(&faced, settings)?;
    let mut q = vec![0.0; kf];
    for j in 0..n {
        for sign in [1.0, -1.0] {
            for (t, qt) in q.iter_mut().enumerate() {
                *qt = sign * red.V_eta()[(j, t)];
            }
            solver.update_q(&q)?;
            let sol = solver.solve();
            out.iterations += sol.info.iterations;
            if sol.status != Status::Optimal {
                return Err(GraspError::NotConverged {
                    status: sol.status,
                    reason: format!(
                        "the optimal-face LP for component {} ({}) ended {} after {} iterations",
                        j + 1,
                        if sign > 0.0 { "min" } else { "max" },
                        sol.status,
                        sol.info.iterations
                    ),
                    info: Box::new(sol.info),
                });
            }
            let c = red.back_map(&sol.x);
            let res = residuals(grasp, red.W(), &c, 0.0);
            let p_c = grasp.objective(&c);
            let check = check_feasible(grasp, &c, &res, tol).and_then(|()| {
                let limit = objective + slack + tol * (1.0 + objective.abs());
                if p_c <= limit {
                    Ok(())
                } else {
                    Err(format!(
                        "its objective {p_c} exceeds p* + δ = {}",
                        objective + slack
                    ))
                }
            });
            if let Err(reason) = check {
                return Err(GraspError::Unverified {
                    status: sol.status,
                    reason: format!("optimal-face LP for component {}: {reason}", j + 1),
                    info: Box::new(sol.info),
                });
            }
            if sign > 0.0 {
                out.min[j] = c[j];
            } else {
                out.max[j] = c[j];
            }
        }
    }
    Ok(out)
}
