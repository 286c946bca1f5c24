//! Exact integration of linear time-invariant systems.
//!
//! The input is held piecewise linear between samples (first-order hold,
//! FOH), and the system is discretised exactly for that input: with
//! `x' = A x + B u` and `u(t) = u_k + (u_{k+1} - u_k) (t - t_k) / h`,
//!
//! ```text
//! x_{k+1} = Phi x_k + Ga u_k + Gb u_{k+1}
//! Phi = e^{A h},  G0 = int_0^h e^{A s} ds B,  G1 = 1/h int_0^h e^{A (h - s)} s ds B
//! Ga  = G0 - G1,  Gb = G1
//! ```
//!
//! The three matrices come from one matrix exponential of the block matrix
//! `[[A h, B, 0], [0, 0, I], [0, 0, 0]]` (Van Loan), so the recursion is
//! exact for any step `h > 0` and stable whenever the system is.
//!
//! The state is stepped in one of three ways ([`Method`]):
//!
//! * `Modal`: uncoupled second-order modes `q'' + 2 zeta w q' + w^2 q = f`,
//!   one 2-state recursion per mode, the modal forces `f = L u` from any
//!   number of inputs;
//! * `ComplexModal`: a general `(A, B, C, D)` diagonalised into its complex
//!   modes (real 2x2 blocks for conjugate pairs, 1x1 for real eigenvalues),
//!   used when the eigenvector basis is well conditioned;
//! * `Full`: the full discrete matrices, when it is not.
//!
//! Internally the recursion runs on `xi_k = x_k - Gb u_k`, for which
//! `xi_{k+1} = Phi xi_k + H u_k` with `H = Phi Gb + Ga` and
//! `y_k = C xi_k + (C Gb + D) u_k`: one input product per step instead of
//! two. Inputs are processed in chunks; only the requested outputs (and the
//! requested states) are written, never the whole state history.

use std::fmt;

use faer::linalg::matmul::matmul;
use faer::prelude::*;
use faer::Accum;

use crate::lti_kernel::{BlockOutputs, BlockPath, ModalPath, Tiles};
/// The matrix views of the API, re-exported so that callers need not
/// depend on faer themselves.
pub use faer::{Mat, MatMut, MatRef};

/// Errors of the LTI integrator, each saying what to change.
#[derive(Clone, Debug, PartialEq)]
pub enum LtiError {
    /// The time step must be finite and > 0.
    NonPositiveStep(f64),
    /// A NaN or infinite value in a matrix or signal.
    NonFinite {
        what: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    /// A NaN or infinite input sample.
    NonFiniteInput { row: usize, sample: u64, value: f64 },
    /// Sizes that do not fit together.
    Shape(String),
    /// An eigenvalue of A with a positive real part.
    Unstable { re: f64, im: f64, tolerance: f64 },
    /// A negative or non-finite modal frequency.
    InvalidFrequency { mode: usize, value: f64 },
    /// A negative or non-finite damping ratio.
    InvalidDamping { mode: usize, value: f64 },
    /// Complex-modal stepping was asked for but the system cannot be
    /// diagonalised well.
    NotDiagonalisable { condition: f64, limit: f64 },
    /// The eigenvalue solver did not converge.
    Eigen(String),
    /// Something that should not happen; a bug to report.
    Internal(String),
}

impl fmt::Display for LtiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LtiError::NonPositiveStep(h) => write!(
                f,
                "the time step must be a finite number > 0 [s] (fs_hz must be finite and > 0); got a step of {h} s"
            ),
            LtiError::NonFinite { what, row, col, value } => {
                let v = if value.is_nan() { "NaN" } else { "an infinite value" };
                write!(
                    f,
                    "{what} holds {v} at [{row}, {col}]; replace the bad entries with finite numbers"
                )
            }
            LtiError::NonFiniteInput { row, sample, value } => {
                let v = if value.is_nan() { "NaN" } else { "an infinite value" };
                write!(
                    f,
                    "the input holds {v} in row {row} at sample {sample}; remove or interpolate the bad samples first"
                )
            }
            LtiError::Shape(s) => write!(f, "{s}"),
            LtiError::Unstable { re, im, tolerance } => write!(
                f,
                "the system is unstable: A has the eigenvalue {re:.6e} {sign} {:.6e}j with a positive real part \
                 (growth rate above the tolerance {tolerance:.3e} 1/s); check the signs of the stiffness and \
                 damping terms, or add damping",
                im.abs(),
                sign = if *im < 0.0 { "-" } else { "+" }
            ),
            LtiError::InvalidFrequency { mode, value } => write!(
                f,
                "mode {mode} has the frequency {value} Hz; modal frequencies must be finite and >= 0 \
                 (0 for a rigid-body mode)"
            ),
            LtiError::InvalidDamping { mode, value } => write!(
                f,
                "mode {mode} has the damping ratio {value}; damping ratios must be finite and >= 0 \
                 (0.01 is 1 % of critical)"
            ),
            LtiError::NotDiagonalisable { condition, limit } => write!(
                f,
                "the eigenvector basis of A is too ill-conditioned for complex-modal stepping (condition number \
                 {condition:.3e} > {limit:.3e}, A is (nearly) defective); use method=\"full\" or \"auto\""
            ),
            LtiError::Eigen(s) => write!(f, "the eigenvalues of A could not be computed ({s}); check A"),
            LtiError::Internal(s) => write!(f, "internal error in packfatigue (please report it): {s}"),
        }
    }
}

impl std::error::Error for LtiError {}

/// How the state is stepped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Uncoupled second-order modes, one 2-state recursion each.
    Modal,
    /// General system in its complex modes (2x2 real blocks per conjugate
    /// pair); `condition` is the 2-norm condition number of the basis.
    ComplexModal { condition: f64 },
    /// Full discrete matrices; `condition` as above (infinite when A has no
    /// eigenvector basis at all).
    Full { condition: f64 },
}

impl Method {
    /// Short name: `"modal"`, `"complex-modal"` or `"full"`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Modal => "modal",
            Method::ComplexModal { .. } => "complex-modal",
            Method::Full { .. } => "full",
        }
    }

    /// Condition number of the eigenvector basis (1 for uncoupled modes).
    pub fn condition(&self) -> f64 {
        match self {
            Method::Modal => 1.0,
            Method::ComplexModal { condition } | Method::Full { condition } => *condition,
        }
    }
}

/// Which stepping a general system should use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MethodChoice {
    /// Complex modes when the basis condition number is at most the limit,
    /// else the full matrices.
    Auto,
    /// Complex modes; an error when the basis is worse than the limit.
    ComplexModal,
    /// Full discrete matrices.
    Full,
}

impl MethodChoice {
    /// Parse `"auto"`, `"complex-modal"` (or `"modal"`) and `"full"`.
    pub fn parse(s: &str) -> Result<Self, LtiError> {
        match s {
            "auto" => Ok(MethodChoice::Auto),
            "complex-modal" | "modal" => Ok(MethodChoice::ComplexModal),
            "full" => Ok(MethodChoice::Full),
            _ => Err(LtiError::Shape(format!(
                "unknown method {s:?}; use \"auto\", \"complex-modal\" or \"full\""
            ))),
        }
    }
}

/// Default limit on the condition number of the eigenvector basis for
/// complex-modal stepping: rounding grows with it, and 1e6 keeps the
/// diagonalised recursion within about 1e-10 of the full one.
pub const DEFAULT_MAX_CONDITION: f64 = 1e6;

// ---------------------------------------------------------------------------
// matrix exponential

fn norm1(a: MatRef<'_, f64>) -> f64 {
    let mut best = 0.0f64;
    for j in 0..a.ncols() {
        let mut s = 0.0;
        for i in 0..a.nrows() {
            s += a[(i, j)].abs();
        }
        best = best.max(s);
    }
    best
}

fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    c
}

/// `sum_i coef_i * mats_i`, plus `diag * I`.
fn lincomb(n: usize, terms: &[(f64, &Mat<f64>)], diag: f64) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| {
        let mut s = if i == j { diag } else { 0.0 };
        for (c, m) in terms {
            s += c * m[(i, j)];
        }
        s
    })
}

