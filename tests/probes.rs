//! Probes: Shepard interpolation is exact for constants and accurate for linear fields;
//! recorded series line up with the sample times.

use sph_acoustics::*;

fn noise(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn lattice_1d(n: usize, dx: f64) -> Particles<f64, 1> {
    let x = (0..n).map(|i| [(i as f64 + 0.5) * dx]).collect();
    Particles::at_rest(x, dx, vec![Role::Fluid; n]).unwrap()
}

fn cloud_2d(per_side: usize, dx: f64) -> Particles<f64, 2> {
    let n = per_side * per_side;
    let x = (0..n)
        .map(|i| {
            [
                ((i % per_side) as f64 + 0.3 * noise(2 * i as u64)) * dx,
                ((i / per_side) as f64 + 0.3 * noise(2 * i as u64 + 1)) * dx,
            ]
        })
        .collect();
    let mass = (0..n)
        .map(|i| dx * dx * (1.0 + 0.2 * noise(7000 + i as u64)))
        .collect();
    Particles::new(
        x,
        vec![[0.0; 2]; n],
        vec![0.0; n],
        mass,
        vec![Role::Fluid; n],
    )
    .unwrap()
}

/// A constant is reproduced to round-off anywhere, also at the ends of the particles
/// and on an irregular 2D cloud with unequal masses.
#[test]
fn constant_fields_are_exact() {
    let dx = 0.01;
    let p = lattice_1d(100, dx);
    for k in 0..50 {
        let x = [-0.02 + 1.04 * (k as f64 + 0.5 * (1.0 + noise(k))) / 50.0];
        let v = probe::shepard(&CubicSpline, 3.25 * dx, &p, &x, |_| 3.7).unwrap();
        assert!((v - 3.7).abs() <= 1e-14 * 3.7, "{x:?}: {v}");
    }
    let q = cloud_2d(20, dx);
    for k in 0..50 {
        let x = [
            0.095 + 0.095 * noise(100 + k),
            0.095 + 0.095 * noise(200 + k),
        ];
        let v = probe::shepard(&CubicSpline, 1.3 * dx, &q, &x, |_| -2.5).unwrap();
        assert!((v + 2.5).abs() <= 1e-14 * 2.5, "{x:?}: {v}");
    }
}

/// A linear field on a uniform lattice, away from the ends: the Shepard sum is off
/// only by the kernel's first-moment lattice error, below 1e-3 dx times the gradient
/// at h/dx 3.25 (and exact at lattice points and midpoints, by symmetry). On a jittered
/// 2D cloud (jitter 0.3 dx, masses +-20%, h/dx 1.3) Shepard interpolation is only
/// first-order: the error is the offset of the weighted centroid from the probe, about
/// 0.2 dx times the gradient (measured); bound 0.3 dx.
#[test]
fn linear_fields_are_accurate() {
    let dx = 0.01;
    let p = lattice_1d(200, dx);
    let slope = 4.0;
    let mut worst = 0.0f64;
    for k in 0..200 {
        // Off the lattice points and midpoints (where symmetry makes it exact).
        let x = 0.5 + (k as f64 + 0.5 + 0.45 * noise(k)) / 200.0;
        let v = probe::shepard(&CubicSpline, 3.25 * dx, &p, &[x], |j| {
            1.0 + slope * p.x()[j][0]
        })
        .unwrap();
        worst = worst.max((v - (1.0 + slope * x)).abs());
    }
    assert!(worst < 1e-3 * slope * dx, "1D: {worst}");

    let q = cloud_2d(24, dx);
    let grad = [2.0, -3.0];
    let field = |x: &[f64; 2]| 0.5 + grad[0] * x[0] + grad[1] * x[1];
    let mut worst = 0.0f64;
    for k in 0..100 {
        let x = [0.12 + 0.05 * noise(300 + k), 0.12 + 0.05 * noise(400 + k)];
        let v = probe::shepard(&CubicSpline, 1.3 * dx, &q, &x, |j| field(&q.x()[j])).unwrap();
        worst = worst.max((v - field(&x)).abs());
    }
    let norm = (grad[0] * grad[0] + grad[1] * grad[1]).sqrt();
    assert!(worst < 0.3 * norm * dx, "2D: {worst}");
}

/// Probes record one value per probe and sample; a probe beyond every particle records
/// NaN; bad probe sets are errors.
#[test]
fn probes_record_series() {
    let dx = 0.01;
    let mut p = lattice_1d(100, dx);
    for (i, d) in p.fields_mut().drho.iter_mut().enumerate() {
        *d = 1e-6 * i as f64;
    }
    let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
    let h = 3.25 * dx;
    let mut probes = Probes::new(vec![[0.5], [5.0]]).unwrap();
    probes.record(&CubicSpline, h, &eq, 0.0, &p);
    probes.record(&CubicSpline, h, &eq, 1.0, &p);
    assert_eq!(probes.len(), 2);
    assert_eq!(probes.times(), &[0.0, 1.0]);
    let first: Vec<f64> = probes.series(0).collect();
    let expected = probe::shepard(&CubicSpline, h, &p, &[0.5], |j| {
        AcousticEquations::<f64, 1>::pressure(&eq, p.drho()[j])
    })
    .unwrap();
    assert_eq!(first, vec![expected, expected]);
    // p = c0^2 drho = c0^2 1e-6 (x / dx - 1/2), a linear field.
    let exact = 340.0f64.powi(2) * 1e-6 * (0.5 / dx - 0.5);
    assert!((expected - exact).abs() < 1e-9 * exact);
    assert!(probes.series(1).all(f64::is_nan));
    assert!(Probes::<f64, 1>::new(Vec::new()).is_err());
    assert!(Probes::<f64, 2>::new(vec![[0.0, f64::INFINITY]]).is_err());
}
