//! Fatigue damage spectrum and extreme response spectrum of a base
//! acceleration in one pass: single-degree-of-freedom oscillators stepped
//! exactly and counted as they go, nothing of the responses kept.
//!
//! Each oscillator `z'' + 2 zeta w0 z' + w0^2 z = -a(t)` is stepped in the
//! balanced state `[w0 z, z']` (both of one size, so the exponential of
//! [`foh_discretise`] is accurate at every `w0 h`), whose first entry is the
//! pseudo-velocity `w0 z`. Eight oscillators are stepped side by side over a
//! chunk of the signal (the signal is read once per eight), each chunk of
//! responses is pushed to the oscillator's streaming rainflow [`Counter`]
//! and the largest absolute response kept; the groups of eight run on the
//! rayon pool. The counted quantity is the pseudo-velocity; the
//! displacement's damage is that divided by `w0^b` (a positive scale leaves
//! the rainflow cycles as they are).
//!
//! Repeated drives are counted exactly, whatever the number of repetitions:
//! the block's closed cycles `repeats` times and its residue replayed
//! ([`repeat_residue`]). A periodic drive (a block that repeats seamlessly)
//! is counted in its periodic steady state: the state at the start of the
//! block is the one it comes back to, `x0 = (I - Phi^n)^-1 x_n`, with `x_n`
//! the state after one block from rest.
//!
//! The stepping is plain multiplies and adds (no fused multiply-add), so the
//! AVX2 copy gives the bits of the portable one.

use std::fmt;

use faer::Mat;
use rayon::prelude::*;

use crate::damage::DamageSink;
use crate::error::RainflowError;
use crate::lti::foh_discretise;
use crate::rainflow::{first_non_finite, repeat_residue, Counter, Residue};
use crate::simd::Simd;

/// Oscillators stepped side by side.
const LANES: usize = 8;
/// Samples per chunk (the responses of a chunk, 8 x 1024 values, stay in L1/L2).
const CH: usize = 1024;

/// Bad input to [`fds_ers`].
#[derive(Clone, Debug, PartialEq)]
pub enum FdsError {
    /// A parameter out of its range, with what to change.
    Input(String),
    /// A NaN or infinite sample, or a counting error.
    Rainflow(RainflowError),
}

impl fmt::Display for FdsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FdsError::Input(m) => f.write_str(m),
            FdsError::Rainflow(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for FdsError {}

impl From<RainflowError> for FdsError {
    fn from(e: RainflowError) -> Self {
        FdsError::Rainflow(e)
    }
}

/// How the drive is counted.
#[derive(Clone, Copy, Debug)]
pub struct FdsOptions {
    /// Basquin exponent, > 0.
    pub beta: f64,
    /// Residue convention of the rainflow count.
    pub residue: Residue,
    /// The drive repeated end to end, >= 1.
    pub repeats: u64,
    /// With `repeats > 1`: a seamlessly repeating block counted in its
    /// periodic steady state (true), or passes that each start from rest
    /// (false).
    pub periodic: bool,
}

/// The spectra, one value per natural frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectra {
    /// `sum range^beta` of the pseudo-velocity `w0 z` [(m/s)^beta].
    pub fds_pseudo_velocity: Vec<f64>,
    /// Largest absolute pseudo-velocity [m/s].
    pub ers_pseudo_velocity: Vec<f64>,
}

/// Discrete coefficients of up to [`LANES`] oscillators (balanced state).
#[derive(Clone, Copy, Default)]
struct Lanes {
    p11: [f64; LANES],
    p12: [f64; LANES],
    p21: [f64; LANES],
    p22: [f64; LANES],
    a1: [f64; LANES],
    a2: [f64; LANES],
    b1: [f64; LANES],
    b2: [f64; LANES],
}