/// The matrix exponential `e^A` by scaling and squaring with the degree-13
/// Pade approximant (Higham, SIAM J. Matrix Anal. Appl. 26(4), 2005).
pub fn expm(a: MatRef<'_, f64>) -> Mat<f64> {
    const B: [f64; 14] = [
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ];
    const THETA13: f64 = 5.371920351148152;
    let n = a.nrows();
    let nrm = norm1(a);
    let s = if nrm > THETA13 {
        (nrm / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let a1 = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let a2 = mul(a1.as_ref(), a1.as_ref());
    let a4 = mul(a2.as_ref(), a2.as_ref());
    let a6 = mul(a4.as_ref(), a2.as_ref());
    let u_in = lincomb(n, &[(B[13], &a6), (B[11], &a4), (B[9], &a2)], 0.0);
    let u_tail = lincomb(n, &[(B[7], &a6), (B[5], &a4), (B[3], &a2)], B[1]);
    let u_mid = mul(a6.as_ref(), u_in.as_ref());
    let u_sum = lincomb(n, &[(1.0, &u_mid), (1.0, &u_tail)], 0.0);
    let u = mul(a1.as_ref(), u_sum.as_ref());
    let v_in = lincomb(n, &[(B[12], &a6), (B[10], &a4), (B[8], &a2)], 0.0);
    let v_mid = mul(a6.as_ref(), v_in.as_ref());
    let v = lincomb(n, &[(1.0, &v_mid), (B[6], &a6), (B[4], &a4), (B[2], &a2)], B[0]);
    let p = lincomb(n, &[(1.0, &v), (1.0, &u)], 0.0);
    let q = lincomb(n, &[(1.0, &v), (-1.0, &u)], 0.0);
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = mul(r.as_ref(), r.as_ref());
    }
    r
}

/// Exact first-order-hold discretisation of `x' = A x + B u` over a step
/// `h`: returns `(Phi, Ga, Gb)` with `x_{k+1} = Phi x_k + Ga u_k + Gb u_{k+1}`.
pub fn foh_discretise(a: MatRef<'_, f64>, b: MatRef<'_, f64>, h: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let n = a.nrows();
    let m = b.ncols();
    // [[A h, B, 0], [0, 0, I], [0, 0, 0]]: with B (not B h) and I (not I / h)
    // every block stays O(1) for small steps; the input blocks of the
    // exponential are then G0 / h and G1 / h.
    let size = n + 2 * m;
    let big = Mat::from_fn(size, size, |i, j| {
        if i < n && j < n {
            a[(i, j)] * h
        } else if i < n && j >= n && j < n + m {
            b[(i, j - n)]
        } else if i >= n && i < n + m && j == i + m {
            1.0
        } else {
            0.0
        }
    });
    let e = expm(big.as_ref());
    let phi = Mat::from_fn(n, n, |i, j| e[(i, j)]);
    let ga = Mat::from_fn(n, m, |i, j| h * (e[(i, n + j)] - e[(i, n + m + j)]));
    let gb = Mat::from_fn(n, m, |i, j| h * e[(i, n + m + j)]);
    (phi, ga, gb)
}

// ---------------------------------------------------------------------------
// the discrete system

/// The state transition of the internal coordinates.
#[derive(Clone, Debug)]
enum Transition {
    /// `n2` 2x2 blocks on the rows `(j, n2 + j)`, then `real.len()` 1x1
    /// blocks on the rows `2 n2 + i`.
    Blocks {
        n2: usize,
        p11: Vec<f64>,
        p12: Vec<f64>,
        p21: Vec<f64>,
        p22: Vec<f64>,
        real: Vec<f64>,
    },
    /// Full `Phi`, column-major `n x n`.
    Full(Vec<f64>),
}

/// Change of basis between the user's state and the internal one:
/// `x_user = T x_internal`.
#[derive(Clone, Debug)]
enum Basis {
    Identity,
    Dense { t: Mat<f64>, t_inv: Mat<f64> },
}

/// An LTI system discretised exactly for a first-order-hold input at a fixed
/// step, ready to be stepped by an [`Integrator`].
#[derive(Clone, Debug)]
pub struct DiscreteSystem {
    n: usize,
    m: usize,
    p: usize,
    h: f64,
    transition: Transition,
    basis: Basis,
    /// `H = Phi Gb + Ga`, internal coordinates, `n x m`.
    h_in: Mat<f64>,
    /// `Gb`, internal coordinates, `n x m`.
    gb: Mat<f64>,
    /// `C T`, `p x n`.
    c: Mat<f64>,
    /// `C T Gb + D`, `p x m`.
    d_xi: Mat<f64>,
    method: Method,
    eigenvalues: Vec<(f64, f64)>,
    /// Uncoupled modes: the SIMD kernel stepping the true state.
    modal: Option<Box<ModalKernel>>,
}

/// The modal kernel with its output matrices: `y = C x + D u` on the
/// kernel's padded state (`C` padded with zero columns).
#[derive(Clone, Debug)]
struct ModalKernel {
    path: ModalPath,
    c_pad: Mat<f64>,
    d: Mat<f64>,
}

impl ModalKernel {
    /// `c` is `(p, 2 nm)` on `[q, q']`, `d` is `(p, m)`.
    fn new(path: ModalPath, c: MatRef<'_, f64>, d: Mat<f64>) -> Self {
        let (nm, nmp) = (path.nm, path.nmp);
        let mut c_pad = Mat::<f64>::zeros(c.nrows(), 2 * nmp);
        for i in 0..c.nrows() {
            for j in 0..nm {
                c_pad[(i, j)] = c[(i, j)];
                c_pad[(i, nmp + j)] = c[(i, nm + j)];
            }
        }
        Self { path, c_pad, d }
    }

    /// Offset in the padded state of user state `r` (`q` rows then `q'`).
    fn offset(&self, r: usize) -> usize {
        if r < self.path.nm {
            r
        } else {
            self.path.nmp + r - self.path.nm
        }
    }
}

fn check_finite(what: &'static str, a: MatRef<'_, f64>) -> Result<(), LtiError> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let v = a[(i, j)];
            if !v.is_finite() {
                return Err(LtiError::NonFinite {
                    what,
                    row: i,
                    col: j,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

fn check_step(h: f64) -> Result<(), LtiError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(LtiError::NonPositiveStep(h))
    }
}

/// Discretise the 2x2 or 1x1 blocks and assemble `H`, `Gb` in the internal
/// SoA layout. `blocks2[j]` is the continuous 2x2 block of rows
/// `(j, n2 + j)`, `real[i]` the eigenvalue of row `2 n2 + i`; `b_int` is the
/// input matrix in internal coordinates.
fn discretise_blocks(
    blocks2: &[[f64; 4]],
    real: &[f64],
    b_int: MatRef<'_, f64>,
    h: f64,
    balance: bool,
) -> (Transition, Mat<f64>, Mat<f64>, Vec<[f64; 8]>) {
    let n2 = blocks2.len();
    let mut coeffs = Vec::with_capacity(n2);
    let n = 2 * n2 + real.len();
    let m = b_int.ncols();
    let mut h_in = Mat::<f64>::zeros(n, m);
    let mut gb = Mat::<f64>::zeros(n, m);
    let (mut p11, mut p12, mut p21, mut p22) = (vec![0.0; n2], vec![0.0; n2], vec![0.0; n2], vec![0.0; n2]);
    let eye2 = Mat::<f64>::identity(2, 2);
    for (j, blk) in blocks2.iter().enumerate() {
        // balance a companion block [[0, 1], [-w^2, -2 zeta w]] by
        // x_hat = S x, S = diag(s, 1), so that its entries are of one size
        let s = if balance {
            let w = (-blk[2]).max(0.0).sqrt();
            w.max(1.0 / h)
        } else {
            1.0
        };
        let a = Mat::from_fn(2, 2, |r, c| {
            let v = blk[2 * r + c];
            match (r, c) {
                (0, 1) => v * s,
                (1, 0) => v / s,
                _ => v,
            }
        });
        let (phi_h, ga_h, gb_h) = foh_discretise(a.as_ref(), eye2.as_ref(), h);
        // back to x = S^-1 x_hat: M = S^-1 M_hat S
        let unb = |mm: &Mat<f64>| {
            Mat::from_fn(2, 2, |r, c| match (r, c) {
                (0, 1) => mm[(r, c)] / s,
                (1, 0) => mm[(r, c)] * s,
                _ => mm[(r, c)],
            })
        };
        let (phi, ga, gbb) = (unb(&phi_h), unb(&ga_h), unb(&gb_h));
        p11[j] = phi[(0, 0)];
        p12[j] = phi[(0, 1)];
        p21[j] = phi[(1, 0)];
        p22[j] = phi[(1, 1)];
        // the modal kernel's coefficients: the force enters the second row
        coeffs.push([
            phi[(0, 0)],
            phi[(0, 1)],
            phi[(1, 0)],
            phi[(1, 1)],
            ga[(0, 1)],
            ga[(1, 1)],
            gbb[(0, 1)],
            gbb[(1, 1)],
        ]);
        // H_blk = (Phi Gb + Ga) B_blk, Gb_blk = Gb B_blk
        let hh = Mat::from_fn(2, 2, |r, c| {
            phi[(r, 0)] * gbb[(0, c)] + phi[(r, 1)] * gbb[(1, c)] + ga[(r, c)]
        });
        let rows = [j, n2 + j];
        for k in 0..m {
            let (b0, b1) = (b_int[(rows[0], k)], b_int[(rows[1], k)]);
            for (r, &row) in rows.iter().enumerate() {
                h_in[(row, k)] = hh[(r, 0)] * b0 + hh[(r, 1)] * b1;
                gb[(row, k)] = gbb[(r, 0)] * b0 + gbb[(r, 1)] * b1;
            }
        }
    }
    let eye1 = Mat::<f64>::identity(1, 1);
    let mut rphi = vec![0.0; real.len()];
    for (i, &lam) in real.iter().enumerate() {
        let a = Mat::from_fn(1, 1, |_, _| lam);
        let (phi, ga, gbb) = foh_discretise(a.as_ref(), eye1.as_ref(), h);
        rphi[i] = phi[(0, 0)];
        let hh = phi[(0, 0)] * gbb[(0, 0)] + ga[(0, 0)];
        let row = 2 * n2 + i;
        for k in 0..m {
            h_in[(row, k)] = hh * b_int[(row, k)];
            gb[(row, k)] = gbb[(0, 0)] * b_int[(row, k)];
        }
    }
    (
        Transition::Blocks {
            n2,
            p11,
            p12,
            p21,
            p22,
            real: rphi,
        },
        h_in,
        gb,
        coeffs,
    )
}

fn output_matrices(c_int: Mat<f64>, d: MatRef<'_, f64>, gb: &Mat<f64>) -> (Mat<f64>, Mat<f64>) {
    let mut d_xi = Mat::from_fn(d.nrows(), d.ncols(), |i, j| d[(i, j)]);
    matmul(d_xi.as_mut(), Accum::Add, c_int.as_ref(), gb.as_ref(), 1.0, Par::Seq);
    (c_int, d_xi)
}

impl DiscreteSystem {
    /// Uncoupled modes `q_j'' + 2 zeta_j w_j q_j' + w_j^2 q_j = sum_k L[j, k] u_k`.
    ///
    /// The state is `[q_0 .. q_{n-1}, q_0' .. q_{n-1}']`; the outputs are
    /// `y = C x + D u` with `C` of shape `(p, 2 n)` in that order.
    ///
    /// * `omega`: circular frequencies [rad/s], `>= 0`;
    /// * `zeta`: damping ratios, `>= 0`;
    /// * `modal_input`: `L`, `(n_modes, n_inputs)`;
    /// * `h`: the step [s].
    pub fn modal(
        omega: &[f64],
        zeta: &[f64],
        modal_input: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        h: f64,
    ) -> Result<Self, LtiError> {
        check_step(h)?;
        let nm = omega.len();
        if zeta.len() != nm {
            return Err(LtiError::Shape(format!(
                "one damping ratio per mode is needed: {} modes but {} damping ratios",
                nm,
                zeta.len()
            )));
        }
        if modal_input.nrows() != nm {
            return Err(LtiError::Shape(format!(
                "the modal input matrix needs one row per mode: {} modes but {} rows",
                nm,
                modal_input.nrows()
            )));
        }
        let m = modal_input.ncols();
        let n = 2 * nm;
        if c.ncols() != n || d.nrows() != c.nrows() || d.ncols() != m {
            return Err(LtiError::Shape(format!(
                "output matrices: C must be (n_outputs, {n}) and D (n_outputs, {m}); got C {:?} and D {:?}",
                (c.nrows(), c.ncols()),
                (d.nrows(), d.ncols())
            )));
        }
        for (j, (&w, &z)) in omega.iter().zip(zeta).enumerate() {
            if !(w.is_finite() && w >= 0.0) {
                return Err(LtiError::InvalidFrequency {
                    mode: j,
                    value: w / (2.0 * std::f64::consts::PI),
                });
            }
            if !(z.is_finite() && z >= 0.0) {
                return Err(LtiError::InvalidDamping { mode: j, value: z });
            }
        }
        check_finite("the modal input matrix", modal_input)?;
        check_finite("C", c)?;
        check_finite("D", d)?;
        let blocks: Vec<[f64; 4]> = omega
            .iter()
            .zip(zeta)
            .map(|(&w, &z)| [0.0, 1.0, -w * w, -2.0 * z * w])
            .collect();
        let b_int = Mat::from_fn(n, m, |i, k| if i >= nm { modal_input[(i - nm, k)] } else { 0.0 });
        let (transition, h_in, gb, coeffs) = discretise_blocks(&blocks, &[], b_int.as_ref(), h, true);
        let c_int = Mat::from_fn(c.nrows(), n, |i, j| c[(i, j)]);
        let kernel = ModalKernel::new(
            ModalPath::new(&coeffs, m, |j, k| modal_input[(j, k)]),
            c_int.as_ref(),
            Mat::from_fn(d.nrows(), d.ncols(), |i, j| d[(i, j)]),
        );
        let (c, d_xi) = output_matrices(c_int, d, &gb);
        let mut eigenvalues = Vec::with_capacity(n);
        for (&w, &z) in omega.iter().zip(zeta) {
            if z < 1.0 {
                let wd = w * (1.0 - z * z).sqrt();
                eigenvalues.push((-z * w, wd));
                eigenvalues.push((-z * w, -wd));
            } else {
                let r = w * (z * z - 1.0).sqrt();
                eigenvalues.push((-z * w + r, 0.0));
                eigenvalues.push((-z * w - r, 0.0));
            }
        }
        Ok(Self {
            n,
            m,
            p: c.nrows(),
            h,
            transition,
            basis: Basis::Identity,
            h_in,
            gb,
            c,
            d_xi,
            method: Method::Modal,
            eigenvalues,
            modal: Some(Box::new(kernel)),
        })
    }

    /// A general system `x' = A x + B u`, `y = C x + D u`.
    ///
    /// With [`MethodChoice::Auto`] it is stepped in its complex modes when
    /// the eigenvector basis (columns scaled to unit norm) has a 2-norm
    /// condition number of at most `max_condition`, else with the full
    /// discrete matrices. An eigenvalue with a real part above
    /// `1e-10 * max(1, ||A||_F)` is refused as unstable.
    pub fn state_space(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        h: f64,
        choice: MethodChoice,
        max_condition: f64,
    ) -> Result<Self, LtiError> {
        check_step(h)?;
        let n = a.nrows();
        if n == 0 || a.ncols() != n {
            return Err(LtiError::Shape(format!(
                "A must be square with at least one state; got shape {:?}",
                (a.nrows(), a.ncols())
            )));
        }
        let m = b.ncols();
        if b.nrows() != n {
            return Err(LtiError::Shape(format!(
                "B must have one row per state: A is {n}x{n} but B has {} rows",
                b.nrows()
            )));
        }
        if c.ncols() != n {
            return Err(LtiError::Shape(format!(
                "C must have one column per state: A is {n}x{n} but C has {} columns",
                c.ncols()
            )));
        }
        if d.nrows() != c.nrows() || d.ncols() != m {
            return Err(LtiError::Shape(format!(
                "D must be (n_outputs, n_inputs) = {:?}; got {:?}",
                (c.nrows(), m),
                (d.nrows(), d.ncols())
            )));
        }
        check_finite("A", a)?;
        check_finite("B", b)?;
        check_finite("C", c)?;
        check_finite("D", d)?;
        let a_own = Mat::from_fn(n, n, |i, j| a[(i, j)]);
        let evd = a_own.eigen().map_err(|e| LtiError::Eigen(format!("{e:?}")))?;
        let s = evd.S();
        let u = evd.U();
        let mut eigenvalues = Vec::with_capacity(n);
        for i in 0..n {
            eigenvalues.push((s[i].re, s[i].im));
        }
        let fro = {
            let mut acc = 0.0;
            for j in 0..n {
                for i in 0..n {
                    acc += a[(i, j)] * a[(i, j)];
                }
            }
            acc.sqrt()
        };
        let tol = 1e-10 * fro.max(1.0);
        if let Some(&(re, im)) = eigenvalues
            .iter()
            .filter(|(re, _)| *re > tol)
            .max_by(|x, y| x.0.total_cmp(&y.0))
        {
            return Err(LtiError::Unstable { re, im, tolerance: tol });
        }
        // real basis: [Re v, Im v] per conjugate pair, v per real eigenvalue
        let mut pairs = Vec::new();
        let mut reals = Vec::new();
        let mut i = 0;
        let mut paired = true;
        while i < n {
            if s[i].im == 0.0 {
                reals.push(i);
                i += 1;
            } else if i + 1 < n && s[i + 1].re == s[i].re && s[i + 1].im == -s[i].im {
                pairs.push(i);
                i += 2;
            } else {
                paired = false;
                break;
            }
        }
        let n2 = pairs.len();
        let mut condition = f64::INFINITY;
        let mut t = Mat::<f64>::zeros(n, n);
        if paired {
            for (j, &col) in pairs.iter().enumerate() {
                let mut nrm = 0.0;
                for r in 0..n {
                    nrm += u[(r, col)].re.powi(2) + u[(r, col)].im.powi(2);
                }
                let nrm = nrm.sqrt();
                for r in 0..n {
                    t[(r, j)] = u[(r, col)].re / nrm;
                    t[(r, n2 + j)] = u[(r, col)].im / nrm;
                }
            }
            for (k, &col) in reals.iter().enumerate() {
                let mut nrm = 0.0;
                for r in 0..n {
                    nrm += u[(r, col)].re.powi(2);
                }
                let nrm = nrm.sqrt();
                for r in 0..n {
                    t[(r, 2 * n2 + k)] = u[(r, col)].re / nrm;
                }
            }
            if let Ok(sv) = t.singular_values() {
                let smax = sv.iter().cloned().fold(0.0f64, f64::max);
                let smin = sv.iter().cloned().fold(f64::INFINITY, f64::min);
                if smin > 0.0 && smin.is_finite() {
                    condition = smax / smin;
                }
            }
        }
        let use_modes = match choice {
            MethodChoice::Full => false,
            MethodChoice::Auto => condition <= max_condition,
            MethodChoice::ComplexModal => {
                if condition <= max_condition {
                    true
                } else {
                    return Err(LtiError::NotDiagonalisable {
                        condition,
                        limit: max_condition,
                    });
                }
            }
        };
        if use_modes {
            let lu = t.partial_piv_lu();
            let t_inv = lu.solve(Mat::<f64>::identity(n, n));
            let b_int = mul(t_inv.as_ref(), b);
            let blocks: Vec<[f64; 4]> = pairs
                .iter()
                .map(|&col| {
                    let (sig, w) = (s[col].re, s[col].im);
                    [sig, w, -w, sig]
                })
                .collect();
            let real: Vec<f64> = reals.iter().map(|&col| s[col].re).collect();
            let (transition, h_in, gb, _) = discretise_blocks(&blocks, &real, b_int.as_ref(), h, false);
            let c_int = mul(c, t.as_ref());
            let (c, d_xi) = output_matrices(c_int, d, &gb);
            Ok(Self {
                n,
                m,
                p: c.nrows(),
                h,
                transition,
                basis: Basis::Dense { t, t_inv },
                h_in,
                gb,
                c,
                d_xi,
                method: Method::ComplexModal { condition },
                eigenvalues,
                modal: None,
            })
        } else {
            let (phi, ga, gb) = foh_discretise(a, b, h);
            let mut h_in = ga;
            matmul(h_in.as_mut(), Accum::Add, phi.as_ref(), gb.as_ref(), 1.0, Par::Seq);
            let mut phi_cm = vec![0.0; n * n];
            for j in 0..n {
                for i in 0..n {
                    phi_cm[j * n + i] = phi[(i, j)];
                }
            }
            let c_int = Mat::from_fn(c.nrows(), n, |i, j| c[(i, j)]);
            let (c, d_xi) = output_matrices(c_int, d, &gb);
            Ok(Self {
                n,
                m,
                p: c.nrows(),
                h,
                transition: Transition::Full(phi_cm),
                basis: Basis::Identity,
                h_in,
                gb,
                c,
                d_xi,
                method: Method::Full { condition },
                eigenvalues,
                modal: None,
            })
        }
    }

    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.n
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.m
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.p
    }
    /// The step [s].
    pub fn step(&self) -> f64 {
        self.h
    }
    /// How the state is stepped.
    pub fn method(&self) -> Method {
        self.method
    }
    /// Eigenvalues of the continuous system `(re, im)` [1/s].
    pub fn eigenvalues(&self) -> &[(f64, f64)] {
        &self.eigenvalues
    }

    fn to_internal(&self, x: &[f64]) -> Vec<f64> {
        match &self.basis {
            Basis::Identity => x.to_vec(),
            Basis::Dense { t_inv, .. } => (0..self.n)
                .map(|i| (0..self.n).map(|j| t_inv[(i, j)] * x[j]).sum())
                .collect(),
        }
    }

    fn to_user(&self, x: &[f64]) -> Vec<f64> {
        match &self.basis {
            Basis::Identity => x.to_vec(),
            Basis::Dense { t, .. } => (0..self.n)
                .map(|i| (0..self.n).map(|j| t[(i, j)] * x[j]).sum())
                .collect(),
        }
    }
}

// ---------------------------------------------------------------------------
// stepping

/// Steps a [`DiscreteSystem`] through an input given in chunks of any
/// length; consecutive calls of [`Integrator::push`] give the same result as
/// one call on the whole input.
#[derive(Clone, Debug)]
pub struct Integrator {
    sys: DiscreteSystem,
    /// `xi` at the last sample pushed (or the initial `xi` source).
    xi: Vec<f64>,
    u_prev: Vec<f64>,
    x0_int: Vec<f64>,
    started: bool,
    samples: u64,
    /// Internal state rows written by `push` into `states` (modal path:
    /// modal coordinates), and their `Gb` rows.
    keep: Vec<usize>,
    gb_keep: Mat<f64>,
    buf: Vec<f64>,
    chunk: usize,
    /// For block transitions of some size, the modes split into two
    /// independent groups, each stepped by its own integrator (in parallel
    /// for long inputs). The split depends on the system only, never on the
    /// number of threads or the input length, so the numbers do not either.
    parts: Vec<Part>,
    /// Block transitions without kept states: the SIMD block kernel.
    blocks: Option<Box<BlockKernel>>,
}

/// The block kernel of a [`Transition::Blocks`] system with its output
/// matrices on the kernel's padded state.
#[derive(Clone, Debug)]
struct BlockKernel {
    path: BlockPath,
    /// Padded slot of each internal row.
    slot: Vec<usize>,
    /// `y = C xi + D u` on the kernel's padded state.
    out: BlockOutputs,
}

impl BlockKernel {
    fn new(sys: &DiscreteSystem) -> Option<Self> {
        let Transition::Blocks {
            n2,
            p11,
            p12,
            p21,
            p22,
            real,
        } = &sys.transition
        else {
            return None;
        };
        let (n2, nr, m) = (*n2, real.len(), sys.m);
        // conjugate pairs, then the real eigenvalues two to a block
        let mut blocks: Vec<[f64; 4]> = (0..n2).map(|j| [p11[j], p12[j], p21[j], p22[j]]).collect();
        let mut rows_a: Vec<usize> = (0..n2).collect();
        let mut rows_b: Vec<Option<usize>> = (0..n2).map(|j| Some(n2 + j)).collect();
        for pair in (0..nr).collect::<Vec<_>>().chunks(2) {
            let second = pair.get(1).copied();
            blocks.push([real[pair[0]], 0.0, 0.0, second.map_or(0.0, |i| real[i])]);
            rows_a.push(2 * n2 + pair[0]);
            rows_b.push(second.map(|i| 2 * n2 + i));
        }
        let h = &sys.h_in;
        let path = BlockPath::new(
            &blocks,
            m,
            |j, k| h[(rows_a[j], k)],
            |j, k| rows_b[j].map_or(0.0, |r| h[(r, k)]),
        );
        let nbp = path.nbp;
        let mut slot = vec![0; sys.n];
        for (j, &r) in rows_a.iter().enumerate() {
            slot[r] = j;
        }
        for (j, r) in rows_b.iter().enumerate() {
            if let Some(r) = *r {
                slot[r] = nbp + j;
            }
        }
        let mut row_of = vec![0; 2 * nbp];
        for (r, &sl) in slot.iter().enumerate() {
            row_of[sl] = r;
        }
        let out = BlockOutputs::new(
            sys.p,
            m,
            slot.clone(),
            |o, sl| sys.c[(o, row_of[sl])],
            |o, k| sys.d_xi[(o, k)],
        );
        Some(Self { path, slot, out })
    }
}

/// One group of modes of a split [`Integrator`].
#[derive(Clone, Debug)]
struct Part {
    integ: Integrator,
    /// Internal rows of the whole system, in the part's state order.
    rows: Vec<usize>,
    /// Positions in the whole integrator's `keep` list of the part's kept
    /// states, in the part's `keep` order.
    keep_pos: Vec<usize>,
}

/// Systems with at least this many states are split into two groups of modes.
const SPLIT_MIN_STATES: usize = 16;
/// Inputs with at least this many state-samples run the groups in parallel.
const PARALLEL_MIN_WORK: usize = 200_000;

/// The number of 2x2 blocks of the first group of a split: half, or a
/// little less when that makes it a whole number of kernel lanes (eight),
/// so that neither group steps padding it could do without (40 blocks:
/// 16 + 24 lanes rather than 24 + 24). The first group, which also writes
/// the outputs, gets the smaller share.
fn split_point(n2: usize) -> usize {
    let half = n2 / 2;
    let lanes = crate::lti_kernel::BLANES;
    let down = half / lanes * lanes;
    if down > 0 && half - down <= lanes / 2 {
        down
    } else {
        half
    }
}

/// The two groups of a block transition: the first [`split_point`] 2x2
/// blocks and the first half of the 1x1 blocks, and the rest, as internal
/// rows of the whole system.
fn split_rows(n2: usize, n_real: usize) -> [Vec<usize>; 2] {
    let (h2, hr) = (split_point(n2), n_real / 2);
    let group = |b: std::ops::Range<usize>, r: std::ops::Range<usize>| -> Vec<usize> {
        b.clone()
            .chain(b.map(|j| n2 + j))
            .chain(r.map(|i| 2 * n2 + i))
            .collect()
    };
    [group(0..h2, 0..hr), group(h2..n2, hr..n_real)]
}

impl DiscreteSystem {
    /// The subsystem of the internal rows `rows` (a union of whole blocks,
    /// 2x2 blocks first), in internal coordinates; `with_feedthrough` keeps
    /// the direct term (exactly one part has it).
    fn part(&self, rows: &[usize], n2_part: usize, with_feedthrough: bool) -> DiscreteSystem {
        let Transition::Blocks {
            n2,
            p11,
            p12,
            p21,
            p22,
            real,
        } = &self.transition
        else {
            unreachable!("only block transitions are split")
        };
        let blk: Vec<usize> = rows[..n2_part].to_vec();
        let reals: Vec<usize> = rows[2 * n2_part..].iter().map(|&r| r - 2 * n2).collect();
        let pick = |v: &Vec<f64>| blk.iter().map(|&j| v[j]).collect::<Vec<f64>>();
        let transition = Transition::Blocks {
            n2: n2_part,
            p11: pick(p11),
            p12: pick(p12),
            p21: pick(p21),
            p22: pick(p22),
            real: reals.iter().map(|&i| real[i]).collect(),
        };
        let np = rows.len();
        DiscreteSystem {
            n: np,
            m: self.m,
            p: self.p,
            h: self.h,
            transition,
            basis: Basis::Identity,
            h_in: Mat::from_fn(np, self.m, |i, k| self.h_in[(rows[i], k)]),
            gb: Mat::from_fn(np, self.m, |i, k| self.gb[(rows[i], k)]),
            c: Mat::from_fn(self.p, np, |o, i| self.c[(o, rows[i])]),
            d_xi: if with_feedthrough {
                self.d_xi.clone()
            } else {
                Mat::zeros(self.p, self.m)
            },
            method: self.method,
            eigenvalues: Vec::new(),
            modal: self.modal.as_ref().map(|k| {
                let c_user = Mat::from_fn(self.p, np, |o, i| self.c[(o, rows[i])]);
                let d = if with_feedthrough {
                    k.d.clone()
                } else {
                    Mat::zeros(self.p, self.m)
                };
                Box::new(ModalKernel::new(k.path.subset(&blk), c_user.as_ref(), d))
            }),
        }
    }
}

impl Integrator {
    /// A new integrator starting from `x0` (user coordinates, zero when
    /// `None`). `keep` lists the states, by index in the user's state order,
    /// that [`Integrator::push`] also writes out; it is only available for
    /// modal and full stepping (whose internal coordinates are the user's).
    pub fn new(sys: DiscreteSystem, x0: Option<&[f64]>, keep: Vec<usize>) -> Result<Self, LtiError> {
        Self::build(sys, x0, keep, true)
    }

    /// [`Integrator::new`]; `split` allows the split into two groups of
    /// modes (a group is never split again).
    fn build(sys: DiscreteSystem, x0: Option<&[f64]>, keep: Vec<usize>, split: bool) -> Result<Self, LtiError> {
        let n = sys.n;
        let x0 = match x0 {
            None => vec![0.0; n],
            Some(x) => {
                if x.len() != n {
                    return Err(LtiError::Shape(format!(
                        "the initial state needs {n} values (one per state); got {}",
                        x.len()
                    )));
                }
                for (i, &v) in x.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(LtiError::NonFinite {
                            what: "the initial state",
                            row: i,
                            col: 0,
                            value: v,
                        });
                    }
                }
                x.to_vec()
            }
        };
        if !keep.is_empty() && matches!(sys.basis, Basis::Dense { .. }) {
            return Err(LtiError::Internal(
                "states can only be kept for modal or full stepping; request them as outputs".into(),
            ));
        }
        if let Some(&bad) = keep.iter().find(|&&k| k >= n) {
            return Err(LtiError::Shape(format!(
                "state {bad} kept but the system has {n} states"
            )));
        }
        let x0_int = sys.to_internal(&x0);
        let gb_keep = Mat::from_fn(keep.len(), sys.m, |i, k| sys.gb[(keep[i], k)]);
        // chunk length: keep the n x chunk scratch within a few hundred kB
        let chunk = (131072 / n.max(1)).clamp(256, 8192);
        let mut parts = Vec::new();
        if let Transition::Blocks { n2, real, .. } = &sys.transition {
            if split && n >= SPLIT_MIN_STATES {
                let groups = split_rows(*n2, real.len());
                let n2_parts = [split_point(*n2), *n2 - split_point(*n2)];
                for (g, rows) in groups.iter().enumerate() {
                    let sub = sys.part(rows, n2_parts[g], g == 0);
                    let mut pkeep = Vec::new();
                    let mut keep_pos = Vec::new();
                    for (pos, &k) in keep.iter().enumerate() {
                        if let Some(local) = rows.iter().position(|&r| r == k) {
                            pkeep.push(local);
                            keep_pos.push(pos);
                        }
                    }
                    let px0: Vec<f64> = rows.iter().map(|&r| x0_int[r]).collect();
                    let integ = Integrator::build(sub, Some(&px0), pkeep, false)?;
                    parts.push(Part {
                        integ,
                        rows: rows.clone(),
                        keep_pos,
                    });
                }
            }
        }
        // what steps this integrator itself: its groups, the modal kernel,
        // the block kernel (complex modes never keep states), or the
        // general loop on the full matrices with its n x chunk scratch
        let blocks = if parts.is_empty() && sys.modal.is_none() {
            BlockKernel::new(&sys).map(Box::new)
        } else {
            None
        };
        let general = parts.is_empty() && sys.modal.is_none() && blocks.is_none();
        Ok(Self {
            parts,
            blocks,
            xi: vec![0.0; n],
            u_prev: vec![0.0; sys.m],
            x0_int,
            started: false,
            samples: 0,
            keep,
            gb_keep,
            buf: if general { vec![0.0; n * chunk] } else { Vec::new() },
            chunk,
            sys,
        })
    }

    /// The system being stepped.
    pub fn system(&self) -> &DiscreteSystem {
        &self.sys
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Number of states written out by [`Integrator::push`].
    pub fn n_kept(&self) -> usize {
        self.keep.len()
    }

    /// The state at the last sample pushed (the initial state before the
    /// first), in the user's coordinates.
    pub fn state(&self) -> Vec<f64> {
        if !self.parts.is_empty() {
            let mut x = vec![0.0; self.sys.n];
            for part in &self.parts {
                for (&r, v) in part.rows.iter().zip(part.integ.state()) {
                    x[r] = v;
                }
            }
            return self.sys.to_user(&x);
        }
        if !self.started {
            return self.sys.to_user(&self.x0_int);
        }
        if self.sys.modal.is_some() {
            // the modal kernel keeps the true state
            return self.xi.clone();
        }
        let mut x = self.xi.clone();
        for (i, xi) in x.iter_mut().enumerate() {
            for k in 0..self.sys.m {
                *xi += self.sys.gb[(i, k)] * self.u_prev[k];
            }
        }
        self.sys.to_user(&x)
    }

    /// Step through the samples `u` (`n_inputs x L`, any strides), writing
    /// the outputs `y` (`n_outputs x L`) and, when states are kept, `states`
    /// (`keep.len() x L`).
    pub fn push(
        &mut self,
        u: MatRef<'_, f64>,
        y: MatMut<'_, f64>,
        states: Option<MatMut<'_, f64>>,
    ) -> Result<(), LtiError> {
        let (m, p) = (self.sys.m, self.sys.p);
        let len = u.ncols();
        if u.nrows() != m {
            return Err(LtiError::Shape(format!(
                "the input needs one row per system input: the system has {m} inputs but the input has {} rows",
                u.nrows()
            )));
        }
        if y.nrows() != p || y.ncols() != len {
            return Err(LtiError::Internal(format!(
                "output buffer {:?}, expected {:?}",
                (y.nrows(), y.ncols()),
                (p, len)
            )));
        }
        if let Some(s) = states.as_ref() {
            if s.nrows() != self.keep.len() || s.ncols() != len {
                return Err(LtiError::Internal("state buffer of the wrong shape".into()));
            }
        } else if !self.keep.is_empty() {
            return Err(LtiError::Internal("states are kept but no buffer was given".into()));
        }
        // refuse bad samples before touching the state
        if !all_finite(u) {
            for j in 0..len {
                for i in 0..m {
                    let v = u[(i, j)];
                    if !v.is_finite() {
                        return Err(LtiError::NonFiniteInput {
                            row: i,
                            sample: self.samples + j as u64,
                            value: v,
                        });
                    }
                }
            }
        }
        if self.split_blocks() {
            self.push_split_blocks(u, y);
        } else if !self.parts.is_empty() {
            self.push_parts(u, y, states);
        } else {
            let mut rows = Vec::with_capacity(self.keep.len());
            if let Some(st) = states {
                let mut rest = st;
                for _ in 0..self.keep.len() {
                    let (first, tail) = rest.split_at_row_mut(1);
                    rows.push(first);
                    rest = tail;
                }
            }
            self.step_chunks(u, y, rows);
        }
        self.samples += len as u64;
        Ok(())
    }

    /// The chunked stepping loop (arguments checked by the caller).
    fn step_chunks(&mut self, u: MatRef<'_, f64>, mut y: MatMut<'_, f64>, mut states: Vec<MatMut<'_, f64>>) {
        if self.sys.modal.is_some() {
            self.step_modal(u, y, states);
            return;
        }
        if self.blocks.is_some() {
            self.step_blocks(u, y);
            return;
        }
        let Transition::Full(phi) = &self.sys.transition else {
            unreachable!("block transitions are stepped by the kernels")
        };
        let (n, m, p) = (self.sys.n, self.sys.m, self.sys.p);
        let len = u.ncols();
        let mut ubuf = vec![0.0; m * self.chunk.min(len)];
        let hcols: Vec<f64> = (0..m)
            .flat_map(|k| (0..n).map(move |i| (i, k)))
            .map(|(i, k)| self.sys.h_in[(i, k)])
            .collect();
        let gbk: Vec<f64> = (0..self.keep.len())
            .flat_map(|r| (0..m).map(move |k| (r, k)))
            .map(|(r, k)| self.gb_keep[(r, k)])
            .collect();
        let mut start = 0;
        while start < len {
            let kc = self.chunk.min(len - start);
            let uc = u.subcols(start, kc);
            // the chunk's inputs, sample-major (m per sample)
            let ub = &mut ubuf[..m * kc];
            sample_major(uc, ub);
            // forcing: column i holds H u_{i-1}
            if kc > 1 && m <= 4 {
                force_columns(&mut self.buf[n..n * kc], &hcols, &ub[..m * (kc - 1)], n, m);
            } else if kc > 1 {
                // more inputs: a GEMM pays
                let buf = MatMut::from_column_major_slice_mut(&mut self.buf[..n * kc], n, kc);
                matmul(
                    buf.subcols_mut(1, kc - 1),
                    Accum::Replace,
                    self.sys.h_in.as_ref(),
                    uc.subcols(0, kc - 1),
                    1.0,
                    Par::Seq,
                );
            }
            let data = &mut self.buf[..n * kc];
            let col0 = &mut data[..n];
            if self.started {
                for (i, c) in col0.iter_mut().enumerate() {
                    let mut s = 0.0;
                    for k in 0..m {
                        s += self.sys.h_in[(i, k)] * self.u_prev[k];
                    }
                    *c = s;
                }
                step_into(phi, &self.xi, col0);
            } else {
                for (i, c) in col0.iter_mut().enumerate() {
                    let mut s = self.x0_int[i];
                    for k in 0..m {
                        s -= self.sys.gb[(i, k)] * uc[(k, 0)];
                    }
                    *c = s;
                }
                self.started = true;
            }
            for i in 1..kc {
                let (prev, cur) = data[(i - 1) * n..(i + 1) * n].split_at_mut(n);
                step_into(phi, prev, cur);
            }
            self.xi.copy_from_slice(&data[(kc - 1) * n..kc * n]);
            for k in 0..m {
                self.u_prev[k] = uc[(k, kc - 1)];
            }
            let buf = MatRef::from_column_major_slice(&self.buf[..n * kc], n, kc);
            // outputs: y = C xi + (C Gb + D) u
            let mut yc = y.rb_mut().subcols_mut(start, kc);
            if p > 0 {
                matmul(yc.rb_mut(), Accum::Replace, self.sys.c.as_ref(), buf, 1.0, Par::Seq);
                if m > 0 {
                    matmul(yc.rb_mut(), Accum::Add, self.sys.d_xi.as_ref(), uc, 1.0, Par::Seq);
                }
            }
            // kept states: x = xi + Gb u, one output row at a time
            if !self.keep.is_empty() {
                let ub = &ubuf[..m * kc];
                let src = &self.buf[..n * kc];
                let value = |r: usize, row: usize, j: usize| {
                    let mut v = src[row + j * n];
                    for (gk, uk) in gbk[r * m..(r + 1) * m].iter().zip(&ub[j * m..(j + 1) * m]) {
                        v += gk * uk;
                    }
                    v
                };
                let mut outs: Vec<&mut [f64]> = Vec::with_capacity(states.len());
                let mut all_rows = true;
                for st in states.iter_mut() {
                    match st.rb_mut().subcols_mut(start, kc).try_as_row_major_mut() {
                        Some(v) => outs.push(v.row_mut(0).as_slice_mut()),
                        None => {
                            all_rows = false;
                            break;
                        }
                    }
                }
                if all_rows {
                    // tiles of 8 samples: whole columns of the chunk in, one
                    // cache line per kept row out
                    const TILE: usize = 8;
                    let mut j0 = 0;
                    while j0 < kc {
                        let j1 = (j0 + TILE).min(kc);
                        for (r, (&row, out)) in self.keep.iter().zip(outs.iter_mut()).enumerate() {
                            for (j, o) in out[j0..j1].iter_mut().enumerate() {
                                *o = value(r, row, j0 + j);
                            }
                        }
                        j0 = j1;
                    }
                } else {
                    drop(outs);
                    for (r, (&row, st)) in self.keep.iter().zip(states.iter_mut()).enumerate() {
                        let mut sc = st.rb_mut().subcols_mut(start, kc);
                        for j in 0..kc {
                            sc[(0, j)] = value(r, row, j);
                        }
                    }
                }
            }
            start += kc;
        }
    }
}

