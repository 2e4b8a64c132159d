//! A Gaussian pulse reflecting from the end of a 1D pipe: rigid (R = +1), soft (R = -1)
//! or absorbing (a sponge layer backed by a rigid wall, R = 0).
//!
//! ```text
//! cargo run --release --example reflection_1d -- --end rigid
//! cargo run --release --example reflection_1d -- --end absorbing --sweep --out out/refl
//! ```
//!
//! Writes `probe_<end>.csv` (time, probe pressure, free reference, exact) and
//! `reflection_<end>.png`; with `--sweep` (absorbing) also `sponge_sweep.csv` and
//! `sponge_sweep.png` (reflection against layer thickness). Last line:
//!
//! `r_measured=.. r_boundary=.. r_exact=.. shape_err=.. dx=.. particles_per_sigma=.. wall_s=..`
//!
//! `r_measured` is the reflected extreme over the incident peak at the probe (includes
//! the bulk dispersion of the longer path); `r_boundary` compares with a free reference
//! run at the mirror point, isolating the end.

mod common;

use clap::{Parser, ValueEnum};
use common::plot::{Mark, Plot, Series};
use sph_acoustics::scene::{PipeEnd, PulseReflection1d, SpongeTone1d};
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Pipe ends offered on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum End {
    /// Rigid wall (mirror images), R = +1.
    Rigid,
    /// Pressure-release wall, R = -1.
    Soft,
    /// Sponge layer backed by a rigid wall, R = 0.
    Absorbing,
}

/// Reflection of a Gaussian pulse from the end of a pipe.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// The end the pulse meets.
    #[arg(long, value_enum, default_value_t = End::Rigid)]
    end: End,
    /// Particle spacing dx (m).
    #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
    dx: f64,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 3.25, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Courant number C = c0 dt / h.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    courant: f64,
    /// Pulse standard deviation (m).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    sigma: f64,
    /// Sponge thickness (m), for --end absorbing.
    #[arg(long, default_value_t = 2.5, allow_negative_numbers = true)]
    sponge_thickness: f64,
    /// Continuum round-trip amplitude factor of the sponge, in (0, 1).
    #[arg(long, default_value_t = 1e-4, allow_negative_numbers = true)]
    sponge_round_trip: f64,
    /// With --end absorbing: also sweep the sponge thickness.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/reflection_1d")]
    out: PathBuf,
    /// Skip the CSV and PNG output.
    #[arg(long)]
    no_output: bool,
}