/// `(Phi, Ga, Gb)` of one oscillator in the state `[w0 z, z']`, flattened
/// row-major: `[p11, p12, p21, p22, ga1, ga2, gb1, gb2]`.
fn discretise(w0: f64, zeta: f64, h: f64) -> [f64; 8] {
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => w0,
        (1, 0) => -w0,
        (1, 1) => -2.0 * zeta * w0,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { -1.0 } else { 0.0 });
    let (phi, ga, gb) = foh_discretise(a.as_ref(), b.as_ref(), h);
    [
        phi[(0, 0)],
        phi[(0, 1)],
        phi[(1, 0)],
        phi[(1, 1)],
        ga[(0, 0)],
        ga[(1, 0)],
        gb[(0, 0)],
        gb[(1, 0)],
    ]
}

impl Lanes {
    fn new(coef: &[[f64; 8]]) -> Self {
        let mut l = Lanes::default();
        for k in 0..LANES {
            // the spare lanes repeat the last oscillator (their results are dropped)
            let c = coef[k.min(coef.len() - 1)];
            l.p11[k] = c[0];
            l.p12[k] = c[1];
            l.p21[k] = c[2];
            l.p22[k] = c[3];
            l.a1[k] = c[4];
            l.a2[k] = c[5];
            l.b1[k] = c[6];
            l.b2[k] = c[7];
        }
        l
    }
}

/// The responses of a chunk, one row per lane. The rows are padded by a
/// cache line: rows 8 KiB apart would fall in one set of the L1 cache and
/// evict each other on every sample (the stores go down the lanes).
type Chunk = [[f64; CH + 8]; LANES];

/// One step of every lane: the state after `u0` (this sample) and `u1`
/// (the next), as plain multiplies and adds on whole lanes (vectorised).
#[inline(always)]
fn advance(c: &Lanes, x1: &mut [f64; LANES], x2: &mut [f64; LANES], u0: f64, u1: f64) {
    let mut n1 = [0.0; LANES];
    let mut n2 = [0.0; LANES];
    for l in 0..LANES {
        n1[l] = c.p11[l] * x1[l] + c.p12[l] * x2[l] + (c.a1[l] * u0 + c.b1[l] * u1);
        n2[l] = c.p21[l] * x1[l] + c.p22[l] * x2[l] + (c.a2[l] * u0 + c.b2[l] * u1);
    }
    *x1 = n1;
    *x2 = n2;
}

/// The state of the lanes and their largest absolute responses.
#[derive(Clone, Copy)]
struct State {
    x1: [f64; LANES],
    x2: [f64; LANES],
    peak: [f64; LANES],
}