impl Integrator {
    /// The stepping loop of uncoupled modes: the SIMD kernel on the true
    /// state, `self.xi` holding `x` (not `xi`) between calls. Without
    /// outputs, the kept states are written by the kernel straight into
    /// their rows; with outputs, all states of a chunk go to a scratch first.
    fn step_modal(&mut self, u: MatRef<'_, f64>, mut y: MatMut<'_, f64>, mut states: Vec<MatMut<'_, f64>>) {
        let Some(kern) = self.sys.modal.as_deref() else {
            unreachable!("step_modal is only called for the modal kernel")
        };
        let mp = &kern.path;
        let (nm, nmp, m, p) = (mp.nm, mp.nmp, self.sys.m, self.sys.p);
        let len = u.ncols();
        const CHUNK: usize = 256;
        let mut store = Vec::new();
        let u_rows = input_rows(u, &mut store);
        let mut sbuf = vec![0.0; 2 * nmp * CHUNK.min(len).max(1)];
        let mut x = vec![0.0; 2 * nmp];
        let mut fp = vec![0.0; nmp];
        let src = if self.started { &self.xi } else { &self.x0_int };
        x[..nm].copy_from_slice(&src[..nm]);
        x[nmp..nmp + nm].copy_from_slice(&src[nm..2 * nm]);
        if self.started {
            mp.forces(&self.u_prev, &mut fp);
        }
        let offsets: Vec<usize> = self.keep.iter().map(|&r| kern.offset(r)).collect();
        let v_kept = offsets.iter().any(|&o| o >= nmp);
        let mut start = 0;
        while start < len {
            let kc = CHUNK.min(len - start);
            let uc = u.subcols(start, kc);
            // the kept rows of this chunk, when all are contiguous
            let mut dest: Vec<Option<&mut [f64]>> = states
                .iter_mut()
                .map(|st| {
                    st.rb_mut()
                        .subcols_mut(start, kc)
                        .try_as_row_major_mut()
                        .map(|v| v.row_mut(0).as_slice_mut())
                })
                .collect();
            let direct = p == 0 && dest.iter().all(|d| d.is_some());
            let first = !self.started;
            let i0 = usize::from(first);
            let sb = &mut sbuf[..2 * nmp * kc];
            let mut rows: Vec<&mut [f64]> = sb.chunks_exact_mut(kc).collect();
            if first {
                // the first sample is the initial state itself
                for (r, row) in rows.iter_mut().enumerate() {
                    row[0] = x[r];
                }
                let u0: Vec<f64> = u_rows.iter().map(|r| r[start]).collect();
                mp.forces(&u0, &mut fp);
                self.started = true;
            }
            let mut rows: Vec<&mut [f64]> = rows.into_iter().map(|r| &mut r[i0..]).collect();
            if direct {
                for (d, &off) in dest.iter_mut().zip(&offsets) {
                    if let Some(d) = d.take() {
                        if first {
                            d[0] = x[off];
                        }
                        rows[off] = &mut d[i0..];
                    }
                }
            }
            let (q_rows, v_rows) = rows.split_at_mut(nmp);
            let v_rows = (!direct || v_kept).then_some(v_rows);
            let uk: Vec<&[f64]> = u_rows.iter().map(|r| &r[start + i0..start + kc]).collect();
            mp.run(&uk, kc - i0, &mut x, &mut fp, q_rows, v_rows);
            drop(rows);
            if !direct {
                let sm = MatRef::from_row_major_slice(&sbuf[..2 * nmp * kc], 2 * nmp, kc);
                let mut yc = y.rb_mut().subcols_mut(start, kc);
                if p > 0 {
                    matmul(yc.rb_mut(), Accum::Replace, kern.c_pad.as_ref(), sm, 1.0, Par::Seq);
                    if m > 0 {
                        matmul(yc.rb_mut(), Accum::Add, kern.d.as_ref(), uc, 1.0, Par::Seq);
                    }
                }
                drop(dest);
                for (st, &off) in states.iter_mut().zip(&offsets) {
                    let srow = &sbuf[off * kc..(off + 1) * kc];
                    let mut sc = st.rb_mut().subcols_mut(start, kc);
                    match sc.rb_mut().try_as_row_major_mut() {
                        Some(v) => v.row_mut(0).as_slice_mut().copy_from_slice(srow),
                        None => {
                            for (j, &v) in srow.iter().enumerate() {
                                sc[(0, j)] = v;
                            }
                        }
                    }
                }
            }
            for k in 0..m {
                self.u_prev[k] = uc[(k, kc - 1)];
            }
            start += kc;
        }
        self.xi[..nm].copy_from_slice(&x[..nm]);
        self.xi[nm..2 * nm].copy_from_slice(&x[nmp..nmp + nm]);
    }

