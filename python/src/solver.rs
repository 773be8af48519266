//! `grasp.Solver`: one grasp solved again and again with new data (a control loop), through
//! `uncertainty::Tracker` (the same as `grasp solve --stream`): one `grasp_model::GraspSolver`'s
//! storage, warm-started from the previous answer where the sweep warm-starts (the SDP
//! models by default).

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use grasp_model::GraspOutcome;
use grasp_model::sweep::StartUsed;
use pyo3::prelude::*;
use uncertainty::{Tracker, Update};

use crate::convert::{float_array, quoted};
use crate::grasp::{GRASP_TOL, PyGrasp, spec_err};
use crate::solution::{Labels, PySolution};

/// How a tracked solve was started, as `Solution.start` names it.
fn start_name(start: StartUsed) -> &'static str {
    match start {
        StartUsed::Cold => "cold",
        StartUsed::Warm => "warm",
        StartUsed::WarmDiscarded { .. } => "warm_discarded",
    }
}

/// One tracked solve: the outcome and how it was started.
fn solve(
    t: &mut Tracker,
    u: &Update,
) -> (
    Result<GraspOutcome, grasp_model::GraspError>,
    Option<&'static str>,
) {
    let r = t.solve(u);
    (r.outcome, Some(start_name(r.start)))
}

/// A solver set up once for a grasp and solved again with new data (a wrench, positions,
/// normals per call) with the GIL released: Solver(grasp, tol=1e-11, formulation="auto",
/// max_iter=None, warm_start="auto").
///
/// It keeps a copy of the grasp and one solver's storage (W and its SVD, the conic problems,
/// the interior-point solvers). warm_start "auto" starts each solve from the previous
/// optimum for the SDP models (their optimum is unique) and not for the LP (whose returned
/// point on a non-unique optimal face would then depend on the history); "on" or True, "off"
/// or False force it. A warm start that does not end in a verified optimum is redone cold,
/// so every answer is verified as grasp.solve's. One Solver answers one call at a time.
#[pyclass(name = "Solver", module = "grasp", frozen)]
pub struct PySolver {
    state: Mutex<Tracker>,
    labels: Arc<Labels>,
    m: usize,
    /// The interior-point settings (for the zero threshold of the answers).
    settings: ipm::Settings,
}

impl PySolver {
    fn lock(&self) -> MutexGuard<'_, Tracker> {
        // A panic cannot leave the state half-changed in a way a later solve would trust:
        // every solve validates and recomputes everything.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The arrays of one call, read and shape-checked.
    fn update(
        &self,
        wrench: Option<&Bound<'_, PyAny>>,
        positions: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
        tangents: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Update> {
        let m = self.m;
        let read = |o: Option<&Bound<'_, PyAny>>, name: &str, shape: &[Option<usize>]| {
            o.filter(|o| !o.is_none())
                .map(|o| float_array(o, name, shape).map(|(v, _)| v))
                .transpose()
        };
        let rows = |v: Option<Vec<f64>>| {
            v.map(|v| {
                v.chunks_exact(3)
                    .map(|r| [r[0], r[1], r[2]])
                    .collect::<Vec<[f64; 3]>>()
            })
        };
        Ok(Update {
            wrench: read(wrench, "wrench", &[Some(6)])?.map(|w| std::array::from_fn(|k| w[k])),
            positions: rows(read(positions, "positions", &[Some(m), Some(3)])?),
            normals: rows(read(normals, "normals", &[Some(m), Some(3)])?),
            tangents: read(tangents, "tangents", &[Some(m), Some(2), Some(3)])?.map(|t| {
                t.chunks_exact(6)
                    .map(|r| [[r[0], r[1], r[2]], [r[3], r[4], r[5]]])
                    .collect()
            }),
        })
    }
}

#[pymethods]
impl PySolver {
    /// The solver of `grasp` (the class documentation).
    #[new]
    #[pyo3(signature = (grasp, tol=GRASP_TOL, formulation="auto", max_iter=None, warm_start=None),
        text_signature = "(grasp, tol=1e-11, formulation='auto', max_iter=None, warm_start='auto')")]
    fn new(
        grasp: &Bound<'_, PyGrasp>,
        tol: f64,
        formulation: &str,
        max_iter: Option<usize>,
        warm_start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySolver> {
        let st = crate::settings(tol, max_iter)?;
        let choice = crate::formulation(formulation)?;
        let warm = match warm_start {
            Some(w) if !w.is_none() => crate::warm_start(w)?,
            _ => uncertainty::WarmStart::Auto,
        };
        let g = grasp.get();
        Ok(PySolver {
            state: Mutex::new(Tracker::new(g.grasp.clone(), &st, choice, warm)),
            labels: g.labels.clone(),
            m: g.grasp.contacts.len(),
            settings: st,
        })
    }

    /// solve(wrench=None, positions=None, normals=None, tangents=None) -> Solution
    ///
    /// Solves the kept grasp with the given data replacing its own: wrench (6,), positions
    /// and normals (m, 3), tangents (m, 2, 3). New values stay for later calls; new normals
    /// without tangents get each contact's default tangents. Data that do not validate raise
    /// SpecError and are not kept. Runs with the GIL released; one solver answers one call
    /// at a time (concurrent calls on one Solver wait for each other: use one per thread).
    #[pyo3(signature = (wrench=None, positions=None, normals=None, tangents=None))]
    fn solve(
        &self,
        py: Python<'_>,
        wrench: Option<&Bound<'_, PyAny>>,
        positions: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
        tangents: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySolution> {
        let u = self.update(wrench, positions, normals, tangents)?;
        py.detach(|| {
            let mut state = self.lock();
            let (outcome, start) = solve(&mut state, &u);
            PySolution::build(state.grasp(), &self.settings, &self.labels, outcome, start)
        })
        .map_err(|e| spec_err(py, None, None, &e))
    }

    /// Forgets the previous answer: the next solve starts cold.
    fn reset(&self, py: Python<'_>) {
        py.detach(|| self.lock().reset());
    }

    /// The kept grasp's external wrench, shape (6,).
    #[getter]
    fn wrench<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.lock().grasp().wrench)
    }

    /// The number of contacts m.
    #[getter]
    fn num_contacts(&self) -> usize {
        self.m
    }

    /// Whether solves start from the previous answer.
    #[getter]
    fn warm_start(&self) -> bool {
        self.lock().warm()
    }

    /// _time_rust(repeats, wrench=None) -> list[float]
    ///
    /// Benchmark support (python/bench/bench_solver.py): the seconds of `repeats` calls of
    /// the work one solve() does in Rust — set the wrench, solve, verify — timed in Rust
    /// with the GIL released, without the Python call around it.
    #[pyo3(signature = (repeats, wrench=None))]
    fn _time_rust(
        &self,
        py: Python<'_>,
        repeats: usize,
        wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<f64>> {
        let u = self.update(wrench, None, None, None)?;
        Ok(py.detach(|| {
            let mut state = self.lock();
            (0..repeats)
                .map(|_| {
                    let t = Instant::now();
                    let r = solve(&mut state, &u);
                    std::hint::black_box(&r);
                    t.elapsed().as_secs_f64()
                })
                .collect()
        }))
    }

    fn __repr__(&self) -> String {
        let s = self.lock();
        format!(
            "Solver(model={}, contacts={}, warm_start={})",
            quoted(s.grasp().model.as_str()),
            self.m,
            if s.warm() { "True" } else { "False" }
        )
    }
}
