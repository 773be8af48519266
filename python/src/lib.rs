//! `grasp._grasp`: the native part of the Python package `grasp` (python/grasp/__init__.py
//! re-exports it).
//!
//! The binding holds no math. A `grasp.Grasp` (`grasp::PyGrasp`) wraps the TOML spec struct
//! `grasp_model::Spec` and is validated by the code the CLI runs (`Spec` deserialisation,
//! `grasp_model::sweep::sweep_parameters`, `Grasp::from_spec`); `solve` calls
//! `FormulationChoice::solve` as `grasp solve` does, `bounds` calls `uncertainty::run_on` as
//! `grasp bounds` does, and `grasp.Solver` (`solver::PySolver`) keeps one
//! `grasp_model::GraspSolver`. Every solve runs with the GIL released. Bad input raises `grasp.SpecError` (a `ValueError`);
//! an infeasible or rank-deficient grasp and a solver that did not converge are statuses of
//! the result, not exceptions.

mod bounds;
mod bounds_dict;
mod convert;
mod grasp;
mod solution;
mod solver;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use uncertainty::FormulationChoice;

pyo3::create_exception!(
    _grasp,
    SpecError,
    PyValueError,
    "Bad grasp input: a spec that does not parse or validate, or arrays of the wrong shape. \
     The message is the one the grasp CLI prints (with the file name, and the TOML parser's \
     line and column where there are any); the attributes path, line and column hold them \
     (None when unknown)."
);

/// The loosest tolerance accepted (the CLI's `--tol` limit).
const MAX_TOL: f64 = 1e-5;

/// Interior-point settings with `tol` as the gap and residual tolerance, as the CLI's
/// `--tol` sets them.
pub(crate) fn settings(tol: f64, max_iter: Option<usize>) -> PyResult<ipm::Settings> {
    if !(tol > 0.0 && tol <= MAX_TOL) {
        return Err(PyValueError::new_err(format!(
            "invalid tol {tol}: must be > 0 and <= {MAX_TOL:e} (a looser tolerance would not \
             give an answer worth reporting)"
        )));
    }
    let mut st = ipm::Settings {
        tol_gap_rel: tol,
        tol_gap_abs: tol,
        tol_feas: tol,
        ..ipm::Settings::default()
    };
    if let Some(m) = max_iter {
        st.max_iter = m;
    }
    st.validate()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(st)
}

/// `"auto"`, `"reduced"`, `"full-space"` (or `"full_space"`), `"structured"`.
pub(crate) fn formulation(name: &str) -> PyResult<FormulationChoice> {
    match name {
        "auto" => Ok(FormulationChoice::Auto),
        "reduced" => Ok(FormulationChoice::Reduced),
        "full-space" | "full_space" => Ok(FormulationChoice::FullSpace),
        "structured" => Ok(FormulationChoice::Structured),
        other => Err(PyValueError::new_err(format!(
            "formulation {other:?}: expected \"auto\", \"reduced\", \"full-space\" or \"structured\""
        ))),
    }
}

/// `"auto"`, `"on"`, `"off"` (or `True`, `False`).
pub(crate) fn warm_start(value: &Bound<'_, PyAny>) -> PyResult<uncertainty::WarmStart> {
    use uncertainty::WarmStart;
    if let Ok(b) = value.extract::<bool>() {
        return Ok(if b { WarmStart::On } else { WarmStart::Off });
    }
    match value.extract::<String>().as_deref() {
        Ok("auto") => Ok(WarmStart::Auto),
        Ok("on") => Ok(WarmStart::On),
        Ok("off") => Ok(WarmStart::Off),
        _ => Err(PyValueError::new_err(format!(
            "warm_start {value}: expected \"auto\", \"on\", \"off\", True or False"
        ))),
    }
}

/// The native module.
#[pymodule]
fn _grasp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SpecError", m.py().get_type::<SpecError>())?;
    m.add("GRASP_TOL", grasp::GRASP_TOL)?;
    m.add("BOUNDS_TOL", bounds::BOUNDS_TOL)?;
    m.add_class::<grasp::PyGrasp>()?;
    m.add_class::<solution::PySolution>()?;
    m.add_class::<solver::PySolver>()?;
    m.add_class::<bounds::PyBounds>()?;
    m.add_function(wrap_pyfunction!(grasp::solve, m)?)?;
    m.add_function(wrap_pyfunction!(bounds::bounds, m)?)?;
    Ok(())
}