    /// The stepping loop of block transitions: the SIMD block kernel on
    /// `xi`, a chunk of states in a scratch, then the outputs by products.
    fn step_blocks(&mut self, u: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
        let Some(nbp) = self.blocks.as_deref().map(|k| k.path.nbp) else {
            unreachable!("step_blocks is only called for the block kernel")
        };
        let (p, len) = (self.sys.p, u.ncols());
        // a chunk of states stays in the first-level cache for the outputs
        const CHUNK: usize = 64;
        let mut store = Vec::new();
        let u_rows = input_rows(u, &mut store);
        let mut sbuf = vec![0.0; 2 * nbp * CHUNK.min(len).max(1)];
        let mut start = 0;
        while start < len {
            let kc = CHUNK.min(len - start);
            let uc: Vec<&[f64]> = u_rows.iter().map(|r| &r[start..start + kc]).collect();
            let sb = &mut sbuf[..2 * nbp * kc];
            // after the first chunk, the sample before is in the rows
            let lead = usize::from(start > 0);
            let ul: Vec<&[f64]> = u_rows.iter().map(|r| &r[start - lead..start + kc]).collect();
            self.block_states(&ul, lead, kc, sb);
            if p > 0 {
                let kern = self.blocks.as_deref().expect("checked above");
                kern.out
                    .run(sb, 2 * nbp, &uc, kc, y.rb_mut().subcols_mut(start, kc), None);
            }
            start += kc;
        }
    }

