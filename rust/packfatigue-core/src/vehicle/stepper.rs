//! The discrete matrices of the nonlinear vehicle and its stepping loop.

use faer::prelude::*;
use nalgebra::SVector;

use super::corner::CornerLaw;
use super::modal::{FeedbackGain, ModalSteps, Parts, CHUNK};
use super::VehicleError;
use crate::lti::foh_discretise;
use crate::simd::Simd;

/// Road inputs: `z_r` (4) then `z_r'` (4), FL, FR, RL, RR [m, m/s]. The
/// input may hold more rows after them (external forces on the body, such
/// as the horizontal tyre forces); those enter through `B_road` only.
pub const N_ROAD_INPUTS: usize = 8;
/// Corner forces: the contact corrections (4) then the stop forces (4) [N].
pub const N_CORNER_FORCES: usize = 8;
/// Corner quantities fed back: `z_u` (4), `z_u'` (4), `d` (4), `d'` (4).
pub const N_FEEDBACK: usize = 16;
/// Iterations of the corner-force fixed point before giving up.
const MAX_ITERATIONS: usize = 200;
/// The largest condition number of `A`'s eigenvector basis for which the
/// vehicle is stepped in its complex modes (as the LTI integrator's default).
pub const MAX_CONDITION: f64 = 1e6;
/// States below this magnitude are set to zero (no subnormal numbers; as
/// the LTI integrator does).
const FLUSH: f64 = 1e-250;

/// The nonlinear vehicle, discretised for one step.
#[derive(Clone, Debug)]
pub struct NonlinearVehicle {
    ns: usize,
    p: usize,
    /// Inputs: the 8 road inputs and any external ones after them.
    ni: usize,
    /// `A` and `[B_road, B_force]`, for the full matrices when asked for.
    a: Mat<f64>,
    b: Mat<f64>,
    h_sub: f64,
    /// How the linear part is stepped.
    steps: Steps,
    c_fb: Vec<f64>,
    c_out: Vec<f64>,
    d_out: Vec<f64>,
    keep: Vec<usize>,
    corners: [CornerLaw; 4],
    substeps: usize,
    tol: f64,
}

/// The complex-modal stepping, where `A`'s basis is well conditioned, or
/// the full discrete matrices.
#[derive(Clone, Debug)]
enum Steps {
    Modal(Box<ModalSteps>),
    Full(Box<DenseSteps>),
}

/// The full discrete matrices (column-major) and `G = C_fb Gb_n`, the
/// corner quantities' response to the corner forces of the step.
#[derive(Clone, Debug)]
struct DenseSteps {
    phi: Vec<f64>,
    ga: Vec<f64>,
    gb_road: Vec<f64>,
    gb_force: Vec<f64>,
    g: FeedbackGain,
}

impl DenseSteps {
    fn new(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c_fb: MatRef<'_, f64>, h: f64) -> Result<Self, VehicleError> {
        let (ns, ni) = (a.nrows(), b.ncols() - N_CORNER_FORCES);
        let (phi, ga, gb) = foh_discretise(a, b, h);
        check_finite("the discrete transition matrix", phi.as_ref())?;
        let gb_road = Mat::from_fn(ns, ni, |i, j| gb[(i, j)]);
        let gb_force = Mat::from_fn(ns, N_CORNER_FORCES, |i, j| gb[(i, ni + j)]);
        let g = FeedbackGain::from_fn(|r, j| (0..ns).map(|i| c_fb[(r, i)] * gb_force[(i, j)]).sum());
        Ok(Self {
            phi: col_major(phi.as_ref()),
            ga: col_major(ga.as_ref()),
            gb_road: col_major(gb_road.as_ref()),
            gb_force: col_major(gb_force.as_ref()),
            g,
        })
    }
}

/// What a run gives, row-major `(rows, n_samples)` arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    /// `C_out x + D_out f`, `(p, n)`.
    pub outputs: Vec<f64>,
    /// The kept states, `(n_kept, n)`.
    pub states: Vec<f64>,
    /// `(12, n)`: the tyre contact force including the static load (4,
    /// compressive positive), the contact corrections (4), the stop forces
    /// (4) [N].
    pub forces: Vec<f64>,
    /// The most fixed-point iterations one step needed.
    pub max_iterations: usize,
}

fn row_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.nrows() * m.ncols());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}

