//! `grasp.Grasp` (a validated spec and the grasp it describes) and `grasp.solve`.

use std::path::PathBuf;
use std::sync::Arc;

use grasp_model::spec::{Spec, UncertainParameter};
use grasp_model::{Grasp, SpecError as ModelSpecError};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use toml::Value;

use crate::SpecError;
use crate::convert::{float_array, per_contact, quoted, spec_error, to_toml, vec_value};
use crate::solution::{Labels, PySolution};

/// The default tolerance of `solve`, the CLI's `grasp solve` default (src/main.rs).
pub(crate) const GRASP_TOL: f64 = 1e-11;

/// A `grasp.SpecError` for `e`, the message prefixed with `label` (the file name) as the CLI
/// prints it; for a TOML error the attributes `line` and `column` (1-based) are those of the
/// error's position in `text`.
pub(crate) fn spec_err(
    py: Python<'_>,
    label: Option<&str>,
    text: Option<&str>,
    e: &ModelSpecError,
) -> PyErr {
    let message = match label {
        Some(l) => format!("{l}: {e}"),
        None => e.to_string(),
    };
    let (line, column) = match (e, text) {
        (ModelSpecError::Toml(te), Some(text)) => match te.span() {
            Some(span) => {
                let mut start = span.start.min(text.len());
                while !text.is_char_boundary(start) {
                    start -= 1;
                }
                let before = &text[..start];
                let line = before.matches('\n').count() + 1;
                let line_start = before.rfind('\n').map_or(0, |i| i + 1);
                let column = before[line_start..].chars().count() + 1;
                (Some(line), Some(column))
            }
            None => (None, None),
        },
        _ => (None, None),
    };
    spec_error_at(py, message, label, line, column)
}

/// A `grasp.SpecError` with `message` (its trailing newline dropped) and the attributes
/// `path`, `line` and `column`.
pub(crate) fn spec_error_at(
    py: Python<'_>,
    message: String,
    path: Option<&str>,
    line: Option<usize>,
    column: Option<usize>,
) -> PyErr {
    let err = SpecError::new_err(message.trim_end().to_string());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail short of memory.
    let _ = value.setattr("path", path);
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", column);
    err
}

/// A grasp: contacts, friction model, external wrench and any uncertain parameters, as a
/// grasp spec (docs/interface.md §1) gives them, validated as the grasp CLI validates a
/// spec (bad input raises SpecError; the spec's warnings are UserWarnings and the warnings
/// attribute). Immutable; pickles as its TOML text.
///
/// Grasp.from_toml(path_or_text) reads a spec. Grasp(model, positions, normals, friction,
/// wrench, ...) builds one from arrays: positions and normals of shape (m, 3), friction a
/// float or (m,), wrench (6,) = [force; torque] (the external wrench on the object, the
/// spec's [wrench]), tangents (m, 2, 3), torsion a float or (m,) (soft models), weights a
/// float or (m,), names m strings, models m model names (a contact's own friction model,
/// None for the hand's), max_normal and min_normal a float or (m,) (limits on the normal
/// forces, NaN for none; NaN in torsion: a point contact of a mixed hand); friction_law "thesis" or "coulomb"; contacts a list of m dicts of
/// further [[contact]] keys (any key of the spec, overriding the arrays, e.g. tilt), or,
/// without positions and normals, the whole [[contact]] tables; uncertain a list of dicts
/// like the [[uncertain]] tables; defaults a dict like [defaults].
//
// Inside: the spec as `grasp_model::Spec` (the TOML schema), its resolved uncertain
// intervals and the validated `grasp_model::Grasp` at the nominal values.
#[pyclass(name = "Grasp", module = "grasp", frozen)]
pub struct PyGrasp {
    pub(crate) spec: Spec,
    pub(crate) params: Vec<UncertainParameter>,
    pub(crate) grasp: Grasp,
    pub(crate) labels: Arc<Labels>,
    /// The file it was read from, for messages.
    pub(crate) label: Option<String>,
    /// The spec's warnings (`Spec::warnings`, those the CLI prints on stderr).
    pub(crate) warnings: Vec<String>,
}

