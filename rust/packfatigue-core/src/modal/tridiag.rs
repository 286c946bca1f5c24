//! The largest eigenpairs of a symmetric tridiagonal matrix, by bisection
//! and inverse iteration (the method of LAPACK's `dstebz` and `dstein`).
//!
//! The dense modal path reduces `L^-1 M L^-T` to tridiagonal form `T`; its
//! largest eigenvalues `mu = 1 / (lambda - sigma)` are the lowest modes.
//! When only a few modes are wanted, computing every eigenvector of `T` by
//! divide and conquer (O(n^3) in its merges) is wasted work: bisection on
//! Sturm counts gives each wanted eigenvalue in O(n) per step, and inverse
//! iteration each eigenvector in O(n) per step, orthogonalised against the
//! others of its cluster.

use faer::Mat;

/// Relative gap below which neighbouring eigenvalues count as one cluster
/// whose vectors are orthogonalised against each other (that of `dstein`:
/// 1e-3 of the norm of `T`).
const CLUSTER: f64 = 1e-3;

/// Bisection steps: the Gershgorin interval halved 64 times is below the
/// rounding of the eigenvalues themselves.
const BISECTIONS: usize = 64;

/// Inverse iteration steps per vector. With an eigenvalue accurate to
/// rounding, one step already grows the wanted component by about
/// 1 / (n eps); the others take out what the orthogonalisation against the
/// cluster brings back.
const ITERATIONS: usize = 3;

/// The `k` largest eigenvalues of the symmetric tridiagonal `T`
/// (`d` its diagonal, `e` its subdiagonal, `e.len() == d.len() - 1`), in
/// descending order, and their orthonormal eigenvectors (`n x k`).
pub fn largest_eigenpairs(d: &[f64], e: &[f64], k: usize) -> (Vec<f64>, Mat<f64>) {
    let n = d.len();
    assert!(
        e.len() + 1 == n || (n == 0 && e.is_empty()),
        "subdiagonal of the wrong length"
    );
    let k = k.min(n);
    if k == 0 {
        return (Vec::new(), Mat::zeros(n, 0));
    }
    let bounds = gershgorin(d, e);
    let lambda = largest_eigenvalues(d, e, k, bounds);
    let norm = bounds[0].abs().max(bounds[1].abs());
    let mut v = Mat::<f64>::zeros(n, k);
    let mut start = 0;
    for j in 0..k {
        if j > 0 && (lambda[j - 1] - lambda[j]) > CLUSTER * norm {
            start = j;
        }
        let x = inverse_iteration(d, e, lambda[j], norm, j as u64, v.as_ref().subcols(start, j - start));
        for (i, &xi) in x.iter().enumerate() {
            v[(i, j)] = xi;
        }
    }
    (lambda, v)
}

/// The Gershgorin interval `[lo, hi]` of `T`.
fn gershgorin(d: &[f64], e: &[f64]) -> [f64; 2] {
    let n = d.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let r = if i > 0 { e[i - 1].abs() } else { 0.0 } + if i + 1 < n { e[i].abs() } else { 0.0 };
        lo = lo.min(d[i] - r);
        hi = hi.max(d[i] + r);
    }
    [lo, hi]
}

/// The number of eigenvalues of `T` below `x`, for eight shifts at once
/// (independent chains of the LDL^T recurrence: the divisions overlap).
/// A pivot smaller than `pivmin` is replaced by `-pivmin`, as in `dstebz`.
fn counts_below(d: &[f64], e2: &[f64], x: &[f64; 8], pivmin: f64) -> [usize; 8] {
    let mut q = [0.0f64; 8];
    let mut c = [0usize; 8];
    for l in 0..8 {
        q[l] = d[0] - x[l];
        if q[l].abs() < pivmin {
            q[l] = -pivmin;
        }
        c[l] = usize::from(q[l] < 0.0);
    }
    for i in 1..d.len() {
        for l in 0..8 {
            let mut t = d[i] - x[l] - e2[i - 1] / q[l];
            if t.abs() < pivmin {
                t = -pivmin;
            }
            q[l] = t;
            c[l] += usize::from(t < 0.0);
        }
    }
    c
}

