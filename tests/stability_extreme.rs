//! The stiff and extreme suite, CI-sized: Courant numbers to past the limit, under-resolved
//! waves, h/dx from 1 to 6, large amplitudes and the strictly linear counterpart, tiny and
//! huge scales, f32 against f64, a long run, absurd inputs and blow-up detection.
//! `examples/stability.rs` runs the full-size table recorded in `docs/stability.md`.

use sph_acoustics::stability::{lattice_spectrum, Warning};
use sph_acoustics::*;
use std::ops::ControlFlow;

/// Table 1 at dx 0.2 (400 particles), C 0.5, 0.05 s: a few milliseconds a run.
fn small() -> Pipe1d {
    Pipe1d {
        dx: 0.2,
        courant: 0.5,
        t_end: 0.05,
        ..Pipe1d::table1()
    }
}

/// Runs a pipe with the leap-frog; `Ok(errors)` or the error.
fn run<T: Real>(pipe: &Pipe1d) -> Result<ErrorNorms> {
    let mut sim = pipe.build::<T>()?;
    sim.run(T::of(pipe.t_end))?;
    assert!(sim.particles().drho().iter().all(|d| d.is_finite()));
    Ok(pipe.errors(&sim))
}

#[test]
fn courant_numbers_from_001_to_past_the_limit() {
    // The converged limit, as a Courant number (the builder's first estimate is a few
    // per cent below it and refines a step that falls in between).
    let mut sim = small().build::<f64>().unwrap();
    let omega_dt_max = sim.stability_limit().unwrap().omega_dt_max;
    let limit = omega_dt_max / sim.estimate_max_frequency(100) * small().c0 / small().h();
    assert!(limit > 1.9);
    let mut previous = f64::INFINITY;
    for c in [0.01, 0.05, 0.2, 0.5, 1.0, 1.5, 1.9] {
        let e = run::<f64>(&Pipe1d {
            courant: c,
            ..small()
        })
        .unwrap();
        // The symplectic scheme's error does not grow with C (it falls a little).
        assert!(e.eps_wave <= previous * 1.001, "C {c}: {e:?}");
        previous = e.eps_wave;
    }
    for c in [1.01 * limit, 2.5, 10.0] {
        assert!(matches!(
            run::<f64>(&Pipe1d {
                courant: c,
                ..small()
            }),
            Err(Error::TimeStepAboveLimit { .. })
        ));
    }
    // Predictor-corrector: fine at the paper's C, refused where its growth is visible.
    let pc = |c: f64| {
        let pipe = Pipe1d {
            courant: c,
            ..small()
        };
        pipe.build_with(CubicSpline, AllPairs, PredictorCorrector::<f64, 1>::new())
            .map(|mut sim| {
                sim.run(pipe.t_end).unwrap();
                pipe.errors(&sim)
            })
    };
    let lf = run::<f64>(&Pipe1d {
        courant: 0.05,
        ..small()
    })
    .unwrap();
    assert!((pc(0.05).unwrap().eps_wave / lf.eps_wave - 1.0).abs() < 0.01);
    assert!(matches!(pc(1.0), Err(Error::TimeStepAboveLimit { .. })));
}

#[test]
fn under_resolved_waves_warn_and_never_crash() {
    let dx = small().dx;
    for ppw in [200.0, 120.0, 80.0, 50.0, 20.0, 10.0, 4.0, 3.0, 2.0] {
        let omega = 2.0 * std::f64::consts::PI * small().c0 / (ppw * dx);
        let pipe = Pipe1d { omega, ..small() };
        assert!((pipe.resolution().points_per_wavelength / ppw - 1.0).abs() < 1e-12);
        let warned = pipe
            .warnings()
            .iter()
            .any(|w| matches!(w, Warning::UnderResolved { .. }));
        assert_eq!(
            warned,
            ppw < stability::resolution::MIN_POINTS_PER_WAVELENGTH
        );
        let e = run::<f64>(&pipe).unwrap();
        assert!(e.rms.is_finite() && e.rms < 2.0, "ppw {ppw}: {e:?}");
    }
    // Error grows as the resolution falls (well-resolved range, same run length).
    let rms = |ppw: f64| {
        let omega = 2.0 * std::f64::consts::PI * small().c0 / (ppw * dx);
        run::<f64>(&Pipe1d { omega, ..small() }).unwrap().rms
    };
    assert!(rms(400.0) < rms(200.0) && rms(200.0) < rms(100.0));
}

