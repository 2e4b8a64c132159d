//! A plane wave at an oblique angle through a periodic 2D box: phase speed, amplitude
//! and error against the exact travelling wave after several periods.
//!
//! ```text
//! cargo run --release --example plane_wave_2d -- --dx 0.025 --angle-deg 30
//! cargo run --release --example plane_wave_2d -- --convergence   # three spacings, fitted order
//! ```
//!
//! The scene is `scene::PlaneWave2d` (tested in `tests/plane_wave_2d.rs`): a box
//! `Lx x Ly` with `Lx = lambda / cos(theta)`, `Ly = lambda / sin(theta)` (rounded to
//! whole numbers of particles, which fixes the actual angle and wavelength, both
//! reported), periodic along both axes, so exactly one wavelength fits along each axis
//! and the wave never meets a boundary. Strictly linear equations (fixed particles),
//! cubic spline, cell-list search, leap-frog. The phase is followed step by step from
//! the field's projection on `sin(k.x)` and `cos(k.x)`, and compared with the lattice
//! analysis (`stability::lattice_symbol` and the leap-frog's `sin(w dt/2)`).
//! Writes `field.csv` and `field.png` (the pressure at the end) into `--out`; the last
//! line is `rel_err=.. phase_speed_ratio=.. predicted_ratio=.. amplitude_ratio=..
//! angle_deg=.. particles=.. steps=.. wall_s=..` (and `order=..` with `--convergence`).

mod common;

use clap::Parser;
use sph_acoustics::scene::PlaneWave2d;
use sph_acoustics::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// A plane wave at an angle in a periodic box.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Particle spacing dx (m); the wavelength is 1 m.
    #[arg(long, default_value_t = 0.025, allow_negative_numbers = true)]
    dx: f64,
    /// Direction of travel, degrees from the x axis (0 to 90).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    angle_deg: f64,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Courant number c0 dt / h.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    courant: f64,
    /// Simulated time in wave periods.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    periods: f64,
    /// Also run at dx/2 and dx/4 and fit the order of the RMS error.
    #[arg(long)]
    convergence: bool,
    /// Output folder.
    #[arg(long, default_value = "out/plane_wave_2d")]
    out: PathBuf,
}

/// What one run measured.
struct Outcome {
    rel_err: f64,
    phase_speed_ratio: f64,
    predicted_ratio: f64,
    amplitude_ratio: f64,
    angle_deg: f64,
    particles: usize,
    steps: u64,
    wall_s: f64,
    field: Vec<(f64, f64, f64)>,
    dx: f64,
}

fn run(args: &Args, dx: f64) -> Result<Outcome> {
    let wave = PlaneWave2d {
        dx,
        angle_deg: args.angle_deg,
        h_ratio: args.h_ratio,
        courant: args.courant,
        periods: args.periods,
        ..PlaneWave2d::default()
    };
    let start = Instant::now();
    let o = wave.run::<f64>()?;
    let wall_s = start.elapsed().as_secs_f64();
    Ok(Outcome {
        rel_err: o.rel_err,
        phase_speed_ratio: o.phase_speed_ratio,
        predicted_ratio: o.predicted_ratio,
        amplitude_ratio: o.amplitude_ratio,
        angle_deg: o.angle_deg,
        particles: o.stats.particles,
        steps: o.stats.steps,
        wall_s,
        field: o.field,
        dx,
    })
}

fn main() -> ExitCode {
    let args = Args::parse();
    let checks = [
        ("--dx", args.dx > 0.0 && args.dx <= 0.25),
        ("--angle-deg", (0.0..=90.0).contains(&args.angle_deg)),
        ("--h-ratio", args.h_ratio > 0.0 && args.h_ratio.is_finite()),
        ("--courant", args.courant > 0.0 && args.courant.is_finite()),
        ("--periods", args.periods > 0.0 && args.periods.is_finite()),
    ];
    if let Some((name, _)) = checks.iter().find(|(_, ok)| !ok) {
        eprintln!("error: {name} out of range (dx in (0, 0.25] m, angle in [0, 90] degrees, others finite and > 0)");
        return ExitCode::from(2);
    }
    let spacings: Vec<f64> = if args.convergence {
        vec![args.dx, args.dx / 2.0, args.dx / 4.0]
    } else {
        vec![args.dx]
    };
    let mut outcomes = Vec::new();
    for &dx in &spacings {
        match run(&args, dx) {
            Ok(o) => {
                println!(
                    "dx={dx} particles={} steps={} rel_err={:.4e} phase_speed_ratio={:.6} predicted_ratio={:.6} amplitude_ratio={:.6}",
                    o.particles, o.steps, o.rel_err, o.phase_speed_ratio, o.predicted_ratio, o.amplitude_ratio
                );
                outcomes.push(o);
            }
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    }
    let first = &outcomes[0];
    let written = (|| -> std::result::Result<(), Box<dyn std::error::Error>> {
        let dir = common::out_dir(&args.out)?;
        common::write_csv(
            &dir.join("field.csv"),
            &["x_m", "y_m", "p_pa"],
            first.field.iter().map(|&(x, y, p)| vec![x, y, p]),
        )?;
        common::plot::write_field_png(
            &dir.join("field.png"),
            &format!(
                "p after {} periods, angle {:.1} deg, dx {} m (lambda 1 m)",
                args.periods, first.angle_deg, first.dx
            ),
            &first.field,
            first.dx,
            1.0,
            (900, 780),
        )?;
        println!("wrote {}", dir.display());
        Ok(())
    })();
    if let Err(e) = written {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    let order = if outcomes.len() > 1 {
        let (a, b) = (&outcomes[0], &outcomes[outcomes.len() - 1]);
        format!(
            " order={:.3}",
            (a.rel_err / b.rel_err).ln() / (a.dx / b.dx).ln()
        )
    } else {
        String::new()
    };
    println!(
        "rel_err={:.4e} phase_speed_ratio={:.6} predicted_ratio={:.6} amplitude_ratio={:.6} angle_deg={:.3} particles={} steps={} wall_s={:.3}{order}",
        first.rel_err, first.phase_speed_ratio, first.predicted_ratio, first.amplitude_ratio, first.angle_deg, first.particles, first.steps, first.wall_s
    );
    ExitCode::SUCCESS
}
