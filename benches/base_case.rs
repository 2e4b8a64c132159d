//! Criterion bench of the paper's base case (Table 1: dx 0.04 m, C 0.05, t 0.1 s, the
//! full domain, default kernel, search and integrator), build and run, with each search
//! and with trimming (`Pipe1d`'s default).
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
    // The paper's configuration simulates the whole domain.
    let pipe = Pipe1d {
        trim: false,
        ..Pipe1d::table1()
    };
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
    // `Pipe1d`'s default: what cannot affect the answer left out.
    let trimmed = Pipe1d::table1();
    group.bench_function("all_pairs_trimmed", |b| {
        b.iter(|| {
            let mut sim = trimmed.build::<f64>().unwrap();
            sim.run(trimmed.t_end).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, base_case);
criterion_main!(benches);