    /// The states of the block kernel after each of `len` samples,
    /// sample-major (`2 nbp` per sample, the kernel's slots) into `sb`: `u`
    /// holds one row per input, the `len` samples after `lead` (0 or 1)
    /// more. Step `i` is driven by the input of the sample before: the
    /// first by the lead sample when given (it must be the last one
    /// stepped), else by the last input of the call before, or it is the
    /// initial state.
    fn block_states(&mut self, u: &[&[f64]], lead: usize, len: usize, sb: &mut [f64]) {
        let Some(kern) = self.blocks.as_deref() else {
            unreachable!("block_states is only called for the block kernel")
        };
        if len == 0 {
            return;
        }
        let bp = &kern.path;
        let nbp = bp.nbp;
        let mut x = vec![0.0; 2 * nbp];
        if self.started {
            for (r, &sl) in kern.slot.iter().enumerate() {
                x[sl] = self.xi[r];
            }
            if lead == 1 {
                // every step driven from the rows, in one run
                let uk: Vec<&[f64]> = u.iter().map(|r| &r[..len]).collect();
                bp.run(&uk, len, &mut x, &mut sb[..2 * nbp * len]);
                self.finish_block_states(u, lead, len, &x);
                return;
            }
            let prev: Vec<&[f64]> = self.u_prev.chunks_exact(1).collect();
            bp.run(&prev, 1, &mut x, &mut sb[..2 * nbp]);
        } else {
            // xi_0 = x_0 - Gb u_0
            for (r, &sl) in kern.slot.iter().enumerate() {
                let mut v = self.x0_int[r];
                for (k, uk) in u.iter().enumerate() {
                    v -= self.sys.gb[(r, k)] * uk[lead];
                }
                x[sl] = v;
            }
            sb[..2 * nbp].copy_from_slice(&x);
            self.started = true;
        }
        let uk: Vec<&[f64]> = u.iter().map(|r| &r[lead..lead + len - 1]).collect();
        bp.run(&uk, len - 1, &mut x, &mut sb[2 * nbp..2 * nbp * len]);
        self.finish_block_states(u, lead, len, &x);
    }

