//! An oblique plane wave refracting at a flat interface between two fluids (2D): the
//! transmitted angle against Snell's law and the reflection coefficient against
//! `R = (Z2 cos a1 - Z1 cos a2) / (Z2 cos a1 + Z1 cos a2)`; total reflection beyond the
//! critical angle.
//!
//! ```text
//! cargo run --release --example refraction_2d -- --angle-deg 30 --c-ratio 1.5
//! cargo run --release --example refraction_2d -- --angle-deg 50 --c-ratio 1.5   # beyond critical
//! cargo run --release --example refraction_2d -- --sweep      # angles 0-70 degrees
//! ```
//!
//! Writes `field.png` (the pressure at the end, the periodic strip tiled along the
//! interface, the interface drawn), `envelope.csv` / `envelope.png` (`|A(y)|` of the
//! wave along the interface's normal) and, with `--sweep`, `sweep.csv` / `sweep.png`.
//! Last line:
//!
//! `angle_measured=.. angle_exact=.. r_measured=.. r_exact=.. r_phase_deg=.. total=.. near_critical=.. critical=.. c_ratio=.. rho_ratio=.. ppw=.. particles=.. steps=.. wall_s=..`

mod common;

use clap::Parser;
use common::plot::{Legend, Mark, Plot, Series};
use sph_acoustics::scene::{Refraction2d, RefractionOutcome};
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Refraction of an oblique plane wave at an interface.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Angle of incidence from the normal (degrees, 0 to 80).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    angle_deg: f64,
    /// c2 / c1.
    #[arg(long, default_value_t = 1.5, allow_negative_numbers = true)]
    c_ratio: f64,
    /// rho2 / rho1.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    rho_ratio: f64,
    /// Points per wavelength in the slower medium.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    ppw: f64,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 1.3, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Courant number c_max dt / h over sqrt(rho_min / rho_max).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    courant: f64,
    /// Also run the angles 0, 10, ..., 70 degrees and plot angle and R against Snell.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/refraction_2d")]
    out: PathBuf,
}

fn case(args: &Args, angle_deg: f64) -> Refraction2d {
    Refraction2d {
        angle_deg,
        c_ratio: args.c_ratio,
        rho_ratio: args.rho_ratio,
        points_per_wavelength: args.ppw,
        h_ratio: args.h_ratio,
        courant: args.courant,
        ..Refraction2d::default()
    }
}

/// A value, or `none` where it does not exist (beyond the critical angle).
fn maybe(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "none".to_string()
    }
}

fn pictures(args: &Args, case: &Refraction2d, o: &RefractionOutcome) -> Result<(), Box<dyn Error>> {
    let dir = common::out_dir(&args.out)?;
    common::write_csv(
        &dir.join("envelope.csv"),
        &["y_m", "amplitude_pa"],
        o.envelope.iter().map(|&(y, a)| vec![y, a]),
    )?;
    Plot::new(
        format!(
            "|A(y)| at the end: incident {} deg, c2/c1 {}, rho2/rho1 {}; interface y = 0",
            case.angle_deg, case.c_ratio, case.rho_ratio
        ),
        "y (m)",
        "|A| (Pa)",
    )
    .with(Series::new("SPH", o.envelope.clone(), Mark::Line))
    .write_png(&dir.join("envelope.png"), 1000, 500)?;
    // The strip is one period wide: tile it along x to about half its height.
    let (y_lo, y_hi) = o
        .field
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let width = o.field.iter().fold(0.0f64, |m, p| m.max(p.0)) + 0.5 * o.spacing.0;
    let tiles = ((0.5 * (y_hi - y_lo) / width).round() as usize).clamp(1, 16);
    let mut points = Vec::with_capacity(o.field.len() * tiles);
    for t in 0..tiles {
        for &(x, y, p) in &o.field {
            points.push((x + t as f64 * width, y, p));
        }
    }
    let peak = o.field.iter().fold(0.0_f64, |m, p| m.max(p.2.abs()));
    let title = if o.total {
        format!(
            "p at the end: {} deg beyond the critical {:.1} deg: total reflection, |R| = {:.4}",
            case.angle_deg, o.critical_deg, o.r_measured
        )
    } else {
        format!(
            "p at the end: {} deg in, {:.2} deg out (Snell {:.2}), R = {:.4} (exact {:.4})",
            case.angle_deg, o.angle_measured_deg, o.angle_exact_deg, o.r_measured, o.r_exact
        )
    };
    common::plot::write_field_png_with_line(
        &dir.join("field.png"),
        &title,
        &points,
        o.spacing.1.max(o.spacing.0),
        peak,
        (900, 1000),
        Some(0.0),
    )?;
    println!("wrote {}", dir.display());
    Ok(())
}

