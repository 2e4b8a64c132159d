//! Boundaries: mirror walls (rigid, soft) against explicit ghost particles and the
//! analytic reflection coefficients, the closed-pipe frequency, the sponge's reflection,
//! and zero cost when absent.

use sph_acoustics::scene::{PipeEnd, PulseReflection1d, SpongeTone1d, StandingWave1d};
use sph_acoustics::*;

fn all_pairs<const D: usize>(x: &[[f64; D]], radius: f64) -> NeighborList {
    let mut list = NeighborList::new();
    AllPairs.find(x, radius, &mut list);
    list
}

/// A deterministic pseudo-random number in [-1, 1) (no extra dependency).
fn noise(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Jittered lattice particles on the fluid side of `wall`, with random fields.
fn scene<const D: usize>(wall: &Wall<f64, D>, dx: f64, per_side: usize) -> Particles<f64, D> {
    let mut x = Vec::new();
    let total = per_side.pow(D as u32);
    for n in 0..total {
        let mut p = [0.0; D];
        let mut rest = n;
        for (k, c) in p.iter_mut().enumerate() {
            *c = ((rest % per_side) as f64 + 0.3 * noise((n * D + k) as u64)) * dx;
            rest /= per_side;
        }
        if wall.signed_distance(&p) > 0.1 * dx {
            x.push(p);
        }
    }
    let n = x.len();
    let u = (0..n)
        .map(|i| {
            let mut v = [0.0; D];
            for (k, c) in v.iter_mut().enumerate() {
                *c = 1e-3 * noise(1000 + (i * D + k) as u64);
            }
            v
        })
        .collect();
    let drho = (0..n).map(|i| 1e-4 * noise(5000 + i as u64)).collect();
    let mass = (0..n)
        .map(|i| dx.powi(D as i32) * (1.0 + 0.2 * noise(9000 + i as u64)))
        .collect();
    Particles::new(x, u, drho, mass, vec![Role::Fluid; n]).unwrap()
}

/// The same particles plus explicit ghost copies (the mirror images across `wall`).
fn with_ghosts<const D: usize>(p: &Particles<f64, D>, wall: &Wall<f64, D>) -> Particles<f64, D> {
    let n = p.len();
    let mut x = p.x().to_vec();
    let mut u = p.u().to_vec();
    let mut drho = p.drho().to_vec();
    let mut mass = p.mass().to_vec();
    let mut role = vec![Role::Fluid; n];
    for i in 0..n {
        let (ui, di) = wall.image_state(&p.u()[i], p.drho()[i]);
        x.push(wall.image_point(&p.x()[i]));
        u.push(ui);
        drho.push(di);
        mass.push(p.mass()[i]);
        role.push(Role::Driven);
    }
    Particles::new(x, u, drho, mass, role).unwrap()
}

/// MirrorWalls gives, to round-off, the rates that explicit ghost particles give, for
/// rigid and soft walls at oblique angles in 2D and 3D and both linearisations.
fn mirror_equals_ghosts<const D: usize>(normal: [f64; D]) {
    let dx = 0.1;
    let h = 1.3 * dx;
    for kind in [WallKind::Rigid, WallKind::Soft] {
        for linearisation in [Linearisation::Paper, Linearisation::Strict] {
            let wall = Wall::new([0.35; D], normal, kind).unwrap();
            let p = scene(&wall, dx, if D == 2 { 9 } else { 6 });
            let ghosts = with_ghosts(&p, &wall);
            let linear = LinearAcoustics::new(1.2, 340.0)
                .unwrap()
                .with_linearisation(linearisation);
            let mirrored = MirrorWalls::new(linear, vec![wall]);
            let n = p.len();

            let list = all_pairs(p.x(), 2.0 * h);
            let (drate, urate, _) = evaluate_rates(&mirrored, &CubicSpline, h, &p, &list);

            let glist = all_pairs(ghosts.x(), 2.0 * h);
            let (gd, gu, _) = evaluate_rates(&linear, &CubicSpline, h, &ghosts, &glist);

            let dscale = gd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let uscale = gu.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(dscale > 0.0 && uscale > 0.0);
            for i in 0..n {
                assert!(
                    (drate[i] - gd[i]).abs() <= 1e-12 * dscale,
                    "{kind:?} D={D} density row {i}: {} vs {}",
                    drate[i],
                    gd[i]
                );
                for k in 0..D {
                    assert!(
                        (urate[i][k] - gu[i][k]).abs() <= 1e-12 * uscale,
                        "{kind:?} D={D} velocity row {i}: {:?} vs {:?}",
                        urate[i],
                        gu[i]
                    );
                }
            }
        }
    }
}

#[test]
fn mirror_walls_equal_ghost_particles_1d_2d_3d() {
    mirror_equals_ghosts::<1>([1.0]);
    mirror_equals_ghosts::<2>([0.6, 0.8]);
    mirror_equals_ghosts::<3>([0.3, -0.5, 0.8]);
}

/// Without walls or layers the wrappers return exactly (bitwise) the inner rates and
/// pair counts.
#[test]
fn absent_boundaries_cost_nothing() {
    let wall = Wall::rigid([-10.0, -10.0], [1.0, 0.0]).unwrap();
    let p = scene(&wall, 0.1, 8);
    let h = 0.13;
    let list = all_pairs(p.x(), 2.0 * h);
    let linear = LinearAcoustics::new(1.0, 340.0).unwrap();
    let wrapped = Sponge::new(MirrorWalls::new(linear, Vec::new()), Vec::new());
    let (d0, u0, c0) = evaluate_rates(&linear, &CubicSpline, h, &p, &list);
    let (d1, u1, c1) = evaluate_rates(&wrapped, &CubicSpline, h, &p, &list);
    assert_eq!(c0, c1);
    assert!(d0.iter().zip(&d1).all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(u0
        .iter()
        .flatten()
        .zip(u1.iter().flatten())
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    // A wall too far away to matter adds no pair either.
    let far = MirrorWalls::new(linear, vec![wall]);
    let (d1, _, c1) = evaluate_rates(&far, &CubicSpline, h, &p, &list);
    assert_eq!(c1, c0);
    assert!(d0.iter().zip(&d1).all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// The engine's rates of LinearAcoustics equal the paper's eqs (10)-(11) summed row by
/// row over the full neighbour list, written out here as the oracle.
#[test]
fn engine_rates_equal_the_papers_sums_over_full_rows() {
    let wall = Wall::rigid([-10.0, -10.0], [1.0, 0.0]).unwrap();
    let p = scene(&wall, 0.1, 7);
    let h = 0.13;
    let list = all_pairs(p.x(), 2.0 * h);
    for linearisation in [Linearisation::Paper, Linearisation::Strict] {
        let (rho0, c0) = (1.1, 340.0);
        let eq = LinearAcoustics::new(rho0, c0)
            .unwrap()
            .with_linearisation(linearisation);
        let (d, u, _) = evaluate_rates(&eq, &CubicSpline, h, &p, &list);
        let rho = |i: usize| match linearisation {
            Linearisation::Paper => rho0 + p.drho()[i],
            Linearisation::Strict => rho0,
        };
        let pressure_over_rho2 = |i: usize| c0 * c0 * p.drho()[i] / (rho(i) * rho(i));
        for i in 0..p.len() {
            let (mut sd, mut su) = (0.0, [0.0; 2]);
            for &j in list.neighbors(i) {
                let j = j as usize;
                let xij = [p.x()[i][0] - p.x()[j][0], p.x()[i][1] - p.x()[j][1]];
                let r = (xij[0] * xij[0] + xij[1] * xij[1]).sqrt();
                let grad = Kernel::<f64, 2>::gradient(&CubicSpline, xij, r, h);
                let uij = [p.u()[i][0] - p.u()[j][0], p.u()[i][1] - p.u()[j][1]];
                sd += p.mass()[j] / rho(j) * (uij[0] * grad[0] + uij[1] * grad[1]);
                let factor = p.mass()[j] * (pressure_over_rho2(i) + pressure_over_rho2(j));
                su[0] -= factor * grad[0];
                su[1] -= factor * grad[1];
            }
            sd *= rho(i);
            assert!((sd - d[i]).abs() <= 1e-12 * (1.0 + d[i].abs()));
            assert!((su[0] - u[i][0]).abs() <= 1e-10 * (1.0 + u[i][0].abs()));
            assert!((su[1] - u[i][1]).abs() <= 1e-10 * (1.0 + u[i][1].abs()));
        }
    }
}

/// A Gaussian pulse of 40 particles per standard deviation (dx 5 mm, sigma 0.2 m,
/// h/dx 3.25) reflects from a rigid end with R = +1 and from a soft end with R = -1
/// within 1e-2 (measured: about 7e-4, the bulk dispersion over the longer path of the
/// reflected pulse); against the free reference run the end itself is exact to
/// round-off.
#[test]
fn pulse_reflects_with_plus_and_minus_one() {
    for end in [PipeEnd::Rigid, PipeEnd::Soft] {
        let case = PulseReflection1d {
            dx: 0.005,
            end,
            ..PulseReflection1d::default()
        };
        let outcome = case.run::<f64>().unwrap();
        assert!(
            (outcome.r_measured - outcome.r_exact).abs() < 1e-2,
            "{end:?}: R = {}",
            outcome.r_measured
        );
        assert!(
            (outcome.r_boundary - outcome.r_exact).abs() < 1e-10,
            "{end:?}: R_boundary = {}",
            outcome.r_boundary
        );
    }
}

/// The same in f32, to the scalar's precision.
#[test]
fn pulse_reflection_in_f32() {
    let case = PulseReflection1d {
        dx: 0.005,
        end: PipeEnd::Soft,
        ..PulseReflection1d::default()
    };
    let outcome = case.run::<f32>().unwrap();
    assert!(
        (outcome.r_measured + 1.0).abs() < 1e-2,
        "{}",
        outcome.r_measured
    );
    assert!(
        (outcome.r_boundary + 1.0).abs() < 1e-4,
        "{}",
        outcome.r_boundary
    );
}

/// A sponge of 2.5 m (12.5 sigma, about 2 pulse wavelengths 2 pi sigma) with a 1e-4
/// round trip reflects less than 1% of the pulse (measured: about 1e-4).
#[test]
fn sponge_reflects_less_than_one_percent() {
    let case = PulseReflection1d {
        end: PipeEnd::Absorbing,
        sponge_thickness: 2.5,
        sponge_round_trip: 1e-4,
        ..PulseReflection1d::default()
    };
    let outcome = case.run::<f64>().unwrap();
    assert!(outcome.r_boundary.abs() < 1e-2, "{}", outcome.r_boundary);
    assert!(outcome.r_measured.abs() < 1e-2, "{}", outcome.r_measured);
    // And the rigid wall behind it alone would have reflected everything.
    assert!(outcome.r_boundary.abs() < 1e-3, "{}", outcome.r_boundary);
}

/// A sponge whose damping is too stiff for the time step is refused.
#[test]
fn stiff_sponge_is_an_error() {
    let case = PulseReflection1d {
        end: PipeEnd::Absorbing,
        sponge_thickness: 0.05,
        sponge_round_trip: 1e-6,
        ..PulseReflection1d::default()
    };
    assert!(matches!(
        case.run::<f64>(),
        Err(Error::TimeStepAboveLimit { .. })
    ));
}

/// Closed pipe, first mode: the measured frequency is the scheme's own (lattice
/// dispersion and leap-frog) to 1e-6, and c0 / 2L within the lattice and smoothing
/// errors: +0.16% lattice excess at h/dx 3.25 (bound 2e-3), and only the smoothing
/// error -(k h)^2 / 6 at the whole-number h/dx 3 (within 5% of it).
#[test]
fn closed_pipe_rings_at_c0_over_2l() {
    let outcome = StandingWave1d::default().run::<f64>().unwrap();
    assert!((outcome.f_measured / outcome.f_scheme - 1.0).abs() < 1e-6);
    assert!((outcome.f_measured / outcome.f_exact - 1.0).abs() < 2e-3);

    let case = StandingWave1d {
        h_ratio: 3.0,
        ..StandingWave1d::default()
    };
    let outcome = case.run::<f64>().unwrap();
    let kh = std::f64::consts::PI / outcome.length * 3.0 * case.dx;
    let smoothing = -kh * kh / 6.0;
    let error = outcome.f_measured / outcome.f_exact - 1.0;
    assert!(
        (error - smoothing).abs() < 0.05 * smoothing.abs(),
        "{error} vs {smoothing}"
    );
}

/// Bad walls and pipes are errors, not panics.
#[test]
fn bad_boundaries_are_errors() {
    assert!(Wall::<f64, 2>::rigid([0.0, 0.0], [0.0, 0.0]).is_err());
    assert!(Wall::<f64, 2>::soft([f64::NAN, 0.0], [1.0, 0.0]).is_err());
    assert!(SpongeLayer::<f64, 1>::new([0.0], [1.0], 0.0, 1.0).is_err());
    assert!(SpongeLayer::<f64, 1>::new([0.0], [1.0], 1.0, -1.0).is_err());
    assert!(SpongeLayer::<f64, 1>::with_round_trip([0.0], [1.0], 1.0, 340.0, 1.5).is_err());
    let short = StandingWave1d {
        length: 0.1,
        ..StandingWave1d::default()
    };
    assert!(short.run::<f64>().is_err());
    let coarse = PulseReflection1d {
        dx: 0.1,
        ..PulseReflection1d::default()
    };
    assert!(coarse.run::<f64>().is_err());
}

/// The closed pipe in f32 rings at the same frequency, to the scalar's precision.
#[test]
fn closed_pipe_in_f32() {
    let outcome = StandingWave1d::default().run::<f32>().unwrap();
    assert!(
        (outcome.f_measured / outcome.f_scheme - 1.0).abs() < 1e-4,
        "{} vs {}",
        outcome.f_measured,
        outcome.f_scheme
    );
}

/// A tone (100 particles per wavelength) into a sponge two wavelengths thick, designed
/// for a 1e-4 round trip: the reflected amplitude, measured against a free reference
/// run, is below 1% of the incident one (measured 9.7e-5; a quarter-wavelength layer
/// reflects 5e-3, half a wavelength 6.8e-4).
#[test]
fn tone_sponge_of_two_wavelengths_reflects_less_than_one_percent() {
    let reflected = SpongeTone1d::default().run::<f64>().unwrap();
    assert!(reflected < 1e-2, "{reflected}");
    assert!(reflected < 3e-4, "{reflected}");
}
