//! The stepping kernel of uncoupled modes (the `Modal` method).
//!
//! Each mode `j` obeys `q'' + 2 zeta w q' + w^2 q = f_j`, `f = L u`, and is
//! stepped on its true state `(q, q')` with the exact first-order-hold
//! recursion
//!
//! ```text
//! x_{k+1} = Phi_j x_k + ga_j f_{j,k} + gb_j f_{j,k+1}
//! ```
//!
//! (`ga_j`, `gb_j` the input columns of the discrete FOH matrices). The
//! modes sit in lanes of four (array of structures of arrays, padded with
//! zero modes to a multiple of [`BLOCK`]); the AVX2 copy steps two lanes of
//! four modes side by side through four samples at a time, keeps the state
//! in registers, and writes each mode's history straight into its own row
//! through 4x4 register transposes. The per-mode scalar recursion is bound
//! by the latency of its update; this one by arithmetic throughput.
//!
//! The kernel is compiled twice, for the baseline and with AVX2 + FMA
//! (picked at run time). Both do the same fused multiply-adds in the same
//! order, so they give the same bits.

/// Lanes per vector.
pub(crate) const LANES: usize = 4;
/// Modes stepped together: two vectors.
pub(crate) const BLOCK: usize = 2 * LANES;
/// Coefficients per mode: `p11, p12, p21, p22, ga0, ga1, gb0, gb1`.
const NC: usize = 8;

/// The per-mode coefficients of the modal kernel, padded to a multiple of
/// [`BLOCK`] modes (padding modes have all coefficients zero and stay at
/// rest).
#[derive(Clone, Debug)]
pub(crate) struct ModalPath {
    /// Number of real modes.
    pub nm: usize,
    /// Padded number of modes.
    pub nmp: usize,
    /// Number of inputs.
    pub m: usize,
    /// Coefficients by lane: `co[(g * NC + c) * LANES + lane]` for mode
    /// `g * LANES + lane`.
    co: Vec<f64>,
    /// `L` by lane: `l[(g * m + k) * LANES + lane] = L[g * LANES + lane, k]`.
    l: Vec<f64>,
}

impl ModalPath {
    /// `coeffs[j] = [p11, p12, p21, p22, ga0, ga1, gb0, gb1]` of mode `j`,
    /// `l(j, k)` the modal input `L`.
    pub fn new(coeffs: &[[f64; 8]], m: usize, l: impl Fn(usize, usize) -> f64) -> Self {
        let nm = coeffs.len();
        let nmp = nm.div_ceil(BLOCK) * BLOCK;
        let mut co = vec![0.0; nmp * NC];
        let mut lv = vec![0.0; nmp * m];
        for (j, cj) in coeffs.iter().enumerate() {
            let (g, lane) = (j / LANES, j % LANES);
            for (c, &v) in cj.iter().enumerate() {
                co[(g * NC + c) * LANES + lane] = v;
            }
            for k in 0..m {
                lv[(g * m + k) * LANES + lane] = l(j, k);
            }
        }
        Self { nm, nmp, m, co, l: lv }
    }

    fn coeff(&self, j: usize, c: usize) -> f64 {
        self.co[((j / LANES) * NC + c) * LANES + j % LANES]
    }

    fn input(&self, j: usize, k: usize) -> f64 {
        self.l[((j / LANES) * self.m + k) * LANES + j % LANES]
    }

    /// The subset of modes `modes` (in that order).
    pub fn subset(&self, modes: &[usize]) -> Self {
        let coeffs: Vec<[f64; 8]> = modes
            .iter()
            .map(|&j| std::array::from_fn(|c| self.coeff(j, c)))
            .collect();
        Self::new(&coeffs, self.m, |j, k| self.input(modes[j], k))
    }

    /// The modal forces `f = L u` of one sample `u` (`m` values) into `f`
    /// (`nmp` values), in the order of the kernel: `f = l_0 u_0`, then
    /// `f = l_k u_k + f` fused.
    pub fn forces(&self, u: &[f64], f: &mut [f64]) {
        for (j, fj) in f.iter_mut().enumerate().take(self.nmp) {
            *fj = if self.m == 0 {
                0.0
            } else {
                let mut s = self.input(j, 0) * u[0];
                for (k, &uk) in u.iter().enumerate().take(self.m).skip(1) {
                    s = self.input(j, k).mul_add(uk, s);
                }
                s
            };
        }
    }

    /// Step the samples `u` (one slice per input, sample `i` of input `k`
    /// at `u[k][i]`, `len` samples) from the state `x` (`2 nmp`: `q` then `q'`) and the force `f_prev`
    /// (`nmp`) of the sample before the first. The state after sample `i`
    /// goes to `q_rows[j][i]` and, when given, `v_rows[j][i]`, one row per
    /// padded mode; the last state and force are left in `x` and `f_prev`.
    pub fn run(
        &self,
        u: &[&[f64]],
        len: usize,
        x: &mut [f64],
        f_prev: &mut [f64],
        q_rows: &mut [&mut [f64]],
        v_rows: Option<&mut [&mut [f64]]>,
    ) {
        let nmp = self.nmp;
        assert!(u.len() == self.m && u.iter().all(|r| r.len() >= len), "input too short");
        assert!(x.len() == 2 * nmp && f_prev.len() == nmp, "state of the wrong size");
        assert!(q_rows.len() == nmp && q_rows.iter().all(|r| r.len() >= len), "q rows");
        if let Some(v) = v_rows.as_ref() {
            assert!(v.len() == nmp && v.iter().all(|r| r.len() >= len), "v rows");
        }
        #[cfg(target_arch = "x86_64")]
        {
            if have_avx2() {
                let qp: Vec<*mut f64> = q_rows.iter_mut().map(|r| r.as_mut_ptr()).collect();
                let vp: Option<Vec<*mut f64>> = v_rows.map(|v| v.iter_mut().map(|r| r.as_mut_ptr()).collect());
                // SAFETY: AVX2 and FMA are available (checked just above);
                // the sizes are asserted above and every row pointer is
                // valid for `len` writes and distinct (distinct `&mut`).
                unsafe { run_avx2(self, u, len, x, f_prev, &qp, vp.as_deref()) };
                return;
            }
        }
        run_generic(self, u, len, x, f_prev, q_rows, v_rows);
    }
}

fn have_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// States smaller than this in magnitude are set to zero after each step.
///
/// A state decaying under zero input (a drive padded with zeros, the end of
/// a road) would otherwise reach the subnormal numbers below 2.2e-308, on
/// which every arithmetic operation is some 100 times slower: a whole
/// simulation ran 24x slower. Nothing in a simulation in SI units is
/// meaningful at 1e-250, and a state cannot go from above it to subnormal
/// in one step unless its mode decays by 1e-58 per step. NaN is kept.
pub(crate) const TINY: f64 = 1e-250;

/// `x`, or zero if `|x| < TINY` (see [`TINY`]).
#[inline(always)]
pub(crate) fn flush(x: f64) -> f64 {
    if x.abs() < TINY {
        0.0
    } else {
        x
    }
}

