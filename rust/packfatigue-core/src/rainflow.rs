//! Streaming four-point rainflow counting.
//!
//! The counter works in one pass over the samples, in O(n) time and
//! O(residue) memory:
//!
//! 1. **Turning points.** Reversals of the signal are detected on the fly.
//!    Plateaus (repeated values) are collapsed onto their first sample. The
//!    first and the last sample of the signal are turning points (ASTM
//!    E1049-85). This stage works on blocks of 64 samples by sign masks,
//!    asking for the signal a few kilobytes ahead.
//! 2. **Hysteresis gate** (optional). A reversal smaller than the gate `h`
//!    is ignored: a turning point is confirmed only once the signal has come
//!    back from it by at least `h`. Gating the turning points is the same as
//!    gating the samples, because running extremes only change at turning
//!    points.
//! 3. **Four-point stack.** With the last four points `A B C D` on the
//!    stack, if `|C-B| <= |B-A|` and `|C-B| <= |D-C|` the cycle `B-C` is
//!    closed and `B`, `C` are removed. What is left at the end is the
//!    residue, which is counted by one of the [`Residue`] conventions. The
//!    closed cycles are those of the ASTM E1049-85 three-point method.
//!    On the damage-only path, the pairs the stack would close at once
//!    (a range smaller than the one before it and no larger than the one
//!    after it) are taken out of each chunk's turning points first, four at
//!    a time, in up to three passes ([`prune_pairs`]); the stack sees what
//!    is left.
//!
//! Cycles are handed to a [`CycleSink`]; nothing is materialised unless the
//! sink does it.

use crate::error::RainflowError;

/// Where closed cycles (count 1.0) and half cycles (count 0.5) go.
pub trait CycleSink {
    /// One cycle from value `from` (at sample `start`) to value `to` (at
    /// sample `end`), counted `count` times (1.0 or 0.5).
    fn cycle(&mut self, from: f64, to: f64, start: u64, end: u64, count: f64);

    /// Whether this sink's [`CycleSink::cycle_if`] is branch-free and it
    /// ignores the sample indices. The stack then runs its fast path: the
    /// first closure tests without branches, the top of the stack in
    /// registers, and no index bookkeeping.
    const FAST: bool = false;

    /// A full cycle if `cond`, else nothing.
    #[inline(always)]
    fn cycle_if(&mut self, cond: bool, from: f64, to: f64, start: u64, end: u64) {
        if cond {
            self.cycle(from, to, start, end, 1.0);
        }
    }

    /// End of a batch of [`CycleSink::cycle_if`] calls (a sink may keep a
    /// partial sum until then).
    #[inline(always)]
    fn flush(&mut self) {}

    /// Full cycles given by their ranges only (the fast path hands its
    /// closed cycles over in batches this way).
    fn ranges(&mut self, r: &[f64]) {
        for &x in r {
            self.cycle(0.0, x, 0, 0, 1.0);
        }
    }
}

/// What to do with the residue (the ranges not closed at the end).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Residue {
    /// Each residue range counts as a half cycle (ASTM E1049-85).
    Half,
    /// The residue is ignored.
    Discard,
    /// The residue is closed as if the load were repeated for ever: the
    /// cycles one repetition of the load adds in the steady state, counted as
    /// full cycles.
    Full,
}

impl Residue {
    /// Parse `"half"`, `"discard"` or `"full"`.
    pub fn parse(s: &str) -> Result<Self, RainflowError> {
        match s {
            "half" => Ok(Residue::Half),
            "discard" => Ok(Residue::Discard),
            "full" => Ok(Residue::Full),
            other => Err(RainflowError::UnknownResidue(other.to_string())),
        }
    }
}

/// The four-point stack of turning points (values and sample indices).
///
/// The vectors are kept at least 6 long physically and `n` is the logical
/// length, so the first closure tests can run without branches.
#[derive(Clone, Debug)]
pub struct Stack {
    v: Vec<f64>,
    i: Vec<u64>,
    n: usize,
    /// ranges closed by the fast path, handed to the sink per batch
    closed: Vec<f64>,
}

impl Default for Stack {
    fn default() -> Self {
        Self {
            v: vec![0.0; 6],
            i: vec![0; 6],
            n: 0,
            closed: Vec::new(),
        }
    }
}

impl PartialEq for Stack {
    fn eq(&self, other: &Self) -> bool {
        self.values() == other.values() && self.indices() == other.indices()
    }
}

impl Stack {
    /// An empty stack.
    pub fn new() -> Self {
        Self::default()
    }

    /// Values on the stack, bottom first.
    pub fn values(&self) -> &[f64] {
        &self.v[..self.n]
    }

    /// Sample indices of the values on the stack.
    pub fn indices(&self) -> &[u64] {
        &self.i[..self.n]
    }

    /// Number of points on the stack.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the stack is empty.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    #[inline(always)]
    fn raw_push(&mut self, v: f64, i: u64) {
        if self.n == self.v.len() {
            self.v.push(v);
            self.i.push(i);
        } else {
            self.v[self.n] = v;
            self.i[self.n] = i;
        }
        self.n += 1;
    }

    /// Push a confirmed turning point (it reverses the direction of the top)
    /// and close every cycle it allows.
    #[inline(always)]
    pub fn push_reversal<S: CycleSink>(&mut self, v: f64, i: u64, sink: &mut S) {
        self.raw_push(v, i);
        self.close(sink);
    }

    /// The first two closure tests after a push, without branches: with the
    /// top six points `Y Z A B C D`, the cycle B-C closes if the four-point
    /// rule holds on `A B C D`, and then Z-A closes if it holds on
    /// `Y Z A D`. Both tests read the stack as it is, so they run in
    /// parallel. Returns whether both closed (more may follow).
    #[inline(always)]
    fn close2_branchless<S: CycleSink>(&mut self, sink: &mut S) -> bool {
        #[inline(always)]
        fn rule(a: f64, b: f64, c: f64, d: f64) -> bool {
            let r2 = (c - b).abs();
            (r2 <= (b - a).abs()) & (r2 <= (d - c).abs())
        }
        let n = self.n;
        let m1 = if n >= 4 { n } else { 4 };
        let m2 = if n >= 6 { n } else { 6 };
        let (a, b, c, d) = (self.v[m1 - 4], self.v[m1 - 3], self.v[m1 - 2], self.v[m1 - 1]);
        let (y, z, a2, d2) = (self.v[m2 - 6], self.v[m2 - 5], self.v[m2 - 4], self.v[m2 - 1]);
        let c1 = (n >= 4) & rule(a, b, c, d);
        let c2 = c1 & (n >= 6) & rule(y, z, a2, d2);
        let (ib, ic, id) = (self.i[m1 - 3], self.i[m1 - 2], self.i[m1 - 1]);
        let (iz, ia) = (self.i[m2 - 5], self.i[m2 - 4]);
        sink.cycle_if(c1, b, c, ib, ic);
        sink.cycle_if(c2, z, a2, iz, ia);
        // where D goes: n-5 if both closed, n-3 if one, nowhere otherwise
        let slot = if c2 { m2 - 5 } else { m1 - 3 };
        let keep_v = if c2 { z } else { b };
        let keep_i = if c2 { iz } else { ib };
        self.v[slot] = if c1 { d } else { keep_v };
        self.i[slot] = if c1 { id } else { keep_i };
        self.n = n - 2 * (c1 as usize) - 2 * (c2 as usize);
        c2
    }