fn check_finite(what: &'static str, m: MatRef<'_, f64>) -> Result<(), VehicleError> {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(VehicleError::NonFinite {
                    what,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

fn check_shape(what: &str, m: MatRef<'_, f64>, rows: usize, cols: usize) -> Result<(), VehicleError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(VehicleError::Shape(format!(
            "{what} must be {rows} x {cols}; got {} x {}",
            m.nrows(),
            m.ncols()
        )));
    }
    Ok(())
}

/// `sum a_i b_i` with four accumulators (vectorises; a fixed order, so the
/// same bits on every run).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    let mut t = (s[0] + s[2]) + (s[1] + s[3]);
    for (x, y) in ra.iter().zip(rb) {
        t += x * y;
    }
    t
}

/// `y += M v` for a column-major `M` of `y.len()` rows: one `axpy` per
/// column (independent lanes, so it vectorises without reordering sums).
#[inline(always)]
fn mat_vec_add(y: &mut [f64], m: &[f64], v: &[f64]) {
    for (col, &vj) in m.chunks_exact(y.len()).zip(v) {
        if vj != 0.0 {
            for (yi, mij) in y.iter_mut().zip(col) {
                *yi += mij * vj;
            }
        }
    }
}

fn col_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.nrows() * m.ncols());
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v.push(m[(i, j)]);
        }
    }
    v
}