/// [`flush`] on four lanes: the same results, bit for bit.
///
/// # Safety
/// AVX must be available.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn flush4(x: std::arch::x86_64::__m256d) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::*;
    let abs = _mm256_and_pd(x, _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fff_ffff_ffff_ffff)));
    // ordered: false for NaN, which is kept
    let small = _mm256_cmp_pd::<_CMP_LT_OQ>(abs, _mm256_set1_pd(TINY));
    _mm256_andnot_pd(small, x)
}

/// One step of one mode, the order both copies use:
/// `q' = p11 q + (p12 v + (gb0 f + ga0 f_prev))` with fused multiply-adds,
/// innermost first (and likewise `v'`): the state terms come last so that
/// the dependency on the previous step is one or two fused operations.
/// Then both are [`flush`]ed.
#[inline(always)]
fn step_one(c: &[f64; NC], q: f64, v: f64, fp: f64, f: f64) -> (f64, f64) {
    let qn = c[0].mul_add(q, c[1].mul_add(v, c[6].mul_add(f, c[4] * fp)));
    let vn = c[2].mul_add(q, c[3].mul_add(v, c[7].mul_add(f, c[5] * fp)));
    (flush(qn), flush(vn))
}

/// The portable copy: mode by mode.
fn run_generic(
    mp: &ModalPath,
    u: &[&[f64]],
    len: usize,
    x: &mut [f64],
    f_prev: &mut [f64],
    q_rows: &mut [&mut [f64]],
    mut v_rows: Option<&mut [&mut [f64]]>,
) {
    let (nmp, m) = (mp.nmp, mp.m);
    for j in 0..nmp {
        let c: [f64; NC] = std::array::from_fn(|ci| mp.coeff(j, ci));
        let lj: Vec<f64> = (0..m).map(|k| mp.input(j, k)).collect();
        let (mut q, mut v, mut fp) = (x[j], x[nmp + j], f_prev[j]);
        for i in 0..len {
            let f = if m == 0 {
                0.0
            } else {
                let mut s = lj[0] * u[0][i];
                for k in 1..m {
                    s = lj[k].mul_add(u[k][i], s);
                }
                s
            };
            (q, v) = step_one(&c, q, v, fp, f);
            fp = f;
            q_rows[j][i] = q;
            if let Some(vr) = v_rows.as_deref_mut() {
                vr[j][i] = v;
            }
        }
        x[j] = q;
        x[nmp + j] = v;
        f_prev[j] = fp;
    }
}

/// [`step_one`] for a vector of four modes whose coefficients start at `c`
/// (`NC` vectors of four).
///
/// # Safety
/// AVX2 and FMA must be available; `c` is valid for `NC * LANES` reads.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn step_lanes(
    c: *const f64,
    q: std::arch::x86_64::__m256d,
    v: std::arch::x86_64::__m256d,
    fp: std::arch::x86_64::__m256d,
    f: std::arch::x86_64::__m256d,
) -> (std::arch::x86_64::__m256d, std::arch::x86_64::__m256d) {
    use std::arch::x86_64::*;
    let k = |idx: usize| _mm256_loadu_pd(c.add(idx * LANES));
    let qn = _mm256_fmadd_pd(
        k(0),
        q,
        _mm256_fmadd_pd(k(1), v, _mm256_fmadd_pd(k(6), f, _mm256_mul_pd(k(4), fp))),
    );
    let vn = _mm256_fmadd_pd(
        k(2),
        q,
        _mm256_fmadd_pd(k(3), v, _mm256_fmadd_pd(k(7), f, _mm256_mul_pd(k(5), fp))),
    );
    (flush4(qn), flush4(vn))
}

/// The AVX2 + FMA copy: two vectors of four modes through four samples at
/// a time, the same operations per mode in the same order.
///
/// # Safety
/// AVX2 and FMA must be available; `x` holds `2 nmp` values, `f_prev`
/// `nmp`, `u` at least `len m`; `q_rows` (and `v_rows`) hold `nmp`
/// distinct pointers, each valid for `len` writes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2(
    mp: &ModalPath,
    u: &[&[f64]],
    len: usize,
    x: &mut [f64],
    f_prev: &mut [f64],
    q_rows: &[*mut f64],
    v_rows: Option<&[*mut f64]>,
) {
    use std::arch::x86_64::*;
    let (nmp, m) = (mp.nmp, mp.m);
    let up: Vec<*const f64> = u.iter().map(|r| r.as_ptr()).collect();
    let up = up.as_ptr();
    for blk in 0..nmp / BLOCK {
        let (g0, g1) = (2 * blk, 2 * blk + 1);
        let (o0, o1) = (g0 * LANES, g1 * LANES);
        let c0 = mp.co.as_ptr().add(g0 * NC * LANES);
        let c1 = mp.co.as_ptr().add(g1 * NC * LANES);
        let l0 = mp.l.as_ptr().add(g0 * m * LANES);
        let l1 = mp.l.as_ptr().add(g1 * m * LANES);
        let (mut a0, mut b0, mut fp0) = (
            _mm256_loadu_pd(x.as_ptr().add(o0)),
            _mm256_loadu_pd(x.as_ptr().add(nmp + o0)),
            _mm256_loadu_pd(f_prev.as_ptr().add(o0)),
        );
        let (mut a1, mut b1, mut fp1) = (
            _mm256_loadu_pd(x.as_ptr().add(o1)),
            _mm256_loadu_pd(x.as_ptr().add(nmp + o1)),
            _mm256_loadu_pd(f_prev.as_ptr().add(o1)),
        );
        // one sample of both vectors; returns (q0, v0, q1, v1)
        let step = |i: usize,
                    a0: &mut __m256d,
                    b0: &mut __m256d,
                    fp0: &mut __m256d,
                    a1: &mut __m256d,
                    b1: &mut __m256d,
                    fp1: &mut __m256d| {
            let (mut f0, mut f1) = (_mm256_setzero_pd(), _mm256_setzero_pd());
            if m > 0 {
                let u0 = _mm256_set1_pd(*(*up).add(i));
                f0 = _mm256_mul_pd(_mm256_loadu_pd(l0), u0);
                f1 = _mm256_mul_pd(_mm256_loadu_pd(l1), u0);
                for k in 1..m {
                    let uk = _mm256_set1_pd(*(*up.add(k)).add(i));
                    f0 = _mm256_fmadd_pd(_mm256_loadu_pd(l0.add(k * LANES)), uk, f0);
                    f1 = _mm256_fmadd_pd(_mm256_loadu_pd(l1.add(k * LANES)), uk, f1);
                }
            }
            let (q0, v0) = step_lanes(c0, *a0, *b0, *fp0, f0);
            let (q1, v1) = step_lanes(c1, *a1, *b1, *fp1, f1);
            (*a0, *b0, *fp0, *a1, *b1, *fp1) = (q0, v0, f0, q1, v1, f1);
        };
        let mut i = 0;
        while i + 4 <= len {
            let z = _mm256_setzero_pd();
            let (mut q0s, mut v0s, mut q1s, mut v1s) = ([z; 4], [z; 4], [z; 4], [z; 4]);
            for s in 0..4 {
                step(i + s, &mut a0, &mut b0, &mut fp0, &mut a1, &mut b1, &mut fp1);
                q0s[s] = a0;
                v0s[s] = b0;
                q1s[s] = a1;
                v1s[s] = b1;
            }
            store_t4(q_rows, o0, i, q0s);
            store_t4(q_rows, o1, i, q1s);
            if let Some(vr) = v_rows {
                store_t4(vr, o0, i, v0s);
                store_t4(vr, o1, i, v1s);
            }
            i += 4;
        }
        while i < len {
            step(i, &mut a0, &mut b0, &mut fp0, &mut a1, &mut b1, &mut fp1);
            let mut t = [0.0; LANES];
            for (vec, o, rows) in [
                (a0, o0, Some(q_rows)),
                (a1, o1, Some(q_rows)),
                (b0, o0, v_rows),
                (b1, o1, v_rows),
            ] {
                if let Some(rows) = rows {
                    _mm256_storeu_pd(t.as_mut_ptr(), vec);
                    for (lane, &tv) in t.iter().enumerate() {
                        *rows[o + lane].add(i) = tv;
                    }
                }
            }
            i += 1;
        }
        _mm256_storeu_pd(x.as_mut_ptr().add(o0), a0);
        _mm256_storeu_pd(x.as_mut_ptr().add(nmp + o0), b0);
        _mm256_storeu_pd(f_prev.as_mut_ptr().add(o0), fp0);
        _mm256_storeu_pd(x.as_mut_ptr().add(o1), a1);
        _mm256_storeu_pd(x.as_mut_ptr().add(nmp + o1), b1);
        _mm256_storeu_pd(f_prev.as_mut_ptr().add(o1), fp1);
    }
}

