//! `grasp.bounds`: the vertex sweep of `grasp bounds` (crates/uncertainty) with the content of
//! its JSON report (src/bounds_report.rs) as NumPy arrays and dicts.

use grasp_model::spec::UncertainSpec;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use uncertainty::bounds::{Extremum, Note, Summary};
use uncertainty::exceed::{Side, exceedances, widened};
use uncertainty::vertices::gray;
use uncertainty::{
    Nominal, Shard, SweepOptions, SweepResult, UncertainBox, UncertaintyError, WarmStart,
};

use crate::convert::{quoted, spec_error, to_toml};
use crate::grasp::{PyGrasp, component_names, reshape2, spec_err};
use crate::solution::padded;

/// The default tolerance of `bounds`, the CLI's `grasp bounds` default (src/main.rs).
pub(crate) const BOUNDS_TOL: f64 = 1e-11;

/// The result of grasp.bounds: per contact and component the lower and upper bound over the
/// vertices of the uncertain box and the vertex attaining each, the objective's bounds,
/// counts of feasible, infeasible and unconverged vertices (the content of
/// `grasp bounds --format json`; to_dict() gives its fields).
#[pyclass(name = "Bounds", module = "grasp", frozen)]
pub struct PyBounds {
    /// "optimal" when every vertex, sample and the nominal values have a verified optimum;
    /// "infeasible" when the grasp cannot hold at some of them (the bounds are then over the
    /// feasible vertices); "not_converged" when the solver failed at some (never in a bound).
    #[pyo3(get)]
    status: &'static str,
    /// The grasp's name.
    #[pyo3(get)]
    name: String,
    /// The friction model.
    #[pyo3(get)]
    model: &'static str,
    /// The number of uncertain parameters k.
    #[pyo3(get)]
    num_parameters: usize,
    /// The vertices of the box, 2^k.
    #[pyo3(get)]
    vertices: u64,
    /// Vertices with a verified optimum.
    #[pyo3(get)]
    feasible_vertices: u64,
    /// Vertices where the grasp cannot hold.
    #[pyo3(get)]
    infeasible_vertices: u64,
    /// Vertices where the solver gave no trustworthy answer.
    #[pyo3(get)]
    unconverged_vertices: u64,
    /// In words: which vertices the bounds are over.
    #[pyo3(get)]
    bounds_over: String,
    /// Per parameter a dict: parameter, nominal, lower, upper, given_as.
    #[pyo3(get)]
    parameters: Py<PyList>,
    /// The nominal answer: a dict with status, and objective, iterations, forces (m, k),
    /// forces_xyz (m, 3) and, when some contact is a soft finger, torsion_moments (m,) when
    /// optimal, or reason.
    #[pyo3(get)]
    nominal: Py<PyDict>,
    /// Least value per contact and component over the feasible vertices, (m, k) (NaN for a
    /// point contact's missing torsion in a hand of mixed models); None when no vertex is
    /// feasible.
    #[pyo3(get)]
    lower: Py<PyAny>,
    /// Greatest value, (m, k), or None.
    #[pyo3(get)]
    upper: Py<PyAny>,
    /// The vertex attaining each lower bound (its number in the Gray-code sequence), (m, k)
    /// int64 (-1 for a point contact's missing torsion in a hand of mixed models), or None.
    #[pyo3(get)]
    lower_vertex: Py<PyAny>,
    /// The vertex attaining each upper bound, (m, k), or None.
    #[pyo3(get)]
    upper_vertex: Py<PyAny>,
    /// The lower bounds' vertices as sign strings (one sign per parameter, "-" lower end,
    /// "+" upper end), m lists of one string per component of the contact, or None.
    #[pyo3(get)]
    lower_signs: Py<PyAny>,
    /// The upper bounds' vertices as sign strings, or None.
    #[pyo3(get)]
    upper_signs: Py<PyAny>,
    /// The objective's bounds: a dict with lower, upper, lower_at and upper_at (each a dict
    /// vertex, signs, values), or None.
    #[pyo3(get)]
    objective: Py<PyAny>,
    /// The first (at most 32) infeasible vertices: dicts vertex, signs, values, reason.
    #[pyo3(get)]
    infeasible: Py<PyList>,
    /// The first (at most 32) vertices where the solver failed.
    #[pyo3(get)]
    unconverged: Py<PyList>,
    /// With face=True: per contact and component the least value over every vertex's
    /// optimal face, (m, k), or None.
    #[pyo3(get)]
    face_lower: Py<PyAny>,
    /// With face=True: the greatest value over the optimal faces, (m, k), or None.
    #[pyo3(get)]
    face_upper: Py<PyAny>,
    /// With samples > 0: a dict count, seed, optimal, infeasible, unconverged, lower and
    /// upper (m, k) over the samples, beyond_vertex_bounds (a list of dicts), widened_lower
    /// and widened_upper (m, k); None without samples.
    #[pyo3(get)]
    samples: Py<PyAny>,
    /// Solver work: solves, iterations, warm_started, warm_redone_cold, face_iterations,
    /// chunk, warm_start.
    #[pyo3(get)]
    work: Py<PyDict>,
    /// The fields of `grasp bounds --format json` (`to_dict`).
    report: Py<PyDict>,
}

