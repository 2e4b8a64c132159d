//! The lattice scene builder: counts, roles by region, walls, sponges and periodic boxes
//! in 1D, 2D and 3D; its validation; that a scene without boundaries is exactly the
//! plain equations; and that it reproduces a hand-built 1D scene bitwise.

use sph_acoustics::lattice::{LatticeScene, Region};
use sph_acoustics::scene::StandingWave1d;
use sph_acoustics::*;

fn strict(rho0: f64) -> LinearAcoustics<f64> {
    LinearAcoustics::new(rho0, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict)
}

/// Smallest distance between two distinct particles.
fn min_spacing<const D: usize>(x: &[[f64; D]]) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..x.len() {
        for j in 0..i {
            let d: f64 = (0..D).map(|k| (x[i][k] - x[j][k]).powi(2)).sum();
            best = best.min(d.sqrt());
        }
    }
    best
}

#[test]
fn a_box_fills_with_cell_centred_particles_in_1d_2d_3d() {
    let parts = LatticeScene::new(Region::cuboid([0.0], [1.0]).unwrap(), 0.1, 1.2)
        .unwrap()
        .parts(strict(1.2))
        .unwrap();
    let x: Vec<f64> = parts.particles.x().iter().map(|x| x[0]).collect();
    assert_eq!(x.len(), 10);
    for (i, xi) in x.iter().enumerate() {
        assert!((xi - (i as f64 + 0.5) * 0.1).abs() < 1e-15, "{i}: {xi}");
    }
    assert!(parts.particles.mass().iter().all(|m| *m == 1.2 * 0.1));

    let parts = LatticeScene::new(Region::cuboid([0.0, -0.5], [1.0, 0.5]).unwrap(), 0.1, 1.0)
        .unwrap()
        .parts(strict(1.0))
        .unwrap();
    assert_eq!(parts.particles.len(), 100);
    assert_eq!(parts.particles.fluid_count(), 100);
    assert!((min_spacing(parts.particles.x()) - 0.1).abs() < 1e-12);
    // Lattice order: axis 0 slowest.
    assert!((parts.particles.x()[1][1] - parts.particles.x()[0][1] - 0.1).abs() < 1e-12);
    for x in parts.particles.x() {
        assert!((0.05 - 1e-12..=0.95 + 1e-12).contains(&x[0]));
        assert!((-0.45 - 1e-12..=0.45 + 1e-12).contains(&x[1]));
    }

    let scene = LatticeScene::new(
        Region::<f64, 3>::cuboid([0.0, 0.0, 0.0], [0.4, 0.3, 0.2]).unwrap(),
        0.1,
        2.0,
    )
    .unwrap();
    assert_eq!(scene.lattice_points().unwrap(), 24);
    let parts = scene.parts(strict(2.0)).unwrap();
    assert_eq!(parts.particles.len(), 24);
    assert!((parts.particles.mass()[0] - 2.0e-3).abs() < 1e-18);
    assert!((min_spacing(parts.particles.x()) - 0.1).abs() < 1e-12);
}

