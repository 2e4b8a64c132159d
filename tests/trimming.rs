//! Scene trimming leaves the answer unchanged: a trimmed pipe equals the full pipe to
//! within 1e-10 of the amplitude at every particle it keeps.

use sph_acoustics::*;

/// The pipe as `Pipe1d::build` assembles it, with a trim rule.
fn pipe_simulation(pipe: &Pipe1d, trim: Trim<f64>) -> PipeSimulation<f64> {
    let equations = LinearAcoustics::new(pipe.rho0, pipe.c0)
        .unwrap()
        .with_linearisation(pipe.linearisation);
    let source = PlaneWave::new(pipe.amplitude, pipe.omega, pipe.c0, pipe.rho0, [1.0]).unwrap();
    SimulationBuilder::new(
        pipe.particles().unwrap(),
        equations,
        source,
        pipe.h(),
        pipe.dt(),
    )
    .trim(trim)
    .build()
    .unwrap()
}

fn trimmed_equals_full(pipe: Pipe1d) -> (usize, usize) {
    let mut full = pipe.build::<f64>().unwrap();
    full.run(pipe.t_end).unwrap();
    let mut trimmed = pipe_simulation(&pipe, Trim::wave(pipe.c0, pipe.t_end, pipe.h()));
    trimmed.run(pipe.t_end).unwrap();
    assert!(trimmed.particles().len() < full.particles().len());
    let mut worst = 0.0_f64;
    for (k, &i) in trimmed.original_indices().iter().enumerate() {
        assert_eq!(trimmed.particles().role()[k], full.particles().role()[i]);
        if full.particles().role()[i] == Role::Fluid {
            worst = worst.max((trimmed.pressure(k) - full.pressure(i)).abs());
        }
    }
    assert!(
        worst <= 1e-10 * pipe.amplitude,
        "trimmed and full pipes differ by {worst:e} Pa"
    );
    // The comparison is not vacuous: the wave is there.
    let peak = (0..full.particles().len())
        .map(|i| full.pressure(i).abs())
        .fold(0.0, f64::max);
    assert!(peak > 0.5 * pipe.amplitude);
    (trimmed.particles().len(), full.particles().len())
}

#[test]
fn trimmed_table1_pipe_equals_the_full_pipe() {
    let (kept, all) = trimmed_equals_full(Pipe1d::table1());
    // 13 driven particles of 250 and the fluid up to 34 m + 1.25 margin: about 60%.
    assert!(kept < all * 2 / 3, "{kept} of {all}");
}

#[test]
fn trimmed_pipe_equals_the_full_pipe_at_other_parameters() {
    trimmed_equals_full(Pipe1d {
        dx: 0.08,
        omega: 150.0,
        t_end: 0.05,
        ..Pipe1d::table1()
    });
    trimmed_equals_full(Pipe1d {
        dx: 0.1,
        courant: 0.3,
        t_end: 0.15,
        linearisation: Linearisation::Strict,
        ..Pipe1d::table1()
    });
}

#[test]
fn trimming_the_driven_region_alone_changes_nothing() {
    let pipe = Pipe1d {
        dx: 0.1,
        ..Pipe1d::table1()
    };
    let mut full = pipe.build::<f64>().unwrap();
    full.run(pipe.t_end).unwrap();
    let trim = Trim {
        driven_margin: Some(2.0 * pipe.h()),
        reach: None,
    };
    let mut trimmed = pipe_simulation(&pipe, trim);
    trimmed.run(pipe.t_end).unwrap();
    assert_eq!(
        trimmed.particles().fluid_count(),
        full.particles().fluid_count()
    );
    // Driven particles outside every fluid particle's list never enter a rate: the
    // fluid fields are bitwise the same.
    for (k, &i) in trimmed.original_indices().iter().enumerate() {
        if full.particles().role()[i] == Role::Fluid {
            assert_eq!(trimmed.particles().drho()[k], full.particles().drho()[i]);
        }
    }
}

#[test]
fn bad_trim_rules_are_errors() {
    let pipe = Pipe1d {
        dx: 0.5,
        ..Pipe1d::table1()
    };
    let bad = Trim {
        driven_margin: Some(f64::NAN),
        reach: None,
    };
    let equations = LinearAcoustics::new(1.0, 340.0).unwrap();
    let source = PlaneWave::new(50.0, 50.0, 340.0, 1.0, [1.0]).unwrap();
    let built = SimulationBuilder::new(
        pipe.particles().unwrap(),
        equations,
        source,
        pipe.h(),
        pipe.dt(),
    )
    .trim(bad)
    .build();
    assert!(matches!(
        built,
        Err(Error::InvalidParameter {
            name: "driven_margin",
            ..
        })
    ));
}
