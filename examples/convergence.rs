//! Convergence of the RMS error of a smooth travelling sine wave, from 10 to 300 points
//! per wavelength at fixed h/dx and Courant number, for a kernel and correction.
//!
//! ```text
//! cargo run --release --example convergence -- --kernel cubic --correction kgc
//! ```
//!
//! Prints a table, writes `convergence.csv` and `convergence.png` into `--out`, and ends
//! with `order=.. order_fine=.. rms_finest=.. wall_s=..`: `order` is the least-squares
//! slope of log(rms) against log(dx) over all resolutions, `order_fine` over the four
//! finest.

mod common;

use clap::Parser;
use common::plot::{Legend, Mark, Plot, Series};
use common::schemes::{CorrectionName, IntegratorName, KernelName, Scheme, SchemeVisitor};
use common::wave_1d::{run_wave, WaveCase, WaveOutcome};
use sph_acoustics::{AcousticEquations, Integrator, Kernel, Linearisation};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// RMS error of a travelling sine wave against resolution.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Smoothing kernel.
    #[arg(long, value_enum, default_value_t = KernelName::Cubic)]
    kernel: KernelName,
    /// Correction of the SPH operators.
    #[arg(long, value_enum, default_value_t = CorrectionName::None)]
    correction: CorrectionName,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 3.25, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Time integrator.
    #[arg(long, value_enum, default_value_t = IntegratorName::LeapFrog)]
    integrator: IntegratorName,
    /// Courant number c0 dt / h.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    courant: f64,
    /// Simulated time in wave periods.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    periods: f64,
    /// Output folder.
    #[arg(long, default_value = "out/convergence")]
    out: PathBuf,
}

struct Run(WaveCase);

impl SchemeVisitor<1> for Run {
    type Output = sph_acoustics::Result<WaveOutcome>;
    fn visit<K, E, I>(self, kernel: K, equations: E, integrator: I) -> Self::Output
    where
        K: Kernel<f64, 1> + Copy,
        E: AcousticEquations<f64, 1>,
        I: Integrator<f64, 1>,
    {
        run_wave(self.0, kernel, equations, integrator)
    }
}

/// Least-squares slope of `ln y` against `ln x`.
fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x.ln(), b + y.ln()));
    let (mx, my) = (sx / n, sy / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (x, y) in points {
        sxy += (x.ln() - mx) * (y.ln() - my);
        sxx += (x.ln() - mx).powi(2);
    }
    sxy / sxx
}

fn main() -> ExitCode {
    let args = Args::parse();
    for (name, v) in [
        ("--h-ratio", args.h_ratio),
        ("--courant", args.courant),
        ("--periods", args.periods),
    ] {
        if !(v.is_finite() && v > 0.0) {
            eprintln!("error: {name} must be finite and > 0, got {v:e}");
            return ExitCode::from(2);
        }
    }
    // The error of a shorter run is round-off, whose slope is no order.
    if args.periods < 0.5 {
        eprintln!(
            "error: --periods must be at least 0.5 for a measurable error, got {:e}",
            args.periods
        );
        return ExitCode::from(2);
    }
    let scheme = Scheme {
        kernel: args.kernel,
        correction: args.correction,
        integrator: args.integrator,
        linearisation: Linearisation::Strict,
        h_ratio: args.h_ratio,
    };
    // Geometric from 10 to 300 points per wavelength.
    let ppw: Vec<f64> = (0..11)
        .map(|i| (10.0 * 30f64.powf(i as f64 / 10.0)).round())
        .collect();
    let start = Instant::now();
    let mut rows = Vec::new();
    let mut first_failure = None;
    println!(
        "{:>6} {:>12} {:>14} {:>14} {:>8}",
        "ppw", "dx", "rms/pA", "c_sim/c0", "steps"
    );
    for &n in &ppw {
        let case = WaveCase {
            ppw: n,
            h_ratio: args.h_ratio,
            courant: args.courant,
            periods: args.periods,
            window: 4.0,
        };
        match scheme.dispatch(1.0, 1.0, Run(case)).and_then(|r| r) {
            Ok(o) => {
                println!(
                    "{n:>6} {:>12.6e} {:>14.6e} {:>14.8} {:>8}",
                    1.0 / n,
                    o.rms,
                    o.phase_speed_ratio,
                    o.steps
                );
                rows.push(vec![n, 1.0 / n, o.rms, o.phase_speed_ratio, o.wall_s]);
            }
            Err(e) => {
                println!("{n:>6} failed (left out of the fit): {e}");
                first_failure.get_or_insert(e.to_string());
            }
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    if rows.len() < 2 {
        eprintln!(
            "error: fewer than two resolutions completed; the first failure: {}",
            first_failure.unwrap_or_default()
        );
        return ExitCode::from(1);
    }
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (r[1], r[2])).collect();
    let order = log_log_slope(&points);
    // The local order over the four finest resolutions (about 100..300 ppw), where the
    // lattice error floor of standard SPH at non-integer h/dx shows.
    let order_fine = log_log_slope(&points[points.len().saturating_sub(4)..]);
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let dir = common::out_dir(&args.out)?;
        common::write_csv(
            &dir.join("convergence.csv"),
            &[
                "ppw",
                "dx_over_wavelength",
                "rms",
                "phase_speed_ratio",
                "wall_s",
            ],
            rows.clone(),
        )?;
        let (x0, y0) = points[0];
        let reference: Vec<(f64, f64)> = points
            .iter()
            .map(|&(x, _)| (x, y0 * (x / x0).powi(2)))
            .collect();
        Plot::new(
            format!(
                "RMS error: {:?}, {:?}, h/dx {}, fitted order {order:.2}",
                args.kernel, args.correction, args.h_ratio
            ),
            "dx / wavelength",
            "RMS error / pA",
        )
        .log_log()
        .with(Series::new("simulation", points.clone(), Mark::LinePoints))
        .with(Series::new("second order", reference, Mark::Dashed))
        .legend_at(Legend::UpperLeft)
        .write_png(&dir.join("convergence.png"), 900, 560)?;
        println!("wrote {}", dir.display());
        Ok(())
    })();
    if let Err(e) = result {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    println!(
        "order={order:.3} order_fine={order_fine:.3} rms_finest={:.4e} wall_s={wall_s:.3}",
        points[points.len() - 1].1
    );
    ExitCode::SUCCESS
}
