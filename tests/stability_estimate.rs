//! The builder's cheap stability estimate (`BUILD_ITERATIONS` applications of the
//! operator) against the full estimate (100 Lanczos iterations, converged from below) on
//! the kinds of scene the crate ships: the pipe, free 2D and 3D lattices (whose corners
//! and edges carry the fastest modes), driven regions, mirror walls, periodic boxes and
//! other kernels (the fourth-order cubic spline included). The limit it reports must
//! never be above the full estimate's and must be within 5% of it:
//! `omega_full <= omega_upper <= omega_full / 0.95`.

use sph_acoustics::lattice::{LatticeScene, Region};
use sph_acoustics::stability::BUILD_ITERATIONS;
use sph_acoustics::*;

const FULL: usize = 100;

fn strict() -> LinearAcoustics<f64> {
    LinearAcoustics::new(1.0, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict)
}

/// Checks the built limit of `sim` against its full estimate; returns
/// `omega_upper / omega_full`.
fn check<const D: usize, K, N, E, I, S, B>(
    name: &str,
    sim: &mut Simulation<f64, D, K, N, E, I, S, B>,
) -> f64
where
    K: Kernel<f64, D>,
    N: NeighborSearch<f64, D>,
    E: AcousticEquations<f64, D>,
    I: Integrator<f64, D>,
    S: Source<f64, D>,
    B: sph_acoustics::neighbor::Domain<f64, D>,
{
    check_within(name, sim, 0.95)
}

/// [`check`] with the limit at least `accuracy` of the full estimate's.
fn check_within<const D: usize, K, N, E, I, S, B>(
    name: &str,
    sim: &mut Simulation<f64, D, K, N, E, I, S, B>,
    accuracy: f64,
) -> f64
where
    K: Kernel<f64, D>,
    N: NeighborSearch<f64, D>,
    E: AcousticEquations<f64, D>,
    I: Integrator<f64, D>,
    S: Source<f64, D>,
    B: sph_acoustics::neighbor::Domain<f64, D>,
{
    let limit = sim
        .stability_limit()
        .expect("checked build records a limit");
    assert!(limit.self_adjoint, "{name}");
    let full = sim.estimate_max_frequency(FULL);
    let ratio = limit.omega_max / full;
    assert!(
        limit.omega_lower <= full * (1.0 + 1e-9),
        "{name}: lower {} full {full}",
        limit.omega_lower
    );
    assert!(
        ratio >= 1.0,
        "{name}: the limit is above the full estimate's ({ratio})"
    );
    assert!(
        ratio <= 1.0 / accuracy,
        "{name}: the limit is more than {:.0}% below ({ratio})",
        100.0 * (1.0 - accuracy)
    );
    ratio
}

#[test]
fn pipe() {
    for dx in [0.1, 0.04] {
        let mut sim = Pipe1d {
            dx,
            ..Pipe1d::table1()
        }
        .build::<f64>()
        .unwrap();
        check("pipe", &mut sim);
    }
}

