//! Unit tests of the nonlinear vehicle on a quarter car (corner 0; the
//! other three corners carry nothing).

use faer::prelude::*;

use super::*;
use crate::lti::foh_discretise;

const MB: f64 = 400.0;
const MU: f64 = 40.0;
const KS: f64 = 20e3;
const CS: f64 = 1.5e3;
const KT: f64 = 200e3;
const CT: f64 = 50.0;
const G: f64 = 9.80665;

fn law(unilateral: bool, stops: bool) -> CornerLaw {
    CornerLaw {
        preload_n: (MB + MU) * G,
        tyre_n_per_m: KT,
        tyre_damper_n_s_per_m: CT,
        unilateral,
        bump_travel_m: if stops { 0.03 } else { f64::INFINITY },
        rebound_travel_m: if stops { 0.04 } else { f64::INFINITY },
        stop_n_per_m: 2e5,
        stop_progression_m: 0.01,
    }
}

/// states [z_b, z_u, z_b', z_u']
struct QuarterCar {
    a: Mat<f64>,
    br: Mat<f64>,
    bf: Mat<f64>,
    c_out: Mat<f64>,
    d_out: Mat<f64>,
    c_fb: Mat<f64>,
}

fn quarter_car() -> QuarterCar {
    let mut a = Mat::<f64>::zeros(4, 4);
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    a[(2, 0)] = -KS / MB;
    a[(2, 1)] = KS / MB;
    a[(2, 2)] = -CS / MB;
    a[(2, 3)] = CS / MB;
    a[(3, 0)] = KS / MU;
    a[(3, 1)] = -(KS + KT) / MU;
    a[(3, 2)] = CS / MU;
    a[(3, 3)] = -(CS + CT) / MU;
    let mut br = Mat::<f64>::zeros(4, 8);
    br[(3, 0)] = KT / MU;
    br[(3, 4)] = CT / MU;
    let mut bf = Mat::<f64>::zeros(4, 8);
    bf[(3, 0)] = 1.0 / MU; // contact correction on the wheel
    bf[(2, 4)] = 1.0 / MB; // the stop pushes the body up
    bf[(3, 4)] = -1.0 / MU; // and the wheel down
                            // outputs: body acceleration, z_b, z_u
    let mut c_out = Mat::<f64>::zeros(3, 4);
    for j in 0..4 {
        c_out[(0, j)] = a[(2, j)];
    }
    c_out[(1, 0)] = 1.0;
    c_out[(2, 1)] = 1.0;
    let mut d_out = Mat::<f64>::zeros(3, 8);
    d_out[(0, 4)] = 1.0 / MB;
    let mut c_fb = Mat::<f64>::zeros(16, 4);
    c_fb[(0, 1)] = 1.0;
    c_fb[(4, 3)] = 1.0;
    c_fb[(8, 1)] = 1.0;
    c_fb[(8, 0)] = -1.0;
    c_fb[(12, 3)] = 1.0;
    c_fb[(12, 2)] = -1.0;
    QuarterCar {
        a,
        br,
        bf,
        c_out,
        d_out,
        c_fb,
    }
}

fn vehicle(qc: &QuarterCar, corner: CornerLaw, h: f64, substeps: usize) -> NonlinearVehicle {
    let idle = CornerLaw {
        preload_n: 0.0,
        unilateral: false,
        ..corner
    };
    NonlinearVehicle::new(
        qc.a.as_ref(),
        qc.br.as_ref(),
        qc.bf.as_ref(),
        qc.c_out.as_ref(),
        qc.d_out.as_ref(),
        qc.c_fb.as_ref(),
        vec![0, 1],
        [corner, idle, idle, idle],
        h,
        substeps,
    )
    .unwrap()
}

/// A cosine bump of `height` and `length` at `x0` under corner 0 at 10 m/s.
fn bump(height: f64, length: f64, fs: f64, n: usize) -> Mat<f64> {
    let v = 10.0;
    let x0 = 1.0;
    Mat::from_fn(8, n, |i, k| {
        let x = v * k as f64 / fs - x0;
        let inside = x > 0.0 && x < length;
        let w = 2.0 * std::f64::consts::PI / length;
        match i {
            0 if inside => 0.5 * height * (1.0 - (w * x).cos()),
            4 if inside => 0.5 * height * w * v * (w * x).sin(),
            _ => 0.0,
        }
    })
}