impl PyGrasp {
    /// Validates `spec` with the CLI's code: the spec without `[[uncertain]]` validates and
    /// builds, and every `[[uncertain]]` entry resolves (any number of them, as for
    /// `grasp bounds`).
    pub(crate) fn from_spec(spec: Spec, label: Option<String>) -> Result<PyGrasp, ModelSpecError> {
        let params = grasp_model::sweep::sweep_parameters(&spec)?;
        let mut base = spec.clone();
        base.uncertain.clear();
        let grasp = Grasp::from_spec(&base)?;
        let labels = Labels::of(&grasp);
        let warnings = spec.warnings();
        Ok(PyGrasp {
            spec,
            params,
            grasp,
            labels,
            label,
            warnings,
        })
    }

    /// Emits each of the spec's warnings as a Python `UserWarning`, prefixed with the file
    /// name as the CLI prints them.
    fn warn(&self, py: Python<'_>) -> PyResult<()> {
        if self.warnings.is_empty() {
            return Ok(());
        }
        let warn = py.import("warnings")?.getattr("warn")?;
        for w in &self.warnings {
            let message = match &self.label {
                Some(l) => format!("{l}: {w}"),
                None => w.clone(),
            };
            warn.call1((message, py.get_type::<pyo3::exceptions::PyUserWarning>(), 2))?;
        }
        Ok(())
    }

    fn m(&self) -> usize {
        self.grasp.contacts.len()
    }

    /// Contact `i`'s coefficient `v` (the model's) as the spec gives it: the square root of
    /// a soft-elliptic contact's under the Coulomb law (`FrictionLaw::coefficient` squares
    /// it), else `v`.
    fn as_given(&self, i: usize, v: f64) -> f64 {
        let law = self.grasp.friction_law;
        if law.coefficient(self.grasp.contact_model(i), 2.0) == 4.0 {
            v.sqrt()
        } else {
            v
        }
    }

    /// A per-contact optional limit as an (m,) array, NaN where a contact has none; `None`
    /// when no contact has one.
    fn limits<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&grasp_model::Contact) -> Option<f64>,
    ) -> Option<Bound<'py, PyArray1<f64>>> {
        let v: Vec<Option<f64>> = self.grasp.contacts.iter().map(f).collect();
        v.iter()
            .any(Option::is_some)
            .then(|| PyArray1::from_vec(py, v.iter().map(|x| x.unwrap_or(f64::NAN)).collect()))
    }

    fn rows<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&grasp_model::Contact) -> [f64; 3],
    ) -> Bound<'py, PyArray2<f64>> {
        let data: Vec<f64> = self.grasp.contacts.iter().flat_map(f).collect();
        reshape2(py, data, self.m(), 3)
    }
}

/// A flat row-major vector as an `(rows, cols)` array.
pub(crate) fn reshape2(
    py: Python<'_>,
    data: Vec<f64>,
    rows: usize,
    cols: usize,
) -> Bound<'_, PyArray2<f64>> {
    PyArray1::from_vec(py, data)
        .reshape([rows, cols])
        .expect("the length is rows * cols")
}

/// The spec table `table[key] = value` unless `value` is `None`.
fn put(table: &mut toml::Table, key: &str, value: Option<Value>) {
    if let Some(v) = value {
        table.insert(key.to_string(), v);
    }
}

/// The per-contact arrays of the constructor besides positions and normals.
#[derive(Clone, Copy)]
struct ContactArrays<'a, 'py> {
    friction: Option<&'a Bound<'py, PyAny>>,
    tangents: Option<&'a Bound<'py, PyAny>>,
    torsion: Option<&'a Bound<'py, PyAny>>,
    weights: Option<&'a Bound<'py, PyAny>>,
    names: Option<&'a Bound<'py, PyAny>>,
    models: Option<&'a Bound<'py, PyAny>>,
    max_normal: Option<&'a Bound<'py, PyAny>>,
    min_normal: Option<&'a Bound<'py, PyAny>>,
}

