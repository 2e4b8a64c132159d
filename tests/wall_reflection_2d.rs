//! A wave packet reflecting from a flat rigid wall in 2D at an angle (`WallReflection2d`):
//! the specular law and the reflection coefficient +1, at a coarse 12 particles per
//! wavelength (the group speed is then 0.60 c0, yet the wall is exact).

use sph_acoustics::scene::WallReflection2d;

fn case(angle_deg: f64) -> WallReflection2d {
    WallReflection2d {
        dx: 1.0 / 12.0,
        angle_deg,
        ..WallReflection2d::default()
    }
}

#[test]
fn oblique_reflection_is_specular_with_pressure_coefficient_plus_one() {
    for angle in [30.0, 60.0] {
        let o = case(angle).run::<f64>().unwrap();
        let line = format!(
            "angle {angle}: in {} out {} lattice {} r {} r_free {} speed {} (lattice {})",
            o.angle_incident_deg,
            o.angle_measured_deg,
            o.angle_lattice_deg,
            o.r_measured,
            o.r_free,
            o.group_speed_ratio,
            o.group_speed_lattice
        );
        // The incident packet travels along the lattice group velocity at its carrier
        // (measured: within 1e-3 degrees).
        assert!(
            (o.angle_incident_deg - o.angle_lattice_deg).abs() < 0.01,
            "{line}"
        );
        // Specular law, from the reflected wave's own centroid (measured: within 0.085
        // degrees of the exact angle at this resolution, 0.013 at 20 per wavelength).
        assert!(
            (o.angle_measured_deg - o.angle_exact_deg).abs() < 0.2,
            "{line}"
        );
        assert!(
            (o.angle_measured_deg - o.angle_incident_deg).abs() < 0.2,
            "{line}"
        );
        // The reflected wave is the free field mirrored, with coefficient +1: the
        // mirror images are exact on a lattice symmetric about the wall.
        assert_eq!(o.r_exact, 1.0);
        assert!((o.r_measured - 1.0).abs() < 1e-6, "{line}");
        assert!(o.scattered < 1e-4, "{line} scattered {}", o.scattered);
        // With the wall removed nothing comes back above its line.
        assert!(o.r_free.abs() < 1e-2, "{line}");
        // The reflected packet keeps the lattice group speed (measured: within 2%).
        assert!(
            (o.group_speed_ratio / o.group_speed_lattice - 1.0).abs() < 0.05,
            "{line}"
        );
        // Dispersion and diffraction lower the peak along the way; r_measured cancels it.
        assert!(o.travel_decay < 0.9, "{line}");
    }
}

#[test]
fn single_precision_works() {
    let o = case(30.0).run::<f32>().unwrap();
    assert!((o.r_measured - 1.0).abs() < 1e-4, "{}", o.r_measured);
    assert!(
        (o.angle_measured_deg - 30.0).abs() < 0.2,
        "{}",
        o.angle_measured_deg
    );
    assert!(o.r_free.abs() < 1e-2, "{}", o.r_free);
}

#[test]
fn bad_parameters_are_errors() {
    let good = case(30.0);
    assert!(good.validate().is_ok());
    for angle in [0.0, 90.0, -10.0, 120.0, f64::NAN] {
        assert!(case(angle).validate().is_err(), "angle {angle}");
        assert!(case(angle).run::<f64>().is_err(), "angle {angle}");
    }
    for dx in [0.0, -0.05, f64::INFINITY, 0.2] {
        let bad = WallReflection2d { dx, ..good };
        assert!(bad.validate().is_err(), "dx {dx}");
    }
    for lattice_angle_deg in [-1.0, 90.0, f64::NAN] {
        let bad = WallReflection2d {
            lattice_angle_deg,
            ..good
        };
        assert!(bad.validate().is_err(), "lattice angle {lattice_angle_deg}");
    }
    let bad = WallReflection2d { sigma: 0.5, ..good };
    assert!(bad.validate().is_err());
    let bad = WallReflection2d {
        amplitude: 0.0,
        ..good
    };
    assert!(bad.validate().is_err());
    // A grazing angle at a fine spacing would need a huge domain: refused, not run.
    let bad = WallReflection2d {
        dx: 0.01,
        angle_deg: 89.0,
        ..good
    };
    assert!(bad.validate().is_err());
}

