//! The engine against oracles: full-row sums written out, stored against evaluated
//! gradients, the prefetching walk, and thread-count independence.

use super::gradients::StoredGradients;
use super::scatter::{scatter_dispatch, Cell};
use super::*;
use crate::equations::{LinearAcoustics, Linearisation};
use crate::kernel::{CubicSpline, Kernel};
use crate::neighbor::{AllPairs, NeighborList, NeighborSearch, Open, PairList};
use crate::particles::{Particles, Role};

/// The prefetching row walk (taken for lists of at least `PREFETCH_MIN_BYTES` of
/// factors) gives bitwise the rates of the plain one, prefetches past the list's end
/// included.
#[test]
fn prefetching_walk_gives_bitwise_the_same_rates() {
    fn check<const D: usize>() {
        let h = 0.12;
        let particles = scene::<D>(300, 7 + D as u64);
        let mut full = NeighborList::new();
        crate::neighbor::AllPairs.find(particles.x(), 2.0 * h, &mut full);
        let mut pairs = PairList::<f64, D>::new();
        pairs.build(&full, particles.role());
        pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
        assert!(pairs.gradients_stored() && pairs.pair_count() > 1000);
        let n = particles.len();
        let eq = LinearAcoustics::new(1.2, 340.0).unwrap();
        let state = |k: usize| ParticleState {
            x: particles.x()[k],
            u: particles.u()[k],
            drho: particles.drho()[k],
            mass: particles.mass()[k],
            index: k,
        };
        let continuity: Vec<_> = (0..n)
            .map(|k| Cell {
                values: PairEquation::<f64, D, Continuity>::initialize(&eq, &state(k)),
                sum: 0.0,
            })
            .collect();
        let momentum: Vec<_> = (0..n)
            .map(|k| Cell {
                values: PairEquation::<f64, D, Momentum>::initialize(&eq, &state(k)),
                sum: [0.0; D],
            })
            .collect();
        let rates = |prefetch: bool| {
            let g = StoredGradients {
                factors: pairs.factors(),
                prefetch,
                domain: &Open,
                x: particles.x(),
                firsts: pairs.firsts(),
                indices: pairs.indices(),
            };
            let (mut density, mut velocity) = (continuity.clone(), momentum.clone());
            // SAFETY: the list was built for these `n` particles.
            unsafe {
                scatter_dispatch::<f64, D, Continuity, _, _>(
                    &eq,
                    &g,
                    pairs.offsets(),
                    pairs.indices(),
                    0..n,
                    &mut density,
                );
                scatter_dispatch::<f64, D, Momentum, _, _>(
                    &eq,
                    &g,
                    pairs.offsets(),
                    pairs.indices(),
                    0..n,
                    &mut velocity,
                );
            }
            let bits: Vec<u64> = density
                .iter()
                .map(|c| c.sum)
                .chain(velocity.iter().flat_map(|c| c.sum))
                .map(|v| v.to_bits())
                .collect();
            assert!(density.iter().any(|c| c.sum != 0.0));
            bits
        };
        assert_eq!(rates(true), rates(false));
    }
    check::<1>();
    check::<2>();
    check::<3>();
}

/// A deterministic scatter of particles in `[0, 1)^D` with mixed roles and fields.
fn scene<const D: usize>(n: usize, seed: u64) -> Particles<f64, D> {
    let mut state = seed;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let x: Vec<[f64; D]> = (0..n).map(|_| core::array::from_fn(|_| next())).collect();
    let u: Vec<[f64; D]> = (0..n)
        .map(|_| core::array::from_fn(|_| next() - 0.5))
        .collect();
    let drho = (0..n).map(|_| 0.01 * (next() - 0.5)).collect();
    let mass = (0..n).map(|_| 0.5 + next()).collect();
    let role = (0..n)
        .map(|_| {
            if next() < 0.3 {
                Role::Driven
            } else {
                Role::Fluid
            }
        })
        .collect();
    Particles::new(x, u, drho, mass, role).unwrap()
}