/// The portable and the AVX2 copy of the kernel on the same modes and
/// input, for the tests (they must agree to the bit): each returns the
/// `q` rows then the `v` rows, `2 nm x len` row-major. `coeffs` as for
/// [`ModalPath::new`], `l` the modal input `nm x m` row-major, `u`
/// sample-major. Without AVX2 the second copy is the portable one again.
#[doc(hidden)]
pub fn run_both_for_tests(coeffs: &[[f64; 8]], l: &[f64], m: usize, u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mp = ModalPath::new(coeffs, m, |j, k| l[j * m + k]);
    let nm = coeffs.len();
    let len = u.len().checked_div(m).unwrap_or(0);
    let ur: Vec<Vec<f64>> = (0..m).map(|k| (0..len).map(|i| u[i * m + k]).collect()).collect();
    let u: Vec<&[f64]> = ur.iter().map(|r| r.as_slice()).collect();
    let u = u.as_slice();
    let run = |avx: bool| -> Vec<f64> {
        let mut x = vec![0.0; 2 * mp.nmp];
        let mut fp = vec![0.0; mp.nmp];
        let mut qb = vec![0.0; mp.nmp * len];
        let mut vb = vec![0.0; mp.nmp * len];
        {
            let mut qr: Vec<&mut [f64]> = qb.chunks_exact_mut(len.max(1)).collect();
            let mut vr: Vec<&mut [f64]> = vb.chunks_exact_mut(len.max(1)).collect();
            if len == 0 {
                return Vec::new();
            }
            if avx {
                mp.run(u, len, &mut x, &mut fp, &mut qr, Some(&mut vr));
            } else {
                run_generic(&mp, u, len, &mut x, &mut fp, &mut qr, Some(&mut vr));
            }
        }
        let mut out = qb[..nm * len].to_vec();
        out.extend_from_slice(&vb[..nm * len]);
        out
    };
    (run(false), run(true))
}

// ---------------------------------------------------------------------------
// the kernel of complex modes

/// Lanes of the block kernel's layout: one AVX-512 vector (the AVX2 copy
/// takes each group as two vectors of four).
pub(crate) const BLANES: usize = 8;

/// Which copy of a kernel runs: all give the same bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simd {
    /// The baseline build, for any x86-64 or other target.
    Portable,
    /// AVX2 + FMA.
    Avx2,
    /// AVX-512 (F).
    Avx512,
}

impl Simd {
    /// The fastest copy this CPU runs (detected once).
    pub fn best() -> Self {
        static BEST: std::sync::OnceLock<Simd> = std::sync::OnceLock::new();
        *BEST.get_or_init(|| *Self::available().last().expect("the portable copy is always there"))
    }

    /// Every copy this CPU runs, portable first.
    pub fn available() -> Vec<Self> {
        [Self::Portable, Self::Avx2, Self::Avx512]
            .into_iter()
            .filter(|s| s.runs_here())
            .collect()
    }

    /// Whether this CPU runs this copy.
    pub fn runs_here(self) -> bool {
        match self {
            Self::Portable => true,
            Self::Avx2 => have_avx2(),
            Self::Avx512 => have_avx2() && have_avx512(),
        }
    }
}

