//! The stiff and extreme suite: stability limits, Courant numbers past the limit,
//! under-resolved waves, h/dx from 1 to 6, large amplitudes, tiny and huge scales,
//! f32 against f64, long runs and the cost of the growth check.
//!
//! ```text
//! cargo run --release --example stability                 # full table (about a minute)
//! cargo run --release --example stability -- --out out/stability
//! ```
//!
//! Prints one markdown table per section (the tables of `docs/stability.md`), writes
//! `stability.csv` (one row per case) into the output folder, and ends with the summary
//! line `lf_limit_c=.. pc_limit_c=.. growth_check_overhead=.. f32_floor=.. wall_s=..`.

mod common;

use clap::Parser;
use sph_acoustics::stability::{lattice_spectrum, stable_omega_dt, GrowthBudget};
use sph_acoustics::stability::{leap_frog_amplification, predictor_corrector_amplification};
use sph_acoustics::*;
use std::error::Error as StdError;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

/// Runs the stiff and extreme suite and prints its table.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Output folder for stability.csv.
    #[arg(long, default_value = "out/stability")]
    out: PathBuf,
}

/// One case of the table.
struct Row {
    section: &'static str,
    case: String,
    parameter: f64,
    integrator: &'static str,
    eps_wave: f64,
    rms: f64,
    steps: f64,
    outcome: String,
}

#[derive(Clone, Copy, PartialEq)]
enum Which {
    LeapFrog,
    PredictorCorrector,
}

impl Which {
    fn name(self) -> &'static str {
        match self {
            Which::LeapFrog => "leap-frog",
            Which::PredictorCorrector => "pred-corr",
        }
    }
}

/// What one pipe run gave.
struct Outcome {
    eps_wave: f64,
    rms: f64,
    steps: f64,
    text: String,
}

/// Builds (checked) and runs a pipe; if refused, says so and runs it unchecked.
fn run_pipe<T: Real>(pipe: &Pipe1d, which: Which) -> Outcome {
    match which {
        Which::LeapFrog => run_with::<T, _>(pipe, LeapFrog::new()),
        Which::PredictorCorrector => run_with::<T, _>(pipe, PredictorCorrector::new()),
    }
}

fn run_with<T: Real, I: Integrator<T, 1> + Clone>(pipe: &Pipe1d, integrator: I) -> Outcome {
    let mut prefix = String::new();
    let built = match pipe.build_with(CubicSpline, AllPairs, integrator.clone()) {
        Ok(sim) => Ok(sim),
        Err(Error::TimeStepAboveLimit { limit, .. }) => {
            prefix = format!(
                "refused (C_max {:.4}); forced: ",
                limit * pipe.c0 / pipe.h()
            );
            pipe.build_checked(CubicSpline, AllPairs, integrator, StabilityCheck::Off)
        }
        Err(e) => Err(e),
    };
    let mut sim = match built {
        Ok(sim) => sim,
        Err(e) => {
            return Outcome {
                eps_wave: f64::NAN,
                rms: f64::NAN,
                steps: 0.0,
                text: format!("{prefix}error: {e}"),
            }
        }
    };
    let warnings = pipe.warnings();
    let warn = if warnings.is_empty() {
        String::new()
    } else {
        format!(" [{} warning(s)]", warnings.len())
    };
    match sim.run(T::of(pipe.t_end)) {
        Ok(stats) => {
            let e = pipe.errors(&sim);
            Outcome {
                eps_wave: e.eps_wave,
                rms: e.rms,
                steps: stats.steps as f64,
                text: format!("{prefix}ok{warn}"),
            }
        }
        Err(e) => {
            let text = match e {
                Error::Unbounded { step, field, .. } => {
                    format!("{prefix}Unbounded {field} at step {step}{warn}")
                }
                Error::NonFinite { step, field, .. } => {
                    format!("{prefix}NonFinite {field} at step {step}{warn}")
                }
                other => format!("{prefix}error: {other}"),
            };
            Outcome {
                eps_wave: f64::NAN,
                rms: f64::NAN,
                steps: sim.steps() as f64,
                text,
            }
        }
    }
}