#[test]
fn roles_follow_the_regions_in_2d_and_3d() {
    // 2D: a driven ball in the middle of a box.
    let (dx, r) = (0.02_f64, 0.2_f64);
    let ball = Region::ball([0.5, 0.5], r).unwrap();
    let parts = LatticeScene::new(Region::cuboid([0.0, 0.0], [1.0, 1.0]).unwrap(), dx, 1.0)
        .unwrap()
        .driven(ball)
        .parts(strict(1.0))
        .unwrap();
    assert_eq!(parts.particles.len(), 2500);
    let mut driven = 0;
    for (x, role) in parts.particles.x().iter().zip(parts.particles.role()) {
        let inside = ((x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2)).sqrt() <= r;
        assert_eq!(*role == Role::Driven, inside, "{x:?}");
        driven += inside as usize;
    }
    // The ball's area in cells, within its perimeter in cells.
    let area = std::f64::consts::PI * r * r / (dx * dx);
    assert!((driven as f64 - area).abs() < 2.0 * std::f64::consts::PI * r / dx);
    assert_eq!(
        driven % 4,
        0,
        "a ball centred on a cell corner is symmetric"
    );

    // 3D: a ball fill with a driven half-space and an excluded box.
    let parts = LatticeScene::new(Region::ball([0.0, 0.0, 0.0], 0.5).unwrap(), 0.1, 1.0)
        .unwrap()
        .lattice_origin([0.0, 0.0, 0.0])
        .driven(Region::half_space([-0.2, 0.0, 0.0], [-1.0, 0.0, 0.0]).unwrap())
        .exclude(Region::cuboid([0.0, 0.0, 0.0], [0.2, 0.2, 0.2]).unwrap())
        .parts(strict(1.0))
        .unwrap();
    let x = parts.particles.x();
    for (x, role) in x.iter().zip(parts.particles.role()) {
        assert!(x.iter().map(|c| c * c).sum::<f64>() <= 0.25 + 1e-12);
        assert!(
            !(x.iter().all(|c| (0.0..=0.2).contains(c))),
            "{x:?} excluded"
        );
        assert_eq!(*role == Role::Driven, x[0] <= -0.2, "{x:?}");
    }
    // Lattice points (i + 1/2) 0.1 in the ball of radius 0.5, less the 8 excluded.
    let mut expected = 0;
    for i in -5..5 {
        for j in -5..5 {
            for k in -5..5 {
                let c = [i, j, k].map(|m| (m as f64 + 0.5) * 0.1);
                expected += (c.iter().map(|c| c * c).sum::<f64>() <= 0.25) as usize;
            }
        }
    }
    assert_eq!(x.len(), expected - 8);
}

#[test]
fn walls_bound_the_fluid_and_must_not_cut_a_particle() {
    let square = || Region::cuboid([0.0, 0.0], [1.0, 1.0]).unwrap();
    // A wall midway between two lattice planes keeps the side it faces.
    let parts = LatticeScene::new(square(), 0.1, 1.0)
        .unwrap()
        .wall(Wall::rigid([0.5, 0.0], [-1.0, 0.0]).unwrap())
        .parts(strict(1.0))
        .unwrap();
    assert_eq!(parts.particles.len(), 50);
    assert!(parts.particles.x().iter().all(|x| x[0] < 0.5));
    assert_eq!(parts.walls().len(), 1);
    let nearest = parts
        .particles
        .x()
        .iter()
        .map(|x| 0.5 - x[0])
        .fold(f64::INFINITY, f64::min);
    assert!((nearest - 0.05).abs() < 1e-12);

    // A wall through a lattice plane of particles is refused.
    let err = LatticeScene::new(square(), 0.1, 1.0)
        .unwrap()
        .wall(Wall::soft([0.45, 0.0], [1.0, 0.0]).unwrap())
        .parts(strict(1.0))
        .unwrap_err();
    assert!(
        matches!(err, Error::WallThroughParticle { wall: 0, distance, .. } if distance.abs() < 1e-12),
        "{err:?}"
    );
    // So is an oblique wall passing within dx/4 of a particle (here through (0.05, 0.05)).
    let err = LatticeScene::new(square(), 0.1, 1.0)
        .unwrap()
        .wall(Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap())
        .wall(Wall::rigid([0.05, 0.05], [1.0, -1.0]).unwrap())
        .parts(strict(1.0))
        .unwrap_err();
    assert!(
        matches!(err, Error::WallThroughParticle { wall: 1, .. }),
        "{err:?}"
    );

    // Two perpendicular walls meeting at a corner: MirrorWalls adds the corner images,
    // so the scene is accepted.
    let parts = LatticeScene::new(square(), 0.1, 1.0)
        .unwrap()
        .wall(Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap())
        .wall(Wall::rigid([0.0, 0.0], [0.0, 1.0]).unwrap())
        .parts(strict(1.0))
        .unwrap();
    assert_eq!(parts.equations.corners().len(), 1);
    parts
        .into_builder(NoSource, 0.13, 1e-5)
        .unwrap()
        .build()
        .unwrap();
    // Two parallel walls closer than two kernel supports (a thin gap) would need images
    // of images: refused once h is known.
    let parts = LatticeScene::new(square(), 0.1, 1.0)
        .unwrap()
        .wall(Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap())
        .wall(Wall::rigid([0.3, 0.0], [-1.0, 0.0]).unwrap())
        .parts(strict(1.0))
        .unwrap();
    let err = parts
        .into_builder(NoSource, 0.13, 1e-5)
        .unwrap()
        .build()
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "walls", .. }),
        "{err:?}"
    );
    // A gap of 0.6 m is wide enough for the cubic spline's support (2h = 0.26 m) but
    // not for the quintic spline's (3h = 0.39 m): the builder checks the kernel it runs.
    let gap = || {
        LatticeScene::new(square(), 0.1, 1.0)
            .unwrap()
            .wall(Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap())
            .wall(Wall::rigid([0.6, 0.0], [-1.0, 0.0]).unwrap())
            .parts(strict(1.0))
            .unwrap()
            .into_builder(NoSource, 0.13, 1e-5)
            .unwrap()
    };
    gap().build().unwrap();
    let err = gap().kernel(QuinticSpline).build().unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "walls", .. }),
        "{err:?}"
    );
}

