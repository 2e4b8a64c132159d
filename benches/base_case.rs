//! Criterion bench of the paper's base case (Table 1: dx 0.04 m, C 0.05, t 0.1 s, the
//! full domain, default kernel, search and integrator), build and run, with each search
//! and with trimming.
//!
//! ```text
//! cargo bench --bench base_case
//! cargo bench --features parallel --bench base_case
//! ```

use criterion::{criterion_group, criterion_main, Criterion};
use sph_acoustics::*;
use std::time::Duration;

fn base_case(c: &mut Criterion) {
    let mut group = c.benchmark_group("table1");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_millis(500));
    let pipe = Pipe1d::table1();
    group.bench_function("all_pairs", |b| {
        b.iter(|| {
            let mut sim = pipe.build::<f64>().unwrap();
            sim.run(pipe.t_end).unwrap()
        })
    });
    group.bench_function("cell_list", |b| {
        b.iter(|| {
            let mut sim = pipe
                .build_with(CubicSpline, CellList::new(), LeapFrog::new())
                .unwrap();
            sim.run(pipe.t_end).unwrap()
        })
    });
    group.bench_function("all_pairs_trimmed", |b| {
        b.iter(|| {
            let equations = LinearAcoustics::new(pipe.rho0, pipe.c0).unwrap();
            let source =
                PlaneWave::new(pipe.amplitude, pipe.omega, pipe.c0, pipe.rho0, [1.0]).unwrap();
            let mut sim = SimulationBuilder::new(
                pipe.particles().unwrap(),
                equations,
                source,
                pipe.h(),
                pipe.dt(),
            )
            .trim(Trim::wave(pipe.c0, pipe.t_end, pipe.h()))
            .build()
            .unwrap();
            sim.run(pipe.t_end).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, base_case);
criterion_main!(benches);