/// What the reading functions need: the box and the shape of the force rows.
pub(crate) struct Ctx<'a> {
    pub(crate) b: &'a UncertainBox,
    pub(crate) m: usize,
    /// The most components of a contact (the columns of an array).
    pub(crate) k: usize,
    /// Each contact's components in the stacked force vector.
    pub(crate) ranges: Vec<std::ops::Range<usize>>,
}

impl Ctx<'_> {
    pub(crate) fn signs(&self, vertex: u64) -> String {
        let mask = gray(vertex);
        (0..self.b.k())
            .map(|j| if mask >> j & 1 == 1 { '+' } else { '-' })
            .collect()
    }

    pub(crate) fn vertex_dict<'py>(
        &self,
        py: Python<'py>,
        e: &Extremum,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("vertex", e.point)?;
        d.set_item("signs", self.signs(e.point))?;
        d.set_item("values", self.b.vertex_values(e.point))?;
        Ok(d)
    }

    /// Stacked per-component values as an (m, k) array, NaN-padded.
    fn array(&self, py: Python<'_>, v: Vec<f64>) -> Py<PyAny> {
        let rows = self.ranges.iter().map(|r| &v[r.clone()]);
        reshape2(py, padded(rows, self.k), self.m, self.k)
            .into_any()
            .unbind()
    }

    /// The contact and component index of stacked component `j`.
    pub(crate) fn contact_of(&self, j: usize) -> (usize, usize) {
        let i = self
            .ranges
            .iter()
            .position(|r| r.contains(&j))
            .expect("a component of some contact");
        (i, j - self.ranges[i].start)
    }

    /// lower, upper, lower_vertex, upper_vertex, lower_signs, upper_signs of a summary.
    fn summary(&self, py: Python<'_>, s: &Summary) -> PyResult<[Py<PyAny>; 6]> {
        let lo: Vec<f64> = s.components.iter().map(|i| i.lower.value).collect();
        let hi: Vec<f64> = s.components.iter().map(|i| i.upper.value).collect();
        let vertex = |f: &dyn Fn(&uncertainty::Interval) -> u64| -> PyResult<Py<PyAny>> {
            let mut v: Vec<i64> = Vec::with_capacity(self.m * self.k);
            for r in &self.ranges {
                v.extend(s.components[r.clone()].iter().map(|i| f(i) as i64));
                v.extend(std::iter::repeat_n(-1, self.k - r.len()));
            }
            Ok(PyArray1::from_vec(py, v)
                .reshape([self.m, self.k])?
                .into_any()
                .unbind())
        };
        let signs = |f: &dyn Fn(&uncertainty::Interval) -> u64| -> PyResult<Py<PyAny>> {
            let rows: Vec<Vec<String>> = self
                .ranges
                .iter()
                .map(|r| {
                    s.components[r.clone()]
                        .iter()
                        .map(|i| self.signs(f(i)))
                        .collect()
                })
                .collect();
            Ok(PyList::new(py, rows)?.into_any().unbind())
        };
        Ok([
            self.array(py, lo),
            self.array(py, hi),
            vertex(&|i| i.lower.point)?,
            vertex(&|i| i.upper.point)?,
            signs(&|i| i.lower.point)?,
            signs(&|i| i.upper.point)?,
        ])
    }

    fn notes<'py>(
        &self,
        py: Python<'py>,
        notes: &[Note],
        vertices: bool,
    ) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for n in notes {
            let d = PyDict::new(py);
            if vertices {
                d.set_item("vertex", n.point)?;
                d.set_item("signs", self.signs(n.point))?;
                d.set_item("values", self.b.vertex_values(n.point))?;
            } else {
                d.set_item("sample", n.point)?;
            }
            d.set_item("reason", &n.reason)?;
            list.append(d)?;
        }
        Ok(list)
    }
}