    /// The end of [`Integrator::block_states`]: the last input and the
    /// state (`x`, the kernel's slots) kept for the next call.
    fn finish_block_states(&mut self, u: &[&[f64]], lead: usize, len: usize, x: &[f64]) {
        let Some(kern) = self.blocks.as_deref() else {
            unreachable!("block_states is only called for the block kernel")
        };
        for (k, uk) in u.iter().enumerate() {
            self.u_prev[k] = uk[lead + len - 1];
        }
        for (r, &sl) in kern.slot.iter().enumerate() {
            self.xi[r] = x[sl];
        }
    }

    /// Whether this is a split system whose groups both step by the block
    /// kernel (complex modes never keep states).
    fn split_blocks(&self) -> bool {
        self.parts.len() == 2 && self.keep.is_empty() && self.parts.iter().all(|pt| pt.integ.blocks.is_some())
    }

    /// `push` of a split integrator whose groups both step by the block
    /// kernel, in blocks of samples: the second group steps its states of
    /// block `b` and makes their products, while the first steps its states
    /// of block `b` and makes the outputs of block `b - 1` from its states
    /// and the second group's products (in parallel for long inputs; the
    /// same operations either way). Only the products of eight outputs a
    /// sample pass from one thread to the other, not the states.
    fn push_split_blocks(&mut self, u: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
        const BLOCK_SAMPLES: usize = 1024;
        let (len, p) = (u.ncols(), self.sys.p);
        let parallel = len * self.sys.n >= PARALLEL_MIN_WORK;
        let mut store = Vec::new();
        let u_rows = input_rows(u, &mut store);
        let (p0, p1) = self.parts.split_at_mut(1);
        let (i0, i1) = (&mut p0[0].integ, &mut p1[0].integ);
        // each group's own output product: the first has the direct term,
        // the second's is zero (see `DiscreteSystem::part`), so its
        // product carries no inputs (cloned: the groups step mutably below)
        let out0 = i0.blocks.as_deref().expect("checked by split_blocks").out.clone();
        let out1 = i1.blocks.as_deref().expect("checked by split_blocks").out.clone();
        let (w0, w1) = (
            2 * i0.blocks.as_deref().map_or(0, |k| k.path.nbp),
            2 * i1.blocks.as_deref().map_or(0, |k| k.path.nbp),
        );
        let cap = BLOCK_SAMPLES.min(len);
        let mut x0 = [vec![0.0; w0 * cap], vec![0.0; w0 * cap]];
        let mut x1 = vec![0.0; w1 * cap];
        let mut tiles = [Tiles::new(p, cap), Tiles::new(p, cap)];
        let nblk = len.div_ceil(BLOCK_SAMPLES);
        let span = |b: usize| (b * BLOCK_SAMPLES, BLOCK_SAMPLES.min(len - b * BLOCK_SAMPLES));
        let rows = |s: usize, l: usize| -> Vec<&[f64]> { u_rows.iter().map(|r| &r[s..s + l]).collect() };
        // the loop runs on a worker of the pool, so that each join hands the
        // second closure to the other worker directly (a join from outside
        // the pool is queued and waited for, some 20 us each)
        let mut blocks = || {
            for b in 0..=nblk {
                let (xa, xb) = x0.split_at_mut(1);
                let (ta, tb) = tiles.split_at_mut(1);
                let (cur0, prev0, cur_t, prev_t) = if b % 2 == 0 {
                    (&mut xa[0], &xb[0], &mut ta[0], &tb[0])
                } else {
                    (&mut xb[0], &xa[0], &mut tb[0], &ta[0])
                };
                let now = (b < nblk).then(|| span(b));
                let before = (b > 0).then(|| span(b - 1));
                let y_before = before.map(|(s, l)| y.rb_mut().subcols_mut(s, l));
                let x1 = &mut x1;
                // after the first block, the sample before is in the rows
                let lead = usize::from(b > 0);
                let run0 = || {
                    if let Some((s, l)) = now {
                        i0.block_states(&rows(s - lead, l + lead), lead, l, &mut cur0[..w0 * l]);
                    }
                    if let (Some((s, l)), Some(yb)) = (before, y_before) {
                        if p > 0 {
                            out0.run(&prev0[..w0 * l], w0, &rows(s, l), l, yb, Some(prev_t));
                        }
                    }
                };
                let mut run1 = || {
                    if let Some((s, l)) = now {
                        i1.block_states(&rows(s - lead, l + lead), lead, l, &mut x1[..w1 * l]);
                        if p > 0 {
                            out1.run_tiles(&x1[..w1 * l], w1, &[], l, cur_t);
                        }
                    }
                };
                if parallel {
                    rayon::join(run0, run1);
                } else {
                    run0();
                    run1();
                }
            }
        };
        if parallel {
            rayon::scope(|_| blocks());
        } else {
            blocks();
        }
        for part in &mut self.parts {
            part.integ.samples += len as u64;
        }
    }