/// Step over `u[..m]` (with `u[m]` the sample after the chunk); the
/// response before each step goes to `out[l][k]` when `out` is given.
#[inline(always)]
fn step_impl(c: &Lanes, st: &mut State, u: &[f64], m: usize, out: Option<&mut Chunk>) {
    let (mut x1, mut x2) = (st.x1, st.x2);
    let u = &u[..=m];
    match out {
        Some(out) => {
            assert!(m <= CH);
            let mut pk = st.peak;
            for k in 0..m {
                for l in 0..LANES {
                    out[l][k] = x1[l];
                    // finite responses: a plain comparison is the maximum
                    // (one vector max across the lanes, no chain per lane)
                    let v = x1[l].abs();
                    pk[l] = if v > pk[l] { v } else { pk[l] };
                }
                advance(c, &mut x1, &mut x2, u[k], u[k + 1]);
            }
            st.peak = pk;
        }
        None => {
            for k in 0..m {
                advance(c, &mut x1, &mut x2, u[k], u[k + 1]);
            }
        }
    }
    (st.x1, st.x2) = (x1, x2);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2(c: &Lanes, st: &mut State, u: &[f64], m: usize, out: Option<&mut Chunk>) {
    step_impl(c, st, u, m, out)
}

fn step(simd: Simd, c: &Lanes, st: &mut State, u: &[f64], m: usize, out: Option<&mut Chunk>) {
    #[cfg(target_arch = "x86_64")]
    if simd.has_avx2() {
        // SAFETY: the AVX2 copy is chosen only when the CPU runs AVX2
        // (`Simd::chosen`); the body is the portable one, compiled for AVX2.
        return unsafe { step_avx2(c, st, u, m, out) };
    }
    let _ = simd;
    step_impl(c, st, u, m, out)
}

/// `Phi^n` of a 2x2 `[p11, p12, p21, p22]` by repeated squaring.
fn power2(p: [f64; 4], mut n: u64) -> [f64; 4] {
    let mul = |x: [f64; 4], y: [f64; 4]| {
        [
            x[0] * y[0] + x[1] * y[2],
            x[0] * y[1] + x[1] * y[3],
            x[2] * y[0] + x[3] * y[2],
            x[2] * y[1] + x[3] * y[3],
        ]
    };
    let (mut acc, mut base) = ([1.0, 0.0, 0.0, 1.0], p);
    while n > 0 {
        if n & 1 == 1 {
            acc = mul(acc, base);
        }
        base = mul(base, base);
        n >>= 1;
    }
    acc
}

/// A group of up to [`LANES`] oscillators and their counters.
struct Group {
    coef: Vec<[f64; 8]>,
    lanes: Lanes,
    st: State,
    counters: Vec<Counter>,
    sinks: Vec<DamageSink>,
    buf: Box<Chunk>,
}

impl Group {
    fn new(coef: &[[f64; 8]], beta: f64) -> Result<Self, FdsError> {
        let mut counters = Vec::with_capacity(coef.len());
        let mut sinks = Vec::with_capacity(coef.len());
        for _ in coef {
            counters.push(Counter::new(0.0)?);
            sinks.push(DamageSink::new(beta)?);
        }
        Ok(Group {
            coef: coef.to_vec(),
            lanes: Lanes::new(coef),
            st: State {
                x1: [0.0; LANES],
                x2: [0.0; LANES],
                peak: [0.0; LANES],
            },
            counters,
            sinks,
            buf: Box::new([[0.0; CH + 8]; LANES]),
        })
    }

    /// Step through `seq` (every sample but the last is stepped from, the
    /// last is the one after): the response before each step is counted
    /// when `count`.
    fn steps(&mut self, simd: Simd, seq: &[f64], count: bool) -> Result<(), FdsError> {
        let n = seq.len().saturating_sub(1);
        let mut s = 0;
        while s < n {
            let m = (n - s).min(CH);
            let u = &seq[s..=s + m];
            if count {
                step(simd, &self.lanes, &mut self.st, u, m, Some(&mut self.buf));
                for (l, (c, sink)) in self.counters.iter_mut().zip(&mut self.sinks).enumerate() {
                    c.push(&self.buf[l][..m], sink)?;
                }
            } else {
                step(simd, &self.lanes, &mut self.st, u, m, None);
            }
            s += m;
        }
        Ok(())
    }

    /// Count the present state, the response at the last sample (no step).
    fn emit(&mut self) -> Result<(), FdsError> {
        for (l, (c, sink)) in self.counters.iter_mut().zip(&mut self.sinks).enumerate() {
            let v = self.st.x1[l];
            c.push(&[v], sink)?;
            self.st.peak[l] = self.st.peak[l].max(v.abs());
        }
        Ok(())
    }

    /// Start in the periodic steady state of the block `a` repeated end to
    /// end: the state after one block from rest is `x_n`, and the steady
    /// start `x0 = Phi^n x0 + x_n`.
    fn steady(&mut self, simd: Simd, a: &[f64]) -> Result<(), FdsError> {
        self.steps(simd, a, false)?;
        self.steps(simd, &[a[a.len() - 1], a[0]], false)?;
        for (l, c) in self.coef.iter().enumerate() {
            let p = power2([c[0], c[1], c[2], c[3]], a.len() as u64);
            let (m11, m12, m21, m22) = (1.0 - p[0], -p[1], -p[2], 1.0 - p[3]);
            let det = m11 * m22 - m12 * m21;
            if !(det.is_finite() && det.abs() > 0.0) {
                return Err(FdsError::Input(
                    "a periodic drive needs damped oscillators (q finite); count it with periodic = false".into(),
                ));
            }
            let (y1, y2) = (self.st.x1[l], self.st.x2[l]);
            self.st.x1[l] = (m22 * y1 - m12 * y2) / det;
            self.st.x2[l] = (m11 * y2 - m21 * y1) / det;
        }
        Ok(())
    }

    /// (FDS, ERS) of each oscillator, the block counted `repeats` times.
    fn finish(self, beta: f64, residue: Residue, repeats: u64) -> Result<Vec<(f64, f64)>, FdsError> {
        let mut out = Vec::with_capacity(self.coef.len());
        for (l, (c, mut s)) in self.counters.into_iter().zip(self.sinks).enumerate() {
            let block = c.into_residue(&mut s)?;
            let mut rest = DamageSink::new(beta)?;
            repeat_residue(&block, repeats, residue, &mut rest)?;
            out.push((repeats as f64 * s.damage() + rest.damage(), self.st.peak[l]));
        }
        Ok(out)
    }
}

/// One group over the whole drive: (FDS, ERS) of each oscillator.
fn group(simd: Simd, a: &[f64], coef: &[[f64; 8]], opt: FdsOptions) -> Result<Vec<(f64, f64)>, FdsError> {
    let mut g = Group::new(coef, opt.beta)?;
    if opt.periodic && opt.repeats > 1 {
        // x_0 .. x_{n-1} of the steady state; the step after the last
        // sample takes the block's first
        g.steady(simd, a)?;
        g.steps(simd, a, true)?;
        g.steps(simd, &[a[a.len() - 1], a[0]], true)?;
    } else {
        g.steps(simd, a, true)?;
        g.emit()?;
    }
    g.finish(opt.beta, opt.residue, opt.repeats)
}

/// Checks shared by [`fds_ers`] and [`FdsStream::new`]; the coefficients.
fn setup(fs_hz: f64, f0_hz: &[f64], zeta: f64, opt: &FdsOptions) -> Result<Vec<[f64; 8]>, FdsError> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(FdsError::Input(format!(
            "fs_hz must be finite and > 0 [Hz]; got {fs_hz}"
        )));
    }
    if !(zeta.is_finite() && zeta > 0.0 && zeta < 1.0) {
        return Err(FdsError::Input(format!(
            "the damping ratio must be in (0, 1) (q > 0.5); got {zeta}"
        )));
    }
    if !(opt.beta.is_finite() && opt.beta > 0.0) {
        return Err(FdsError::Rainflow(RainflowError::InvalidBeta(opt.beta)));
    }
    if opt.repeats < 1 {
        return Err(FdsError::Input("repeats must be at least 1".into()));
    }
    if let Some((j, f)) = f0_hz
        .iter()
        .enumerate()
        .find(|(_, &f)| !(f.is_finite() && f > 0.0 && f < fs_hz / 2.0))
    {
        return Err(FdsError::Input(format!(
            "natural frequency {j} is {f} Hz: give f0 in (0, fs_hz / 2 = {} Hz)",
            fs_hz / 2.0
        )));
    }
    let h = 1.0 / fs_hz;
    Ok(f0_hz
        .iter()
        .map(|&f| discretise(2.0 * std::f64::consts::PI * f, zeta, h))
        .collect())
}

