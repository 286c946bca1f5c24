//! Bindings of rainflow counting, pseudo-damage and rainflow matrices.
//! Inputs are C-contiguous float64 arrays (the Python layer makes them so).

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use packfatigue_core::damage::{
    finite_min_max as core_min_max, pseudo_damage_channels, pseudo_damage_on, rainflow_matrix as core_matrix,
    CycleStats, DamageSink, MatrixKind, MatrixSink, MultiSink,
};
use packfatigue_core::rainflow::{self as rf, CycleList, Residue};
use packfatigue_core::ranges::{cycle_ranges_channels, CycleRanges};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::convert::Choice;
use crate::errors::{detach, Error, Result};

type Cycles<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
);

fn cycles_to_py<'py>(py: Python<'py>, l: CycleList) -> Cycles<'py> {
    let start: Vec<i64> = l.start.iter().map(|&v| v as i64).collect();
    let end: Vec<i64> = l.end.iter().map(|&v| v as i64).collect();
    (
        l.from.into_pyarray(py),
        l.to.into_pyarray(py),
        start.into_pyarray(py),
        end.into_pyarray(py),
        l.count.into_pyarray(py),
    )
}

fn stats_dict<'py>(py: Python<'py>, damage: f64, s: &CycleStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("damage", damage)?;
    d.set_item("full_cycles", s.full)?;
    d.set_item("half_cycles", s.half)?;
    d.set_item("max_range", s.max_range)?;
    Ok(d)
}

/// The `nc` rows of `ns` samples of a C-contiguous 2-D array.
fn channel_rows(data: &[f64], nc: usize, ns: usize) -> Vec<&[f64]> {
    if ns == 0 {
        vec![&data[0..0]; nc]
    } else {
        data.chunks_exact(ns).collect()
    }
}

/// Cycles of a 1-D signal: (from, to, start, end, count).
#[pyfunction]
#[pyo3(signature = (x, residue, hysteresis))]
fn rainflow_cycles<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    residue: Choice<Residue>,
    hysteresis: f64,
) -> Result<Cycles<'py>> {
    let x = x.as_slice()?;
    let Choice(residue) = residue;
    let l = detach(py, || {
        let mut l = CycleList::default();
        rf::count(x, residue, hysteresis, &mut l).map(|_| l)
    })?;
    Ok(cycles_to_py(py, l))
}

/// Pseudo-damage (range measure) of a 1-D signal and cycle statistics, on
/// `threads` threads (0: every core; the same bits for any).
#[pyfunction]
#[pyo3(signature = (x, beta, residue, hysteresis, repeats, threads=1))]
fn pseudo_damage_1d<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    beta: f64,
    residue: Choice<Residue>,
    hysteresis: f64,
    repeats: u64,
    threads: usize,
) -> Result<Bound<'py, PyDict>> {
    let x = x.as_slice()?;
    let Choice(residue) = residue;
    let d = detach(py, || pseudo_damage_on(x, beta, residue, hysteresis, repeats, threads))?;
    Ok(stats_dict(py, d.damage, &d.stats)?)
}

/// Pseudo-damage (range measure) of each row of a 2-D array, in parallel
/// on `threads` threads (0: every core).
#[pyfunction]
#[pyo3(signature = (x, beta, residue, hysteresis, repeats, threads=0))]
#[allow(clippy::too_many_arguments)]
fn pseudo_damage_2d<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    beta: f64,
    residue: Choice<Residue>,
    hysteresis: f64,
    repeats: u64,
    threads: usize,
) -> Result<Bound<'py, PyArray1<f64>>> {
    let shape = x.shape().to_vec();
    let (nc, ns) = (shape[0], shape[1]);
    let data = x.as_slice()?;
    let Choice(residue) = residue;
    let out = detach(py, || {
        let rows = channel_rows(data, nc, ns);
        pseudo_damage_channels(&rows, beta, residue, hysteresis, repeats, threads)
            .map(|v| v.into_iter().map(|d| d.damage).collect::<Vec<f64>>())
    })?;
    Ok(out.into_pyarray(py))
}

