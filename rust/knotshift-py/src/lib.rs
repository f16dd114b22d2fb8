//! PyO3 binding of `knotshift-core`: converts NumPy arrays to plain vectors and core errors to
//! Python exceptions, releases the GIL around core work, and does nothing else.

mod batch;
mod kinematics;
mod online;

use knotshift_core as core;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _core,
    KnotshiftError,
    PyValueError,
    "Base class of every error knotshift raises for bad input (a ValueError)."
);
create_exception!(
    _core,
    ShapeError,
    KnotshiftError,
    "Wrong rank, shape or length of an array, or too few points."
);
create_exception!(
    _core,
    NonFiniteError,
    KnotshiftError,
    "NaN or infinity in an input array."
);
create_exception!(
    _core,
    BoundError,
    KnotshiftError,
    "A velocity or acceleration bound that is not a positive finite number."
);
create_exception!(
    _core,
    ParameterError,
    KnotshiftError,
    "A scalar option (eta, eps, tolerance, norm, nu, dt, ...) out of range."
);
create_exception!(
    _core,
    KnotError,
    KnotshiftError,
    "A knot vector that is not valid for a clamped B-spline."
);
create_exception!(
    _core,
    DomainError,
    KnotshiftError,
    "An evaluation time that is NaN or outside the spline's domain."
);

pub(crate) fn to_py(e: core::KnotshiftError) -> PyErr {
    let msg = e.to_string();
    match e {
        core::KnotshiftError::Shape { .. } => ShapeError::new_err(msg),
        core::KnotshiftError::NonFinite { .. } => NonFiniteError::new_err(msg),
        core::KnotshiftError::Bound { .. } => BoundError::new_err(msg),
        core::KnotshiftError::Parameter { .. } => ParameterError::new_err(msg),
        core::KnotshiftError::Knot { .. } => KnotError::new_err(msg),
        core::KnotshiftError::Domain { .. } => DomainError::new_err(msg),
        core::KnotshiftError::Reach { .. } => kinematics::ReachError::new_err(msg),
    }
}

/// Copies a (possibly strided) 2-D array into a row-major vector; returns it and the column count.
pub(crate) fn matrix(a: &PyReadonlyArray2<'_, f64>) -> (Vec<f64>, usize) {
    let v = a.as_array();
    (v.iter().copied().collect(), v.ncols())
}

pub(crate) fn vector(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

pub(crate) fn rows<'py>(py: Python<'py>, data: Vec<f64>, cols: usize) -> Bound<'py, PyArray2<f64>> {
    let n = data.len().checked_div(cols).unwrap_or(0);
    numpy::ndarray::Array2::from_shape_vec((n, cols), data)
        .expect("row-major buffer of n * cols entries")
        .into_pyarray(py)
}

pub(crate) fn parse_norm(norm: &str) -> PyResult<core::Norm> {
    norm.parse::<core::Norm>().map_err(to_py)
}

pub(crate) fn parse_method(method: &str) -> PyResult<core::Method> {
    method.parse::<core::Method>().map_err(to_py)
}

/// The planner's options from the arguments `_core.plan` and `_core.plan_many` share.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_options(
    eta: f64,
    eps: f64,
    remove_knots: bool,
    tolerance: Option<f64>,
    max_sweeps: usize,
    method: &str,
    jmax: Option<&PyReadonlyArray1<'_, f64>>,
    exact_velocity: bool,
    decimate: bool,
    multistart: bool,
) -> PyResult<core::PlanOptions> {
    Ok(core::PlanOptions {
        eta,
        eps,
        remove_knots,
        tolerance,
        max_sweeps,
        method: parse_method(method)?,
        jmax: jmax.map(vector),
        exact_velocity,
        decimate,
        multistart,
        ..Default::default()
    })
}

/// A validated clamped B-spline owned by Rust.
#[pyclass(module = "knotshift._core", name = "BSpline", frozen)]
pub(crate) struct PyBSpline {
    pub(crate) inner: core::BSpline,
}

#[pymethods]
impl PyBSpline {
    #[new]
    #[pyo3(signature = (knots, control_points, degree = 3))]
    fn new(
        knots: PyReadonlyArray1<'_, f64>,
        control_points: PyReadonlyArray2<'_, f64>,
        degree: usize,
    ) -> PyResult<Self> {
        let (cps, d) = matrix(&control_points);
        let inner = core::BSpline::new(degree, vector(&knots), cps, d).map_err(to_py)?;
        Ok(PyBSpline { inner })
    }

    #[getter]
    fn knots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.knots().to_vec().into_pyarray(py)
    }

    #[getter]
    fn control_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, self.inner.control_points().to_vec(), self.inner.dim())
    }

    #[getter]
    fn degree(&self) -> usize {
        self.inner.degree()
    }

    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// Evaluates the `nu`-th derivative at the times `t`; `hold` holds the end states outside
    /// the domain instead of raising.
    #[pyo3(signature = (t, nu = 0, hold = false))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'_, f64>,
        nu: usize,
        hold: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ts = vector(&t);
        let mode = if hold {
            core::OutOfDomain::Hold
        } else {
            core::OutOfDomain::Error
        };
        let inner = &self.inner;
        let out = py.detach(|| inner.evaluate(&ts, nu, mode)).map_err(to_py)?;
        Ok(rows(py, out, self.inner.dim()))
    }

    /// The paper's derivative control points x^(1), ..., x^(p) (see the Rust docs).
    fn derivative_control_points<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        let d = self.inner.dim();
        self.inner
            .derivative_control_points()
            .into_iter()
            .map(|m| rows(py, m, d))
            .collect()
    }

    fn greville<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.greville().into_pyarray(py)
    }

    /// Exact maximum of |x^(nu)| over the domain, per axis or Euclidean.
    fn max_derivative_norm<'py>(
        &self,
        py: Python<'py>,
        nu: usize,
        norm: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let norm = parse_norm(norm)?;
        let inner = &self.inner;
        let out = py
            .detach(|| core::extrema::max_derivative_norm(inner, nu, norm))
            .map_err(to_py)?;
        Ok(out.into_pyarray(py))
    }
}