/// The paper's eqs (10)-(11), or their kernel-corrected form, summed row by row over the
/// full list with `M_i^{-1}` applied to every gradient: the oracle of the engine.
fn full_row_rates<const D: usize>(
    particles: &Particles<f64, D>,
    full: &NeighborList,
    h: f64,
    linearisation: Linearisation,
    corrected: bool,
) -> (Vec<f64>, Vec<[f64; D]>) {
    let (rho0, c0) = (1.2, 340.0);
    let (x, u, drho, mass) = (
        particles.x(),
        particles.u(),
        particles.drho(),
        particles.mass(),
    );
    let rho = |k: usize| match linearisation {
        Linearisation::Paper => rho0 + drho[k],
        Linearisation::Strict => rho0,
    };
    let pressure = |k: usize| c0 * c0 * drho[k];
    let n = particles.len();
    let (mut density, mut velocity) = (vec![0.0; n], vec![[0.0; D]; n]);
    for i in (0..n).filter(|&i| particles.role()[i] == Role::Fluid) {
        let grad = |j: usize| {
            let xij: [f64; D] = core::array::from_fn(|k| x[i][k] - x[j][k]);
            let r = xij.iter().map(|c| c * c).sum::<f64>().sqrt();
            (xij, Kernel::<f64, D>::gradient(&CubicSpline, xij, r, h))
        };
        // M_i = -sum_j V_j x_ij (x) grad_i W_ij, inverted by Gauss-Jordan.
        let mut m_inv = [[0.0; D]; D];
        for (a, row) in m_inv.iter_mut().enumerate() {
            row[a] = 1.0;
        }
        if corrected {
            let mut m = [[0.0; D]; D];
            for &j in full.neighbors(i) {
                let j = j as usize;
                let (xij, g) = grad(j);
                for a in 0..D {
                    for b in 0..D {
                        m[a][b] -= mass[j] / rho(j) * xij[a] * g[b];
                    }
                }
            }
            for c in 0..D {
                let pivot = m[c][c];
                for k in 0..D {
                    m[c][k] /= pivot;
                    m_inv[c][k] /= pivot;
                }
                for r in (0..D).filter(|&r| r != c) {
                    let f = m[r][c];
                    for k in 0..D {
                        m[r][k] -= f * m[c][k];
                        m_inv[r][k] -= f * m_inv[c][k];
                    }
                }
            }
        }
        let apply = |g: [f64; D]| -> [f64; D] {
            core::array::from_fn(|a| (0..D).map(|b| m_inv[a][b] * g[b]).sum())
        };
        let (mut sd, mut su) = (0.0, [0.0; D]);
        for &j in full.neighbors(i) {
            let j = j as usize;
            let g = apply(grad(j).1);
            let uij_dot_g: f64 = (0..D).map(|k| (u[i][k] - u[j][k]) * g[k]).sum();
            sd += mass[j] / rho(j) * uij_dot_g;
            for k in 0..D {
                su[k] -= if corrected {
                    mass[j] / rho(j) * (pressure(j) - pressure(i)) / rho(i) * g[k]
                } else {
                    let p_over_rho2 = |l: usize| pressure(l) / (rho(l) * rho(l));
                    mass[j] * (p_over_rho2(i) + p_over_rho2(j)) * g[k]
                };
            }
        }
        density[i] = rho(i) * sd;
        velocity[i] = su;
    }
    (density, velocity)
}

/// The largest difference between two rate vectors, relative to the largest rate.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0);
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

