//! Bindings of the fatigue damage and extreme response spectra.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use packfatigue_core::fds::{fds_ers as core_fds_ers, FdsError, FdsOptions, FdsStream, Spectra};
use packfatigue_core::rainflow::Residue;
use pyo3::prelude::*;

use crate::convert::Choice;
use crate::errors::{detach, Error, Result};

type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn to_error(e: FdsError) -> Error {
    match e {
        FdsError::Rainflow(r) => Error::Rainflow(r),
        FdsError::Input(m) => Error::Value(m),
    }
}

fn pair(py: Python<'_>, s: Spectra) -> Pair<'_> {
    (
        s.fds_pseudo_velocity.into_pyarray(py),
        s.ers_pseudo_velocity.into_pyarray(py),
    )
}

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
    let s = detach(py, || core_fds_ers(a, fs_hz, f0, zeta, opt).map_err(to_error))?;
    Ok(pair(py, s))
}

/// The FDS and ERS of a drive pushed in chunks (`packfatigue_core::fds::FdsStream`).
#[pyclass(name = "FdsStream", module = "packfatigue._core")]
struct PyFdsStream {
    stream: Option<FdsStream>,
    n: u64,
}

#[pymethods]
impl PyFdsStream {
    #[new]
    #[pyo3(signature = (fs_hz, f0_hz, zeta, beta, residue, repeats))]
    fn new(
        fs_hz: f64,
        f0_hz: PyReadonlyArray1<'_, f64>,
        zeta: f64,
        beta: f64,
        residue: Choice<Residue>,
        repeats: u64,
    ) -> Result<Self> {
        let Choice(residue) = residue;
        let opt = FdsOptions {
            beta,
            residue,
            repeats,
            periodic: false,
        };
        let stream = FdsStream::new(fs_hz, f0_hz.as_slice()?, zeta, opt).map_err(to_error)?;
        Ok(Self {
            stream: Some(stream),
            n: 0,
        })
    }

    /// Step and count the next chunk [m/s^2].
    fn push<'py>(&mut self, py: Python<'py>, a: PyReadonlyArray1<'py, f64>) -> Result<()> {
        let a = a.as_slice()?;
        let Some(stream) = self.stream.as_mut() else {
            return Err(Error::Value(
                "this stream is finished; make a new one for another signal".into(),
            ));
        };
        let r = detach(py, move || stream.push(a).map_err(to_error));
        self.n = self.stream.as_ref().map(|s| s.samples()).unwrap_or(self.n);
        r
    }

    /// Samples pushed so far.
    #[getter]
    fn samples(&self) -> u64 {
        self.n
    }

    /// The spectra of everything pushed: (fds, ers) of the pseudo-velocity.
    fn finish<'py>(&mut self, py: Python<'py>) -> Result<Pair<'py>> {
        let Some(stream) = self.stream.take() else {
            return Err(Error::Value("finish() was already called on this stream".into()));
        };
        let s = detach(py, move || stream.finish().map_err(to_error))?;
        Ok(pair(py, s))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fds_ers, m)?)?;
    m.add_class::<PyFdsStream>()?;
    Ok(())
}