/// Rainflow matrix: (counts, outside).
#[pyfunction]
#[pyo3(signature = (x, kind, edges_a, edges_b, residue, hysteresis, repeats))]
#[allow(clippy::too_many_arguments)]
fn rainflow_matrix<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    kind: Choice<MatrixKind>,
    edges_a: PyReadonlyArray1<'py, f64>,
    edges_b: PyReadonlyArray1<'py, f64>,
    residue: Choice<Residue>,
    hysteresis: f64,
    repeats: u64,
) -> Result<(Bound<'py, PyArray2<f64>>, f64)> {
    let x = x.as_slice()?;
    let (Choice(kind), Choice(residue)) = (kind, residue);
    let ea = edges_a.as_slice()?.to_vec();
    let eb = edges_b.as_slice()?.to_vec();
    let m = detach(py, || core_matrix(x, kind, ea, eb, residue, hysteresis, repeats))?;
    let (na, nb) = (m.edges_a.len() - 1, m.edges_b.len() - 1);
    let counts = numpy::ndarray::Array2::from_shape_vec((na, nb), m.counts)?;
    Ok((counts.into_pyarray(py), m.outside))
}

/// (min, max) of a signal, refusing NaN and inf with their index.
#[pyfunction]
fn finite_min_max<'py>(py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> Result<(f64, f64)> {
    let x = x.as_slice()?;
    detach(py, || core_min_max(x))
}

/// Streaming rainflow counter (the Python class `packfatigue.RainflowCounter`
/// wraps it).
#[pyclass(name = "RainflowCounter", module = "packfatigue._core")]
struct PyCounter {
    counter: Option<rf::Counter>,
    sink: MultiSink,
    /// samples counted (kept after finish)
    n: u64,
}

#[pymethods]
impl PyCounter {
    #[new]
    #[pyo3(signature = (beta, hysteresis, keep_cycles, matrix_kind=None, edges_a=None, edges_b=None))]
    fn new(
        beta: f64,
        hysteresis: f64,
        keep_cycles: bool,
        matrix_kind: Option<Choice<MatrixKind>>,
        edges_a: Option<PyReadonlyArray1<'_, f64>>,
        edges_b: Option<PyReadonlyArray1<'_, f64>>,
    ) -> Result<Self> {
        let counter = rf::Counter::new(hysteresis)?;
        let damage = DamageSink::new(beta)?;
        let matrix = match (matrix_kind, edges_a, edges_b) {
            (Some(Choice(kind)), Some(a), Some(b)) => {
                Some(MatrixSink::new(kind, a.as_slice()?.to_vec(), b.as_slice()?.to_vec())?)
            }
            (None, _, _) => None,
            _ => {
                return Err(Error::Value(
                    "a rainflow matrix needs its kind and the edges of both axes".into(),
                ))
            }
        };
        Ok(Self {
            counter: Some(counter),
            sink: MultiSink {
                damage,
                cycles: keep_cycles.then(CycleList::default),
                matrix,
            },
            n: 0,
        })
    }

    /// Count a chunk of samples.
    fn push<'py>(&mut self, py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> Result<()> {
        let x = x.as_slice()?;
        let Some(counter) = self.counter.as_mut() else {
            return Err(Error::Value(
                "this counter is finished; make a new RainflowCounter to count another signal".into(),
            ));
        };
        let sink = &mut self.sink;
        let r = detach(py, move || counter.push(x, sink));
        self.n = self.counter.as_ref().map(|c| c.samples()).unwrap_or(self.n);
        r
    }

    /// Samples counted so far.
    #[getter]
    fn samples(&self) -> u64 {
        self.n
    }

    /// End the signal and count the residue.
    fn finish(&mut self, py: Python<'_>, residue: Choice<Residue>) -> Result<()> {
        let Choice(residue) = residue;
        let Some(counter) = self.counter.take() else {
            return Err(Error::Value("finish() was already called on this counter".into()));
        };
        let sink = &mut self.sink;
        detach(py, move || counter.finish(residue, sink).map(|_| ()))
    }

    /// Damage (range measure) and cycle statistics so far.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        stats_dict(py, self.sink.damage.damage(), &self.sink.damage.stats())
    }

    /// The cycles, if kept.
    fn cycles<'py>(&self, py: Python<'py>) -> PyResult<Option<Cycles<'py>>> {
        Ok(self.sink.cycles.clone().map(|l| cycles_to_py(py, l)))
    }

    /// The matrix counts and the count outside the edges, if asked for.
    fn matrix<'py>(&self, py: Python<'py>) -> Result<Option<(Bound<'py, PyArray2<f64>>, f64)>> {
        match self.sink.matrix.as_ref() {
            None => Ok(None),
            Some(m) => {
                let (na, nb) = (m.edges_a.len() - 1, m.edges_b.len() - 1);
                let counts = numpy::ndarray::Array2::from_shape_vec((na, nb), m.counts.clone())?;
                Ok(Some((counts.into_pyarray(py), m.outside)))
            }
        }
    }
}