/// The mirror walls' rates are bitwise the same with stored gradients and with gradients
/// evaluated in the pair loop, images included, for a rigid and a soft wall at an
/// oblique angle; the images change the rates of the rows near the wall only.
#[test]
fn mirror_walls_rates_are_the_same_for_every_gradient_storage() {
    use sph_acoustics::*;
    let dx = 0.1;
    let h = 2.0 * dx;
    let mut x = Vec::new();
    for j in 0..12 {
        for i in 0..12 {
            let p = [(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx];
            if p[1] > 0.3 * p[0] - 0.2 {
                x.push(p);
            }
        }
    }
    let n = x.len();
    let u = (0..n)
        .map(|i| [(i as f64 * 0.37).sin(), (i as f64 * 0.91).cos()])
        .collect();
    let drho = (0..n).map(|i| 1e-3 * (i as f64 * 1.3).sin()).collect();
    let particles =
        Particles::new(x, u, drho, vec![1.2 * dx * dx; n], vec![Role::Fluid; n]).unwrap();
    let linear = LinearAcoustics::new(1.2, 340.0).unwrap();
    let radius = Kernel::<f64, 2>::support_radius(&CubicSpline, h) + 0.1 * h;
    let mut neighbors = NeighborList::new();
    CellList::new().find(particles.x(), radius, &mut neighbors);
    let rates = |eq: &MirrorWalls<LinearAcoustics<f64>, f64, 2>, storage| {
        let mut pairs = PairList::with_storage(storage);
        pairs.build(&neighbors, particles.role());
        pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
        let context = PairContext {
            kernel: &CubicSpline,
            h,
            neighbors: &neighbors,
            pairs: &pairs,
        };
        let mut engine = PairEngine::new();
        let (mut density, mut velocity) = (vec![0.0; n], vec![[0.0; 2]; n]);
        let terms = engine.density_rate(eq, &context, &particles, &mut density)
            + engine.velocity_rate(eq, &context, &particles, &mut velocity);
        let bits: Vec<u64> = density
            .iter()
            .chain(velocity.iter().flatten())
            .map(|v| v.to_bits())
            .collect();
        (bits, terms)
    };
    let bare = rates(
        &MirrorWalls::new(linear, Vec::new()),
        GradientStorage::Stored,
    );
    for wall in [
        Wall::rigid([0.0, -0.2], [-0.3, 1.0]).unwrap(),
        Wall::soft([0.0, -0.2], [-0.3, 1.0]).unwrap(),
    ] {
        let eq = MirrorWalls::new(linear, vec![wall]);
        let stored = rates(&eq, GradientStorage::Stored);
        assert_eq!(stored, rates(&eq, GradientStorage::OnTheFly));
        assert!(stored.1 > bare.1, "image terms counted");
        let changed = (0..n)
            .filter(|&i| stored.0[i] != bare.0[i])
            .inspect(|&i| assert!(wall.signed_distance(&particles.x()[i]) < 2.0 * h))
            .count();
        assert!(changed > 0, "the wall acts");
    }
}

/// At 6.7 points per wavelength standard SPH's lattice group velocity points backwards
/// (-151 degrees for a packet sent at 30): the measurement would report -29.97 degrees.
/// The scene refuses it, naming dx; the fourth-order scheme carries it (30.9 degrees).
#[test]
fn too_coarse_for_the_scheme_is_refused() {
    use sph_acoustics::{CubicSpline, LatticeTuned, Operators};
    let coarse = WallReflection2d {
        dx: 0.15,
        ..WallReflection2d::default()
    };
    let v = coarse.lattice_group_velocity(coarse.direction());
    assert!(v[1] > 0.0, "the standard scheme's packet turns back: {v:?}");
    assert!(matches!(
        coarse.run::<f64>(),
        Err(sph_acoustics::Error::InvalidParameter { name: "dx", .. })
    ));
    let fourth = WallReflection2d {
        h_ratio: 1.3,
        courant: 0.5 / 1.3,
        operators: Operators::AdjointCorrected,
        ..coarse
    };
    let kernel = LatticeTuned::new(CubicSpline, 1.3).unwrap();
    let v = fourth.lattice_group_velocity_with(&kernel, fourth.direction());
    let angle = v[0].atan2(-v[1]).to_degrees();
    assert!((angle - 30.0).abs() < 2.0, "{angle}");
}
