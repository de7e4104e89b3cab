//! numpy arrays ⇄ per-sample joint vectors.

use crate::errors::value_error;
use iterdig_model::kinematics::Point2;
use iterdig_model::Joint3;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike2};
use pyo3::prelude::*;

/// An array-like of shape (N, 3) (float64 or convertible) as joint vectors.
pub type JointArray<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

/// Reads an (N, 3) array; `what` names it in the error. Non-finite values are
/// rejected here, with the row and the column.
pub fn joints_from(a: &JointArray<'_>, what: &str) -> PyResult<Vec<Joint3>> {
    let v = a.as_array();
    if v.ncols() != 3 || v.nrows() == 0 {
        return Err(value_error(format!(
            "{what} must have shape (N, 3) with N >= 1 (boom, stick, bucket), got {:?}",
            v.shape()
        )));
    }
    let mut out = Vec::with_capacity(v.nrows());
    for (i, row) in v.rows().into_iter().enumerate() {
        let j = Joint3::new(row[0], row[1], row[2]);
        if let Some(c) = j.iter().position(|x| !x.is_finite()) {
            return Err(value_error(format!(
                "{what}[{i}, {c}] = {} is not finite",
                j[c]
            )));
        }
        out.push(j);
    }
    Ok(out)
}

/// Joint vectors as a new (N, 3) float64 array.
pub fn joints_to<'py>(py: Python<'py>, v: &[Joint3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|j| [j[0], j[1], j[2]]).collect();
    Array2::from_shape_vec((v.len(), 3), flat)
        .expect("3 columns")
        .into_pyarray(py)
}

/// Rows of three as a new (N, 3) float64 array.
pub fn rows_to<'py>(py: Python<'py>, v: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    Array2::from_shape_vec((v.len(), 3), flat)
        .expect("3 columns")
        .into_pyarray(py)
}

/// Tip points as a new (N, 2) float64 array (x, z in m).
pub fn points_to<'py>(py: Python<'py>, v: &[Point2]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| [p.x, p.y]).collect();
    Array2::from_shape_vec((v.len(), 2), flat)
        .expect("2 columns")
        .into_pyarray(py)
}

/// A matrix as a new 2-D float64 array of the same shape.
pub fn matrix_to<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A vector as a new 1-D float64 array.
pub fn vec_to<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}
