//! Binding of batch planning (`plan_many`, rayon) and of output verification.

use crate::{matrix, parse_norm, plan_options, plan_result, to_py, vector, PyBSpline};
use knotshift_core as core;
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Plans every path in parallel; returns, in input order, each path's `_core.plan` tuple or the
/// exception its path raised.
#[pyfunction]
#[pyo3(signature = (paths, vmax, amax, eta, eps, remove_knots, tolerance, norm, max_sweeps, method, jmax = None, exact_velocity = false, decimate = true, multistart = false))]
#[allow(clippy::too_many_arguments)]
fn plan_many(
    py: Python<'_>,
    paths: Vec<PyReadonlyArray2<'_, f64>>,
    vmax: PyReadonlyArray1<'_, f64>,
    amax: PyReadonlyArray1<'_, f64>,
    eta: f64,
    eps: f64,
    remove_knots: bool,
    tolerance: Option<f64>,
    norm: &str,
    max_sweeps: usize,
    method: &str,
    jmax: Option<PyReadonlyArray1<'_, f64>>,
    exact_velocity: bool,
    decimate: bool,
    multistart: bool,
) -> PyResult<Vec<Py<PyAny>>> {
    let norm = parse_norm(norm)?;
    let opts = plan_options(
        eta,
        eps,
        remove_knots,
        tolerance,
        max_sweeps,
        method,
        jmax.as_ref(),
        exact_velocity,
        decimate,
        multistart,
    )?;
    let owned: Vec<(Vec<f64>, usize)> = paths.iter().map(matrix).collect();
    let (vmax, amax) = (vector(&vmax), vector(&amax));
    // Options shared by every path are checked once, up front.
    opts.validate().map_err(to_py)?;
    let jlen = opts.jmax.as_ref().map_or(0, Vec::len);
    let dim = vmax.len().max(amax.len()).max(jlen).max(1);
    core::Limits::with_jerk(
        &vmax,
        &amax,
        opts.jmax.as_deref(),
        norm,
        if norm == core::Norm::Axis { dim } else { 1 },
    )
    .map_err(to_py)?;
    let results = py.detach(|| core::plan_many(&owned, &vmax, &amax, norm, &opts));
    results
        .into_iter()
        .map(|r| match r {
            Ok(p) => Ok(plan_result(py, p)?.into_pyobject(py)?.into_any().unbind()),
            Err(e) => Ok(to_py(e).into_value(py).into_any()),
        })
        .collect()
}

/// Re-checks a cubic motion (see `knotshift_core::verify`); returns the report as a dict.
#[pyfunction]
#[pyo3(signature = (spline, vmax, amax, norm, eta = None, jmax = None))]
fn verify<'py>(
    py: Python<'py>,
    spline: PyRef<'_, PyBSpline>,
    vmax: PyReadonlyArray1<'_, f64>,
    amax: PyReadonlyArray1<'_, f64>,
    norm: &str,
    eta: Option<f64>,
    jmax: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let norm = parse_norm(norm)?;
    if let Some(eta) = eta {
        core::verify::check_eta(eta).map_err(to_py)?;
    }
    let jmax = jmax.as_ref().map(vector);
    let limits = core::Limits::with_jerk(
        &vector(&vmax),
        &vector(&amax),
        jmax.as_deref(),
        norm,
        spline.inner.dim(),
    )
    .map_err(to_py)?;
    let inner = &spline.inner;
    let r = py.detach(|| core::verify::verify(inner, &limits, eta));
    let d = PyDict::new(py);
    d.set_item("ok", r.ok)?;
    d.set_item("velocity_ratio", r.velocity_ratio)?;
    d.set_item("acceleration_ratio", r.acceleration_ratio)?;
    d.set_item("jerk_ratio", r.jerk_ratio)?;
    d.set_item("rest_residual", r.rest_residual)?;
    d.set_item("min_interval", r.min_interval)?;
    d.set_item("finite", r.finite)?;
    d.set_item("problems", r.problems)?;
    Ok(d)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan_many, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    Ok(())
}