fn have_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The stepping kernel of a block-diagonal transition (the `ComplexModal`
/// method, and the parts of a split system): `n2` real 2x2 blocks
/// `[[p11, p12], [p21, p22]]` for conjugate pairs and 1x1 blocks for real
/// eigenvalues (stored two to a block, with zero coupling), stepped on
/// `xi_{k+1} = Phi xi_k + H u_k` with the forcing rows `H` of each slot.
/// Blocks sit in groups of [`BLANES`] (padded with zero blocks), the
/// states written sample-major for the output products. The AVX-512 copy
/// steps up to three groups side by side, sample by sample (their
/// recursions are independent chains, so the loop is bound by arithmetic
/// throughput, not by the latency of one update); the AVX2 copy steps one
/// vector of four blocks through the whole chunk at a time.
#[derive(Clone, Debug)]
pub(crate) struct BlockPath {
    /// Padded number of blocks.
    pub nbp: usize,
    /// Number of inputs.
    pub m: usize,
    /// `co[(g * 4 + c) * BLANES + lane]`, `c` in `p11, p12, p21, p22`.
    co: Vec<f64>,
    /// Forcing rows of the first and second slot of each block:
    /// `ha[(g * m + k) * BLANES + lane]`.
    ha: Vec<f64>,
    hb: Vec<f64>,
}

impl BlockPath {
    /// `blocks[j] = [p11, p12, p21, p22]`, `ha(j, k)` and `hb(j, k)` the
    /// forcing of the two slots of block `j` by input `k`.
    pub fn new(
        blocks: &[[f64; 4]],
        m: usize,
        ha: impl Fn(usize, usize) -> f64,
        hb: impl Fn(usize, usize) -> f64,
    ) -> Self {
        let nb = blocks.len();
        let nbp = nb.div_ceil(BLANES) * BLANES;
        let mut co = vec![0.0; nbp * 4];
        let mut hav = vec![0.0; nbp * m];
        let mut hbv = vec![0.0; nbp * m];
        for (j, bj) in blocks.iter().enumerate() {
            let (g, lane) = (j / BLANES, j % BLANES);
            for (c, &v) in bj.iter().enumerate() {
                co[(g * 4 + c) * BLANES + lane] = v;
            }
            for k in 0..m {
                hav[(g * m + k) * BLANES + lane] = ha(j, k);
                hbv[(g * m + k) * BLANES + lane] = hb(j, k);
            }
        }
        Self {
            nbp,
            m,
            co,
            ha: hav,
            hb: hbv,
        }
    }

    fn coeff(&self, j: usize, c: usize) -> f64 {
        self.co[((j / BLANES) * 4 + c) * BLANES + j % BLANES]
    }

    fn forcing(&self, h: &[f64], j: usize, k: usize) -> f64 {
        h[((j / BLANES) * self.m + k) * BLANES + j % BLANES]
    }

    /// Step `len` samples: `u[k][i]` is input `k` at the sample *before*
    /// step `i`; `x` (`2 nbp`: first
    /// slots then second slots) is the state before the first step and is
    /// left at the last. The state after step `i` goes to
    /// `out[i * 2 nbp..(i + 1) * 2 nbp]` (sample-major, same slot order).
    pub fn run(&self, u: &[&[f64]], len: usize, x: &mut [f64], out: &mut [f64]) {
        self.run_with(Simd::best(), u, len, x, out);
    }

    /// [`BlockPath::run`] on a given copy (one of [`Simd::available`]).
    pub fn run_with(&self, simd: Simd, u: &[&[f64]], len: usize, x: &mut [f64], out: &mut [f64]) {
        let nbp = self.nbp;
        assert!(u.len() == self.m && u.iter().all(|r| r.len() >= len), "input too short");
        assert!(x.len() == 2 * nbp, "state of the wrong size");
        assert!(out.len() >= 2 * nbp * len, "output too short");
        assert!(simd.runs_here(), "{simd:?} is not available on this CPU");
        match simd {
            Simd::Portable => block_generic(self, u, len, x, out),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: AVX2 and FMA are available (asserted above); the
            // sizes are asserted above.
            Simd::Avx2 => unsafe { block_avx2(self, u, len, x, out) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: AVX-512 F is available (asserted above); the sizes
            // are asserted above.
            Simd::Avx512 => unsafe { block_avx512(self, u, len, x, out) },
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("only the portable copy exists on this target"),
        }
    }
}

/// One step of one block, the order every copy uses:
/// `a' = p11 a + (p12 b + fa)`, `b' = p21 a + (p22 b + fb)`, fused, then
/// [`flush`]ed.
#[inline(always)]
fn block_one(c: &[f64; 4], a: f64, b: f64, fa: f64, fb: f64) -> (f64, f64) {
    (
        flush(c[0].mul_add(a, c[1].mul_add(b, fa))),
        flush(c[2].mul_add(a, c[3].mul_add(b, fb))),
    )
}

fn block_generic(bp: &BlockPath, u: &[&[f64]], len: usize, x: &mut [f64], out: &mut [f64]) {
    let (nbp, m) = (bp.nbp, bp.m);
    for j in 0..nbp {
        let c: [f64; 4] = std::array::from_fn(|ci| bp.coeff(j, ci));
        let ha: Vec<f64> = (0..m).map(|k| bp.forcing(&bp.ha, j, k)).collect();
        let hb: Vec<f64> = (0..m).map(|k| bp.forcing(&bp.hb, j, k)).collect();
        let (mut a, mut b) = (x[j], x[nbp + j]);
        for i in 0..len {
            let (mut fa, mut fb) = (0.0, 0.0);
            if m > 0 {
                fa = ha[0] * u[0][i];
                fb = hb[0] * u[0][i];
                for k in 1..m {
                    fa = ha[k].mul_add(u[k][i], fa);
                    fb = hb[k].mul_add(u[k][i], fb);
                }
            }
            (a, b) = block_one(&c, a, b, fa, fb);
            out[i * 2 * nbp + j] = a;
            out[i * 2 * nbp + nbp + j] = b;
        }
        x[j] = a;
        x[nbp + j] = b;
    }
}

/// # Safety
/// AVX2 and FMA must be available; `x` holds `2 nbp` values, `u` at least
/// `len m`, `out` at least `2 nbp len`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn block_avx2(bp: &BlockPath, u: &[&[f64]], len: usize, x: &mut [f64], out: &mut [f64]) {
    use std::arch::x86_64::*;
    let (nbp, m) = (bp.nbp, bp.m);
    let up: Vec<*const f64> = u.iter().map(|r| r.as_ptr()).collect();
    let up = up.as_ptr();
    let op = out.as_mut_ptr();
    // one vector of four blocks (half a group) at a time through the
    // chunk, four samples per round: the forcing of the four (independent
    // chains of fused multiply-adds) first, then the four steps
    for q in 0..nbp / LANES {
        let o = q * LANES;
        // the half `q % 2` of group `q / 2`
        let (g, half) = (q / 2, (q % 2) * LANES);
        let cg = bp.co.as_ptr().add(g * 4 * BLANES + half);
        let (p11, p12, p21, p22) = (
            _mm256_loadu_pd(cg),
            _mm256_loadu_pd(cg.add(BLANES)),
            _mm256_loadu_pd(cg.add(2 * BLANES)),
            _mm256_loadu_pd(cg.add(3 * BLANES)),
        );
        let ha = bp.ha.as_ptr().add(g * m * BLANES + half);
        let hb = bp.hb.as_ptr().add(g * m * BLANES + half);
        let mut a = _mm256_loadu_pd(x.as_ptr().add(o));
        let mut b = _mm256_loadu_pd(x.as_ptr().add(nbp + o));
        let forcing = |i: usize| -> (__m256d, __m256d) {
            if m == 0 {
                return (_mm256_setzero_pd(), _mm256_setzero_pd());
            }
            let u0 = _mm256_set1_pd(*(*up).add(i));
            let mut fa = _mm256_mul_pd(_mm256_loadu_pd(ha), u0);
            let mut fb = _mm256_mul_pd(_mm256_loadu_pd(hb), u0);
            for k in 1..m {
                let uk = _mm256_set1_pd(*(*up.add(k)).add(i));
                fa = _mm256_fmadd_pd(_mm256_loadu_pd(ha.add(k * BLANES)), uk, fa);
                fb = _mm256_fmadd_pd(_mm256_loadu_pd(hb.add(k * BLANES)), uk, fb);
            }
            (fa, fb)
        };
        let mut i = 0;
        while i < len {
            let r = (len - i).min(4);
            let z = (_mm256_setzero_pd(), _mm256_setzero_pd());
            let mut f = [z; 4];
            if r == 4 && m > 0 {
                // four interleaved chains, each in the order of `forcing`
                let mut fa = [_mm256_setzero_pd(); 4];
                let mut fb = [_mm256_setzero_pd(); 4];
                let (h0a, h0b) = (_mm256_loadu_pd(ha), _mm256_loadu_pd(hb));
                let r0 = *up;
                for s in 0..4 {
                    let u0 = _mm256_set1_pd(*r0.add(i + s));
                    fa[s] = _mm256_mul_pd(h0a, u0);
                    fb[s] = _mm256_mul_pd(h0b, u0);
                }
                for k in 1..m {
                    let rk = *up.add(k);
                    let (hka, hkb) = (_mm256_loadu_pd(ha.add(k * BLANES)), _mm256_loadu_pd(hb.add(k * BLANES)));
                    for s in 0..4 {
                        let uk = _mm256_set1_pd(*rk.add(i + s));
                        fa[s] = _mm256_fmadd_pd(hka, uk, fa[s]);
                        fb[s] = _mm256_fmadd_pd(hkb, uk, fb[s]);
                    }
                }
                for s in 0..4 {
                    f[s] = (fa[s], fb[s]);
                }
            } else {
                for (s, fs) in f.iter_mut().enumerate().take(r) {
                    *fs = forcing(i + s);
                }
            }
            for (s, &(fa, fb)) in f.iter().enumerate().take(r) {
                let na = flush4(_mm256_fmadd_pd(p11, a, _mm256_fmadd_pd(p12, b, fa)));
                let nb = flush4(_mm256_fmadd_pd(p21, a, _mm256_fmadd_pd(p22, b, fb)));
                a = na;
                b = nb;
                _mm256_storeu_pd(op.add((i + s) * 2 * nbp + o), a);
                _mm256_storeu_pd(op.add((i + s) * 2 * nbp + nbp + o), b);
            }
            i += r;
        }
        _mm256_storeu_pd(x.as_mut_ptr().add(o), a);
        _mm256_storeu_pd(x.as_mut_ptr().add(nbp + o), b);
    }
}

/// [`flush`] on eight lanes: the same results, bit for bit.
///
/// # Safety
/// AVX-512 F must be available.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn flush8(x: std::arch::x86_64::__m512d) -> std::arch::x86_64::__m512d {
    use std::arch::x86_64::*;
    // not (|x| < TINY), unordered: true for NaN, which is kept
    let keep = _mm512_cmp_pd_mask::<_CMP_NLT_UQ>(_mm512_abs_pd(x), _mm512_set1_pd(TINY));
    _mm512_maskz_mov_pd(keep, x)
}

