//! The oblique plane wave in a periodic 2D box (`scene::PlaneWave2d`): its phase speed
//! against the lattice analysis, its error against the one that phase speed predicts,
//! and the convergence of the error with dx, at 40 and 80 particles per wavelength.

use sph_acoustics::scene::PlaneWave2d;

fn wave(dx: f64) -> PlaneWave2d {
    PlaneWave2d {
        dx,
        ..PlaneWave2d::default()
    }
}

/// The RMS error over `pA` of a sine that lags by `delta` radians: `sqrt 2 |sin(delta/2)|`.
fn phase_error_rms(delta: f64) -> f64 {
    2.0_f64.sqrt() * (0.5 * delta).sin().abs()
}

#[test]
fn phase_speed_matches_lattice_analysis_and_error_is_the_phase_lag() {
    let mut errors = Vec::new();
    for (dx, phase_tol) in [(0.025, 5e-4), (0.0125, 5e-5)] {
        let o = wave(dx).run::<f64>().unwrap();
        let line = format!(
            "dx {dx}: rel_err {} phase_speed_ratio {} predicted {} amplitude {}",
            o.rel_err, o.phase_speed_ratio, o.predicted_ratio, o.amplitude_ratio
        );
        // The simulated phase speed is the lattice analysis's (measured: 1.5e-4 and
        // 1.2e-5 apart); both are below c0 (the kernel's smoothing slows the wave).
        assert!(
            (o.phase_speed_ratio - o.predicted_ratio).abs() < phase_tol,
            "{line}"
        );
        assert!(
            o.predicted_ratio < 1.0 && o.predicted_ratio > 0.98,
            "{line}"
        );
        // The leap-frog keeps the amplitude.
        assert!((o.amplitude_ratio - 1.0).abs() < 2e-3, "{line}");
        // The error is the phase lag the lattice analysis predicts after `periods`.
        let omega_t = 2.0 * std::f64::consts::PI * wave(dx).periods;
        let predicted = phase_error_rms(omega_t * (1.0 - o.predicted_ratio));
        assert!(
            (o.rel_err / predicted - 1.0).abs() < 0.05,
            "{line} vs {predicted}"
        );
        errors.push(o.rel_err);
    }
    // Coarse bound (measured 0.170 at 40 per wavelength) and convergence (measured
    // 0.170 -> 0.0511, order 1.7: second-order smoothing error plus the lattice error).
    assert!(errors[0] < 0.18, "{errors:?}");
    let order = (errors[0] / errors[1]).log2();
    assert!(order > 1.3 && order < 2.2, "order {order}");
}

#[test]
fn single_precision_agrees() {
    let a = wave(0.025).run::<f64>().unwrap();
    let b = wave(0.025).run::<f32>().unwrap();
    assert!((a.phase_speed_ratio - b.phase_speed_ratio).abs() < 1e-4);
    assert!((a.rel_err - b.rel_err).abs() < 1e-3 * a.rel_err.max(1.0));
}

#[test]
fn bad_parameters_are_errors() {
    for bad in [
        PlaneWave2d {
            dx: 0.0,
            ..wave(0.025)
        },
        PlaneWave2d {
            dx: 0.3,
            ..wave(0.025)
        },
        PlaneWave2d {
            angle_deg: -1.0,
            ..wave(0.025)
        },
        PlaneWave2d {
            angle_deg: 91.0,
            ..wave(0.025)
        },
        PlaneWave2d {
            periods: 0.0,
            ..wave(0.025)
        },
        PlaneWave2d {
            courant: f64::NAN,
            ..wave(0.025)
        },
    ] {
        assert!(bad.run::<f64>().is_err(), "{bad:?}");
    }
}

/// The fourth-order scheme (the lattice-tuned cubic spline at h/dx 1.3, the corrected
/// gradient with its adjoint divergence, c0 dt / dx = 0.5) at 20 points per wavelength:
/// the phase speed is the lattice analysis's and within 0.2% of c0, the amplitude is
/// kept, and the error is below 2% (measured 0.0106; standard SPH at h/dx 2: 0.643).
/// Off the lattice the adjoint divergence carries the zeroth-moment error of the
/// disordered neighbourhoods: a jitter of 1% of dx raises the error tenfold.
#[test]
fn fourth_order_scheme_at_20_points_per_wavelength() {
    use sph_acoustics::{CubicSpline, LatticeTuned, Operators};
    let wave = PlaneWave2d {
        dx: 0.05,
        h_ratio: 1.3,
        courant: 0.5 / 1.3,
        operators: Operators::AdjointCorrected,
        ..PlaneWave2d::default()
    };
    let kernel = LatticeTuned::new(CubicSpline, 1.3).unwrap();
    let o = wave.run_with::<f64, _>(kernel).unwrap();
    assert!(
        (o.phase_speed_ratio - o.predicted_ratio).abs() < 1e-5,
        "{}",
        o.phase_speed_ratio
    );
    assert!(
        (o.phase_speed_ratio - 1.0).abs() < 2e-3,
        "{}",
        o.phase_speed_ratio
    );
    assert!(
        (o.amplitude_ratio - 1.0).abs() < 1e-4,
        "{}",
        o.amplitude_ratio
    );
    assert!(o.rel_err < 0.02, "{}", o.rel_err);
    let jittered = PlaneWave2d {
        jitter: 0.01,
        ..wave
    }
    .run_with::<f64, _>(kernel)
    .unwrap();
    assert!(
        jittered.rel_err > 5.0 * o.rel_err,
        "{} {}",
        jittered.rel_err,
        o.rel_err
    );
    assert!(o.warnings.is_empty(), "{:?}", o.warnings);
    // The library says so: the disorder is above its threshold.
    assert!(
        matches!(
            jittered.warnings.as_slice(),
            [sph_acoustics::stability::Warning::Disordered { .. }]
        ),
        "{:?}",
        jittered.warnings
    );
}