#[test]
fn smoothing_ratios_from_1_to_6() {
    for ratio in [1.0, 1.3, 1.5, 2.0, 3.25, 4.0, 6.0] {
        let pipe = Pipe1d {
            h_ratio: ratio,
            ..small()
        };
        let e = run::<f64>(&pipe).unwrap();
        let few = pipe
            .warnings()
            .iter()
            .any(|w| matches!(w, Warning::FewNeighbours { .. }));
        assert_eq!(few, ratio < 2.0, "h/dx {ratio}");
        assert!(e.rms < 0.2, "h/dx {ratio}: {e:?}");
    }
    // h < dx/2: no neighbour in the support, refused.
    assert!(matches!(
        Pipe1d {
            h_ratio: 0.45,
            ..small()
        }
        .build::<f64>(),
        Err(Error::InvalidParameter {
            name: "h_ratio",
            ..
        })
    ));
}

#[test]
fn strict_linear_error_does_not_depend_on_the_amplitude() {
    let strict = |amplitude: f64| {
        run::<f64>(&Pipe1d {
            amplitude,
            linearisation: Linearisation::Strict,
            ..small()
        })
        .unwrap()
    };
    let base = strict(1.0);
    // Powers of two scale every operation exactly: bit-identical relative errors.
    for k in [-20, -3, 1, 6, 16] {
        let e = strict(2f64.powi(k));
        assert_eq!(e.eps_wave, base.eps_wave, "2^{k}");
        assert_eq!(e.rms, base.rms);
    }
    // Other amplitudes agree to round-off, up to half of rho0 c0^2.
    for a in [1e-6, 0.37, 50.0, 1e3, 5e4] {
        let e = strict(a);
        assert!((e.rms / base.rms - 1.0).abs() < 1e-12, "pA {a}: {e:?}");
    }
    // The paper's density factors make the error rise with the amplitude.
    // The paper's density factors make the error rise with the amplitude (dx 0.1, 0.1 s).
    let paper = |amplitude: f64| {
        run::<f64>(&Pipe1d {
            amplitude,
            dx: 0.1,
            t_end: 0.1,
            ..small()
        })
        .unwrap()
        .rms
    };
    let rho_c2 = small().rho0 * small().c0.powi(2);
    let (weak, strong) = (paper(1e-6 * rho_c2), paper(1e-2 * rho_c2));
    assert!(strong > 1.2 * weak, "{weak} -> {strong}");
    assert!(Pipe1d {
        amplitude: 1e-2 * rho_c2,
        ..small()
    }
    .warnings()
    .iter()
    .any(|w| matches!(w, Warning::LargeAmplitude { .. })));
    // pA >= rho0 c0^2 is refused; just below, it is a documented blow-up or a result.
    assert!(matches!(
        Pipe1d {
            amplitude: rho_c2,
            ..small()
        }
        .build::<f64>(),
        Err(Error::InvalidParameter {
            name: "amplitude",
            ..
        })
    ));
    match run::<f64>(&Pipe1d {
        amplitude: 0.9 * rho_c2,
        ..small()
    }) {
        Ok(e) => assert!(e.rms.is_finite()),
        Err(e) => assert!(e.is_blow_up(), "{e}"),
    }
}

#[test]
fn tiny_and_huge_scales_give_the_same_dimensionless_answer() {
    let b = small();
    let scaled = |s: f64| Pipe1d {
        dx: b.dx * s,
        omega: b.omega / s,
        t_end: b.t_end * s,
        x_min: b.x_min * s,
        x_max: b.x_max * s,
        ..b
    };
    let reference = run::<f64>(&b).unwrap();
    for s in [1e-6, 1e-3, 1e3, 1e6] {
        let e = run::<f64>(&scaled(s)).unwrap();
        assert!(
            (e.eps_wave / reference.eps_wave - 1.0).abs() < 1e-9,
            "scale {s}: {} vs {}",
            e.eps_wave,
            reference.eps_wave
        );
        let limit = scaled(s).build::<f64>().unwrap().stability_limit().unwrap();
        let c = limit.dt_max * b.c0 / scaled(s).h();
        let c_ref = b.build::<f64>().unwrap().stability_limit().unwrap().dt_max * b.c0 / b.h();
        assert!((c / c_ref - 1.0).abs() < 1e-9);
    }
}