impl<'a, 'py> ContactArrays<'a, 'py> {
    /// The arrays given (not `None`), by argument name.
    fn given(&self) -> Vec<(&'static str, &'a Bound<'py, PyAny>)> {
        [
            ("friction", self.friction),
            ("tangents", self.tangents),
            ("torsion", self.torsion),
            ("weights", self.weights),
            ("names", self.names),
            ("models", self.models),
            ("max_normal", self.max_normal),
            ("min_normal", self.min_normal),
        ]
        .into_iter()
        .filter_map(|(k, o)| o.filter(|o| !o.is_none()).map(|o| (k, o)))
        .collect()
    }
}

/// `m` strings (or `None`s, for no value) from `obj`, named `key` in errors.
fn strings(obj: &Bound<'_, PyAny>, key: &str, m: usize) -> PyResult<Vec<Option<String>>> {
    if obj.is_instance_of::<PyString>() {
        return Err(spec_error(format!("{key}: a list of strings is expected")));
    }
    let v: Vec<Option<String>> = obj
        .extract()
        .map_err(|_| spec_error(format!("{key}: a list of strings is expected")))?;
    if v.len() != m {
        return Err(spec_error(format!(
            "{key}: {} entries for {m} contacts",
            v.len()
        )));
    }
    Ok(v)
}

/// The `[[contact]]` tables of the constructor's arrays (`m` contacts).
fn contact_tables(
    positions: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    arrays: ContactArrays<'_, '_>,
) -> PyResult<Vec<toml::Table>> {
    let ContactArrays {
        friction,
        tangents,
        torsion,
        weights,
        names,
        models,
        max_normal,
        min_normal,
    } = arrays;
    let (p, dims) = float_array(positions, "positions", &[None, Some(3)])?;
    let m = dims[0];
    let (n, _) = float_array(normals, "normals", &[Some(m), Some(3)])?;
    let t = match tangents {
        Some(t) if !t.is_none() => {
            Some(float_array(t, "tangents", &[Some(m), Some(2), Some(3)])?.0)
        }
        _ => None,
    };
    let opt = |o: Option<&Bound<'_, PyAny>>, name: &str| -> PyResult<Option<Vec<f64>>> {
        match o {
            Some(o) if !o.is_none() => per_contact(o, name, m).map(Some),
            _ => Ok(None),
        }
    };
    let mu = opt(friction, "friction")?;
    let mu_t = opt(torsion, "torsion")?;
    let w = opt(weights, "weights")?;
    let max_n = opt(max_normal, "max_normal")?;
    let min_n = opt(min_normal, "min_normal")?;
    let names: Option<Vec<String>> = match names {
        Some(o) if !o.is_none() => {
            let v: Vec<String> = o
                .extract()
                .map_err(|_| spec_error("names: a list of strings is expected"))?;
            if v.len() != m {
                return Err(spec_error(format!(
                    "names: {} names for {m} contacts",
                    v.len()
                )));
            }
            Some(v)
        }
        _ => None,
    };
    let models = match models {
        Some(o) if !o.is_none() => Some(strings(o, "models", m)?),
        _ => None,
    };
    // NaN: no value for that contact (no limit; no torsion for a point contact).
    let limit = |v: &Option<Vec<f64>>, i: usize| {
        v.as_ref()
            .map(|v| v[i])
            .filter(|x| !x.is_nan())
            .map(Value::Float)
    };
    let mut out = Vec::with_capacity(m);
    for i in 0..m {
        let mut c = toml::Table::new();
        put(
            &mut c,
            "name",
            names.as_ref().map(|v| Value::String(v[i].clone())),
        );
        put(&mut c, "position", Some(vec_value(&p[3 * i..3 * i + 3])));
        put(&mut c, "normal", Some(vec_value(&n[3 * i..3 * i + 3])));
        put(
            &mut c,
            "tangents",
            t.as_ref().map(|t| {
                Value::Array(vec![
                    vec_value(&t[6 * i..6 * i + 3]),
                    vec_value(&t[6 * i + 3..6 * i + 6]),
                ])
            }),
        );
        put(&mut c, "friction", mu.as_ref().map(|v| Value::Float(v[i])));
        put(&mut c, "torsion", limit(&mu_t, i));
        put(&mut c, "weight", w.as_ref().map(|v| Value::Float(v[i])));
        put(
            &mut c,
            "model",
            models
                .as_ref()
                .and_then(|v| v[i].clone())
                .map(Value::String),
        );
        put(&mut c, "max_normal", limit(&max_n, i));
        put(&mut c, "min_normal", limit(&min_n, i));
        out.push(c);
    }
    Ok(out)
}