    #[inline(always)]
    fn close<S: CycleSink>(&mut self, sink: &mut S) {
        if S::FAST && !self.close2_branchless(sink) {
            return;
        }
        self.close_general(sink);
    }

    /// Close every cycle the top allows, one test at a time.
    #[inline(always)]
    fn close_general<S: CycleSink>(&mut self, sink: &mut S) {
        let mut n = self.n;
        while n >= 4 {
            let a = self.v[n - 4];
            let b = self.v[n - 3];
            let c = self.v[n - 2];
            let d = self.v[n - 1];
            let r2 = (c - b).abs();
            // one branch, not two: `&` on the two tests
            if (r2 <= (b - a).abs()) & (r2 <= (d - c).abs()) {
                sink.cycle(b, c, self.i[n - 3], self.i[n - 2], 1.0);
                self.v[n - 3] = d;
                self.i[n - 3] = self.i[n - 1];
                n -= 2;
                self.n = n;
            } else {
                break;
            }
        }
    }

    /// Push many confirmed reversals (alternating), the fast path for sinks
    /// with [`CycleSink::FAST`]: the top five points and the four ranges
    /// between them live in registers (the points mirrored in memory), so the
    /// first closure test of a push is one subtraction and two comparisons,
    /// without branches. A second closure (rare) goes the general way.
    /// Sample indices are not kept.
    pub fn push_reversals_fast<S: CycleSink>(&mut self, vals: &[f64], sink: &mut S) {
        #[cfg(target_arch = "x86_64")]
        {
            if have_avx2() {
                // SAFETY: AVX2 was detected at run time.
                unsafe { push_reversals_fast_avx2(self, vals, sink) };
                return;
            }
        }
        self.push_reversals_fast_impl(vals, sink);
    }

    /// The body of [`Stack::push_reversals_fast`], inlined into a copy
    /// compiled for AVX2: there, the selects on floats become blends; on the
    /// x86-64 baseline (no SSE4.1) LLVM turns them into branches, which
    /// mispredict on white noise.
    #[inline(always)]
    fn push_reversals_fast_impl<S: CycleSink>(&mut self, vals: &[f64], sink: &mut S) {
        let need = self.n + vals.len() + 1;
        if self.v.len() < need {
            self.v.resize(need, 0.0);
            self.i.resize(need, 0);
        }
        if self.closed.len() < vals.len() + 1 {
            self.closed.resize(vals.len() + 1, 0.0);
        }
        let at = |v: &[f64], n: usize, k: usize| v[n.saturating_sub(k)];
        let mut n = self.n;
        let mut k = 0usize;
        // Y Z A B C = v[n-5..n] (junk below the bottom, masked by n tests)
        let (mut r0, mut r1, mut r2, mut r3, mut r4) = (
            at(&self.v, n, 5),
            at(&self.v, n, 4),
            at(&self.v, n, 3),
            at(&self.v, n, 2),
            at(&self.v, n, 1),
        );
        let (mut q0, mut q1, mut q2, mut q3) = ((r1 - r0).abs(), (r2 - r1).abs(), (r3 - r2).abs(), (r4 - r3).abs());
        for &e in vals {
            // SAFETY: n.saturating_sub(6) <= n < need <= v.len()
            let m6 = unsafe { *self.v.get_unchecked(n.saturating_sub(6)) };
            let d4 = (e - r4).abs();
            let d2 = (e - r2).abs();
            // A B C D: B-C closes if |C-B| <= |B-A| and |C-B| <= |D-C|
            let c1 = (n >= 3) & (q3 <= q2) & (q3 <= d4);
            // then Y Z A D: Z-A closes if |A-Z| <= |Z-Y| and |A-Z| <= |D-A|
            let c2 = c1 & (n >= 5) & (q1 <= q0) & (q1 <= d2);
            // the range of B-C is q3; kept if c1
            // SAFETY: k <= pushes so far < vals.len() + 1 <= closed.len()
            unsafe { *self.closed.get_unchecked_mut(k) = q3 };
            k += c1 as usize;
            // c1 is a coin flip on white noise: ask for selects (LLVM may
            // still make a branch of a group of float selects; measured, the
            // branch-free bit-mask blend was no faster here)
            use std::hint::select_unpredictable as sel;
            let slot = sel(c1, n.wrapping_sub(2), n);
            // SAFETY: c1 needs n >= 3, so slot <= n < need <= v.len()
            unsafe { *self.v.get_unchecked_mut(slot) = e };
            // all from the old values
            let (a0, a1, a2, a3) = (sel(c1, m6, r1), sel(c1, r0, r2), sel(c1, r1, r3), sel(c1, r2, r4));
            let (b0, b1, b2, b3) = (
                sel(c1, (r0 - m6).abs(), q1),
                sel(c1, q0, q2),
                sel(c1, q1, q3),
                sel(c1, d2, d4),
            );
            (r0, r1, r2, r3, r4) = (a0, a1, a2, a3, e);
            (q0, q1, q2, q3) = (b0, b1, b2, b3);
            n = n + 1 - 2 * (c1 as usize);
            if c2 {
                self.n = n;
                self.close_general(sink);
                n = self.n;
                r0 = at(&self.v, n, 5);
                r1 = at(&self.v, n, 4);
                r2 = at(&self.v, n, 3);
                r3 = at(&self.v, n, 2);
                r4 = at(&self.v, n, 1);
                q0 = (r1 - r0).abs();
                q1 = (r2 - r1).abs();
                q2 = (r3 - r2).abs();
                q3 = (r4 - r3).abs();
            }
        }
        self.n = n;
        sink.ranges(&self.closed[..k]);
        sink.flush();
    }

    /// Push any point: a repeated value is skipped, a point that continues
    /// the direction of the top replaces it, anything else is pushed. Used
    /// to join blocks and residues exactly.
    pub fn push_merge<S: CycleSink>(&mut self, v: f64, i: u64, sink: &mut S) {
        let n = self.n;
        if n == 0 {
            self.raw_push(v, i);
            return;
        }
        let top = self.v[n - 1];
        if v == top {
            return;
        }
        if n >= 2 {
            let prev = self.v[n - 2];
            // same direction (signs compared, as a product could underflow)
            if (top > prev) == (v > top) {
                self.v[n - 1] = v;
                self.i[n - 1] = i;
                self.close(sink);
                return;
            }
        }
        self.push_reversal(v, i, sink);
    }

    /// Count the residue as half cycles, one per range between neighbours.
    pub fn half_cycles<S: CycleSink>(&self, sink: &mut S) {
        for k in 1..self.n {
            sink.cycle(self.v[k - 1], self.v[k], self.i[k - 1], self.i[k], 0.5);
        }
    }

    /// The cycles one more repetition of `block` (a residue) adds to this
    /// stack, with the stack updated. Returns the cycles in a list.
    fn replay(&mut self, block: &Stack, out: &mut CycleList) {
        for k in 0..block.n {
            self.push_merge(block.v[k], block.i[k], out);
        }
    }

    /// Close the residue as if the load were repeated: repeat the residue
    /// until the stack no longer changes, and give the cycles of that steady
    /// repetition as full cycles.
    pub fn close_full<S: CycleSink>(&self, sink: &mut S) -> Result<(), RainflowError> {
        let steady = steady_increment(self, self)?;
        steady.1.emit(sink);
        Ok(())
    }
}