fn engine_matches_full_rows<const D: usize>(linearisation: Linearisation, corrected: bool) {
    let particles = scene::<D>(300, 7 + D as u64);
    let h = 0.12;
    let mut full = NeighborList::new();
    AllPairs.find(particles.x(), 2.1 * h, &mut full);
    let (a_density, a_velocity) = full_row_rates(&particles, &full, h, linearisation, corrected);
    let (b_density, b_velocity, count) = if corrected {
        let eq = crate::CorrectedAcoustics::new(1.2, 340.0)
            .unwrap()
            .with_linearisation(linearisation);
        evaluate_rates(&eq, &CubicSpline, h, &particles, &full)
    } else {
        let eq = LinearAcoustics::new(1.2, 340.0)
            .unwrap()
            .with_linearisation(linearisation);
        evaluate_rates(&eq, &CubicSpline, h, &particles, &full)
    };
    let fluid_entries: usize = (0..particles.len())
        .filter(|&i| particles.role()[i] == Role::Fluid)
        .map(|i| full.neighbors(i).len())
        .sum();
    assert_eq!(
        count,
        2 * fluid_entries as u64,
        "both rates count every fluid row"
    );
    // The corrected rates sum M_i^{-1} g u_ij as trace(M_i^{-1} sum u_ij g^T): the same
    // to round-off amplified by the condition of M_i.
    let tolerance = if corrected { 1e-11 } else { 1e-13 };
    let d = relative_difference(&a_density, &b_density);
    assert!(
        d <= tolerance,
        "density D={D} {linearisation:?} kgc={corrected}: {d:e}"
    );
    let flat = |v: &[[f64; D]]| v.iter().flatten().copied().collect::<Vec<_>>();
    let d = relative_difference(&flat(&a_velocity), &flat(&b_velocity));
    assert!(
        d <= tolerance,
        "velocity D={D} {linearisation:?} kgc={corrected}: {d:e}"
    );
    for i in (0..particles.len()).filter(|&i| particles.role()[i] == Role::Driven) {
        assert_eq!((b_density[i], b_velocity[i]), (0.0, [0.0; D]));
    }
}

/// The parallel pair loops give bitwise the same rates on 1, 2 and 3 threads, and
/// agree with the serial loop and the full rows to round-off. The list is long
/// enough for the parallel path.
#[cfg(feature = "parallel")]
#[test]
fn parallel_rates_are_bitwise_independent_of_the_thread_count() {
    use crate::neighbor::{CellList, GradientStorage};
    let eq = LinearAcoustics::new(1.2, 340.0).unwrap();
    // A jittered lattice in row order (the parallel blocks need a spatial order).
    let random = scene::<2>(12_100, 3);
    let side = 110;
    let x = (0..side * side)
        .map(|m| {
            let jitter = random.x()[m];
            [
                ((m % side) as f64 + 0.3 * jitter[0]) / side as f64,
                ((m / side) as f64 + 0.3 * jitter[1]) / side as f64,
            ]
        })
        .collect();
    let particles = Particles::new(
        x,
        random.u().to_vec(),
        random.drho().to_vec(),
        random.mass().to_vec(),
        random.role().to_vec(),
    )
    .unwrap();
    let h = 1.3 / side as f64;
    let mut full = NeighborList::new();
    CellList::new().find(particles.x(), 2.1 * h, &mut full);
    let mut pairs = PairList::new();
    pairs.build(&full, particles.role());
    assert!(pairs.pair_count() >= crate::neighbor::PARALLEL_MIN_PAIRS);
    let n = particles.len();
    let run_with = |threads: usize, serial: bool, storage| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            super::scatter::FORCE_SERIAL.with(|f| f.set(serial));
            let mut pairs = pairs.clone();
            pairs.set_storage(storage);
            pairs.build(&full, particles.role());
            pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
            let context = PairContext {
                kernel: &CubicSpline,
                h,
                neighbors: &full,
                pairs: &pairs,
            };
            let mut engine = PairEngine::new();
            let (mut a, mut b) = (vec![0.0; n], vec![[0.0; 2]; n]);
            engine.density_rate(&eq, &context, &particles, &mut a);
            engine.velocity_rate(&eq, &context, &particles, &mut b);
            super::scatter::FORCE_SERIAL.with(|f| f.set(false));
            (a, b, pairs.factors().to_vec())
        })
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let bits2 = |v: &[[f64; 2]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    let run = |threads, serial| run_with(threads, serial, GradientStorage::Stored);
    let serial = run(1, true);
    let one = run(1, false);
    // Gradients evaluated in the loops: the same bits, serial and on any thread count.
    for threads in [1, 2, 3] {
        let fly = run_with(threads, false, GradientStorage::OnTheFly);
        assert_eq!(bits(&one.0), bits(&fly.0));
        assert_eq!(bits2(&one.1), bits2(&fly.1));
    }
    let fly = run_with(1, true, GradientStorage::OnTheFly);
    assert_eq!(bits(&serial.0), bits(&fly.0));
    assert_eq!(bits2(&serial.1), bits2(&fly.1));
    assert!(pairs.block_rows() * 2 < n, "several blocks");
    for threads in [2, 3] {
        let parallel = run(threads, false);
        assert_eq!(bits(&one.0), bits(&parallel.0));
        assert_eq!(bits2(&one.1), bits2(&parallel.1));
        assert_eq!(one.2, parallel.2);
    }
    assert_eq!(serial.2, one.2, "gradients are a map: bitwise serial");
    let scale = serial.0.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(serial
        .0
        .iter()
        .zip(&one.0)
        .all(|(a, b)| (a - b).abs() <= 1e-13 * scale));
    let scale = serial
        .1
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(serial
        .1
        .iter()
        .flatten()
        .zip(one.1.iter().flatten())
        .all(|(a, b)| (a - b).abs() <= 1e-13 * scale));
    let (reference, _) = full_row_rates(&particles, &full, h, Linearisation::Paper, false);
    let scale = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(reference
        .iter()
        .zip(&serial.0)
        .all(|(a, b)| (a - b).abs() <= 1e-13 * scale));
}