#[test]
fn f32_matches_f64_on_a_short_run() {
    let e64 = run::<f64>(&small()).unwrap();
    let e32 = run::<f32>(&small()).unwrap();
    assert!(
        (e32.eps_wave / e64.eps_wave - 1.0).abs() < 1e-2,
        "{} vs {}",
        e32.eps_wave,
        e64.eps_wave
    );
    // The f32 build knows the same limit.
    let l32 = small().build::<f32>().unwrap().stability_limit().unwrap();
    let l64 = small().build::<f64>().unwrap().stability_limit().unwrap();
    assert!((l32.dt_max / l64.dt_max - 1.0).abs() < 1e-4);
}

/// A closed line of `n` fluid particles (free ends, no source) with a Gaussian pulse.
fn closed_line<I: Integrator<f64, 1>>(
    integrator: I,
    courant: f64,
) -> Simulation<f64, 1, CubicSpline, AllPairs, LinearAcoustics<f64>, I, NoSource> {
    let (n, dx) = (30usize, 0.1);
    let x: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 * dx]).collect();
    let centre = 0.5 * (n - 1) as f64 * dx;
    let drho = x
        .iter()
        .map(|x| 1e-4 * (-((x[0] - centre) / (3.0 * dx)).powi(2)).exp())
        .collect();
    let particles =
        Particles::new(x, vec![[0.0]; n], drho, vec![dx; n], vec![Role::Fluid; n]).unwrap();
    let eq = LinearAcoustics::new(1.0, 340.0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let h = 3.25 * dx;
    SimulationBuilder::new(particles, eq, NoSource, h, courant * h / 340.0)
        .integrator(integrator)
        .stability_check(StabilityCheck::Off)
        .build()
        .unwrap()
}

fn energy(p: &Particles<f64, 1>) -> f64 {
    (0..p.len())
        .map(|i| 0.5 * p.mass()[i] * (p.u()[i][0].powi(2) + (340.0 * p.drho()[i]).powi(2)))
        .sum()
}

#[test]
fn symplectic_energy_stays_bounded_over_1e5_steps() {
    let courant = 1.5;
    let mut sim = closed_line(LeapFrog::new(), courant);
    let e0 = energy(sim.particles());
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    let t_end = 100_000.0 * sim.dt();
    let stats = sim
        .run_with(t_end, |v| {
            let e = energy(v.particles) / e0;
            lo = lo.min(e);
            hi = hi.max(e);
            ControlFlow::Continue(())
        })
        .unwrap();
    assert!(stats.steps >= 100_000);
    // Per mode the true energy stays within a factor 1 / (1 - theta^2/4) of the conserved
    // modified energy; theta <= C h lambda_max.
    let hl = lattice_spectrum::<f64, 1, _>(&CubicSpline, 3.25, 1.0)
        .unwrap()
        .h_lambda_max;
    let theta = courant * hl;
    let bound = 1.0 / (1.0 - theta * theta / 4.0);
    assert!(
        hi < bound && lo > 1.0 / bound,
        "energy in [{lo}, {hi}], bound {bound}"
    );
    // The predictor-corrector on the same line grows.
    let mut pc = closed_line(PredictorCorrector::new(), 0.2);
    let e0 = energy(pc.particles());
    let result = pc.run(t_end * 1.5 / 0.2 / 4.0);
    let grew = match result {
        Ok(_) => energy(pc.particles()) / e0 > 1.0,
        Err(e) => e.is_blow_up(),
    };
    assert!(grew);
}