fn free_lattice<const D: usize>(
    name: &str,
    side: f64,
    h_ratio: f64,
    driven: Option<Region<f64, D>>,
) -> f64 {
    let dx = 0.1;
    let mut scene =
        LatticeScene::new(Region::cuboid([0.0; D], [side; D]).unwrap(), dx, 1.0).unwrap();
    if let Some(region) = driven {
        scene = scene.driven(region);
    }
    let h = h_ratio * dx;
    let mut sim = scene
        .builder(strict(), NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .build()
        .unwrap();
    check(name, &mut sim)
}

#[test]
fn free_2d_lattices() {
    for (side, h_ratio) in [(2.4, 1.3), (6.0, 1.3), (6.0, 2.0), (3.0, 1.0)] {
        free_lattice::<2>("2D", side, h_ratio, None);
    }
    // A free disc: edges at every angle.
    let dx = 0.1;
    let h = 1.3 * dx;
    let mut sim = LatticeScene::new(Region::ball([0.0, 0.0], 2.0).unwrap(), dx, 1.0)
        .unwrap()
        .builder(strict(), NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .build()
        .unwrap();
    check("disc", &mut sim);
}

#[test]
fn free_3d_lattices() {
    for (side, h_ratio) in [(1.2, 1.3), (1.6, 2.0)] {
        free_lattice::<3>("3D", side, h_ratio, None);
    }
}

#[test]
fn driven_regions() {
    free_lattice::<2>(
        "2D strip",
        4.0,
        1.3,
        Some(Region::cuboid([0.0, 0.0], [0.4, 4.0]).unwrap()),
    );
    free_lattice::<2>(
        "2D ball",
        4.0,
        2.0,
        Some(Region::ball([2.0, 2.0], 0.35).unwrap()),
    );
    free_lattice::<3>(
        "3D ball",
        1.6,
        1.3,
        Some(Region::ball([0.8, 0.8, 0.8], 0.25).unwrap()),
    );
}

#[test]
fn walls_and_periodic_boxes() {
    let dx = 0.1;
    let h = 1.3 * dx;
    let mut walled = LatticeScene::new(Region::cuboid([0.0, 0.0], [3.0, 3.0]).unwrap(), dx, 1.0)
        .unwrap()
        .wall(Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap())
        .wall(Wall::rigid([0.0, 0.0], [0.0, 1.0]).unwrap())
        .builder(strict(), NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .build()
        .unwrap();
    check("walls", &mut walled);
    let h = 2.0 * dx;
    let mut periodic = LatticeScene::new(Region::cuboid([0.0, 0.0], [3.0, 2.0]).unwrap(), dx, 1.0)
        .unwrap()
        .periodic([true, true])
        .builder(strict(), NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .build()
        .unwrap();
    check("periodic", &mut periodic);
    let mut half = LatticeScene::new(Region::cuboid([0.0, 0.0], [3.0, 2.0]).unwrap(), dx, 1.0)
        .unwrap()
        .periodic([true, false])
        .builder(strict(), NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .build()
        .unwrap();
    check("periodic along x", &mut half);
}

#[test]
fn other_kernels() {
    let dx = 0.1;
    let h = 1.5 * dx;
    let scene =
        || LatticeScene::new(Region::cuboid([0.0, 0.0], [3.0, 3.0]).unwrap(), dx, 1.0).unwrap();
    let mut wendland = scene()
        .builder(strict(), NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .kernel(WendlandC2)
        .build()
        .unwrap();
    check("Wendland C2", &mut wendland);
    let mut quintic = scene()
        .builder(strict(), NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .kernel(QuinticSpline)
        .build()
        .unwrap();
    check("quintic", &mut quintic);
    let mut fourth_order = scene()
        .builder(strict(), NoSource, 2.0 * dx, 0.05 * h / 340.0)
        .unwrap()
        .kernel(FourthOrder::new(CubicSpline))
        .build()
        .unwrap();
    check("fourth-order cubic", &mut fourth_order);
}

/// A step between the first estimate's limit and its lower bound's is settled by the
/// longer estimates: accepted below the converged limit, refused above it; a step well
/// below or well above needs only the first.
#[test]
fn steps_near_the_limit_are_refined() {
    let pipe = Pipe1d {
        dx: 0.1,
        ..Pipe1d::table1()
    };
    let mut sim = pipe.build::<f64>().unwrap();
    let first = sim.stability_limit().unwrap();
    assert_eq!(first.iterations, BUILD_ITERATIONS);
    let converged = first.omega_dt_max / sim.estimate_max_frequency(100);
    let lower_bound_limit = first.omega_dt_max / first.omega_lower;
    assert!(first.dt_max < converged && converged < lower_bound_limit);
    let at = |dt: f64| {
        let courant = dt * pipe.c0 / pipe.h();
        Pipe1d { courant, ..pipe }.build::<f64>()
    };
    let limit = at(0.99 * converged).unwrap().stability_limit().unwrap();
    assert!(limit.iterations > BUILD_ITERATIONS, "{limit:?}");
    assert!(limit.dt_max >= 0.99 * converged && limit.dt_max <= converged);
    assert!(matches!(
        at(1.001 * converged),
        Err(Error::TimeStepAboveLimit { .. })
    ));
    assert!(matches!(
        at(1.01 * lower_bound_limit),
        Err(Error::TimeStepAboveLimit { .. })
    ));
    let limit = at(0.9 * first.dt_max).unwrap().stability_limit().unwrap();
    assert_eq!(limit.iterations, BUILD_ITERATIONS);
}

/// How close the cheap estimate comes for the lattice-tuned kernel with the adjoint
/// corrected operators: its spectrum's top is a dense band of bulk modes, so the first
/// estimate's residual is larger (measured: the limit 2.2-4.4% below the full estimate's, 5.9% on
/// the free square); a step in between goes to the longer estimates.
const ADJOINT_ACCURACY: f64 = 0.935;

/// The recommended scheme (the lattice-tuned cubic spline with the corrected gradient and
/// its adjoint divergence) is self-adjoint with every boundary: free edges and corners
/// in 2D and 3D, a driven strip, mirror walls (rigid and soft) and a periodic box, and
/// its limit is never above the full estimate's. The corrected difference forms are not
/// self-adjoint.
#[test]
fn adjoint_corrected_scheme_with_every_boundary() {
    let dx = 0.1;
    let h = 1.3 * dx;
    let tuned = LatticeTuned::new(CubicSpline, 1.3).unwrap();
    let adjoint = || {
        AdjointCorrectedAcoustics::new(1.0, 340.0)
            .unwrap()
            .with_linearisation(Linearisation::Strict)
    };
    let dt = 0.5 * dx / 340.0;
    let square = || LatticeScene::new(Region::cuboid([0.0, 0.0], [3.0, 3.0]).unwrap(), dx, 1.0);
    let mut free = square()
        .unwrap()
        .builder(adjoint(), NoSource, h, dt)
        .unwrap()
        .kernel(tuned)
        .build()
        .unwrap();
    check_within("adjoint, free square", &mut free, ADJOINT_ACCURACY);
    let mut driven = square()
        .unwrap()
        .driven(Region::cuboid([0.0, 0.0], [0.4, 3.0]).unwrap())
        .builder(adjoint(), NoSource, h, dt)
        .unwrap()
        .kernel(tuned)
        .build()
        .unwrap();
    check_within("adjoint, driven strip", &mut driven, ADJOINT_ACCURACY);
    let mut walled = square()
        .unwrap()
        .wall(Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap())
        .wall(Wall::soft([0.0, 0.0], [0.0, 1.0]).unwrap())
        .builder(adjoint(), NoSource, h, dt)
        .unwrap()
        .kernel(tuned)
        .build()
        .unwrap();
    check_within("adjoint, walls", &mut walled, ADJOINT_ACCURACY);
    let mut periodic = square()
        .unwrap()
        .periodic([true, true])
        .builder(adjoint(), NoSource, h, dt)
        .unwrap()
        .kernel(tuned)
        .build()
        .unwrap();
    check_within("adjoint, periodic", &mut periodic, ADJOINT_ACCURACY);
    let mut cube = LatticeScene::new(Region::cuboid([0.0; 3], [1.2; 3]).unwrap(), dx, 1.0)
        .unwrap()
        .builder(
            AdjointCorrectedAcoustics::new(1.0, 340.0)
                .unwrap()
                .with_linearisation(Linearisation::Strict),
            NoSource,
            h,
            dt,
        )
        .unwrap()
        .kernel(tuned)
        .build()
        .unwrap();
    check_within("adjoint, free cube", &mut cube, ADJOINT_ACCURACY);

    let corrected = CorrectedAcoustics::new(1.0, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let difference_forms = square()
        .unwrap()
        .builder(corrected, NoSource, h, 0.05 * h / 340.0)
        .unwrap()
        .kernel(tuned)
        .build()
        .unwrap();
    assert!(!difference_forms.stability_limit().unwrap().self_adjoint);
}