fn sweep_status(r: &SweepResult) -> &'static str {
    if r.vertex.failed > 0 || r.sample.failed > 0 || matches!(r.nominal, Nominal::Failed { .. }) {
        "not_converged"
    } else if r.vertex.infeasible > 0
        || r.sample.infeasible > 0
        || matches!(r.nominal, Nominal::Infeasible { .. })
    {
        "infeasible"
    } else {
        "optimal"
    }
}

fn uncertainty_err(py: Python<'_>, label: Option<&str>, e: UncertaintyError) -> PyErr {
    match e {
        UncertaintyError::Spec(s) => spec_err(py, label, None, &s),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// bounds(grasp, uncertain=None, samples=0, seed=0, face=False, threads=None, tol=1e-11,
/// formulation="auto", warm_start="auto", chunk=64, max_vertices=2**24, max_iter=None)
/// -> Bounds
///
/// The uncertainty bounds of `grasp bounds`: a solve at each of the 2^k vertices of the box
/// of the grasp's [[uncertain]] entries and those of `uncertain` (a list of dicts like the
/// TOML tables, added after the grasp's), per contact and component the lower and upper bound
/// and the vertex attaining each. samples interior points (uniform, reproducible from seed)
/// are solved too; face=True (LP models) gives each force's range over every vertex's optimal
/// face. threads: None one per core, 1 serial (the result does not depend on it). Runs with
/// the GIL released.
#[pyfunction]
#[pyo3(signature = (grasp, uncertain=None, samples=0, seed=0, face=false, threads=None,
    tol=BOUNDS_TOL, formulation="auto", warm_start=None, chunk=uncertainty::sweep::DEFAULT_CHUNK,
    max_vertices=1 << 24, max_iter=None),
    text_signature = "(grasp, uncertain=None, samples=0, seed=0, face=False, threads=None, \
    tol=1e-11, formulation='auto', warm_start='auto', chunk=64, max_vertices=16777216, \
    max_iter=None)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bounds(
    py: Python<'_>,
    grasp: &Bound<'_, PyGrasp>,
    uncertain: Option<&Bound<'_, PyAny>>,
    samples: u64,
    seed: u64,
    face: bool,
    threads: Option<usize>,
    tol: f64,
    formulation: &str,
    warm_start: Option<&Bound<'_, PyAny>>,
    chunk: u64,
    max_vertices: u64,
    max_iter: Option<usize>,
) -> PyResult<PyBounds> {
    let g = grasp.get();
    let label = g.label.as_deref();
    let st = crate::settings(tol, max_iter)?;
    let mut spec = g.spec.clone();
    if let Some(u) = uncertain.filter(|u| !u.is_none()) {
        let items: Vec<Bound<'_, PyAny>> = u
            .try_iter()
            .map_err(|_| spec_error("uncertain: a list of dicts is expected"))?
            .collect::<PyResult<_>>()?;
        for (i, item) in items.iter().enumerate() {
            let key = format!("uncertain[{i}]");
            let Some(toml::Value::Table(t)) = to_toml(item, &key)? else {
                return Err(spec_error(format!("{key}: a dict is expected")));
            };
            let entry: UncertainSpec = t
                .try_into()
                .map_err(|e: toml::de::Error| spec_error(format!("{key}: {}", e.message())))?;
            spec.uncertain.push(entry);
        }
    }
    let params =
        grasp_model::sweep::sweep_parameters(&spec).map_err(|e| spec_err(py, label, None, &e))?;
    let b = UncertainBox::new(&spec, params).map_err(|e| uncertainty_err(py, label, e))?;
    if b.vertex_count() > max_vertices {
        return Err(PyValueError::new_err(format!(
            "{} uncertain parameters give 2^{} = {} vertices, more than max_vertices = {max_vertices} allows",
            b.k(),
            b.k(),
            b.vertex_count()
        )));
    }
    if chunk == 0 {
        return Err(PyValueError::new_err("chunk must be at least 1"));
    }
    let options = SweepOptions {
        chunk,
        warm_start: match warm_start {
            Some(w) if !w.is_none() => crate::warm_start(w)?,
            _ => WarmStart::Auto,
        },
        formulation: crate::formulation(formulation)?,
        face,
        samples,
        seed,
        shard: Shard::WHOLE,
    };
    let r = py
        .detach(|| uncertainty::run_on(&b, &st, &options, threads, &|_| {}))
        .map_err(|e| uncertainty_err(py, label, e))?;
    let grasp_model = &g.grasp;
    let ctx = Ctx {
        b: &b,
        m: grasp_model.contacts.len(),
        k: grasp_model.components_per_contact(),
        ranges: grasp_model.ranges(),
    };
    let t = &r.vertex;

    let parameters = PyList::empty(py);
    for (p, nominal) in b.parameters().iter().zip(b.nominal_values()) {
        // An entry may give more than one parameter (contact.N.normal: two tilts).
        let u = &spec.uncertain[p.entry];
        let d = PyDict::new(py);
        d.set_item("parameter", p.parameter.to_string())?;
        d.set_item("nominal", nominal)?;
        d.set_item("lower", p.lower)?;
        d.set_item("upper", p.upper)?;
        d.set_item("given_as", u.given_as())?;
        parameters.append(d)?;
    }
    let nominal = PyDict::new(py);
    match &r.nominal {
        Nominal::Optimal {
            forces,
            objective,
            iterations,
        } => {
            nominal.set_item("status", "optimal")?;
            nominal.set_item("objective", objective)?;
            nominal.set_item("iterations", iterations)?;
            // The values within the zero threshold of 0 are 0 already (uncertainty::Nominal).
            let flat: Vec<f64> = forces.iter().flatten().copied().collect();
            nominal.set_item("forces", ctx.array(py, flat))?;
            let xyz: Vec<f64> = grasp_model
                .contacts
                .iter()
                .zip(forces)
                .flat_map(|(c, f)| c.force_xyz(f))
                .collect();
            nominal.set_item("forces_xyz", reshape2(py, xyz, ctx.m, 3))?;
            if grasp_model.has_soft() {
                let t: Vec<f64> = grasp_model
                    .contacts
                    .iter()
                    .zip(forces)
                    .map(|(c, f)| c.torsion_moment(f).unwrap_or(f64::NAN))
                    .collect();
                nominal.set_item("torsion_moments", PyArray1::from_vec(py, t))?;
            }
        }
        Nominal::Infeasible { reason } => {
            nominal.set_item("status", "infeasible")?;
            nominal.set_item("reason", reason)?;
        }
        Nominal::Failed { reason } => {
            nominal.set_item("status", "not_converged")?;
            nominal.set_item("reason", reason)?;
        }
    }
    let none = || py.None();
    let [
        lower,
        upper,
        lower_vertex,
        upper_vertex,
        lower_signs,
        upper_signs,
    ] = match &t.bounds {
        Some(s) => ctx.summary(py, s)?,
        None => std::array::from_fn(|_| none()),
    };
    let objective = match &t.bounds {
        Some(s) => {
            let d = PyDict::new(py);
            d.set_item("lower", s.objective.lower.value)?;
            d.set_item("upper", s.objective.upper.value)?;
            d.set_item("lower_at", ctx.vertex_dict(py, &s.objective.lower)?)?;
            d.set_item("upper_at", ctx.vertex_dict(py, &s.objective.upper)?)?;
            d.into_any().unbind()
        }
        None => none(),
    };
    let (face_lower, face_upper) = match &t.face_bounds {
        Some(f) => {
            let [lo, hi, ..] = ctx.summary(py, f)?;
            (lo, hi)
        }
        None => (none(), none()),
    };
    let samples_obj = if r.options.samples > 0 {
        let s = &r.sample;
        let d = PyDict::new(py);
        d.set_item("count", r.options.samples)?;
        d.set_item("seed", r.options.seed)?;
        d.set_item("optimal", s.optimal)?;
        d.set_item("infeasible", s.infeasible)?;
        d.set_item("unconverged", s.failed)?;
        d.set_item(
            "infeasible_samples",
            ctx.notes(py, &s.infeasible_points, false)?,
        )?;
        d.set_item(
            "unconverged_samples",
            ctx.notes(py, &s.failed_points, false)?,
        )?;
        match &s.bounds {
            Some(sb) => {
                let [lo, hi, ..] = ctx.summary(py, sb)?;
                d.set_item("lower", lo)?;
                d.set_item("upper", hi)?;
            }
            None => {
                d.set_item("lower", none())?;
                d.set_item("upper", none())?;
            }
        }
        if let (Some(vb), Some(sb)) = (&t.bounds, &s.bounds) {
            let beyond = PyList::empty(py);
            for e in exceedances(vb, sb) {
                let x = PyDict::new(py);
                match e.component {
                    Some(j) => {
                        let (i, t) = ctx.contact_of(j);
                        x.set_item("contact", &g.labels.contacts[i])?;
                        x.set_item("component", component_names(ctx.k)[t])?;
                    }
                    None => {
                        x.set_item("contact", none())?;
                        x.set_item("component", "objective")?;
                    }
                }
                x.set_item(
                    "side",
                    match e.side {
                        Side::Below => "below",
                        Side::Above => "above",
                    },
                )?;
                x.set_item("vertex_bound", e.vertex.value)?;
                x.set_item("vertex_at", ctx.vertex_dict(py, &e.vertex)?)?;
                x.set_item("sample_value", e.sample.value)?;
                x.set_item("sample", e.sample.point)?;
                beyond.append(x)?;
            }
            d.set_item("beyond_vertex_bounds", beyond)?;
            let w = widened(vb, sb);
            let [lo, hi, ..] = ctx.summary(py, &w)?;
            d.set_item("widened_lower", lo)?;
            d.set_item("widened_upper", hi)?;
        }
        d.into_any().unbind()
    } else {
        none()
    };
    let work = PyDict::new(py);
    work.set_item("solves", t.work.solves)?;
    work.set_item("iterations", t.work.iterations)?;
    work.set_item("warm_started", t.work.warm_kept + t.work.warm_discarded)?;
    work.set_item("warm_redone_cold", t.work.warm_discarded)?;
    work.set_item("face_iterations", t.work.face_iterations)?;
    work.set_item("chunk", r.options.chunk)?;
    work.set_item(
        "warm_start",
        match r.options.warm_start {
            WarmStart::Auto => "auto",
            WarmStart::On => "on",
            WarmStart::Off => "off",
        },
    )?;
    let bounds_over = if t.optimal == 0 {
        "no vertex: none is feasible with a converged solve".to_string()
    } else if t.infeasible + t.failed == 0 {
        "all vertices".to_string()
    } else {
        format!(
            "the {} feasible vertices only ({} infeasible, {} not converged)",
            t.optimal, t.infeasible, t.failed
        )
    };
    let parameters_list = parameters;
    let report = crate::bounds_dict::Report {
        ctx: &ctx,
        grasp: grasp_model,
        result: &r,
        parameters: &parameters_list,
        bounds_over: &bounds_over,
    }
    .dict(py)?
    .unbind();
    let parameters = parameters_list;
    Ok(PyBounds {
        report,
        status: sweep_status(&r),
        name: grasp_model.name.clone(),
        model: grasp_model.model.as_str(),
        num_parameters: b.k(),
        vertices: r.vertices,
        feasible_vertices: t.optimal,
        infeasible_vertices: t.infeasible,
        unconverged_vertices: t.failed,
        bounds_over,
        parameters: parameters.unbind(),
        nominal: nominal.unbind(),
        lower,
        upper,
        lower_vertex,
        upper_vertex,
        lower_signs,
        upper_signs,
        objective,
        infeasible: ctx.notes(py, &t.infeasible_points, true)?.unbind(),
        unconverged: ctx.notes(py, &t.failed_points, true)?.unbind(),
        face_lower,
        face_upper,
        samples: samples_obj,
        work: work.unbind(),
    })
}

#[pymethods]
impl PyBounds {
    fn __repr__(&self) -> String {
        format!(
            "Bounds(status={}, vertices={}, feasible_vertices={})",
            quoted(self.status),
            self.vertices,
            self.feasible_vertices
        )
    }

    /// The fields of `grasp bounds --format json` as a dict (name, model, vertices,
    /// feasible_vertices, infeasible_vertices, unconverged_vertices, bounds_over, parameters,
    /// nominal, objective, contacts, infeasible, unconverged, work, and face and samples when
    /// computed), a fresh copy on each call.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("copy")?
            .getattr("deepcopy")?
            .call1((self.report.bind(py),))
    }

    /// The objective's bounds as (lower, upper), or None when no vertex is feasible.
    #[getter]
    fn objective_bounds(&self, py: Python<'_>) -> PyResult<Option<(f64, f64)>> {
        let o = self.objective.bind(py);
        if o.is_none() {
            return Ok(None);
        }
        Ok(Some((
            o.get_item("lower")?.extract()?,
            o.get_item("upper")?.extract()?,
        )))
    }
}
