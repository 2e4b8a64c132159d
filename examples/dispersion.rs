//! Numerical phase speed of a smooth 1D wave against points per wavelength, for a
//! kernel, h/dx, correction and integrator: a lattice dispersion analysis, checked by
//! simulation.
//!
//! ```text
//! cargo run --release --example dispersion -- --kernel cubic --h-ratio 3.25 --correction none
//! ```
//!
//! Prints a table (points per wavelength, simulated and predicted phase-speed ratio),
//! writes `dispersion.csv` and `dispersion.png` into `--out`, and ends with
//! `phase_speed_ratio_at_20ppw=.. predicted_at_20ppw=.. wall_s=..`.

mod common;

use clap::Parser;
use common::plot::{Legend, Mark, Plot, Series};
use common::schemes::{
    CorrectionName, IntegratorName, KernelFn, KernelName, Scheme, SchemeVisitor,
};
use common::wave_1d::{predicted_ratio, run_wave, WaveCase, WaveOutcome};
use sph_acoustics::{AcousticEquations, Integrator, Kernel, Linearisation};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Phase speed of a travelling sine wave against resolution.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Smoothing kernel.
    #[arg(long, value_enum, default_value_t = KernelName::Cubic)]
    kernel: KernelName,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 3.25, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Correction of the SPH operators.
    #[arg(long, value_enum, default_value_t = CorrectionName::None)]
    correction: CorrectionName,
    /// Time integrator.
    #[arg(long, value_enum, default_value_t = IntegratorName::LeapFrog)]
    integrator: IntegratorName,
    /// Courant number c0 dt / h.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    courant: f64,
    /// Output folder.
    #[arg(long, default_value = "out/dispersion")]
    out: PathBuf,
    /// Also print and write the table for every kernel, h/dx in {1.3, 2, 2.6, 3.25, 4}
    /// and correction (lattice analysis, each checked by a simulation at 20 ppw).
    #[arg(long)]
    table: bool,
}

/// Every kernel, h/dx and correction: phase speed at 10, 20, 40 points per wavelength and
/// the long-wave limit from the analysis, and the simulated value at 20.
fn write_table(args: &Args) -> Result<Vec<String>, Box<dyn std::error::Error>> {
    let mut lines = vec![
        "| kernel | h/dx | correction | 10 ppw | 20 ppw | 20 ppw (simulated) | 40 ppw | long-wave limit |".to_string(),
        "|---|---|---|---|---|---|---|---|".to_string(),
    ];
    let mut rows = Vec::new();
    for (k, kernel) in [
        KernelName::Cubic,
        KernelName::WendlandC2,
        KernelName::WendlandC4,
        KernelName::Quintic,
    ]
    .into_iter()
    .enumerate()
    {
        for h_ratio in [1.3, 2.0, 2.6, 3.25, 4.0] {
            for (c, correction) in [CorrectionName::None, CorrectionName::Kgc]
                .into_iter()
                .enumerate()
            {
                let scheme = Scheme {
                    kernel,
                    correction,
                    integrator: args.integrator,
                    linearisation: Linearisation::Strict,
                };
                let predict = |ppw: f64, courant: f64| {
                    scheme.kernel_value(Predict {
                        ppw,
                        h_ratio,
                        courant,
                        corrected: correction == CorrectionName::Kgc,
                        leap_frog: args.integrator == IntegratorName::LeapFrog,
                    })
                };
                let case = WaveCase {
                    ppw: 20.0,
                    h_ratio,
                    courant: args.courant,
                    periods: 2.0,
                    window: 4.0,
                };
                let simulated = scheme
                    .dispatch(1.0, 1.0, Run(case))
                    .and_then(|r| r)
                    .map(|o| o.phase_speed_ratio)
                    .unwrap_or(f64::NAN);
                let values = [
                    predict(10.0, args.courant),
                    predict(20.0, args.courant),
                    simulated,
                    predict(40.0, args.courant),
                    predict(1e5, 1e-6),
                ];
                lines.push(format!(
                    "| {kernel:?} | {h_ratio} | {correction:?} | {:.5} | {:.5} | {:.5} | {:.5} | {:.6} |",
                    values[0], values[1], values[2], values[3], values[4]
                ));
                rows.push(vec![
                    k as f64, h_ratio, c as f64, values[0], values[1], values[2], values[3],
                    values[4],
                ]);
            }
        }
    }
    let dir = common::out_dir(&args.out)?;
    common::write_csv(
        &dir.join("dispersion_table.csv"),
        &[
            "kernel_index",
            "h_ratio",
            "corrected",
            "ppw10",
            "ppw20",
            "ppw20_simulated",
            "ppw40",
            "long_wave_limit",
        ],
        rows,
    )?;
    Ok(lines)
}