/// Rates from `storage` at positions `particles.x()` in `domain`.
fn pair_rates<const D: usize, B: crate::neighbor::Domain<f64, D>>(
    storage: crate::neighbor::GradientStorage,
    particles: &Particles<f64, D>,
    full: &NeighborList,
    h: f64,
    domain: &B,
) -> (Vec<u64>, Vec<u64>, bool) {
    let eq = LinearAcoustics::new(1.2, 340.0).unwrap();
    let mut pairs = PairList::with_storage(storage);
    pairs.build(full, particles.role());
    pairs.update_gradients(&CubicSpline, h, domain, particles.x());
    let context = PairContext {
        kernel: &CubicSpline,
        h,
        neighbors: full,
        pairs: &pairs,
    };
    let n = particles.len();
    let mut engine = PairEngine::new();
    let (mut a, mut b) = (vec![0.0; n], vec![[0.0; D]; n]);
    engine.density_rate(&eq, &context, particles, &mut a);
    engine.velocity_rate(&eq, &context, particles, &mut b);
    assert!(a.iter().any(|&v| v != 0.0));
    (
        a.iter().map(|v| v.to_bits()).collect(),
        b.iter().flatten().map(|v| v.to_bits()).collect(),
        pairs.gradients_stored(),
    )
}

/// Gradients evaluated in the rate loops give bitwise the rates of stored ones, in
/// open space and in a periodic box, with rows shorter and longer than a block.
fn on_the_fly_equals_stored<const D: usize>(n: usize, h: f64) {
    use crate::neighbor::{GradientStorage, PeriodicBox};
    let particles = scene::<D>(n, 11 + D as u64);
    let mut full = NeighborList::new();
    AllPairs.find(particles.x(), 2.1 * h, &mut full);
    let stored = pair_rates(GradientStorage::Stored, &particles, &full, h, &Open);
    let fly = pair_rates(GradientStorage::OnTheFly, &particles, &full, h, &Open);
    assert!(stored.2 && !fly.2);
    assert_eq!(stored.0, fly.0, "density rate, open, D = {D}");
    assert_eq!(stored.1, fly.1, "velocity rate, open, D = {D}");
    let ring = PeriodicBox::new([0.0; D], [1.0; D], [true; D]).unwrap();
    AllPairs.find_in(&ring, particles.x(), 2.1 * h, &mut full);
    let stored = pair_rates(GradientStorage::Stored, &particles, &full, h, &ring);
    let fly = pair_rates(GradientStorage::OnTheFly, &particles, &full, h, &ring);
    let open = pair_rates(GradientStorage::OnTheFly, &particles, &full, h, &Open);
    assert_eq!(stored.0, fly.0, "density rate, periodic, D = {D}");
    assert_eq!(stored.1, fly.1, "velocity rate, periodic, D = {D}");
    assert_ne!(open.0, fly.0, "the box is used");
}