/// Groups stepped side by side by the AVX-512 copy (their coefficients,
/// states and forcing stay in the 32 registers).
const TILE: usize = 3;

/// # Safety
/// AVX-512 F must be available; `x` holds `2 nbp` values, `u` at least
/// `len m`, `out` at least `2 nbp len`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn block_avx512(bp: &BlockPath, u: &[&[f64]], len: usize, x: &mut [f64], out: &mut [f64]) {
    let up: Vec<*const f64> = u.iter().map(|r| r.as_ptr()).collect();
    let ng = bp.nbp / BLANES;
    let mut g0 = 0;
    while g0 < ng {
        let t = (ng - g0).min(TILE);
        match t {
            1 => tile512::<1>(bp, &up, len, x, out, g0),
            2 => tile512::<2>(bp, &up, len, x, out, g0),
            _ => tile512::<TILE>(bp, &up, len, x, out, g0),
        }
        g0 += t;
    }
}

/// `T` groups from `g0` through the chunk, one sample at a time: the
/// forcing of each group (in the order of [`block_generic`]), then its
/// step.
///
/// # Safety
/// As [`block_avx512`]; `g0 + T <= nbp / BLANES`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn tile512<const T: usize>(
    bp: &BlockPath,
    up: &[*const f64],
    len: usize,
    x: &mut [f64],
    out: &mut [f64],
    g0: usize,
) {
    use std::arch::x86_64::*;
    let (nbp, m) = (bp.nbp, bp.m);
    let op = out.as_mut_ptr();
    let z = _mm512_setzero_pd();
    let mut p = [[z; 4]; T];
    let (mut a, mut b) = ([z; T], [z; T]);
    for t in 0..T {
        let g = g0 + t;
        for (c, pc) in p[t].iter_mut().enumerate() {
            *pc = _mm512_loadu_pd(bp.co.as_ptr().add((g * 4 + c) * BLANES));
        }
        a[t] = _mm512_loadu_pd(x.as_ptr().add(g * BLANES));
        b[t] = _mm512_loadu_pd(x.as_ptr().add(nbp + g * BLANES));
    }
    // group g0 + t, input k: h[(t * m + k) * BLANES]
    let ha = bp.ha.as_ptr().add(g0 * m * BLANES);
    let hb = bp.hb.as_ptr().add(g0 * m * BLANES);
    for i in 0..len {
        let (mut fa, mut fb) = ([z; T], [z; T]);
        if m > 0 {
            let u0 = _mm512_set1_pd(*up[0].add(i));
            for t in 0..T {
                fa[t] = _mm512_mul_pd(_mm512_loadu_pd(ha.add(t * m * BLANES)), u0);
                fb[t] = _mm512_mul_pd(_mm512_loadu_pd(hb.add(t * m * BLANES)), u0);
            }
            for (k, &uk) in up.iter().enumerate().skip(1) {
                let uk = _mm512_set1_pd(*uk.add(i));
                for t in 0..T {
                    let o = (t * m + k) * BLANES;
                    fa[t] = _mm512_fmadd_pd(_mm512_loadu_pd(ha.add(o)), uk, fa[t]);
                    fb[t] = _mm512_fmadd_pd(_mm512_loadu_pd(hb.add(o)), uk, fb[t]);
                }
            }
        }
        let row = op.add(i * 2 * nbp);
        for t in 0..T {
            let [p11, p12, p21, p22] = p[t];
            let na = flush8(_mm512_fmadd_pd(p11, a[t], _mm512_fmadd_pd(p12, b[t], fa[t])));
            let nb = flush8(_mm512_fmadd_pd(p21, a[t], _mm512_fmadd_pd(p22, b[t], fb[t])));
            a[t] = na;
            b[t] = nb;
            _mm512_storeu_pd(row.add((g0 + t) * BLANES), na);
            _mm512_storeu_pd(row.add(nbp + (g0 + t) * BLANES), nb);
        }
    }
    for t in 0..T {
        let g = g0 + t;
        _mm512_storeu_pd(x.as_mut_ptr().add(g * BLANES), a[t]);
        _mm512_storeu_pd(x.as_mut_ptr().add(nbp + g * BLANES), b[t]);
    }
}

// ---------------------------------------------------------------------------
// the outputs of the kernel of complex modes

/// The output products of [`BlockPath`] chunks, `y = C xi + D u`, on the
/// sample-major states the kernel writes: the outputs in tiles of eight
/// (one vector), the live slots one after the other. For each output and
/// sample, every copy does the same fused multiply-adds in the same order,
/// from zero or from partial sums of another product (the other group of a
/// split system): the slots in ascending order, then the inputs.
#[derive(Clone, Debug)]
pub(crate) struct BlockOutputs {
    /// Number of outputs.
    p: usize,
    /// Number of direct inputs (0 when `D` is zero).
    md: usize,
    /// Slots with a state, ascending.
    slots: Vec<usize>,
    /// `cw[(t * ns + j) * BLANES + o] = C[t * BLANES + o, slots[j]]`.
    cw: Vec<f64>,
    /// `dw[(t * md + k) * BLANES + o] = D[t * BLANES + o, k]`.
    dw: Vec<f64>,
}

/// Where the outputs go: output `o` of sample `i` at `ptr + o * row + i *
/// col` (rows of a matrix), or, tiled, at `ptr + ((o / 8) * len + i) * 8 +
/// o % 8` (eight outputs of a sample side by side: a partial sum handed on
/// to another product).
#[derive(Clone, Copy)]
pub(crate) struct OutRows {
    ptr: *mut f64,
    row: isize,
    col: isize,
    /// `Some(len)` for the tiled layout.
    tiled: Option<usize>,
}

