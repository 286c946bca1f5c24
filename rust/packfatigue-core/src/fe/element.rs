//! The beam element: local stiffness and mass (Euler-Bernoulli or
//! Timoshenko), its frame, the rotation to global axes, and the checks of
//! its properties.

use super::error::FeError;
use super::Beam;

pub(super) fn finite(what: impl FnOnce() -> String, vals: &[f64]) -> Result<(), FeError> {
    if vals.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(FeError::NonFinite { what: what() })
    }
}

pub(super) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(super) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(super) fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
pub(super) fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Local 12 x 12 stiffness and mass of a beam (row-major) and its direction
/// cosines (rows: local x, y, z in global axes).
pub fn beam_local(bm: &Beam, length: f64, lumped: bool) -> ([f64; 144], [f64; 144]) {
    let l = length;
    let mut k = [0.0; 144];
    let mut m = [0.0; 144];
    let put = |mat: &mut [f64; 144], idx: &[usize], sub: &[f64]| {
        let n = idx.len();
        for (a, &i) in idx.iter().enumerate() {
            for (b, &j) in idx.iter().enumerate() {
                mat[i * 12 + j] += sub[a * n + b];
            }
        }
    };
    // axial and torsion
    let ka = bm.e * bm.area / l;
    put(&mut k, &[0, 6], &[ka, -ka, -ka, ka]);
    let kt = bm.g * bm.j / l;
    put(&mut k, &[3, 9], &[kt, -kt, -kt, kt]);
    // bending: plane x-y (v, rz) uses Iz and shear area y; plane x-z (w, ry) uses Iy
    let phi = |i: f64, a_s: f64| {
        if a_s > 0.0 {
            12.0 * bm.e * i / (bm.g * a_s * l * l)
        } else {
            0.0
        }
    };
    for (plane, (i, a_s)) in [(bm.iz, bm.shear_area_y), (bm.iy, bm.shear_area_z)]
        .into_iter()
        .enumerate()
    {
        let f = phi(i, a_s);
        let c = bm.e * i / ((1.0 + f) * l * l * l);
        let s = if plane == 0 { 1.0 } else { -1.0 };
        let idx: [usize; 4] = if plane == 0 { [1, 5, 7, 11] } else { [2, 4, 8, 10] };
        let l2 = l * l;
        let kb = [
            12.0,
            s * 6.0 * l,
            -12.0,
            s * 6.0 * l,
            s * 6.0 * l,
            (4.0 + f) * l2,
            -s * 6.0 * l,
            (2.0 - f) * l2,
            -12.0,
            -s * 6.0 * l,
            12.0,
            -s * 6.0 * l,
            s * 6.0 * l,
            (2.0 - f) * l2,
            -s * 6.0 * l,
            (4.0 + f) * l2,
        ]
        .map(|v| v * c);
        put(&mut k, &idx, &kb);
        if !lumped {
            let mu = (bm.density * bm.area + bm.nsm) * l / ((1.0 + f) * (1.0 + f));
            let a = 13.0 / 35.0 + 7.0 * f / 10.0 + f * f / 3.0;
            let b = (11.0 / 210.0 + 11.0 * f / 120.0 + f * f / 24.0) * l;
            let cc = 9.0 / 70.0 + 3.0 * f / 10.0 + f * f / 6.0;
            let d = (13.0 / 420.0 + 3.0 * f / 40.0 + f * f / 24.0) * l;
            let e = (1.0 / 105.0 + f / 60.0 + f * f / 120.0) * l2;
            let g = (1.0 / 140.0 + f / 60.0 + f * f / 120.0) * l2;
            let (b, d) = (s * b, s * d);
            let mb = [a, b, cc, -d, b, e, d, -g, cc, d, a, -b, -d, -g, -b, e].map(|v| v * mu);
            put(&mut m, &idx, &mb);
        }
    }
    let mt = (bm.density * bm.area + bm.nsm) * l;
    let it = if bm.torsion_mass {
        bm.density * (bm.iy + bm.iz) * l
    } else {
        0.0
    };
    if lumped {
        for i in [0, 1, 2, 6, 7, 8] {
            m[i * 12 + i] = mt / 2.0;
        }
        m[3 * 12 + 3] = it / 2.0;
        m[9 * 12 + 9] = it / 2.0;
    } else {
        put(&mut m, &[0, 6], &[mt / 3.0, mt / 6.0, mt / 6.0, mt / 3.0]);
        put(&mut m, &[3, 9], &[it / 3.0, it / 6.0, it / 6.0, it / 3.0]);
    }
    (k, m)
}

