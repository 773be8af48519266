//! Python values to TOML values and NumPy arrays to `f64` data, with `SpecError`s that name
//! the argument.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::Value;

/// A `SpecError` with `message` and no file position.
pub(crate) fn spec_error(message: impl Into<String>) -> PyErr {
    Python::attach(|py| crate::grasp::spec_error_at(py, message.into(), None, None, None))
}

/// A Python value as the TOML value of the spec key `key` (named in errors): `bool`, `int`,
/// `float`, `str`, `dict` (string keys), `list`/`tuple` and anything with `tolist()` (NumPy
/// arrays and scalars). `None` is no value: the key is left out.
pub(crate) fn to_toml(obj: &Bound<'_, PyAny>, key: &str) -> PyResult<Option<Value>> {
    if obj.is_none() {
        return Ok(None);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Some(Value::Boolean(obj.extract()?)));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(Some(match obj.extract::<i64>() {
            Ok(i) => Value::Integer(i),
            Err(_) => Value::Float(obj.extract::<f64>()?),
        }));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Some(Value::Float(obj.extract()?)));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Some(Value::String(s.extract::<String>()?)));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| spec_error(format!("{key}: the keys must be strings, not {k:?}")))?;
            if let Some(v) = to_toml(&v, &format!("{key}.{k}"))? {
                table.insert(k, v);
            }
        }
        return Ok(Some(Value::Table(table)));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, v) in obj.try_iter()?.enumerate() {
            let v = v?;
            match to_toml(&v, &format!("{key}[{i}]"))? {
                Some(v) => items.push(v),
                None => return Err(spec_error(format!("{key}[{i}]: None is not a value"))),
            }
        }
        return Ok(Some(Value::Array(items)));
    }
    if obj.hasattr("tolist")? {
        let list = obj.call_method0("tolist")?;
        if !list.is(obj) {
            return to_toml(&list, key);
        }
    }
    Err(spec_error(format!(
        "{key}: a {} cannot be a spec value (expected a number, string, bool, list, dict or array)",
        obj.get_type().name()?
    )))
}

/// `obj` as a float64 array of the given shape (`None`: any length in that axis), copied
/// row-major, and its shape. A NumPy float64 array is read directly; anything else goes
/// through `numpy.asarray(obj, dtype=float)`.
pub(crate) fn float_array(
    obj: &Bound<'_, PyAny>,
    name: &str,
    shape: &[Option<usize>],
) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let converted;
    let array = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a,
        Err(_) => {
            let np = obj.py().import("numpy")?;
            converted = np
                .getattr("asarray")?
                .call1((obj, np.getattr("float64")?))
                .map_err(|e| spec_error(format!("{name}: not an array of numbers: {e}")))?;
            converted
                .cast::<PyArrayDyn<f64>>()
                .map_err(|e| spec_error(format!("{name}: not an array of numbers: {e}")))?
        }
    };
    let dims = array.shape().to_vec();
    let fits = dims.len() == shape.len()
        && dims
            .iter()
            .zip(shape)
            .all(|(d, s)| s.is_none_or(|s| s == *d));
    if !fits {
        let want: Vec<String> = shape
            .iter()
            .map(|s| s.map_or("m".to_string(), |s| s.to_string()))
            .collect();
        return Err(spec_error(format!(
            "{name}: an array of shape ({}) is expected, not {:?}",
            want.join(", "),
            dims
        )));
    }
    // A contiguous array is copied as it is (no borrow bookkeeping: the copy is made here,
    // with the GIL held); any other through a read-only view.
    let data = match array.to_vec() {
        Ok(v) => v,
        Err(_) => array.readonly().as_array().iter().copied().collect(),
    };
    Ok((data, dims))
}

/// A scalar or one value per contact: `m` values.
pub(crate) fn per_contact(obj: &Bound<'_, PyAny>, name: &str, m: usize) -> PyResult<Vec<f64>> {
    if let Ok(v) = obj.extract::<f64>() {
        return Ok(vec![v; m]);
    }
    Ok(float_array(obj, name, &[Some(m)])?.0)
}

/// `[x, y, z]` as a TOML array.
pub(crate) fn vec_value(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| Value::Float(x)).collect())
}

/// `s` quoted as Python's `repr` quotes a plain string: `'...'`.
pub(crate) fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\\', "\\\\").replace('\'', "\\'"))
}