impl OutRows {
    /// The rows of `y` (`p x len`).
    pub fn of(y: &mut faer::MatMut<'_, f64>) -> Self {
        Self {
            ptr: y.as_ptr_mut(),
            row: y.row_stride(),
            col: y.col_stride(),
            tiled: None,
        }
    }

    /// Output `o` of the samples `i..i + v.len()` (rows of a matrix).
    ///
    /// # Safety
    /// Those are inside the matrix this was made from.
    #[inline(always)]
    unsafe fn put(self, o: usize, i: usize, v: &[f64]) {
        if self.col == 1 {
            std::ptr::copy_nonoverlapping(v.as_ptr(), self.at(o, i), v.len());
        } else {
            for (si, &w) in v.iter().enumerate() {
                *self.at(o, i + si) = w;
            }
        }
    }

    /// # Safety
    /// `(o, i)` is inside the matrix or tiles this was made from.
    #[inline(always)]
    unsafe fn at(self, o: usize, i: usize) -> *mut f64 {
        match self.tiled {
            None => self.ptr.offset(o as isize * self.row + i as isize * self.col),
            Some(len) => self.ptr.add(((o / BLANES) * len + i) * BLANES + o % BLANES),
        }
    }
}

/// Tiles of partial sums for [`BlockOutputs`]: `p` outputs of `len`
/// samples in the tiled layout of [`OutRows`].
#[derive(Clone, Debug, Default)]
pub(crate) struct Tiles {
    pub data: Vec<f64>,
    pub len: usize,
}

impl Tiles {
    /// Room for `p` outputs of `len` samples.
    pub fn new(p: usize, len: usize) -> Self {
        Self {
            data: vec![0.0; p.div_ceil(BLANES) * BLANES * len],
            len,
        }
    }
}

impl BlockOutputs {
    /// `c(o, s)` the output matrix on slot `s` of the live slots `slots`;
    /// `d(o, k)` the direct term (`m` inputs; skipped when all zero).
    pub fn new(
        p: usize,
        m: usize,
        slots: Vec<usize>,
        c: impl Fn(usize, usize) -> f64,
        d: impl Fn(usize, usize) -> f64,
    ) -> Self {
        let mut slots = slots;
        slots.sort_unstable();
        let (ns, nt) = (slots.len(), p.div_ceil(BLANES));
        let md = if (0..p).any(|o| (0..m).any(|k| d(o, k) != 0.0)) {
            m
        } else {
            0
        };
        let mut cw = vec![0.0; nt * ns * BLANES];
        let mut dw = vec![0.0; nt * md * BLANES];
        for o in 0..p {
            let (t, lane) = (o / BLANES, o % BLANES);
            for (j, &sl) in slots.iter().enumerate() {
                cw[(t * ns + j) * BLANES + lane] = c(o, sl);
            }
            for k in 0..md {
                dw[(t * md + k) * BLANES + lane] = d(o, k);
            }
        }
        Self { p, md, slots, cw, dw }
    }

    /// The outputs of `len` samples into `y` (`p x len`, any strides):
    /// `x` the states (sample `i` at `x[i * stride..]`), `u[k][i]` input `k`
    /// at sample `i` (unused when `D` is zero); the sums start from `init`
    /// (partial sums from [`BlockOutputs::run_tiles`] of another product)
    /// or from zero.
    pub fn run(
        &self,
        x: &[f64],
        stride: usize,
        u: &[&[f64]],
        len: usize,
        y: faer::MatMut<'_, f64>,
        init: Option<&Tiles>,
    ) {
        self.run_with(Simd::best(), x, stride, u, len, y, init);
    }

    /// The sums of `len` samples as tiles (for another product to start
    /// from), into `dst` (resized).
    pub fn run_tiles(&self, x: &[f64], stride: usize, u: &[&[f64]], len: usize, dst: &mut Tiles) {
        self.run_tiles_with(Simd::best(), x, stride, u, len, dst);
    }

    /// [`BlockOutputs::run_tiles`] on a given copy.
    pub fn run_tiles_with(&self, simd: Simd, x: &[f64], stride: usize, u: &[&[f64]], len: usize, dst: &mut Tiles) {
        let need = self.p.div_ceil(BLANES) * BLANES * len;
        if dst.data.len() < need {
            dst.data.resize(need, 0.0);
        }
        dst.len = len;
        let out = OutRows {
            ptr: dst.data.as_mut_ptr(),
            row: 0,
            col: 0,
            tiled: Some(len),
        };
        // SAFETY: the tiles hold `p` (rounded up) outputs of `len` samples
        unsafe { self.run_into(simd, x, stride, u, len, out, None) };
    }

    /// [`BlockOutputs::run`] on a given copy (one of [`Simd::available`]).
    #[allow(clippy::too_many_arguments)]
    pub fn run_with(
        &self,
        simd: Simd,
        x: &[f64],
        stride: usize,
        u: &[&[f64]],
        len: usize,
        mut y: faer::MatMut<'_, f64>,
        init: Option<&Tiles>,
    ) {
        assert!(y.nrows() == self.p && y.ncols() == len, "output of the wrong shape");
        let out = OutRows::of(&mut y);
        // SAFETY: `out` is the whole of `y`, whose shape is asserted
        unsafe { self.run_into(simd, x, stride, u, len, out, init) };
    }

    /// # Safety
    /// `out` is valid for writes at `(o, i)`, `o < p`, `i < len`.
    #[allow(clippy::too_many_arguments)]
    unsafe fn run_into(
        &self,
        simd: Simd,
        x: &[f64],
        stride: usize,
        u: &[&[f64]],
        len: usize,
        out: OutRows,
        init: Option<&Tiles>,
    ) {
        assert!(self.slots.last().is_none_or(|&s| s < stride), "slot beyond the stride");
        assert!(
            len == 0 || x.len() >= (len - 1) * stride + self.slots.last().map_or(0, |&s| s + 1),
            "states too short"
        );
        assert!(
            u.len() >= self.md && u.iter().take(self.md).all(|r| r.len() >= len),
            "input too short"
        );
        if let Some(t) = init {
            assert!(
                t.len == len && t.data.len() >= self.p.div_ceil(BLANES) * BLANES * len,
                "partial sums"
            );
        }
        assert!(simd.runs_here(), "{simd:?} is not available on this CPU");
        let init = init.map(|t| t.data.as_ptr());
        // every copy writes (o, i) for o < p, i < len only and reads the
        // states, inputs and partial sums inside the sizes asserted above;
        // the SIMD copies run on CPUs that have them
        let k = Kernel {
            bo: self,
            x,
            stride,
            u,
            len,
            init,
            out,
        };
        match simd {
            Simd::Portable => outputs_generic(&k, 0),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => outputs_fma(&k),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => outputs_avx512(&k),
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("only the portable copy exists on this target"),
        }
    }
}

/// The arguments of the output kernels.
struct Kernel<'a> {
    bo: &'a BlockOutputs,
    x: &'a [f64],
    stride: usize,
    u: &'a [&'a [f64]],
    len: usize,
    /// Partial sums to start from, tiled (`len` samples).
    init: Option<*const f64>,
    out: OutRows,
}

