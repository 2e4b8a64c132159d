//! Moving sources and boundaries: the Doppler shifts of a moving source and a moving
//! wall, a piston's radiated amplitude, the disorder warning of moving particles, and
//! the typed errors of the motion models.

use sph_acoustics::lattice::Region;
use sph_acoustics::scene::{MovingReflector1d, MovingSource1d, MovingSource2d, Piston1d};
use sph_acoustics::stability::Warning;
use sph_acoustics::*;

/// Ahead of and behind a source at Mach 0.5 and 0.05 the frequencies are within 1% of
/// `f / (1 -+ M)`, and within 1e-5 of what the scheme's own dispersion relation gives:
/// the fit resolves far better than 0.1%, and the rest is the bulk phase speed.
#[test]
fn a_moving_source_is_doppler_shifted() {
    for mach in [0.5, 0.05] {
        let out = MovingSource1d {
            mach,
            periods: 10.0,
            ..MovingSource1d::default()
        }
        .run::<f64>()
        .unwrap();
        for (measured, exact, predicted) in [
            (out.f_ahead, out.f_ahead_exact, out.f_ahead_predicted),
            (out.f_behind, out.f_behind_exact, out.f_behind_predicted),
        ] {
            assert!(
                (measured / exact - 1.0).abs() < 1e-2,
                "Mach {mach}: {measured} against {exact}"
            );
            assert!(
                (measured / predicted - 1.0).abs() < 1e-5,
                "Mach {mach}: {measured} against the scheme's {predicted}"
            );
        }
        assert!(out.f_ahead > out.f_behind);
        // The amplitude ratio (1 + M) / (1 - M), with the source's form factors.
        assert!(
            (out.amplitude_ratio / out.amplitude_ratio_exact - 1.0).abs() < 2e-2,
            "{} against {}",
            out.amplitude_ratio,
            out.amplitude_ratio_exact
        );
    }
}

/// In 2D, with the fourth-order scheme (the tuned cubic spline at h/dx 1.3 and the
/// adjoint corrected operators) at 30 particles per wavelength, the frequencies on the
/// path ahead of and behind a source at Mach 0.5 are within 1% of `f / (1 -+ M)`.
#[test]
fn a_source_moving_through_a_plane_is_doppler_shifted() {
    let scene = MovingSource2d {
        ppw: 30.0,
        periods: 6.0,
        ..MovingSource2d::default()
    };
    let kernel = LatticeTuned::new(CubicSpline, scene.h_ratio).unwrap();
    let out = scene.run_with::<f64, _>(kernel).unwrap();
    for (measured, exact) in [
        (out.f_ahead, out.f_ahead_exact),
        (out.f_behind, out.f_behind_exact),
    ] {
        assert!(
            (measured / exact - 1.0).abs() < 1e-2,
            "{measured} against {exact}"
        );
    }
}

/// A rigid wall approaching at Mach 0.5 and one receding at Mach 0.2 reflect at
/// `f (1 + M) / (1 - M)` within 1%, and at the scheme's predicted frequency within
/// 1e-4; an approaching wall reflects the full amplitude.
#[test]
fn a_moving_wall_reflects_doppler_shifted() {
    for (mach, periods) in [(0.5, 20.0), (-0.2, 6.0)] {
        let out = MovingReflector1d {
            mach,
            periods,
            ..MovingReflector1d::default()
        }
        .run::<f64>()
        .unwrap();
        assert!(
            (out.f_reflected / out.f_reflected_exact - 1.0).abs() < 1e-2,
            "Mach {mach}: {} against {}",
            out.f_reflected,
            out.f_reflected_exact
        );
        assert!(
            (out.f_reflected / out.f_reflected_predicted - 1.0).abs() < 1e-4,
            "Mach {mach}: {} against the scheme's {}",
            out.f_reflected,
            out.f_reflected_predicted
        );
        if mach > 0.0 {
            assert!(
                (out.amplitude_ratio - 1.0).abs() < 2e-2,
                "{}",
                out.amplitude_ratio
            );
        }
    }
}

