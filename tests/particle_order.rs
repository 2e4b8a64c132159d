//! `SimulationBuilder::spatial_order`: a scene given in an arbitrary particle order runs
//! sorted into cell order and gives the same answer, mapped back through
//! `Simulation::original_indices`.

use sph_acoustics::*;

/// A 2D lattice with a driven strip on the left, in the order `order` (`order[k]` is the
/// lattice index of particle `k`).
fn scene(order: &[usize], side: usize, dx: f64) -> Particles<f64, 2> {
    let lattice: Vec<[f64; 2]> = (0..side * side)
        .map(|i| [(i % side) as f64 * dx, (i / side) as f64 * dx])
        .collect();
    let x: Vec<[f64; 2]> = order.iter().map(|&i| lattice[i]).collect();
    let role = x
        .iter()
        .map(|p| {
            if p[0] < 4.0 * dx {
                Role::Driven
            } else {
                Role::Fluid
            }
        })
        .collect();
    Particles::at_rest(x, 1.2 * dx * dx, role).unwrap()
}

fn run(particles: Particles<f64, 2>, sort: bool, dx: f64) -> (Vec<f64>, Vec<usize>) {
    let h = 1.3 * dx;
    let mut sim = SimulationBuilder::new(
        particles,
        LinearAcoustics::new(1.2, 343.0).unwrap(),
        PlaneWave::new(
            1.0,
            2.0 * std::f64::consts::PI * 343.0 / (20.0 * dx),
            343.0,
            1.2,
            [1.0, 0.0],
        )
        .unwrap(),
        h,
        0.5 * h / 343.0,
    )
    .search(CellList::new())
    .spatial_order(sort)
    .build()
    .unwrap();
    sim.run(60.0 * 0.5 * h / 343.0).unwrap();
    (
        sim.particles().drho().to_vec(),
        sim.original_indices().to_vec(),
    )
}

#[test]
fn a_shuffled_scene_sorted_gives_the_lattice_answer() {
    let (side, dx) = (40, 0.01);
    let n = side * side;
    let lattice_order: Vec<usize> = (0..n).collect();
    // A deterministic shuffle: multiplication by a unit modulo n.
    let shuffled: Vec<usize> = (0..n).map(|k| (k * 1031 + 7) % n).collect();
    let mut seen = vec![false; n];
    shuffled.iter().for_each(|&i| seen[i] = true);
    assert!(seen.iter().all(|&s| s), "the shuffle is a permutation");

    let (reference, identity) = run(scene(&lattice_order, side, dx), false, dx);
    assert_eq!(identity, lattice_order);
    let (sorted, original) = run(scene(&shuffled, side, dx), true, dx);
    assert_ne!(
        original,
        (0..n).collect::<Vec<_>>(),
        "the particles were reordered"
    );
    let scale = reference.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    assert!(scale > 0.0);
    for (k, &input) in original.iter().enumerate() {
        // Particle k of the sorted run is input particle `input`, lattice point shuffled[input].
        let expected = reference[shuffled[input]];
        assert!(
            (sorted[k] - expected).abs() <= 1e-10 * scale,
            "particle {k}: {} against {expected}",
            sorted[k]
        );
    }
}

#[test]
fn spatial_order_is_off_by_default_and_keeps_the_input_order() {
    let n = 100;
    let order: Vec<usize> = (0..n).map(|k| (k * 37 + 3) % n).collect();
    let (_, original) = run(scene(&order, 10, 0.01), false, 0.01);
    assert_eq!(original, (0..n).collect::<Vec<_>>());
}