#[test]
fn bad_scenes_are_errors() {
    let unit = || Region::<f64, 1>::cuboid([0.0], [1.0]).unwrap();
    for dx in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            LatticeScene::new(unit(), dx, 1.0),
            Err(Error::InvalidParameter { name: "dx", .. })
        ));
    }
    assert!(matches!(
        LatticeScene::new(unit(), 0.1, 0.0),
        Err(Error::InvalidParameter { name: "rho0", .. })
    ));
    // Regions: empty, non-finite, degenerate.
    assert!(Region::<f64, 2>::cuboid([0.0, 1.0], [1.0, 1.0]).is_err());
    assert!(Region::<f64, 2>::cuboid([0.0, 0.0], [f64::INFINITY, 1.0]).is_err());
    assert!(Region::<f64, 3>::ball([0.0; 3], 0.0).is_err());
    assert!(Region::<f64, 3>::ball([f64::NAN, 0.0, 0.0], 1.0).is_err());
    assert!(Region::<f64, 2>::half_space([0.0, 0.0], [0.0, 0.0]).is_err());
    // An unbounded fill.
    let half = Region::<f64, 2>::half_space([0.0, 0.0], [1.0, 0.0]).unwrap();
    assert!(matches!(
        LatticeScene::new(half, 0.1, 1.0),
        Err(Error::InvalidParameter { name: "fill", .. })
    ));
    // A box whose face is not on a cell face.
    let err = LatticeScene::new(Region::cuboid([0.0], [1.05]).unwrap(), 0.1, 1.0)
        .unwrap()
        .parts(strict(1.0))
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "box hi", .. }),
        "{err:?}"
    );
    let err = LatticeScene::new(unit(), 0.1, 1.0)
        .unwrap()
        .lattice_origin([0.03])
        .parts(strict(1.0))
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "box lo", .. }),
        "{err:?}"
    );
    // Absurd counts are refused before anything is allocated: 1e15 points here.
    let huge = LatticeScene::new(Region::cuboid([0.0; 3], [100.0; 3]).unwrap(), 1e-3, 1.0).unwrap();
    assert!(matches!(
        huge.lattice_points(),
        Err(Error::TooManyParticles {
            limit: sph_acoustics::lattice::DEFAULT_MAX_PARTICLES,
            ..
        })
    ));
    assert!(matches!(
        huge.parts(strict(1.0)),
        Err(Error::TooManyParticles { .. })
    ));
    let err = LatticeScene::new(unit(), 0.1, 1.0)
        .unwrap()
        .max_particles(9)
        .parts(strict(1.0))
        .unwrap_err();
    assert_eq!(
        err,
        Error::TooManyParticles {
            count: 10.0,
            limit: 9
        }
    );
    // Nothing left to integrate.
    let err = LatticeScene::new(unit(), 0.1, 1.0)
        .unwrap()
        .driven(unit())
        .parts(strict(1.0))
        .unwrap_err();
    assert!(matches!(err, Error::EmptyDomain { .. }), "{err:?}");
    // A sponge outside the domain.
    let outside = SpongeLayer::new([2.0], [1.0], 0.5, 100.0).unwrap();
    let err = LatticeScene::new(unit(), 0.1, 1.0)
        .unwrap()
        .sponge(outside)
        .parts(strict(1.0))
        .unwrap_err();
    assert!(matches!(err, Error::EmptyDomain { .. }), "{err:?}");
    // A sponge too stiff for the time step.
    let stiff = SpongeLayer::new([0.5], [1.0], 0.5, 1e6).unwrap();
    let err = LatticeScene::new(unit(), 0.1, 1.0)
        .unwrap()
        .sponge(stiff)
        .builder(strict(1.0), NoSource, 0.13, 1e-5)
        .unwrap()
        .build()
        .unwrap_err();
    assert!(matches!(err, Error::TimeStepAboveLimit { .. }), "{err:?}");
    // A periodic ball.
    let err = LatticeScene::new(Region::<f64, 2>::ball([0.0, 0.0], 1.0).unwrap(), 0.1, 1.0)
        .unwrap()
        .periodic([true, false])
        .parts(strict(1.0))
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidParameter { name: "fill", .. }),
        "{err:?}"
    );
    let err = LatticeScene::new(unit(), 0.1, 1.0)
        .unwrap()
        .lattice_origin([f64::NAN])
        .parts(strict(1.0))
        .unwrap_err();
    assert!(matches!(err, Error::InvalidParameter { .. }), "{err:?}");
}

