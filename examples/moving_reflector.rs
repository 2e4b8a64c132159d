//! A tone reflected by a rigid wall moving at constant speed: the reflected frequency
//! against `f (1 - M) / (1 + M)` (receding) and `f (1 + M) / (1 - M)` (approaching).
//!
//! ```text
//! cargo run --release --example moving_reflector -- --mach 0.5    # approaching
//! cargo run --release --example moving_reflector -- --mach -0.5   # receding
//! cargo run --release --example moving_reflector -- --sweep       # |M| 0.05 to 0.5, both ways
//! ```
//!
//! Writes `probe.csv` (time, pressure with the wall, without it, and their difference:
//! the reflection) and `probe.png` (the fitted window) into `--out`; with `--sweep` also `sweep.csv` and
//! `sweep.png`. Last line:
//!
//! `f_reflected=.. f_reflected_exact=.. err=.. f_reflected_predicted=.. amplitude_ratio=.. mach=.. ppw=.. particles=.. steps=.. wall_s=..`
//!
//! (frequencies in Hz, fitted by least squares over whole periods of the reflection,
//! `sph_acoustics::fit_tone`; `err` relative; `f_reflected_predicted` the Doppler shift
//! with the scheme's own phase speeds, from the lattice dispersion relation;
//! `amplitude_ratio` reflected over incident, 1 for a rigid wall at rest; `wall_s` both
//! runs, with and without the wall.)

mod common;

use clap::Parser;
use common::plot::{Mark, Plot, Series};
use sph_acoustics::scene::{MovingReflector1d, MovingReflectorOutcome};
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// A rigid wall moving at constant speed, reflecting a tone.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Wall speed over the speed of sound: positive approaching the source, negative
    /// receding; |M| in [1e-3, 1).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    mach: f64,
    /// Frequency of the tone (Hz).
    #[arg(long, default_value_t = 340.0, allow_negative_numbers = true)]
    freq: f64,
    /// Particles per wavelength of the incident tone.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    ppw: f64,
    /// Periods of the reflected tone measured.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    periods: f64,
    /// Also run |M| = 0.05, 0.1, 0.2, 0.3, 0.4 and 0.5, approaching and receding.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/moving_reflector")]
    out: PathBuf,
}

fn case(args: &Args, mach: f64) -> MovingReflector1d {
    MovingReflector1d {
        mach,
        frequency: args.freq,
        ppw: args.ppw,
        periods: args.periods,
        ..MovingReflector1d::default()
    }
}

fn error(o: &MovingReflectorOutcome) -> f64 {
    o.f_reflected / o.f_reflected_exact - 1.0
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    let start = Instant::now();
    let o = case(args, args.mach).run::<f64>()?;
    let wall_s = start.elapsed().as_secs_f64();
    let dir = common::out_dir(&args.out)?;
    common::write_csv(
        &dir.join("probe.csv"),
        &["t_s", "p_with_wall_pa", "p_free_pa", "p_reflected_pa"],
        o.times
            .iter()
            .zip(o.with_wall.iter().zip(&o.free))
            .map(|(&t, (&a, &b))| vec![t, a, b, a - b]),
    )?;
    // The picture shows the fitted window and a little before it.
    let shown = o.window.0 - 0.25 * (o.window.1 - o.window.0);
    let ms = |values: Vec<f64>| -> Vec<(f64, f64)> {
        o.times
            .iter()
            .zip(values)
            .filter(|(&t, _)| t >= shown)
            .map(|(&t, p)| (t * 1e3, p))
            .collect()
    };
    Plot::new(
        format!(
            "Mach {} ({}): reflected f {:.3} Hz (exact {:.3}, scheme {:.3})",
            args.mach,
            if args.mach > 0.0 {
                "approaching"
            } else {
                "receding"
            },
            o.f_reflected,
            o.f_reflected_exact,
            o.f_reflected_predicted
        ),
        "t (ms)",
        "p (Pa)",
    )
    .with(Series::new(
        format!("incident (run without the wall), x = {:.1} m", o.probe),
        ms(o.free.clone()),
        Mark::Dashed,
    ))
    .with(Series::new(
        "reflected (with the wall minus without)",
        ms(o.with_wall
            .iter()
            .zip(&o.free)
            .map(|(a, b)| a - b)
            .collect()),
        Mark::Line,
    ))
    .write_png(&dir.join("probe.png"), 1000, 560)?;
    if args.sweep {
        sweep(args, &dir)?;
    }
    Ok(common::summary_line(&[
        ("f_reflected", format!("{:.4}", o.f_reflected)),
        ("f_reflected_exact", format!("{:.4}", o.f_reflected_exact)),
        ("err", common::sci(error(&o))),
        (
            "f_reflected_predicted",
            format!("{:.4}", o.f_reflected_predicted),
        ),
        ("amplitude_ratio", format!("{:.5}", o.amplitude_ratio)),
        ("mach", common::number(args.mach)),
        ("ppw", common::number(args.ppw)),
        ("particles", o.particles.to_string()),
        ("steps", o.steps.to_string()),
        ("wall_s", format!("{wall_s:.3}")),
    ]))
}

/// Reflected-frequency errors against |M|, approaching and receding.
fn sweep(args: &Args, dir: &std::path::Path) -> Result<(), Box<dyn Error>> {
    let mut rows = Vec::new();
    for speed in [0.05, 0.1, 0.2, 0.3, 0.4, 0.5] {
        for mach in [speed, -speed] {
            let o = case(args, mach).run::<f64>()?;
            println!(
                "mach={mach} f_reflected={:.4} f_reflected_exact={:.4} f_reflected_predicted={:.4} err={:.3e} amplitude_ratio={:.5}",
                o.f_reflected, o.f_reflected_exact, o.f_reflected_predicted, error(&o), o.amplitude_ratio
            );
            rows.push(vec![
                mach,
                o.f_reflected,
                o.f_reflected_exact,
                o.f_reflected_predicted,
                error(&o),
                o.amplitude_ratio,
            ]);
        }
    }
    common::write_csv(
        &dir.join("sweep.csv"),
        &[
            "mach",
            "f_reflected_hz",
            "f_reflected_exact_hz",
            "f_reflected_predicted_hz",
            "err",
            "amplitude_ratio",
        ],
        rows.clone(),
    )?;
    let series = |sign: f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r[0] * sign > 0.0)
            .map(|r| (r[0].abs(), r[4].abs().max(1e-9)))
            .collect()
    };
    Plot::new(
        "Doppler shift at a moving wall: |f / f_exact - 1|",
        "|Mach number|",
        "relative frequency error",
    )
    .log_log()
    .with(Series::new("approaching", series(1.0), Mark::LinePoints))
    .with(Series::new("receding", series(-1.0), Mark::LinePoints))
    .write_png(&dir.join("sweep.png"), 900, 560)?;
    Ok(())
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
