//! Bad input returns the right error variant, never a panic.

use sph_acoustics::*;

fn pipe_error(pipe: Pipe1d) -> Error {
    pipe.build::<f64>().expect_err("must fail")
}

fn invalid_name(e: &Error) -> &'static str {
    match e {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn pipe_parameters_are_validated() {
    let table1 = Pipe1d::table1();
    let cases: Vec<(Pipe1d, &str)> = vec![
        (Pipe1d { dx: 0.0, ..table1 }, "dx"),
        (
            Pipe1d {
                dx: -0.04,
                ..table1
            },
            "dx",
        ),
        (
            Pipe1d {
                dx: f64::NAN,
                ..table1
            },
            "dx",
        ),
        (
            Pipe1d {
                dx: f64::INFINITY,
                ..table1
            },
            "dx",
        ),
        (
            Pipe1d {
                h_ratio: 0.0,
                ..table1
            },
            "h_ratio",
        ),
        (
            Pipe1d {
                courant: -1.0,
                ..table1
            },
            "courant",
        ),
        (Pipe1d { c0: 0.0, ..table1 }, "c0"),
        (
            Pipe1d {
                rho0: f64::NAN,
                ..table1
            },
            "rho0",
        ),
        (
            Pipe1d {
                t_end: 0.0,
                ..table1
            },
            "t_end",
        ),
        (
            Pipe1d {
                amplitude: f64::INFINITY,
                ..table1
            },
            "amplitude",
        ),
        (
            Pipe1d {
                omega: f64::NAN,
                ..table1
            },
            "omega",
        ),
        (
            Pipe1d {
                x_min: 5.0,
                ..table1
            },
            "x_min",
        ),
        (
            Pipe1d {
                x_max: -20.0,
                ..table1
            },
            "x_max",
        ),
    ];
    for (pipe, name) in cases {
        assert_eq!(invalid_name(&pipe_error(pipe)), name, "{pipe:?}");
    }
}

#[test]
fn empty_regions_are_reported() {
    let narrow_source = Pipe1d {
        x_min: -0.01,
        ..Pipe1d::table1()
    };
    assert!(matches!(
        pipe_error(narrow_source),
        Error::EmptyDomain { .. }
    ));
    let no_fluid = Pipe1d {
        x_max: 0.0 + 1e-12,
        dx: 0.04,
        x_source_end: 0.0,
        ..Pipe1d::table1()
    };
    // x_max = 1e-12 keeps the particle at x = 0: one fluid particle, valid.
    assert!(no_fluid.build::<f64>().is_ok());
    let all_driven =
        Particles::<f64, 1>::at_rest(vec![[0.0], [1.0]], 1.0, vec![Role::Driven; 2]).unwrap();
    let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
    let err = SimulationBuilder::new(all_driven, eq, NoSource, 1.0, 1e-3)
        .build()
        .err()
        .unwrap();
    assert!(matches!(err, Error::EmptyDomain { .. }));
}

#[test]
fn particle_arrays_must_match() {
    let err = Particles::<f64, 2>::new(
        vec![[0.0; 2]; 3],
        vec![[0.0; 2]; 2],
        vec![0.0; 3],
        vec![1.0; 3],
        vec![Role::Fluid; 3],
    )
    .unwrap_err();
    assert_eq!(
        err,
        Error::LengthMismatch {
            name: "u",
            expected: 3,
            found: 2
        }
    );
    let err = Particles::<f64, 1>::new(
        vec![[0.0]],
        vec![[0.0]],
        vec![0.0],
        vec![0.0],
        vec![Role::Fluid],
    )
    .unwrap_err();
    assert_eq!(invalid_name(&err), "mass");
    let err = Particles::<f64, 1>::new(
        vec![[f64::NAN]],
        vec![[0.0]],
        vec![0.0],
        vec![1.0],
        vec![Role::Fluid],
    )
    .unwrap_err();
    assert_eq!(invalid_name(&err), "x");
}

#[test]
fn builder_and_run_parameters_are_validated() {
    let particles =
        || Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2]).unwrap();
    let eq = LinearAcoustics::new(1.0, 340.0).unwrap();
    for (h, dt, name) in [
        (0.0, 1e-4, "h"),
        (f64::NAN, 1e-4, "h"),
        (0.13, 0.0, "dt"),
        (0.13, -1.0, "dt"),
        (0.13, f64::INFINITY, "dt"),
    ] {
        let err = SimulationBuilder::new(particles(), eq, NoSource, h, dt)
            .build()
            .err()
            .unwrap();
        assert_eq!(invalid_name(&err), name);
    }
    let err = SimulationBuilder::new(particles(), eq, NoSource, 0.13, 1e-5)
        .skin(-1.0)
        .build()
        .err()
        .unwrap();
    assert_eq!(invalid_name(&err), "skin");
    let mut sim = SimulationBuilder::new(particles(), eq, NoSource, 0.13, 1e-5)
        .build()
        .unwrap();
    sim.run(1e-4).unwrap();
    assert_eq!(invalid_name(&sim.run(0.0).unwrap_err()), "t_end");
    assert_eq!(invalid_name(&sim.run(f64::NAN).unwrap_err()), "t_end");
    assert_eq!(
        invalid_name(&LinearAcoustics::new(0.0, 340.0).unwrap_err()),
        "rho0"
    );
    assert_eq!(
        invalid_name(&LinearAcoustics::new(1.0, -340.0).unwrap_err()),
        "c0"
    );
    assert_eq!(
        invalid_name(&PlaneWave::<f64, 2>::new(1.0, 1.0, 340.0, 1.0, [0.0, 0.0]).unwrap_err()),
        "|direction|"
    );
}

