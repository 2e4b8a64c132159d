//! The trends the paper states in section 4, checked at coarse resolution (dx 0.1 m and
//! coarser, so the whole file runs in a few seconds in release):
//!
//! - eps rises with the angular frequency w, faster than linearly (4.2, Figs 3-4);
//! - eps rises only a little with the pressure amplitude pA (4.3, Figs 5-6);
//! - eps falls with dx at a positive log-log slope (4.4, Fig 7, paper about 1.4);
//! - the Courant numbers 0.05, 0.10 and 0.15 give close errors (Figs 4, 6, 7).
//!
//! eps is the paper's eq (15) over the region the wave has reached
//! ([`ErrorNorms::eps_wave`](sph_acoustics::ErrorNorms)). The full-resolution figures are
//! made by `cargo run --release --example paper -- all`.

use sph_acoustics::{AllPairs, CubicSpline, Pipe1d, PredictorCorrector};

/// Coarse version of Table 1: dx 0.1 m (801 particles), C 0.15 unless a test varies it.
fn coarse() -> Pipe1d {
    Pipe1d {
        dx: 0.1,
        courant: 0.15,
        ..Pipe1d::table1()
    }
}

/// eps_wave of one leap-frog run.
fn eps(pipe: Pipe1d) -> f64 {
    let mut sim = pipe.build::<f64>().expect("valid pipe");
    sim.run(pipe.t_end).expect("run completes");
    let e = pipe.errors(&sim);
    assert!(e.eps_wave.is_finite() && e.eps_wave > 0.0, "{e:?}");
    e.eps_wave
}

/// eps_wave of one predictor-corrector run.
fn eps_pc(pipe: Pipe1d) -> f64 {
    let mut sim = pipe
        .build_with::<f64, _, _, _>(CubicSpline, AllPairs, PredictorCorrector::new())
        .expect("valid pipe");
    sim.run(pipe.t_end).expect("run completes");
    pipe.errors(&sim).eps_wave
}

/// Least-squares slope of ln y against ln x.
fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let logs: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

#[test]
fn eps_rises_with_frequency_faster_than_linearly() {
    let omegas = [25.0, 50.0, 100.0, 200.0];
    let e: Vec<f64> = omegas
        .iter()
        .map(|&omega| eps(Pipe1d { omega, ..coarse() }))
        .collect();
    for k in 1..omegas.len() {
        assert!(
            e[k] > e[k - 1],
            "eps not rising with w: {omegas:?} -> {e:?}"
        );
    }
    // Faster than linearly over the paper's range: from 25 to 200 rad/s eps grows more
    // than the 8-fold of an error proportional to w (measured here: about 13-fold). The
    // error has a part linear in w (the uniform 0.16 % lattice speed error at the
    // non-integer h/dx 3.25 gives a phase error k x delta) and a dispersive part growing
    // like w^3 h^2, which takes over at high w. At low w the growth is therefore close
    // to linear (1.98x from 25 to 50 rad/s at this spacing), which is why the test
    // does not ask for more than 2x on every doubling.
    let overall = e[3] / e[0];
    assert!(
        overall > omegas[3] / omegas[0],
        "eps(200) / eps(25) = {overall:.2}, linear growth would be 8 ({e:?})"
    );
    // The increase grows with w (the paper: "along with the increase of w, the increase
    // of eps is larger"): each doubling multiplies eps by more than the one before, and
    // the last one (100 -> 200 rad/s) by more than 2.
    let growth: Vec<f64> = (1..omegas.len()).map(|k| e[k] / e[k - 1]).collect();
    for g in growth.windows(2) {
        assert!(
            g[1] > g[0],
            "growth per doubling not increasing: {growth:?}"
        );
    }
    assert!(growth[2] > 2.0, "100 -> 200 rad/s: {growth:?}");
}