#[test]
fn without_contact_loss_or_stops_it_is_the_exact_linear_recursion() {
    let qc = quarter_car();
    let fs = 1000.0;
    let u = bump(0.005, 0.5, fs, 3000);
    let v = vehicle(&qc, law(true, true), 1.0 / fs, 1);
    let modal = v.run(u.as_ref(), None).unwrap();
    let r = v.full().unwrap().run(u.as_ref(), None).unwrap();
    assert!(r.forces[4 * 3000..].iter().all(|&f| f == 0.0), "no correction, no stop");
    let (phi, ga, gb) = foh_discretise(qc.a.as_ref(), qc.br.as_ref(), 1.0 / fs);
    let mut x = Mat::<f64>::zeros(4, 1);
    let mut worst = 0.0f64;
    let mut worst_modal = 0.0f64;
    let mut peak = 0.0f64;
    for k in 1..3000 {
        let u0 = Mat::from_fn(8, 1, |i, _| u[(i, k - 1)]);
        let u1 = Mat::from_fn(8, 1, |i, _| u[(i, k)]);
        x = &phi * &x + &ga * &u0 + &gb * &u1;
        worst = worst.max((r.states[k] - x[(0, 0)]).abs());
        worst_modal = worst_modal.max((modal.states[k] - x[(0, 0)]).abs());
        peak = peak.max(x[(0, 0)].abs());
    }
    assert!(worst < 1e-12 * peak, "{worst} vs peak {peak}");
    // the modal stepping discretises each 2x2 block in closed form: the
    // same recursion to the rounding of the two exponentials (1.3e-11 seen)
    assert!(worst_modal < 1e-10 * peak, "{worst_modal} vs peak {peak}");
}

#[test]
fn on_a_flat_road_nothing_moves() {
    let qc = quarter_car();
    let u = Mat::<f64>::zeros(8, 500);
    let r = vehicle(&qc, law(true, true), 1e-3, 2).run(u.as_ref(), None).unwrap();
    assert!(r.outputs.iter().all(|&v| v == 0.0));
    assert!(r.forces[..500].iter().all(|&v| v == (MB + MU) * G), "the static load");
}

#[test]
fn the_wheel_leaves_the_road_and_the_tyre_never_pulls() {
    let qc = quarter_car();
    let fs = 2000.0;
    let u = bump(0.04, 0.3, fs, 4000);
    let r = vehicle(&qc, law(true, false), 1.0 / fs, 1)
        .run(u.as_ref(), None)
        .unwrap();
    let contact = &r.forces[..4000];
    assert!(contact.iter().all(|&f| f >= 0.0));
    assert!(
        contact.iter().filter(|&&f| f == 0.0).count() > 20,
        "airborne for a while"
    );
    // the linear tyre pulls on the same bump
    let lin = vehicle(&qc, law(false, false), 1.0 / fs, 1)
        .run(u.as_ref(), None)
        .unwrap();
    assert!(lin.forces[..4000].iter().any(|&f| f < 0.0));
}

