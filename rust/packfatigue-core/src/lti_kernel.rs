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

    /// Step the samples `u` (sample-major, `m` per sample, `len` samples)
    /// from the state `x` (`2 nmp`: `q` then `q'`) and the force `f_prev`
    /// (`nmp`) of the sample before the first. The state after sample `i`
    /// goes to `q_rows[j][i]` and, when given, `v_rows[j][i]`, one row per
    /// padded mode; the last state and force are left in `x` and `f_prev`.
    pub fn run(
        &self,
        u: &[f64],
        len: usize,
        x: &mut [f64],
        f_prev: &mut [f64],
        q_rows: &mut [&mut [f64]],
        v_rows: Option<&mut [&mut [f64]]>,
    ) {
        let nmp = self.nmp;
        assert!(u.len() >= len * self.m, "input too short");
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

/// One step of one mode, the order both copies use:
/// `q' = p11 q + (p12 v + (gb0 f + ga0 f_prev))` with fused multiply-adds,
/// innermost first (and likewise `v'`): the state terms come last so that
/// the dependency on the previous step is one or two fused operations.
#[inline(always)]
fn step_one(c: &[f64; NC], q: f64, v: f64, fp: f64, f: f64) -> (f64, f64) {
    let qn = c[0].mul_add(q, c[1].mul_add(v, c[6].mul_add(f, c[4] * fp)));
    let vn = c[2].mul_add(q, c[3].mul_add(v, c[7].mul_add(f, c[5] * fp)));
    (qn, vn)
}

/// The portable copy: mode by mode.
fn run_generic(
    mp: &ModalPath,
    u: &[f64],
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
                let ui = &u[i * m..(i + 1) * m];
                let mut s = lj[0] * ui[0];
                for k in 1..m {
                    s = lj[k].mul_add(ui[k], s);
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
    u: &[f64],
    len: usize,
    x: &mut [f64],
    f_prev: &mut [f64],
    q_rows: &[*mut f64],
    v_rows: Option<&[*mut f64]>,
) {
    use std::arch::x86_64::*;
    let (nmp, m) = (mp.nmp, mp.m);
    let up = u.as_ptr();
    // four samples of one vector of four modes -> four rows of four samples
    #[inline(always)]
    unsafe fn store_t(rows: &[*mut f64], o: usize, i: usize, s: [__m256d; 4]) {
        let t0 = _mm256_unpacklo_pd(s[0], s[1]);
        let t1 = _mm256_unpackhi_pd(s[0], s[1]);
        let t2 = _mm256_unpacklo_pd(s[2], s[3]);
        let t3 = _mm256_unpackhi_pd(s[2], s[3]);
        _mm256_storeu_pd(rows[o].add(i), _mm256_permute2f128_pd(t0, t2, 0x20));
        _mm256_storeu_pd(rows[o + 1].add(i), _mm256_permute2f128_pd(t1, t3, 0x20));
        _mm256_storeu_pd(rows[o + 2].add(i), _mm256_permute2f128_pd(t0, t2, 0x31));
        _mm256_storeu_pd(rows[o + 3].add(i), _mm256_permute2f128_pd(t1, t3, 0x31));
    }
    for blk in 0..nmp / BLOCK {
        let (g0, g1) = (2 * blk, 2 * blk + 1);
        let (o0, o1) = (g0 * LANES, g1 * LANES);
        let c0 = mp.co.as_ptr().add(g0 * NC * LANES);
        let c1 = mp.co.as_ptr().add(g1 * NC * LANES);
        let l0 = mp.l.as_ptr().add(g0 * m * LANES);
        let l1 = mp.l.as_ptr().add(g1 * m * LANES);
        let c = |p: *const f64, idx: usize| _mm256_loadu_pd(p.add(idx * LANES));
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
                let ui = up.add(i * m);
                let u0 = _mm256_set1_pd(*ui);
                f0 = _mm256_mul_pd(_mm256_loadu_pd(l0), u0);
                f1 = _mm256_mul_pd(_mm256_loadu_pd(l1), u0);
                for k in 1..m {
                    let uk = _mm256_set1_pd(*ui.add(k));
                    f0 = _mm256_fmadd_pd(_mm256_loadu_pd(l0.add(k * LANES)), uk, f0);
                    f1 = _mm256_fmadd_pd(_mm256_loadu_pd(l1.add(k * LANES)), uk, f1);
                }
            }
            let q0 = _mm256_fmadd_pd(
                c(c0, 0),
                *a0,
                _mm256_fmadd_pd(
                    c(c0, 1),
                    *b0,
                    _mm256_fmadd_pd(c(c0, 6), f0, _mm256_mul_pd(c(c0, 4), *fp0)),
                ),
            );
            let v0 = _mm256_fmadd_pd(
                c(c0, 2),
                *a0,
                _mm256_fmadd_pd(
                    c(c0, 3),
                    *b0,
                    _mm256_fmadd_pd(c(c0, 7), f0, _mm256_mul_pd(c(c0, 5), *fp0)),
                ),
            );
            let q1 = _mm256_fmadd_pd(
                c(c1, 0),
                *a1,
                _mm256_fmadd_pd(
                    c(c1, 1),
                    *b1,
                    _mm256_fmadd_pd(c(c1, 6), f1, _mm256_mul_pd(c(c1, 4), *fp1)),
                ),
            );
            let v1 = _mm256_fmadd_pd(
                c(c1, 2),
                *a1,
                _mm256_fmadd_pd(
                    c(c1, 3),
                    *b1,
                    _mm256_fmadd_pd(c(c1, 7), f1, _mm256_mul_pd(c(c1, 5), *fp1)),
                ),
            );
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
            store_t(q_rows, o0, i, q0s);
            store_t(q_rows, o1, i, q1s);
            if let Some(vr) = v_rows {
                store_t(vr, o0, i, v0s);
                store_t(vr, o1, i, v1s);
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
