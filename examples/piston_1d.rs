//! A vibrating piston at the end of a pipe: the radiated pressure amplitude against
//! `rho0 c0 u_max`, and where it departs as the displacement grows.
//!
//! ```text
//! cargo run --release --example piston_1d
//! cargo run --release --example piston_1d -- --amplitude-m 1e-3 --freq 340 --dx 0.01
//! cargo run --release --example piston_1d -- --sweep    # displacement 1e-3 dx to 0.2 dx
//! ```
//!
//! Writes `probe.csv` (time, pressure at the probe, the linear solution) and
//! `probe.png` into `--out`; with `--sweep` also `sweep.csv` and `sweep.png`. Last line:
//!
//! `p_measured=.. p_exact=.. err=.. second_harmonic=.. f_measured=.. displacement_ratio=.. disorder=.. moving=.. particles=.. steps=.. wall_s=..`
//!
//! (pressures in Pa, the amplitude of a tone fitted at the probe two wavelengths out,
//! `sph_acoustics::fit_tone`; `err` relative; `second_harmonic` its amplitude over the
//! fundamental's; `displacement_ratio` the piston's amplitude over dx; `disorder` the
//! moving particles' largest relative change of a nearest-neighbour distance since the
//! build, with a `warning:` line above 0.5, where they have paired up.)

mod common;

use clap::Parser;
use common::plot::{Mark, Plot, Series};
use sph_acoustics::scene::Piston1d;
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// A vibrating piston radiating into a pipe.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Displacement amplitude of the piston (m).
    #[arg(long, default_value_t = 1e-5, allow_negative_numbers = true)]
    amplitude_m: f64,
    /// Frequency (Hz).
    #[arg(long, default_value_t = 340.0, allow_negative_numbers = true)]
    freq: f64,
    /// Particle spacing (m).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    dx: f64,
    /// Keep the particles fixed (strictly linear acoustics; the displacement must stay
    /// below dx / 4) instead of moving them with the fluid.
    #[arg(long)]
    fixed: bool,
    /// Also run displacements of 1e-3 to 0.2 spacings and plot the amplitude error.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/piston_1d")]
    out: PathBuf,
}

fn case(args: &Args, amplitude_m: f64) -> Piston1d {
    Piston1d {
        amplitude_m,
        frequency: args.freq,
        dx: args.dx,
        moving: !args.fixed,
        ..Piston1d::default()
    }
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    let start = Instant::now();
    let case_now = case(args, args.amplitude_m);
    let o = case_now.run::<f64>()?;
    let wall_s = start.elapsed().as_secs_f64();
    for warning in &o.warnings {
        eprintln!("warning: {warning}");
    }
    let dir = common::out_dir(&args.out)?;
    let c0 = case_now.c0;
    // The linear solution after the switch-on: rho0 c0 u(t - x / c0), u = u_max sin.
    let exact = |t: f64| {
        let tau = t - o.probe / c0;
        if tau < 1.0 / args.freq {
            f64::NAN
        } else {
            o.p_exact * (2.0 * std::f64::consts::PI * args.freq * tau).sin()
        }
    };
    common::write_csv(
        &dir.join("probe.csv"),
        &["t_s", "p_pa", "p_linear_pa"],
        o.times
            .iter()
            .zip(&o.pressure)
            .map(|(&t, &p)| vec![t, p, exact(t)]),
    )?;
    Plot::new(
        format!(
            "Piston, displacement {:.3e} m ({:.3e} dx): p {:.4e} Pa (linear {:.4e})",
            args.amplitude_m, o.displacement_ratio, o.p_measured, o.p_exact
        ),
        "t (ms)",
        "p (Pa)",
    )
    .with(Series::new(
        format!("SPH at x = {:.1} m", o.probe),
        o.times
            .iter()
            .zip(&o.pressure)
            .map(|(&t, &p)| (t * 1e3, p))
            .collect(),
        Mark::Line,
    ))
    .with(Series::new(
        "linear: rho0 c0 u(t - x/c0)",
        o.times
            .iter()
            .map(|&t| (t * 1e3, exact(t)))
            .filter(|(_, p)| p.is_finite())
            .collect(),
        Mark::Dashed,
    ))
    .write_png(&dir.join("probe.png"), 1000, 560)?;
    if args.sweep {
        sweep(args, &dir)?;
    }
    Ok(common::summary_line(&[
        ("p_measured", common::sci(o.p_measured)),
        ("p_exact", common::sci(o.p_exact)),
        ("err", common::sci(o.p_measured / o.p_exact - 1.0)),
        ("second_harmonic", common::sci(o.second_harmonic)),
        ("f_measured", format!("{:.4}", o.f_measured)),
        ("displacement_ratio", common::sci(o.displacement_ratio)),
        ("disorder", common::sci(o.disorder)),
        ("moving", (!args.fixed).to_string()),
        ("particles", o.particles.to_string()),
        ("steps", o.steps.to_string()),
        ("wall_s", format!("{wall_s:.3}")),
    ]))
}

/// The amplitude error and the second harmonic against the displacement.
fn sweep(args: &Args, dir: &std::path::Path) -> Result<(), Box<dyn Error>> {
    let dx = args.dx;
    let mut rows = Vec::new();
    for ratio in [1e-3, 3e-3, 1e-2, 2e-2, 3e-2, 5e-2, 0.07, 0.1, 0.2] {
        let o = match case(args, ratio * dx).run::<f64>() {
            Ok(o) => o,
            Err(e) => {
                println!("displacement_ratio={ratio} refused: {e}");
                continue;
            }
        };
        let err = o.p_measured / o.p_exact - 1.0;
        println!(
            "displacement_ratio={ratio} p_measured={:.4e} p_exact={:.4e} err={err:.3e} second_harmonic={:.3e} disorder={:.3e}",
            o.p_measured, o.p_exact, o.second_harmonic, o.disorder
        );
        rows.push(vec![
            ratio,
            o.p_measured,
            o.p_exact,
            err,
            o.second_harmonic,
            o.disorder,
        ]);
    }
    common::write_csv(
        &dir.join("sweep.csv"),
        &[
            "displacement_ratio",
            "p_measured_pa",
            "p_exact_pa",
            "err",
            "second_harmonic",
            "disorder",
        ],
        rows.clone(),
    )?;
    let floor = |v: f64| v.abs().max(1e-9);
    Plot::new(
        "Piston: departure from the linear radiation as the displacement grows",
        "displacement amplitude / dx",
        "relative value",
    )
    .log_log()
    .with(Series::new(
        "|p / (rho0 c0 u_max) - 1|",
        rows.iter().map(|r| (r[0], floor(r[3]))).collect(),
        Mark::LinePoints,
    ))
    .with(Series::new(
        "second harmonic / fundamental",
        rows.iter().map(|r| (r[0], floor(r[4]))).collect(),
        Mark::LinePoints,
    ))
    .with(Series::new(
        "disorder (nearest-neighbour distance change)",
        rows.iter().map(|r| (r[0], floor(r[5]))).collect(),
        Mark::LinePoints,
    ))
    .write_png(&dir.join("sweep.png"), 900, 560)?;
    Ok(())
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