/// The portable copy on the samples `i0..len`.
///
/// # Safety
/// As [`BlockOutputs::run_into`] asserts.
#[inline(always)]
unsafe fn outputs_generic(k: &Kernel<'_>, i0: usize) {
    let bo = k.bo;
    let ns = bo.slots.len();
    for o in 0..bo.p {
        let (t, lane) = (o / BLANES, o % BLANES);
        let cw = &bo.cw[t * ns * BLANES..(t + 1) * ns * BLANES];
        for i in i0..k.len {
            let mut acc = match k.init {
                Some(ip) => *ip.add((t * k.len + i) * BLANES + lane),
                None => 0.0f64,
            };
            let xi = &k.x[i * k.stride..];
            for (j, &s) in bo.slots.iter().enumerate() {
                acc = cw[j * BLANES + lane].mul_add(xi[s], acc);
            }
            for (kk, uk) in k.u.iter().enumerate().take(bo.md) {
                acc = bo.dw[(t * bo.md + kk) * BLANES + lane].mul_add(uk[i], acc);
            }
            *k.out.at(o, i) = acc;
        }
    }
}

/// Four samples by four outputs at a time (each tile of eight outputs in
/// two halves), as [`outputs_avx512`] with vectors of four.
///
/// # Safety
/// AVX2 and FMA must be available; as [`BlockOutputs::run_into`] asserts.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn outputs_fma(k: &Kernel<'_>) {
    use std::arch::x86_64::*;
    let bo = k.bo;
    let (len, y) = (k.len, k.out);
    let ns = bo.slots.len();
    let md = bo.md;
    let full = len / LANES * LANES;
    for t in 0..bo.p.div_ceil(BLANES) {
        for half in 0..2 {
            let o0 = t * BLANES + half * LANES;
            if o0 >= bo.p {
                break;
            }
            let rows = (bo.p - o0).min(LANES);
            let dw = bo.dw.as_ptr().add(t * md * BLANES + half * LANES);
            let mut i = 0;
            while i < full {
                let mut acc = [_mm256_setzero_pd(); LANES];
                if let Some(ip) = k.init {
                    for (si, a) in acc.iter_mut().enumerate() {
                        *a = _mm256_loadu_pd(ip.add((t * len + i + si) * BLANES + half * LANES));
                    }
                }
                let cw = bo.cw.as_ptr().add(t * ns * BLANES + half * LANES);
                let (xs, st) = (k.x.as_ptr().add(i * k.stride), k.stride);
                for (j, &s) in bo.slots.iter().enumerate() {
                    let c = _mm256_loadu_pd(cw.add(j * BLANES));
                    for (si, a) in acc.iter_mut().enumerate() {
                        *a = _mm256_fmadd_pd(c, _mm256_broadcast_sd(&*xs.add(si * st + s)), *a);
                    }
                }
                for (kk, uk) in k.u.iter().enumerate().take(md) {
                    let d = _mm256_loadu_pd(dw.add(kk * BLANES));
                    let ur = uk.as_ptr().add(i);
                    for (si, a) in acc.iter_mut().enumerate() {
                        *a = _mm256_fmadd_pd(d, _mm256_broadcast_sd(&*ur.add(si)), *a);
                    }
                }
                if y.tiled.is_some() {
                    for (si, a) in acc.iter().enumerate() {
                        _mm256_storeu_pd(y.at(o0, i + si), *a);
                    }
                } else {
                    // 4 x 4 transpose: r[o] holds output o0 + o of the four samples
                    let t0 = _mm256_unpacklo_pd(acc[0], acc[1]);
                    let t1 = _mm256_unpackhi_pd(acc[0], acc[1]);
                    let t2 = _mm256_unpacklo_pd(acc[2], acc[3]);
                    let t3 = _mm256_unpackhi_pd(acc[2], acc[3]);
                    let r = [
                        _mm256_permute2f128_pd(t0, t2, 0x20),
                        _mm256_permute2f128_pd(t1, t3, 0x20),
                        _mm256_permute2f128_pd(t0, t2, 0x31),
                        _mm256_permute2f128_pd(t1, t3, 0x31),
                    ];
                    for (o, v) in r.iter().enumerate().take(rows) {
                        let mut tmp = [0.0; LANES];
                        _mm256_storeu_pd(tmp.as_mut_ptr(), *v);
                        y.put(o0 + o, i, &tmp);
                    }
                }
                i += LANES;
            }
        }
    }
    outputs_generic(k, full);
}

/// Eight samples by eight outputs at a time: each accumulator holds one
/// sample's eight outputs (the slot values broadcast), transposed to the
/// output rows at the end (or stored as they are, tiled).
///
/// # Safety
/// AVX-512 F must be available; as [`BlockOutputs::run_into`] asserts.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn outputs_avx512(k: &Kernel<'_>) {
    use std::arch::x86_64::*;
    let bo = k.bo;
    let (len, y) = (k.len, k.out);
    let ns = bo.slots.len();
    let md = bo.md;
    let full = len / BLANES * BLANES;
    for t in 0..bo.p.div_ceil(BLANES) {
        let rows = (bo.p - t * BLANES).min(BLANES);
        let dw = bo.dw.as_ptr().add(t * md * BLANES);
        let mut i = 0;
        while i < full {
            let mut acc = [_mm512_setzero_pd(); BLANES];
            if let Some(ip) = k.init {
                for (si, a) in acc.iter_mut().enumerate() {
                    *a = _mm512_loadu_pd(ip.add((t * len + i + si) * BLANES));
                }
            }
            let cw = bo.cw.as_ptr().add(t * ns * BLANES);
            let (xs, st) = (k.x.as_ptr().add(i * k.stride), k.stride);
            for (j, &s) in bo.slots.iter().enumerate() {
                let c = _mm512_loadu_pd(cw.add(j * BLANES));
                for (si, a) in acc.iter_mut().enumerate() {
                    *a = _mm512_fmadd_pd(c, _mm512_set1_pd(*xs.add(si * st + s)), *a);
                }
            }
            for (kk, uk) in k.u.iter().enumerate().take(md) {
                let d = _mm512_loadu_pd(dw.add(kk * BLANES));
                let ur = uk.as_ptr().add(i);
                for (si, a) in acc.iter_mut().enumerate() {
                    *a = _mm512_fmadd_pd(d, _mm512_set1_pd(*ur.add(si)), *a);
                }
            }
            if y.tiled.is_some() {
                for (si, a) in acc.iter().enumerate() {
                    _mm512_storeu_pd(y.at(t * BLANES, i + si), *a);
                }
            } else {
                let r = transpose8(acc);
                for (o, v) in r.iter().enumerate().take(rows) {
                    let mut tmp = [0.0; BLANES];
                    _mm512_storeu_pd(tmp.as_mut_ptr(), *v);
                    y.put(t * BLANES + o, i, &tmp);
                }
            }
            i += BLANES;
        }
    }
    outputs_generic(k, full);
}