/// Repeat `block` (a residue) on top of `start` until the stack state no
/// longer changes; returns the number of replays that were needed, the
/// cycles of the steady replay and the steady stack.
fn steady_increment(start: &Stack, block: &Stack) -> Result<(usize, CycleList, Stack), RainflowError> {
    const MAX_REPLAYS: usize = 64;
    let mut s = start.clone();
    for k in 1..=MAX_REPLAYS {
        let before = s.values().to_vec();
        let mut inc = CycleList::default();
        s.replay(block, &mut inc);
        if s.values() == before {
            return Ok((k, inc, s));
        }
    }
    Err(RainflowError::Internal(
        "the residue did not reach a steady state when repeated".into(),
    ))
}

/// A list of cycles (a sink that stores everything).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CycleList {
    pub from: Vec<f64>,
    pub to: Vec<f64>,
    pub start: Vec<u64>,
    pub end: Vec<u64>,
    pub count: Vec<f64>,
}

impl CycleList {
    /// Number of rows (cycles and half cycles).
    pub fn len(&self) -> usize {
        self.from.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.from.is_empty()
    }

    /// Hand every row to another sink.
    pub fn emit<S: CycleSink>(&self, sink: &mut S) {
        for k in 0..self.len() {
            sink.cycle(self.from[k], self.to[k], self.start[k], self.end[k], self.count[k]);
        }
    }
}

impl CycleSink for CycleList {
    #[inline]
    fn cycle(&mut self, from: f64, to: f64, start: u64, end: u64, count: f64) {
        self.from.push(from);
        self.to.push(to);
        self.start.push(start);
        self.end.push(end);
        self.count.push(count);
    }
}

/// Turning-point detection (no gate).
#[derive(Clone, Debug, PartialEq)]
struct Extractor {
    /// Candidate extreme (the last sample that moved in `dir`).
    last: f64,
    last_i: u64,
    /// +1.0 rising, -1.0 falling, 0.0 not known yet.
    dir: f64,
}

/// Hysteresis gate on turning points.
#[derive(Clone, Debug, PartialEq)]
struct Gate {
    h: f64,
    /// The last point handed on (the top of the stack).
    origin: f64,
    cand: f64,
    cand_i: u64,
    dir: f64,
}

impl Gate {
    #[inline]
    fn feed<S: CycleSink>(&mut self, v: f64, i: u64, stack: &mut Stack, sink: &mut S) {
        if self.dir == 0.0 {
            let d = v - self.origin;
            if d != 0.0 && d.abs() >= self.h {
                self.dir = d.signum();
                self.cand = v;
                self.cand_i = i;
            }
            return;
        }
        let d = v - self.cand;
        if d * self.dir > 0.0 {
            self.cand = v;
            self.cand_i = i;
        } else if d != 0.0 && d.abs() >= self.h {
            stack.push_reversal(self.cand, self.cand_i, sink);
            self.origin = self.cand;
            self.dir = -self.dir;
            self.cand = v;
            self.cand_i = i;
        }
    }

    fn flush<S: CycleSink>(&self, stack: &mut Stack, sink: &mut S) {
        if self.dir != 0.0 {
            stack.push_merge(self.cand, self.cand_i, sink);
        }
    }
}

/// Samples per chunk of the turning-point stage (fits in L1 with its
/// buffers).
const CHUNK: usize = 4096;
/// At most this many passes of [`prune_pairs`] over a chunk's turning points.
const PRUNE_PASSES: usize = 3;
/// Samples per block of the branch-free turning-point scan.
const BLK: usize = 64;

/// How far ahead [samples] the block scans ask for the signal: a stream
/// from memory is about twice as fast with it as with the hardware
/// prefetcher alone on the machines measured (which stops at page ends).
#[cfg(target_arch = "x86_64")]
const PREFETCH: usize = 1024;

/// Ask for the cache lines of the block `PREFETCH` samples ahead of `ptr`
/// (a hint: it never faults, past the end of the signal included).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn prefetch_block(ptr: *const f64) {
    use std::arch::x86_64::*;
    let mut l = 0;
    while l < BLK {
        // SAFETY: a prefetch reads nothing architecturally and cannot fault;
        // the address is only computed (wrapping), never dereferenced.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(ptr.wrapping_add(PREFETCH + l) as *const i8) };
        l += 8;
    }
}

/// Sign bits of the `BLK` steps `w[j+1] - w[j]` (bit j set when negative),
/// and whether every step is finite and non-zero. `w` holds `BLK + 1`
/// samples.
#[inline(always)]
fn step_masks(w: &[f64]) -> (u64, bool) {
    debug_assert!(w.len() > BLK);
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE2 is part of the x86_64 baseline; every load reads
        // w[j..j+2] and w[j+1..j+3] with j + 2 < BLK + 1 <= w.len().
        unsafe {
            use std::arch::x86_64::*;
            let ptr = w.as_ptr();
            prefetch_block(ptr);
            let absmask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fff_ffff_ffff_ffff));
            let inf = _mm_set1_pd(f64::INFINITY);
            let zero = _mm_setzero_pd();
            let mut good = _mm_castsi128_pd(_mm_set1_epi64x(-1));
            let mut signs = 0u64;
            let mut j = 0;
            while j < BLK {
                let a = _mm_loadu_pd(ptr.add(j));
                let b = _mm_loadu_pd(ptr.add(j + 1));
                let st = _mm_sub_pd(b, a);
                signs |= (_mm_movemask_pd(st) as u64) << j;
                let fin = _mm_cmplt_pd(_mm_and_pd(st, absmask), inf);
                let nz = _mm_cmpneq_pd(st, zero);
                good = _mm_and_pd(good, _mm_and_pd(fin, nz));
                j += 2;
            }
            (signs, _mm_movemask_pd(good) == 3)
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut signs = 0u64;
        let mut good = true;
        for j in 0..BLK {
            let st = w[j + 1] - w[j];
            signs |= (st.to_bits() >> 63) << j;
            good &= st.abs() < f64::INFINITY && st != 0.0;
        }
        (signs, good)
    }
}

/// [`step_masks`] with AVX2 (four lanes).
///
/// # Safety
/// The CPU must support AVX2; `w` must hold at least `BLK + 1` samples.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_masks_avx2(w: &[f64]) -> (u64, bool) {
    use std::arch::x86_64::*;
    debug_assert!(w.len() > BLK);
    let ptr = w.as_ptr();
    prefetch_block(ptr);
    let absmask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fff_ffff_ffff_ffff));
    let inf = _mm256_set1_pd(f64::INFINITY);
    let zero = _mm256_setzero_pd();
    let mut good = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    let mut signs = 0u64;
    let mut j = 0;
    while j < BLK {
        let a = _mm256_loadu_pd(ptr.add(j));
        let b = _mm256_loadu_pd(ptr.add(j + 1));
        let st = _mm256_sub_pd(b, a);
        signs |= (_mm256_movemask_pd(st) as u64) << j;
        let fin = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_and_pd(st, absmask), inf);
        let nz = _mm256_cmp_pd::<_CMP_NEQ_UQ>(st, zero);
        good = _mm256_and_pd(good, _mm256_and_pd(fin, nz));
        j += 4;
    }
    (signs, _mm256_movemask_pd(good) == 15)
}

