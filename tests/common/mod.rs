//! Scenes shared by the distributed tests (`tests/distributed.rs` on threads,
//! `tests/mpi_ranks.rs` over MPI): each a builder that every rank makes for itself.

#![allow(dead_code)]

use sph_acoustics::lattice::{LatticeScene, Region};
use sph_acoustics::*;

/// A Gaussian density pulse of width `width` (m) at `centre`.
pub fn pulse<const D: usize>(x: &[f64; D], centre: [f64; D], width: f64) -> f64 {
    let r2: f64 = (0..D).map(|k| (x[k] - centre[k]).powi(2)).sum();
    1e-3 * (-r2 / (width * width)).exp()
}

/// Strictly linear air.
pub fn strict() -> LinearAcoustics<f64> {
    LinearAcoustics::new(1.2, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict)
}

/// A 2D strip of 50 x 20 particles driven by a 2 kHz plane wave from its left end,
/// standard SPH at h/dx 1.3, `courant` = c0 dt / h.
pub fn driven_strip_2d(
    courant: f64,
) -> SimulationBuilder<
    f64,
    2,
    CubicSpline,
    CellList,
    impl AcousticEquations<f64, 2>,
    LeapFrog<f64, 2>,
    PlaneWave<f64, 2>,
    Open,
> {
    let dx = 0.01;
    let h = 1.3 * dx;
    let wave = PlaneWave::new(
        1.0,
        2.0 * std::f64::consts::PI * 2000.0,
        340.0,
        1.2,
        [1.0, 0.0],
    );
    LatticeScene::new(Region::cuboid([0.0, 0.0], [0.5, 0.2]).unwrap(), dx, 1.2)
        .unwrap()
        .driven(Region::cuboid([0.0, 0.0], [0.04, 0.2]).unwrap())
        .builder(strict(), wave.unwrap(), h, courant * h / 340.0)
        .unwrap()
        .search(CellList::new())
}

/// A 3D box of 32 x 6 x 6 particles with a pulse, the adjoint-corrected operators
/// (a halo two supports deep).
pub fn corrected_box_3d() -> SimulationBuilder<
    f64,
    3,
    CubicSpline,
    CellList,
    impl AcousticEquations<f64, 3>,
    LeapFrog<f64, 3>,
    NoSource,
    Open,
> {
    let dx = 0.01;
    let h = 1.3 * dx;
    let mut parts = LatticeScene::new(
        Region::cuboid([0.0, 0.0, 0.0], [0.32, 0.06, 0.06]).unwrap(),
        dx,
        1.2,
    )
    .unwrap()
    .parts(AdjointCorrectedAcoustics::new(1.2, 340.0).unwrap())
    .unwrap();
    parts.set_fields(|x| (pulse(x, [0.06, 0.03, 0.03], 0.02), [0.0; 3]));
    parts
        .into_builder(NoSource, h, 0.3 * h / 340.0)
        .unwrap()
        .search(CellList::new())
}

/// A 2D box periodic along both axes, with a pulse across its seam.
pub fn periodic_box_2d() -> SimulationBuilder<
    f64,
    2,
    CubicSpline,
    CellList,
    impl AcousticEquations<f64, 2>,
    LeapFrog<f64, 2>,
    NoSource,
    PeriodicBox<f64, 2>,
> {
    let dx = 0.01;
    let h = 1.5 * dx;
    let mut parts = LatticeScene::new(Region::cuboid([0.0, 0.0], [0.5, 0.12]).unwrap(), dx, 1.2)
        .unwrap()
        .periodic([true, true])
        .parts(strict())
        .unwrap();
    parts.set_fields(|x| (pulse(x, [0.02, 0.06], 0.03), [0.0; 2]));
    parts
        .into_builder(NoSource, h, 0.3 * h / 340.0)
        .unwrap()
        .search(CellList::new())
}

/// A 1D line of 400 fluid particles driven by a loud 1 kHz tone, the paper's
/// linearisation: the particles move by about 0.04 dx, and those on the cuts between
/// slabs cross them back and forth.
pub fn moving_line_1d() -> SimulationBuilder<
    f64,
    1,
    CubicSpline,
    CellList,
    LinearAcoustics<f64>,
    LeapFrog<f64, 1>,
    PlaneWave<f64, 1>,
    Open,
> {
    let dx = 0.002;
    let h = 1.3 * dx;
    let x: Vec<[f64; 1]> = (-10..400).map(|i| [i as f64 * dx]).collect();
    let role = x
        .iter()
        .map(|x| {
            if x[0] < 0.0 {
                Role::Driven
            } else {
                Role::Fluid
            }
        })
        .collect();
    SimulationBuilder::new(
        Particles::at_rest(x, 1.2 * dx, role).unwrap(),
        LinearAcoustics::new(1.2, 340.0).unwrap(),
        PlaneWave::new(
            200.0,
            2.0 * std::f64::consts::PI * 1000.0,
            340.0,
            1.2,
            [1.0],
        )
        .unwrap(),
        h,
        0.2 * h / 340.0,
    )
    .search(CellList::new())
}

/// A 2D box of `nx` by 20 particles with a pulse, standard SPH, `courant` = c0 dt / h.
pub fn small_box_2d(
    nx: usize,
    courant: f64,
) -> SimulationBuilder<
    f64,
    2,
    CubicSpline,
    CellList,
    impl AcousticEquations<f64, 2>,
    LeapFrog<f64, 2>,
    NoSource,
    Open,
> {
    let dx = 0.01;
    let h = 1.3 * dx;
    let mut parts = LatticeScene::new(
        Region::cuboid([0.0, 0.0], [nx as f64 * dx, 0.2]).unwrap(),
        dx,
        1.2,
    )
    .unwrap()
    .parts(strict())
    .unwrap();
    parts.set_fields(|x| (pulse(x, [0.05, 0.1], 0.03), [0.0; 2]));
    parts
        .into_builder(NoSource, h, courant * h / 340.0)
        .unwrap()
        .search(CellList::new())
}
