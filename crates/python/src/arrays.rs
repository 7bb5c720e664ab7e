//! Arrays in from Python, checked, and out to numpy: joint values, the
//! batched rows of `fk_many` and `jacobian_many`, poses.

use crate::errors::input_error;
use mrr_kinematics::Pose;
use numpy::ndarray::Array2;
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray2, PyArray3, PyArrayLike1, PyArrayLike2, PyArrayMethods,
};
use pyo3::prelude::*;

/// The values of a 1-D numeric array-like (a list, a tuple, any numpy
/// array of numbers), or an `InputError` naming the argument.
pub(crate) fn vector(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a: PyArrayLike1<'_, f64, AllowTypeChange> = v
        .extract()
        .map_err(|e| input_error(name, format!("a 1-D array of numbers is needed ({e})")))?;
    Ok(a.as_array().iter().copied().collect())
}

/// Joint values from any 1-D numeric array-like, checked: n finite values,
/// within the ranges unless `ignore_limits`.
pub(crate) fn joint_values(
    model: &mrr_kinematics::Model,
    name: &str,
    q: &Bound<'_, PyAny>,
    ignore_limits: bool,
) -> PyResult<Vec<f64>> {
    let v = vector(name, q)?;
    values_ok(model, name, &v, ignore_limits)?;
    Ok(v)
}

pub(crate) fn values_ok(
    model: &mrr_kinematics::Model,
    name: &str,
    v: &[f64],
    ignore_limits: bool,
) -> PyResult<()> {
    let n = model.dof();
    if v.len() != n {
        return Err(input_error(
            name,
            format!("{} values given, the assembly has {n} joints", v.len()),
        ));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(input_error(name, format!("value {} is not finite", i + 1)));
    }
    if !ignore_limits {
        model
            .check_limits(v)
            .map_err(|e| input_error(name, format!("{e}; pass ignore_limits=True to accept")))?;
    }
    Ok(())
}

/// `per_row` applied to every row of the N x n array-like `q`, each
/// writing one `shape` block of the N x shape result; rows are checked as
/// [`values_ok`] checks one (finite, within the ranges unless
/// `ignore_limits`) in the same pass, without the GIL. A contiguous float64
/// input is read in place. (A model has at least one joint.)
pub(crate) fn batch<'py>(
    py: Python<'py>,
    model: &mrr_kinematics::Model,
    q: &Bound<'py, PyAny>,
    ignore_limits: bool,
    shape: (usize, usize),
    mut per_row: impl FnMut(&[f64], &mut [f64]) + Send,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let q: PyArrayLike2<'_, f64, AllowTypeChange> = q
        .extract()
        .map_err(|e| input_error("Q", format!("an N x n array of numbers is needed ({e})")))?;
    let a = q.as_array();
    let (rows, n) = (a.nrows(), model.dof());
    if a.ncols() != n {
        return Err(input_error(
            "Q",
            format!("an N x {n} array is needed, {rows} x {} given", a.ncols()),
        ));
    }
    let owned: Vec<f64>;
    let flat: &[f64] = match a.as_slice() {
        Some(s) => s,
        None => {
            owned = a.iter().copied().collect();
            &owned
        }
    };
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let w = shape.0 * shape.1;
    // numpy allocates the result (with its huge-page advice for large
    // arrays: a third faster for 1e6 poses than a Rust Vec handed over).
    let result = PyArray3::<f64>::zeros(py, (rows, shape.0, shape.1), false);
    let mut view = result.readwrite();
    let out = view
        .as_slice_mut()
        .map_err(|e| input_error("Q", e.to_string()))?;
    let done = py.detach(|| {
        for (k, (q, t)) in flat
            .chunks_exact(n)
            .zip(out.chunks_exact_mut(w))
            .enumerate()
        {
            let ok = q
                .iter()
                .zip(&limits)
                .all(|(x, (lo, hi))| x.is_finite() && (ignore_limits || (lo <= x && x <= hi)));
            if !ok {
                return Err(k);
            }
            per_row(q, t);
        }
        Ok(())
    });
    drop(view);
    done.map_err(|k| {
        let row = &flat[k * n..(k + 1) * n];
        match row.iter().position(|x| !x.is_finite()) {
            Some(i) => input_error("Q", format!("row {k}, value {} is not finite", i + 1)),
            None => input_error(
                "Q",
                format!(
                    "row {k}: {}; pass ignore_limits=True to accept",
                    model
                        .check_limits(row)
                        .err()
                        .map_or_else(|| "out of range".to_owned(), |e| e.to_string())
                ),
            ),
        }
    })?;
    Ok(result)
}

pub(crate) fn pose_array<'py>(py: Python<'py>, p: &Pose) -> Bound<'py, PyArray2<f64>> {
    let rows = p.to_rows();
    Array2::from_shape_fn((4, 4), |(i, j)| rows[i][j]).into_pyarray(py)
}