impl NonlinearVehicle {
    /// Discretise `x' = A x + B_r u + B_n f` for the step `h / substeps`.
    ///
    /// `a` `(ns, ns)`, `b_road` `(ns, ni)` (`ni >= 8`: the road, then any
    /// external inputs), `b_force` `(ns, 8)`; outputs
    /// `y = c_out x + d_out f` (`c_out` `(p, ns)`, `d_out` `(p, 8)`);
    /// `c_fb` `(16, ns)` gives `(z_u, z_u', d, d')`; `keep` the state
    /// indices returned as they are.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        a: MatRef<'_, f64>,
        b_road: MatRef<'_, f64>,
        b_force: MatRef<'_, f64>,
        c_out: MatRef<'_, f64>,
        d_out: MatRef<'_, f64>,
        c_fb: MatRef<'_, f64>,
        keep: Vec<usize>,
        corners: [CornerLaw; 4],
        h: f64,
        substeps: usize,
    ) -> Result<Self, VehicleError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(VehicleError::NonPositiveStep(h));
        }
        if !(1..=64).contains(&substeps) {
            return Err(VehicleError::Substeps(substeps));
        }
        let ns = a.nrows();
        let p = c_out.nrows();
        check_shape("A", a, ns, ns)?;
        let ni = b_road.ncols();
        if ni < N_ROAD_INPUTS {
            return Err(VehicleError::Shape(format!(
                "B_road has {ni} columns; it needs the {N_ROAD_INPUTS} road inputs (z_r, z_r') and \
                 any external inputs after them"
            )));
        }
        check_shape("B_road", b_road, ns, ni)?;
        check_shape("B_force", b_force, ns, N_CORNER_FORCES)?;
        check_shape("C_out", c_out, p, ns)?;
        check_shape("D_out", d_out, p, N_CORNER_FORCES)?;
        check_shape("C_feedback", c_fb, N_FEEDBACK, ns)?;
        for (what, m) in [
            ("A", a),
            ("B_road", b_road),
            ("B_force", b_force),
            ("C_out", c_out),
            ("D_out", d_out),
            ("C_feedback", c_fb),
        ] {
            check_finite(what, m)?;
        }
        if let Some(&bad) = keep.iter().find(|&&i| i >= ns) {
            return Err(VehicleError::Shape(format!(
                "kept state {bad} is not below the {ns} states"
            )));
        }
        for (i, c) in corners.iter().enumerate() {
            c.check(i)?;
        }
        let m = ni + N_CORNER_FORCES;
        let b = Mat::from_fn(ns, m, |i, j| if j < ni { b_road[(i, j)] } else { b_force[(i, j - ni)] });
        let load: f64 = corners.iter().map(|c| c.preload_n).fold(1.0, f64::max);
        let parts = Parts {
            a,
            b: b.as_ref(),
            c_fb,
            c_out,
            d_out,
            keep: &keep,
            h: h / substeps as f64,
        };
        let steps = match ModalSteps::new(&parts, MAX_CONDITION) {
            Some(ms) => Steps::Modal(Box::new(ms)),
            None => Steps::Full(Box::new(DenseSteps::new(a, b.as_ref(), c_fb, h / substeps as f64)?)),
        };
        Ok(Self {
            ns,
            p,
            ni,
            a: Mat::from_fn(ns, ns, |i, j| a[(i, j)]),
            b,
            h_sub: h / substeps as f64,
            steps,
            c_fb: row_major(c_fb),
            c_out: row_major(c_out),
            d_out: row_major(d_out),
            keep,
            corners,
            substeps,
            tol: 1e-13 * load,
        })
    }

    /// The same vehicle stepped with the full discrete matrices (as when
    /// its eigenvector basis is ill-conditioned): `O(n^2)` a step, for
    /// checking the modal stepping against.
    pub fn full(mut self) -> Result<Self, VehicleError> {
        if let Steps::Modal(_) = self.steps {
            let c_fb = MatRef::from_row_major_slice(&self.c_fb, N_FEEDBACK, self.ns);
            self.steps = Steps::Full(Box::new(DenseSteps::new(
                self.a.as_ref(),
                self.b.as_ref(),
                c_fb,
                self.h_sub,
            )?));
        }
        Ok(self)
    }

    /// `"complex-modal"` or `"full"`: how [`Self::run`] steps.
    pub fn method(&self) -> &'static str {
        match self.steps {
            Steps::Modal(_) => "complex-modal",
            Steps::Full(_) => "full",
        }
    }

    /// The condition number of the modal basis (infinite when stepped full).
    pub fn condition(&self) -> f64 {
        match &self.steps {
            Steps::Modal(ms) => ms.condition,
            Steps::Full(_) => f64::INFINITY,
        }
    }

    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.ns
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.p
    }

    /// The corner forces `f = F(y, u)` and the contact forces at the
    /// corner quantities `y` and the road `u`.
    #[inline(always)]
    fn corner_forces(&self, y: &[f64; N_FEEDBACK], u: &[f64]) -> ([f64; N_CORNER_FORCES], [f64; 4]) {
        let mut f = [0.0; N_CORNER_FORCES];
        let mut contact = [0.0; 4];
        for (c, law) in self.corners.iter().enumerate() {
            let lin = law.linear_tyre(u[c], u[4 + c], y[c], y[4 + c]);
            let corr = law.contact_correction(lin);
            f[c] = corr;
            contact[c] = law.preload_n + lin + corr;
            f[4 + c] = law.stop_force(y[8 + c]);
        }
        (f, contact)
    }

    /// Solve `f = F(y0 + G f, u)` from the guess `f`; the iterations taken.
    #[inline(always)]
    fn solve(
        &self,
        g: &FeedbackGain,
        y0: &[f64; N_FEEDBACK],
        u: &[f64],
        f: &mut [f64; N_CORNER_FORCES],
        sample: usize,
    ) -> Result<(usize, [f64; 4]), VehicleError> {
        for it in 1..=MAX_ITERATIONS {
            let y: [f64; N_FEEDBACK] = (SVector::from(*y0) + g * SVector::from(*f)).into();
            let (fnew, contact) = self.corner_forces(&y, u);
            let diff = fnew
                .iter()
                .zip(f.iter())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            *f = fnew;
            if diff <= self.tol {
                return Ok((it, contact));
            }
        }
        Err(VehicleError::NotConverged {
            sample,
            iterations: MAX_ITERATIONS,
        })
    }

    fn feedback(&self, x: &[f64]) -> [f64; N_FEEDBACK] {
        let mut y = [0.0; N_FEEDBACK];
        for (yr, row) in y.iter_mut().zip(self.c_fb.chunks_exact(self.ns)) {
            *yr = dot(row, x);
        }
        y
    }

    fn record(
        &self,
        x: &[f64],
        f: &[f64; N_CORNER_FORCES],
        contact: &[f64; 4],
        k: usize,
        n: usize,
        out: &mut Response,
    ) {
        for r in 0..self.p {
            let v = dot(&self.c_out[r * self.ns..(r + 1) * self.ns], x)
                + dot(&self.d_out[r * N_CORNER_FORCES..(r + 1) * N_CORNER_FORCES], f);
            out.outputs[r * n + k] = v;
        }
        for (r, &i) in self.keep.iter().enumerate() {
            out.states[r * n + k] = x[i];
        }
        for c in 0..4 {
            out.forces[c * n + k] = contact[c];
            out.forces[(4 + c) * n + k] = f[c];
            out.forces[(8 + c) * n + k] = f[4 + c];
        }
    }

    /// Step through the road `u` `(ni, n_samples)` (the road, then any
    /// external inputs) from `x0` (zero when not given: the static
    /// equilibrium).
    pub fn run(&self, u: MatRef<'_, f64>, x0: Option<&[f64]>) -> Result<Response, VehicleError> {
        self.run_with(Simd::chosen(), u, x0)
    }

    /// [`Self::run`] with the modal stepping's SIMD copy `simd` (every copy
    /// gives the same bits; a test compares them).
    pub(crate) fn run_with(
        &self,
        simd: Simd,
        u: MatRef<'_, f64>,
        x0: Option<&[f64]>,
    ) -> Result<Response, VehicleError> {
        check_shape("the road input", u, self.ni, u.ncols())?;
        check_finite("the road input", u)?;
        let n = u.ncols();
        let ns = self.ns;
        let mut x = match x0 {
            Some(v) if v.len() != ns => {
                return Err(VehicleError::Shape(format!(
                    "x0 holds {} values; the system has {ns} states",
                    v.len()
                )))
            }
            Some(v) => v.to_vec(),
            None => vec![0.0; ns],
        };
        if let Some((i, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(VehicleError::NonFinite {
                what: "x0",
                row: i,
                col: 0,
                value,
            });
        }
        let mut out = Response {
            outputs: vec![0.0; self.p * n],
            states: vec![0.0; self.keep.len() * n],
            forces: vec![0.0; 12 * n],
            max_iterations: 0,
        };
        if n == 0 {
            return Ok(out);
        }
        let ds = match &self.steps {
            Steps::Modal(ms) => {
                self.run_modal_chosen(simd, ms, u, &x, &mut out)?;
                return Ok(out);
            }
            Steps::Full(ds) => ds,
        };
        let ni = self.ni;
        let col = |k: usize| -> Vec<f64> { (0..ni).map(|i| u[(i, k)]).collect() };
        // at t = 0 the forces follow from the state (no step to solve)
        let mut ua = col(0);
        let (mut f, contact) = self.corner_forces(&self.feedback(&x), &ua);
        self.record(&x, &f, &contact, 0, n, &mut out);
        let mut xs = vec![0.0; ns];
        let mut inp = vec![0.0; ni + N_CORNER_FORCES];
        let m = self.substeps;
        for k in 1..n {
            let (u0, u1) = (col(k - 1), col(k));
            let mut contact = [0.0; 4];
            for s in 1..=m {
                let t = s as f64 / m as f64;
                let ub: Vec<f64> = if s == m {
                    u1.clone()
                } else {
                    (0..ni).map(|i| u0[i] + t * (u1[i] - u0[i])).collect()
                };
                // x* = Phi x + Ga [u_a; f_a] + Gb_r u_b
                inp[..ni].copy_from_slice(&ua);
                inp[ni..].copy_from_slice(&f);
                xs.fill(0.0);
                mat_vec_add(&mut xs, &ds.phi, &x);
                mat_vec_add(&mut xs, &ds.ga, &inp);
                mat_vec_add(&mut xs, &ds.gb_road, &ub);
                let y0 = self.feedback(&xs);
                let (it, c) = self.solve(&ds.g, &y0, &ub, &mut f, k)?;
                out.max_iterations = out.max_iterations.max(it);
                contact = c;
                mat_vec_add(&mut xs, &ds.gb_force, &f);
                for v in xs.iter_mut() {
                    if v.abs() < FLUSH {
                        *v = 0.0;
                    }
                }
                std::mem::swap(&mut x, &mut xs);
                ua = ub;
            }
            if !x.iter().all(|v| v.is_finite()) {
                return Err(VehicleError::Diverged { sample: k });
            }
            self.record(&x, &f, &contact, k, n, &mut out);
        }
        Ok(out)
    }

    /// [`Self::run`] in the complex modes (module `modal`): the same
    /// recursion with the transition in 2x2 blocks.
    /// [`Self::run_modal`] compiled for the SIMD copy `simd`: its products
    /// are independent lanes and fixed-order sums (no fused multiply-add:
    /// Rust never contracts), so every copy gives the same bits.
    fn run_modal_chosen(
        &self,
        simd: Simd,
        ms: &ModalSteps,
        u: MatRef<'_, f64>,
        x0: &[f64],
        out: &mut Response,
    ) -> Result<(), VehicleError> {
        #[cfg(target_arch = "x86_64")]
        if simd.has_avx2() && simd.runs_here() {
            // SAFETY: this CPU runs AVX2 and FMA (`runs_here`).
            return unsafe { self.run_modal_avx2(ms, u, x0, out) };
        }
        self.run_modal(ms, u, x0, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_modal_avx2(
        &self,
        ms: &ModalSteps,
        u: MatRef<'_, f64>,
        x0: &[f64],
        out: &mut Response,
    ) -> Result<(), VehicleError> {
        self.run_modal(ms, u, x0, out)
    }

    #[inline(always)]
    fn run_modal(
        &self,
        ms: &ModalSteps,
        u: MatRef<'_, f64>,
        x0: &[f64],
        out: &mut Response,
    ) -> Result<(), VehicleError> {
        let (n, ns, ni) = (u.ncols(), self.ns, self.ni);
        let mw = ni + N_CORNER_FORCES;
        let col = |k: usize, dst: &mut [f64]| {
            for (i, d) in dst.iter_mut().enumerate() {
                *d = u[(i, k)];
            }
        };
        // w = [u; f] at the start of the (sub)step
        let mut w = vec![0.0; mw];
        col(0, &mut w[..ni]);
        let (f0, contact0) = self.corner_forces(&self.feedback(x0), &w[..ni]);
        let mut f = f0;
        w[ni..].copy_from_slice(&f);
        let mut xi = ms.start(x0, &w);
        let chunk = CHUNK.min(n);
        let mut xi_buf = vec![0.0; ns * chunk];
        let mut w_buf = vec![0.0; mw * chunk];
        let mut k0 = 0;
        let mut put =
            |k: usize, xi: &[f64], w: &[f64], f: &[f64; N_CORNER_FORCES], contact: &[f64; 4], out: &mut Response| {
                let j = k - k0;
                xi_buf[j * ns..(j + 1) * ns].copy_from_slice(xi);
                w_buf[j * mw..(j + 1) * mw].copy_from_slice(w);
                for c in 0..4 {
                    out.forces[c * n + k] = contact[c];
                    out.forces[(4 + c) * n + k] = f[c];
                    out.forces[(8 + c) * n + k] = f[4 + c];
                }
                if j + 1 == chunk || k + 1 == n {
                    ms.record(&xi_buf, &w_buf, k0, j + 1, n, &mut out.outputs, &mut out.states);
                    k0 = k + 1;
                }
            };
        put(0, &xi, &w, &f, &contact0, out);
        let m = self.substeps;
        let mut xs = vec![0.0; ns];
        let (mut u0, mut u1, mut ub) = (vec![0.0; ni], vec![0.0; ni], vec![0.0; ni]);
        for k in 1..n {
            u0.copy_from_slice(&w[..ni]);
            col(k, &mut u1);
            let mut contact = [0.0; 4];
            for s in 1..=m {
                if s == m {
                    ub.copy_from_slice(&u1);
                } else {
                    let t = s as f64 / m as f64;
                    for i in 0..ni {
                        ub[i] = u0[i] + t * (u1[i] - u0[i]);
                    }
                }
                // xi_{k+1} = Phi xi_k + H w_k
                ms.transition(&xi, &mut xs);
                mat_vec_add(&mut xs, &ms.h_in, &w);
                // the corner quantities with f_{k+1} = 0, then the forces
                let mut y0 = [0.0; N_FEEDBACK];
                for (r, yr) in y0.iter_mut().enumerate() {
                    *yr = dot(&ms.cfb[r * ns..(r + 1) * ns], &xs) + dot(&ms.cfb_road[r * ni..(r + 1) * ni], &ub);
                }
                let (it, c) = self.solve(&ms.g, &y0, &ub, &mut f, k)?;
                out.max_iterations = out.max_iterations.max(it);
                contact = c;
                for v in xs.iter_mut() {
                    if v.abs() < FLUSH {
                        *v = 0.0;
                    }
                }
                std::mem::swap(&mut xi, &mut xs);
                w[..ni].copy_from_slice(&ub);
                w[ni..].copy_from_slice(&f);
            }
            if !xi.iter().all(|v| v.is_finite()) {
                return Err(VehicleError::Diverged { sample: k });
            }
            put(k, &xi, &w, &f, &contact, out);
        }
        Ok(())
    }
}
