//! The adjoint corrected operators with mirror walls: the energy rate of the
//! semi-discrete strictly linear scheme vanishes for any state (the divergence stays the
//! negative adjoint of the gradient), walls and their images included.

use sph_acoustics::neighbor::{AllPairs, NeighborList, NeighborSearch, Open, PairList};
use sph_acoustics::*;

fn scene(side: usize, dx: f64, seed: u64, jitter: f64, rot: f64) -> Particles<f64, 2> {
    let mut state = seed;
    let mut random = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let (c, s) = (rot.cos(), rot.sin());
    let x: Vec<[f64; 2]> = (0..side * side)
        .map(|k| {
            let (i, j) = (
                (k % side) as f64 - side as f64 / 2.0,
                (k / side) as f64 + 0.5,
            );
            let p = [(i + jitter * random()) * dx, (j + jitter * random()) * dx];
            [c * p[0] - s * p[1], s * p[0] + c * p[1]]
        })
        .filter(|p| p[1] > 0.3 * dx && p[0] > -6.0 * dx)
        .collect();
    let n = x.len();
    let mut particles = Particles::at_rest(x, 1.2 * dx * dx, vec![Role::Fluid; n]).unwrap();
    let fields = particles.fields_mut();
    for k in 0..n {
        fields.drho[k] = 1e-3 * random();
        fields.u[k] = [0.1 * random(), 0.1 * random()];
    }
    particles
}

fn defect(particles: &Particles<f64, 2>, walls: Vec<Wall<f64, 2>>) -> (f64, f64) {
    let (rho0, c0, dx) = (1.2, 343.0, 0.01);
    let h = 1.3 * dx;
    let kernel = LatticeTuned::new(CubicSpline, 1.3).unwrap();
    let mut eq = MirrorWalls::new(
        AdjointCorrectedAcoustics::new(rho0, c0)
            .unwrap()
            .with_linearisation(Linearisation::Strict),
        walls,
    );
    let mut neighbors = NeighborList::new();
    let support = Kernel::<f64, 2>::support_radius(&kernel, h);
    AllPairs.find(particles.x(), support, &mut neighbors);
    eq.update_geometry(&GeometryContext {
        kernel: &kernel,
        h,
        domain: &Open,
        particles,
        neighbors: &neighbors,
        images: None,
    });
    let mut pairs = PairList::new();
    pairs.build(&neighbors, particles.role());
    pairs.update_gradients(&kernel, h, &Open, particles.x());
    let context = PairContext {
        kernel: &kernel,
        h,
        neighbors: &neighbors,
        pairs: &pairs,
    };
    let n = particles.len();
    let mut engine = PairEngine::new();
    let (mut dr, mut du) = (vec![0.0; n], vec![[0.0; 2]; n]);
    engine.density_rate(&eq, &context, particles, &mut dr);
    engine.velocity_rate(&eq, &context, particles, &mut du);
    let volume = 1.2 * dx * dx / rho0;
    let (mut sum, mut scale) = (0.0, 0.0);
    for k in 0..n {
        let p = c0 * c0 * particles.drho()[k];
        let u = particles.u()[k];
        let a = p * dr[k] / rho0;
        let b = rho0 * (u[0] * du[k][0] + u[1] * du[k][1]);
        sum += volume * (a + b);
        scale += volume * (a.abs() + b.abs());
    }
    (sum, scale)
}

/// The adjoint corrected operators keep the energy with mirror walls on any
/// arrangement: on an aligned lattice, a jittered one and a lattice rotated against the
/// wall, for rigid and soft walls and a corner of two. The image of particle `j` carries
/// the mirrored `L_j u_j` (`PairEquation::image_values`); with `L_j` applied to the
/// mirrored velocity instead, the rate was 7.5e-4 (jittered) and 1.9e-4 (rotated) of
/// its scale.
#[test]
fn walls_keep_the_adjoint_on_any_arrangement() {
    let dx = 0.01;
    for (jitter, rotation, name) in [
        (0.0, 0.0, "lattice"),
        (0.2, 0.0, "jittered"),
        (0.0, 0.3, "rotated lattice"),
    ] {
        let p = scene(16, dx, 3, jitter, rotation);
        let floor = || Wall::rigid([0.0, 0.0], [0.0, 1.0]).unwrap();
        let side = || Wall::rigid([-6.3 * dx, 0.0], [1.0, 0.0]).unwrap();
        for (walls, kind) in [
            (vec![], "no wall"),
            (vec![floor()], "rigid"),
            (vec![Wall::soft([0.0, 0.0], [0.0, 1.0]).unwrap()], "soft"),
            (vec![floor(), side()], "corner"),
        ] {
            let (rate, scale) = defect(&p, walls);
            assert!(scale > 0.0);
            assert!(
                rate.abs() < 1e-12 * scale,
                "{name}, {kind}: dE/dt {rate:e} of {scale:e}"
            );
        }
    }
}
