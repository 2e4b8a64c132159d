//! Several media: the volume-form pair terms conserve energy across an interface at any
//! contrast, reduce to linear acoustics in one medium, and the 1D interface reflects
//! and transmits with the exact coefficients.

use approx::assert_relative_eq;
use sph_acoustics::lattice::Region;
use sph_acoustics::scene::Interface1d;
use sph_acoustics::*;

/// A 1D lattice across the interface at 0 with smooth but arbitrary fields.
fn lattice(eq: &MediaAcoustics<f64, 1>, n: i64, dx: f64) -> Particles<f64, 1> {
    let x: Vec<[f64; 1]> = (-n..n).map(|i| [(i as f64 + 0.5) * dx]).collect();
    let drho = x
        .iter()
        .map(|x| eq.state_of_pressure((3.1 * x[0]).sin() + 0.3 * (17.0 * x[0]).cos()))
        .collect();
    let u = x.iter().map(|x| [0.01 * (5.3 * x[0]).cos()]).collect();
    let mass = vec![eq.mass_of_volume(dx); x.len()];
    Particles::new(x, u, drho, mass, vec![Role::Fluid; (2 * n) as usize]).unwrap()
}

/// The energy `sum V (p^2 / 2K + rho u^2 / 2)` does not change under the semi-discrete
/// rates, at a density ratio of 1000 and a speed ratio of 4: the pair terms exchange
/// pressure and velocity across the interface without a source of energy.
#[test]
fn energy_is_conserved_across_a_strong_interface() {
    let (air, water) = (
        Medium::new(1.2, 340.0).unwrap(),
        Medium::new(1200.0, 1360.0).unwrap(),
    );
    let eq = MediaAcoustics::<f64, 1>::new(air)
        .with_region(Region::half_space([0.0], [1.0]).unwrap(), water)
        .unwrap();
    let dx = 0.01;
    let particles = lattice(&eq, 60, dx);
    let h = 1.3 * dx;
    let mut neighbors = NeighborList::new();
    AllPairs.find(particles.x(), 2.0 * h, &mut neighbors);
    let (drho_rate, u_rate, _) = evaluate_rates(&eq, &CubicSpline, h, &particles, &neighbors);
    let c_ref2 = 340.0f64 * 340.0;
    let (mut rate, mut scale) = (0.0, 0.0);
    for i in 0..particles.len() {
        let medium = eq.media()[eq.medium_at(&particles.x()[i])];
        let volume = particles.mass()[i] / eq.background().rho0();
        let p = c_ref2 * particles.drho()[i];
        let dp = c_ref2 * drho_rate[i];
        let term_p = volume * p * dp / medium.bulk_modulus();
        let term_u = volume * medium.rho0() * particles.u()[i][0] * u_rate[i][0];
        rate += term_p + term_u;
        scale += term_p.abs() + term_u.abs();
    }
    assert!(scale > 0.0);
    assert!(
        rate.abs() < 1e-12 * scale,
        "energy rate {rate:e} of {scale:e}"
    );
}