/// The cycles of each row of a 2-D array, kept by range (the Python class
/// `packfatigue.CycleRanges` wraps it): the damage for any beta without
/// counting again.
#[pyclass(name = "CycleRanges", module = "packfatigue._core", frozen)]
struct PyCycleRanges {
    channels: Vec<CycleRanges>,
}

/// Cycles kept below which [`PyCycleRanges::damage`] sums the channels on
/// this thread.
const PARALLEL_CYCLES: usize = 1 << 18;

#[pymethods]
impl PyCycleRanges {
    #[new]
    #[pyo3(signature = (x, residue, hysteresis, repeats))]
    fn new(
        py: Python<'_>,
        x: PyReadonlyArray2<'_, f64>,
        residue: Choice<Residue>,
        hysteresis: f64,
        repeats: u64,
    ) -> Result<Self> {
        let shape = x.shape().to_vec();
        let (nc, ns) = (shape[0], shape[1]);
        let data = x.as_slice()?;
        let Choice(residue) = residue;
        let channels = detach(py, || {
            let rows = channel_rows(data, nc, ns);
            cycle_ranges_channels(&rows, residue, hysteresis, repeats)
        })?;
        Ok(Self { channels })
    }

    /// The damage of each channel, `sum (w n) (scale S)^beta`.
    fn damage<'py>(&self, py: Python<'py>, beta: f64, scale: f64) -> Result<Bound<'py, PyArray1<f64>>> {
        let ch = &self.channels;
        // the channels on the cores only when there is enough to share: for
        // a few thousand cycles waking the pool cost several times the sum
        // (the verdict's search over beta asks for thousands of them); each
        // channel's sum is the same either way
        let total: usize = ch.iter().map(|c| c.len()).sum();
        let d = detach(py, || {
            if total < PARALLEL_CYCLES {
                ch.iter()
                    .map(|c| c.damage(beta, scale))
                    .collect::<std::result::Result<Vec<f64>, _>>()
            } else {
                ch.par_iter()
                    .map(|c| c.damage(beta, scale))
                    .collect::<std::result::Result<Vec<f64>, _>>()
            }
        })?;
        Ok(d.into_pyarray(py))
    }

    /// The damage of channel `i` at its own exponent `betas[i]`,
    /// `sum (w n) (scale S)^betas[i]`: the same sum as [`Self::damage`] at
    /// that exponent (the verdict's search over beta, every node at once).
    fn damage_each<'py>(
        &self,
        py: Python<'py>,
        betas: PyReadonlyArray1<'py, f64>,
        scale: f64,
    ) -> Result<Bound<'py, PyArray1<f64>>> {
        let b = betas.as_slice()?.to_vec();
        let ch = &self.channels;
        if b.len() != ch.len() {
            return Err(Error::Value(format!(
                "{} exponents for {} channels; give one per channel",
                b.len(),
                ch.len()
            )));
        }
        let d = detach(py, || {
            ch.iter()
                .zip(&b)
                .map(|(c, &beta)| c.damage(beta, scale))
                .collect::<std::result::Result<Vec<f64>, _>>()
        })?;
        Ok(d.into_pyarray(py))
    }

    /// Largest range of each channel.
    fn max_range<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.channels
            .iter()
            .map(|c| c.max_range())
            .collect::<Vec<f64>>()
            .into_pyarray(py)
    }

    /// Cycles and half cycles kept, in all channels.
    fn __len__(&self) -> usize {
        self.channels.iter().map(|c| c.len()).sum()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCycleRanges>()?;
    m.add_function(wrap_pyfunction!(rainflow_cycles, m)?)?;
    m.add_function(wrap_pyfunction!(pseudo_damage_1d, m)?)?;
    m.add_function(wrap_pyfunction!(pseudo_damage_2d, m)?)?;
    m.add_function(wrap_pyfunction!(rainflow_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(finite_min_max, m)?)?;
    m.add_class::<PyCounter>()?;
    Ok(())
}