/// The `k` largest eigenvalues, descending, by bisection: eight at a time,
/// each in its own interval, [`BISECTIONS`] halvings of the Gershgorin
/// interval `[glo, ghi]`.
fn largest_eigenvalues(d: &[f64], e: &[f64], k: usize, [glo, ghi]: [f64; 2]) -> Vec<f64> {
    let n = d.len();
    let e2: Vec<f64> = e.iter().map(|v| v * v).collect();
    let scale = glo.abs().max(ghi.abs()).max(f64::MIN_POSITIVE);
    // widen a little so both ends are strict bounds
    let (glo, ghi) = (
        glo - 2.0 * f64::EPSILON * scale * n as f64,
        ghi + 2.0 * f64::EPSILON * scale * n as f64,
    );
    let pivmin = f64::MIN_POSITIVE * e2.iter().fold(1.0f64, |a, &v| a.max(v));
    let mut out = Vec::with_capacity(k);
    for batch in (0..k).collect::<Vec<_>>().chunks(8) {
        // the eigenvalue of ascending index n - 1 - j: the largest x with
        // fewer than n - j eigenvalues below it
        let mut lo = [glo; 8];
        let mut hi = [ghi; 8];
        for _ in 0..BISECTIONS {
            let mut mid = [0.0; 8];
            for l in 0..8 {
                mid[l] = 0.5 * (lo[l] + hi[l]);
            }
            let c = counts_below(d, &e2, &mid, pivmin);
            for (l, &j) in batch.iter().enumerate() {
                if c[l] <= n - 1 - j {
                    lo[l] = mid[l];
                } else {
                    hi[l] = mid[l];
                }
            }
        }
        for l in 0..batch.len() {
            out.push(0.5 * (lo[l] + hi[l]));
        }
    }
    out
}

/// The LU factors of `T - lambda I` with partial pivoting (as `dgttrf`),
/// a zero pivot replaced by `eps norm` (the matrix is singular to rounding
/// by design).
struct TridiagLu {
    dl: Vec<f64>,
    d: Vec<f64>,
    du: Vec<f64>,
    du2: Vec<f64>,
    swap: Vec<bool>,
}

impl TridiagLu {
    fn new(d: &[f64], e: &[f64], lambda: f64, norm: f64) -> Self {
        let n = d.len();
        let tiny = f64::EPSILON * norm.max(f64::MIN_POSITIVE);
        let mut dd: Vec<f64> = d.iter().map(|v| v - lambda).collect();
        let mut dl = e.to_vec();
        let mut du = e.to_vec();
        let mut du2 = vec![0.0; n.saturating_sub(2)];
        let mut swap = vec![false; n.saturating_sub(1)];
        for i in 0..n.saturating_sub(1) {
            if dd[i].abs() >= dl[i].abs() {
                // no row interchange
                if dd[i] == 0.0 {
                    dd[i] = tiny;
                }
                let f = dl[i] / dd[i];
                dl[i] = f;
                dd[i + 1] -= f * du[i];
            } else {
                // interchange rows i and i + 1
                let f = dd[i] / dl[i];
                dd[i] = dl[i];
                dl[i] = f;
                let t = du[i];
                du[i] = dd[i + 1];
                dd[i + 1] = t - f * dd[i + 1];
                if i + 2 < n {
                    du2[i] = du[i + 1];
                    du[i + 1] *= -f;
                }
                swap[i] = true;
            }
        }
        if n > 0 && dd[n - 1] == 0.0 {
            dd[n - 1] = tiny;
        }
        Self {
            dl,
            d: dd,
            du,
            du2,
            swap,
        }
    }

    /// `x <- (T - lambda I)^-1 x`.
    fn solve(&self, x: &mut [f64]) {
        let n = x.len();
        // L: the row interchanges and multipliers in order
        for i in 0..n.saturating_sub(1) {
            if self.swap[i] {
                x.swap(i, i + 1);
            }
            x[i + 1] -= self.dl[i] * x[i];
        }
        // U: diagonal, first and second superdiagonal
        for i in (0..n).rev() {
            let mut s = x[i];
            if i + 1 < n {
                s -= self.du[i] * x[i + 1];
            }
            if i + 2 < n {
                s -= self.du2[i] * x[i + 2];
            }
            x[i] = s / self.d[i];
        }
    }
}