/// [`step_masks_avx2`] that also writes the turning points of the block:
/// with `dirbit` the sign bit of the step before `w[0]`, the values `w[j]`
/// (`j < BLK`) where the sign of the step changes are packed to `out`,
/// and their number is returned with the sign bits and the check. When the
/// check fails, what was written is junk.
///
/// # Safety
/// The CPU must support AVX2; `w` must hold at least `BLK + 1` samples and
/// `out` room for `BLK + 4` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,popcnt")]
unsafe fn turning_points_avx2(w: &[f64], dirbit: u64, out: *mut f64) -> (u64, bool, usize) {
    use std::arch::x86_64::*;
    let (signs, good) = step_masks_avx2(w);
    if !good {
        return (signs, false, 0);
    }
    // bit j: w[j] turns (the sign of step j differs from that of step j - 1)
    let rev = signs ^ ((signs << 1) | dirbit);
    let ptr = w.as_ptr();
    let mut k = 0usize;
    if rev.count_ones() >= 12 {
        // many: four lanes at a time, packed by the table
        let mut j = 0;
        while j < BLK {
            let bits = ((rev >> j) & 15) as i32;
            _mm256_storeu_pd(out.add(k), pack_lanes(_mm256_loadu_pd(ptr.add(j)), bits));
            k += bits.count_ones() as usize;
            j += 4;
        }
    } else {
        // few (smooth signals): one by one
        let mut r = rev;
        while r != 0 {
            *out.add(k) = *ptr.add(r.trailing_zeros() as usize);
            k += 1;
            r &= r - 1;
        }
    }
    (signs, true, k)
}

/// [`Stack::push_reversals_fast`] compiled with AVX2.
///
/// # Safety
/// The CPU must support AVX2.
///
/// The same steps as [`Stack::push_reversals_fast_impl`], written with SSE
/// mask intrinsics: the closure test stays a floating-point mask and the
/// register updates are `blendv`s, so nothing becomes a branch (a scalar
/// float select on a boolean is lowered to a branch by LLVM).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn push_reversals_fast_avx2<S: CycleSink>(st: &mut Stack, vals: &[f64], sink: &mut S) {
    use std::arch::x86_64::*;
    let need = st.n + vals.len() + 1;
    if st.v.len() < need {
        st.v.resize(need, 0.0);
        st.i.resize(need, 0);
    }
    if st.closed.len() < vals.len() + 1 {
        st.closed.resize(vals.len() + 1, 0.0);
    }
    // raw pointers: nothing below reallocates (close_general only shortens)
    let vp = st.v.as_mut_ptr();
    let cp = st.closed.as_mut_ptr();
    let absm = _mm_castsi128_pd(_mm_set1_epi64x(0x7fff_ffff_ffff_ffff));
    let abs = |v: __m128d| _mm_and_pd(v, absm);
    let all = |c: bool| _mm_castsi128_pd(_mm_set1_epi64x(-(c as i64)));
    // SAFETY (every load/store): indices are below `need` as in the
    // generic version: n.saturating_sub(j) <= n < need, slot <= n.
    let ld = |n: usize, j: usize| _mm_load_sd(vp.add(n.saturating_sub(j)));
    let mut n = st.n;
    let mut k = 0usize;
    let (mut r0, mut r1, mut r2, mut r3, mut r4) = (ld(n, 5), ld(n, 4), ld(n, 3), ld(n, 2), ld(n, 1));
    let (mut q0, mut q1, mut q2, mut q3) = (
        abs(_mm_sub_sd(r1, r0)),
        abs(_mm_sub_sd(r2, r1)),
        abs(_mm_sub_sd(r3, r2)),
        abs(_mm_sub_sd(r4, r3)),
    );
    for &e in vals {
        let ev = _mm_set_sd(e);
        let m6 = ld(n, 6);
        let d4 = abs(_mm_sub_sd(ev, r4));
        let d2 = abs(_mm_sub_sd(ev, r2));
        // A B C D: B-C closes if |C-B| <= |B-A| and |C-B| <= |D-C|; then
        // Y Z A D: Z-A closes if |A-Z| <= |Z-Y| and |A-Z| <= |D-A|
        let c1m = _mm_and_pd(_mm_and_pd(_mm_cmple_sd(q3, q2), _mm_cmple_sd(q3, d4)), all(n >= 3));
        let c2m = _mm_and_pd(
            _mm_and_pd(_mm_cmple_sd(q1, q0), _mm_cmple_sd(q1, d2)),
            _mm_and_pd(c1m, all(n >= 5)),
        );
        let c1 = (_mm_movemask_pd(c1m) & 1) as usize;
        let c2 = (_mm_movemask_pd(c2m) & 1) != 0;
        _mm_store_sd(cp.add(k), q3);
        k += c1;
        *vp.add(n.wrapping_sub(2 * c1)) = e;
        // blendv(b, a, mask) takes a where the mask is set
        let bl = |a: __m128d, b: __m128d| _mm_blendv_pd(b, a, c1m);
        let (a0, a1, a2, a3) = (bl(m6, r1), bl(r0, r2), bl(r1, r3), bl(r2, r4));
        let (b0, b1, b2, b3) = (bl(abs(_mm_sub_sd(r0, m6)), q1), bl(q0, q2), bl(q1, q3), bl(d2, d4));
        (r0, r1, r2, r3, r4) = (a0, a1, a2, a3, ev);
        (q0, q1, q2, q3) = (b0, b1, b2, b3);
        n = n + 1 - 2 * c1;
        if c2 {
            // a second closure: the general way (about one push in five)
            st.n = n;
            st.close_general(sink);
            n = st.n;
            (r0, r1, r2, r3, r4) = (ld(n, 5), ld(n, 4), ld(n, 3), ld(n, 2), ld(n, 1));
            (q0, q1, q2, q3) = (
                abs(_mm_sub_sd(r1, r0)),
                abs(_mm_sub_sd(r2, r1)),
                abs(_mm_sub_sd(r3, r2)),
                abs(_mm_sub_sd(r4, r3)),
            );
        }
    }
    st.n = n;
    sink.ranges(&st.closed[..k]);
    sink.flush();
}

/// Take out of the alternating turning points `y` (`m` of them) every pair
/// `y[i], y[i+1]` (`1 <= i <= m - 3`) whose range is smaller than the range
/// before it and no larger than the range after it:
/// `r_i < r_{i-1}` and `r_i <= r_{i+1}` with `r_j = |y[j+1] - y[j]|`.
/// Their ranges are written to `closed`, the points left to `out` (both
/// must hold `y.len() + 4` values). Returns how many points are left and
/// how many ranges were taken.
///
/// Every such pair is a cycle the four-point stack closes itself, and
/// taking it out first changes none of the stack's other cycles nor its
/// residue:
/// - When `y[i+2]` is pushed, `y[i]` and `y[i+1]` are the top two points of
///   the stack: `y[i+1]` was pushed just before, and `y[i]` could only have
///   gone as the second point of a cycle closed by `y[i+1]`, whose range
///   is at least `r_{i-1} > r_i`, which the rule refuses. The point under
///   `y[i]` is at least as far from it as `y[i-1]` (the stack only ever
///   removes pairs lying inside their neighbours), so the rule closes
///   `y[i]-y[i+1]` at once.
/// - `y[i+2]` lies beyond `y[i]` (as `r_{i+1} >= r_i`), so every cycle
///   `y[i]` closed on its push, `y[i+2]` closes as well on the shortened
///   sequence, and the cycles it closes after the pair are the same.
///
/// Two such pairs never share a point (`r_{i-1} <= r_i` and `r_i < r_{i-1}`
/// exclude each other), so the pairs are found independently. On white
/// noise about a quarter of the ranges go this way, at a small fraction of the
/// cost of a push to the stack. Used on the fast (damage) path only: the
/// cycles come out in another order than the stack's.
fn prune_pairs(y: &[f64], out: &mut [f64], closed: &mut [f64]) -> (usize, usize) {
    let m = y.len();
    assert!(out.len() >= m + 4 && closed.len() >= m + 4);
    #[cfg(target_arch = "x86_64")]
    {
        if m >= 8 && have_avx2() {
            // SAFETY: AVX2 was detected at run time; the lengths were checked.
            return unsafe { prune_pairs_avx2(y, out, closed) };
        }
    }
    prune_pairs_from(y, out, closed, 1, 1, 0, false)
}

