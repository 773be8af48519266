//! `grasp.Solution`: the answer of one solve, with the fields of `grasp solve --format json`.
//!
//! The numbers are kept as Rust data and become NumPy arrays when read, so a solve in a
//! loop pays only for what it reads.

use std::sync::Arc;

use grasp_model::forces::{snap, zero_threshold};
use grasp_model::friction::RowKind;
use grasp_model::{Grasp, GraspError, GraspOutcome, TorsionAxis};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use grasp_model::SpecError;

use crate::convert::quoted;
use crate::grasp::{component_names, reshape2};

/// One contact's optimal force as the CLI reports it (src/report.rs): values within the zero
/// threshold of 0 are 0.
#[derive(Clone, Debug, PartialEq)]
struct ContactForce {
    /// The contact's friction model.
    model: &'static str,
    /// Its components (3 point, 4 soft finger), snapped.
    force: Vec<f64>,
    /// `c_i1 n_i + c_i2 t_i1 + c_i3 t_i2` of the snapped components, snapped.
    xyz: [f64; 3],
    /// The torsional moment of a soft finger, snapped.
    torsion_moment: Option<f64>,
    normal: [f64; 3],
    tangents: [[f64; 3]; 2],
}

/// Which answer a solve gave.
#[derive(Clone, Debug, PartialEq)]
enum Answer {
    Optimal {
        contacts: Vec<ContactForce>,
        objective: f64,
        /// equilibrium, friction, gap, dual.
        residuals: [f64; 4],
        formulation: &'static str,
        solver_status: &'static str,
        /// The largest magnitude reported as 0.
        zero_threshold: f64,
        /// `torsion_axis` when some contact is a soft finger.
        torsion_axis: Option<&'static str>,
        /// At rank W < 6 with a balanceable load: the unresisted directions and their
        /// description.
        unresisted: Option<(Vec<[f64; 6]>, String)>,
    },
    Infeasible {
        direction: [f64; 6],
        certificate_residual: f64,
        /// The normal-force limits the proof uses: contact index, "min_normal" or
        /// "max_normal", and the limit's value.
        binding_limits: Vec<(usize, &'static str, Option<f64>)>,
    },
    RankDeficient {
        rank: usize,
        directions: Vec<[f64; 6]>,
        load_outside: [f64; 6],
    },
    /// Not converged or unverified: the solver's status.
    Failed { solver_status: &'static str },
    /// Any other failure (linear algebra, the solver refusing the problem).
    Error,
}

/// The names a solution shows: the grasp's and its contacts' (shared by the solutions of
/// one grasp).
pub(crate) struct Labels {
    pub(crate) name: String,
    pub(crate) contacts: Vec<String>,
}

impl Labels {
    pub(crate) fn of(grasp: &Grasp) -> Arc<Labels> {
        Arc::new(Labels {
            name: grasp.name.clone(),
            contacts: grasp.contacts.iter().map(|c| c.name.clone()).collect(),
        })
    }
}

/// The answer of grasp.solve or Solver.solve: status, and with an optimum objective,
/// forces (m, k), forces_xyz (m, 3), torsion_moments, residuals, unresisted (rank W < 6 with
/// a balanceable load); for an infeasible grasp wrench_direction, reason and binding_limits;
/// for a rank-deficient one reason, rank, unresisted_directions and load_outside. Values
/// within zero_threshold of 0 are exactly 0, as the CLI reports them. to_dict() gives the
/// fields of `grasp solve --format json`.
#[pyclass(name = "Solution", module = "grasp", frozen)]
pub struct PySolution {
    status: &'static str,
    answer: Answer,
    iterations: Option<usize>,
    reason: Option<String>,
    model: &'static str,
    labels: Arc<Labels>,
    k: usize,
    start: Option<&'static str>,
}

/// `torsion_axis` as the spec writes it.
pub(crate) fn torsion_axis_name(axis: TorsionAxis) -> &'static str {
    match axis {
        TorsionAxis::Inward => "inward",
        TorsionAxis::Outward => "outward",
    }
}

/// `(m, k)` rows of per-contact values of up to `k` entries, NaN where a row is shorter (a
/// point contact's torsion in a mixed hand).
pub(crate) fn padded(rows: impl Iterator<Item = impl AsRef<[f64]>>, k: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for r in rows {
        let r = r.as_ref();
        out.extend_from_slice(r);
        out.extend(std::iter::repeat_n(f64::NAN, k.saturating_sub(r.len())));
    }
    out
}

impl PySolution {
    /// The solution of `outcome` for `grasp` solved with `settings` (whose contacts' frames
    /// give `forces_xyz`; the settings give the zero threshold), or the spec error for a
    /// raised `SpecError`. `start` says how a chained solve started. Needs no GIL.
    pub(crate) fn build(
        grasp: &Grasp,
        settings: &ipm::Settings,
        labels: &Arc<Labels>,
        outcome: Result<GraspOutcome, GraspError>,
        start: Option<&'static str>,
    ) -> Result<PySolution, SpecError> {
        let k = grasp.components_per_contact();
        let mut reason = None;
        let mut iterations = None;
        let (status, answer) = match outcome {
            Ok(GraspOutcome::Optimal(sol)) => {
                iterations = Some(sol.iterations);
                let zero = zero_threshold(&sol, settings);
                let contacts = grasp
                    .contacts
                    .iter()
                    .zip(&sol.forces)
                    .enumerate()
                    .map(|(i, (ct, f))| {
                        let force: Vec<f64> = f.iter().map(|v| snap(*v, zero)).collect();
                        ContactForce {
                            model: grasp.contact_model(i).as_str(),
                            xyz: ct.force_xyz(&force).map(|x| snap(x, zero)),
                            torsion_moment: ct.torsion_moment(f).map(|t| snap(t, zero)),
                            force,
                            normal: ct.normal,
                            tangents: [ct.t1, ct.t2],
                        }
                    })
                    .collect();
                let r = &sol.residuals;
                (
                    "optimal",
                    Answer::Optimal {
                        contacts,
                        objective: snap(sol.objective, zero),
                        residuals: [r.equilibrium, r.friction, r.gap, sol.info.dual_residual],
                        formulation: sol.formulation.as_str(),
                        solver_status: sol.status.as_str(),
                        zero_threshold: zero,
                        torsion_axis: grasp
                            .has_soft()
                            .then(|| torsion_axis_name(grasp.torsion_axis)),
                        unresisted: sol.unresisted,
                    },
                )
            }
            Ok(GraspOutcome::Infeasible(inf)) => {
                iterations = Some(inf.iterations);
                reason = Some(inf.description);
                (
                    "infeasible",
                    Answer::Infeasible {
                        direction: inf.wrench_direction,
                        certificate_residual: inf.certificate_residual,
                        binding_limits: inf
                            .binding_limits
                            .iter()
                            .map(|&(i, kind)| {
                                let c = &grasp.contacts[i];
                                match kind {
                                    RowKind::MaxNormal => (i, "max_normal", c.max_normal),
                                    RowKind::MinNormal => (i, "min_normal", c.min_normal),
                                    RowKind::Pyramid => (i, "pyramid", None),
                                }
                            })
                            .collect(),
                    },
                )
            }
            Err(GraspError::Spec(e)) => return Err(e),
            Err(e) => {
                reason = Some(e.to_string());
                match e {
                    GraspError::RankDeficient {
                        rank,
                        directions,
                        load_outside,
                        ..
                    } => (
                        "rank_deficient",
                        Answer::RankDeficient {
                            rank,
                            directions,
                            load_outside,
                        },
                    ),
                    GraspError::NotConverged { status, info, .. } => {
                        iterations = Some(info.iterations);
                        (
                            "not_converged",
                            Answer::Failed {
                                solver_status: status.as_str(),
                            },
                        )
                    }
                    GraspError::Unverified { status, info, .. } => {
                        iterations = Some(info.iterations);
                        (
                            "unverified",
                            Answer::Failed {
                                solver_status: status.as_str(),
                            },
                        )
                    }
                    _ => ("error", Answer::Error),
                }
            }
        };
        Ok(PySolution {
            status,
            answer,
            iterations,
            reason,
            model: grasp.model.as_str(),
            labels: labels.clone(),
            k,
            start,
        })
    }

