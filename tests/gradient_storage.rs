//! `SimulationBuilder::gradient_storage`: stored and evaluated kernel gradients give
//! bitwise the same run; only the cost differs.

use sph_acoustics::*;

fn run(storage: GradientStorage) -> (Vec<f64>, GradientStorage, usize) {
    let (side, dx) = (30, 0.01);
    let x: Vec<[f64; 2]> = (0..side * side)
        .map(|i| [(i % side) as f64 * dx, (i / side) as f64 * dx])
        .collect();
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
    let particles = Particles::at_rest(x, 1.2 * dx * dx, role).unwrap();
    let h = 1.3 * dx;
    let omega = 2.0 * std::f64::consts::PI * 343.0 / (20.0 * dx);
    let mut sim = SimulationBuilder::new(
        particles,
        LinearAcoustics::new(1.2, 343.0).unwrap(),
        PlaneWave::new(1.0, omega, 343.0, 1.2, [1.0, 0.0]).unwrap(),
        h,
        0.5 * h / 343.0,
    )
    .search(CellList::new())
    .gradient_storage(storage)
    .build()
    .unwrap();
    sim.run(40.0 * 0.5 * h / 343.0).unwrap();
    (
        sim.particles().drho().to_vec(),
        sim.pairs().storage(),
        sim.pairs().factors().len(),
    )
}

#[test]
fn stored_and_evaluated_gradients_give_the_same_run() {
    let (stored, storage, kept) = run(GradientStorage::Stored);
    assert_eq!(storage, GradientStorage::Stored);
    assert!(kept > 0, "a stored list keeps its gradients");
    let (evaluated, storage, kept) = run(GradientStorage::OnTheFly);
    assert_eq!(storage, GradientStorage::OnTheFly);
    assert_eq!(kept, 0, "an evaluating list keeps none");
    let (auto, _, _) = run(GradientStorage::Auto);
    assert!(stored.iter().any(|&d| d != 0.0));
    assert_eq!(stored, evaluated);
    assert_eq!(stored, auto);
}