/// Rotate a local 12 x 12 matrix to global axes: T^T A T, T = diag(L, L, L, L).
pub(super) fn to_global(a: &[f64; 144], lam: &[[f64; 3]; 3]) -> [f64; 144] {
    let mut t = [0.0; 144];
    for blk in 0..4 {
        for r in 0..3 {
            for c in 0..3 {
                t[(3 * blk + r) * 12 + 3 * blk + c] = lam[r][c];
            }
        }
    }
    // tmp = A T
    let mut tmp = [0.0; 144];
    for i in 0..12 {
        for j in 0..12 {
            let mut s = 0.0;
            for q in 0..12 {
                s += a[i * 12 + q] * t[q * 12 + j];
            }
            tmp[i * 12 + j] = s;
        }
    }
    let mut out = [0.0; 144];
    for i in 0..12 {
        for j in 0..12 {
            let mut s = 0.0;
            for q in 0..12 {
                s += t[q * 12 + i] * tmp[q * 12 + j];
            }
            out[i * 12 + j] = s;
        }
    }
    out
}

/// Direction cosines of a beam (rows: local x, y, z) and its length.
pub fn beam_frame(bm: &Beam, xa: [f64; 3], xb: [f64; 3], node_b: i64) -> Result<([[f64; 3]; 3], f64), FeError> {
    let d = sub(xb, xa);
    let l = norm(d);
    if l <= 1e-12 * (1.0 + norm(xa).max(norm(xb))) {
        return Err(FeError::ZeroLength {
            element: bm.id,
            node: node_b,
        });
    }
    let ex = scale(d, 1.0 / l);
    let v = bm.orientation;
    let z = cross(ex, v);
    let nz = norm(z);
    if nz <= 1e-8 * norm(v) || norm(v) == 0.0 {
        return Err(FeError::BadOrientation { element: bm.id });
    }
    let ez = scale(z, 1.0 / nz);
    let ey = cross(ez, ex);
    Ok(([ex, ey, ez], l))
}

pub(super) fn check_beam(bm: &Beam) -> Result<(), FeError> {
    finite(
        || format!("beam {}: a section, material or orientation value", bm.id),
        &[
            bm.area,
            bm.iy,
            bm.iz,
            bm.j,
            bm.shear_area_y,
            bm.shear_area_z,
            bm.e,
            bm.g,
            bm.density,
            bm.nsm,
            bm.orientation[0],
            bm.orientation[1],
            bm.orientation[2],
        ],
    )?;
    // Iy, Iz or J may be 0 (no stiffness in that plane or in torsion, as a
    // Nastran PBAR with a blank I2 or J), never negative
    for (property, value) in [("Iy", bm.iy), ("Iz", bm.iz), ("the torsion constant J", bm.j)] {
        if value < 0.0 {
            return Err(FeError::Negative {
                what: format!("{property} of beam {}", bm.id),
                value,
            });
        }
    }
    for (property, value) in [
        ("the area A", bm.area),
        ("Young's modulus E", bm.e),
        ("the shear modulus G", bm.g),
    ] {
        if value <= 0.0 {
            return Err(FeError::NonPositive {
                element: bm.id,
                property,
                value,
            });
        }
    }
    for (what, v) in [
        ("density", bm.density),
        ("shear area y", bm.shear_area_y),
        ("shear area z", bm.shear_area_z),
        ("non-structural mass", bm.nsm),
    ] {
        if v < 0.0 {
            return Err(FeError::Negative {
                what: format!("beam {}: {what}", bm.id),
                value: v,
            });
        }
    }
    Ok(())
}