    /// `push` of a split integrator: each group steps the whole input, the
    /// second writes its share of the outputs into a scratch that is added
    /// afterwards (always in this order).
    fn push_parts(&mut self, u: MatRef<'_, f64>, mut y: MatMut<'_, f64>, states: Option<MatMut<'_, f64>>) {
        let (p, len) = (self.sys.p, u.ncols());
        let mut rows: Vec<Option<MatMut<'_, f64>>> = Vec::new();
        if let Some(st) = states {
            let mut rest = st;
            for _ in 0..self.keep.len() {
                let (first, tail) = rest.split_at_row_mut(1);
                rows.push(Some(first));
                rest = tail;
            }
        }
        let (p0, p1) = self.parts.split_at_mut(1);
        let (p0, p1) = (&mut p0[0], &mut p1[0]);
        // the rows are handed out by their position in the keep list
        let mut s0 = Vec::with_capacity(p0.keep_pos.len());
        for &i in &p0.keep_pos {
            s0.push(rows[i].take().expect("each kept state once"));
        }
        let mut s1 = Vec::with_capacity(p1.keep_pos.len());
        for &i in &p1.keep_pos {
            s1.push(rows[i].take().expect("each kept state once"));
        }
        // in blocks of samples: both groups step a block (in parallel for
        // long inputs), the second's outputs go to a block-sized scratch
        // that is then added, so no whole-length buffer is allocated
        const BLOCK_SAMPLES: usize = 16384;
        let parallel = len * self.sys.n >= PARALLEL_MIN_WORK;
        let mut y1 = vec![0.0; p * BLOCK_SAMPLES.min(len)];
        let mut b0 = 0;
        while b0 < len {
            let bl = BLOCK_SAMPLES.min(len - b0);
            let ub = u.subcols(b0, bl);
            let y0 = y.rb_mut().subcols_mut(b0, bl);
            let y1m = MatMut::from_row_major_slice_mut(&mut y1[..p * bl], p, bl);
            let sb0: Vec<MatMut<'_, f64>> = s0.iter_mut().map(|r| r.rb_mut().subcols_mut(b0, bl)).collect();
            let sb1: Vec<MatMut<'_, f64>> = s1.iter_mut().map(|r| r.rb_mut().subcols_mut(b0, bl)).collect();
            let (i0, i1) = (&mut p0.integ, &mut p1.integ);
            let run0 = move || i0.push_rows(ub, y0, sb0);
            let run1 = move || i1.push_rows(ub, y1m, sb1);
            if parallel {
                rayon::join(run0, run1);
            } else {
                run0();
                run1();
            }
            for (i, add) in y1[..p * bl].chunks_exact(bl).enumerate() {
                let mut d = y.rb_mut().subrows_mut(i, 1).subcols_mut(b0, bl);
                match d.rb_mut().try_as_row_major_mut() {
                    Some(d) => {
                        for (o, a) in d.row_mut(0).as_slice_mut().iter_mut().zip(add) {
                            *o += a;
                        }
                    }
                    None => {
                        for (j, a) in add.iter().enumerate() {
                            d[(0, j)] += a;
                        }
                    }
                }
            }
            b0 += bl;
        }
    }