#[test]
fn gradients_on_the_fly_give_bitwise_the_stored_rates() {
    // 1D: half rows of ~380 pairs, longer than a block of 256.
    on_the_fly_equals_stored::<1>(3000, 0.1);
    on_the_fly_equals_stored::<1>(300, 0.01);
    on_the_fly_equals_stored::<2>(400, 0.05);
    on_the_fly_equals_stored::<3>(400, 0.1);
}

/// In f32 too, evaluated gradients give the stored ones' rates bit for bit.
#[test]
fn gradients_on_the_fly_in_f32() {
    use crate::neighbor::GradientStorage;
    let wide = scene::<3>(500, 21);
    let f = |v: f64| v as f32;
    let particles = Particles::<f32, 3>::new(
        wide.x().iter().map(|x| x.map(f)).collect(),
        wide.u().iter().map(|u| u.map(f)).collect(),
        wide.drho().iter().map(|&d| f(d)).collect(),
        wide.mass().iter().map(|&m| f(m)).collect(),
        wide.role().to_vec(),
    )
    .unwrap();
    let (eq, h) = (LinearAcoustics::new(1.2_f32, 340.0).unwrap(), 0.08_f32);
    let mut full = NeighborList::new();
    AllPairs.find(particles.x(), 2.1 * h, &mut full);
    let rates = |storage| {
        let mut pairs = PairList::with_storage(storage);
        pairs.build(&full, particles.role());
        pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
        let context = PairContext {
            kernel: &CubicSpline,
            h,
            neighbors: &full,
            pairs: &pairs,
        };
        let n = particles.len();
        let (mut a, mut b) = (vec![0.0_f32; n], vec![[0.0_f32; 3]; n]);
        let mut engine = PairEngine::new();
        engine.density_rate(&eq, &context, &particles, &mut a);
        engine.velocity_rate(&eq, &context, &particles, &mut b);
        let bits: Vec<u32> = a
            .iter()
            .chain(b.iter().flatten())
            .map(|v| v.to_bits())
            .collect();
        bits
    };
    let stored = rates(GradientStorage::Stored);
    assert!(stored.iter().any(|&b| b != 0));
    assert_eq!(stored, rates(GradientStorage::OnTheFly));
}

#[test]
fn auto_storage_keeps_small_lists_and_evaluates_large_ones() {
    use crate::neighbor::{GradientStorage, AUTO_STORED_MAX_BYTES};
    // One scalar per pair: the threshold in pairs, for f64 and f32.
    let (pairs64, pairs32) = (AUTO_STORED_MAX_BYTES / 8, AUTO_STORED_MAX_BYTES / 4);
    assert!(GradientStorage::Auto.stores::<f64>(pairs64));
    assert!(!GradientStorage::Auto.stores::<f64>(pairs64 + 1));
    assert!(GradientStorage::Auto.stores::<f32>(pairs32));
    assert!(!GradientStorage::Auto.stores::<f32>(pairs32 + 1));
    assert!(!GradientStorage::Auto.stores::<f64>(usize::MAX));
    assert!(GradientStorage::Stored.stores::<f64>(usize::MAX));
    assert!(!GradientStorage::OnTheFly.stores::<f64>(1));
    // A built list follows its policy.
    let x: Vec<[f64; 1]> = (0..200).map(|i| [i as f64]).collect();
    let mut full = NeighborList::new();
    crate::neighbor::CellList::new().find(&x, 16.5, &mut full);
    for (storage, stored) in [
        (GradientStorage::Auto, true),
        (GradientStorage::Stored, true),
        (GradientStorage::OnTheFly, false),
    ] {
        let mut pairs = PairList::<f64, 1>::with_storage(storage);
        pairs.build(&full, &[Role::Fluid; 200]);
        assert_eq!(pairs.gradients_stored(), stored, "{storage:?}");
        assert_eq!(
            pairs.factors().len(),
            if stored { pairs.pair_count() } else { 0 }
        );
    }
}

