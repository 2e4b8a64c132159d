//! The point-source scenes (2D, 3D): the exact sources solve the acoustic equations,
//! and SPH reproduces the radiated field and its decay at a coarse resolution.

use sph_acoustics::scene::PointSource;
use sph_acoustics::*;

/// Central-difference check, in Cartesian form through the public `Source` interface, of
/// `d drho/dt = -rho0 div u` and `rho0 du/dt = -c0^2 grad drho` at points off the
/// axes, during the switch-on and after it. `scale` is the size of `d drho/dt`.
fn check_equations<const D: usize, S: Source<f64, D>>(source: &S, points: &[[f64; D]], t: &[f64]) {
    let (c0, rho0) = (340.0, 1.2);
    let omega = 2.0 * std::f64::consts::PI * 340.0;
    let (et, ex) = (1e-3 / omega, 1e-3 * c0 / omega);
    let mut checked = 0;
    for x in points {
        for &t in t {
            let at = |x: &[f64; D], t: f64| source.fields(x, t);
            let (d0, _) = at(x, t);
            let ddrho_dt = (at(x, t + et).0 - at(x, t - et).0) / (2.0 * et);
            let mut div = 0.0;
            let mut grad = [0.0; D];
            for k in 0..D {
                let (mut xp, mut xm) = (*x, *x);
                xp[k] += ex;
                xm[k] -= ex;
                let (dp, up) = at(&xp, t);
                let (dm, um) = at(&xm, t);
                div += (up[k] - um[k]) / (2.0 * ex);
                grad[k] = (dp - dm) / (2.0 * ex);
            }
            let scale = omega * (d0.abs() + at(x, t + 0.25 / 340.0).0.abs()).max(1e-12);
            assert!(
                (ddrho_dt + rho0 * div).abs() < 1e-4 * scale,
                "continuity at {x:?}, t {t}: {ddrho_dt} vs {}",
                -rho0 * div
            );
            let (up, um) = (at(x, t + et).1, at(x, t - et).1);
            for k in 0..D {
                let dudt = (up[k] - um[k]) / (2.0 * et);
                assert!(
                    (rho0 * dudt + c0 * c0 * grad[k]).abs() < 1e-4 * scale * c0,
                    "momentum at {x:?}, t {t}, axis {k}"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 20);
}

#[test]
fn spherical_wave_solves_the_acoustic_equations() {
    let case = PointSource::default();
    let wave = case.spherical_wave::<f64>().unwrap();
    let points = [
        [0.3, 0.1, -0.2],
        [0.7, -0.4, 0.5],
        [1.1, 0.9, 0.3],
        [-0.2, 1.5, 0.8],
    ];
    // During the ramp at every point (a half period), and well after it.
    let times: Vec<f64> = (1..8).map(|i| i as f64 * 0.7 / 340.0).collect();
    check_equations(&wave, &points, &times);
}

#[test]
fn cylindrical_wave_solves_the_acoustic_equations() {
    let case = PointSource::default();
    let wave = case
        .cylindrical_wave::<f64>()
        .unwrap()
        .with_panels_per_radian(8.0)
        .unwrap();
    let points = [[0.3, 0.1], [0.7, -0.4], [1.1, 0.9], [-0.2, 1.5]];
    let times: Vec<f64> = (1..8).map(|i| i as f64 * 0.7 / 340.0).collect();
    check_equations(&wave, &points, &times);
}

/// 2D at 20 and 40 particles per wavelength (h/dx 1.3): the error falls at about second
/// order (measured 0.220 -> 0.055, order 2.0), and at 40 particles per wavelength the decay
/// exponent and the peak amplitudes agree with the exact field (measured: -0.490 against
/// -0.494, amplitudes within 0.5%).
#[test]
fn point_source_2d() {
    let coarse = PointSource {
        dx: 0.05,
        ..PointSource::default()
    }
    .run_2d::<f64>()
    .unwrap();
    let fine = PointSource {
        dx: 0.025,
        ..PointSource::default()
    }
    .run_2d::<f64>()
    .unwrap();
    assert!(coarse.rel_err < 0.3, "{}", coarse.rel_err);
    assert!(fine.rel_err < 0.08, "{}", fine.rel_err);
    let order = (coarse.rel_err / fine.rel_err).log2();
    assert!(order > 1.5, "order {order}");
    assert!(
        (fine.decay_exact + 0.5).abs() < 0.02,
        "{}",
        fine.decay_exact
    );
    assert!(
        (fine.decay_measured - fine.decay_exact).abs() < 0.02,
        "{} vs {}",
        fine.decay_measured,
        fine.decay_exact
    );
    assert!(fine.amp_err < 0.02, "{}", fine.amp_err);
    assert!(fine.edge_p < 1e-3, "{}", fine.edge_p);
    // f32 runs the same scene to nearly the same numbers.
    let single = PointSource {
        dx: 0.05,
        ..PointSource::default()
    }
    .run_2d::<f32>()
    .unwrap();
    assert!((single.rel_err - coarse.rel_err).abs() < 1e-3 * coarse.rel_err.max(1.0));
}

/// 3D at 13 particles per wavelength (h/dx 1.3, 320 000 particles): coarse, the phase lags
/// (measured rel_err 0.463), yet the peak amplitude falls as 1/r within 0.1 in the exponent
/// (measured -0.929; the SPH peaks are up to 10% off, see docs/validation.md).
#[test]
fn point_source_3d() {
    let out = PointSource {
        dx: 0.075,
        ..PointSource::default()
    }
    .run_3d::<f64>()
    .unwrap();
    assert!((out.decay_exact + 1.0).abs() < 0.01, "{}", out.decay_exact);
    assert!(
        (out.decay_measured + 1.0).abs() < 0.1,
        "{}",
        out.decay_measured
    );
    assert!(out.rel_err < 0.6, "{}", out.rel_err);
    assert!(out.amp_err < 0.15, "{}", out.amp_err);
    assert!(out.edge_p < 0.02, "{}", out.edge_p);
}

/// The fourth-order scheme (lattice-tuned cubic spline at h/dx 1.3, adjoint corrected
/// operators, c0 dt / dx = 0.5) on the 2D point source at 20 points per wavelength:
/// measured rel_err 0.0141 and amp_err 6.1e-3 (standard SPH at 40 points per wavelength:
/// 0.055). Its driven shell is two supports deep, so that every driven partner of a fluid
/// particle has its full correction matrix; with one support it was 0.017 and 1.3e-2,
/// and the error stopped falling at 0.7%.
#[test]
fn point_source_2d_fourth_order() {
    let case = PointSource {
        dx: 0.05,
        h_ratio: 1.3,
        courant: 0.5 / 1.3,
        operators: Operators::AdjointCorrected,
        ..PointSource::default()
    };
    let kernel = LatticeTuned::new(CubicSpline, 1.3).unwrap();
    let out = case.run_2d_with::<f64, _>(kernel).unwrap();
    assert!(out.rel_err < 0.016, "{}", out.rel_err);
    assert!(out.amp_err < 0.01, "{}", out.amp_err);
    assert!((out.decay_measured - out.decay_exact).abs() < 0.01);
}