#[test]
fn second_order_in_the_step_through_contact_switches() {
    // the same run with 1, 2, 4, 8 substeps per 1 kHz sample (the road held
    // the same way, so only the scheme's own error changes): the
    // differences shrink about 4x per halving
    let qc = quarter_car();
    let fs = 1000.0;
    let u = bump(0.04, 0.3, fs, 2000);
    let runs: Vec<_> = [1, 2, 4, 8]
        .iter()
        .map(|&m| {
            vehicle(&qc, law(true, false), 1.0 / fs, m)
                .run(u.as_ref(), None)
                .unwrap()
        })
        .collect();
    assert!(runs[3].forces[..2000].contains(&0.0), "the wheel leaves the road");
    let diff = |a: &Response, b: &Response| {
        a.states[2000..4000]
            .iter()
            .zip(&b.states[2000..4000])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let d1 = diff(&runs[0], &runs[1]);
    let d2 = diff(&runs[1], &runs[2]);
    let d3 = diff(&runs[2], &runs[3]);
    assert!(
        d1 / d2 > 3.0 && d2 / d3 > 3.0,
        "ratios {} {} ({d1:e} {d2:e} {d3:e})",
        d1 / d2,
        d2 / d3
    );
}

#[test]
fn a_stop_engaged_deeply_converges_too() {
    let qc = quarter_car();
    let fs = 1000.0;
    let u = bump(0.08, 0.6, fs, 2000);
    let runs: Vec<_> = [1, 4, 16]
        .iter()
        .map(|&m| {
            vehicle(&qc, law(true, true), 1.0 / fs, m)
                .run(u.as_ref(), None)
                .unwrap()
        })
        .collect();
    let stop = &runs[2].forces[8 * 2000..9 * 2000];
    assert!(stop.iter().any(|&s| s > 1e3), "the bump stop carries load");
    let diff = |a: &Response, b: &Response| {
        a.states[..4000]
            .iter()
            .zip(&b.states[..4000])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let (d1, d2) = (diff(&runs[0], &runs[2]), diff(&runs[1], &runs[2]));
    assert!(d1 / d2 > 8.0, "{d1:e} {d2:e}");
}

#[test]
fn stop_law_is_the_progressive_closed_form() {
    let c = law(true, true);
    assert_eq!(c.stop_force(0.02), 0.0);
    assert_eq!(c.stop_force(-0.035), 0.0);
    let e: f64 = 0.005;
    let want = 2e5 * e * (1.0 + (e / 0.01).powi(2));
    assert!((c.stop_force(0.03 + e) - want).abs() < 1e-9);
    assert!((c.stop_force(-0.04 - e) + want).abs() < 1e-9);
    assert_eq!(c.contact_correction(-(MB + MU) * G - 10.0), 10.0);
    assert_eq!(c.contact_correction(-100.0), 0.0);
}

#[test]
fn bad_inputs_are_errors() {
    let qc = quarter_car();
    let c = law(true, true);
    let make = |corner: CornerLaw, h: f64, m: usize| {
        NonlinearVehicle::new(
            qc.a.as_ref(),
            qc.br.as_ref(),
            qc.bf.as_ref(),
            qc.c_out.as_ref(),
            qc.d_out.as_ref(),
            qc.c_fb.as_ref(),
            vec![],
            [corner; 4],
            h,
            m,
        )
    };
    assert!(matches!(make(c, 0.0, 1), Err(VehicleError::NonPositiveStep(_))));
    assert!(matches!(make(c, 1e-3, 0), Err(VehicleError::Substeps(0))));
    let bad = CornerLaw {
        tyre_n_per_m: -1.0,
        ..c
    };
    assert!(matches!(make(bad, 1e-3, 1), Err(VehicleError::Corner { .. })));
    let bad = CornerLaw {
        bump_travel_m: f64::NAN,
        ..c
    };
    assert!(matches!(make(bad, 1e-3, 1), Err(VehicleError::Corner { .. })));
    let v = make(c, 1e-3, 1).unwrap();
    let u = Mat::<f64>::zeros(7, 10);
    assert!(matches!(v.run(u.as_ref(), None), Err(VehicleError::Shape(_))));
    let mut u = Mat::<f64>::zeros(8, 10);
    u[(2, 3)] = f64::NAN;
    assert!(matches!(v.run(u.as_ref(), None), Err(VehicleError::NonFinite { .. })));
    let u = Mat::<f64>::zeros(8, 10);
    assert!(matches!(
        v.run(u.as_ref(), Some(&[0.0; 3])),
        Err(VehicleError::Shape(_))
    ));
}

#[test]
fn an_external_force_after_the_road_settles_to_its_static_deflection() {
    // a ninth input: a constant downward force F on the body; the body
    // sinks by F (1/k_s + 1/k_t) and the tyre carries the static load + F
    let qc = quarter_car();
    let f = 500.0;
    let mut br = Mat::<f64>::zeros(4, 9);
    for i in 0..4 {
        for j in 0..8 {
            br[(i, j)] = qc.br[(i, j)];
        }
    }
    br[(2, 8)] = -1.0 / MB;
    let n = 20000;
    let u = Mat::from_fn(9, n, |i, _| if i == 8 { f } else { 0.0 });
    let idle = CornerLaw {
        preload_n: 0.0,
        unilateral: false,
        ..law(true, true)
    };
    let v = NonlinearVehicle::new(
        qc.a.as_ref(),
        br.as_ref(),
        qc.bf.as_ref(),
        qc.c_out.as_ref(),
        qc.d_out.as_ref(),
        qc.c_fb.as_ref(),
        vec![0, 1],
        [law(true, true), idle, idle, idle],
        1e-3,
        1,
    )
    .unwrap();
    let r = v.run(u.as_ref(), None).unwrap();
    let zb = r.states[n - 1];
    let want = -f * (1.0 / KS + 1.0 / KT);
    assert!((zb - want).abs() < 1e-6 * want.abs(), "{zb} vs {want}");
    assert!((r.forces[n - 1] - ((MB + MU) * G + f)).abs() < 1e-6 * f);
    // the road alone (8 rows) is refused by a 9-input vehicle, and 7 columns by any
    assert!(v.run(Mat::<f64>::zeros(8, 10).as_ref(), None).is_err());
    let b7 = Mat::<f64>::zeros(4, 7);
    assert!(NonlinearVehicle::new(
        qc.a.as_ref(),
        b7.as_ref(),
        qc.bf.as_ref(),
        qc.c_out.as_ref(),
        qc.d_out.as_ref(),
        qc.c_fb.as_ref(),
        vec![0],
        [law(true, true), idle, idle, idle],
        1e-3,
        1,
    )
    .is_err());
}

/// The largest difference between two runs' outputs, states and forces,
/// relative to each array's peak.
fn relative_difference(a: &Response, b: &Response) -> f64 {
    let rel = |x: &[f64], y: &[f64]| {
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max) / peak
    };
    rel(&a.outputs, &b.outputs)
        .max(rel(&a.states, &b.states))
        .max(rel(&a.forces, &b.forces))
}

#[test]
fn the_complex_modal_stepping_is_the_full_recursion() {
    // contact lost, stops engaged, substeps, a start state: the modal
    // stepping and the full matrices take the same steps (to rounding)
    let qc = quarter_car();
    let fs = 1000.0;
    let x0 = [0.002, -0.001, 0.05, 0.0];
    for (u, stops, m, start) in [
        (bump(0.04, 0.3, fs, 3000), false, 1, None),
        (bump(0.08, 0.6, fs, 3000), true, 4, None),
        (bump(0.005, 0.5, fs, 2500), true, 2, Some(&x0[..])),
        (bump(0.04, 0.3, fs, 1500), true, 1, Some(&x0[..])), // 1500: a partial last chunk
    ] {
        let v = vehicle(&qc, law(true, stops), 1.0 / fs, m);
        assert_eq!(v.method(), "complex-modal");
        assert!(v.condition() < 1e3, "{}", v.condition());
        let modal = v.run(u.as_ref(), start).unwrap();
        let full = v.full().unwrap().run(u.as_ref(), start).unwrap();
        assert!(
            modal.forces[..u.ncols()].contains(&0.0) || stops,
            "the wheel leaves the road"
        );
        assert_eq!(modal.max_iterations, full.max_iterations);
        let d = relative_difference(&modal, &full);
        // the corner forces converge to 1e-13 of the static load, so two
        // exact recursions agree to about that, not to the last bit (seen:
        // 2e-12 with contact loss, 1e-10 with a stop engaged deeply)
        assert!(d < 1e-9, "modal against full: {d:e}");
    }
}

#[test]
fn a_defective_system_is_stepped_with_the_full_matrices() {
    // no suspension: the body is free (a double zero eigenvalue, no basis of
    // eigenvectors), so the vehicle falls back to the full matrices
    let mut qc = quarter_car();
    for (i, j) in [(2, 0), (2, 1), (2, 2), (2, 3)] {
        qc.a[(i, j)] = 0.0;
    }
    qc.a[(3, 0)] = 0.0;
    qc.a[(3, 2)] = 0.0;
    qc.a[(3, 1)] = -KT / MU;
    qc.a[(3, 3)] = -CT / MU;
    let v = vehicle(&qc, law(true, false), 1e-3, 1);
    assert_eq!(v.method(), "full");
    assert!(v.condition().is_infinite());
    let r = v.run(bump(0.01, 0.3, 1000.0, 500).as_ref(), None).unwrap();
    assert!(r.states.iter().all(|s| s.is_finite()));
}

#[test]
fn every_simd_copy_of_the_modal_stepping_gives_the_same_bits() {
    let qc = quarter_car();
    let fs = 1000.0;
    let x0 = [0.002, -0.001, 0.05, 0.0];
    let v = vehicle(&qc, law(true, true), 1.0 / fs, 2);
    assert_eq!(v.method(), "complex-modal");
    let u = bump(0.08, 0.6, fs, 2100);
    let portable = v
        .run_with(crate::simd::Simd::Portable, u.as_ref(), Some(&x0[..]))
        .unwrap();
    for simd in crate::simd::copies_to_test("the vehicle's modal stepping") {
        let r = v.run_with(simd, u.as_ref(), Some(&x0[..])).unwrap();
        assert_eq!(r.outputs, portable.outputs, "{simd}");
        assert_eq!(r.states, portable.states, "{simd}");
        assert_eq!(r.forces, portable.forces, "{simd}");
    }
}