    /// The stepping loop of one unsplit integrator, the kept states written
    /// row by row (`states[r]` is a `1 x len` view for `keep[r]`). The
    /// arguments are checked by the caller.
    fn push_rows(&mut self, u: MatRef<'_, f64>, y: MatMut<'_, f64>, states: Vec<MatMut<'_, f64>>) {
        let len = u.ncols();
        self.step_chunks(u, y, states);
        self.samples += len as u64;
    }
}

/// The rows of `u` as slices: borrowed when each row is contiguous, else
/// copied into `store`.
fn input_rows<'a>(u: MatRef<'a, f64>, store: &'a mut Vec<f64>) -> Vec<&'a [f64]> {
    let (m, len) = (u.nrows(), u.ncols());
    let contiguous = (0..m).all(|k| u.subrows(k, 1).try_as_row_major().is_some());
    if contiguous {
        return (0..m)
            .map(|k| match u.subrows(k, 1).try_as_row_major() {
                Some(r) => r.row(0).as_slice(),
                None => unreachable!("checked above"),
            })
            .collect();
    }
    store.clear();
    store.reserve(m * len);
    for k in 0..m {
        for j in 0..len {
            store.push(u[(k, j)]);
        }
    }
    store.chunks_exact(len.max(1)).take(m).collect()
}

/// `out[j * m + k] = u[(k, j)]`: the samples of `u` (`m x len`, any
/// strides) sample-major.
fn sample_major(u: MatRef<'_, f64>, out: &mut [f64]) {
    let (m, len) = (u.nrows(), u.ncols());
    let out = &mut out[..m * len];
    for k in 0..m {
        match u.subrows(k, 1).try_as_row_major() {
            Some(r) => {
                for (o, &v) in out.iter_mut().skip(k).step_by(m).zip(r.row(0).as_slice()) {
                    *o = v;
                }
            }
            None => {
                for j in 0..len {
                    out[j * m + k] = u[(k, j)];
                }
            }
        }
    }
}

/// Whether every value of `u` is finite: contiguous rows are scanned with
/// eight independent sums of `0 v` (NaN for a NaN or an infinity).
fn all_finite(u: MatRef<'_, f64>) -> bool {
    (0..u.nrows()).all(|k| match u.subrows(k, 1).try_as_row_major() {
        Some(r) => {
            let s = r.row(0).as_slice();
            let mut acc = [0.0f64; 8];
            let mut chunks = s.chunks_exact(8);
            for c in &mut chunks {
                for (a, &v) in acc.iter_mut().zip(c) {
                    *a += v * 0.0;
                }
            }
            acc.iter().sum::<f64>() == 0.0 && chunks.remainder().iter().all(|v| v.is_finite())
        }
        None => u.subrows(k, 1).is_all_finite(),
    })
}

/// `out[:, j] = H u_j` for the samples `u` (sample-major, `m` per sample),
/// `out` column-major `n x len`, `H` column-major `n x m`.
fn force_columns(out: &mut [f64], h: &[f64], u: &[f64], n: usize, m: usize) {
    if m == 0 {
        out.fill(0.0);
        return;
    }
    if n == 0 {
        return;
    }
    for (col, uj) in out.chunks_exact_mut(n).zip(u.chunks_exact(m)) {
        for (c, &hv) in col.iter_mut().zip(&h[..n]) {
            *c = hv * uj[0];
        }
        for (hk, &uk) in h[n..].chunks_exact(n).zip(&uj[1..]) {
            for (c, &hv) in col.iter_mut().zip(hk) {
                *c += hv * uk;
            }
        }
    }
}

/// `cur += Phi prev`, `Phi` column-major, then [`crate::lti_kernel::flush`]ed.
#[inline]
fn step_into(phi: &[f64], prev: &[f64], cur: &mut [f64]) {
    let n = prev.len();
    for (j, &x) in prev.iter().enumerate() {
        let col = &phi[j * n..(j + 1) * n];
        for (c, &pv) in cur.iter_mut().zip(col) {
            *c += pv * x;
        }
    }
    // no subnormal states (see lti_kernel::TINY)
    for c in cur.iter_mut() {
        *c = crate::lti_kernel::flush(*c);
    }
}

/// Simulate a whole input at once: `u` is `(n_inputs, n_samples)` row-major,
/// the result `(n_outputs, n_samples)` row-major.
pub fn simulate(sys: DiscreteSystem, u: &[f64], n_samples: usize, x0: Option<&[f64]>) -> Result<Vec<f64>, LtiError> {
    let (m, p) = (sys.n_inputs(), sys.n_outputs());
    if u.len() != m * n_samples {
        return Err(LtiError::Shape(format!(
            "the input holds {} values, expected n_inputs x n_samples = {m} x {n_samples}",
            u.len()
        )));
    }
    let mut y = vec![0.0; p * n_samples];
    let mut integ = Integrator::new(sys, x0, Vec::new())?;
    integ.push(
        MatRef::from_row_major_slice(u, m, n_samples),
        MatMut::from_row_major_slice_mut(&mut y, p, n_samples),
        None,
    )?;
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_of_a_rotation_is_cos_sin() {
        for &t in &[1e-3, 0.7, 3.0, 40.0] {
            let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => t,
                (1, 0) => -t,
                _ => 0.0,
            });
            let e = expm(a.as_ref());
            assert!((e[(0, 0)] - t.cos()).abs() < 1e-13 * (1.0 + t));
            assert!((e[(0, 1)] - t.sin()).abs() < 1e-13 * (1.0 + t));
            assert!((e[(1, 0)] + t.sin()).abs() < 1e-13 * (1.0 + t));
        }
    }

    #[test]
    fn expm_of_a_nilpotent_matrix_is_its_series() {
        // [[0, a, b], [0, 0, c], [0, 0, 0]]: e^N = I + N + N^2 / 2
        let (a, b, c) = (2.0, -3.0, 0.5);
        let n = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 1) => a,
            (0, 2) => b,
            (1, 2) => c,
            _ => 0.0,
        });
        let e = expm(n.as_ref());
        let want = [[1.0, a, b + a * c / 2.0], [0.0, 1.0, c], [0.0, 0.0, 1.0]];
        for (i, row) in want.iter().enumerate() {
            for (j, w) in row.iter().enumerate() {
                assert!((e[(i, j)] - w).abs() < 1e-14, "{i} {j}");
            }
        }
    }

    #[test]
    fn first_order_lag_matches_closed_form_discretisation() {
        // x' = -a x + u: Phi = e^{-ah}, G0 = (1 - Phi)/a,
        // G1 = (a h - 1 + Phi) / (a^2 h)
        let (a, h) = (3.0, 0.2);
        let am = Mat::from_fn(1, 1, |_, _| -a);
        let bm = Mat::from_fn(1, 1, |_, _| 1.0);
        let (phi, ga, gb) = foh_discretise(am.as_ref(), bm.as_ref(), h);
        let p = (-a * h).exp();
        let g0 = (1.0 - p) / a;
        let g1 = (a * h - 1.0 + p) / (a * a * h);
        assert!((phi[(0, 0)] - p).abs() < 1e-15);
        assert!((gb[(0, 0)] - g1).abs() < 1e-15);
        assert!((ga[(0, 0)] - (g0 - g1)).abs() < 1e-15);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let l = Mat::from_fn(1, 1, |_, _| 1.0);
        let c = Mat::<f64>::zeros(0, 2);
        let d = Mat::<f64>::zeros(0, 1);
        let r = DiscreteSystem::modal(&[1.0], &[0.01], l.as_ref(), c.as_ref(), d.as_ref(), 0.0);
        assert!(matches!(r, Err(LtiError::NonPositiveStep(_))));
        let r = DiscreteSystem::modal(&[-1.0], &[0.01], l.as_ref(), c.as_ref(), d.as_ref(), 0.1);
        assert!(matches!(r, Err(LtiError::InvalidFrequency { .. })));
        let a = Mat::from_fn(1, 1, |_, _| 0.5);
        let b = Mat::from_fn(1, 1, |_, _| 1.0);
        let c = Mat::from_fn(1, 1, |_, _| 1.0);
        let d = Mat::<f64>::zeros(1, 1);
        let r = DiscreteSystem::state_space(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            0.1,
            MethodChoice::Auto,
            DEFAULT_MAX_CONDITION,
        );
        assert!(matches!(r, Err(LtiError::Unstable { .. })));
    }
}
