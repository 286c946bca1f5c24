//! `packfatigue._core`: the compiled part of packfatigue. This file only
//! declares the module; each domain has its own file of thin wrappers
//! (`rainflow`, `lti`, `structure`, `modal`, `simd`, `vehicle`, `fds`) that only convert:
//! `convert` parses the allowed strings and views the arrays, `errors`
//! holds the one error type (`?` everywhere) and `detach`, which releases
//! the GIL and catches panics around every heavy call.

use pyo3::prelude::*;

mod convert;
mod errors;
mod fds;
mod lti;
mod modal;
mod rainflow;
mod simd;
mod structure;
mod vehicle;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    rainflow::register(m)?;
    lti::register(m)?;
    structure::register(m)?;
    modal::register(m)?;
    simd::register(m)?;
    vehicle::register(m)?;
    fds::register(m)?;
    Ok(())
}