/// At small amplitude the piston radiates `rho0 c0 u_max` within 1% with moving and
/// with fixed particles; at 0.05 dx the moving particles pair up and the simulation
/// says so, while fixed ones stay within 1% to 0.2 dx.
#[test]
fn a_piston_radiates_rho0_c0_u() {
    for moving in [true, false] {
        let out = Piston1d {
            moving,
            periods: 6.0,
            ..Piston1d::default()
        }
        .run::<f64>()
        .unwrap();
        assert!(
            (out.p_measured / out.p_exact - 1.0).abs() < 1e-2,
            "moving {moving}: {} against {}",
            out.p_measured,
            out.p_exact
        );
        assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    }
    let dx = Piston1d::default().dx;
    let paired = Piston1d {
        amplitude_m: 0.05 * dx,
        ..Piston1d::default()
    }
    .run::<f64>()
    .unwrap();
    assert!(
        paired
            .warnings
            .iter()
            .any(|w| matches!(w, Warning::Displaced { .. })),
        "disorder {} without a warning",
        paired.disorder
    );
    let fixed = Piston1d {
        amplitude_m: 0.2 * dx,
        moving: false,
        ..Piston1d::default()
    }
    .run::<f64>()
    .unwrap();
    assert!(
        (fixed.p_measured / fixed.p_exact - 1.0).abs() < 2e-2,
        "{}",
        fixed.p_measured / fixed.p_exact
    );
    assert_eq!(fixed.disorder, 0.0);
}

/// The frequency fit recovers a tone in noise: a sine of 5% rms noise over 20 periods
/// to 1e-4, and refuses what it cannot fit.
#[test]
fn the_tone_fit_resolves_a_tenth_of_a_percent() {
    // A deterministic noise: a sum of incommensurate high tones, 5% rms.
    let times: Vec<f64> = (0..4000).map(|i| i as f64 * 5e-5).collect();
    let values: Vec<f64> = times
        .iter()
        .map(|&t| {
            let tau = 2.0 * std::f64::consts::PI * t;
            (tau * 100.0 + 0.3).sin()
                + 0.05 * ((tau * 2731.0).sin() + (tau * 4127.3).cos() + (tau * 1733.9).sin())
        })
        .collect();
    let fit = fit_tone(&times, &values, 30.0, 300.0).unwrap();
    assert!(
        (fit.frequency / 100.0 - 1.0).abs() < 1e-4,
        "{}",
        fit.frequency
    );
    assert!((fit.amplitude - 1.0).abs() < 1e-2, "{}", fit.amplitude);
    assert!(
        fit.residual > 0.05 && fit.residual < 0.15,
        "{}",
        fit.residual
    );
    // Too short a window, too few samples, a bad range, non-finite data.
    assert!(fit_tone(&times[..100], &values[..100], 30.0, 300.0).is_err());
    assert!(fit_tone(&times, &values, 30.0, 1e5).is_err());
    assert!(fit_tone(&times, &values, 300.0, 30.0).is_err());
    let mut bad = values.clone();
    bad[7] = f64::NAN;
    assert!(fit_tone(&times, &bad, 30.0, 300.0).is_err());
}

