//! `grasp.Solution`: the answer of one solve, with the fields of `grasp solve --format json`.
//!
//! The numbers are kept as Rust data and become NumPy arrays when read, so a solve in a
//! loop pays only for what it reads.

use std::sync::Arc;

use grasp_model::{Grasp, GraspError, GraspOutcome};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use grasp_model::SpecError;

use crate::convert::quoted;
use crate::grasp::{component_names, reshape2};

/// Which answer a solve gave.
#[derive(Clone, Debug, PartialEq)]
enum Answer {
    Optimal {
        /// Stacked `c*`, `m k` values.
        c: Vec<f64>,
        /// `c_i1 n_i + c_i2 t_i1 + c_i3 t_i2`, `3 m` values.
        xyz: Vec<f64>,
        objective: f64,
        /// equilibrium, friction, gap, dual.
        residuals: [f64; 4],
        formulation: &'static str,
        solver_status: &'static str,
    },
    Infeasible {
        direction: [f64; 6],
        certificate_residual: f64,
    },
    RankDeficient {
        rank: usize,
        directions: Vec<[f64; 6]>,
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
/// forces (m, k), forces_xyz (m, 3), residuals; for an infeasible or rank-deficient grasp
/// wrench_direction and reason. to_dict() gives the fields of `grasp solve --format json`.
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

impl PySolution {
    /// The solution of `outcome` for `grasp` (whose contacts' frames give `forces_xyz`), or
    /// the spec error for a raised `SpecError`. `start` says how a chained solve started.
    /// Needs no GIL.
    pub(crate) fn build(
        grasp: &Grasp,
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
                let xyz = grasp
                    .contacts
                    .iter()
                    .zip(sol.c.chunks_exact(k))
                    .flat_map(|(ct, f)| {
                        (0..3).map(move |a| f[0] * ct.normal[a] + f[1] * ct.t1[a] + f[2] * ct.t2[a])
                    })
                    .collect();
                let r = &sol.residuals;
                (
                    "optimal",
                    Answer::Optimal {
                        xyz,
                        objective: sol.objective,
                        residuals: [r.equilibrium, r.friction, r.gap, sol.info.dual_residual],
                        formulation: sol.formulation.as_str(),
                        solver_status: sol.status.as_str(),
                        c: sol.c,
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
                    },
                )
            }
            Err(GraspError::Spec(e)) => return Err(e),
            Err(e) => {
                reason = Some(e.to_string());
                match e {
                    GraspError::RankDeficient {
                        rank, directions, ..
                    } => ("rank_deficient", Answer::RankDeficient { rank, directions }),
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
    /// tangent 1, tangent 2 (and the torsional moment for soft fingers); None without an
    /// optimum.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        match &self.answer {
            Answer::Optimal { c, .. } => Some(reshape2(py, c.clone(), self.m(), self.k)),
            _ => None,
        }
    }

    /// The contact forces in the object frame, shape (m, 3): c1 n + c2 t1 + c3 t2 (the
    /// torsional moment is not a force and is not included); None without an optimum.
    #[getter]
    fn forces_xyz<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        match &self.answer {
            Answer::Optimal { xyz, .. } => Some(reshape2(py, xyz.clone(), self.m(), 3)),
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
    /// opposes, shape (6 - rank, 6); None otherwise.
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
    /// an optimum objective, iterations, contacts [{name, force}], residuals, solver_status,
    /// formulation; for an infeasible grasp reason, wrench_direction, iterations,
    /// certificate_residual; for a rank-deficient one reason, rank, unresisted_directions;
    /// when the solver failed reason, solver_status, iterations), numbers as floats.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("status", self.status)?;
        d.set_item("name", &self.labels.name)?;
        d.set_item("model", self.model)?;
        match &self.answer {
            Answer::Optimal {
                c,
                objective,
                formulation,
                solver_status,
                ..
            } => {
                d.set_item("objective", objective)?;
                d.set_item("iterations", self.iterations)?;
                let contacts = PyList::empty(py);
                for (n, f) in self.labels.contacts.iter().zip(c.chunks_exact(self.k)) {
                    let e = PyDict::new(py);
                    e.set_item("name", n)?;
                    e.set_item("force", f.to_vec())?;
                    contacts.append(e)?;
                }
                d.set_item("contacts", contacts)?;
                d.set_item("residuals", self.residuals(py)?)?;
                d.set_item("solver_status", solver_status)?;
                d.set_item("formulation", formulation)?;
            }
            Answer::Infeasible {
                direction,
                certificate_residual,
            } => {
                d.set_item("reason", &self.reason)?;
                d.set_item("wrench_direction", direction.to_vec())?;
                d.set_item("iterations", self.iterations)?;
                d.set_item("certificate_residual", certificate_residual)?;
            }
            Answer::RankDeficient { rank, directions } => {
                d.set_item("reason", &self.reason)?;
                d.set_item("rank", rank)?;
                let dirs: Vec<Vec<f64>> = directions.iter().map(|x| x.to_vec()).collect();
                d.set_item("unresisted_directions", dirs)?;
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
