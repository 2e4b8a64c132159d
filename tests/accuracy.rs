//! Dispersion and convergence of the smooth travelling wave (the `dispersion` and
//! `convergence` examples at a few resolutions), and of plane waves in 2D and 3D.

#[allow(dead_code)]
#[path = "../examples/common/wave_1d.rs"]
mod wave_1d;
#[allow(dead_code)]
#[path = "../examples/common/wave_nd.rs"]
mod wave_nd;

use sph_acoustics::*;
use wave_1d::{predicted_ratio, run_wave, WaveCase};

fn case(ppw: f64, h_ratio: f64) -> WaveCase {
    WaveCase {
        ppw,
        h_ratio,
        courant: 0.1,
        periods: 2.0,
        window: 4.0,
    }
}

fn standard() -> LinearAcoustics<f64> {
    LinearAcoustics::new(1.0, 1.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict)
}

fn corrected() -> CorrectedAcoustics<f64> {
    CorrectedAcoustics::new(1.0, 1.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict)
}

/// The simulated phase speed equals the lattice analysis (semi-discrete symbol plus the
/// leap-frog's `sin(w dt/2)` relation) to 1e-4: the analysis is exact for the lattice
/// and the measurement window's end effects are below that (measured 3e-5).
#[test]
fn simulation_matches_the_lattice_analysis() {
    for ppw in [10.0, 20.0, 40.0] {
        let o = run_wave(case(ppw, 3.25), CubicSpline, standard(), LeapFrog::new()).unwrap();
        let predicted = predicted_ratio(&CubicSpline, ppw, 3.25, 0.1, false, true);
        assert!(
            (o.phase_speed_ratio - predicted).abs() < 1e-4,
            "ppw {ppw}: {} vs {predicted}",
            o.phase_speed_ratio
        );
    }
    let o = run_wave(case(20.0, 3.25), WendlandC4, corrected(), LeapFrog::new()).unwrap();
    let predicted = predicted_ratio(&WendlandC4, 20.0, 3.25, 0.1, true, true);
    assert!(
        (o.phase_speed_ratio - predicted).abs() < 1e-4,
        "{} vs {predicted}",
        o.phase_speed_ratio
    );
}

/// Plane waves in periodic boxes off the axes, in 2D (standard and corrected) and 3D
/// (along the body diagonal): the simulated phase speed equals the lattice analysis of
/// the box's wave vector to 1e-4 (measured 2e-5 to 4e-5).
#[test]
fn plane_waves_in_2d_and_3d_match_the_lattice_analysis() {
    fn case<const D: usize>(
        ppw: f64,
        h_ratio: f64,
        direction: [f64; D],
        corrected: bool,
    ) -> wave_nd::PlaneWaveCase<D> {
        wave_nd::PlaneWaveCase {
            ppw,
            direction,
            h_ratio,
            courant: 0.1,
            periods: 1.0,
            corrected,
            leap_frog: true,
        }
    }
    let thirty = wave_nd::direction::<2>(30.0, 0.0);
    let o = wave_nd::run_plane_wave(
        case(10.0, 2.0, thirty, false),
        CubicSpline,
        standard(),
        LeapFrog::new(),
    )
    .unwrap();
    assert!(
        (o.phase_speed_ratio - o.predicted_ratio).abs() < 1e-4,
        "{o:?}"
    );
    assert!(o.predicted_ratio < 0.8, "{o:?}"); // a short wave: standard SPH is slow
    let o = wave_nd::run_plane_wave(
        case(10.0, 1.3, thirty, true),
        WendlandC4,
        corrected(),
        LeapFrog::new(),
    )
    .unwrap();
    assert!(
        (o.phase_speed_ratio - o.predicted_ratio).abs() < 1e-4,
        "{o:?}"
    );
    let diagonal = [1.0 / 3.0_f64.sqrt(); 3];
    let o = wave_nd::run_plane_wave(
        case(8.0, 1.3, diagonal, false),
        CubicSpline,
        standard(),
        LeapFrog::new(),
    )
    .unwrap();
    let (azimuth, elevation) = wave_nd::angles(&o.k);
    assert!((azimuth - 45.0).abs() < 1e-9 && (elevation - 35.264).abs() < 1e-3);
    assert!(
        (o.phase_speed_ratio - o.predicted_ratio).abs() < 1e-4,
        "{o:?}"
    );
}

/// Long waves: standard SPH keeps the lattice error (1.0016456 at h/dx = 3.25, none at
/// a whole h/dx), the corrected operator tends to 1 at any h/dx.
#[test]
fn long_wave_limit_of_the_phase_speed() {
    let long = 1e5; // points per wavelength
    let tiny_courant = 1e-6; // leave out the time discretisation
    assert!(
        (predicted_ratio(&CubicSpline, long, 3.25, tiny_courant, false, true) - 1.001_645_6).abs()
            < 1e-6
    );
    assert!(
        (predicted_ratio(&CubicSpline, long, 3.0, tiny_courant, false, true) - 1.0).abs() < 1e-8
    );
    for h_ratio in [1.3, 2.6, 3.25] {
        assert!(
            (predicted_ratio(&CubicSpline, long, h_ratio, tiny_courant, true, true) - 1.0).abs()
                < 1e-8
        );
        assert!(
            (predicted_ratio(&WendlandC2, long, h_ratio, tiny_courant, true, true) - 1.0).abs()
                < 1e-8
        );
    }
}

/// The corrected operator converges at second order on the smooth wave: doubling the
/// resolution divides the RMS error by 4 (3.5..4.5 leaves room for the O(dx^4) term at
/// 60 points per wavelength and excludes first and third order).
#[test]
fn corrected_operator_is_second_order() {
    let rms = |ppw: f64| {
        run_wave(
            WaveCase {
                periods: 1.0,
                ..case(ppw, 3.25)
            },
            CubicSpline,
            corrected(),
            LeapFrog::new(),
        )
        .unwrap()
        .rms
    };
    let ratio = rms(60.0) / rms(120.0);
    assert!((3.5..4.5).contains(&ratio), "ratio {ratio}");
}
