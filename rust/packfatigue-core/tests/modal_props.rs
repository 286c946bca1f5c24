//! Properties of the modal solver on random free-free frames: six zero
//! modes found with a negative shift, mass-normalised eigenvectors that
//! satisfy K phi = lambda M phi, and the dense and Lanczos paths agreeing.

mod common;

use common::random_frame;
use faer::Mat;
use packfatigue_core::fe::{assemble, diagonal, spmv};
use packfatigue_core::modal::{modes, solve, Method};
use proptest::prelude::*;

const SIGMA: f64 = -39.478_417_604_357_43; // -(2 pi 1 Hz)^2

fn column(x: &Mat<f64>, c: usize) -> Vec<f64> {
    (0..x.nrows()).map(|i| x[(i, c)]).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn a_free_free_frame_has_six_zero_modes(
        seed in any::<u64>(), n in 2usize..9, extra in 0usize..6, nm in 0usize..4
    ) {
        let asm = assemble(&random_frame(seed, n, extra, nm)).unwrap();
        prop_assert_eq!(asm.rigid_admissible, 6);
        let res = modes(&asm, Some(9.min(6 * n)), None, Method::Dense, SIGMA).unwrap();
        let nrigid = res.is_rigid.iter().filter(|&&r| r).count();
        prop_assert_eq!(nrigid, 6);
        prop_assert!(res.is_rigid[..6].iter().all(|&r| r));
        if res.eigen.lambda.len() > 6 {
            // the first flexible mode of a frame of metre-long tubes is well above 1 Hz
            prop_assert!(res.eigen.lambda[6] > (2.0 * std::f64::consts::PI).powi(2));
        }
    }

    #[test]
    fn eigenvectors_are_mass_normalised_and_solve_the_problem(
        seed in any::<u64>(), n in 2usize..7, extra in 0usize..4, nm in 0usize..3
    ) {
        let asm = assemble(&random_frame(seed, n, extra, nm)).unwrap();
        let e = solve(&asm.k, &asm.m, None, Method::Dense, SIGMA).unwrap();
        let nf = asm.n_free();
        prop_assert_eq!(e.lambda.len(), nf);
        let kdmax = diagonal(&asm.k).into_iter().fold(0.0, f64::max);
        let lmax = e.lambda.iter().fold(0.0f64, |a, &l| a.max(l.abs()));
        for w in e.lambda.windows(2) {
            prop_assert!(w[0] <= w[1] + 1e-9 * lmax);
        }
        for c in 0..nf {
            let phi = column(&e.vectors, c);
            let mphi = spmv(&asm.m, &phi);
            let kphi = spmv(&asm.k, &phi);
            prop_assert!((dot(&phi, &mphi) - 1.0).abs() < 1e-8);
            // the shift-invert form is most accurate for the low modes (the
            // ones asked for); the top of the spectrum loses about
            // eps * lambda / lambda_1, in orthogonality as in the residual
            // (seen: 1.2e-8 between modes 16 and 17 of 18, lambda 3e9)
            let low = 2 * c < nf;
            let orth = if low { 1e-8 } else { 1e-6 };
            for d in (c + 1)..nf.min(c + 4) {
                let psi = column(&e.vectors, d);
                let o = dot(&psi, &mphi);
                prop_assert!(o.abs() < orth, "modes {} and {}: psi^T M phi = {}", c, d, o);
            }
            // backward error: relative to ||K|| ||phi|| + |lambda| ||M phi||
            let tol = if low { 1e-10 } else { 1e-6 };
            let res = kphi.iter().zip(&mphi).map(|(k, m)| (k - e.lambda[c] * m).powi(2)).sum::<f64>().sqrt();
            let scale = kdmax * dot(&phi, &phi).sqrt() + e.lambda[c].abs() * dot(&mphi, &mphi).sqrt();
            prop_assert!(res <= tol * scale, "mode {}: residual {} of {}", c, res, scale);
        }
    }

    /// A few modes from the dense path (bisection and inverse iteration on
    /// the tridiagonal form) are the first modes of all of them (divide
    /// and conquer), mass-orthonormal and solving the problem, repeated
    /// frequencies of symmetric frames included.
    #[test]
    fn a_few_dense_modes_are_the_first_of_all(seed in any::<u64>(), extra in 0usize..8, k in 1usize..24) {
        let asm = assemble(&random_frame(seed, 12, extra, 2)).unwrap();
        let all = solve(&asm.k, &asm.m, None, Method::Dense, SIGMA).unwrap();
        let few = solve(&asm.k, &asm.m, Some(k), Method::Dense, SIGMA).unwrap();
        prop_assert_eq!(few.lambda.len(), k);
        let kdmax = diagonal(&asm.k).into_iter().fold(0.0, f64::max);
        let scale = all.lambda[k - 1].abs().max(all.lambda[6].abs());
        for c in 0..k {
            prop_assert!((few.lambda[c] - all.lambda[c]).abs() <= 1e-10 * scale,
                "mode {}: {} vs {}", c, few.lambda[c], all.lambda[c]);
            let phi = column(&few.vectors, c);
            let mphi = spmv(&asm.m, &phi);
            let kphi = spmv(&asm.k, &phi);
            for d in 0..k {
                let want = if d == c { 1.0 } else { 0.0 };
                let o = dot(&column(&few.vectors, d), &mphi);
                prop_assert!((o - want).abs() < 1e-8, "modes {} and {}: psi^T M phi = {}", c, d, o);
            }
            let res = kphi.iter().zip(&mphi).map(|(kv, mv)| (kv - few.lambda[c] * mv).powi(2)).sum::<f64>().sqrt();
            let sc = kdmax * dot(&phi, &phi).sqrt() + few.lambda[c].abs() * dot(&mphi, &mphi).sqrt();
            prop_assert!(res <= 1e-10 * sc, "mode {}: residual {} of {}", c, res, sc);
        }
    }

    #[test]
    fn dense_and_lanczos_agree(seed in any::<u64>(), extra in 0usize..8) {
        // 12 nodes: 72 DOF, large enough for the Lanczos path with 10 modes
        let asm = assemble(&random_frame(seed, 12, extra, 2)).unwrap();
        let d = solve(&asm.k, &asm.m, Some(16), Method::Dense, SIGMA).unwrap();
        let l = solve(&asm.k, &asm.m, Some(16), Method::Lanczos, SIGMA).unwrap();
        prop_assert_eq!(l.method, Method::Lanczos);
        let scale = d.lambda[15];
        for (a, b) in d.lambda.iter().zip(&l.lambda) {
            prop_assert!((a - b).abs() <= 1e-8 * scale, "{} vs {}", a, b);
        }
    }
}