/// [`prune_pairs`] from pair `i0` on, with `w` points and `k` ranges
/// written so far and `cut` whether `y[i0]` goes (the pair `i0 - 1` was
/// taken). One pair at a time, without branches.
fn prune_pairs_from(
    y: &[f64],
    out: &mut [f64],
    closed: &mut [f64],
    i0: usize,
    w: usize,
    k: usize,
    cut: bool,
) -> (usize, usize) {
    let m = y.len();
    if m < 4 {
        out[..m].copy_from_slice(y);
        return (m, 0);
    }
    out[0] = y[0];
    let (mut w, mut k, mut cut) = (w, k, cut);
    // y1 y2 = y[i], y[i+1]; ranges ra = r_{i-1}, rb = r_i
    let (mut y1, mut y2) = (y[i0], y[i0 + 1]);
    let mut ra = (y1 - y[i0 - 1]).abs();
    let mut rb = (y2 - y1).abs();
    for i in i0..m - 2 {
        let y3 = y[i + 2];
        let rc = (y3 - y2).abs();
        let take = (rb < ra) & (rb <= rc);
        closed[k] = rb;
        k += take as usize;
        out[w] = y1;
        w += !(take | cut) as usize;
        cut = take;
        (y1, y2, ra, rb) = (y2, y3, rb, rc);
    }
    // the last two points: y[m-2] (gone if the last pair was taken), y[m-1]
    out[w] = y1;
    w += !cut as usize;
    out[w] = y2;
    (w + 1, k)
}

/// `PACK[b]`: the 32-bit lane pairs of the `f64` lanes set in `b`, moved to
/// the front (an AVX2 `vpermps` index vector for packing lanes by a mask).
#[cfg(target_arch = "x86_64")]
const PACK: [[i32; 8]; 16] = {
    let mut t = [[0i32; 8]; 16];
    let mut b = 0;
    while b < 16 {
        let mut o = 0;
        let mut l: usize = 0;
        while l < 4 {
            if b & (1 << l) != 0 {
                t[b][2 * o] = 2 * l as i32;
                t[b][2 * o + 1] = 2 * l as i32 + 1;
                o += 1;
            }
            l += 1;
        }
        b += 1;
    }
    t
};

/// The lanes of `v` set in the 4-bit mask `bits`, moved to the front (the
/// others are junk).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn pack_lanes(v: std::arch::x86_64::__m256d, bits: i32) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::*;
    let idx = _mm256_loadu_si256(PACK[(bits & 15) as usize].as_ptr() as *const __m256i);
    _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), idx))
}

/// [`prune_pairs`] four pairs at a time with AVX2: the rule as a lane mask,
/// the ranges taken and the points left packed by a table of lane
/// permutations. The same output as [`prune_pairs_from`], to the bit.
///
/// # Safety
/// The CPU must support AVX2; `y` must hold at least 8 points, `out` and
/// `closed` at least `y.len() + 4`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,popcnt")]
unsafe fn prune_pairs_avx2(y: &[f64], out: &mut [f64], closed: &mut [f64]) -> (usize, usize) {
    use std::arch::x86_64::*;
    let m = y.len();
    debug_assert!(m >= 8 && out.len() >= m + 4 && closed.len() >= m + 4);
    let yp = y.as_ptr();
    let op = out.as_mut_ptr();
    let cp = closed.as_mut_ptr();
    let absm = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fff_ffff_ffff_ffff));
    let pack = |v: __m256d, bits: i32| pack_lanes(v, bits);
    *op = *yp;
    let (mut w, mut k) = (1usize, 0usize);
    let mut carry = 0i32;
    let mut i = 1usize;
    // pairs i..i+4 read y[i-1..i+6]
    while i + 6 <= m {
        let a = _mm256_loadu_pd(yp.add(i - 1));
        let b = _mm256_loadu_pd(yp.add(i));
        let c = _mm256_loadu_pd(yp.add(i + 1));
        let d = _mm256_loadu_pd(yp.add(i + 2));
        let rprev = _mm256_and_pd(_mm256_sub_pd(b, a), absm);
        let r = _mm256_and_pd(_mm256_sub_pd(c, b), absm);
        let rnext = _mm256_and_pd(_mm256_sub_pd(d, c), absm);
        let take = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_LT_OQ>(r, rprev),
            _mm256_cmp_pd::<_CMP_LE_OQ>(r, rnext),
        );
        let tb = _mm256_movemask_pd(take);
        // SAFETY: k + 4 <= i + 3 <= m + 4 and w + 4 <= i + 4 <= m + 4
        _mm256_storeu_pd(cp.add(k), pack(r, tb));
        k += tb.count_ones() as usize;
        let keep = !(tb | (tb << 1) | carry) & 15;
        _mm256_storeu_pd(op.add(w), pack(b, keep));
        w += keep.count_ones() as usize;
        carry = (tb >> 3) & 1;
        i += 4;
    }
    prune_pairs_from(y, out, closed, i, w, k, carry != 0)
}

/// Whether the AVX2 scan can be used on this CPU.
fn have_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// A streaming rainflow counter: feed samples in any chunking with
/// [`Counter::push`], then count the residue with [`Counter::finish`].
#[derive(Clone, Debug)]
pub struct Counter {
    stack: Stack,
    ex: Option<Extractor>,
    gate: Option<Gate>,
    hysteresis: f64,
    n: u64,
    buf_v: Vec<f64>,
    buf_i: Vec<u64>,
    /// The other buffer of [`prune_pairs`], and the ranges it takes out.
    buf_w: Vec<f64>,
    pruned: Vec<f64>,
    /// Set by a bad sample: the counter refuses to go on.
    poisoned: Option<RainflowError>,
    avx2: bool,
}

/// The part of a counter's state that decides its future cycles (values
/// only, no sample indices).
#[derive(Clone, Debug, PartialEq)]
struct StateKey {
    stack: Vec<f64>,
    ex: Option<(f64, f64)>,
    gate: Option<(f64, f64, f64)>,
}

impl Counter {
    /// A new counter. `hysteresis` [signal units] is the gate (0 = none).
    pub fn new(hysteresis: f64) -> Result<Self, RainflowError> {
        if !(hysteresis.is_finite() && hysteresis >= 0.0) {
            return Err(RainflowError::InvalidHysteresis(hysteresis));
        }
        Ok(Self {
            stack: Stack::new(),
            ex: None,
            gate: None,
            hysteresis,
            n: 0,
            buf_v: vec![0.0; CHUNK + 5],
            buf_i: vec![0; CHUNK + 1],
            buf_w: vec![0.0; CHUNK + 5],
            pruned: vec![0.0; CHUNK + 5],
            poisoned: None,
            avx2: have_avx2(),
        })
    }

    /// Samples seen so far.
    pub fn samples(&self) -> u64 {
        self.n
    }

    /// The stack of turning points not closed yet.
    pub fn stack(&self) -> &Stack {
        &self.stack
    }

    fn key(&self) -> StateKey {
        StateKey {
            stack: self.stack.values().to_vec(),
            ex: self.ex.as_ref().map(|e| (e.last, e.dir)),
            gate: self.gate.as_ref().map(|g| (g.origin, g.cand, g.dir)),
        }
    }