struct Run(WaveCase);

impl SchemeVisitor for Run {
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

struct Predict {
    ppw: f64,
    h_ratio: f64,
    courant: f64,
    corrected: bool,
    leap_frog: bool,
}

impl KernelFn<f64> for Predict {
    fn call<K: Kernel<f64, 1>>(self, kernel: &K) -> f64 {
        predicted_ratio(
            kernel,
            self.ppw,
            self.h_ratio,
            self.courant,
            self.corrected,
            self.leap_frog,
        )
    }
}

/// Points per wavelength in the table.
const PPW: [f64; 14] = [
    4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 16.0, 20.0, 25.0, 32.0, 40.0, 50.0, 64.0, 100.0,
];

fn main() -> ExitCode {
    let args = Args::parse();
    if !(args.h_ratio.is_finite()
        && args.h_ratio > 0.0
        && args.courant.is_finite()
        && args.courant > 0.0)
    {
        eprintln!("error: --h-ratio and --courant must be finite and > 0");
        return ExitCode::from(2);
    }
    let scheme = Scheme {
        kernel: args.kernel,
        correction: args.correction,
        integrator: args.integrator,
        linearisation: Linearisation::Strict,
    };
    let start = Instant::now();
    let mut rows = Vec::new();
    println!(
        "{:>6} {:>14} {:>14} {:>12}",
        "ppw", "c_sim/c0", "c_theory/c0", "amplitude"
    );
    for ppw in PPW {
        let case = WaveCase {
            ppw,
            h_ratio: args.h_ratio,
            courant: args.courant,
            periods: 2.0,
            window: 4.0,
        };
        let predicted = scheme.kernel_value(Predict {
            ppw,
            h_ratio: args.h_ratio,
            courant: args.courant,
            corrected: args.correction == CorrectionName::Kgc,
            leap_frog: args.integrator == IntegratorName::LeapFrog,
        });
        match scheme.dispatch(1.0, 1.0, Run(case)).and_then(|r| r) {
            Ok(o) => {
                println!(
                    "{ppw:>6} {:>14.8} {:>14.8} {:>12.6}",
                    o.phase_speed_ratio, predicted, o.amplitude_ratio
                );
                rows.push(vec![ppw, o.phase_speed_ratio, predicted, o.amplitude_ratio]);
            }
            Err(e) => println!("{ppw:>6} failed: {e}"),
        }
    }
    if args.table {
        match write_table(&args) {
            Ok(lines) => lines.iter().for_each(|l| println!("{l}")),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let dir = common::out_dir(&args.out)?;
        common::write_csv(
            &dir.join("dispersion.csv"),
            &[
                "ppw",
                "phase_speed_ratio_sim",
                "phase_speed_ratio_theory",
                "amplitude_ratio",
            ],
            rows.clone(),
        )?;
        let label = format!(
            "{:?}, h/dx {}, {:?}, {:?}",
            args.kernel, args.h_ratio, args.correction, args.integrator
        );
        Plot::new(
            format!("Phase speed: {label}"),
            "points per wavelength",
            "c_numerical / c0",
        )
        .with(Series::new(
            "simulation",
            rows.iter().map(|r| (r[0], r[1])).collect(),
            Mark::Points,
        ))
        .with(Series::new(
            "lattice analysis",
            rows.iter().map(|r| (r[0], r[2])).collect(),
            Mark::Line,
        ))
        .with(Series::new(
            "exact",
            vec![(PPW[0], 1.0), (PPW[PPW.len() - 1], 1.0)],
            Mark::Dashed,
        ))
        .log_x_only()
        .legend_at(Legend::LowerRight)
        .write_png(&dir.join("dispersion.png"), 900, 560)?;
        println!("wrote {}", dir.display());
        Ok(())
    })();
    if let Err(e) = result {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    let at20 = rows.iter().find(|r| r[0] == 20.0);
    match at20 {
        Some(r) => {
            println!(
                "phase_speed_ratio_at_20ppw={:.8} predicted_at_20ppw={:.8} wall_s={wall_s:.3}",
                r[1], r[2]
            );
            ExitCode::SUCCESS
        }
        None => {
            eprintln!("error: the 20 points-per-wavelength case failed");
            ExitCode::from(1)
        }
    }
}
