//! Dense triangular solves that skip the zeros outside the row envelope
//! (skyline) of a Cholesky factor.
//!
//! The dense Cholesky factor L of a banded K - sigma M keeps the row
//! envelope of its matrix: L[i, j] = 0 exactly for j < first[i], where
//! first[i] is the first structurally nonzero column of row i (fill-in
//! stays inside the envelope). A beam model numbered node by node has a
//! half bandwidth of a few hundred DOF, so the solves with L that form
//! L^-1 M L^-T and transform the eigenvectors back cost about 2 n^2 b
//! flops instead of n^3. The solves are blocked by rows: each block is one
//! matrix product with the part of L inside the envelope (faer's matmul,
//! parallel) and one small dense triangular solve. Without band structure
//! they reduce to an ordinary blocked solve.

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, MatRef, Par};

/// Rows per block.
const NB: usize = 64;

/// reach[k] = one past the last row whose envelope starts at or before
/// column k (at least k + 1): the rows below it are zero in columns 0..=k.
fn envelope_reach(first: &[usize]) -> Vec<usize> {
    let n = first.len();
    let mut reach = vec![0usize; n];
    for (i, &f) in first.iter().enumerate() {
        reach[f] = reach[f].max(i + 1);
    }
    for k in 0..n {
        let before = if k > 0 { reach[k - 1] } else { 0 };
        reach[k] = reach[k].max(before).max(k + 1);
    }
    reach
}

