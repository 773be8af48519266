//! `Bounds.to_dict()`: the fields of `grasp bounds --format json` (src/bounds_report.rs,
//! `json`) as Python dicts and lists, from the same sweep result.

use grasp_model::forces::snap;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use uncertainty::bounds::{Extremum, Interval, Note, Summary};
use uncertainty::exceed::{Exceedance, SAMPLE_TOLERANCE, Side, exceedances, widened};
use uncertainty::sweep::sample_fractions;
use uncertainty::{Nominal, SweepResult, WarmStart};

use crate::grasp::component_names;

/// What the report shows: the sweep and the grasp's contacts.
pub(crate) struct Report<'a> {
    pub(crate) ctx: &'a crate::bounds::Ctx<'a>,
    pub(crate) grasp: &'a grasp_model::Grasp,
    pub(crate) result: &'a SweepResult,
    /// Per parameter its dict (parameter, nominal, lower, upper, given_as).
    pub(crate) parameters: &'a Bound<'a, PyList>,
    pub(crate) bounds_over: &'a str,
}

/// Where an extremum is attained: at a vertex or at a sample.
#[derive(Clone, Copy)]
enum At {
    Vertex,
    Sample,
}

impl Report<'_> {
    fn vertex_at<'py>(&self, py: Python<'py>, e: &Extremum) -> PyResult<Bound<'py, PyDict>> {
        self.ctx.vertex_dict(py, e)
    }

    fn sample_values(&self, sample: u64) -> Vec<f64> {
        let b = self.ctx.b;
        b.interior_values(&sample_fractions(self.result.options.seed, sample, b.k()))
    }

    fn sample_at<'py>(&self, py: Python<'py>, e: &Extremum) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("sample", e.point)?;
        d.set_item("values", self.sample_values(e.point))?;
        Ok(d)
    }

    fn at<'py>(&self, py: Python<'py>, at: At, e: &Extremum) -> PyResult<Bound<'py, PyDict>> {
        match at {
            At::Vertex => self.vertex_at(py, e),
            At::Sample => self.sample_at(py, e),
        }
    }

    fn interval<'py>(
        &self,
        py: Python<'py>,
        iv: &Interval,
        at: At,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("lower", iv.lower.value)?;
        d.set_item("upper", iv.upper.value)?;
        d.set_item("lower_at", self.at(py, at, &iv.lower)?)?;
        d.set_item("upper_at", self.at(py, at, &iv.upper)?)?;
        Ok(d)
    }

    fn contacts<'py>(&self, py: Python<'py>, s: &Summary, at: At) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        let names = component_names(self.ctx.k);
        for (c, range) in self.grasp.contacts.iter().zip(&self.ctx.ranges) {
            let comps = PyList::empty(py);
            for j in range.clone() {
                let x = self.interval(py, &s.components[j], at)?;
                x.set_item("component", names[j - range.start])?;
                comps.append(x)?;
            }
            let d = PyDict::new(py);
            d.set_item("name", &c.name)?;
            d.set_item("normal", self.interval(py, &s.components[range.start], at)?)?;
            d.set_item("components", comps)?;
            list.append(d)?;
        }
        Ok(list)
    }

    fn notes<'py>(
        &self,
        py: Python<'py>,
        notes: &[Note],
        vertex: bool,
    ) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for n in notes {
            let d = PyDict::new(py);
            if vertex {
                d.set_item("vertex", n.point)?;
                d.set_item("signs", self.ctx.signs(n.point))?;
                d.set_item("values", self.ctx.b.vertex_values(n.point))?;
            } else {
                d.set_item("sample", n.point)?;
                d.set_item("values", self.sample_values(n.point))?;
            }
            d.set_item("reason", &n.reason)?;
            list.append(d)?;
        }
        Ok(list)
    }

    fn exceed<'py>(&self, py: Python<'py>, found: &[Exceedance]) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in found {
            let d = PyDict::new(py);
            match e.component {
                Some(j) => {
                    let (i, t) = self.ctx.contact_of(j);
                    d.set_item("contact", &self.grasp.contacts[i].name)?;
                    d.set_item("component", component_names(self.ctx.k)[t])?;
                }
                None => {
                    d.set_item("contact", py.None())?;
                    d.set_item("component", "objective")?;
                }
            }
            let side = match e.side {
                Side::Below => "below",
                Side::Above => "above",
            };
            d.set_item("side", side)?;
            d.set_item("vertex_bound", e.vertex.value)?;
            d.set_item("vertex_at", self.vertex_at(py, &e.vertex)?)?;
            d.set_item("sample_value", e.sample.value)?;
            d.set_item("sample_at", self.sample_at(py, &e.sample)?)?;
            list.append(d)?;
        }
        Ok(list)
    }

    fn nominal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match &self.result.nominal {
            Nominal::Optimal {
                forces,
                objective,
                iterations,
            } => {
                d.set_item("status", "optimal")?;
                d.set_item("objective", objective)?;
                d.set_item("iterations", iterations)?;
                let list = PyList::empty(py);
                for (c, f) in self.grasp.contacts.iter().zip(forces) {
                    // The values within the zero threshold of 0 are 0 already.
                    let e = PyDict::new(py);
                    e.set_item("name", &c.name)?;
                    e.set_item("force", f.clone())?;
                    e.set_item("force_xyz", c.force_xyz(f).map(|x| snap(x, 0.0)).to_vec())?;
                    if let Some(t) = c.torsion_moment(f) {
                        e.set_item("torsion_moment", snap(t, 0.0))?;
                    }
                    list.append(e)?;
                }
                d.set_item("contacts", list)?;
            }
            Nominal::Infeasible { reason } => {
                d.set_item("status", "infeasible")?;
                d.set_item("reason", reason)?;
            }
            Nominal::Failed { reason } => {
                d.set_item("status", "not_converged")?;
                d.set_item("reason", reason)?;
            }
        }
        Ok(d)
    }

    /// The report.
    pub(crate) fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.result;
        let t = &r.vertex;
        let out = PyDict::new(py);
        out.set_item("name", &self.grasp.name)?;
        out.set_item("model", self.grasp.model.as_str())?;
        out.set_item("vertices", r.vertices)?;
        out.set_item("feasible_vertices", t.optimal)?;
        out.set_item("infeasible_vertices", t.infeasible)?;
        out.set_item("unconverged_vertices", t.failed)?;
        out.set_item("bounds_over", self.bounds_over)?;
        // A copy: the Bounds' parameters attribute is another object.
        let copy = py.import("copy")?.getattr("deepcopy")?;
        out.set_item("parameters", copy.call1((self.parameters,))?)?;
        out.set_item("nominal", self.nominal(py)?)?;
        match &t.bounds {
            Some(b) => {
                out.set_item("objective", self.interval(py, &b.objective, At::Vertex)?)?;
                out.set_item("contacts", self.contacts(py, b, At::Vertex)?)?;
            }
            None => {
                out.set_item("objective", py.None())?;
                out.set_item("contacts", py.None())?;
            }
        }
        out.set_item("infeasible", self.notes(py, &t.infeasible_points, true)?)?;
        out.set_item("unconverged", self.notes(py, &t.failed_points, true)?)?;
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
        out.set_item("work", work)?;
        if let Some(f) = &t.face_bounds {
            let face = PyDict::new(py);
            face.set_item("objective_slack", "1e-7 max(1, |p*|)")?;
            face.set_item("contacts", self.contacts(py, f, At::Vertex)?)?;
            out.set_item("face", face)?;
        }
        if r.options.samples > 0 {
            let st = &r.sample;
            let s = PyDict::new(py);
            s.set_item("count", r.options.samples)?;
            s.set_item("seed", r.options.seed)?;
            s.set_item("optimal", st.optimal)?;
            s.set_item("infeasible", st.infeasible)?;
            s.set_item("unconverged", st.failed)?;
            s.set_item(
                "infeasible_samples",
                self.notes(py, &st.infeasible_points, false)?,
            )?;
            s.set_item(
                "unconverged_samples",
                self.notes(py, &st.failed_points, false)?,
            )?;
            s.set_item(
                "tolerance",
                format!("{SAMPLE_TOLERANCE:e} (1 + largest force)"),
            )?;
            match &st.bounds {
                Some(b) => {
                    let d = PyDict::new(py);
                    d.set_item("objective", self.interval(py, &b.objective, At::Sample)?)?;
                    d.set_item("contacts", self.contacts(py, b, At::Sample)?)?;
                    s.set_item("bounds", d)?;
                }
                None => s.set_item("bounds", py.None())?,
            }
            if let (Some(vb), Some(sb)) = (&t.bounds, &st.bounds) {
                s.set_item(
                    "beyond_vertex_bounds",
                    self.exceed(py, &exceedances(vb, sb))?,
                )?;
                let w = widened(vb, sb);
                let wd = PyDict::new(py);
                let o = PyDict::new(py);
                o.set_item("lower", w.objective.lower.value)?;
                o.set_item("upper", w.objective.upper.value)?;
                wd.set_item("objective", o)?;
                let contacts = PyList::empty(py);
                for range in &self.ctx.ranges {
                    let row = PyList::empty(py);
                    for iv in &w.components[range.clone()] {
                        let x = PyDict::new(py);
                        x.set_item("lower", iv.lower.value)?;
                        x.set_item("upper", iv.upper.value)?;
                        row.append(x)?;
                    }
                    contacts.append(row)?;
                }
                wd.set_item("contacts", contacts)?;
                s.set_item("widened", wd)?;
            }
            if let (Some(vf), Some(sf)) = (&t.face_bounds, &st.face_bounds) {
                s.set_item(
                    "beyond_vertex_face_bounds",
                    self.exceed(py, &exceedances(vf, sf))?,
                )?;
            }
            out.set_item("samples", s)?;
        }
        Ok(out)
    }
}