/// A run that blows up stops with `NonFinite`, naming where, instead of returning NaN.
#[test]
fn blow_up_is_reported_not_returned() {
    let x: Vec<[f64; 1]> = (0..40).map(|i| [i as f64 * 0.1]).collect();
    let mut particles = Particles::at_rest(x, 0.1, vec![Role::Fluid; 40]).unwrap();
    particles.fields_mut().drho[20] = 1e-3;
    let eq = LinearAcoustics::new(1.0, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let h = 0.325;
    // 50 times the leap-frog's stability limit (c0 dt / h of about 1.9).
    // (The builder refuses such a step: the check is switched off to force the run; the
    // growth check then stops it before it turns non-finite.)
    let mut sim = SimulationBuilder::new(particles, eq, NoSource, h, 100.0 * h / 340.0)
        .stability_check(StabilityCheck::Off)
        .build()
        .unwrap();
    match sim.run(1e6 * h / 340.0) {
        Err(Error::NonFinite { step, particle, .. })
        | Err(Error::Unbounded { step, particle, .. }) => {
            assert!(step > 0 && particle < 40);
        }
        other => panic!("expected NonFinite or Unbounded, got {other:?}"),
    }
}

/// An integrator that never moves the particles, in a scene whose equations advect them,
/// is stopped at its first step instead of running a different scheme silently; the
/// same integrator runs where the equations keep particles fixed.
#[test]
fn an_integrator_that_ignores_advection_is_an_error() {
    /// Symplectic Euler without the drift.
    #[derive(Default)]
    struct Forgetful {
        drho_rate: Vec<f64>,
        u_rate: Vec<[f64; 1]>,
    }
    impl Integrator<f64, 1> for Forgetful {
        fn step<S: AcousticSystem<f64, 1>>(&mut self, system: &mut S, t: f64, dt: f64) -> u64 {
            let n = system.particles().len();
            self.drho_rate.resize(n, 0.0);
            self.u_rate.resize(n, [0.0]);
            system.drive(t);
            let mut pairs = system.velocity_rate(&mut self.u_rate);
            let fields = system.particles_mut().fields_mut();
            for i in 0..n {
                if fields.role[i] == Role::Fluid {
                    fields.u[i][0] += dt * self.u_rate[i][0];
                }
            }
            pairs += system.density_rate(&mut self.drho_rate);
            let fields = system.particles_mut().fields_mut();
            for i in 0..n {
                if fields.role[i] == Role::Fluid {
                    fields.drho[i] += dt * self.drho_rate[i];
                }
            }
            system.drive(t + dt);
            pairs
        }
        fn reset(&mut self) {}
    }
    let pipe = Pipe1d {
        dx: 0.5,
        t_end: 0.01,
        ..Pipe1d::table1()
    };
    let mut sim = pipe
        .build_with(CubicSpline, AllPairs, Forgetful::default())
        .unwrap();
    assert_eq!(
        sim.run(pipe.t_end),
        Err(Error::IntegratorIgnoresAdvection { step: 1 })
    );
    let strict = Pipe1d {
        linearisation: Linearisation::Strict,
        ..pipe
    };
    let mut sim = strict
        .build_with(CubicSpline, AllPairs, Forgetful::default())
        .unwrap();
    assert!(sim.run(strict.t_end).is_ok());
}

/// The paper's pipe at dx 0.5 (160 particles) with its own `h` and `dt`, no source.
fn coarse_pipe_builder() -> SimulationBuilder<
    f64,
    1,
    CubicSpline,
    AllPairs,
    LinearAcoustics<f64>,
    LeapFrog<f64, 1>,
    NoSource,
> {
    let pipe = Pipe1d {
        dx: 0.5,
        ..Pipe1d::table1()
    };
    SimulationBuilder::new(
        pipe.particles::<f64>().unwrap(),
        LinearAcoustics::new(pipe.rho0, pipe.c0).unwrap(),
        NoSource,
        pipe.h(),
        pipe.dt(),
    )
}

/// A growth bound that is NaN, infinite, zero, negative or below 1 is refused by name
/// (NaN would disable the blow-up guard silently; below 1 stops runs that do not grow).
#[test]
fn bad_growth_bounds_are_refused() {
    let builder = coarse_pipe_builder;
    for factor in [f64::NAN, f64::INFINITY, 0.0, -1.0, 0.5] {
        let err = builder()
            .growth_bound(Some(factor))
            .build()
            .expect_err("must fail");
        assert_eq!(invalid_name(&err), "growth_bound", "{factor}");
    }
    assert!(builder().growth_bound(Some(1.0)).build().is_ok());
    assert!(builder().growth_bound(None).build().is_ok());
}

/// Two particles that coincide modulo a periodic box overlap: refused like two that
/// coincide in open space.
#[test]
fn particles_coinciding_across_a_periodic_box_overlap() {
    let (n, dx) = (100usize, 0.01);
    let length = n as f64 * dx;
    // The last particle sits exactly one box length from the first.
    let mut x: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 * dx]).collect();
    x[n - 1] = [length];
    let particles = Particles::at_rest(x, dx, vec![Role::Fluid; n]).unwrap();
    let ring = PeriodicBox::new([0.0], [length], [true]).unwrap();
    let err = SimulationBuilder::new(
        particles,
        LinearAcoustics::new(1.0, 340.0).unwrap(),
        NoSource,
        1.3 * dx,
        1e-6,
    )
    .search(CellList::new())
    .domain(ring)
    .build()
    .expect_err("must fail");
    assert!(
        matches!(err, Error::OverlappingParticles { i: 0, j: 99, .. }),
        "{err:?}"
    );
}