/// Cholesky factorisation A = L L^T in place (lower triangle read and
/// overwritten; the upper one is left alone) that works only inside the row
/// envelope `first` of A (see [`row_envelope`]). Blocked, right-looking: for
/// each block of NB columns, faer's dense factorisation of the diagonal block,
/// a triangular solve for the rows below that reach into the block, and a
/// product updating the square those rows span. Rows beyond the last one
/// reaching into a block are zero there and stay zero, so the work is about
/// n b^2 flops for a half bandwidth b instead of n^3 / 3. Fails with the
/// index of a pivot that is not positive.
pub fn cholesky_in_place(mut a: MatMut<'_, f64>, first: &[usize], par: Par) -> Result<(), usize> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::cholesky::llt::factor::{cholesky_in_place as dense, cholesky_in_place_scratch};
    use faer::linalg::matmul::triangular::{self, BlockStructure};
    let n = a.nrows();
    assert!(a.ncols() == n && first.len() == n);
    let mut buf = MemBuffer::new(cholesky_in_place_scratch::<f64>(NB, Par::Seq, Default::default()));
    let reach = envelope_reach(first);
    let mut k0 = 0;
    while k0 < n {
        let k1 = (k0 + NB).min(n);
        let last = reach[k1 - 1];
        let nb = k1 - k0;
        dense(
            a.rb_mut().submatrix_mut(k0, k0, nb, nb),
            Default::default(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .map_err(|faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }| k0 + index)?;
        if last > k1 {
            let (top, bottom) = a.rb_mut().split_at_row_mut(k1);
            let l11 = top.rb().submatrix(k0, k0, nb, nb);
            let (left, right) = bottom.split_at_col_mut(k1);
            let mut p = left.submatrix_mut(0, k0, last - k1, nb);
            // P = A21 L11^-T, i.e. L11 P^T = A21^T
            solve_lower_triangular_in_place(l11, p.rb_mut().transpose_mut(), par);
            triangular::matmul(
                right.submatrix_mut(0, 0, last - k1, last - k1),
                BlockStructure::TriangularLower,
                Accum::Add,
                p.rb(),
                BlockStructure::Rectangular,
                p.rb().transpose(),
                BlockStructure::Rectangular,
                -1.0,
                par,
            );
        }
        k0 = k1;
    }
    Ok(())
}

/// first[i] = the first column j <= i with a[i, j] != 0 in the lower
/// triangle of `a` (i when the row has none below the diagonal).
pub fn row_envelope(a: MatRef<'_, f64>) -> Vec<usize> {
    let n = a.nrows();
    let mut first: Vec<usize> = (0..n).collect();
    for j in 0..n {
        for i in j + 1..n {
            if a[(i, j)] != 0.0 && first[i] > j {
                first[i] = j;
            }
        }
    }
    first
}

/// For each row i: one past the last column j of the symmetric `a` with a
/// nonzero in rows 0..=i (a prefix maximum, so nondecreasing). Columns at
/// or beyond it are zero in rows 0..=i.
pub fn column_reach(a: MatRef<'_, f64>) -> Vec<usize> {
    let n = a.nrows();
    // top[j] = first nonzero row of column j (n for an empty column)
    let mut reach = vec![0usize; n];
    for j in 0..n {
        if let Some(top) = (0..n).find(|&i| a[(i, j)] != 0.0) {
            reach[top] = reach[top].max(j + 1);
        }
    }
    for i in 1..n {
        reach[i] = reach[i].max(reach[i - 1]);
    }
    reach
}

fn blocks(n: usize) -> impl DoubleEndedIterator<Item = (usize, usize)> {
    (0..n.div_ceil(NB)).map(move |b| (b * NB, ((b + 1) * NB).min(n)))
}

/// X <- L^-1 X in place, for lower-triangular `l` with row envelope
/// `first`, computing only the columns `cols(i0, i1)` = [lo, hi) of each
/// row block [i0, i1). Both ends must be nondecreasing in the block, and
/// every entry left out must already hold its solution value (the zeros
/// above a column's first nonzero, or entries the caller ignores, which
/// must then lie only in rows below the block where the column was left
/// out for good).
pub fn forward_in_place(
    l: MatRef<'_, f64>,
    first: &[usize],
    mut x: MatMut<'_, f64>,
    cols: impl Fn(usize, usize) -> (usize, usize),
    par: Par,
) {
    let n = l.nrows();
    debug_assert_eq!(first.len(), n);
    debug_assert_eq!(x.nrows(), n);
    for (i0, i1) in blocks(n) {
        let (lo, hi) = cols(i0, i1);
        let hi = hi.min(x.ncols());
        if lo >= hi {
            continue;
        }
        let s = first[i0..i1].iter().copied().min().unwrap_or(i0).min(i0);
        let (top, bottom) = x.rb_mut().subcols_mut(lo, hi - lo).split_at_row_mut(i0);
        let mut xi = bottom.subrows_mut(0, i1 - i0);
        if s < i0 {
            matmul(
                xi.rb_mut(),
                Accum::Add,
                l.submatrix(i0, s, i1 - i0, i0 - s),
                top.rb().subrows(s, i0 - s),
                -1.0,
                par,
            );
        }
        solve_lower_triangular_in_place(l.submatrix(i0, i0, i1 - i0, i1 - i0), xi, par);
    }
}

/// Y <- Y L^-T in place, computing only the rows at or below each column
/// block: the lower triangle (and the diagonal blocks) of the result. With
/// Y = L^-1 M on entry, this leaves the lower triangle of the symmetric
/// L^-1 M L^-T, the upper part being left with meaningless values.
pub fn right_transpose_lower_in_place(l: MatRef<'_, f64>, first: &[usize], mut y: MatMut<'_, f64>, par: Par) {
    let n = l.nrows();
    debug_assert_eq!(first.len(), n);
    debug_assert_eq!(y.ncols(), n);
    let nr = y.nrows();
    for (j0, j1) in blocks(n) {
        if j0 >= nr {
            break;
        }
        let s = first[j0..j1].iter().copied().min().unwrap_or(j0).min(j0);
        let (left, right) = y.rb_mut().subrows_mut(j0, nr - j0).split_at_col_mut(j0);
        let mut yj = right.subcols_mut(0, j1 - j0);
        if s < j0 {
            matmul(
                yj.rb_mut(),
                Accum::Add,
                left.rb().subcols(s, j0 - s),
                l.submatrix(j0, s, j1 - j0, j0 - s).transpose(),
                -1.0,
                par,
            );
        }
        solve_lower_triangular_in_place(l.submatrix(j0, j0, j1 - j0, j1 - j0), yj.transpose_mut(), par);
    }
}

/// X <- L^-T X in place (every column), for lower-triangular `l` with row
/// envelope `first`.
pub fn backward_in_place(l: MatRef<'_, f64>, first: &[usize], mut x: MatMut<'_, f64>, par: Par) {
    let n = l.nrows();
    debug_assert_eq!(first.len(), n);
    debug_assert_eq!(x.nrows(), n);
    let reach = envelope_reach(first);
    for (i0, i1) in blocks(n).rev() {
        let e = reach[i1 - 1];
        let (top, bottom) = x.rb_mut().split_at_row_mut(i1);
        let mut xi = top.subrows_mut(i0, i1 - i0);
        if e > i1 {
            matmul(
                xi.rb_mut(),
                Accum::Add,
                l.submatrix(i1, i0, e - i1, i1 - i0).transpose(),
                bottom.rb().subrows(0, e - i1),
                -1.0,
                par,
            );
        }
        solve_upper_triangular_in_place(l.submatrix(i0, i0, i1 - i0, i1 - i0).transpose(), xi, par);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, Side};

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// A random SPD matrix with a variable band (row i reaches back
    /// `band(i)` columns), so the envelope is irregular.
    fn banded_spd(n: usize, seed: u64) -> Mat<f64> {
        let mut r = Rng(seed | 1);
        let mut a = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            let bw = ((r.next() + 0.5) * 90.0) as usize;
            for j in i.saturating_sub(bw)..i {
                let v = r.next();
                a[(i, j)] = v;
                a[(j, i)] = v;
            }
        }
        for i in 0..n {
            let s: f64 = (0..n).map(|j| a[(i, j)].abs()).sum();
            a[(i, i)] = s + 1.0 + r.next().abs();
        }
        a
    }

    fn max_abs_diff(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
        let mut d = 0.0f64;
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                d = d.max((a[(i, j)] - b[(i, j)]).abs());
            }
        }
        d
    }

    #[test]
    fn envelope_cholesky_matches_the_dense_one() {
        for (n, seed) in [(1, 3u64), (2, 5), (63, 7), (64, 11), (65, 13), (200, 17), (333, 19)] {
            let a = banded_spd(n, seed);
            let first = row_envelope(a.as_ref());
            let l0 = a.llt(Side::Lower).unwrap().L().to_owned();
            for par in [Par::Seq, Par::rayon(2)] {
                // garbage in the upper triangle, which must be neither read nor written
                let mut l = Mat::from_fn(n, n, |i, j| if i >= j { a[(i, j)] } else { f64::NAN });
                cholesky_in_place(l.as_mut(), &first, par).unwrap();
                let scale = 1.0 + l0.norm_max();
                for j in 0..n {
                    for i in 0..n {
                        if i >= j {
                            assert!((l[(i, j)] - l0[(i, j)]).abs() < 1e-13 * scale, "n = {n}, ({i}, {j})");
                        } else {
                            assert!(l[(i, j)].is_nan(), "upper triangle written at ({i}, {j})");
                        }
                    }
                }
                for i in 0..n {
                    for j in 0..first[i] {
                        assert_eq!(l[(i, j)], 0.0, "fill outside the envelope at ({i}, {j})");
                    }
                }
            }
        }
        // a matrix that is not positive definite names its pivot
        let mut a = banded_spd(150, 23);
        a[(97, 97)] = -1.0;
        let first = row_envelope(a.as_ref());
        assert_eq!(cholesky_in_place(a.as_mut(), &first, Par::Seq), Err(97));
    }

    #[test]
    fn envelope_solves_match_dense_solves() {
        for (n, seed) in [(1, 3u64), (5, 7), (64, 11), (65, 13), (200, 17), (333, 19)] {
            let a = banded_spd(n, seed);
            let first = row_envelope(a.as_ref());
            let llt = a.llt(Side::Lower).unwrap();
            let l = llt.L();
            // the factor keeps the envelope exactly
            for i in 0..n {
                for j in 0..first[i] {
                    assert_eq!(l[(i, j)], 0.0, "fill outside the envelope at ({i}, {j})");
                }
            }
            let m = banded_spd(n, seed + 1000);
            let reach = column_reach(m.as_ref());
            let par = Par::Seq;
            // W = L^-1 M, using the column reach of M
            let mut w = m.clone();
            forward_in_place(l, &first, w.as_mut(), |_, i1| (0, reach[i1 - 1]), par);
            let mut w0 = m.clone();
            solve_lower_triangular_in_place(l, w0.as_mut(), par);
            let scale = 1.0 + max_abs_diff(w0.as_ref(), Mat::<f64>::zeros(n, n).as_ref());
            assert!(max_abs_diff(w.as_ref(), w0.as_ref()) < 1e-12 * scale, "n = {n}");
            // C = L^-1 W^T, upper triangle only
            let mut c = w.transpose().to_owned();
            forward_in_place(l, &first, c.as_mut(), |i0, _| (i0, n), par);
            let mut c0 = w0.transpose().to_owned();
            solve_lower_triangular_in_place(l, c0.as_mut(), par);
            for j in 0..n {
                for i in 0..=j {
                    assert!((c[(i, j)] - c0[(i, j)]).abs() < 1e-12 * scale, "n = {n}, ({i}, {j})");
                }
            }
            // the same lower triangle by the right-hand solve, in place on W
            let mut c2 = w.clone();
            right_transpose_lower_in_place(l, &first, c2.as_mut(), Par::rayon(2));
            for j in 0..n {
                for i in j..n {
                    assert!((c2[(i, j)] - c0[(i, j)]).abs() < 1e-12 * scale, "n = {n}, ({i}, {j})");
                }
            }
            // X = L^-T B on a dense B, with parallel matmuls
            let b = Mat::from_fn(n, 7, |i, j| ((i * 31 + j * 17) % 13) as f64 - 6.0);
            let mut x = b.clone();
            backward_in_place(l, &first, x.as_mut(), Par::rayon(2));
            let mut x0 = b.clone();
            faer::linalg::triangular_solve::solve_upper_triangular_in_place(l.transpose(), x0.as_mut(), par);
            let scale = 1.0 + max_abs_diff(x0.as_ref(), Mat::<f64>::zeros(n, 7).as_ref());
            assert!(max_abs_diff(x.as_ref(), x0.as_ref()) < 1e-12 * scale, "n = {n}");
        }
    }
}