fn push(
    rows: &mut Vec<Row>,
    section: &'static str,
    case: String,
    parameter: f64,
    which: Which,
    o: Outcome,
) {
    rows.push(Row {
        section,
        case,
        parameter,
        integrator: which.name(),
        eps_wave: o.eps_wave,
        rms: o.rms,
        steps: o.steps,
        outcome: o.text,
    });
}

fn print_section(rows: &[Row], section: &str, title: &str, parameter: &str) {
    println!("\n### {title}\n");
    println!("| case | {parameter} | integrator | eps_wave | rms / pA | steps | outcome |");
    println!("|---|---|---|---|---|---|---|");
    for r in rows.iter().filter(|r| r.section == section) {
        println!(
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.case,
            short(r.parameter),
            r.integrator,
            short(r.eps_wave),
            short(r.rms),
            r.steps,
            r.outcome
        );
    }
}

fn short(v: f64) -> String {
    if v.is_nan() {
        "-".into()
    } else if v == 0.0 || (1e-2..1e4).contains(&v.abs()) {
        format!("{:.4}", v)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// The pipe used by most sections: Table 1 at dx 0.1 (800 particles), leap-frog C 0.5.
fn coarse() -> Pipe1d {
    Pipe1d {
        dx: 0.1,
        courant: 0.5,
        ..Pipe1d::table1()
    }
}

fn main() -> std::result::Result<(), Box<dyn StdError>> {
    let args = Args::parse();
    let start = Instant::now();
    let out = common::out_dir(&args.out)?;
    let mut rows = Vec::new();

    // Limits from the analysis.
    println!("### Predicted limits (Courant number C = c0 dt / h)\n");
    println!("| h/dx | neighbours | h lambda_max | k_max dx | LF lattice | LF pipe (dx 0.1), converged | LF pipe, builder's first estimate | PC, factor 2 over 1e3 steps | PC, over 1e4 steps |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let pc_1e3 = stable_omega_dt(
        predictor_corrector_amplification,
        GrowthBudget::over_steps(1e3),
    );
    let pc_1e4 = stable_omega_dt(
        predictor_corrector_amplification,
        GrowthBudget::over_steps(1e4),
    );
    let lf = stable_omega_dt(leap_frog_amplification, GrowthBudget::default());
    let mut lf_limit_c = 0.0;
    for ratio in [1.0, 1.3, 1.5, 2.0, 2.5, 3.0, 3.25, 4.0, 5.0, 6.0] {
        let s = lattice_spectrum::<f64, 1, _>(&CubicSpline, ratio, 1.0)?;
        let pipe = Pipe1d {
            h_ratio: ratio,
            ..coarse()
        };
        let mut sim = pipe.build_checked::<f64, _, _, _>(
            CubicSpline,
            AllPairs,
            LeapFrog::new(),
            StabilityCheck::Default,
        )?;
        let to_courant = pipe.c0 / pipe.h();
        let first = sim
            .stability_limit()
            .map(|l| l.dt_max * to_courant)
            .unwrap_or(f64::NAN);
        // The converged estimate (100 iterations, with the builder's last margin).
        let scene = sim
            .stability_limit()
            .map(|l| {
                (1.0 - sph_acoustics::stability::LIMIT_MARGIN) * l.omega_dt_max
                    / sim.estimate_max_frequency(100)
                    * to_courant
            })
            .unwrap_or(f64::NAN);
        if ratio == 3.25 {
            lf_limit_c = scene;
        }
        println!(
            "| {ratio} | {} | {:.5} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} |",
            s.neighbours,
            s.h_lambda_max,
            s.k_max[0],
            lf / s.h_lambda_max,
            scene,
            first,
            pc_1e3 / s.h_lambda_max,
            pc_1e4 / s.h_lambda_max
        );
        rows.push(Row {
            section: "limits",
            case: format!("h/dx {ratio}"),
            parameter: ratio,
            integrator: "leap-frog",
            eps_wave: f64::NAN,
            rms: f64::NAN,
            steps: 0.0,
            outcome: format!("C_max lattice {:.5} pipe {:.5}", lf / s.h_lambda_max, scene),
        });
    }
    for (d, ratio, hl) in [
        (
            2,
            1.3,
            lattice_spectrum::<f64, 2, _>(&CubicSpline, 1.3, 1.0)?.h_lambda_max,
        ),
        (
            2,
            3.25,
            lattice_spectrum::<f64, 2, _>(&CubicSpline, 3.25, 1.0)?.h_lambda_max,
        ),
        (
            3,
            1.3,
            lattice_spectrum::<f64, 3, _>(&CubicSpline, 1.3, 1.0)?.h_lambda_max,
        ),
        (
            3,
            2.0,
            lattice_spectrum::<f64, 3, _>(&CubicSpline, 2.0, 1.0)?.h_lambda_max,
        ),
    ] {
        println!(
            "\n{d}D lattice, h/dx {ratio}: h lambda_max {hl:.5}, leap-frog C_max {:.4}",
            lf / hl
        );
    }

    // Courant numbers.
    let base = Pipe1d {
        t_end: 0.1,
        ..coarse()
    };
    let pc_limit_c = pc_fixed_point(&base);
    println!("\npredictor-corrector limit for a {} s run (growth 2 of the fastest mode, steps = t c0 / (C h)): C = {pc_limit_c:.4}", base.t_end);
    for which in [Which::LeapFrog, Which::PredictorCorrector] {
        let limit = if which == Which::LeapFrog {
            lf_limit_c
        } else {
            pc_limit_c
        };
        let mut list = vec![0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 1.8];
        list.extend([0.95 * limit, 1.05 * limit, 2.5]);
        list.sort_by(f64::total_cmp);
        for c in list {
            let pipe = Pipe1d { courant: c, ..base };
            let o = run_pipe::<f64>(&pipe, which);
            let case = if (c / limit - 0.95).abs() < 1e-9 {
                "0.95 limit".to_string()
            } else if (c / limit - 1.05).abs() < 1e-9 {
                "1.05 limit".to_string()
            } else {
                format!("C {c}")
            };
            push(&mut rows, "courant", case, c, which, o);
        }
    }
    print_section(
        &rows,
        "courant",
        "Courant numbers (pipe dx 0.1, t 0.1 s)",
        "C",
    );

    // Long runs of the predictor-corrector near its budget limit, on the pipe.
    for c in [0.05, 0.15, 0.3, 0.5] {
        let pipe = Pipe1d {
            courant: c,
            t_end: 1.0,
            ..coarse()
        };
        let o = run_pipe::<f64>(&pipe, Which::PredictorCorrector);
        push(
            &mut rows,
            "pc_long",
            format!("C {c}, t 1 s"),
            c,
            Which::PredictorCorrector,
            o,
        );
        let o = run_pipe::<f64>(&pipe, Which::LeapFrog);
        push(
            &mut rows,
            "pc_long",
            format!("C {c}, t 1 s"),
            c,
            Which::LeapFrog,
            o,
        );
    }
    print_section(
        &rows,
        "pc_long",
        "Long pipe runs (dx 0.1, t 1 s: 8 periods, reflections)",
        "C",
    );

    // Resolution: points per wavelength at dx 0.04.
    for ppw in [
        400.0, 300.0, 200.0, 150.0, 120.0, 100.0, 70.0, 50.0, 30.0, 20.0, 10.0, 6.0, 4.0, 3.0, 2.0,
    ] {
        let dx = 0.04;
        let omega = 2.0 * std::f64::consts::PI * 340.0 / (ppw * dx);
        let k = 2.0 * std::f64::consts::PI / (ppw * dx);
        let g =
            sph_acoustics::stability::lattice_symbol::<f64, 1, _>(&CubicSpline, 3.25 * dx, dx, [k])
                [0]
            .abs();
        let phase_speed_error = g / k - 1.0;
        let pipe = Pipe1d {
            omega,
            courant: 0.5,
            t_end: 0.1,
            ..Pipe1d::table1()
        };
        let mut o = run_pipe::<f64>(&pipe, Which::LeapFrog);
        // Phase error accumulated over the 34 m the wave travels, from the lattice symbol.
        let phase = 2.0 * std::f64::consts::PI * 34.0 / (ppw * dx) * phase_speed_error;
        o.text = format!(
            "{}; lattice phase-speed error {:+.2e}, phase after 34 m {:+.2} rad",
            o.text, phase_speed_error, phase
        );
        push(
            &mut rows,
            "resolution",
            format!("w {omega:.0}"),
            ppw,
            Which::LeapFrog,
            o,
        );
    }
    print_section(
        &rows,
        "resolution",
        "Points per wavelength (dx 0.04, h/dx 3.25, C 0.5, t 0.1 s)",
        "points/wavelength",
    );

    // h/dx.
    for ratio in [1.0, 1.3, 1.5, 2.0, 2.5, 3.0, 3.25, 4.0, 5.0, 6.0] {
        let pipe = Pipe1d {
            h_ratio: ratio,
            courant: 0.5,
            ..Pipe1d::table1()
        };
        let o = run_pipe::<f64>(&pipe, Which::LeapFrog);
        push(
            &mut rows,
            "h_ratio",
            format!("neighbours {}", pipe.resolution().neighbours_per_support),
            ratio,
            Which::LeapFrog,
            o,
        );
    }
    print_section(&rows, "h_ratio", "h/dx (dx 0.04, C 0.5, w 50)", "h/dx");

    // Amplitude.
    let rho_c2 = 340.0_f64 * 340.0;
    let mut strict_rms = Vec::new();
    for mach in [1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.2, 0.5, 0.9] {
        for (lin, name) in [
            (Linearisation::Paper, "paper"),
            (Linearisation::Strict, "strict"),
        ] {
            let pipe = Pipe1d {
                amplitude: mach * rho_c2,
                linearisation: lin,
                ..coarse()
            };
            let o = run_pipe::<f64>(&pipe, Which::LeapFrog);
            if lin == Linearisation::Strict {
                strict_rms.push(o.rms);
            }
            push(
                &mut rows,
                "amplitude",
                format!("{name}, pA {:.3e}", mach * rho_c2),
                mach,
                Which::LeapFrog,
                o,
            );
        }
    }
    print_section(
        &rows,
        "amplitude",
        "Amplitude (dx 0.1, C 0.5): parameter is pA / (rho0 c0^2)",
        "Mach",
    );
    let (lo, hi) = strict_rms
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    println!(
        "\nstrict: relative rms error spread over amplitudes {:.3e} (min {lo:.6e}, max {hi:.6e})",
        hi / lo - 1.0
    );

    // Scale.
    for scale in [1e-6, 1e-3, 1.0, 1e3, 1e6] {
        let b = coarse();
        let pipe = Pipe1d {
            dx: b.dx * scale,
            omega: b.omega / scale,
            t_end: b.t_end * scale,
            x_min: b.x_min * scale,
            x_source_end: 0.0,
            x_max: b.x_max * scale,
            ..b
        };
        let o = run_pipe::<f64>(&pipe, Which::LeapFrog);
        push(
            &mut rows,
            "scale",
            format!("dx {:.0e} m", pipe.dx),
            scale,
            Which::LeapFrog,
            o,
        );
    }
    print_section(
        &rows,
        "scale",
        "Scale (the coarse pipe scaled in length and time)",
        "scale",
    );
    let scaled: Vec<f64> = rows
        .iter()
        .filter(|r| r.section == "scale")
        .map(|r| r.eps_wave)
        .collect();
    let (lo, hi) = scaled
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    println!(
        "\nscale: relative spread of eps_wave over 1e-6..1e6 {:.3e}",
        hi / lo - 1.0
    );

    // Precision.
    let mut f32_floor = f64::NAN;
    for c in [0.05, 0.5] {
        for dx in [0.2, 0.1, 0.05, 0.04, 0.02] {
            let pipe = Pipe1d {
                dx,
                courant: c,
                ..Pipe1d::table1()
            };
            let o64 = run_pipe::<f64>(&pipe, Which::LeapFrog);
            let o32 = run_pipe::<f32>(&pipe, Which::LeapFrog);
            if c == 0.05 && f32_floor.is_nan() && o32.eps_wave > 1.5 * o64.eps_wave {
                f32_floor = dx;
            }
            let ratio = o32.eps_wave / o64.eps_wave;
            if c == 0.05 && dx <= 0.04 {
                // Fixed particles: is the f32 loss from positions that cannot move?
                let strict = Pipe1d {
                    linearisation: Linearisation::Strict,
                    ..pipe
                };
                let s64 = run_pipe::<f64>(&strict, Which::LeapFrog);
                let mut s32 = run_pipe::<f32>(&strict, Which::LeapFrog);
                s32.text = format!("{} (f32/f64 {:.3})", s32.text, s32.eps_wave / s64.eps_wave);
                push(
                    &mut rows,
                    "precision",
                    format!("C {c}, strict f64"),
                    dx,
                    Which::LeapFrog,
                    s64,
                );
                push(
                    &mut rows,
                    "precision",
                    format!("C {c}, strict f32"),
                    dx,
                    Which::LeapFrog,
                    s32,
                );
            }
            push(
                &mut rows,
                "precision",
                format!("C {c}, f64"),
                dx,
                Which::LeapFrog,
                o64,
            );
            let mut o32 = o32;
            o32.text = format!("{} (f32/f64 {:.3})", o32.text, ratio);
            push(
                &mut rows,
                "precision",
                format!("C {c}, f32"),
                dx,
                Which::LeapFrog,
                o32,
            );
        }
    }
    print_section(
        &rows,
        "precision",
        "f32 against f64 (Table 1, parameter dx)",
        "dx",
    );
    for c in [0.5, 0.1, 0.05, 0.02, 0.01, 0.005] {
        let pipe = Pipe1d {
            courant: c,
            ..coarse()
        };
        let o64 = run_pipe::<f64>(&pipe, Which::LeapFrog);
        let mut o32 = run_pipe::<f32>(&pipe, Which::LeapFrog);
        o32.text = format!(
            "{} (f32/f64 {:.3}, excess rms in quadrature {:.2e})",
            o32.text,
            o32.eps_wave / o64.eps_wave,
            (o32.rms.powi(2) - o64.rms.powi(2)).max(0.0).sqrt()
        );
        push(
            &mut rows,
            "precision_steps",
            format!("C {c}, f64"),
            c,
            Which::LeapFrog,
            o64,
        );
        push(
            &mut rows,
            "precision_steps",
            format!("C {c}, f32"),
            c,
            Which::LeapFrog,
            o32,
        );
    }
    print_section(
        &rows,
        "precision_steps",
        "f32 against f64 by number of steps (dx 0.1, parameter C)",
        "C",
    );

    // Long run: energy of a closed line over 1e5 steps.
    println!(
        "\n### Long runs: energy of a closed line (40 particles, free ends, strict), 1e5 steps\n"
    );
    println!("| integrator | C | max abs(E/E0 - 1) | E_end/E0 | outcome |");
    println!("|---|---|---|---|---|");
    for (which, c) in [
        (Which::LeapFrog, 0.05),
        (Which::LeapFrog, 1.0),
        (Which::LeapFrog, 1.9),
        (Which::PredictorCorrector, 0.05),
        (Which::PredictorCorrector, 0.2),
    ] {
        let (dev, end, text) = closed_line_energy(which, c, 100_000)?;
        println!(
            "| {} | {c} | {} | {} | {text} |",
            which.name(),
            short(dev),
            short(end)
        );
        rows.push(Row {
            section: "long",
            case: format!("closed line C {c}"),
            parameter: c,
            integrator: which.name(),
            eps_wave: dev,
            rms: end,
            steps: 1e5,
            outcome: text,
        });
    }

    // Cost of the checks: finite + growth scan every step against no scan but at the last
    // step, interleaved, best of 15 (the machine is shared: single timings are noisy).
    let table1 = Pipe1d {
        courant: 0.5,
        ..Pipe1d::table1()
    };
    let mut every = f64::INFINITY;
    let mut never = f64::INFINITY;
    let mut default = f64::INFINITY;
    for _ in 0..15 {
        every = every.min(timed(&table1, Some(100.0), 1)?);
        never = never.min(timed(&table1, None, u64::MAX)?);
        default = default.min(timed(&table1, Some(100.0), 16)?);
    }
    // The run-time difference is below the timing noise here; time the scan itself: the
    // same passes over the fields as the finite and growth checks, against a step.
    let mut sim = table1.build::<f64>()?;
    let stats = sim.run(table1.t_end)?;
    let step_s = stats.wall_s() / stats.steps as f64;
    let scans = 20_000;
    let clock = Instant::now();
    let mut sink = 0.0_f64;
    for _ in 0..scans {
        let p = std::hint::black_box(sim.particles());
        let mut finite = true;
        let (mut d, mut v) = (0.0_f64, 0.0_f64);
        for i in 0..p.len() {
            finite &= p.drho()[i].is_finite() && p.u()[i][0].is_finite() && p.x()[i][0].is_finite();
            d = d.max(p.drho()[i].abs());
            v = v.max(p.u()[i][0].abs());
        }
        sink += d + v + f64::from(u8::from(finite));
    }
    std::hint::black_box(sink);
    let scan_s = clock.elapsed().as_secs_f64() / scans as f64;
    let per_step = scan_s / step_s;
    let overhead = per_step / 16.0;
    println!(
        "\nscan of the fields {:.2} us, a step {:.1} us: checks cost {:.3}% of a step when run every step, {:.4}% at the default interval of 16",
        1e6 * scan_s,
        1e6 * step_s,
        100.0 * per_step,
        100.0 * overhead
    );
    println!(
        "whole runs (Table 1 at C 0.5, best of 15): checks every step {every:.4} s, never {never:.4} s ({:+.2}%), every 16 steps {default:.4} s ({:+.2}%)",
        100.0 * (every / never - 1.0),
        100.0 * (default / never - 1.0)
    );

    // CSV.
    let path = out.join("stability.csv");
    let mut w = csv::Writer::from_path(&path)?;
    w.write_record([
        "section",
        "case",
        "parameter",
        "integrator",
        "eps_wave",
        "rms_over_pa",
        "steps",
        "outcome",
    ])?;
    for r in &rows {
        w.write_record([
            r.section.to_string(),
            r.case.clone(),
            format!("{:.9e}", r.parameter),
            r.integrator.to_string(),
            format!("{:.9e}", r.eps_wave),
            format!("{:.9e}", r.rms),
            format!("{}", r.steps),
            r.outcome.clone(),
        ])?;
    }
    w.flush()?;
    println!("\nwrote {}", path.display());
    println!(
        "{}",
        common::summary_line(&[
            ("lf_limit_c", format!("{lf_limit_c:.5}")),
            ("pc_limit_c", format!("{pc_limit_c:.5}")),
            ("growth_check_overhead", format!("{overhead:.4}")),
            ("f32_floor_dx", format!("{f32_floor}")),
            ("wall_s", format!("{:.2}", start.elapsed().as_secs_f64())),
        ])
    );
    Ok(())
}

/// The predictor-corrector's Courant limit for a run of fixed duration: the budget's
/// steps depend on C, so the limit is the fixed point of C -> limit(steps(C)), found by
/// bisection with the lattice spectrum.
fn pc_fixed_point(pipe: &Pipe1d) -> f64 {
    let hl = lattice_spectrum::<f64, 1, _>(&CubicSpline, pipe.h(), pipe.dx)
        .map(|s| s.h_lambda_max)
        .unwrap_or(f64::NAN);
    let limit = |c: f64| {
        let steps = pipe.t_end * pipe.c0 / (c * pipe.h());
        stable_omega_dt(
            predictor_corrector_amplification,
            GrowthBudget::over_steps(steps),
        ) / hl
    };
    let (mut lo, mut hi) = (1e-6, 2.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if limit(mid) > mid {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Wall time of Table 1 with the growth check at `factor` every `interval` steps.
fn timed(
    pipe: &Pipe1d,
    factor: Option<f64>,
    interval: u64,
) -> std::result::Result<f64, Box<dyn StdError>> {
    let mut sim = SimulationBuilder::new(
        pipe.particles::<f64>()?,
        LinearAcoustics::new(pipe.rho0, pipe.c0)?,
        PlaneWave::new(pipe.amplitude, pipe.omega, pipe.c0, pipe.rho0, [1.0])?,
        pipe.h(),
        pipe.dt(),
    )
    .growth_bound(factor)
    .check_interval(interval)
    .build()?;
    Ok(sim.run(pipe.t_end)?.wall_s())
}

/// A closed line of 40 fluid particles (free ends, no source) with a Gaussian pulse;
/// returns the largest relative energy deviation, the final energy ratio and the outcome.
fn closed_line_energy(
    which: Which,
    courant: f64,
    steps: u64,
) -> std::result::Result<(f64, f64, String), Box<dyn StdError>> {
    let (n, dx, c0, rho0) = (40usize, 0.1, 340.0, 1.0);
    let h = 3.25 * dx;
    let x: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 * dx]).collect();
    let centre = 0.5 * (n - 1) as f64 * dx;
    let drho: Vec<f64> = x
        .iter()
        .map(|x| 1e-4 * (-((x[0] - centre) / (4.0 * dx)).powi(2)).exp())
        .collect();
    let particles = Particles::new(
        x,
        vec![[0.0]; n],
        drho,
        vec![rho0 * dx; n],
        vec![Role::Fluid; n],
    )?;
    let equations = LinearAcoustics::new(rho0, c0)?.with_linearisation(Linearisation::Strict);
    let dt = courant * h / c0;
    let energy = |p: &Particles<f64, 1>| -> f64 {
        (0..p.len())
            .map(|i| {
                p.mass()[i] * (0.5 * p.u()[i][0].powi(2) + 0.5 * (c0 / rho0 * p.drho()[i]).powi(2))
            })
            .sum()
    };
    let t_end = steps as f64 * dt;
    let e0 = energy(&particles);
    let mut dev = 0.0_f64;
    let mut last = 1.0;
    let mut observe = |v: &StepView<'_, f64, 1>| {
        if v.step % 100 == 0 {
            last = energy(v.particles) / e0;
            dev = dev.max((last - 1.0).abs());
        }
        ControlFlow::Continue(())
    };
    let builder = SimulationBuilder::new(particles, equations, NoSource, h, dt)
        .stability_check(StabilityCheck::Off);
    let result = match which {
        Which::LeapFrog => {
            let mut sim = builder.build()?;
            sim.run_with(t_end, &mut observe).map(|_| ())
        }
        Which::PredictorCorrector => {
            let mut sim = builder.integrator(PredictorCorrector::new()).build()?;
            sim.run_with(t_end, &mut observe).map(|_| ())
        }
    };
    let text = match result {
        Ok(()) => "ok".to_string(),
        Err(e) => format!("{e}"),
    };
    Ok((dev, last, text))
}