    /// Count a chunk of samples. A NaN or infinite sample is refused with
    /// its index (counted from the first sample ever pushed); the counter is
    /// then unusable (its cycles would be those of a truncated signal) and
    /// says so on every further call.
    pub fn push<S: CycleSink>(&mut self, x: &[f64], sink: &mut S) -> Result<(), RainflowError> {
        if let Some(e) = &self.poisoned {
            return Err(e.clone());
        }
        let r = self.push_inner(x, sink);
        if let Err(e) = &r {
            self.poisoned = Some(e.clone());
        }
        r
    }

    fn push_inner<S: CycleSink>(&mut self, x: &[f64], sink: &mut S) -> Result<(), RainflowError> {
        let mut x = x;
        if x.is_empty() {
            return Ok(());
        }
        if self.ex.is_none() {
            // The first sample is a turning point.
            let v = x[0];
            if !v.is_finite() {
                return Err(RainflowError::NonFinite {
                    channel: None,
                    index: self.n,
                    value: v,
                });
            }
            let i = self.n;
            self.stack.push_reversal(v, i, sink);
            self.ex = Some(Extractor {
                last: v,
                last_i: i,
                dir: 0.0,
            });
            if self.hysteresis > 0.0 {
                self.gate = Some(Gate {
                    h: self.hysteresis,
                    origin: v,
                    cand: v,
                    cand_i: i,
                    dir: 0.0,
                });
            }
            self.n += 1;
            x = &x[1..];
        }
        while !x.is_empty() {
            let take = x.len().min(CHUNK);
            let (head, tail) = x.split_at(take);
            let nrev = match if S::FAST {
                self.extract::<false>(head)
            } else {
                self.extract::<true>(head)
            } {
                Ok(k) => k,
                Err(k) => {
                    return Err(RainflowError::NonFinite {
                        channel: None,
                        index: self.n + k as u64,
                        value: head[k],
                    })
                }
            };
            match self.gate.as_mut() {
                None if S::FAST => {
                    // the cycles no push would leave on the stack first
                    // (passes alternate between the two buffers)
                    let mut m = nrev;
                    let (mut from, mut to) = (&mut self.buf_v, &mut self.buf_w);
                    for _ in 0..PRUNE_PASSES {
                        let (left, k) = prune_pairs(&from[..m], to, &mut self.pruned);
                        sink.ranges(&self.pruned[..k]);
                        m = left;
                        std::mem::swap(&mut from, &mut to);
                        if 8 * k < m {
                            break;
                        }
                    }
                    self.stack.push_reversals_fast(&from[..m], sink)
                }
                None => {
                    for k in 0..nrev {
                        self.stack.push_reversal(self.buf_v[k], self.buf_i[k], sink);
                    }
                }
                Some(g) => {
                    for k in 0..nrev {
                        g.feed(self.buf_v[k], self.buf_i[k], &mut self.stack, sink);
                    }
                }
            }
            self.n += take as u64;
            x = tail;
        }
        Ok(())
    }

    /// Find the turning points confirmed in `x` (at most CHUNK samples),
    /// written to the buffers; returns how many, or the position of the
    /// first non-finite sample.
    #[inline]
    fn extract<const IDX: bool>(&mut self, x: &[f64]) -> Result<usize, usize> {
        let ex = self.ex.as_mut().expect("started");
        let base = self.n;
        let len = x.len();
        let mut p = 0usize;
        let mut k = 0usize;
        // Direction not known yet: wait for the first move.
        if ex.dir == 0.0 {
            while p < len {
                let v = x[p];
                if !v.is_finite() {
                    return Err(p);
                }
                let d = v - ex.last;
                p += 1;
                if d != 0.0 {
                    ex.dir = d.signum();
                    ex.last = v;
                    ex.last_i = base + (p - 1) as u64;
                    break;
                }
            }
            if ex.dir == 0.0 {
                return Ok(0);
            }
        }
        let mut last = ex.last;
        let mut last_i = ex.last_i;
        let mut dir = ex.dir;
        let avx2 = self.avx2;
        let bv = &mut self.buf_v;
        let bi = &mut self.buf_i;
        // One sample, with plateaus and the finiteness check.
        macro_rules! scalar {
            ($q:expr) => {{
                let q = $q;
                let xv = x[q];
                if !xv.is_finite() {
                    return Err(q);
                }
                let d = xv - last;
                let rev = d * dir < 0.0;
                bv[k] = last;
                bi[k] = last_i;
                k += rev as usize;
                dir = if rev { -dir } else { dir };
                let mov = d != 0.0;
                last = if mov { xv } else { last };
                last_i = if mov { base + q as u64 } else { last_i };
            }};
        }
        if p == 0 && len > 0 {
            scalar!(0);
            p = 1;
        }
        // Blocks of BLK samples: when every step is finite and non-zero
        // (x[p-1] equals `last` in value), the turning points are where the
        // sign of the step changes, found from bit masks.
        while p + BLK <= len {
            let w = &x[p - 1..p + BLK];
            let dirbit = (dir < 0.0) as u64;
            // values only, with AVX2: the scan also writes the turning
            // points, packed by lanes (their number in `packed`)
            #[cfg(target_arch = "x86_64")]
            let (signs, good, packed) = if !IDX && avx2 {
                // SAFETY: AVX2 was detected at run time; w holds BLK + 1
                // samples; k + BLK + 4 <= p + BLK + 4 <= len + 4 < bv.len()
                let (s, g, n) = unsafe {
                    debug_assert!(k + BLK + 4 <= bv.len());
                    turning_points_avx2(w, dirbit, bv.as_mut_ptr().add(k))
                };
                (s, g, Some(n))
            } else if avx2 {
                // SAFETY: AVX2 was detected at run time; w holds BLK + 1 samples
                let (s, g) = unsafe { step_masks_avx2(w) };
                (s, g, None)
            } else {
                let (s, g) = step_masks(w);
                (s, g, None)
            };
            #[cfg(not(target_arch = "x86_64"))]
            let (signs, good, packed): (u64, bool, Option<usize>) = {
                let (s, g) = step_masks(w);
                (s, g, None)
            };
            if good {
                if let Some(n) = packed {
                    // (w[0] turning is `last`, equal in value)
                    k += n;
                } else {
                    // bit j: the point p+j-1 is a reversal
                    let mut rev = signs ^ ((signs << 1) | dirbit);
                    if rev & 1 != 0 {
                        bv[k] = last;
                        bi[k] = last_i;
                        k += 1;
                        rev &= !1;
                    }
                    while rev != 0 {
                        let q = p + rev.trailing_zeros() as usize - 1;
                        bv[k] = x[q];
                        if IDX {
                            bi[k] = base + q as u64;
                        }
                        k += 1;
                        rev &= rev - 1;
                    }
                }
                last = x[p + BLK - 1];
                last_i = base + (p + BLK - 1) as u64;
                dir = if (signs >> 63) & 1 == 1 { -1.0 } else { 1.0 };
            } else {
                for q in p..p + BLK {
                    scalar!(q);
                }
            }
            p += BLK;
        }
        while p < len {
            scalar!(p);
            p += 1;
        }
        ex.last = last;
        ex.last_i = last_i;
        ex.dir = dir;
        Ok(k)
    }