/// A list of dicts (or `None`) as TOML tables, named `key[i]` in errors.
fn tables(obj: Option<&Bound<'_, PyAny>>, key: &str) -> PyResult<Option<Vec<toml::Table>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if obj.is_instance_of::<PyDict>() || obj.is_instance_of::<PyString>() {
        return Err(spec_error(format!("{key}: a list of dicts is expected")));
    }
    let mut out = Vec::new();
    for (i, item) in obj
        .try_iter()
        .map_err(|_| spec_error(format!("{key}: a list of dicts is expected")))?
        .enumerate()
    {
        match to_toml(&item?, &format!("{key}[{i}]"))? {
            Some(Value::Table(t)) => out.push(t),
            _ => return Err(spec_error(format!("{key}[{i}]: a dict is expected"))),
        }
    }
    Ok(Some(out))
}

/// Reads `source`: a path (a `PathLike`, or a string naming a file or ending in `.toml`)
/// or TOML text. Returns the text and the label for messages.
fn read_source(source: &Bound<'_, PyAny>) -> PyResult<(String, Option<String>)> {
    let path: Option<PathBuf> = if let Ok(s) = source.cast::<PyString>() {
        let s: String = s.extract()?;
        let p = PathBuf::from(&s);
        (!s.contains('\n') && (s.ends_with(".toml") || p.is_file())).then_some(p)
    } else if let Ok(p) = source.extract::<PathBuf>() {
        Some(p)
    } else {
        return Err(spec_error(
            "from_toml: a path (str or os.PathLike) or TOML text (str) is expected",
        ));
    };
    let Some(path) = path else {
        return Ok((source.extract()?, None));
    };
    let label = path.display().to_string();
    let bytes = std::fs::read(&path).map_err(|e| {
        let message = format!("{label}: cannot read: {e}");
        match e.kind() {
            std::io::ErrorKind::NotFound => pyo3::exceptions::PyFileNotFoundError::new_err(message),
            _ => PyOSError::new_err(message),
        }
    })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let message = format!(
            "{label}: not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to()
        );
        spec_error_at(source.py(), message, Some(&label), None, None)
    })?;
    Ok((text, Some(label)))
}