/// The equations type of a scene is the plain equations unless it has walls or
/// sponges (checked by the compiler), and the simulation is bitwise the hand-built one.
#[test]
fn a_scene_without_boundaries_is_the_plain_equations() {
    let dx = 0.01;
    let linear = strict(1.0);
    let scene = LatticeScene::new(Region::cuboid([-0.05], [1.0]).unwrap(), dx, 1.0)
        .unwrap()
        .lattice_origin([0.0])
        .driven(Region::half_space([0.0], [-1.0]).unwrap());
    let parts = scene.clone().parts(linear).unwrap();
    let plain: &LinearAcoustics<f64> = &parts.equations;
    assert_eq!(*plain, linear);
    let with_walls = scene
        .clone()
        .wall(Wall::rigid([1.0], [-1.0]).unwrap())
        .parts(linear)
        .unwrap();
    let _: &MirrorWalls<LinearAcoustics<f64>, f64, 1> = &with_walls.equations;
    let layer = SpongeLayer::new([0.8], [1.0], 0.2, 100.0).unwrap();
    let both = scene
        .clone()
        .wall(Wall::rigid([1.0], [-1.0]).unwrap())
        .sponge(layer)
        .parts(linear)
        .unwrap();
    let _: &Sponge<MirrorWalls<LinearAcoustics<f64>, f64, 1>, f64, 1> = &both.equations;
    let _: &Open = &both.domain;

    // The same scene by hand.
    let x: Vec<[f64; 1]> = (-5..100).map(|i| [(i as f64 + 0.5) * dx]).collect();
    let role = (-5..100)
        .map(|i| if i < 0 { Role::Driven } else { Role::Fluid })
        .collect();
    let particles = Particles::at_rest(x, dx, role).unwrap();
    assert_eq!(parts.particles, particles);
    let h = 1.3 * dx;
    let (source, dt) = (
        PlaneWave::new(1.0, 3000.0, 340.0, 1.0, [1.0]).unwrap(),
        0.5 * h / 340.0,
    );
    let mut by_hand = SimulationBuilder::new(particles, linear, source, h, dt)
        .build()
        .unwrap();
    let mut built = parts.into_builder(source, h, dt).unwrap().build().unwrap();
    let a = by_hand.run(200.0 * dt).unwrap();
    let b = built.run(200.0 * dt).unwrap();
    assert_eq!(a.interactions, b.interactions);
    assert_eq!(by_hand.particles(), built.particles());
    assert!(built.particles().drho().iter().any(|d| d.abs() > 1e-7));
}