#[test]
fn engine_rates_equal_full_row_sums_1d_2d_3d() {
    for lin in [Linearisation::Paper, Linearisation::Strict] {
        for corrected in [false, true] {
            engine_matches_full_rows::<1>(lin, corrected);
            engine_matches_full_rows::<2>(lin, corrected);
            engine_matches_full_rows::<3>(lin, corrected);
        }
    }
}

/// The kernel-corrected equations and mirror walls (image terms in the parallel finish)
/// give bitwise the same rates on 1, 2 and 3 threads, and match the serial loop to
/// round-off.
#[cfg(feature = "parallel")]
#[test]
fn corrected_and_walls_are_bitwise_independent_of_the_thread_count() {
    use crate::boundary::{MirrorWalls, Wall};
    use crate::neighbor::CellList;
    let side = 110;
    let random = scene::<2>(side * side, 5);
    let x = (0..side * side)
        .map(|m| {
            let jitter = random.x()[m];
            [
                ((m % side) as f64 + 0.5 + 0.3 * (jitter[0] - 0.5)) / side as f64,
                ((m / side) as f64 + 0.5 + 0.3 * (jitter[1] - 0.5)) / side as f64,
            ]
        })
        .collect();
    let particles = Particles::new(
        x,
        random.u().to_vec(),
        random.drho().to_vec(),
        random.mass().to_vec(),
        random.role().to_vec(),
    )
    .unwrap();
    let h = 1.3 / side as f64;
    let mut full = NeighborList::new();
    CellList::new().find(particles.x(), 2.1 * h, &mut full);
    let mut pairs = PairList::new();
    pairs.build(&full, particles.role());
    pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
    assert!(pairs.pair_count() >= crate::neighbor::PARALLEL_MIN_PAIRS);
    let context = PairContext {
        kernel: &CubicSpline,
        h,
        neighbors: &full,
        pairs: &pairs,
    };
    fn rates<E: crate::AcousticEquations<f64, 2>>(
        eq: &E,
        context: &PairContext<'_, f64, 2, CubicSpline>,
        particles: &Particles<f64, 2>,
        threads: usize,
        serial: bool,
    ) -> Vec<f64> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            super::scatter::FORCE_SERIAL.with(|f| f.set(serial));
            let n = particles.len();
            let mut engine = PairEngine::new();
            let (mut a, mut b) = (vec![0.0; n], vec![[0.0; 2]; n]);
            engine.density_rate(eq, context, particles, &mut a);
            engine.velocity_rate(eq, context, particles, &mut b);
            super::scatter::FORCE_SERIAL.with(|f| f.set(false));
            a.into_iter().chain(b.into_iter().flatten()).collect()
        })
    }
    let kgc = crate::CorrectedAcoustics::new(1.2, 340.0).unwrap();
    let walls = MirrorWalls::new(
        LinearAcoustics::new(1.2, 340.0).unwrap(),
        vec![
            Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap(),
            Wall::soft([0.0, 0.0], [0.0, 1.0]).unwrap(),
        ],
    );
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let independent = |check: &dyn Fn(usize, bool) -> Vec<f64>| {
        let one = check(1, false);
        for threads in [2, 3] {
            assert_eq!(bits(&one), bits(&check(threads, false)));
        }
        let serial = check(1, true);
        assert!(relative_difference(&serial, &one) <= 1e-12);
    };
    independent(&|t, s| rates(&kgc, &context, &particles, t, s));
    independent(&|t, s| rates(&walls, &context, &particles, t, s));
}