#[pymethods]
impl PyGrasp {
    /// The grasp of the arrays and dicts (the class documentation).
    #[new]
    #[pyo3(signature = (model, positions=None, normals=None, friction=None, wrench=None, *,
        tangents=None, torsion=None, weights=None, names=None, models=None, max_normal=None,
        min_normal=None, margin=0.0, name=None, torsion_axis=None, friction_law=None,
        uncertain=None, defaults=None, contacts=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        model: &Bound<'_, PyAny>,
        positions: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
        friction: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
        tangents: Option<&Bound<'_, PyAny>>,
        torsion: Option<&Bound<'_, PyAny>>,
        weights: Option<&Bound<'_, PyAny>>,
        names: Option<&Bound<'_, PyAny>>,
        models: Option<&Bound<'_, PyAny>>,
        max_normal: Option<&Bound<'_, PyAny>>,
        min_normal: Option<&Bound<'_, PyAny>>,
        margin: f64,
        name: Option<&Bound<'_, PyAny>>,
        torsion_axis: Option<&Bound<'_, PyAny>>,
        friction_law: Option<&Bound<'_, PyAny>>,
        uncertain: Option<&Bound<'_, PyAny>>,
        defaults: Option<&Bound<'_, PyAny>>,
        contacts: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyGrasp> {
        let positions = positions.filter(|o| !o.is_none());
        let normals = normals.filter(|o| !o.is_none());
        let extra = tables(contacts, "contacts")?;
        let arrays = ContactArrays {
            friction,
            tangents,
            torsion,
            weights,
            names,
            models,
            max_normal,
            min_normal,
        };
        let mut cs = match (positions, normals) {
            (Some(p), Some(n)) => contact_tables(p, n, arrays)?,
            (None, None) => {
                if let Some((key, _)) = arrays.given().first() {
                    return Err(spec_error(format!(
                        "{key} needs positions and normals (or give it in the contacts dicts)"
                    )));
                }
                Vec::new()
            }
            _ => {
                return Err(spec_error(
                    "positions and normals go together: give both, or neither and the contacts as dicts",
                ));
            }
        };
        if let Some(extra) = extra {
            if cs.is_empty() {
                cs = extra;
            } else if extra.len() != cs.len() {
                return Err(spec_error(format!(
                    "contacts: {} dicts for {} contacts (positions has {} rows)",
                    extra.len(),
                    cs.len(),
                    cs.len()
                )));
            } else {
                for (c, e) in cs.iter_mut().zip(extra) {
                    c.extend(e);
                }
            }
        }
        let mut spec = toml::Table::new();
        put(
            &mut spec,
            "name",
            name.map(|n| to_toml(n, "name")).transpose()?.flatten(),
        );
        put(&mut spec, "model", to_toml(model, "model")?);
        if margin != 0.0 {
            spec.insert("margin".into(), Value::Float(margin));
        }
        put(
            &mut spec,
            "torsion_axis",
            torsion_axis
                .map(|t| to_toml(t, "torsion_axis"))
                .transpose()?
                .flatten(),
        );
        put(
            &mut spec,
            "friction_law",
            friction_law
                .map(|t| to_toml(t, "friction_law"))
                .transpose()?
                .flatten(),
        );
        let mut w = toml::Table::new();
        if let Some(wr) = wrench.filter(|o| !o.is_none()) {
            let (v, _) = float_array(wr, "wrench", &[Some(6)])?;
            w.insert("force".into(), vec_value(&v[..3]));
            w.insert("torque".into(), vec_value(&v[3..]));
        }
        spec.insert("wrench".into(), Value::Table(w));
        put(
            &mut spec,
            "defaults",
            defaults
                .map(|d| to_toml(d, "defaults"))
                .transpose()?
                .flatten(),
        );
        spec.insert(
            "contact".into(),
            Value::Array(cs.into_iter().map(Value::Table).collect()),
        );
        if let Some(u) = tables(uncertain, "uncertain")? {
            spec.insert(
                "uncertain".into(),
                Value::Array(u.into_iter().map(Value::Table).collect()),
            );
        }
        let spec: Spec = spec
            .try_into()
            .map_err(|e: toml::de::Error| spec_error(e.message().to_string()))?;
        let g = PyGrasp::from_spec(spec, None).map_err(|e| spec_err(py, None, None, &e))?;
        g.warn(py)?;
        Ok(g)
    }