/// The transpose of eight vectors of eight.
///
/// # Safety
/// AVX-512 F must be available.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn transpose8(r: [std::arch::x86_64::__m512d; 8]) -> [std::arch::x86_64::__m512d; 8] {
    use std::arch::x86_64::*;
    // pairs: t[2q] = (r[2q][0] r[2q+1][0] | r[2q][2] r[2q+1][2] | ...),
    // t[2q+1] the same with the odd elements
    let mut t = [_mm512_setzero_pd(); 8];
    for q in 0..4 {
        t[2 * q] = _mm512_unpacklo_pd(r[2 * q], r[2 * q + 1]);
        t[2 * q + 1] = _mm512_unpackhi_pd(r[2 * q], r[2 * q + 1]);
    }
    // then the 128-bit lanes: 0x88 takes lanes (0, 2), 0xdd lanes (1, 3)
    let mut out = [_mm512_setzero_pd(); 8];
    for e in 0..2 {
        let (t0, t2, t4, t6) = (t[e], t[2 + e], t[4 + e], t[6 + e]);
        let u0 = _mm512_shuffle_f64x2::<0x88>(t0, t2);
        let u1 = _mm512_shuffle_f64x2::<0xdd>(t0, t2);
        let u2 = _mm512_shuffle_f64x2::<0x88>(t4, t6);
        let u3 = _mm512_shuffle_f64x2::<0xdd>(t4, t6);
        out[e] = _mm512_shuffle_f64x2::<0x88>(u0, u2);
        out[4 + e] = _mm512_shuffle_f64x2::<0xdd>(u0, u2);
        out[2 + e] = _mm512_shuffle_f64x2::<0x88>(u1, u3);
        out[6 + e] = _mm512_shuffle_f64x2::<0xdd>(u1, u3);
    }
    out
}

/// Four samples of one vector of four lanes into four rows at sample `i`.
///
/// # Safety
/// AVX is available; `rows[o..o + 4]` are valid for writes at `i..i + 4`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn store_t4(rows: &[*mut f64], o: usize, i: usize, s: [std::arch::x86_64::__m256d; 4]) {
    use std::arch::x86_64::*;
    let t0 = _mm256_unpacklo_pd(s[0], s[1]);
    let t1 = _mm256_unpackhi_pd(s[0], s[1]);
    let t2 = _mm256_unpacklo_pd(s[2], s[3]);
    let t3 = _mm256_unpackhi_pd(s[2], s[3]);
    _mm256_storeu_pd(rows[o].add(i), _mm256_permute2f128_pd(t0, t2, 0x20));
    _mm256_storeu_pd(rows[o + 1].add(i), _mm256_permute2f128_pd(t1, t3, 0x20));
    _mm256_storeu_pd(rows[o + 2].add(i), _mm256_permute2f128_pd(t0, t2, 0x31));
    _mm256_storeu_pd(rows[o + 3].add(i), _mm256_permute2f128_pd(t1, t3, 0x31));
}

/// Every available copy of the block kernel (portable first) on the same
/// blocks, for the tests: the states after each step (sample-major, first
/// slots then second slots) of each.
#[doc(hidden)]
pub fn run_blocks_all_for_tests(blocks: &[[f64; 4]], ha: &[f64], hb: &[f64], m: usize, u: &[f64]) -> Vec<Vec<f64>> {
    let bp = BlockPath::new(blocks, m, |j, k| ha[j * m + k], |j, k| hb[j * m + k]);
    let nb = blocks.len();
    let len = u.len().checked_div(m).unwrap_or(0);
    let ur: Vec<Vec<f64>> = (0..m).map(|k| (0..len).map(|i| u[i * m + k]).collect()).collect();
    let u: Vec<&[f64]> = ur.iter().map(|r| r.as_slice()).collect();
    let u = u.as_slice();
    let run = |simd: Simd| -> Vec<f64> {
        if len == 0 {
            return Vec::new();
        }
        let mut x = vec![0.0; 2 * bp.nbp];
        for (j, v) in x.iter_mut().enumerate() {
            *v = 0.01 * (j as f64 + 1.0);
        }
        let mut buf = vec![0.0; 2 * bp.nbp * len];
        bp.run_with(simd, u, len, &mut x, &mut buf);
        // first slots then second slots of the real blocks, sample-major,
        // then the final state
        let mut out = Vec::with_capacity(2 * nb * len);
        for i in 0..len {
            let si = &buf[i * 2 * bp.nbp..(i + 1) * 2 * bp.nbp];
            out.extend_from_slice(&si[..nb]);
            out.extend_from_slice(&si[bp.nbp..bp.nbp + nb]);
        }
        out
    };
    Simd::available().into_iter().map(run).collect()
}

/// Every available copy of the block output products (portable first) on
/// the states `x` (`len` samples, `stride` apart, `slots` live), `c`
/// (`p x stride`, row-major), `d` (`p x m`) and `u` (`m x len`): the
/// outputs (`p x len`, row-major) of each. `split = None`: into row-major
/// rows; `Some((sp, false))`: into column-major rows; `Some((sp, true))`:
/// the partial sums of the slots from `sp` on as tiles (their states in a
/// buffer of their own), then the product of the others (and `D`) started
/// from them.
#[doc(hidden)]
#[allow(clippy::too_many_arguments)]
pub fn block_outputs_all_for_tests(
    x: &[f64],
    stride: usize,
    slots: &[usize],
    p: usize,
    m: usize,
    c: &[f64],
    d: &[f64],
    u: &[f64],
    split: Option<(usize, bool)>,
) -> Vec<Vec<f64>> {
    let len = x.len() / stride;
    let u: Vec<&[f64]> = u.chunks_exact(len.max(1)).take(m).collect();
    let dm = |o: usize, k: usize| d[o * m + k];
    let run = |simd: Simd| -> Vec<f64> {
        let mut y = vec![f64::NAN; p * len];
        match split {
            None => {
                let bo = BlockOutputs::new(p, m, slots.to_vec(), |o, s| c[o * stride + s], dm);
                let ym = faer::MatMut::from_row_major_slice_mut(&mut y, p, len);
                bo.run_with(simd, x, stride, &u, len, ym, None);
                y
            }
            Some((_, false)) => {
                let bo = BlockOutputs::new(p, m, slots.to_vec(), |o, s| c[o * stride + s], dm);
                let ym = faer::MatMut::from_column_major_slice_mut(&mut y, p, len);
                bo.run_with(simd, x, stride, &u, len, ym, None);
                // back to row-major
                (0..p * len).map(|q| y[(q % len) * p + q / len]).collect()
            }
            Some((sp, true)) => {
                // the upper slots renumbered from 0 in a buffer of stride - sp
                let s0: Vec<usize> = slots.iter().copied().filter(|&s| s < sp).collect();
                let s1: Vec<usize> = slots.iter().filter(|&&s| s >= sp).map(|&s| s - sp).collect();
                let st1 = stride - sp;
                let x1: Vec<f64> = (0..len)
                    .flat_map(|i| x[i * stride + sp..(i + 1) * stride].to_vec())
                    .collect();
                let first = BlockOutputs::new(p, 0, s1, |o, s| c[o * stride + s + sp], |_, _| 0.0);
                let mut tiles = Tiles::new(p, 0);
                first.run_tiles_with(simd, &x1, st1, &[], len, &mut tiles);
                let second = BlockOutputs::new(p, m, s0, |o, s| c[o * stride + s], dm);
                let ym = faer::MatMut::from_row_major_slice_mut(&mut y, p, len);
                second.run_with(simd, x, stride, &u, len, ym, Some(&tiles));
                y
            }
        }
    };
    Simd::available().into_iter().map(run).collect()
}
