//! The first mode of a closed pipe (rigid walls at both ends): its frequency against
//! `c0 / 2L`.
//!
//! ```text
//! cargo run --release --example standing_wave
//! cargo run --release --example standing_wave -- --dx 0.005 --h-ratio 3 --sweep --out out/sw
//! ```
//!
//! Writes `mode.csv` (time, modal amplitude, exact cosine) and `standing_wave.png`; with
//! `--sweep` also `frequency_sweep.csv` / `.png` (frequency error against dx for h/dx
//! 3.25 and 3). Last line:
//!
//! `f_measured=.. f_exact=.. rel_err=.. f_scheme=.. scheme_rel_err=.. dx=.. h_ratio=.. wall_s=..`
//!
//! With `--vtk DIR` (build with `--features vtk`) it also writes particle snapshots
//! every `--vtk-every` steps, `DIR/standing_wave_NNNNNN.vtk`, and
//! `DIR/standing_wave.vtk.series`, which ParaView opens as one time series.
//!
//! `f_scheme` is the frequency the discrete operator predicts for this mode (lattice
//! sum of the kernel gradient, leap-frog): the measured frequency matches it to about
//! 1e-8, and differs from `c0 / 2L` by the lattice dispersion (+0.16% at h/dx 3.25)
//! and the smoothing error `-(k h)^2 / 6`.

mod common;

use clap::Parser;
use common::plot::{Mark, Plot, Series};
use sph_acoustics::scene::{StandingWave1d, StandingWaveOutcome};
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Frequency of the first mode of a closed pipe.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Particle spacing dx (m).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    dx: f64,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 3.25, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Courant number C = c0 dt / h.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    courant: f64,
    /// Pipe length L (m).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    length: f64,
    /// Periods to run.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    periods: f64,
    /// Also sweep dx for h/dx 3.25 and 3.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/standing_wave")]
    out: PathBuf,
    /// Skip the CSV and PNG output.
    #[arg(long)]
    no_output: bool,
    /// Write VTK particle snapshots for ParaView into this folder (needs the `vtk`
    /// feature: `cargo run --release --features vtk --example standing_wave -- --vtk DIR`).
    #[arg(long)]
    vtk: Option<PathBuf>,
    /// Steps between VTK snapshots.
    #[arg(long, default_value_t = 20)]
    vtk_every: u64,
}

/// Runs `case`, writing a VTK snapshot every `every` steps into `dir`; returns the
/// outcome and the number of snapshots.
#[cfg(feature = "vtk")]
fn run_with_vtk(
    case: &StandingWave1d,
    dir: &std::path::Path,
    every: u64,
) -> Result<(StandingWaveOutcome, usize), Box<dyn Error>> {
    use sph_acoustics::vtk::VtkSeries;
    let equations = sph_acoustics::LinearAcoustics::new(case.rho0, case.c0)?;
    let mut series = VtkSeries::new(dir, "standing_wave")?;
    let mut failure = None;
    let outcome = case.run_observed::<f64>(|view| {
        if failure.is_none() && view.step % every == 0 {
            if let Err(e) = series.write(view.t, view.particles, &equations) {
                failure = Some(e);
            }
        }
    })?;
    if let Some(e) = failure {
        return Err(e.into());
    }
    println!(
        "wrote {} VTK snapshots; open {} in ParaView",
        series.len(),
        series.series_path().display()
    );
    Ok((outcome, series.len()))
}

#[cfg(not(feature = "vtk"))]
fn run_with_vtk(
    _case: &StandingWave1d,
    _dir: &std::path::Path,
    _every: u64,
) -> Result<(StandingWaveOutcome, usize), Box<dyn Error>> {
    Err("--vtk needs the `vtk` feature: cargo run --release --features vtk --example standing_wave -- --vtk DIR".into())
}