/// The closed pipe built by the scene builder (as `StandingWave1d` now is) equals the
/// pipe built by hand, particle for particle and step for step, and `StandingWave1d`
/// still rings at the scheme's frequency.
#[test]
fn the_builder_reproduces_the_hand_built_closed_pipe_bitwise() {
    let (dx, n, length) = (0.01, 100usize, 1.0);
    let h = 3.25 * dx;
    let linear = strict(1.0);
    let x: Vec<[f64; 1]> = (0..n).map(|i| [(i as f64 + 0.5) * dx]).collect();
    let mut particles = Particles::at_rest(x, dx, vec![Role::Fluid; n]).unwrap();
    let k = std::f64::consts::PI / length;
    let weights: Vec<f64> = (0..n).map(|i| (k * (i as f64 + 0.5) * dx).cos()).collect();
    for (d, w) in particles.fields_mut().drho.iter_mut().zip(&weights) {
        *d = w / (340.0 * 340.0);
    }
    let walls = vec![
        Wall::rigid([0.0], [1.0]).unwrap(),
        Wall::rigid([length], [-1.0]).unwrap(),
    ];
    let dt = 0.2 * h / 340.0;
    let mut by_hand = SimulationBuilder::new(
        particles.clone(),
        MirrorWalls::new(linear, walls),
        NoSource,
        h,
        dt,
    )
    .build()
    .unwrap();

    let mut parts = LatticeScene::new(Region::cuboid([0.0], [length]).unwrap(), dx, 1.0)
        .unwrap()
        .wall(Wall::rigid([0.0], [1.0]).unwrap())
        .wall(Wall::rigid([length], [-1.0]).unwrap())
        .parts(linear)
        .unwrap();
    parts.set_fields(|x| ((k * x[0]).cos() / (340.0 * 340.0), [0.0]));
    // `set_fields` evaluates cos(k x), the hand-built pipe cos(k (i + 1/2) dx): the
    // same to round-off; copy the exact values for the bitwise comparison.
    for (a, b) in parts.particles.drho().iter().zip(particles.drho()) {
        assert!((a - b).abs() < 1e-14 / (340.0 * 340.0));
    }
    parts
        .particles
        .fields_mut()
        .drho
        .copy_from_slice(particles.drho());
    assert_eq!(parts.particles, particles);
    let mut built = parts
        .into_builder(NoSource, h, dt)
        .unwrap()
        .build()
        .unwrap();
    by_hand.run(500.0 * dt).unwrap();
    built.run(500.0 * dt).unwrap();
    assert_eq!(by_hand.particles(), built.particles());

    let outcome = StandingWave1d::default().run::<f64>().unwrap();
    assert!((outcome.f_measured / outcome.f_scheme - 1.0).abs() < 1e-6);
}