    /// Grasp.from_toml(path_or_text): a grasp from a spec file (a path: os.PathLike, or a
    /// string naming an existing file or ending in .toml) or from TOML text. The spec is
    /// docs/interface.md §1's; errors are SpecError with the CLI's message (file, line and
    /// column), a missing file FileNotFoundError.
    #[staticmethod]
    fn from_toml(py: Python<'_>, source: &Bound<'_, PyAny>) -> PyResult<PyGrasp> {
        let (text, label) = read_source(source)?;
        let spec: Spec = toml::from_str(&text)
            .map_err(|e| spec_err(py, label.as_deref(), Some(&text), &ModelSpecError::Toml(e)))?;
        let g = PyGrasp::from_spec(spec, label.clone())
            .map_err(|e| spec_err(py, label.as_deref(), None, &e))?;
        g.warn(py)?;
        Ok(g)
    }

    /// The spec as TOML text (Grasp.from_toml of it gives an equal grasp).
    fn to_toml(&self) -> PyResult<String> {
        self.spec
            .to_toml()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot write the spec as TOML: {e}")))
    }

    /// The display name ("" when the spec gives none).
    #[getter]
    fn name(&self) -> &str {
        &self.grasp.name
    }

    /// The hand's friction model: "point-pyramid", "point-cone", "soft-linear" or
    /// "soft-elliptic" (that of every contact without a model of its own).
    #[getter]
    fn model(&self) -> &'static str {
        self.grasp.model.as_str()
    }

    /// Each contact's friction model (the hand's unless the contact gives its own), m
    /// strings.
    #[getter]
    fn models(&self) -> Vec<&'static str> {
        (0..self.m())
            .map(|i| self.grasp.contact_model(i).as_str())
            .collect()
    }

    /// How friction and torsion of soft-elliptic contacts are read: "thesis" or "coulomb".
    #[getter]
    fn friction_law(&self) -> &'static str {
        self.grasp.friction_law.as_str()
    }

    /// Upper limits on the normal forces, shape (m,), NaN for a contact without one; None
    /// when no contact has one.
    #[getter]
    fn max_normal<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.limits(py, |c| c.max_normal)
    }

    /// Lower limits on the normal forces, shape (m,), NaN for a contact without one; None
    /// when no contact has one.
    #[getter]
    fn min_normal<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.limits(py, |c| c.min_normal)
    }

    /// The spec's warnings (those `grasp solve` prints on stderr; each is also emitted as a
    /// UserWarning when the grasp is made).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The number of contacts m.
    #[getter]
    fn num_contacts(&self) -> usize {
        self.m()
    }

    fn __len__(&self) -> usize {
        self.m()
    }

    /// Force components per contact k: 3 (point models) or 4 (some contact a soft finger,
    /// torsion last; in a hand of mixed models a point contact's row has NaN there).
    #[getter]
    fn components_per_contact(&self) -> usize {
        self.grasp.components_per_contact()
    }

    /// The names of the k components, in the order of a force row.
    #[getter]
    fn component_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, component_names(self.grasp.components_per_contact()))
    }

    /// The contacts' names.
    #[getter]
    fn contact_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.labels.contacts.iter())
    }

    /// The external wrench [force; torque], shape (6,).
    #[getter]
    fn wrench<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.grasp.wrench)
    }

    /// Contact positions, shape (m, 3).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, |c| c.position)
    }

    /// Inward unit normals, shape (m, 3).
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, |c| c.normal)
    }

    /// The tangents [t1, t2] of each contact (given, or the defaults), shape (m, 2, 3).
    #[getter]
    fn tangents<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let data: Vec<f64> = self
            .grasp
            .contacts
            .iter()
            .flat_map(|c| c.t1.into_iter().chain(c.t2))
            .collect();
        PyArray1::from_vec(py, data)
            .reshape([self.m(), 2, 3])
            .expect("the length is m * 6")
    }

    /// Friction coefficients, shape (m,), as the spec gives them (with friction_law =
    /// "coulomb" a soft-elliptic contact's Coulomb coefficient, whose square the model uses).
    #[getter]
    fn friction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = (0..self.m())
            .map(|i| self.as_given(i, self.grasp.contacts[i].mu))
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// Torsional coefficients, shape (m,), as the spec gives them (as friction; NaN for a
    /// point contact of a hand of mixed models), or None when no contact is a soft finger.
    #[getter]
    fn torsion<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        if !self.grasp.has_soft() {
            return None;
        }
        let v: Vec<f64> = (0..self.m())
            .map(|i| {
                let c = &self.grasp.contacts[i];
                c.mu_t
                    .filter(|_| self.grasp.contact_model(i).is_soft())
                    .map_or(f64::NAN, |t| self.as_given(i, t))
            })
            .collect();
        Some(PyArray1::from_vec(py, v))
    }

    /// Objective weights, shape (m,).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.grasp.contacts.iter().map(|c| c.weight).collect();
        PyArray1::from_vec(py, v)
    }

    /// The margin eps (0 without one).
    #[getter]
    fn margin(&self) -> f64 {
        self.grasp.margin
    }

    /// The torsion-axis convention: "inward" or "outward".
    #[getter]
    fn torsion_axis(&self) -> &'static str {
        match self.grasp.torsion_axis {
            grasp_model::TorsionAxis::Inward => "inward",
            grasp_model::TorsionAxis::Outward => "outward",
        }
    }

    /// The [[uncertain]] entries as dicts: parameter, the interval form as given
    /// (relative, absolute or interval), and the resolved lower and upper ends.
    #[getter]
    fn uncertain<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for (u, p) in self.spec.uncertain.iter().zip(&self.params) {
            let d = PyDict::new(py);
            d.set_item("parameter", &u.parameter)?;
            if let Some(s) = u.relative {
                d.set_item("relative", s)?;
            }
            if let Some(a) = u.absolute {
                d.set_item("absolute", a)?;
            }
            if let Some(i) = u.interval {
                d.set_item("interval", i.to_vec())?;
            }
            d.set_item("lower", p.lower)?;
            d.set_item("upper", p.upper)?;
            list.append(d)?;
        }
        Ok(list)
    }

    fn __repr__(&self) -> String {
        format!(
            "Grasp(model={}, contacts={}, name={})",
            quoted(self.grasp.model.as_str()),
            self.m(),
            quoted(&self.grasp.name)
        )
    }

    /// Pickles as its TOML text.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_toml = slf.get_type().getattr("from_toml")?;
        let mut text = slf.get().to_toml()?;
        // A one-line text would be taken for a file name only if it ended in .toml.
        text.push('\n');
        Ok((from_toml, (text,)))
    }
}

