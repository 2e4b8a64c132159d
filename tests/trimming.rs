//! Scene trimming leaves the answer unchanged: a trimmed pipe equals the full pipe to
//! within 1e-10 of the amplitude at every particle it keeps, and its error norms (which
//! count the trimmed fluid particles at rest) equal the full pipe's to 1e-10 relative.

use sph_acoustics::*;

/// The pipe as `Pipe1d::build` assembles it, with another trim rule.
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

/// Relative difference of two norms.
fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

/// Runs `pipe` trimmed (as `Pipe1d::build` does by default) and whole; checks that they
/// agree; returns the fluid particles kept and all.
fn trimmed_equals_full(pipe: Pipe1d) -> (usize, usize) {
    let full_pipe = Pipe1d {
        trim: false,
        ..pipe
    };
    let trimmed_pipe = Pipe1d { trim: true, ..pipe };
    let mut full = full_pipe.build::<f64>().unwrap();
    full.run(pipe.t_end).unwrap();
    let mut trimmed = trimmed_pipe.build::<f64>().unwrap();
    trimmed.run(pipe.t_end).unwrap();
    assert!(trimmed.particles().len() < full.particles().len());
    assert_eq!(full.original_indices().len(), full.particles().len());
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
    // The error norms count the trimmed fluid particles at rest: they are those of the
    // full pipe.
    let (e_full, e_trim) = (full_pipe.errors(&full), trimmed_pipe.errors(&trimmed));
    assert_eq!(
        (e_trim.n_wave, e_trim.n_domain),
        (e_full.n_wave, e_full.n_domain)
    );
    assert_eq!(e_full.n_domain, full.particles().fluid_count());
    for (name, a, b) in [
        ("eps_wave", e_full.eps_wave, e_trim.eps_wave),
        ("eps_domain", e_full.eps_domain, e_trim.eps_domain),
        ("rms", e_full.rms, e_trim.rms),
        ("max", e_full.max, e_trim.max),
    ] {
        println!(
            "{name}: full {a:e}, trimmed {b:e}, {:e} relative",
            relative(a, b)
        );
        assert!(
            relative(a, b) <= 1e-10,
            "{name}: full {a:e}, trimmed {b:e} ({:e} relative)",
            relative(a, b)
        );
    }
    // So does the profile, row for row.
    let (p_full, p_trim) = (
        full_pipe.pressure_profile(&full),
        trimmed_pipe.pressure_profile(&trimmed),
    );
    assert_eq!(p_full.len(), p_trim.len());
    for (a, b) in p_full.iter().zip(&p_trim) {
        assert!((a[0] - b[0]).abs() <= 1e-9, "{a:?} {b:?}");
        assert!((a[1] - b[1]).abs() <= 1e-10 * pipe.amplitude, "{a:?} {b:?}");
        assert_eq!(a[2], b[2]);
    }
    (
        trimmed.particles().fluid_count(),
        full.particles().fluid_count(),
    )
}

#[test]
fn trimmed_table1_pipe_equals_the_full_pipe() {
    let (kept, all) = trimmed_equals_full(Pipe1d::table1());
    // The fluid up to 1.25 c0 t_end + 20 h = 45.1 m of 70 m: the error norms count the
    // other 35% at rest.
    assert!(kept < all * 2 / 3, "{kept} of {all} fluid particles");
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
fn pipes_trim_by_default_and_opt_out() {
    let pipe = Pipe1d {
        dx: 0.5,
        ..Pipe1d::table1()
    };
    assert!(pipe.trim);
    let all = pipe.particles::<f64>().unwrap().len();
    assert!(pipe.build::<f64>().unwrap().particles().len() < all);
    let whole = Pipe1d {
        trim: false,
        ..pipe
    };
    assert_eq!(whole.build::<f64>().unwrap().particles().len(), all);
    assert_eq!(whole.trim_rule::<f64>(), Trim::none());
}

#[test]
fn trimming_the_driven_region_alone_changes_nothing() {
    let pipe = Pipe1d {
        dx: 0.1,
        trim: false,
        ..Pipe1d::table1()
    };
    let mut full = pipe.build::<f64>().unwrap();
    full.run(pipe.t_end).unwrap();
    let trim = Trim {
        driven_margin: Some(2.0 * pipe.h()),
        reach: None,
        valid_until: None,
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
        valid_until: None,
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

#[test]
fn a_trimmed_pipe_refuses_to_run_past_the_time_it_was_trimmed_for() {
    let pipe = Pipe1d {
        dx: 0.2,
        ..Pipe1d::table1()
    };
    let mut trimmed = pipe.build::<f64>().unwrap();
    assert!(trimmed.original_indices().len() < pipe.particles::<f64>().unwrap().len());
    assert!(matches!(
        trimmed.run(2.0 * pipe.t_end),
        Err(Error::InvalidParameter { name: "t_end", .. })
    ));
    // Up to its end time it runs, and a whole pipe has no such limit.
    trimmed.run(pipe.t_end).unwrap();
    let mut whole = Pipe1d {
        trim: false,
        ..pipe
    }
    .build::<f64>()
    .unwrap();
    whole.run(2.0 * pipe.t_end).unwrap();
}