/// A plane wave along x in a box periodic along both axes stays a plane wave: every
/// column of particles equal to round-off, and the wave keeps its amplitude.
#[test]
fn a_periodic_2d_box_keeps_a_plane_wave_plane() {
    let (dx, length, width) = (0.02, 0.5, 0.16);
    let parts = LatticeScene::new(
        Region::cuboid([0.0, 0.0], [length, width]).unwrap(),
        dx,
        1.0,
    )
    .unwrap()
    .periodic([true, true])
    .parts(strict(1.0))
    .unwrap();
    assert_eq!(parts.domain.length(), [length, width]);
    assert_eq!(parts.domain.periodic(), [true, true]);
    let mut parts = parts;
    let k = 2.0 * std::f64::consts::PI / length;
    parts.set_fields(|x| {
        let p = (k * x[0]).sin();
        (p / (340.0 * 340.0), [p / 340.0, 0.0])
    });
    let h = 1.3 * dx;
    let mut sim = parts
        .into_builder(NoSource, h, 0.5 * h / 340.0)
        .unwrap()
        .search(CellList::new())
        .build()
        .unwrap();
    sim.run(0.5 * length / 340.0).unwrap();
    let columns = (width / dx).round() as usize;
    let p = sim.particles();
    let scale = p.drho().iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    assert!(scale > 0.98 / (340.0 * 340.0), "amplitude kept: {scale:e}");
    assert!(scale < 1.02 / (340.0 * 340.0), "amplitude kept: {scale:e}");
    for row in p.drho().chunks(columns) {
        for d in row {
            assert!((d - row[0]).abs() <= 1e-12 * scale);
        }
    }
}

/// f32 compiles and runs, and agrees with f64 to its precision, on a 2D scene with a
/// rigid wall and a driven half-space.
#[test]
fn f32_scenes_run_and_agree_with_f64() {
    fn run<T: Real>() -> Vec<f64> {
        let dx = T::of(0.02);
        let parts = LatticeScene::new(
            Region::cuboid([T::of(-0.1), T::zero()], [T::of(0.6), T::of(0.3)]).unwrap(),
            dx,
            T::one(),
        )
        .unwrap()
        .driven(Region::half_space([T::zero(), T::zero()], [-T::one(), T::zero()]).unwrap())
        .wall(Wall::rigid([T::of(0.6), T::zero()], [-T::one(), T::zero()]).unwrap())
        .parts(
            LinearAcoustics::new(T::one(), T::of(340.0))
                .unwrap()
                .with_linearisation(Linearisation::Strict),
        )
        .unwrap();
        assert_eq!(parts.particles.len(), 35 * 15);
        assert_eq!(parts.particles.fluid_count(), 30 * 15);
        let h = T::of(1.3 * 0.02);
        let source = PlaneWave::new(
            T::one(),
            T::of(4000.0),
            T::of(340.0),
            T::one(),
            [T::one(), T::zero()],
        )
        .unwrap();
        let mut sim = parts
            .into_builder(source, h, T::of(0.5 * 1.3 * 0.02 / 340.0))
            .unwrap()
            .build()
            .unwrap();
        sim.run(T::of(1.5e-3)).unwrap();
        (0..sim.particles().len())
            .map(|i| sim.pressure(i).as_f64())
            .collect()
    }
    let (single, double) = (run::<f32>(), run::<f64>());
    let scale = double.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
    assert!(scale > 0.3, "the wave arrived: {scale}");
    for (a, b) in single.iter().zip(&double) {
        assert!((a - b).abs() < 1e-4 * scale, "{a} vs {b}");
    }
}