/// The component names of a force row of `k` components.
pub(crate) fn component_names(k: usize) -> &'static [&'static str] {
    if k == 4 {
        &["normal", "tangent 1", "tangent 2", "torsion"]
    } else {
        &["normal", "tangent 1", "tangent 2"]
    }
}

/// solve(grasp, tol=1e-11, formulation="auto", max_iter=None) -> Solution
///
/// The optimal contact forces of a grasp, as `grasp solve` computes them (the same default
/// tolerance; formulation "auto" picks one and falls back to the others when it does not
/// converge). Infeasible and rank-deficient grasps and a solver that does not converge are
/// statuses of the Solution. Runs with the GIL released.
#[pyfunction]
#[pyo3(signature = (grasp, tol=GRASP_TOL, formulation="auto", max_iter=None),
    text_signature = "(grasp, tol=1e-11, formulation='auto', max_iter=None)")]
pub(crate) fn solve(
    py: Python<'_>,
    grasp: &Bound<'_, PyGrasp>,
    tol: f64,
    formulation: &str,
    max_iter: Option<usize>,
) -> PyResult<PySolution> {
    let st = crate::settings(tol, max_iter)?;
    let choice = crate::formulation(formulation)?;
    let g = grasp.get();
    py.detach(|| PySolution::build(&g.grasp, &st, &g.labels, choice.solve(&g.grasp, &st), None))
        .map_err(|e| spec_err(py, None, None, &e))
}