/// A frame large enough (600 DOF) for the dense path to reduce on two
/// threads: all its modes, against the Lanczos path for the first 20, and
/// the first 20 mass-orthonormal with small residuals.
#[test]
fn a_600_dof_frame_solved_densely_on_two_threads() {
    let asm = assemble(&random_frame(20261215, 100, 30, 5)).unwrap();
    let nf = asm.n_free();
    assert!(nf >= 512, "{nf} DOF: too few for the two-thread reduction");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let d = pool.install(|| solve(&asm.k, &asm.m, None, Method::Dense, SIGMA).unwrap());
    let l = solve(&asm.k, &asm.m, Some(20), Method::Lanczos, SIGMA).unwrap();
    assert_eq!(d.lambda.len(), nf);
    let scale = l.lambda[19];
    for (c, (a, b)) in d.lambda.iter().zip(&l.lambda).enumerate() {
        assert!((a - b).abs() <= 1e-8 * scale, "mode {c}: dense {a} vs Lanczos {b}");
    }
    let kdmax = diagonal(&asm.k).into_iter().fold(0.0, f64::max);
    for c in 0..20 {
        let phi = column(&d.vectors, c);
        let mphi = spmv(&asm.m, &phi);
        let kphi = spmv(&asm.k, &phi);
        for e in 0..20 {
            let want = if e == c { 1.0 } else { 0.0 };
            let o = dot(&column(&d.vectors, e), &mphi);
            assert!((o - want).abs() < 1e-8, "modes {c} and {e}: psi^T M phi = {o}");
        }
        let res = kphi
            .iter()
            .zip(&mphi)
            .map(|(k, m)| (k - d.lambda[c] * m).powi(2))
            .sum::<f64>()
            .sqrt();
        let sc = kdmax * dot(&phi, &phi).sqrt() + d.lambda[c].abs() * dot(&mphi, &mphi).sqrt();
        assert!(res <= 1e-10 * sc, "mode {c}: residual {res} of {sc}");
    }
}
