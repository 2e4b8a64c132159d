//! Property tests: random valid pipes never panic and either finish with finite fields or
//! return a documented error; random invalid ones return an error.

use proptest::prelude::*;
use sph_acoustics::*;

/// The errors a valid-looking scene may legitimately return.
fn documented(e: &Error) -> bool {
    matches!(
        e,
        Error::TimeStepAboveLimit { .. }
            | Error::Unbounded { .. }
            | Error::NonFinite { .. }
            | Error::EmptyDomain { .. }
            | Error::InvalidParameter { .. }
            | Error::OverlappingParticles { .. }
    )
}

fn finite_fields<T: Real>(p: &Particles<T, 1>) -> bool {
    p.drho().iter().all(|v| v.is_finite())
        && p.u().iter().all(|v| v[0].is_finite())
        && p.x().iter().all(|v| v[0].is_finite())
}

/// Builds and runs with the given integrator and scalar; checks the outcome.
fn check<T: Real, I: Integrator<T, 1>>(
    pipe: &Pipe1d,
    integrator: I,
    checked: bool,
) -> std::result::Result<(), TestCaseError> {
    let built = if checked {
        pipe.build_with(CubicSpline, AllPairs, integrator)
    } else {
        pipe.build_checked(CubicSpline, AllPairs, integrator, StabilityCheck::Off)
    };
    match built {
        Err(e) => {
            if std::env::var("PROPS_VERBOSE").is_ok() {
                eprintln!("build error {e}");
            }
            prop_assert!(documented(&e), "{e:?}")
        }
        Ok(mut sim) => match sim.run(T::of(pipe.t_end)) {
            Ok(_stats) => {
                if std::env::var("PROPS_VERBOSE").is_ok() {
                    eprintln!("ok steps {}", _stats.steps);
                }
                prop_assert!(finite_fields(sim.particles()));
                let e = pipe.errors(&sim);
                prop_assert!(e.rms.is_finite() || pipe.amplitude == 0.0);
            }
            Err(e) => {
                if std::env::var("PROPS_VERBOSE").is_ok() {
                    eprintln!("run error {e}");
                }
                prop_assert!(documented(&e), "{e:?}")
            }
        },
    }
    Ok(())
}

prop_compose! {
    fn valid_pipe()(
        dx in 0.05_f64..0.5,
        h_ratio in 0.5_f64..6.0,
        courant in 0.01_f64..3.0,
        amplitude in -5e4_f64..5e4,
        omega in 0.0_f64..5000.0,
        steps in 10.0_f64..400.0,
        x_min in -3.0_f64..-0.3,
        x_max in 0.5_f64..8.0,
        strict in any::<bool>(),
    ) -> Pipe1d {
        let h = h_ratio * dx;
        // 10 to 400 steps, to keep the suite fast.
        let t_end = steps * courant * h / 340.0;
        Pipe1d {
            dx, h_ratio, courant, amplitude, omega, t_end, x_min, x_max,
            linearisation: if strict { Linearisation::Strict } else { Linearisation::Paper },
            ..Pipe1d::table1()
        }
    }
}

/// A value that breaks a parameter: non-finite, zero, negative or absurd.
fn bad_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-1.0),
        Just(1e-300),
        Just(1e300),
        -1e6_f64..-1e-9,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn valid_pipes_finish_or_fail_cleanly(
        pipe in valid_pipe(),
        pc in any::<bool>(),
        single in any::<bool>(),
        checked in any::<bool>(),
    ) {
        match (pc, single) {
            (false, false) => check::<f64, _>(&pipe, LeapFrog::new(), checked)?,
            (true, false) => check::<f64, _>(&pipe, PredictorCorrector::new(), checked)?,
            (false, true) => check::<f32, _>(&pipe, LeapFrog::new(), checked)?,
            (true, true) => check::<f32, _>(&pipe, PredictorCorrector::new(), checked)?,
        }
    }

    #[test]
    fn invalid_pipes_are_errors(pipe in valid_pipe(), field in 0usize..11, value in bad_value()) {
        let mut bad = pipe;
        match field {
            0 => bad.dx = value,
            1 => bad.h_ratio = if value > 0.0 && value < 1e300 { 0.49 * value.min(1.0) } else { value },
            2 => bad.courant = value,
            3 => bad.amplitude = if value.is_finite() { 1.2e5 + value.abs().min(1e290) } else { value },
            4 => bad.omega = if value.is_finite() { f64::NAN } else { value },
            5 => bad.c0 = value,
            6 => bad.rho0 = value,
            7 => bad.t_end = value,
            8 => bad.x_min = if value.is_finite() { bad.x_source_end + value.abs().max(1e-9) } else { value },
            9 => bad.x_max = if value.is_finite() { bad.x_source_end - value.abs().max(1e-9) } else { value },
            _ => bad.x_source_end = if value.is_finite() { bad.x_max + value.abs().max(1e-9) } else { value },
        }
        // Some corruptions happen to stay valid (a huge positive value for dx is refused,
        // but e.g. 1e300 for t_end is a valid end time): validate decides, and building must
        // agree with it without panicking.
        let valid = bad.validate().is_ok();
        let built = bad.build::<f64>();
        if valid {
            if let Err(e) = built {
                prop_assert!(documented(&e), "{e:?}");
            }
        } else {
            prop_assert!(built.is_err());
        }
    }

    #[test]
    fn invalid_builder_inputs_are_errors(h in bad_value(), dt in bad_value(), fraction in bad_value()) {
        let make = || {
            let x: Vec<[f64; 1]> = (0..20).map(|i| [i as f64 * 0.1]).collect();
            let particles = Particles::at_rest(x, 0.1, vec![Role::Fluid; 20]).unwrap();
            SimulationBuilder::new(particles, LinearAcoustics::new(1.0, 340.0).unwrap(), NoSource, 0.325, 1e-5)
        };
        let e1 = SimulationBuilder::new(
            Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2]).unwrap(),
            LinearAcoustics::new(1.0, 340.0).unwrap(), NoSource, h, 1e-5).build();
        let e2 = SimulationBuilder::new(
            Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2]).unwrap(),
            LinearAcoustics::new(1.0, 340.0).unwrap(), NoSource, 0.325, dt).build();
        let e3 = make().dt_fraction(fraction).build();
        // h = 1e300 is positive and finite: a valid (absurd) smoothing length.
        prop_assert!(e1.is_err() || h == 1e300, "{e1:?}");
        prop_assert!(e2.is_err() || dt == 1e300 || dt == 1e-300);
        prop_assert!(e3.is_err() || fraction == 1e300 || fraction == 1e-300);
    }
}