fn sweep(base: &StandingWave1d, args: &Args) -> Result<(), Box<dyn Error>> {
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for h_ratio in [3.25, 3.0] {
        let (mut measured, mut predicted) = (Vec::new(), Vec::new());
        for dx in [0.04, 0.02, 0.01, 0.005, 0.0025] {
            let case = StandingWave1d {
                dx,
                h_ratio,
                ..*base
            };
            let o = case.run::<f64>()?;
            let err = o.f_measured / o.f_exact - 1.0;
            let lattice_err = o.f_scheme / o.f_exact - 1.0;
            println!(
                "h/dx {h_ratio}, dx {dx}: f = {:.6} Hz, f/f_exact - 1 = {err:+.3e} (scheme predicts {lattice_err:+.3e})",
                o.f_measured
            );
            rows.push(vec![h_ratio, dx, o.f_measured, o.f_exact, o.f_scheme, err]);
            measured.push((dx, 100.0 * err));
            predicted.push((dx, 100.0 * lattice_err));
        }
        series.push(Series::new(
            format!("measured, h/dx = {h_ratio}"),
            measured,
            Mark::Points,
        ));
        series.push(Series::new(
            format!("scheme prediction, h/dx = {h_ratio}"),
            predicted,
            Mark::Dashed,
        ));
    }
    if !args.no_output {
        let dir = common::out_dir(&args.out)?;
        let csv = dir.join("frequency_sweep.csv");
        common::write_csv(
            &csv,
            &[
                "h_ratio",
                "dx_m",
                "f_measured_hz",
                "f_exact_hz",
                "f_scheme_hz",
                "rel_err",
            ],
            rows,
        )?;
        let mut plot = Plot::new(
            format!(
                "Closed pipe L = {} m, first mode: frequency error",
                base.length
            ),
            "dx (m)",
            "f / (c0 / 2L) - 1 (%)",
        );
        for s in series {
            plot = plot.with(s);
        }
        let png = dir.join("frequency_sweep.png");
        plot.write_png(&png, 1000, 600)?;
        println!("wrote {} and {}", csv.display(), png.display());
    }
    Ok(())
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    let start = Instant::now();
    let case = StandingWave1d {
        dx: args.dx,
        h_ratio: args.h_ratio,
        courant: args.courant,
        length: args.length,
        periods: args.periods,
        ..StandingWave1d::default()
    };
    if args.vtk_every == 0 {
        return Err("--vtk-every must be at least 1".into());
    }
    let (o, snapshots) = match &args.vtk {
        Some(dir) => run_with_vtk(&case, dir, args.vtk_every)?,
        None => (case.run::<f64>()?, 0),
    };
    let wall_s = start.elapsed().as_secs_f64();
    if !args.no_output {
        let dir = common::out_dir(&args.out)?;
        let two_pi = 2.0 * std::f64::consts::PI;
        let csv = dir.join("mode.csv");
        common::write_csv(
            &csv,
            &["t_s", "mode_amplitude", "exact_cos"],
            o.t.iter()
                .zip(&o.mode)
                .map(|(t, a)| vec![*t, *a, (two_pi * o.f_exact * t).cos()]),
        )?;
        let stride = (o.t.len() / 150).max(1);
        let sph: Vec<(f64, f64)> =
            o.t.iter()
                .zip(&o.mode)
                .step_by(stride)
                .map(|(t, a)| (t * 1e3, *a))
                .collect();
        let exact: Vec<(f64, f64)> =
            o.t.iter()
                .map(|t| (t * 1e3, (two_pi * o.f_exact * t).cos()))
                .collect();
        let plot = Plot::new(
            format!(
                "Closed pipe L = {} m, dx = {} m, h/dx = {}: f = {:.4} Hz, c0/2L = {:.4} Hz",
                o.length, case.dx, case.h_ratio, o.f_measured, o.f_exact
            ),
            "t (ms)",
            "modal amplitude a(t) / a(0)",
        )
        .with(Series::new("cos(2 pi c0 t / 2L)", exact, Mark::Line))
        .with(Series::new("SPH", sph, Mark::Points));
        let png = dir.join("standing_wave.png");
        plot.write_png(&png, 1000, 600)?;
        println!("wrote {} and {}", csv.display(), png.display());
    }
    if args.sweep {
        sweep(&case, args)?;
    }
    let mut summary = vec![
        ("f_measured", format!("{:.6}", o.f_measured)),
        ("f_exact", format!("{:.6}", o.f_exact)),
        ("rel_err", common::sci(o.f_measured / o.f_exact - 1.0)),
        ("f_scheme", format!("{:.6}", o.f_scheme)),
        (
            "scheme_rel_err",
            common::sci(o.f_measured / o.f_scheme - 1.0),
        ),
        ("dx", format!("{}", case.dx)),
        ("h_ratio", format!("{}", case.h_ratio)),
        ("steps", o.stats.steps.to_string()),
    ];
    if args.vtk.is_some() {
        summary.push(("vtk_snapshots", snapshots.to_string()));
    }
    summary.push(("wall_s", format!("{:.4}", wall_s)));
    Ok(common::summary_line(&summary))
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
