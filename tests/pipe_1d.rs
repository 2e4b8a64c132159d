//! The paper's pipe problem end to end, at coarser spacings than Table 1 so the test
//! stays fast. The reference values are those of the independent float64
//! implementation quoted in `shared/notes/reproducing-the-paper.md`
//! (5.12e-4 at dx 0.10, 3.72e-4 at dx 0.08), which also reproduces the paper's own
//! 5.2e-4 and 3.7e-4; "a correct implementation lands within a few per cent" of them, so
//! the bound is 3%.

use approx::assert_relative_eq;
use sph_acoustics::*;

fn run(pipe: &Pipe1d) -> (ErrorNorms, RunStats) {
    let mut sim = pipe.build::<f64>().unwrap();
    let stats = sim.run(pipe.t_end).unwrap();
    (pipe.errors(&sim), stats)
}

#[test]
fn base_case_at_dx_0_10_and_0_08_matches_the_reference() {
    for (dx, reference) in [(0.10, 5.12e-4), (0.08, 3.72e-4)] {
        let pipe = Pipe1d {
            dx,
            ..Pipe1d::table1()
        };
        let (errors, stats) = run(&pipe);
        assert_relative_eq!(errors.eps_wave, reference, max_relative = 0.03);
        // Eq (15) over the whole 0..70 m is about 0.55 of the reached-region value.
        assert!(
            (0.5..0.6).contains(&(errors.eps_domain / errors.eps_wave)),
            "{errors:?}"
        );
        // 0.1 s at dt = 0.05 h / c0, shortened to whole steps.
        let expected_steps = (0.1 / pipe.dt()).ceil() as u64;
        assert_eq!(stats.steps, expected_steps);
        // The pipe holds a particle every dx from -10 m to 70 m; the simulation leaves
        // out the far field beyond 1.25 c0 t + 20 h of the source (and the driven
        // particles far from the fluid), and the error norms count it at rest.
        assert_eq!(
            pipe.particles::<f64>().unwrap().len(),
            (80.0 / dx).round() as usize + 1
        );
        assert!(stats.particles < (80.0 / dx) as usize * 2 / 3, "{stats:?}");
        assert_eq!(errors.n_domain, (70.0 / dx).round() as usize + 1);
        // The wave reaches 34 m: the reached region holds about 34/dx particles (the one
        // at the front may have moved to either side of it).
        let lattice_count = (34.0 / dx).round() as usize;
        assert!(errors.n_wave.abs_diff(lattice_count) <= 1, "{errors:?}");
    }
}

/// Both leap-frogs reproduce the paper at C = 0.05 (notes), and agree to 1%.
#[test]
fn both_integrators_agree_at_the_papers_courant_number() {
    let pipe = Pipe1d {
        dx: 0.1,
        ..Pipe1d::table1()
    };
    let (lf, _) = run(&pipe);
    let mut sim = pipe
        .build_with(CubicSpline, AllPairs, PredictorCorrector::new())
        .unwrap();
    sim.run(pipe.t_end).unwrap();
    let pc = pipe.errors(&sim);
    assert_relative_eq!(lf.eps_wave, pc.eps_wave, max_relative = 0.01);
}

/// f32 against f64. With fixed particles (strict linearisation) f32 gives the same
/// error to 1%: the pressure error (about 1% of pA) is far above f32 round-off in drho.
/// With moving particles (the paper's form) f32 positions are the limit: the
/// displacement per step, u dt = 0.147 m/s x 4.8e-5 s = 7.0e-6 m, is below one ulp of
/// x at 64 m (7.6e-6 m), so particles move in rounded increments or not at all. The f32
/// answer then lands near the strict-linear one, 2.8% above the f64 paper form (bound
/// 5%).
#[test]
fn f32_against_f64() {
    for (linearisation, bound) in [(Linearisation::Strict, 0.01), (Linearisation::Paper, 0.05)] {
        let pipe = Pipe1d {
            dx: 0.1,
            linearisation,
            ..Pipe1d::table1()
        };
        let (e64, _) = run(&pipe);
        let mut sim = pipe.build::<f32>().unwrap();
        sim.run(pipe.t_end as f32).unwrap();
        let e32 = pipe.errors(&sim);
        assert_relative_eq!(e32.eps_wave, e64.eps_wave, max_relative = bound);
    }
}

/// The observer sees every step in order and can stop the run.
#[test]
fn observer_sees_every_step_and_can_stop() {
    let pipe = Pipe1d {
        dx: 0.2,
        t_end: 0.01,
        ..Pipe1d::table1()
    };
    let mut sim = pipe.build::<f64>().unwrap();
    let mut seen = Vec::new();
    let stats = sim
        .run_with(pipe.t_end, |view| {
            seen.push((view.step, view.t));
            if view.step == 5 {
                core::ops::ControlFlow::Break(())
            } else {
                core::ops::ControlFlow::Continue(())
            }
        })
        .unwrap();
    assert_eq!(stats.steps, 5);
    assert_eq!(
        seen.iter().map(|s| s.0).collect::<Vec<_>>(),
        vec![1, 2, 3, 4, 5]
    );
    assert!(seen.windows(2).all(|w| w[1].1 > w[0].1));
    // The run can be continued to the end time.
    sim.run(pipe.t_end).unwrap();
    assert!((sim.t() - pipe.t_end).abs() < 1e-15);
}

/// Pair interactions counted: both rate passes visit every neighbour entry of every
/// fluid row once per step.
#[test]
fn interactions_are_counted() {
    let pipe = Pipe1d {
        dx: 0.2,
        t_end: 0.005,
        ..Pipe1d::table1()
    };
    let mut sim = pipe.build::<f64>().unwrap();
    let per_pass: u64 = (0..sim.particles().len())
        .filter(|&i| sim.particles().role()[i] == Role::Fluid)
        .map(|i| sim.neighbors().neighbors(i).len() as u64)
        .sum();
    let stats = sim.run(pipe.t_end).unwrap();
    assert_eq!(stats.neighbor_builds, 0);
    // One extra velocity pass at the first step starts the leap-frog.
    assert_eq!(stats.interactions, per_pass * (2 * stats.steps + 1));
}