/// A 3D scene with a driven ball and absorbing layers on the faces builds and runs.
#[test]
fn a_3d_scene_with_a_driven_ball_and_sponges_runs() {
    let dx = 0.05;
    let mut scene = LatticeScene::new(Region::cuboid([-0.5; 3], [0.5; 3]).unwrap(), dx, 1.0)
        .unwrap()
        .driven(Region::ball([0.0; 3], 0.1).unwrap())
        .sponge(SpongeLayer::new([0.35, 0.0, 0.0], [1.0, 0.0, 0.0], 0.15, 500.0).unwrap());
    for k in 0..3 {
        for sign in [-1.0, 1.0] {
            if k == 0 && sign > 0.0 {
                continue;
            }
            let mut point = [0.0; 3];
            let mut normal = [0.0; 3];
            point[k] = 0.35 * sign;
            normal[k] = sign;
            scene = scene.sponge(SpongeLayer::new(point, normal, 0.15, 500.0).unwrap());
        }
    }
    let parts = scene.parts(strict(1.0)).unwrap();
    assert_eq!(parts.layers().len(), 6);
    let _: &Sponge<LinearAcoustics<f64>, f64, 3> = &parts.equations;
    assert_eq!(parts.particles.len(), 20 * 20 * 20);
    let driven = parts.particles.len() - parts.particles.fluid_count();
    assert_eq!(driven, 32, "lattice points within 2 dx of a cell corner");
    let h = 1.3 * dx;
    let source = PlaneWave::new(1.0, 2000.0, 340.0, 1.0, [1.0, 0.0, 0.0]).unwrap();
    let mut sim = parts
        .into_builder(source, h, 0.3 * h / 340.0)
        .unwrap()
        .search(CellList::new())
        .build()
        .unwrap();
    sim.run(5e-4).unwrap();
    let p_max = (0..sim.particles().len())
        .filter(|&i| sim.particles().role()[i] == Role::Fluid)
        .map(|i| sim.pressure(i).abs())
        .fold(0.0, f64::max);
    assert!(p_max > 0.1 && p_max.is_finite(), "{p_max}");
}

/// In a 2D duct, rigid side walls midway between lattice rows complete the kernel
/// support exactly: a plane wave from the driven end stays plane to round-off. Without
/// them the duct's edges are particle-deficient free boundaries that scatter the wave
/// across the duct (measured here: spread 1.7e-14 Pa with walls; 1.45 Pa without, the
/// largest pressure 1.82 Pa for a 1 Pa wave), which is why a scene's open sides need
/// walls, sponges or periodic axes.
#[test]
fn side_walls_keep_a_2d_duct_wave_plane_open_edges_do_not() {
    fn spread(with_walls: bool) -> (f64, f64) {
        let dx = 0.02;
        let rows = 15;
        let scene = LatticeScene::new(Region::cuboid([-0.06, 0.0], [1.0, 0.3]).unwrap(), dx, 1.0)
            .unwrap()
            .driven(Region::half_space([0.0, 0.0], [-1.0, 0.0]).unwrap());
        let h = 1.3 * dx;
        let source =
            PlaneWave::new(1.0, 2000.0 * std::f64::consts::PI, 340.0, 1.0, [1.0, 0.0]).unwrap();
        let dt = 0.5 * h / 340.0;
        let pressures: Vec<f64> = if with_walls {
            let parts = scene
                .wall(Wall::rigid([0.0, 0.0], [0.0, 1.0]).unwrap())
                .wall(Wall::rigid([0.0, 0.3], [0.0, -1.0]).unwrap())
                .parts(strict(1.0))
                .unwrap();
            let mut sim = parts.into_builder(source, h, dt).unwrap().build().unwrap();
            sim.run(2e-3).unwrap();
            (0..sim.particles().len())
                .map(|i| sim.pressure(i))
                .collect()
        } else {
            let parts = scene.parts(strict(1.0)).unwrap();
            let mut sim = parts.into_builder(source, h, dt).unwrap().build().unwrap();
            sim.run(2e-3).unwrap();
            (0..sim.particles().len())
                .map(|i| sim.pressure(i))
                .collect()
        };
        let amplitude = pressures.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
        let worst = pressures
            .chunks(rows)
            .map(|column| {
                let (lo, hi) = column
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(*p), b.max(*p)));
                hi - lo
            })
            .fold(0.0, f64::max);
        (worst, amplitude)
    }
    let (walled, amplitude) = spread(true);
    assert!(amplitude > 0.9, "{amplitude}");
    assert!(walled < 1e-12 * amplitude, "{walled:e}");
    let (open, amplitude) = spread(false);
    assert!(open > 0.05 * amplitude, "{open:e} of {amplitude}");
}