    /// Push the pending last point: the stack then holds the residue.
    fn flush<S: CycleSink>(&mut self, sink: &mut S) {
        if let Some(ex) = self.ex.as_ref() {
            let (v, i) = (ex.last, ex.last_i);
            match self.gate.as_mut() {
                None => self.stack.push_merge(v, i, sink),
                Some(g) => {
                    if ex.dir != 0.0 {
                        g.feed(v, i, &mut self.stack, sink);
                    }
                    g.flush(&mut self.stack, sink);
                }
            }
        }
        self.ex = None;
        self.gate = None;
    }

    /// End of the signal: count the residue by `residue`. The counter can
    /// not be pushed to again.
    pub fn finish<S: CycleSink>(mut self, residue: Residue, sink: &mut S) -> Result<Stack, RainflowError> {
        if let Some(e) = self.poisoned.take() {
            return Err(e);
        }
        self.flush(sink);
        count_residue(&self.stack, residue, sink)?;
        Ok(self.stack)
    }
}

fn count_residue<S: CycleSink>(stack: &Stack, residue: Residue, sink: &mut S) -> Result<(), RainflowError> {
    match residue {
        Residue::Half => stack.half_cycles(sink),
        Residue::Discard => {}
        Residue::Full => stack.close_full(sink)?,
    }
    Ok(())
}

/// Index of the first NaN or infinite sample.
#[inline]
pub fn first_non_finite(x: &[f64]) -> Option<usize> {
    // vectorisable scan in blocks, then the exact position
    const B: usize = 64;
    let mut p = 0;
    while p < x.len() {
        let e = (p + B).min(x.len());
        let mut ok = true;
        for v in &x[p..e] {
            ok &= v.is_finite();
        }
        if !ok {
            return x[p..e].iter().position(|v| !v.is_finite()).map(|k| p + k);
        }
        p = e;
    }
    None
}

/// Count a whole signal: closed cycles and residue into `sink`.
pub fn count<S: CycleSink>(x: &[f64], residue: Residue, hysteresis: f64, sink: &mut S) -> Result<(), RainflowError> {
    let mut c = Counter::new(hysteresis)?;
    c.push(x, sink)?;
    c.finish(residue, sink)?;
    Ok(())
}

/// Count `x` repeated `repeats` times end to end (as `np.tile(x, repeats)`)
/// at the cost of about one pass over `x`, whatever `repeats`.
///
/// Without a gate the block is counted once; every further repetition is the
/// block's own closed cycles plus the cycles its residue closes with the
/// stack, replayed on the residue alone until the stack repeats itself, after
/// which every repetition adds the same cycles. With a gate the whole block
/// is replayed until the complete counter state repeats. Cycles are handed
/// to `sink` with `weight` times their count, weight being the number of
/// repetitions they stand for.
pub fn count_repeated<S: WeightedSink>(
    x: &[f64],
    repeats: u64,
    residue: Residue,
    hysteresis: f64,
    sink: &mut S,
) -> Result<(), RainflowError> {
    if repeats == 0 || x.is_empty() {
        return Ok(());
    }
    if repeats == 1 {
        return count(
            x,
            residue,
            hysteresis,
            &mut Weighted {
                inner: sink,
                weight: 1.0,
            },
        );
    }
    if let Some(k) = first_non_finite(x) {
        return Err(RainflowError::NonFinite {
            channel: None,
            index: k as u64,
            value: x[k],
        });
    }
    if hysteresis == 0.0 {
        // Block 1: internal cycles (kept as a list to be weighted) and residue.
        let mut c = Counter::new(0.0)?;
        let mut internal = CycleList::default();
        c.push(x, &mut internal)?;
        c.flush(&mut internal);
        let block = c.stack.clone();
        let mut s = c.stack;
        // Blocks 2..: internal + replay of the residue, until steady.
        let mut done = 1u64;
        let mut pending = Vec::new();
        while done < repeats {
            let before = s.values().to_vec();
            let mut inc = CycleList::default();
            s.replay(&block, &mut inc);
            done += 1;
            if s.values() == before {
                // steady: this and every remaining repetition add `inc`
                let rest = (repeats - done + 1) as f64;
                pending.push((inc, rest));
                // every remaining repetition is accounted for
                break;
            }
            pending.push((inc, 1.0));
        }
        internal.emit(&mut Weighted {
            inner: sink,
            weight: repeats as f64,
        });
        for (inc, w) in &pending {
            inc.emit(&mut Weighted {
                inner: sink,
                weight: *w,
            });
        }
        count_residue(
            &s,
            residue,
            &mut Weighted {
                inner: sink,
                weight: 1.0,
            },
        )?;
        return Ok(());
    }
    // With a gate: replay whole blocks until the full state repeats.
    let mut c = Counter::new(hysteresis)?;
    let mut done = 0u64;
    while done < repeats {
        let before = c.key();
        let mut inc = CycleList::default();
        c.push(x, &mut inc)?;
        done += 1;
        if done >= 2 && c.key() == before {
            let rest = (repeats - done + 1) as f64;
            inc.emit(&mut Weighted {
                inner: sink,
                weight: rest,
            });
            break;
        }
        inc.emit(&mut Weighted {
            inner: sink,
            weight: 1.0,
        });
    }
    c.finish(
        residue,
        &mut Weighted {
            inner: sink,
            weight: 1.0,
        },
    )?;
    Ok(())
}

/// A sink that accepts a weight per cycle (how many identical cycles it
/// stands for).
pub trait WeightedSink {
    /// `weight` identical cycles, each counted `count`.
    fn weighted(&mut self, from: f64, to: f64, start: u64, end: u64, count: f64, weight: f64);
}

struct Weighted<'a, S: WeightedSink> {
    inner: &'a mut S,
    weight: f64,
}

