//! The vehicle's linear part in its complex modes: the same exact
//! discretisation as the full matrices, stepped as 2x2 blocks.
//!
//! With `A = T Lambda T^-1` (real 2x2 blocks per conjugate pair, module
//! [`crate::lti::system`]'s basis) and the internal state
//! `xi_k = T^-1 x_k - Gb w_k`, `w = [u; f]` (the road and external inputs,
//! then the corner forces), the step
//! `x_{k+1} = Phi x_k + Ga w_k + Gb w_{k+1}` becomes
//! `xi_{k+1} = Phi_blocks xi_k + H w_k` (`H = Phi Gb + Ga`), and what the
//! corner forces need, `C_fb x_{k+1} = C_fb T xi_{k+1} + C_fb T Gb w_{k+1}`:
//! per step `O(n)` for the transition instead of the full `n^2`, and
//! `16 n` for the feedback. The outputs and kept states,
//! `M x = M T xi + M T Gb w`, are written in chunks of samples by one
//! matrix product each.

use faer::linalg::matmul::matmul;
use faer::prelude::*;
use faer::Accum;
use nalgebra::SMatrix;

use super::N_CORNER_FORCES;
use crate::lti::system::{real_modal_form, Transition};

/// The corner quantities (16) by the corner forces (8).
pub(super) type FeedbackGain = SMatrix<f64, 16, N_CORNER_FORCES>;

/// Samples whose outputs one matrix product writes.
pub(super) const CHUNK: usize = 1024;

/// The modal stepping of one [`super::NonlinearVehicle`].
#[derive(Clone, Debug)]
pub(super) struct ModalSteps {
    /// 2x2 blocks on the rows `(j, n2 + j)` (`p11, p12, p21, p22` of
    /// each), then 1x1 blocks.
    n2: usize,
    p: [Vec<f64>; 4],
    real: Vec<f64>,
    /// `H`, column-major `ns x (ni + 8)`.
    pub(super) h_in: Vec<f64>,
    /// `C_fb T`, row-major `16 x ns`.
    pub(super) cfb: Vec<f64>,
    /// `C_fb T Gb` on the road and external inputs, row-major `16 x ni`.
    pub(super) cfb_road: Vec<f64>,
    /// `C_fb T Gb` on the corner forces.
    pub(super) g: FeedbackGain,
    /// `T^-1` and `Gb`: the internal start state.
    pub(super) t_inv: Mat<f64>,
    pub(super) gb: Mat<f64>,
    /// `[C_out T; T_keep]` and `[C_out T Gb + [0, D_out]; T_keep Gb]`: the
    /// outputs then the kept states from `xi` and `w`.
    rec_xi: Mat<f64>,
    rec_w: Mat<f64>,
    /// The basis's condition number.
    pub(super) condition: f64,
}

/// The parts of the system the modal form is built from.
pub(super) struct Parts<'a> {
    pub(super) a: MatRef<'a, f64>,
    /// `[B_road, B_force]`, `ns x (ni + 8)`.
    pub(super) b: MatRef<'a, f64>,
    pub(super) c_fb: MatRef<'a, f64>,
    pub(super) c_out: MatRef<'a, f64>,
    pub(super) d_out: MatRef<'a, f64>,
    pub(super) keep: &'a [usize],
    pub(super) h: f64,
}

/// `a b`, on this thread (the roads run on their own threads; one order
/// of summation, so the same bits on every run).
fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    c
}

