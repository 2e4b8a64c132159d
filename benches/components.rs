//! Criterion benches of the solver's parts: kernel evaluation, neighbour-search build,
//! one rate evaluation, one full step, for N from 1e3 up in 1D, 2D and 3D.
//!
//! ```text
//! cargo bench --bench components                     # N = 1e3, 1e4, 1e5
//! SPH_BENCH_LARGE=1 cargo bench --bench components   # adds N = 1e6
//! cargo bench --features parallel --bench components
//! ```
//!
//! Throughput is reported in elements: kernel evaluations, particles (search) or pair
//! interactions (rates, steps), so criterion prints elements per second.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph_acoustics::*;
use std::time::Duration;

fn sizes() -> Vec<usize> {
    let mut n = vec![1_000, 10_000, 100_000];
    if std::env::var_os("SPH_BENCH_LARGE").is_some() {
        n.push(1_000_000);
    }
    n
}

/// A lattice of about `n` particles (spacing 1 cm) with a standing wave, all fluid.
fn lattice<const D: usize>(n: usize) -> Particles<f64, D> {
    let dx = 0.01;
    let side = (n as f64).powf(1.0 / D as f64).round().max(1.0) as usize;
    let total = side.pow(D as u32);
    let x: Vec<[f64; D]> = (0..total)
        .map(|m| core::array::from_fn(|k| ((m / side.pow(k as u32)) % side) as f64 * dx))
        .collect();
    let drho = x.iter().map(|x| 1e-4 * (x[0] * 7.0).sin() + 5e-5).collect();
    Particles::new(
        x,
        vec![[0.0; D]; total],
        drho,
        vec![dx.powi(D as i32); total],
        vec![Role::Fluid; total],
    )
    .unwrap()
}

fn h_for<const D: usize>() -> f64 {
    if D == 1 {
        0.0325
    } else {
        0.013
    }
}

fn kernel(c: &mut Criterion) {
    let mut group = c.benchmark_group("kernel");
    group
        .measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(300));
    let h = 0.13;
    let r: Vec<f64> = (0..4096).map(|i| i as f64 * 2.0 * h / 4096.0).collect();
    group.throughput(Throughput::Elements(r.len() as u64));
    group.bench_function("cubic_dw_dr_1d", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &r in &r {
                sum += Kernel::<f64, 1>::dw_dr(&CubicSpline, black_box(r), h);
            }
            sum
        })
    });
    group.bench_function("cubic_gradient_3d", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &r in &r {
                let xij = [r * 0.6, r * 0.8, 0.0];
                sum += Kernel::<f64, 3>::gradient(&CubicSpline, black_box(xij), r, h)[0];
            }
            sum
        })
    });
    group.finish();
}

fn search_dim<const D: usize>(c: &mut Criterion) {
    let mut group = c.benchmark_group(format!("search_{D}d"));
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(300));
    let radius = 2.1 * h_for::<D>();
    for n in sizes() {
        let particles = lattice::<D>(n);
        group.throughput(Throughput::Elements(particles.len() as u64));
        let mut list = NeighborList::new();
        let mut cells = CellList::new();
        group.bench_with_input(BenchmarkId::new("cell_list", n), &particles, |b, p| {
            b.iter(|| cells.find(p.x(), radius, &mut list))
        });
        if n <= 10_000 {
            group.bench_with_input(BenchmarkId::new("all_pairs", n), &particles, |b, p| {
                b.iter(|| AllPairs.find(p.x(), radius, &mut list))
            });
        }
    }
    group.finish();
}