#[test]
fn eps_rises_only_a_little_with_amplitude() {
    let e10 = eps(Pipe1d {
        amplitude: 10.0,
        ..coarse()
    });
    let e50 = eps(Pipe1d {
        amplitude: 50.0,
        ..coarse()
    });
    let e200 = eps(Pipe1d {
        amplitude: 200.0,
        ..coarse()
    });
    // eps is relative to pA, so the linear part of the error does not depend on pA at
    // all; what changes with pA is the particle motion (displacement pA / (rho0 c0 w)
    // = 12 mm at 200 Pa, against dx = 100 mm), which the paper's equations keep. That
    // gives the paper's "little increase": eps must rise (by more than 0.5 %, an eighth
    // of the 4 % measured at this spacing, so round-off cannot pass it; with fixed
    // particles the ratio is 1 and this fails), and by less than 20 % over a 20-fold
    // change of pA (the paper's lines at dx 0.06..0.10 stay within about +-10 % of their
    // mean).
    assert!(e10 < e50 && e50 < e200, "{e10:.4e} {e50:.4e} {e200:.4e}");
    let rise = e200 / e10;
    assert!(
        rise > 1.005,
        "eps(pA 200) / eps(pA 10) = {rise:.4}: no rise"
    );
    assert!(
        rise < 1.2,
        "eps(pA 200) / eps(pA 10) = {rise:.4}: not 'a little'"
    );
}

#[test]
fn eps_falls_with_particle_spacing_at_a_positive_log_log_slope() {
    let spacings = [0.1, 0.15, 0.2, 0.3];
    let points: Vec<(f64, f64)> = spacings
        .iter()
        .map(|&dx| (dx, eps(Pipe1d { dx, ..coarse() })))
        .collect();
    for w in points.windows(2) {
        assert!(w[0].1 < w[1].1, "eps not monotone in dx: {points:?}");
    }
    let slope = log_log_slope(&points);
    // Eq (15) divides the root sum of squares by N ~ 1/dx, so eps ~ rms * sqrt(dx): an
    // RMS error that did not converge at all would still give a slope of 0.5. A slope
    // above 1 means the RMS error itself falls at least like sqrt(dx). The upper bound
    // 2.5 is a second-order RMS error plus the 0.5 of the norm; the paper reports 1.4
    // over 0.03..0.3 m and the full sweep of the `paper` example gives about 1.4 too.
    assert!(
        slope > 1.0 && slope < 2.5,
        "log-log slope of eps against dx = {slope:.3} ({points:?})"
    );
}

#[test]
fn courant_numbers_give_close_errors() {
    let courants = [0.05, 0.10, 0.15];
    let lf: Vec<f64> = courants
        .iter()
        .map(|&courant| {
            eps(Pipe1d {
                courant,
                ..coarse()
            })
        })
        .collect();
    let pc: Vec<f64> = courants
        .iter()
        .map(|&courant| {
            eps_pc(Pipe1d {
                courant,
                ..coarse()
            })
        })
        .collect();
    // The paper's largest spread among the three Courant numbers is 2.0e-5 at an eps of
    // about 2.6e-4 (Fig 6), 8 % of the value: both integrators must stay within that.
    // The spatial error dominates; the time error of these second-order integrators at
    // C <= 0.15 is far smaller, so a spread beyond 8 % means a time-integration fault.
    for (name, e) in [("leap-frog", &lf), ("predictor-corrector", &pc)] {
        let hi = e.iter().cloned().fold(f64::MIN, f64::max);
        let lo = e.iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            (hi - lo) / lo < 0.08,
            "{name}: eps at C 0.05/0.10/0.15 = {e:?}, spread {:.2}%",
            100.0 * (hi - lo) / lo
        );
    }
    // The two integrators agree at the paper's C = 0.05 (both reproduce the paper).
    assert!((lf[0] - pc[0]).abs() / lf[0] < 0.02, "lf {lf:?} pc {pc:?}");
}
