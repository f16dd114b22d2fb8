//! Binding of the online look-ahead planner (`knotshift_core::lookahead`).

use crate::{matrix, parse_norm, rows, to_py, vector, PyBSpline};
use knotshift_core as core;
use knotshift_core::lookahead::{default_horizon_and_lead, OnlineOptions, OnlinePlanner, Segment};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `(first_piece, t_start, t_end, knots, control_points)` of a committed segment.
type SegmentTuple<'py> = (
    usize,
    f64,
    f64,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
);

fn segments<'py>(py: Python<'py>, segs: Vec<Segment>) -> Vec<SegmentTuple<'py>> {
    segs.into_iter()
        .map(|s| {
            let d = s.dim;
            (
                s.first_piece,
                s.t_start,
                s.t_end,
                s.knots.into_pyarray(py),
                rows(py, s.control_points, d),
            )
        })
        .collect()
}

/// The online planner owned by Rust.
#[pyclass(module = "knotshift._core", name = "OnlinePlanner")]
struct PyOnline {
    inner: OnlinePlanner,
}

#[pymethods]
impl PyOnline {
    #[new]
    #[pyo3(signature = (dim, vmax, amax, norm, eta, eps, remove_knots, tolerance, max_sweeps, horizon, lead, keep_history, method="interior-point", decimate=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        dim: usize,
        vmax: PyReadonlyArray1<'_, f64>,
        amax: PyReadonlyArray1<'_, f64>,
        norm: &str,
        eta: f64,
        eps: f64,
        remove_knots: bool,
        tolerance: Option<f64>,
        max_sweeps: usize,
        horizon: Option<f64>,
        lead: Option<f64>,
        keep_history: bool,
        method: &str,
        decimate: bool,
    ) -> PyResult<Self> {
        let norm = parse_norm(norm)?;
        let method: core::Method = method.parse().map_err(to_py)?;
        let (v, a) = (vector(&vmax), vector(&amax));
        let plan = core::PlanOptions {
            eta,
            eps,
            remove_knots,
            tolerance,
            max_sweeps,
            method,
            jmax: None,
            exact_velocity: false,
            decimate,
            ..Default::default()
        };
        plan.validate().map_err(to_py)?;
        let limits = core::Limits::new(&v, &a, norm, dim.max(1)).map_err(to_py)?;
        let (default_h, default_lead) = match (horizon, lead) {
            (Some(h), Some(l)) => (h, l),
            _ => default_horizon_and_lead(&limits, eta).map_err(to_py)?,
        };
        let opts = OnlineOptions {
            horizon: horizon.unwrap_or(default_h),
            lead: lead.unwrap_or(default_lead),
            plan,
            keep_history,
        };
        let inner = OnlinePlanner::new(dim, &v, &a, norm, opts).map_err(to_py)?;
        Ok(PyOnline { inner })
    }

    fn push<'py>(
        &mut self,
        py: Python<'py>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Vec<SegmentTuple<'py>>> {
        let (pts, _) = matrix(&points);
        let inner = &mut self.inner;
        let segs = py.detach(|| inner.push(&pts)).map_err(to_py)?;
        Ok(segments(py, segs))
    }

    /// One point `(d,)`: `push` without the batch's reshape (the controller loop's call).
    fn push_point<'py>(
        &mut self,
        py: Python<'py>,
        point: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Vec<SegmentTuple<'py>>> {
        let pts = vector(&point);
        let inner = &mut self.inner;
        let segs = py.detach(|| inner.push(&pts)).map_err(to_py)?;
        Ok(segments(py, segs))
    }

    fn advance<'py>(&mut self, py: Python<'py>, t: f64) -> PyResult<Vec<SegmentTuple<'py>>> {
        let inner = &mut self.inner;
        let segs = py.detach(|| inner.advance(t)).map_err(to_py)?;
        Ok(segments(py, segs))
    }

    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<SegmentTuple<'py>>> {
        let inner = &mut self.inner;
        let segs = py.detach(|| inner.finish()).map_err(to_py)?;
        Ok(segments(py, segs))
    }

    fn committed(&self, py: Python<'_>) -> PyResult<Option<PyBSpline>> {
        let inner = &self.inner;
        let s = py.detach(|| inner.committed()).map_err(to_py)?;
        Ok(s.map(|inner| PyBSpline { inner }))
    }

    fn provisional(&self, py: Python<'_>) -> PyResult<Option<PyBSpline>> {
        let inner = &self.inner;
        let s = py.detach(|| inner.provisional()).map_err(to_py)?;
        Ok(s.map(|inner| PyBSpline { inner }))
    }

    fn committed_until(&self) -> f64 {
        self.inner.committed_until()
    }

    fn end_time(&self) -> f64 {
        self.inner.end_time()
    }

    fn is_finished(&self) -> bool {
        self.inner.is_finished()
    }

    #[getter]
    fn horizon(&self) -> f64 {
        self.inner.options().horizon
    }

    #[getter]
    fn lead(&self) -> f64 {
        self.inner.options().lead
    }

    /// Position, velocity and acceleration of the committed motion at `t`, shape (3, d).
    fn sample<'py>(&mut self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dim = self.dim();
        let mut out = vec![0.0; 3 * dim];
        self.inner.sample_into(t, &mut out).map_err(to_py)?;
        Ok(rows(py, out, dim))
    }

    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.stats();
        let d = PyDict::new(py);
        d.set_item("points", s.points)?;
        d.set_item("pushes", s.pushes)?;
        d.set_item("continuations", s.continuations)?;
        d.set_item("stop_and_go", s.stop_and_go)?;
        d.set_item("sweeps", s.sweeps)?;
        d.set_item("knots_removed", s.knots_removed)?;
        d.set_item("constraint_evaluations", s.constraint_evaluations)?;
        d.set_item("segments", s.segments)?;
        d.set_item("newton_steps", s.newton_steps)?;
        d.set_item("tracking_skipped", s.tracking_skipped)?;
        d.set_item("at_floor", s.at_floor)?;
        d.set_item("switched_to_sweeps", s.switched_to_sweeps)?;
        d.set_item("thinned", s.thinned)?;
        Ok(d)
    }
}

/// The part of a (possibly unclamped) cubic spline on `[lo, hi]` as a clamped `BSpline`.
#[pyfunction]
fn restrict(
    knots: PyReadonlyArray1<'_, f64>,
    control_points: PyReadonlyArray2<'_, f64>,
    lo: f64,
    hi: f64,
) -> PyResult<PyBSpline> {
    let (c, d) = matrix(&control_points);
    let k = vector(&knots);
    let inner = core::bspline::restrict(&k, &c, d, 3, lo, hi).map_err(to_py)?;
    Ok(PyBSpline { inner })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOnline>()?;
    m.add_function(wrap_pyfunction!(restrict, m)?)?;
    Ok(())
}