/// `(spline, stats, removed_points, merged_points)`.
pub(crate) type PlanResult<'py> = (PyBSpline, Bound<'py, PyDict>, Vec<usize>, Vec<usize>);

/// Runs the offline planner. Returns `(spline, stats, removed_points, merged_points)`.
#[pyfunction]
#[pyo3(signature = (points, vmax, amax, eta, eps, remove_knots, tolerance, norm, max_sweeps, method, arm = None, jmax = None, exact_velocity = false, decimate = true, multistart = false))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    vmax: PyReadonlyArray1<'_, f64>,
    amax: PyReadonlyArray1<'_, f64>,
    eta: f64,
    eps: f64,
    remove_knots: bool,
    tolerance: Option<f64>,
    norm: &str,
    max_sweeps: usize,
    method: &str,
    arm: Option<PyRef<'_, kinematics::PyTwoLinkArm>>,
    jmax: Option<PyReadonlyArray1<'_, f64>>,
    exact_velocity: bool,
    decimate: bool,
    multistart: bool,
) -> PyResult<PlanResult<'py>> {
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
    let arm = arm.map(|a| a.inner);
    let (pts, d) = matrix(&points);
    let (vmax, amax) = (vector(&vmax), vector(&amax));
    let result = py
        .detach(|| core::plan_with_arm(&pts, d, &vmax, &amax, norm, &opts, arm.as_ref()))
        .map_err(to_py)?;
    plan_result(py, result)
}

/// A core plan as the tuple `_core.plan` returns.
pub(crate) fn plan_result(py: Python<'_>, result: core::Plan) -> PyResult<PlanResult<'_>> {
    let s = &result.stats;
    let stats = PyDict::new(py);
    stats.set_item("initial_duration", s.initial_duration)?;
    stats.set_item("duration", s.duration)?;
    stats.set_item("sweeps", s.sweeps)?;
    stats.set_item("knots_removed", s.knots_removed)?;
    stats.set_item("constraint_evaluations", s.constraint_evaluations)?;
    stats.set_item("converged", s.converged)?;
    stats.set_item("wall_time", s.wall_time)?;
    stats.set_item("newton_steps", s.newton_steps)?;
    Ok((
        PyBSpline {
            inner: result.spline,
        },
        stats,
        result.removed_points,
        result.merged_points,
    ))
}

/// The velocity-only quadratic spline of (12).
#[pyfunction]
fn plan_quadratic(
    py: Python<'_>,
    points: PyReadonlyArray2<'_, f64>,
    vmax: PyReadonlyArray1<'_, f64>,
    norm: &str,
) -> PyResult<PyBSpline> {
    let norm = parse_norm(norm)?;
    let (pts, d) = matrix(&points);
    let vmax = vector(&vmax);
    let inner = py
        .detach(|| core::plan_quadratic(&pts, d, &vmax, norm))
        .map_err(to_py)?;
    Ok(PyBSpline { inner })
}

/// A named example path (see `knotshift_core::paths`), row-major `m x d` as an array.
#[pyfunction]
#[pyo3(signature = (name, m, dim = 2, seed = 0, size = 1.0))]
fn example_path<'py>(
    py: Python<'py>,
    name: &str,
    m: usize,
    dim: usize,
    seed: u64,
    size: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    use core::paths;
    if m < 2 {
        return Err(ParameterError::new_err(format!(
            "m = {m}: an example path needs at least 2 points"
        )));
    }
    let (data, d) = match name {
        "triangle" => (paths::triangle(m), 2),
        "circle" => (paths::circle(m, size), 2),
        "figure_eight" => (paths::figure_eight(m, size), 2),
        "zigzag" => (paths::zigzag(m, 4, size, 0.2 * size), 2),
        "random_smooth" => {
            if dim == 0 {
                return Err(ParameterError::new_err("dim = 0: must be at least 1"));
            }
            (paths::random_smooth(m, dim, seed), dim)
        }
        "cam_like" => (paths::cam_like(m), 2),
        other => {
            return Err(ParameterError::new_err(format!(
                "name = '{other}': unknown example path; expected one of triangle, circle, figure_eight, zigzag, random_smooth, cam_like"
            )))
        }
    };
    Ok(rows(py, data, d))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("KnotshiftError", py.get_type::<KnotshiftError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("BoundError", py.get_type::<BoundError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("KnotError", py.get_type::<KnotError>())?;
    m.add("DomainError", py.get_type::<DomainError>())?;
    m.add_class::<PyBSpline>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan_quadratic, m)?)?;
    m.add_function(wrap_pyfunction!(example_path, m)?)?;
    online::register(m)?;
    batch::register(m)?;
    kinematics::register(m)?;
    Ok(())
}