    fn m(&self) -> usize {
        self.labels.contacts.len()
    }
}

#[pymethods]
impl PySolution {
    /// "optimal", "infeasible" (no forces within the friction limits balance the wrench),
    /// "rank_deficient" (rank W < 6), "not_converged", "unverified" (the solver's answer
    /// failed verification) or "error".
    #[getter]
    fn status(&self) -> &'static str {
        self.status
    }

    /// True when status is "optimal".
    #[getter]
    fn ok(&self) -> bool {
        self.status == "optimal"
    }

    /// p* = sum_i w_i c_i1, or None without an optimum.
    #[getter]
    fn objective(&self) -> Option<f64> {
        match &self.answer {
            Answer::Optimal { objective, .. } => Some(*objective),
            _ => None,
        }
    }

    /// The optimal forces, shape (m, k): per contact its components along the normal,
    /// tangent 1, tangent 2 (and the torsional moment for soft fingers; NaN for a point
    /// contact's missing torsion in a hand of mixed models); None without an optimum.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        match &self.answer {
            Answer::Optimal { contacts, .. } => {
                let data = padded(contacts.iter().map(|c| &c.force), self.k);
                Some(reshape2(py, data, self.m(), self.k))
            }
            _ => None,
        }
    }

    /// The contact forces in the object frame, shape (m, 3): c1 n + c2 t1 + c3 t2 (the
    /// torsional moment is not a force and is not included); None without an optimum.
    #[getter]
    fn forces_xyz<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        match &self.answer {
            Answer::Optimal { contacts, .. } => {
                let data = contacts.iter().flat_map(|c| c.xyz).collect();
                Some(reshape2(py, data, self.m(), 3))
            }
            _ => None,
        }
    }

    /// The torsional moments of the soft fingers about their torsion axes, shape (m,) (NaN
    /// for a point contact); None without an optimum or without a soft finger.
    #[getter]
    fn torsion_moments<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.answer {
            Answer::Optimal {
                contacts,
                torsion_axis: Some(_),
                ..
            } => {
                let v = contacts
                    .iter()
                    .map(|c| c.torsion_moment.unwrap_or(f64::NAN))
                    .collect();
                Some(PyArray1::from_vec(py, v))
            }
            _ => None,
        }
    }

    /// The per-contact friction models ("point-cone", ...), or None without an optimum.
    #[getter]
    fn models(&self) -> Option<Vec<&'static str>> {
        match &self.answer {
            Answer::Optimal { contacts, .. } => Some(contacts.iter().map(|c| c.model).collect()),
            _ => None,
        }
    }

    /// The largest magnitude reported as 0: tol' max|c| with tol' the tolerance the answer
    /// was verified with; None without an optimum.
    #[getter]
    fn zero_threshold(&self) -> Option<f64> {
        match &self.answer {
            Answer::Optimal { zero_threshold, .. } => Some(*zero_threshold),
            _ => None,
        }
    }

    /// For an optimum of a grasp with rank W < 6 whose load has no component in the
    /// directions the contacts cannot resist: a dict with description (in words) and
    /// directions, shape (6 - rank, 6), an orthonormal basis [force; torque] of them. None
    /// otherwise.
    #[getter]
    fn unresisted<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Answer::Optimal {
            unresisted: Some((directions, description)),
            ..
        } = &self.answer
        else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("description", description)?;
        let data: Vec<f64> = directions.iter().flatten().copied().collect();
        d.set_item("directions", reshape2(py, data, directions.len(), 6))?;
        Ok(Some(d))
    }

    /// For an infeasible grasp, the normal-force limits its proof uses, as (contact index
    /// (0-based), "min_normal" or "max_normal") pairs: without them the load could be
    /// balanced. Empty when no limit binds; None for other statuses.
    #[getter]
    fn binding_limits(&self) -> Option<Vec<(usize, &'static str)>> {
        match &self.answer {
            Answer::Infeasible { binding_limits, .. } => {
                Some(binding_limits.iter().map(|&(i, k, _)| (i, k)).collect())
            }
            _ => None,
        }
    }

    /// For a rank-deficient grasp, the part of the external wrench in the unresisted
    /// directions, shape (6,); None otherwise.
    #[getter]
    fn load_outside<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.answer {
            Answer::RankDeficient { load_outside, .. } => {
                Some(PyArray1::from_slice(py, load_outside))
            }
            _ => None,
        }
    }

    /// The residuals of the answer: equilibrium, friction, gap, dual (as in the CLI's JSON);
    /// None without an optimum.
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Answer::Optimal { residuals, .. } = &self.answer else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        for (key, v) in ["equilibrium", "friction", "gap", "dual"]
            .iter()
            .zip(residuals)
        {
            d.set_item(key, v)?;
        }
        Ok(Some(d))
    }

    /// Interior-point iterations (None when the solver did not run).
    #[getter]
    fn iterations(&self) -> Option<usize> {
        self.iterations
    }

    /// The formulation that answered: "reduced", "full-space" or "structured" (None
    /// without an optimum).
    #[getter]
    fn formulation(&self) -> Option<&'static str> {
        match &self.answer {
            Answer::Optimal { formulation, .. } => Some(formulation),
            _ => None,
        }
    }

    /// The interior-point status: "optimal" or "almost_optimal" (verified at the reduced
    /// tolerance 1e-6) for an optimum, "primal_infeasible" for an infeasible grasp, the
    /// status it stopped with when it did not converge; None otherwise.
    #[getter]
    fn solver_status(&self) -> Option<&'static str> {
        match &self.answer {
            Answer::Optimal { solver_status, .. } | Answer::Failed { solver_status } => {
                Some(solver_status)
            }
            Answer::Infeasible { .. } => Some("primal_infeasible"),
            _ => None,
        }
    }

    /// The wrench direction the contacts cannot resist, shape (6,) = [force; torque]: for
    /// an infeasible grasp the certificate's direction (as wrench_direction in the CLI's
    /// JSON); for a rank-deficient grasp the first unresisted direction. None otherwise.
    #[getter]
    fn wrench_direction<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.answer {
            Answer::Infeasible { direction, .. } => Some(PyArray1::from_slice(py, direction)),
            Answer::RankDeficient { directions, .. } => {
                directions.first().map(|d| PyArray1::from_slice(py, d))
            }
            _ => None,
        }
    }

    /// For a rank-deficient grasp: an orthonormal basis of the directions no contact force
    /// opposes, shape (6 - rank, 6) (for an optimum with such directions: unresisted);
    /// None otherwise.
    #[getter]
    fn unresisted_directions<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        match &self.answer {
            Answer::RankDeficient { directions, .. } => {
                let data: Vec<f64> = directions.iter().flatten().copied().collect();
                Some(reshape2(py, data, directions.len(), 6))
            }
            _ => None,
        }
    }

    /// rank W for a rank-deficient grasp; None otherwise.
    #[getter]
    fn rank(&self) -> Option<usize> {
        match &self.answer {
            Answer::RankDeficient { rank, .. } => Some(*rank),
            _ => None,
        }
    }

    /// For an infeasible grasp, the certificate's residual (at most 1e-6); None otherwise.
    #[getter]
    fn certificate_residual(&self) -> Option<f64> {
        match &self.answer {
            Answer::Infeasible {
                certificate_residual,
                ..
            } => Some(*certificate_residual),
            _ => None,
        }
    }

    /// Why there is no optimum, in words (the CLI's message); None for an optimum.
    #[getter]
    fn reason(&self) -> Option<&str> {
        self.reason.as_deref()
    }

    /// For Solver.solve: "cold", "warm" (started from the previous answer) or
    /// "warm_discarded" (the warm solve was redone cold); None for grasp.solve.
    #[getter]
    fn start(&self) -> Option<&'static str> {
        self.start
    }

    /// The grasp's model.
    #[getter]
    fn model(&self) -> &'static str {
        self.model
    }

    /// The contacts' names.
    #[getter]
    fn contact_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.labels.contacts.iter())
    }

    /// The fields of `grasp solve --format json` as a dict (status, name, model, and with
    /// an optimum objective, iterations, contacts [{name, model, force, force_xyz,
    /// torsion_moment (soft fingers), normal, tangents}], residuals, solver_status,
    /// formulation, zero_threshold, torsion_axis (some contact soft), unresisted
    /// {description, directions} (rank W < 6); for an infeasible grasp reason,
    /// wrench_direction, iterations, certificate_residual, binding_limits [{contact, limit,
    /// value}] (when some limit binds); for a rank-deficient one reason,
    /// rank, unresisted_directions, load_outside; when the solver failed reason,
    /// solver_status, iterations), numbers as floats.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("status", self.status)?;
        d.set_item("name", &self.labels.name)?;
        d.set_item("model", self.model)?;
        match &self.answer {
            Answer::Optimal {
                contacts,
                objective,
                formulation,
                solver_status,
                zero_threshold,
                torsion_axis,
                unresisted,
                ..
            } => {
                d.set_item("objective", objective)?;
                d.set_item("iterations", self.iterations)?;
                let list = PyList::empty(py);
                for (n, c) in self.labels.contacts.iter().zip(contacts) {
                    let e = PyDict::new(py);
                    e.set_item("name", n)?;
                    e.set_item("model", c.model)?;
                    e.set_item("force", c.force.clone())?;
                    e.set_item("force_xyz", c.xyz.to_vec())?;
                    if let Some(t) = c.torsion_moment {
                        e.set_item("torsion_moment", t)?;
                    }
                    e.set_item("normal", c.normal.to_vec())?;
                    let t: Vec<Vec<f64>> = c.tangents.iter().map(|t| t.to_vec()).collect();
                    e.set_item("tangents", t)?;
                    list.append(e)?;
                }
                d.set_item("contacts", list)?;
                d.set_item("residuals", self.residuals(py)?)?;
                d.set_item("solver_status", solver_status)?;
                d.set_item("formulation", formulation)?;
                d.set_item("zero_threshold", zero_threshold)?;
                if let Some((directions, description)) = unresisted {
                    let u = PyDict::new(py);
                    u.set_item("description", description)?;
                    let dirs: Vec<Vec<f64>> = directions.iter().map(|x| x.to_vec()).collect();
                    u.set_item("directions", dirs)?;
                    d.set_item("unresisted", u)?;
                }
                if let Some(axis) = torsion_axis {
                    d.set_item("torsion_axis", axis)?;
                }
            }
            Answer::Infeasible {
                direction,
                certificate_residual,
                binding_limits,
            } => {
                d.set_item("reason", &self.reason)?;
                d.set_item("wrench_direction", direction.to_vec())?;
                d.set_item("iterations", self.iterations)?;
                d.set_item("certificate_residual", certificate_residual)?;
                if !binding_limits.is_empty() {
                    let list = PyList::empty(py);
                    for &(i, limit, value) in binding_limits {
                        let e = PyDict::new(py);
                        e.set_item("contact", &self.labels.contacts[i])?;
                        e.set_item("limit", limit)?;
                        e.set_item("value", value)?;
                        list.append(e)?;
                    }
                    d.set_item("binding_limits", list)?;
                }
            }
            Answer::RankDeficient {
                rank,
                directions,
                load_outside,
            } => {
                d.set_item("reason", &self.reason)?;
                d.set_item("rank", rank)?;
                let dirs: Vec<Vec<f64>> = directions.iter().map(|x| x.to_vec()).collect();
                d.set_item("unresisted_directions", dirs)?;
                d.set_item("load_outside", load_outside.to_vec())?;
            }
            Answer::Failed { solver_status } => {
                d.set_item("reason", &self.reason)?;
                d.set_item("solver_status", solver_status)?;
                d.set_item("iterations", self.iterations)?;
            }
            Answer::Error => {
                d.set_item("reason", &self.reason)?;
            }
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        match (&self.answer, self.iterations) {
            (Answer::Optimal { objective, .. }, Some(it)) => {
                format!("Solution(status='optimal', objective={objective:.10}, iterations={it})")
            }
            _ => format!(
                "Solution(status={}, reason={})",
                quoted(self.status),
                quoted(self.reason.as_deref().unwrap_or(""))
            ),
        }
    }

    /// The component names of a force row.
    #[getter]
    fn component_names(&self) -> Vec<&'static str> {
        component_names(self.k).to_vec()
    }
}