fn sweep(args: &Args) -> Result<(), Box<dyn Error>> {
    let dir = common::out_dir(&args.out)?;
    let mut rows = Vec::new();
    for a in [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0] {
        let c = case(args, a);
        let o = c.run::<f64>()?;
        println!(
            "angle_deg={a} angle_measured={} angle_exact={} r_measured={:.5} r_exact={:.5} total={} near_critical={}",
            maybe(o.angle_measured_deg),
            maybe(o.angle_exact_deg),
            o.r_measured,
            o.r_exact,
            o.total,
            o.near_critical
        );
        rows.push(vec![
            a,
            o.angle_measured_deg,
            o.angle_exact_deg,
            o.r_measured,
            o.r_exact,
        ]);
    }
    common::write_csv(
        &dir.join("sweep.csv"),
        &[
            "angle_in_deg",
            "angle_measured_deg",
            "angle_exact_deg",
            "r_measured",
            "r_exact",
        ],
        rows.clone(),
    )?;
    let finite = |k: usize| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r[k].is_finite())
            .map(|r| (r[0], r[k]))
            .collect()
    };
    Plot::new(
        format!(
            "Reflection coefficient against incidence: c2/c1 {}, rho2/rho1 {}",
            args.c_ratio, args.rho_ratio
        ),
        "angle of incidence (deg)",
        "R (|R| beyond the critical angle)",
    )
    .with(Series::new("exact", finite(4), Mark::Line))
    .with(Series::new("SPH", finite(3), Mark::Points))
    .legend_at(Legend::UpperLeft)
    .write_png(&dir.join("sweep.png"), 900, 560)?;
    Plot::new(
        "Transmitted angle against Snell's law",
        "angle of incidence (deg)",
        "transmitted angle (deg)",
    )
    .with(Series::new("Snell", finite(2), Mark::Line))
    .with(Series::new("SPH", finite(1), Mark::Points))
    .legend_at(Legend::UpperLeft)
    .write_png(&dir.join("sweep_angle.png"), 900, 560)?;
    Ok(())
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    let start = Instant::now();
    let case = case(args, args.angle_deg);
    let o = case.run::<f64>()?;
    let wall_s = start.elapsed().as_secs_f64();
    if o.near_critical {
        eprintln!(
            "warning: the packet's spectrum straddles the critical angle ({:.1} deg): the \
             measured angle and R mix transmitted and evanescent parts (a wider envelope, \
             or an angle further from critical, separates them)",
            o.critical_deg
        );
    }
    pictures(args, &case, &o)?;
    if args.sweep {
        sweep(args)?;
    }
    Ok(common::summary_line(&[
        ("angle_measured", maybe(o.angle_measured_deg)),
        ("angle_exact", maybe(o.angle_exact_deg)),
        ("r_measured", format!("{:.5}", o.r_measured)),
        ("r_exact", format!("{:.5}", o.r_exact)),
        ("r_phase_deg", format!("{:.2}", o.r_phase_deg)),
        ("total", o.total.to_string()),
        ("near_critical", o.near_critical.to_string()),
        ("critical", maybe(o.critical_deg)),
        ("c_ratio", common::number(case.c_ratio)),
        ("rho_ratio", common::number(case.rho_ratio)),
        ("ppw", common::number(case.points_per_wavelength)),
        ("particles", o.particles.to_string()),
        ("steps", o.stats.steps.to_string()),
        ("wall_s", format!("{wall_s:.3}")),
    ]))
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