/// In one medium the rates are strictly linear acoustics' (`q = drho`, `V = m / rho0`).
#[test]
fn one_medium_is_linear_acoustics() {
    let medium = Medium::new(1.2, 340.0).unwrap();
    let eq = MediaAcoustics::<f64, 1>::new(medium);
    let dx = 0.01;
    let particles = lattice(&eq, 40, dx);
    let h = 3.25 * dx;
    let mut neighbors = NeighborList::new();
    AllPairs.find(particles.x(), 2.0 * h, &mut neighbors);
    let linear = LinearAcoustics::new(1.2, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let (a, b, _) = evaluate_rates(&eq, &CubicSpline, h, &particles, &neighbors);
    let (c, d, _) = evaluate_rates(&linear, &CubicSpline, h, &particles, &neighbors);
    for i in 0..particles.len() {
        assert_relative_eq!(a[i], c[i], max_relative = 1e-12, epsilon = 1e-18);
        assert_relative_eq!(b[i][0], d[i][0], max_relative = 1e-12, epsilon = 1e-18);
    }
}

/// Impedance ratios 0.1 to 10, by density, by speed and by both: R and T within 2% at
/// 20 particles per sigma (the narrower pulse's), h/dx 3.25.
#[test]
fn interface_coefficients_match_the_impedance_ratio() {
    for (rho_ratio, c_ratio) in [
        (10.0, 1.0),
        (0.1, 1.0),
        (1.0, 2.0),
        (4.0, 0.5),
        (0.5, 0.2),
        (3.0, 10.0 / 3.0),
    ] {
        let case = Interface1d {
            rho_ratio,
            c_ratio,
            ..Interface1d::default()
        };
        let o = case.run::<f64>().unwrap();
        assert!(
            (o.r_measured - o.r_exact).abs() < 0.02 * o.r_exact.abs(),
            "R {} against {} at rho {rho_ratio} c {c_ratio}",
            o.r_measured,
            o.r_exact
        );
        assert!(
            (o.t_measured - o.t_exact).abs() < 0.02 * o.t_exact,
            "T {} against {} at rho {rho_ratio} c {c_ratio}",
            o.t_measured,
            o.t_exact
        );
        assert!(
            (o.speed_ratio - 1.0).abs() < 0.01,
            "speed {}",
            o.speed_ratio
        );
    }
}

/// The error falls with resolution: at a density ratio of 10, R and T are within 1% at
/// 40 particles per sigma and closer than at 20.
#[test]
fn interface_coefficients_converge() {
    let at = |particles_per_sigma| {
        Interface1d {
            rho_ratio: 10.0,
            particles_per_sigma,
            ..Interface1d::default()
        }
        .run::<f64>()
        .unwrap()
    };
    let (coarse, fine) = (at(20.0), at(40.0));
    let r_err = |o: &scene::InterfaceOutcome| (o.r_measured / o.r_exact - 1.0).abs();
    let t_err = |o: &scene::InterfaceOutcome| (o.t_measured / o.t_exact - 1.0).abs();
    assert!(r_err(&fine) < 0.01 && t_err(&fine) < 0.01);
    assert!(
        r_err(&fine) < 0.6 * r_err(&coarse),
        "{} {}",
        r_err(&fine),
        r_err(&coarse)
    );
    assert!(
        t_err(&fine) < 0.6 * t_err(&coarse),
        "{} {}",
        t_err(&fine),
        t_err(&coarse)
    );
}

/// Air into water (impedance ratio 3582): stable at the contrast's time step. At h/dx
/// 1.3 the reflection is within 2e-3 and the short-wave residue the interface sends
/// into the water stays below half the transmitted amplitude; at h/dx 3.25 it is more
/// than ten times larger (and R is off by 2.6e-2). The transmission is 5-6% high at 20
/// particles per sigma with either.
#[test]
fn air_into_water() {
    let at = |h_ratio| {
        Interface1d {
            medium1: Medium::air(),
            rho_ratio: Medium::<f64>::water().rho0() / Medium::<f64>::air().rho0(),
            c_ratio: Medium::<f64>::water().c0() / Medium::<f64>::air().c0(),
            h_ratio,
            ..Interface1d::default()
        }
        .run::<f64>()
        .unwrap()
    };
    let (narrow, wide) = (at(1.3), at(3.25));
    assert!(
        (narrow.r_measured - narrow.r_exact).abs() < 2e-3,
        "R {}",
        narrow.r_measured
    );
    assert!(
        (wide.r_measured - wide.r_exact).abs() < 3e-2,
        "R {}",
        wide.r_measured
    );
    for o in [&narrow, &wide] {
        assert!(
            (o.t_measured / o.t_exact - 1.0).abs() < 0.07,
            "T {}",
            o.t_measured
        );
    }
    assert!(narrow.residue.1 < 0.5, "residue {:?}", narrow.residue);
    assert!(
        wide.residue.1 > 10.0 * narrow.residue.1,
        "{:?} {:?}",
        wide.residue,
        narrow.residue
    );
}

/// The builder's stability estimate knows the contrast: at a density ratio of 10 a
/// Courant number 3 times `sqrt(rho_min / rho_max)` runs, 5 times is refused.
#[test]
fn the_contrast_sets_the_time_step_limit() {
    let at = |courant| {
        Interface1d {
            rho_ratio: 10.0,
            courant,
            ..Interface1d::default()
        }
        .run::<f64>()
    };
    assert!(at(3.0).is_ok());
    assert!(matches!(at(5.0), Err(Error::TimeStepAboveLimit { .. })));
}

/// Bad media: non-positive or non-finite density or speed, and a particle in regions
/// of two different media, are typed errors.
#[test]
fn bad_media_are_refused() {
    for (rho0, c0) in [
        (0.0, 340.0),
        (-1.0, 340.0),
        (f64::NAN, 340.0),
        (1.2, f64::INFINITY),
    ] {
        assert!(matches!(
            Medium::new(rho0, c0),
            Err(Error::InvalidParameter { .. })
        ));
    }
    let water = Medium::new(1000.0, 1500.0).unwrap();
    let oil = Medium::new(900.0, 1400.0).unwrap();
    let eq = MediaAcoustics::<f64, 1>::new(Medium::new(1.2, 340.0).unwrap())
        .with_region(Region::half_space([0.0], [1.0]).unwrap(), water)
        .unwrap()
        .with_region(Region::cuboid([0.5], [2.0]).unwrap(), oil)
        .unwrap();
    let particles = lattice(&eq, 100, 0.01);
    let err = SimulationBuilder::new(particles, eq, NoSource, 0.013, 1e-6)
        .build()
        .expect_err("must fail");
    assert!(
        matches!(
            err,
            Error::OverlappingMedia {
                first: 1,
                second: 2,
                ..
            }
        ),
        "{err:?}"
    );
    let bad = Interface1d {
        rho_ratio: 0.0,
        ..Interface1d::default()
    };
    assert!(bad.run::<f64>().is_err());
}

/// An oblique wave at a 2D interface (c2/c1 1.5, 30 degrees, 20 points per wavelength):
/// the transmitted direction within 0.5 degrees of Snell's law and R within 0.02; at 60
/// degrees, beyond the critical angle (41.8), nothing is transmitted and |R| is within
/// 6% of 1.
#[test]
fn refraction_follows_snell_and_total_reflection_beyond_critical() {
    use sph_acoustics::scene::Refraction2d;
    let oblique = Refraction2d {
        points_per_wavelength: 20.0,
        ..Refraction2d::default()
    }
    .run::<f64>()
    .unwrap();
    assert!(!oblique.total);
    assert!(
        (oblique.angle_measured_deg - oblique.angle_exact_deg).abs() < 0.5,
        "{} against Snell {}",
        oblique.angle_measured_deg,
        oblique.angle_exact_deg
    );
    assert!(
        (oblique.r_measured - oblique.r_exact).abs() < 0.02,
        "R {}",
        oblique.r_measured
    );
    let grazing = Refraction2d {
        angle_deg: 60.0,
        points_per_wavelength: 20.0,
        ..Refraction2d::default()
    }
    .run::<f64>()
    .unwrap();
    assert!(grazing.total && grazing.angle_measured_deg.is_nan());
    assert!(
        (grazing.r_measured - 1.0).abs() < 0.06,
        "|R| {}",
        grazing.r_measured
    );
}

/// A `LatticeScene` of the background's density sets up several media as it stands:
/// the same particles, masses and rates as the interface built by hand.
#[test]
fn a_lattice_scene_of_the_background_density_carries_the_media() {
    let (air, water) = (
        Medium::new(1.2, 340.0).unwrap(),
        Medium::new(1000.0, 1480.0).unwrap(),
    );
    let eq = MediaAcoustics::<f64, 1>::new(air)
        .with_region(Region::half_space([0.0], [1.0]).unwrap(), water)
        .unwrap();
    let dx = 0.01;
    let manual = lattice(&eq, 60, dx);
    let mut parts = LatticeScene::new(Region::cuboid([-0.6], [0.6]).unwrap(), dx, air.rho0())
        .unwrap()
        .parts(eq.clone())
        .unwrap();
    parts.set_fields(|x| {
        (
            eq.state_of_pressure((3.1 * x[0]).sin() + 0.3 * (17.0 * x[0]).cos()),
            [0.01 * (5.3 * x[0]).cos()],
        )
    });
    let scene = &parts.particles;
    assert_eq!(scene.len(), manual.len());
    let h = 1.3 * dx;
    let rates = |p: &Particles<f64, 1>| {
        let mut neighbors = NeighborList::new();
        AllPairs.find(p.x(), 2.0 * h, &mut neighbors);
        evaluate_rates(&eq, &CubicSpline, h, p, &neighbors)
    };
    let ((a, b, _), (c, d, _)) = (rates(scene), rates(&manual));
    for i in 0..scene.len() {
        assert_relative_eq!(scene.x()[i][0], manual.x()[i][0], epsilon = 1e-12);
        assert_relative_eq!(scene.mass()[i], manual.mass()[i], max_relative = 1e-12);
        assert_relative_eq!(a[i], c[i], max_relative = 1e-9, epsilon = 1e-12);
        assert_relative_eq!(b[i][0], d[i][0], max_relative = 1e-9, epsilon = 1e-12);
    }
}

/// The particles stay fixed (strictly linear acoustics), and they carry their medium:
/// moved after the build (here by hand, across the interface), each keeps the medium
/// of the region it started in.
#[test]
fn particles_stay_fixed_and_carry_their_medium() {
    let water = Medium::new(1000.0, 1500.0).unwrap();
    let eq = MediaAcoustics::<f64, 1>::new(Medium::new(1.2, 340.0).unwrap())
        .with_region(Region::half_space([0.0], [1.0]).unwrap(), water)
        .unwrap();
    let dx = 0.01;
    // The pressure field of `lattice`, at rest (a velocity of the air's scale would be a
    // pressure 3600 times larger in the water).
    let fields = lattice(&eq, 40, dx);
    let n = fields.len();
    let particles = Particles::new(
        fields.x().to_vec(),
        vec![[0.0]; n],
        fields.drho().to_vec(),
        fields.mass().to_vec(),
        vec![Role::Fluid; n],
    )
    .unwrap();
    let start: Vec<usize> = particles.x().iter().map(|x| eq.medium_at(x)).collect();
    assert!(start.contains(&0) && start.contains(&1));
    let mut sim = SimulationBuilder::new(particles, eq, NoSource, 1.3 * dx, 1e-7)
        .build()
        .unwrap();
    let x0 = sim.particles().x().to_vec();
    sim.run(1e-6).unwrap();
    assert!(sim.particles().u().iter().any(|u| u[0] != 0.0));
    assert_eq!(sim.particles().x(), &x0[..], "fixed particles do not move");
    let shift = 0.1;
    sim.with_particles_mut(|p| {
        for x in p.fields_mut().x.iter_mut() {
            x[0] += shift;
        }
    });
    sim.run(2e-6).unwrap();
    let mut crossed = 0;
    for (i, x) in sim.particles().x().iter().enumerate() {
        assert_eq!(sim.equations().medium_of(i, x), start[i], "particle {i}");
        if sim.equations().medium_at(x) != start[i] {
            crossed += 1;
        }
    }
    assert_eq!(
        crossed, 10,
        "the shift moves 10 air particles into the water region"
    );
}