impl<S: WeightedSink> CycleSink for Weighted<'_, S> {
    #[inline]
    fn cycle(&mut self, from: f64, to: f64, start: u64, end: u64, count: f64) {
        self.inner.weighted(from, to, start, end, count, self.weight);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ranges(x: &[f64], residue: Residue) -> Vec<(f64, f64)> {
        let mut l = CycleList::default();
        count(x, residue, 0.0, &mut l).unwrap();
        let mut by: Vec<(f64, f64)> = Vec::new();
        for k in 0..l.len() {
            let r = (l.to[k] - l.from[k]).abs();
            match by.iter_mut().find(|(q, _)| *q == r) {
                Some(e) => e.1 += l.count[k],
                None => by.push((r, l.count[k])),
            }
        }
        by.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        by
    }

    /// A step of the 64-bit LCG the tests draw their windows from.
    fn lcg(s: &mut u64) -> u64 {
        *s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        *s
    }

    #[test]
    fn sse2_and_avx2_scans_agree() {
        if !have_avx2() {
            return;
        }
        let mut s = 12345u64;
        for t in 0..2000 {
            let mut w: Vec<f64> = (0..=BLK).map(|_| ((lcg(&mut s) >> 33) % 7) as f64 - 3.0).collect();
            if t % 3 == 0 {
                w[(t / 3) % BLK] = f64::NAN;
            }
            if t % 5 == 0 {
                w[(t / 5) % BLK] = f64::INFINITY;
            }
            // SAFETY: AVX2 detected above
            assert_eq!(step_masks(&w), unsafe { step_masks_avx2(&w) }, "window {t}");
        }
    }

    /// Alternating turning points: steps of alternating sign, of integer
    /// sizes 1..=4 (many ties) or continuous sizes.
    fn alternating(len: usize, seed: u64, ties: bool) -> Vec<f64> {
        let mut s = seed.wrapping_mul(2654435761).wrapping_add(7);
        let mut u = || (lcg(&mut s) >> 11) as f64 / (1u64 << 53) as f64;
        let mut y = vec![0.0f64; len];
        for j in 1..len {
            let size = if ties {
                (u() * 4.0).floor() + 1.0
            } else {
                u() * 3.0 + 1e-3
            };
            y[j] = y[j - 1] + if j % 2 == 0 { size } else { -size };
        }
        y
    }

    /// Sorted bit patterns of the full-cycle ranges and the residue left
    /// by the stack, pushing `y` one turning point at a time.
    fn stack_result(y: &[f64]) -> (Vec<u64>, Vec<f64>) {
        let mut st = Stack::new();
        let mut l = CycleList::default();
        for (j, &v) in y.iter().enumerate() {
            st.push_reversal(v, j as u64, &mut l);
        }
        let mut r: Vec<u64> = (0..l.len()).map(|k| (l.to[k] - l.from[k]).abs().to_bits()).collect();
        r.sort_unstable();
        (r, st.values().to_vec())
    }

    #[test]
    fn pruned_pairs_are_cycles_the_stack_closes() {
        for seed in 0..400u64 {
            let len = (seed as usize * 7) % 300;
            let y = alternating(len, seed, seed % 2 == 0);
            let (want, residue) = stack_result(&y);
            // one, two and three passes, then the stack on what is left
            for passes in 1..=3 {
                let mut cur = y.clone();
                let mut got: Vec<u64> = Vec::new();
                for _ in 0..passes {
                    let mut out = vec![0.0; cur.len() + 4];
                    let mut closed = vec![0.0; cur.len() + 4];
                    let (m, k) = prune_pairs(&cur, &mut out, &mut closed);
                    assert_eq!(cur.len(), m + 2 * k, "two points per pair (seed {seed})");
                    got.extend(closed[..k].iter().map(|r| r.to_bits()));
                    out.truncate(m);
                    cur = out;
                }
                let (rest, res) = stack_result(&cur);
                got.extend(rest);
                got.sort_unstable();
                assert_eq!(got, want, "cycles, seed {seed}, {passes} passes");
                assert_eq!(res, residue, "residue, seed {seed}, {passes} passes");
            }
        }
    }

    #[test]
    fn prune_scalar_and_avx2_agree() {
        if !have_avx2() {
            return;
        }
        for seed in 0..300u64 {
            let y = alternating(8 + (seed as usize * 13) % 500, seed, seed % 3 == 0);
            let n = y.len();
            let (mut o1, mut c1) = (vec![0.0; n + 4], vec![0.0; n + 4]);
            let (mut o2, mut c2) = (vec![0.0; n + 4], vec![0.0; n + 4]);
            let (m1, k1) = prune_pairs_from(&y, &mut o1, &mut c1, 1, 1, 0, false);
            // SAFETY: AVX2 detected above; y holds at least 8 points
            let (m2, k2) = unsafe { prune_pairs_avx2(&y, &mut o2, &mut c2) };
            assert_eq!((m1, k1), (m2, k2), "seed {seed}");
            assert_eq!(o1[..m1], o2[..m2], "points, seed {seed}");
            assert_eq!(c1[..k1], c2[..k2], "ranges, seed {seed}");
        }
    }

    #[test]
    fn packed_turning_points_match_the_mask_scan() {
        if !have_avx2() {
            return;
        }
        let mut s = 99u64;
        for t in 0..3000 {
            let mut w: Vec<f64> = (0..=BLK)
                .map(|_| {
                    let r = lcg(&mut s);
                    let v = ((r >> 33) % 9) as f64 - 4.0;
                    if t % 2 == 0 {
                        v + ((r >> 20) % 1000) as f64 * 1e-3
                    } else {
                        v
                    }
                })
                .collect();
            if t % 7 == 0 {
                w[(t / 7) % BLK] = f64::NAN;
            }
            let dirbit = (t % 4 == 1) as u64;
            let mut out = vec![0.0; BLK + 4];
            // SAFETY: AVX2 detected above; the sizes are as required
            let (signs, good, k) = unsafe { turning_points_avx2(&w, dirbit, out.as_mut_ptr()) };
            assert_eq!((signs, good), step_masks(&w), "window {t}");
            if good {
                let rev = signs ^ ((signs << 1) | dirbit);
                let want: Vec<f64> = (0..BLK).filter(|&j| (rev >> j) & 1 == 1).map(|j| w[j]).collect();
                assert_eq!(out[..k], want[..], "window {t}");
            }
        }
    }

    #[test]
    fn astm_e1049_example() {
        let x = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        assert_eq!(
            ranges(&x, Residue::Half),
            vec![(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
        );
    }

    #[test]
    fn plateaus_and_chunking() {
        let x = [0.0, 0.0, 2.0, 2.0, 2.0, 1.0, 1.0, 3.0, 3.0, -1.0, -1.0];
        let mut one = CycleList::default();
        count(&x, Residue::Half, 0.0, &mut one).unwrap();
        for split in 0..x.len() {
            let mut c = Counter::new(0.0).unwrap();
            let mut l = CycleList::default();
            c.push(&x[..split], &mut l).unwrap();
            c.push(&x[split..], &mut l).unwrap();
            c.finish(Residue::Half, &mut l).unwrap();
            assert_eq!(l, one, "split at {split}");
        }
        // plateau turning points sit on the first sample of the plateau
        // (0 0 2 2 2 1 1 3 3 -1 -1): the closed cycle 2-1 runs from sample 2 to 5
        assert_eq!((one.from[0], one.to[0], one.start[0], one.end[0]), (2.0, 1.0, 2, 5));
    }

    #[test]
    fn degenerate_inputs() {
        assert!(ranges(&[], Residue::Half).is_empty());
        assert!(ranges(&[1.0], Residue::Half).is_empty());
        assert_eq!(ranges(&[1.0, 3.0], Residue::Half), vec![(2.0, 0.5)]);
        assert!(ranges(&[2.0; 50], Residue::Half).is_empty());
    }

    #[test]
    fn non_finite_is_an_error_with_index() {
        let mut x = vec![0.0; 100];
        x[70] = f64::NAN;
        let e = count(&x, Residue::Half, 0.0, &mut CycleList::default()).unwrap_err();
        assert!(matches!(e, RainflowError::NonFinite { index: 70, .. }));
        x[70] = f64::INFINITY;
        assert!(count(&x, Residue::Half, 0.0, &mut CycleList::default()).is_err());
    }

    #[test]
    fn hysteresis_removes_small_reversals() {
        // small ripple of 0.1 on a big triangle: gate 0.5 leaves one range
        let x = [0.0, 5.0, 4.9, 5.05, 0.0];
        let mut l = CycleList::default();
        count(&x, Residue::Half, 0.5, &mut l).unwrap();
        assert_eq!(l.len(), 2);
        assert_eq!(l.from, vec![0.0, 5.05]);
    }

    #[test]
    fn long_monotone_runs_use_the_skip_path() {
        // triangle wave with long ramps: every ramp is one half cycle
        let mut x = Vec::new();
        for k in 0..1000 {
            let t = (k % 200) as f64;
            x.push(if t < 100.0 { t } else { 200.0 - t });
        }
        x.push(0.0);
        let r = ranges(&x, Residue::Half);
        // 4 full cycles of range 100 (closed) + residue
        let total: f64 = r.iter().map(|p| p.1).sum();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].0, 100.0);
        assert!((total - 5.0).abs() < 1e-12, "{r:?}");
    }
}