/// A wall translating at speed 0 gives the rates of a wall at rest (the fade weights
/// are 1 on a lattice whose wall lies midway between two planes), and a piston's
/// images carry its velocity.
#[test]
fn moving_walls_reduce_to_walls_at_rest() {
    let dx = 0.01;
    let n = 40;
    let x: Vec<[f64; 1]> = (0..n).map(|i| [(i as f64 + 0.5) * dx]).collect();
    let mut particles = Particles::at_rest(x, 1.2 * dx, vec![Role::Fluid; n]).unwrap();
    {
        let fields = particles.fields_mut();
        for (i, (d, u)) in fields.drho.iter_mut().zip(fields.u.iter_mut()).enumerate() {
            *d = 1e-4 * (0.3 * i as f64).sin();
            u[0] = 1e-2 * (0.7 * i as f64).cos();
        }
    }
    let linear = LinearAcoustics::new(1.2, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let h = 2.0 * dx;
    let mut neighbors = NeighborList::new();
    AllPairs.find(particles.x(), 2.0 * h, &mut neighbors);
    let rest = MirrorWalls::new(linear, vec![Wall::rigid([0.0], [1.0]).unwrap()]);
    let still = Wall::rigid([0.0], [1.0])
        .unwrap()
        .with_motion(WallMotion::Translating { speed: 0.0 }, dx)
        .unwrap();
    let mut moving = MirrorWalls::new(linear, vec![still]);
    moving.set_time(Some(1e-3));
    let a = evaluate_rates(&rest, &CubicSpline, h, &particles, &neighbors);
    let b = evaluate_rates(&moving, &CubicSpline, h, &particles, &neighbors);
    for i in 0..n {
        approx::assert_relative_eq!(a.0[i], b.0[i], max_relative = 1e-12, epsilon = 1e-18);
        approx::assert_relative_eq!(a.1[i][0], b.1[i][0], max_relative = 1e-12, epsilon = 1e-18);
    }
    // A piston moving at 2 m/s at this instant (displaced by 2e-5 m): fluid at rest next
    // to it is compressed.
    let tone = RampedTone::new(2.0, 1e5, 0.0).unwrap();
    let piston = Wall::rigid([0.0], [1.0])
        .unwrap()
        .with_motion(WallMotion::Piston { velocity: tone }, dx)
        .unwrap();
    let (_, v) = piston.displacement_and_velocity(std::f64::consts::FRAC_PI_2 / 1e5);
    assert!((v - 2.0).abs() < 1e-12);
    let mut pushing = MirrorWalls::new(linear, vec![piston]);
    pushing.set_time(Some(std::f64::consts::FRAC_PI_2 / 1e5));
    let rest_state =
        Particles::at_rest(particles.x().to_vec(), 1.2 * dx, vec![Role::Fluid; n]).unwrap();
    let (drho_rate, _, _) = evaluate_rates(&pushing, &CubicSpline, h, &rest_state, &neighbors);
    assert!(drho_rate[0] > 0.0, "{}", drho_rate[0]);
    assert_eq!(drho_rate[n - 1], 0.0);
}

/// The typed errors: a source or a wall at Mach 1, a path that leaves the fluid, a
/// piston on a soft wall, a piston too large for fixed particles.
#[test]
fn bad_motion_is_refused() {
    let linear = LinearAcoustics::new(1.2, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let tone = RampedTone::new(1.0, 2000.0, 0.0).unwrap();
    let err = MovingMonopole::new(
        linear,
        tone,
        SourcePath::new([0.0], [340.0], 1.0).unwrap(),
        0.1,
        340.0,
    )
    .unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "mach", .. }),
        "{err}"
    );
    // A path from 0.5 m at 34 m/s for 1 s ends at 34.5 m, outside a 1 m line.
    let source = MovingMonopole::new(
        linear,
        tone,
        SourcePath::new([0.5], [34.0], 1.0).unwrap(),
        0.05,
        340.0,
    )
    .unwrap();
    let dx = 0.01;
    let parts = LatticeScene::new(Region::cuboid([0.0], [1.0]).unwrap(), dx, 1.2)
        .unwrap()
        .parts(source)
        .unwrap();
    let err = parts
        .into_builder(NoSource, 2.0 * dx, 1e-5)
        .unwrap()
        .build()
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "source path",
                ..
            }
        ),
        "{err}"
    );
    let soft = Wall::soft([0.0], [1.0]).unwrap();
    assert!(soft
        .with_motion(WallMotion::Piston { velocity: tone }, dx)
        .is_err());
    assert!(Wall::rigid([0.0], [1.0])
        .unwrap()
        .with_motion(WallMotion::Translating { speed: f64::NAN }, dx)
        .is_err());
    // A moving mirror over moving particles, and a moving wall over the corrected
    // operators' per-particle matrices.
    let mirror = Wall::rigid([0.0], [1.0])
        .unwrap()
        .with_motion(WallMotion::Translating { speed: 10.0 }, dx)
        .unwrap();
    let scene = || {
        LatticeScene::new(Region::cuboid([0.0], [1.0]).unwrap(), dx, 1.2)
            .unwrap()
            .wall(mirror)
    };
    let moving_particles = LinearAcoustics::new(1.2, 340.0).unwrap();
    let err = scene()
        .parts(moving_particles)
        .unwrap()
        .into_builder(NoSource, 2.0 * dx, 1e-5)
        .unwrap()
        .build()
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "wall motion",
                ..
            }
        ),
        "{err}"
    );
    let corrected = AdjointCorrectedAcoustics::new(1.2, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let err = scene()
        .parts(corrected)
        .unwrap()
        .into_builder(NoSource, 2.0 * dx, 1e-5)
        .unwrap()
        .build()
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "wall motion",
                ..
            }
        ),
        "{err}"
    );
    for mach in [1.0, -1.5, f64::NAN] {
        let err = MovingReflector1d {
            mach,
            ..MovingReflector1d::default()
        }
        .run::<f64>()
        .unwrap_err();
        assert!(
            matches!(err, Error::InvalidParameter { name: "mach", .. }),
            "{err}"
        );
        let err = MovingSource1d {
            mach,
            ..MovingSource1d::default()
        }
        .run::<f64>()
        .unwrap_err();
        assert!(
            matches!(err, Error::InvalidParameter { name: "mach", .. }),
            "{err}"
        );
    }
    // A resolution at which the scheme has no Doppler-shifted wave: refused before the
    // run, not returned as a 38% error.
    let err = MovingReflector1d {
        mach: 0.5,
        ppw: 40.0,
        ..MovingReflector1d::default()
    }
    .run::<f64>()
    .unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "ppw", .. }),
        "{err}"
    );
    let err = Piston1d {
        amplitude_m: 1e-308,
        ..Piston1d::default()
    }
    .run::<f64>()
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "amplitude_m",
                ..
            }
        ),
        "{err}"
    );
    let dx = Piston1d::default().dx;
    let err = Piston1d {
        amplitude_m: 0.3 * dx,
        moving: false,
        ..Piston1d::default()
    }
    .run::<f64>()
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "amplitude_m",
                ..
            }
        ),
        "{err}"
    );
}

/// The source is off in the stability estimate: the builder's limit is the same with
/// and without it.
#[test]
fn the_stability_estimate_does_not_see_the_forcing() {
    let dx = 0.01;
    let linear = LinearAcoustics::new(1.2, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let tone = RampedTone::new(1e3, 2000.0, 0.0).unwrap();
    let scene = || LatticeScene::new(Region::cuboid([0.0], [1.0]).unwrap(), dx, 1.2).unwrap();
    let source = MovingMonopole::new(
        linear,
        tone,
        SourcePath::new([0.5], [34.0], 0.005).unwrap(),
        0.05,
        340.0,
    )
    .unwrap();
    let limit = |sim: Option<StabilityLimit>| sim.map(|l| l.dt_max).unwrap();
    let with = scene()
        .parts(source)
        .unwrap()
        .into_builder(NoSource, 2.0 * dx, 1e-5)
        .unwrap()
        .build()
        .unwrap();
    let without = scene()
        .parts(linear)
        .unwrap()
        .into_builder(NoSource, 2.0 * dx, 1e-5)
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(
        limit(with.stability_limit()),
        limit(without.stability_limit())
    );
}