fn non_finite(a: &[f64], offset: u64) -> Result<(), FdsError> {
    match first_non_finite(a) {
        Some(k) => Err(FdsError::Rainflow(RainflowError::NonFinite {
            channel: None,
            index: offset + k as u64,
            value: a[k],
        })),
        None => Ok(()),
    }
}

fn spectra(parts: Vec<Vec<(f64, f64)>>) -> Spectra {
    let (fds, ers) = parts.into_iter().flatten().unzip();
    Spectra {
        fds_pseudo_velocity: fds,
        ers_pseudo_velocity: ers,
    }
}

/// The FDS and ERS of a drive pushed in chunks (a file read piece by
/// piece), from rest, the drive counted `repeats` times as passes that each
/// start from rest (`FdsOptions::periodic` is not available: the steady
/// state of a periodic block needs the whole block first). Equal to
/// [`fds_ers`] on the whole drive.
pub struct FdsStream {
    simd: Simd,
    groups: Vec<Group>,
    opt: FdsOptions,
    held: Option<f64>,
    n: u64,
    failed: Option<FdsError>,
}

impl FdsStream {
    /// A stream for oscillators at `f0_hz` [Hz] with damping ratio `zeta`
    /// on a drive sampled at `fs_hz`.
    pub fn new(fs_hz: f64, f0_hz: &[f64], zeta: f64, opt: FdsOptions) -> Result<Self, FdsError> {
        if opt.periodic && opt.repeats > 1 {
            return Err(FdsError::Input(
                "a periodic drive needs the whole block: use fds_ers, or periodic = false".into(),
            ));
        }
        let coef = setup(fs_hz, f0_hz, zeta, &opt)?;
        let groups = coef
            .chunks(LANES)
            .map(|c| Group::new(c, opt.beta))
            .collect::<Result<_, _>>()?;
        Ok(FdsStream {
            simd: Simd::chosen(),
            groups,
            opt,
            held: None,
            n: 0,
            failed: None,
        })
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> u64 {
        self.n
    }

    /// Step and count the next chunk of the drive [m/s^2]. A NaN or
    /// infinite sample is refused with its index (from the first sample
    /// pushed), and the stream is unusable afterwards.
    pub fn push(&mut self, a: &[f64]) -> Result<(), FdsError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if a.is_empty() {
            return Ok(());
        }
        let r = self.push_inner(a);
        if let Err(e) = &r {
            self.failed = Some(e.clone());
        }
        r
    }