/// A run that would need more steps than the limit is refused before its first step,
/// naming the count: a huge end time never saturates the step counter or runs for hours.
#[test]
fn runs_beyond_the_step_limit_are_refused() {
    let builder = |max_steps| coarse_pipe_builder().max_steps(max_steps);
    let mut sim = builder(DEFAULT_MAX_STEPS).build().unwrap();
    let err = sim.run(1e30).expect_err("must fail");
    assert!(
        matches!(
            err,
            Error::TooManySteps {
                limit: DEFAULT_MAX_STEPS,
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(sim.steps(), 0, "nothing ran");
    let mut sim = builder(10).build().unwrap();
    let dt = sim.dt();
    assert!(matches!(
        sim.run(10.5 * dt),
        Err(Error::TooManySteps { limit: 10, .. })
    ));
    assert_eq!(sim.run(10.0 * dt).unwrap().steps, 10);
    assert_eq!(
        invalid_name(&builder(0).build().expect_err("must fail")),
        "max_steps"
    );
}

/// Many particles and many steps together are bounded too: a run whose list entries
/// times steps exceed the work limit is refused before its first step, and the limit
/// can be raised (on the builder or on a built simulation) or lifted.
#[test]
fn runs_beyond_the_work_limit_are_refused() {
    let builder = coarse_pipe_builder;
    let mut sim = builder().build().unwrap();
    let entries = sim.neighbors().entry_count() as f64;
    let dt = sim.dt();
    // 100 steps need 100 entries' worth of work: one entry fewer is refused.
    sim.set_max_pair_steps(100.0 * entries - 1.0).unwrap();
    let err = sim.run(100.0 * dt).expect_err("must fail");
    assert!(
        matches!(err, Error::TooMuchWork { pair_steps, .. } if pair_steps == 100.0 * entries),
        "{err:?}"
    );
    assert!(err.to_string().contains("max_pair_steps"), "{err}");
    assert_eq!(sim.steps(), 0, "nothing ran");
    sim.set_max_pair_steps(100.0 * entries).unwrap();
    assert_eq!(sim.run(100.0 * dt).unwrap().steps, 100);
    sim.set_max_pair_steps(f64::INFINITY).unwrap();
    assert_eq!(sim.run(sim.t() + dt).unwrap().steps, 1);
    for bad in [0.0, -1.0, f64::NAN] {
        assert_eq!(
            invalid_name(&sim.set_max_pair_steps(bad).expect_err("must fail")),
            "max_pair_steps"
        );
        assert_eq!(
            invalid_name(
                &builder()
                    .max_pair_steps(bad)
                    .build()
                    .expect_err("must fail")
            ),
            "max_pair_steps"
        );
    }
    // The default bounds a 1D run to about 10 s: ten million steps of this pipe are more.
    let mut sim = builder().build().unwrap();
    assert!(matches!(
        sim.run(DEFAULT_MAX_STEPS as f64 * dt),
        Err(Error::TooMuchWork { limit, .. }) if limit == DEFAULT_MAX_PAIR_STEPS
    ));
}

/// An absurd smoothing length is refused as one, naming `h`, before the neighbour list
/// is built: a support far wider than the particle set, and a list too large for
/// memory (estimated from a sample), instead of a misleading overlap or an abort.
#[test]
fn absurd_smoothing_lengths_are_refused_before_the_list() {
    let pipe = Pipe1d {
        dx: 0.5,
        ..Pipe1d::table1()
    };
    let build = |h: f64| {
        SimulationBuilder::new(
            pipe.particles::<f64>().unwrap(),
            LinearAcoustics::new(pipe.rho0, pipe.c0).unwrap(),
            NoSource,
            h,
            1e-3,
        )
        .stability_check(StabilityCheck::Off)
        .build()
    };
    let err = build(1e12 * pipe.dx).expect_err("must fail");
    assert_eq!(invalid_name(&err), "h", "{err}");
    // 2D: 40 000 particles whose supports each hold all of them: 1.6e9 entries.
    let n = 200;
    let dx = 0.01;
    let x: Vec<[f64; 2]> = (0..n * n)
        .map(|i| [(i % n) as f64 * dx, (i / n) as f64 * dx])
        .collect();
    let role = vec![Role::Fluid; x.len()];
    let particles = Particles::at_rest(x, dx * dx, role).unwrap();
    let err = SimulationBuilder::new(
        particles,
        LinearAcoustics::new(1.0, 340.0).unwrap(),
        NoSource,
        2.0,
        1e-5,
    )
    .search(CellList::new())
    .stability_check(StabilityCheck::Off)
    .build()
    .expect_err("must fail");
    assert!(
        matches!(err, Error::TooManyNeighbors { entries, .. } if entries > 1.5e9),
        "{err:?}"
    );
}

/// A zero amplitude has no relative error norms: the pipe refuses it, naming it. An
/// under-resolved pipe builds, and its warning says why the answer is unreliable.
#[test]
fn zero_amplitude_is_refused_and_warnings_explain_themselves() {
    let zero = Pipe1d {
        amplitude: 0.0,
        ..Pipe1d::table1()
    };
    assert!(matches!(
        zero.validate(),
        Err(Error::InvalidParameter {
            name: "amplitude",
            ..
        })
    ));
    let fast = Pipe1d {
        omega: 1e9,
        ..Pipe1d::table1()
    };
    assert!(fast.validate().is_ok());
    let warnings = fast.warnings();
    assert!(!warnings.is_empty());
    assert!(
        warnings[0].to_string().contains("points per wavelength"),
        "{}",
        warnings[0]
    );
}

/// Scenes sized from user numbers are counted before anything is allocated: an angle next
/// to 90 degrees (a period millions of particles long), a huge h/dx or a fine spacing is
/// refused with `TooManyParticles`, never an abort.
#[test]
fn scene_sizes_are_capped_before_allocating() {
    use sph_acoustics::scene::{PlaneWave2d, PointSource};
    let wave = PlaneWave2d {
        dx: 0.05,
        ..PlaneWave2d::default()
    };
    for bad in [
        PlaneWave2d {
            angle_deg: 89.9999999,
            ..wave
        },
        PlaneWave2d {
            h_ratio: 1e308,
            ..wave
        },
        PlaneWave2d { dx: 1e-5, ..wave },
    ] {
        assert!(
            matches!(bad.run::<f64>(), Err(Error::TooManyParticles { .. })),
            "{bad:?}"
        );
    }
    let source = PointSource {
        dx: 1e-4,
        ..PointSource::default()
    };
    assert!(matches!(
        source.run_3d::<f64>(),
        Err(Error::TooManyParticles { .. })
    ));
    assert!(matches!(
        PointSource { dx: 1e-5, ..source }.run_2d::<f64>(),
        Err(Error::TooManyParticles { .. })
    ));
}

/// The 1D scenes count too, and messages print large and small numbers in scientific
/// notation instead of hundreds of digits.
#[test]
fn one_dimensional_scenes_count_and_messages_stay_short() {
    use sph_acoustics::scene::{PulseReflection1d, SpongeTone1d};
    let reflection = PulseReflection1d {
        dx: 1e-308,
        ..PulseReflection1d::default()
    };
    let err = reflection.run::<f64>().unwrap_err();
    assert!(matches!(err, Error::TooManyParticles { .. }), "{err}");
    assert!(err.to_string().len() < 120, "{err}");
    let sponge = SpongeTone1d {
        dx: 1e-12,
        ..SpongeTone1d::default()
    };
    assert!(matches!(
        sponge.run::<f64>(),
        Err(Error::TooManyParticles { .. })
    ));
    let huge = Error::InvalidParameter {
        name: "h_ratio",
        value: 1e308,
        reason: "must be finite",
    };
    assert_eq!(
        huge.to_string(),
        "invalid parameter `h_ratio` = 1e308: must be finite"
    );
    let small = Error::TimeStepAboveLimit {
        dt: 3.2e-9,
        limit: 0.00125,
    };
    assert_eq!(
        small.to_string(),
        "time step 3.2e-9 s exceeds the stability limit 0.00125 s of the scheme (a smaller dt, or Courant number c0 dt / h, is stable)"
    );
}

/// `f32` far from the origin: the build says the coordinates are too coarse for the
/// spacing; the same scene at the origin, or in `f64`, has no warning.
#[test]
fn coarse_coordinates_are_flagged() {
    fn build<T: Real>(offset: f64) -> Vec<sph_acoustics::stability::Warning> {
        let (side, dx) = (20, 0.01);
        let x: Vec<[T; 2]> = (0..side * side)
            .map(|k| {
                [
                    T::of(offset + (k % side) as f64 * dx),
                    T::of((k / side) as f64 * dx),
                ]
            })
            .collect();
        let particles =
            Particles::at_rest(x, T::of(1.2 * dx * dx), vec![Role::Fluid; side * side]).unwrap();
        let equations = LinearAcoustics::new(T::of(1.2), T::of(343.0))
            .unwrap()
            .with_linearisation(Linearisation::Strict);
        let h = 1.3 * dx;
        SimulationBuilder::new(
            particles,
            equations,
            NoSource,
            T::of(h),
            T::of(0.2 * h / 343.0),
        )
        .build()
        .unwrap()
        .warnings()
    }
    let far = build::<f32>(1e4);
    assert!(
        matches!(
            far.as_slice(),
            [sph_acoustics::stability::Warning::CoarseCoordinates { rounding, .. }] if *rounding > 0.05
        ),
        "{far:?}"
    );
    assert!(far[0].to_string().contains("f64"));
    assert!(build::<f32>(0.0).is_empty());
    assert!(build::<f64>(1e4).is_empty());
}

/// Moving the particles far from the origin through `with_particles_mut` brings the
/// warning too.
#[test]
fn coarse_coordinates_after_an_edit() {
    let (side, dx) = (10, 0.01_f32);
    let x: Vec<[f32; 2]> = (0..side * side)
        .map(|k| [(k % side) as f32 * dx, (k / side) as f32 * dx])
        .collect();
    let particles = Particles::at_rest(x, 1.2 * dx * dx, vec![Role::Fluid; side * side]).unwrap();
    let equations = LinearAcoustics::new(1.2_f32, 343.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let h = 1.3 * dx;
    let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, 0.2 * h / 343.0)
        .build()
        .unwrap();
    assert!(sim.warnings().is_empty());
    sim.with_particles_mut(|p| {
        for x in p.fields_mut().x.iter_mut() {
            x[0] += 1e4;
        }
    });
    assert_eq!(sim.warnings().len(), 1, "{:?}", sim.warnings());
}