#[test]
fn absurd_finite_inputs_are_refused() {
    let b = small();
    let err = |p: Pipe1d| p.build::<f64>().err();
    assert!(matches!(
        err(Pipe1d { dx: 100.0, ..b }),
        Some(Error::InvalidParameter { name: "dx", .. }) | Some(Error::EmptyDomain { .. })
    ));
    // A propagation region narrower than dx holding no particle.
    assert!(matches!(
        err(Pipe1d {
            x_source_end: 0.01,
            x_max: 0.05,
            ..b
        }),
        Some(Error::EmptyDomain { .. })
    ));
    assert!(err(Pipe1d { h_ratio: 0.3, ..b }).is_some());
    // Overlapping particles.
    let x = vec![[0.0], [0.1], [0.1], [0.2]];
    let particles = Particles::at_rest(x, 0.1, vec![Role::Fluid; 4]).unwrap();
    let built = SimulationBuilder::new(
        particles,
        LinearAcoustics::new(1.0, 340.0).unwrap(),
        NoSource,
        0.13,
        1e-5,
    )
    .build();
    assert!(matches!(
        built.err(),
        Some(Error::OverlappingParticles { i: 1, j: 2, .. })
    ));
    // No fluid particle at all.
    let particles =
        Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Driven; 2]).unwrap();
    let built = SimulationBuilder::new(
        particles,
        LinearAcoustics::new(1.0, 340.0).unwrap(),
        NoSource,
        0.13,
        1e-5,
    )
    .build();
    assert!(matches!(built.err(), Some(Error::EmptyDomain { .. })));
}

#[test]
fn blow_up_is_reported_with_step_time_and_particle() {
    // A NaN injected at one particle.
    let mut sim = small().build::<f64>().unwrap();
    sim.run(0.01).unwrap();
    let target = sim
        .particles()
        .role()
        .iter()
        .position(|&r| r == Role::Fluid)
        .unwrap()
        + 7;
    sim.with_particles_mut(|p| p.fields_mut().drho[target] = f64::NAN);
    match sim.run(0.02) {
        Err(Error::NonFinite {
            particle,
            step,
            time,
            ..
        }) => {
            // The NaN spreads by one support (6 particles) a step between checks (16
            // steps); the first non-finite particle is reported.
            assert!(particle + 96 >= target && particle <= target, "{particle}");
            assert_eq!(sim.particles().role()[particle], Role::Fluid);
            assert!(step > 0 && time > 0.01 && time <= 0.02);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // Unbounded growth past the limit, with the growth check.
    let pipe = Pipe1d {
        courant: 2.2,
        ..small()
    };
    let mut sim = pipe
        .build_checked::<f64, _, _, _>(CubicSpline, AllPairs, LeapFrog::new(), StabilityCheck::Off)
        .unwrap();
    match sim.run(pipe.t_end) {
        Err(Error::Unbounded {
            step,
            value,
            bound,
            particle,
            ..
        }) => {
            assert!(value > bound && step < 200);
            assert_eq!(sim.particles().role()[particle], Role::Fluid);
        }
        other => panic!("expected Unbounded, got {other:?}"),
    }
    // Without the growth check the same run ends non-finite, or finishes with huge values:
    // never silently NaN.
    let mut sim = SimulationBuilder::new(
        pipe.particles::<f64>().unwrap(),
        LinearAcoustics::new(pipe.rho0, pipe.c0).unwrap(),
        PlaneWave::new(pipe.amplitude, pipe.omega, pipe.c0, pipe.rho0, [1.0]).unwrap(),
        pipe.h(),
        pipe.dt(),
    )
    .stability_check(StabilityCheck::Off)
    .growth_bound(None)
    .build()
    .unwrap();
    match sim.run(pipe.t_end * 20.0) {
        Err(e) => assert!(matches!(e, Error::NonFinite { .. })),
        Ok(_) => assert!(sim.particles().drho().iter().all(|d| d.is_finite())),
    }
}

#[test]
fn a_pulse_injected_mid_run_is_not_taken_for_growth() {
    let mut sim = small().build::<f64>().unwrap();
    sim.run(0.01).unwrap();
    let i = sim
        .particles()
        .role()
        .iter()
        .rposition(|&r| r == Role::Fluid)
        .unwrap()
        - 50;
    // 1000 times the source's density amplitude, far from the front.
    let drho = 1000.0 * small().amplitude / small().c0.powi(2);
    sim.with_particles_mut(|p| p.fields_mut().drho[i] = drho);
    sim.run(0.02).unwrap();
}
