//! Bindings of the fatigue damage and extreme response spectra.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use packfatigue_core::fds::{fds_ers as core_fds_ers, FdsError, FdsOptions};
use packfatigue_core::rainflow::Residue;
use pyo3::prelude::*;

use crate::convert::Choice;
use crate::errors::{detach, Error, Result};

type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// FDS (`sum range^beta`) and ERS (largest absolute value) of the
/// pseudo-velocity `w0 z` [m/s] of oscillators at `f0_hz` with damping
/// ratio `zeta` under the base acceleration `a` [m/s^2].
#[pyfunction]
#[pyo3(signature = (a, fs_hz, f0_hz, zeta, beta, residue, repeats, periodic))]
#[allow(clippy::too_many_arguments)]
fn fds_ers<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    fs_hz: f64,
    f0_hz: PyReadonlyArray1<'py, f64>,
    zeta: f64,
    beta: f64,
    residue: Choice<Residue>,
    repeats: u64,
    periodic: bool,
) -> Result<Pair<'py>> {
    let (a, f0) = (a.as_slice()?, f0_hz.as_slice()?);
    let Choice(residue) = residue;
    let opt = FdsOptions {
        beta,
        residue,
        repeats,
        periodic,
    };
    let s = detach(py, || {
        core_fds_ers(a, fs_hz, f0, zeta, opt).map_err(|e| match e {
            FdsError::Rainflow(r) => Error::Rainflow(r),
            FdsError::Input(m) => Error::Value(m),
        })
    })?;
    Ok((
        s.fds_pseudo_velocity.into_pyarray(py),
        s.ers_pseudo_velocity.into_pyarray(py),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fds_ers, m)?)?;
    Ok(())
}