fn rates_dim<const D: usize>(c: &mut Criterion) {
    let mut group = c.benchmark_group(format!("rates_{D}d"));
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(300));
    let h = h_for::<D>();
    let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
    for n in sizes() {
        let particles = lattice::<D>(n);
        let mut full = NeighborList::new();
        CellList::new().find(particles.x(), 2.1 * h, &mut full);
        let mut pairs = PairList::with_storage(GradientStorage::Stored);
        pairs.build(&full, particles.role());
        pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
        let context = PairContext {
            kernel: &CubicSpline,
            h,
            neighbors: &full,
            pairs: &pairs,
        };
        let len = particles.len();
        let mut engine = PairEngine::new();
        let mut drho_rate = vec![0.0; len];
        let mut u_rate = vec![[0.0; D]; len];
        group.throughput(Throughput::Elements(pairs.fluid_entries()));
        group.bench_function(BenchmarkId::new("density_rate_pairs", n), |b| {
            b.iter(|| engine.density_rate(&eq, &context, &particles, &mut drho_rate))
        });
        group.bench_function(BenchmarkId::new("velocity_rate_pairs", n), |b| {
            b.iter(|| engine.velocity_rate(&eq, &context, &particles, &mut u_rate))
        });
        // The same rates with the gradients evaluated inside the loops (what
        // `GradientStorage::Auto` chooses for lists above AUTO_STORED_MAX_BYTES).
        let mut fly = PairList::with_storage(GradientStorage::OnTheFly);
        fly.build(&full, particles.role());
        fly.update_gradients(&CubicSpline, h, &Open, particles.x());
        let fly_context = PairContext {
            kernel: &CubicSpline,
            h,
            neighbors: &full,
            pairs: &fly,
        };
        group.bench_function(BenchmarkId::new("density_rate_pairs_on_the_fly", n), |b| {
            b.iter(|| engine.density_rate(&eq, &fly_context, &particles, &mut drho_rate))
        });
        group.bench_function(BenchmarkId::new("velocity_rate_pairs_on_the_fly", n), |b| {
            b.iter(|| engine.velocity_rate(&eq, &fly_context, &particles, &mut u_rate))
        });
        // The kernel-corrected equations on the same list: what the correction costs.
        let kgc = CorrectedAcoustics::new(1.0, 340.0).unwrap();
        let mut kgc_engine = PairEngine::new();
        group.bench_function(BenchmarkId::new("density_rate_kgc", n), |b| {
            b.iter(|| kgc_engine.density_rate(&kgc, &context, &particles, &mut drho_rate))
        });
        group.bench_function(BenchmarkId::new("velocity_rate_kgc", n), |b| {
            b.iter(|| kgc_engine.velocity_rate(&kgc, &context, &particles, &mut u_rate))
        });
        let mut pairs_mut = pairs.clone();
        group.throughput(Throughput::Elements(pairs.pair_count() as u64));
        group.bench_function(BenchmarkId::new("gradients", n), |b| {
            b.iter(|| pairs_mut.update_gradients(&CubicSpline, h, &Open, particles.x()))
        });
    }
    group.finish();
}

fn step_dim<const D: usize>(c: &mut Criterion) {
    let mut group = c.benchmark_group(format!("step_{D}d"));
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(300));
    let h = h_for::<D>();
    let dt = 0.05 * h / 340.0;
    for n in sizes() {
        let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
        let mut sim = SimulationBuilder::new(lattice::<D>(n), eq, NoSource, h, dt)
            .search(CellList::new())
            .build()
            .unwrap();
        let probe = sim.run(sim.t() + dt).unwrap();
        group.throughput(Throughput::Elements(probe.interactions));
        group.bench_function(BenchmarkId::new("leap_frog_cell_list", n), |b| {
            b.iter(|| sim.run(sim.t() + dt).unwrap())
        });
    }
    group.finish();
}

fn components(c: &mut Criterion) {
    kernel(c);
    search_dim::<1>(c);
    search_dim::<2>(c);
    search_dim::<3>(c);
    rates_dim::<1>(c);
    rates_dim::<2>(c);
    rates_dim::<3>(c);
    step_dim::<1>(c);
    step_dim::<2>(c);
    step_dim::<3>(c);
}

criterion_group!(benches, components);
criterion_main!(benches);