impl ModalSteps {
    /// The modal form, or `None` when `A`'s eigenvectors are not a basis
    /// with a condition number of at most `max_condition` (the caller then
    /// steps the full matrices).
    pub(super) fn new(parts: &Parts<'_>, max_condition: f64) -> Option<Self> {
        let Parts {
            a,
            b,
            c_fb,
            c_out,
            d_out,
            keep,
            h,
        } = *parts;
        let form = real_modal_form(a).ok()?;
        if form.condition.is_nan() || form.condition > max_condition {
            return None;
        }
        let (t, t_inv, transition, h_in, gb) = form.basis?.discretise(b, h);
        let Transition::Blocks {
            n2,
            p11,
            p12,
            p21,
            p22,
            real,
        } = transition
        else {
            return None;
        };
        let (ns, m) = (a.nrows(), b.ncols());
        let ni = m - N_CORNER_FORCES;
        let cfb_t = product(c_fb, t.as_ref());
        let cfb_gb = product(cfb_t.as_ref(), gb.as_ref());
        let (p, nk) = (c_out.nrows(), keep.len());
        let rec_rows = Mat::from_fn(p + nk, ns, |r, j| if r < p { c_out[(r, j)] } else { 0.0 });
        let mut rec_xi = product(rec_rows.as_ref(), t.as_ref());
        for (r, &i) in keep.iter().enumerate() {
            for j in 0..ns {
                rec_xi[(p + r, j)] = t[(i, j)];
            }
        }
        let mut rec_w = product(rec_xi.as_ref(), gb.as_ref());
        for r in 0..p {
            for j in 0..N_CORNER_FORCES {
                rec_w[(r, ni + j)] += d_out[(r, j)];
            }
        }
        let all_finite = |mm: MatRef<'_, f64>| (0..mm.ncols()).all(|j| (0..mm.nrows()).all(|i| mm[(i, j)].is_finite()));
        if ![
            h_in.as_ref(),
            cfb_t.as_ref(),
            rec_xi.as_ref(),
            rec_w.as_ref(),
            t_inv.as_ref(),
        ]
        .into_iter()
        .all(all_finite)
        {
            return None;
        }
        Some(Self {
            n2,
            p: [p11, p12, p21, p22],
            real,
            h_in: (0..m)
                .flat_map(|j| (0..ns).map(move |i| (i, j)))
                .map(|(i, j)| h_in[(i, j)])
                .collect(),
            cfb: (0..16)
                .flat_map(|r| (0..ns).map(move |j| (r, j)))
                .map(|(r, j)| cfb_t[(r, j)])
                .collect(),
            cfb_road: (0..16)
                .flat_map(|r| (0..ni).map(move |j| (r, j)))
                .map(|(r, j)| cfb_gb[(r, j)])
                .collect(),
            g: FeedbackGain::from_fn(|r, j| cfb_gb[(r, ni + j)]),
            t_inv,
            gb,
            rec_xi,
            rec_w,
            condition: form.condition,
        })
    }

    /// `out = Phi xi` (the blocks).
    #[inline(always)]
    pub(super) fn transition(&self, xi: &[f64], out: &mut [f64]) {
        let n2 = self.n2;
        let (a, rest) = xi.split_at(n2);
        let (b, r) = rest.split_at(n2);
        let (oa, orest) = out.split_at_mut(n2);
        let (ob, or) = orest.split_at_mut(n2);
        let [p11, p12, p21, p22] = &self.p;
        for j in 0..n2 {
            let (x0, x1) = (a[j], b[j]);
            oa[j] = p11[j] * x0 + p12[j] * x1;
            ob[j] = p21[j] * x0 + p22[j] * x1;
        }
        for ((o, &x), &p) in or.iter_mut().zip(r).zip(&self.real) {
            *o = p * x;
        }
    }

    /// The internal start state `T^-1 x0 - Gb w0`.
    pub(super) fn start(&self, x0: &[f64], w0: &[f64]) -> Vec<f64> {
        let ns = x0.len();
        (0..ns)
            .map(|i| {
                let tx: f64 = (0..ns).map(|j| self.t_inv[(i, j)] * x0[j]).sum();
                let gw: f64 = (0..w0.len()).map(|j| self.gb[(i, j)] * w0[j]).sum();
                tx - gw
            })
            .collect()
    }

    /// Write the outputs (`(p, n)` row-major) and kept states (`(n_keep,
    /// n)`) of the `c` samples from `k0` whose `xi` (`ns x c`) and `w`
    /// (`m x c`, column-major) are given.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record(
        &self,
        xi: &[f64],
        w: &[f64],
        k0: usize,
        c: usize,
        n: usize,
        outputs: &mut [f64],
        states: &mut [f64],
    ) {
        let (ns, m) = (self.rec_xi.ncols(), self.rec_w.ncols());
        let p = outputs.len() / n.max(1);
        let nk = states.len() / n.max(1);
        let xi = MatRef::from_column_major_slice(&xi[..ns * c], ns, c);
        let w = MatRef::from_column_major_slice(&w[..m * c], m, c);
        let mut block = Mat::<f64>::zeros(p + nk, c);
        matmul(block.as_mut(), Accum::Replace, self.rec_xi.as_ref(), xi, 1.0, Par::Seq);
        matmul(block.as_mut(), Accum::Add, self.rec_w.as_ref(), w, 1.0, Par::Seq);
        for r in 0..p {
            for k in 0..c {
                outputs[r * n + k0 + k] = block[(r, k)];
            }
        }
        for r in 0..nk {
            for k in 0..c {
                states[r * n + k0 + k] = block[(p + r, k)];
            }
        }
    }
}
