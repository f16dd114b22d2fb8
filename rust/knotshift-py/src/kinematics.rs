//! Binding of `knotshift_core::kinematics`: the two-joint arm. Converts arrays and errors and
//! releases the GIL around the core's work; the Python class `knotshift.TwoLinkArm` wraps it.

use super::{matrix, rows, to_py, KnotshiftError};
use knotshift_core as core;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::prelude::*;

create_exception!(
    _core,
    ReachError,
    KnotshiftError,
    "A Cartesian point outside the arm's working area: out of reach or outside the joint limits."
);

/// Checks that an array has two columns (the core checks the rest).
fn two_columns(arg: &'static str, cols: usize) -> PyResult<()> {
    if cols == 2 {
        Ok(())
    } else {
        Err(to_py(core::KnotshiftError::Shape {
            arg,
            rule: format!("must have 2 columns, got {cols}"),
        }))
    }
}

/// The planar two-link arm of the core (`knotshift_core::TwoLinkArm`), limits in radians.
#[pyclass(module = "knotshift._core", name = "TwoLinkArm", frozen)]
pub(crate) struct PyTwoLinkArm {
    pub(crate) inner: core::TwoLinkArm,
}

impl PyTwoLinkArm {
    /// Applies `f` to the validated `n x 2` points of `arr` with the GIL released; the result
    /// has `out_cols` columns.
    fn map_points<'py>(
        &self,
        py: Python<'py>,
        arr: &PyReadonlyArray2<'_, f64>,
        name: &'static str,
        out_cols: usize,
        f: impl FnOnce(&core::TwoLinkArm, &[f64]) -> core::Result<Vec<f64>> + Send,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (p, cols) = matrix(arr);
        two_columns(name, cols)?;
        let arm = &self.inner;
        let out = py.detach(|| f(arm, &p)).map_err(to_py)?;
        Ok(rows(py, out, out_cols))
    }
}

#[pymethods]
impl PyTwoLinkArm {
    #[new]
    fn new(l1: f64, l2: f64, limits: [[f64; 2]; 2]) -> PyResult<Self> {
        let inner = core::TwoLinkArm::new(l1, l2, limits).map_err(to_py)?;
        Ok(PyTwoLinkArm { inner })
    }

    #[getter]
    fn lengths(&self) -> (f64, f64) {
        self.inner.lengths()
    }

    #[getter]
    fn limits(&self) -> [[f64; 2]; 2] {
        self.inner.limits()
    }

    /// Working points of the joint angles `phi` (n x 2).
    fn forward<'py>(
        &self,
        py: Python<'py>,
        phi: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.map_points(py, &phi, "phi", 2, |arm, p| arm.forward(p))
    }

    /// Joint angles of the working points `xy` (n x 2), inside the limits.
    fn inverse<'py>(
        &self,
        py: Python<'py>,
        xy: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.map_points(py, &xy, "xy", 2, |arm, p| arm.inverse(p))
    }

    /// Jacobians at `phi` (n x 2), row-major n x 4.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        phi: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.map_points(py, &phi, "phi", 4, |arm, p| arm.jacobian(p))
    }

    /// Whether each working point of `xy` (n x 2) is in the working area.
    fn reachable<'py>(
        &self,
        py: Python<'py>,
        xy: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let (p, cols) = matrix(&xy);
        two_columns("xy", cols)?;
        let arm = &self.inner;
        let out = py.detach(|| arm.reachable(&p)).map_err(to_py)?;
        Ok(out.into_pyarray(py))
    }

    /// Cartesian position, velocity and acceleration of a joint motion (each n x 2).
    #[allow(clippy::type_complexity)]
    fn motion<'py>(
        &self,
        py: Python<'py>,
        phi: PyReadonlyArray2<'_, f64>,
        dphi: PyReadonlyArray2<'_, f64>,
        ddphi: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let (p, c0) = matrix(&phi);
        let (v, c1) = matrix(&dphi);
        let (a, c2) = matrix(&ddphi);
        two_columns("phi", c0)?;
        two_columns("dphi", c1)?;
        two_columns("ddphi", c2)?;
        let arm = &self.inner;
        let (pos, vel, acc) = py.detach(|| arm.motion(&p, &v, &a)).map_err(to_py)?;
        Ok((rows(py, pos, 2), rows(py, vel, 2), rows(py, acc, 2)))
    }
}

/// Registers the arm class and its error on the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ReachError", m.py().get_type::<ReachError>())?;
    m.add_class::<PyTwoLinkArm>()?;
    Ok(())
}