    fn push_inner(&mut self, a: &[f64]) -> Result<(), FdsError> {
        non_finite(a, self.n)?;
        let (simd, held) = (self.simd, self.held);
        self.groups.par_iter_mut().try_for_each(|g| -> Result<(), FdsError> {
            if let Some(h) = held {
                g.steps(simd, &[h, a[0]], true)?;
            }
            g.steps(simd, a, true)
        })?;
        self.held = Some(a[a.len() - 1]);
        self.n += a.len() as u64;
        Ok(())
    }

    /// The spectra of everything pushed (at least 2 samples).
    pub fn finish(mut self) -> Result<Spectra, FdsError> {
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        if self.n < 2 {
            return Err(FdsError::Input(format!(
                "the drive needs at least 2 samples; got {}",
                self.n
            )));
        }
        let opt = self.opt;
        let parts = self
            .groups
            .into_par_iter()
            .map(|mut g| {
                g.emit()?;
                g.finish(opt.beta, opt.residue, opt.repeats)
            })
            .collect::<Result<Vec<_>, FdsError>>()?;
        Ok(spectra(parts))
    }
}

/// The FDS and ERS of the pseudo-velocity of oscillators of natural
/// frequencies `f0_hz` and damping ratio `zeta` under the base acceleration
/// `a` [m/s^2] sampled at `fs_hz`, each from rest (or in its periodic steady
/// state, see [`FdsOptions::periodic`]).
pub fn fds_ers(a: &[f64], fs_hz: f64, f0_hz: &[f64], zeta: f64, opt: FdsOptions) -> Result<Spectra, FdsError> {
    let coef = setup(fs_hz, f0_hz, zeta, &opt)?;
    if a.len() < 2 {
        return Err(FdsError::Input(format!(
            "the drive needs at least 2 samples; got {}",
            a.len()
        )));
    }
    non_finite(a, 0)?;
    let simd = Simd::chosen();
    let parts: Vec<Vec<(f64, f64)>> = coef
        .par_chunks(LANES)
        .map(|c| group(simd, a, c, opt))
        .collect::<Result<_, _>>()?;
    Ok(spectra(parts))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(repeats: u64, periodic: bool) -> FdsOptions {
        FdsOptions {
            beta: 3.0,
            residue: Residue::Half,
            repeats,
            periodic,
        }
    }

    /// The pseudo-velocity of the oscillator stepped one sample at a time
    /// with the textbook (unbalanced) state `[z, z']`, from rest; the step
    /// after sample `k` takes `a[(k + 1) % n]` (the last one is never used
    /// when the drive is not periodic).
    fn response(a: &[f64], fs: f64, f0: f64, zeta: f64) -> Vec<f64> {
        let w = 2.0 * std::f64::consts::PI * f0;
        let am = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -w * w,
            (1, 1) => -2.0 * zeta * w,
            _ => 0.0,
        });
        let bm = Mat::from_fn(2, 1, |i, _| if i == 1 { -1.0 } else { 0.0 });
        let (p, ga, gb) = foh_discretise(am.as_ref(), bm.as_ref(), 1.0 / fs);
        let (mut z, mut v) = (0.0, 0.0);
        let mut y = Vec::with_capacity(a.len());
        for k in 0..a.len() {
            y.push(w * z);
            let u1 = a[(k + 1) % a.len()];
            let nz = p[(0, 0)] * z + p[(0, 1)] * v + ga[(0, 0)] * a[k] + gb[(0, 0)] * u1;
            let nv = p[(1, 0)] * z + p[(1, 1)] * v + ga[(1, 0)] * a[k] + gb[(1, 0)] * u1;
            z = nz;
            v = nv;
        }
        y
    }

    fn damage(y: &[f64], repeats: u64) -> f64 {
        crate::damage::pseudo_damage(y, 3.0, Residue::Half, 0.0, repeats)
            .unwrap()
            .damage
    }

    fn drive(n: usize) -> Vec<f64> {
        // a deterministic broadband signal
        let mut s = 12345u64;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s as f64 / u64::MAX as f64) - 0.5
            })
            .collect()
    }

    #[test]
    fn matches_a_plain_oscillator_and_count() {
        let a = drive(5000);
        let f0 = [3.0, 17.0, 40.0, 90.0, 120.0, 150.0, 210.0, 260.0, 333.0, 480.0];
        let s = fds_ers(&a, 1000.0, &f0, 0.05, opts(1, false)).unwrap();
        for (j, &f) in f0.iter().enumerate() {
            let y = response(&a, 1000.0, f, 0.05);
            let (d, e) = (damage(&y, 1), y.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            // the two discretisations (balanced or not) differ in the last
            // digits of the exponential, more at large w0 h: 1.7e-9 at 480 Hz
            let got = s.fds_pseudo_velocity[j];
            assert!((got / d - 1.0).abs() < 1e-8, "f0 {f}: {got} vs {d}");
            assert!((s.ers_pseudo_velocity[j] / e - 1.0).abs() < 1e-8);
        }
    }

    #[test]
    fn periodic_repeats_equal_the_tiled_steady_state() {
        // a block repeated 40 times, stepped from rest: the last repetitions
        // are in the steady state (the transient has decayed by e^-200);
        // the periodic count of 38 blocks equals blocks 3..40 of the tiled
        // response counted as one signal
        let blk = drive(700);
        let tiled: Vec<f64> = (0..40).flat_map(|_| blk.iter().copied()).collect();
        let f0 = [25.0, 80.0];
        let s = fds_ers(&blk, 1000.0, &f0, 0.1, opts(38, true)).unwrap();
        for (j, &f) in f0.iter().enumerate() {
            let y = response(&tiled, 1000.0, f, 0.1);
            let d = damage(&y[2 * blk.len()..], 1);
            let got = s.fds_pseudo_velocity[j];
            assert!((got / d - 1.0).abs() < 1e-9, "f0 {f}: {got} vs {d}");
            let e = y[2 * blk.len()..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!((s.ers_pseudo_velocity[j] / e - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn repeats_from_rest_count_the_one_response_repeated() {
        let a = drive(900);
        let s = fds_ers(&a, 1000.0, &[60.0, 210.0], 0.05, opts(5, false)).unwrap();
        for (j, &f) in [60.0, 210.0].iter().enumerate() {
            let y = response(&a, 1000.0, f, 0.05);
            let tiled: Vec<f64> = (0..5).flat_map(|_| y.iter().copied()).collect();
            let d = damage(&tiled, 1);
            let got = s.fds_pseudo_velocity[j];
            assert!((got / d - 1.0).abs() < 1e-9, "f0 {f}: {got} vs {d}");
        }
    }

    #[test]
    fn a_stream_in_chunks_equals_the_whole_drive() {
        let a = drive(7777);
        let f0 = [4.0, 33.0, 90.0, 150.0, 222.0, 301.0, 370.0, 410.0, 455.0];
        for repeats in [1, 3] {
            let whole = fds_ers(&a, 1000.0, &f0, 0.05, opts(repeats, false)).unwrap();
            let mut st = FdsStream::new(1000.0, &f0, 0.05, opts(repeats, false)).unwrap();
            // chunks of 1, 2, 1500 and the rest, across the 1024-sample chunks
            for piece in [&a[..1], &a[1..3], &a[3..1503], &a[1503..]] {
                st.push(piece).unwrap();
            }
            assert_eq!(st.samples(), a.len() as u64);
            let got = st.finish().unwrap();
            for (j, f) in f0.iter().enumerate() {
                let (x, y) = (got.fds_pseudo_velocity[j], whole.fds_pseudo_velocity[j]);
                assert!((x / y - 1.0).abs() < 1e-12, "f0 {f}: {x} vs {y}");
                assert_eq!(got.ers_pseudo_velocity[j], whole.ers_pseudo_velocity[j]);
            }
        }
        let mut st = FdsStream::new(1000.0, &f0, 0.05, opts(1, false)).unwrap();
        st.push(&a[..10]).unwrap();
        let mut bad = a[10..20].to_vec();
        bad[4] = f64::INFINITY;
        match st.push(&bad) {
            Err(FdsError::Rainflow(RainflowError::NonFinite { index, .. })) => assert_eq!(index, 14),
            other => panic!("{other:?}"),
        }
        assert!(st.push(&a[20..30]).is_err());
        assert!(FdsStream::new(1000.0, &f0, 0.05, opts(2, true)).is_err());
    }

    #[test]
    fn bad_input_is_refused() {
        let a = drive(100);
        assert!(matches!(
            fds_ers(&a, 1000.0, &[600.0], 0.05, opts(1, false)),
            Err(FdsError::Input(_))
        ));
        assert!(matches!(
            fds_ers(&a, 1000.0, &[60.0], 0.0, opts(1, false)),
            Err(FdsError::Input(_))
        ));
        assert!(matches!(
            fds_ers(&a[..1], 1000.0, &[60.0], 0.05, opts(1, false)),
            Err(FdsError::Input(_))
        ));
        let mut b = a.clone();
        b[37] = f64::NAN;
        match fds_ers(&b, 1000.0, &[60.0], 0.05, opts(1, false)) {
            Err(FdsError::Rainflow(RainflowError::NonFinite { index, .. })) => assert_eq!(index, 37),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn every_simd_copy_gives_the_same_bits() {
        let a = drive(3000);
        let coef = [discretise(2.0 * std::f64::consts::PI * 50.0, 0.05, 1e-3)];
        let mut out = Vec::new();
        for s in Simd::available() {
            out.push(group(s, &a, &coef, opts(3, true)).unwrap());
        }
        assert!(out.windows(2).all(|w| w[0] == w[1]));
    }
}