/// The unit eigenvector of `T` for `lambda` by inverse iteration from a
/// fixed pseudo-random start (`seed`), kept orthogonal to the columns of
/// `cluster` (modified Gram-Schmidt).
fn inverse_iteration(
    d: &[f64],
    e: &[f64],
    lambda: f64,
    norm: f64,
    seed: u64,
    cluster: faer::MatRef<'_, f64>,
) -> Vec<f64> {
    let n = d.len();
    let lu = TridiagLu::new(d, e, lambda, norm);
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    let mut x: Vec<f64> = (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let normalise = |x: &mut [f64]| {
        let g = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if g > 0.0 && g.is_finite() {
            x.iter_mut().for_each(|v| *v /= g);
        }
    };
    let orthogonalise = |x: &mut [f64]| {
        for c in 0..cluster.ncols() {
            let col = cluster.col(c);
            let p: f64 = (0..n).map(|i| col[i] * x[i]).sum();
            for (i, xi) in x.iter_mut().enumerate() {
                *xi -= p * col[i];
            }
        }
    };
    orthogonalise(&mut x);
    normalise(&mut x);
    for _ in 0..ITERATIONS {
        lu.solve(&mut x);
        // scale before the next step can overflow (growth up to 1 / eps)
        let big = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if big > 0.0 && big.is_finite() {
            x.iter_mut().for_each(|v| *v /= big);
        }
        orthogonalise(&mut x);
        normalise(&mut x);
    }
    x
}

/// The tridiagonal matrix with diagonal `d` and sub- and superdiagonal `e`,
/// dense (for tests).
#[cfg(test)]
pub(crate) fn dense_tridiagonal(d: &[f64], e: &[f64]) -> faer::Mat<f64> {
    let n = d.len();
    faer::Mat::from_fn(n, n, |i, j| {
        if i == j {
            d[i]
        } else if i == j + 1 {
            e[j]
        } else if j == i + 1 {
            e[i]
        } else {
            0.0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The eigenpairs of faer's dense solver on the same T, descending.
    fn reference(d: &[f64], e: &[f64]) -> (Vec<f64>, Mat<f64>) {
        let n = d.len();
        let t = dense_tridiagonal(d, e);
        let evd = t.as_ref().self_adjoint_eigen(faer::Side::Lower).unwrap();
        let s = evd.S().column_vector();
        let u = evd.U();
        let lam: Vec<f64> = (0..n).rev().map(|i| s[i]).collect();
        (lam, Mat::from_fn(n, n, |i, j| u[(i, n - 1 - j)]))
    }

    fn check(d: &[f64], e: &[f64], k: usize) {
        let n = d.len();
        let (lam, v) = largest_eigenpairs(d, e, k);
        let (want, _) = reference(d, e);
        let norm = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for j in 0..k {
            assert!(
                (lam[j] - want[j]).abs() <= 1e-13 * norm,
                "eigenvalue {j}: {} vs {}",
                lam[j],
                want[j]
            );
            // residual |T v - lambda v|
            let r = (0..n)
                .map(|i| {
                    let mut tv = d[i] * v[(i, j)];
                    if i > 0 {
                        tv += e[i - 1] * v[(i - 1, j)];
                    }
                    if i + 1 < n {
                        tv += e[i] * v[(i + 1, j)];
                    }
                    (tv - lam[j] * v[(i, j)]).abs()
                })
                .fold(0.0f64, f64::max);
            assert!(r <= 1e-12 * norm, "residual of vector {j}: {r:e}");
            for i in 0..=j {
                let g: f64 = (0..n).map(|r| v[(r, i)] * v[(r, j)]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((g - want).abs() < 1e-12, "v{i} . v{j} = {g:e}");
            }
        }
    }

    #[test]
    fn random_tridiagonals_match_the_dense_solver() {
        for (n, seed) in [(1, 1u64), (2, 2), (7, 3), (40, 4), (200, 5)] {
            let mut r = lcg(seed);
            let d: Vec<f64> = (0..n).map(|_| r()).collect();
            let e: Vec<f64> = (0..n - 1).map(|_| r()).collect();
            check(&d, &e, n.min(12));
        }
    }

    /// Exact multiplicities: a block diagonal T (a zero in the subdiagonal)
    /// whose blocks are equal has every eigenvalue twice; the two vectors
    /// found must still be orthogonal. Also a tight cluster (Wilkinson's
    /// W21+, whose top pairs agree to 1e-14 and more).
    #[test]
    fn repeated_and_clustered_eigenvalues_give_orthogonal_vectors() {
        let mut r = lcg(9);
        let half: Vec<f64> = (0..30).map(|_| r()).collect();
        let halfe: Vec<f64> = (0..29).map(|_| r()).collect();
        let d: Vec<f64> = half.iter().chain(&half).copied().collect();
        let mut e: Vec<f64> = halfe.clone();
        e.push(0.0);
        e.extend_from_slice(&halfe);
        check(&d, &e, 10);
        let d: Vec<f64> = (0..21).map(|i| (10.0 - i as f64).abs()).collect();
        let e = vec![1.0; 20];
        check(&d, &e, 12);
    }

    /// A spectrum spread over many decades (as the mu = 1 / (lambda -
    /// sigma) of a beam model): the largest ones to full accuracy.
    #[test]
    fn widely_spread_spectra_keep_the_top_accurate() {
        let n = 120;
        let d: Vec<f64> = (0..n).map(|i| 10f64.powf(-(i as f64) / 12.0)).collect();
        let e: Vec<f64> = (0..n - 1).map(|i| 0.3 * 10f64.powf(-(i as f64 + 0.5) / 12.0)).collect();
        check(&d, &e, 20);
    }
}