fn sweep(base: &PulseReflection1d, args: &Args) -> Result<(), Box<dyn Error>> {
    let lambda = 2.0 * std::f64::consts::PI * base.sigma;
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for round_trip in [1e-2, 1e-4, 1e-6] {
        let mut points = Vec::new();
        for sigmas in [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 12.5] {
            let case = PulseReflection1d {
                sponge_thickness: sigmas * base.sigma,
                sponge_round_trip: round_trip,
                ..*base
            };
            match case.run::<f64>() {
                Ok(o) => {
                    println!(
                        "sponge {:6.3} m = {:5.2} sigma = {:5.3} lambda, round trip {:.0e}: |r_boundary| = {:.3e}, |r_measured| = {:.3e}",
                        case.sponge_thickness,
                        sigmas,
                        case.sponge_thickness / lambda,
                        round_trip,
                        o.r_boundary.abs(),
                        o.r_measured.abs()
                    );
                    rows.push(vec![
                        case.sponge_thickness,
                        case.sponge_thickness / lambda,
                        round_trip,
                        o.r_boundary.abs(),
                        o.r_measured.abs(),
                    ]);
                    points.push((case.sponge_thickness / lambda, o.r_boundary.abs().log10()));
                }
                Err(e) => println!(
                    "sponge {:6.3} m, round trip {round_trip:.0e}: skipped ({e})",
                    case.sponge_thickness
                ),
            }
        }
        series.push(Series::new(
            format!("pulse, round trip {round_trip:.0e}"),
            points,
            Mark::LinePoints,
        ));
    }
    // A carrier wave, where "wavelength" has its plain meaning.
    let mut tone_rows = Vec::new();
    for ppw in [50.0, 100.0] {
        let mut points = Vec::new();
        for wavelengths in [0.25, 0.5, 1.0, 2.0, 3.0] {
            let case = SpongeTone1d {
                dx: 0.25 / ppw,
                sponge_wavelengths: wavelengths,
                round_trip: 1e-4,
                ..SpongeTone1d::default()
            };
            match case.run::<f64>() {
                Ok(r) => {
                    println!(
                        "tone, {ppw} particles per wavelength, sponge {wavelengths} lambda, round trip 1e-4: reflected {r:.3e}"
                    );
                    tone_rows.push(vec![ppw, wavelengths, r]);
                    points.push((wavelengths, r.log10()));
                }
                Err(e) => println!(
                    "tone, {ppw} particles per wavelength, sponge {wavelengths} lambda: skipped ({e})"
                ),
            }
        }
        series.push(Series::new(
            format!("tone, {ppw} particles per wavelength, round trip 1e-4"),
            points,
            Mark::Dashed,
        ));
    }
    if !args.no_output {
        let dir = common::out_dir(&args.out)?;
        common::write_csv(
            &dir.join("sponge_tone_sweep.csv"),
            &["particles_per_wavelength", "thickness_lambda", "reflected"],
            tone_rows,
        )?;
        let csv = dir.join("sponge_sweep.csv");
        common::write_csv(
            &csv,
            &[
                "thickness_m",
                "thickness_lambda",
                "round_trip",
                "r_boundary_abs",
                "r_measured_abs",
            ],
            rows,
        )?;
        let mut plot = Plot::new(
            format!(
                "Sponge reflection: pulse sigma = {} m (lambda = 2 pi sigma, dx = {} m) and tone",
                base.sigma, base.dx
            ),
            "layer thickness / lambda",
            "log10 (|reflected| / incident)",
        );
        for s in series {
            plot = plot.with(s);
        }
        let png = dir.join("sponge_sweep.png");
        plot.write_png(&png, 1000, 600)?;
        println!("wrote {} and {}", csv.display(), png.display());
    }
    Ok(())
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    let start = Instant::now();
    let end = match args.end {
        End::Rigid => PipeEnd::Rigid,
        End::Soft => PipeEnd::Soft,
        End::Absorbing => PipeEnd::Absorbing,
    };
    let case = PulseReflection1d {
        dx: args.dx,
        h_ratio: args.h_ratio,
        courant: args.courant,
        sigma: args.sigma,
        end,
        sponge_thickness: args.sponge_thickness,
        sponge_round_trip: args.sponge_round_trip,
        ..PulseReflection1d::default()
    };
    let o = case.run::<f64>()?;
    let wall_s = start.elapsed().as_secs_f64();
    let name = format!("{:?}", args.end).to_lowercase();
    if !args.no_output {
        let dir = common::out_dir(&args.out)?;
        let csv = dir.join(format!("probe_{name}.csv"));
        common::write_csv(
            &csv,
            &["t_s", "p_probe_pa", "p_free_reference_pa", "p_exact_pa"],
            (0..o.t.len()).map(|i| vec![o.t[i], o.p_probe[i], o.p_free[i], o.p_exact[i]]),
        )?;
        let ms = |v: &[f64]| -> Vec<(f64, f64)> {
            o.t.iter().zip(v).map(|(t, p)| (t * 1e3, *p)).collect()
        };
        let sph: Vec<(f64, f64)> = ms(&o.p_probe).into_iter().step_by(6).collect();
        let plot = Plot::new(
            format!(
                "{name} end at {:.2} m, probe at {:.2} m, dx {} m, sigma {} m: R = {:.5}",
                case.x_end(),
                o.x_probe,
                case.dx,
                case.sigma,
                o.r_measured
            ),
            "t (ms)",
            "p (Pa)",
        )
        .with(Series::new("exact (R exact)", ms(&o.p_exact), Mark::Line))
        .with(Series::new("SPH probe (every 6th step)", sph, Mark::Points));
        let png = dir.join(format!("reflection_{name}.png"));
        plot.write_png(&png, 1000, 600)?;
        println!("wrote {} and {}", csv.display(), png.display());
    }
    if args.sweep && end == PipeEnd::Absorbing {
        sweep(&case, args)?;
    }
    let fmt = |r: f64| {
        if end == PipeEnd::Absorbing {
            common::sci(r)
        } else {
            format!("{r:.6}")
        }
    };
    let mut pairs = vec![
        ("r_measured", fmt(o.r_measured)),
        ("r_boundary", fmt(o.r_boundary)),
        ("r_exact", format!("{}", o.r_exact)),
        ("shape_err", common::sci(o.shape_error)),
        ("dx", format!("{}", case.dx)),
        (
            "particles_per_sigma",
            format!("{:.1}", case.sigma / case.dx),
        ),
    ];
    if end == PipeEnd::Absorbing {
        pairs.push((
            "sponge_lambda",
            format!(
                "{:.3}",
                case.sponge_thickness / (2.0 * std::f64::consts::PI * case.sigma)
            ),
        ));
    }
    pairs.push(("steps", o.stats.steps.to_string()));
    pairs.push(("wall_s", format!("{:.4}", wall_s)));
    Ok(common::summary_line(&pairs))
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
