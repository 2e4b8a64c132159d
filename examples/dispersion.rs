//! Numerical phase speed of a plane wave against points per wavelength and direction,
//! for a kernel, h/dx, correction and integrator: the lattice dispersion analysis
//! (`stability::lattice_phase_speed`), checked by simulation.
//!
//! ```text
//! cargo run --release --example dispersion -- --kernel cubic --h-ratio 3.25 --correction none
//! cargo run --release --example dispersion -- --dim 2 --angle-deg 30 --ppw 20
//! cargo run --release --example dispersion -- --dim 3
//! ```
//!
//! - `--ppw P`: one plane wave in a periodic box of `--dim` dimensions at `--angle-deg`
//!   (azimuth from the x axis) and `--elevation-deg` (3D), rounded to a direction the box
//!   holds exactly; ends with `dim= angle_deg= elevation_deg= ppw= .. predicted_ratio=
//!   phase_speed_ratio= amplitude_ratio= wall_s=`.
//! - 1D without `--ppw`: a table over points per wavelength (simulated and predicted),
//!   `dispersion.csv` and `dispersion.png`, ending with `phase_speed_ratio_at_20ppw=..
//!   predicted_at_20ppw=.. wall_s=..`.
//! - 2D or 3D without `--ppw`: the anisotropy, the analysis over every direction at 10
//!   and 20 points per wavelength and simulations at the axis, diagonal and off-diagonal
//!   directions, `anisotropy_2d.csv`/`.png` (or `_3d`), ending with
//!   `predicted_min_at_20ppw= predicted_max_at_20ppw= anisotropy_at_20ppw= ..`.
//! - `--table`: every kernel, h/dx and correction (in 2D and 3D the analysis along the
//!   axis and the diagonals).

mod common;
#[path = "dispersion/nd.rs"]
mod nd;

use clap::Parser;
use common::plot::{Legend, Mark, Plot, Series};
use common::schemes::{CorrectionName, IntegratorName, KernelName, SchemeName, SchemeVisitor};
use common::wave_1d::{run_wave, WaveCase, WaveOutcome};
use sph_acoustics::{AcousticEquations, Integrator, Kernel};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Phase speed of a travelling sine wave against resolution.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// A complete scheme (kernel, correction, h/dx, Courant number); the flags below
    /// override its parts. Without it: the cubic spline, no correction, C 0.1.
    #[arg(long, value_enum)]
    scheme: Option<SchemeName>,
    /// Smoothing kernel.
    #[arg(long, value_enum)]
    kernel: Option<KernelName>,
    /// Smoothing length over spacing, h/dx (default 3.25 in 1D, the paper's; 2 in 2D and
    /// 3D; the scheme's with `--scheme`).
    #[arg(long, allow_negative_numbers = true)]
    h_ratio: Option<f64>,
    /// Dimension of the lattice: 1, 2 or 3.
    #[arg(long, default_value_t = 1)]
    dim: usize,
    /// Direction of the wave: azimuth from the x axis (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    angle_deg: f64,
    /// Direction of the wave in 3D: elevation above the x-y plane (degrees).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    elevation_deg: f64,
    /// Points per wavelength of one simulated wave (instead of the sweep).
    #[arg(long, allow_negative_numbers = true)]
    ppw: Option<f64>,
    /// Simulated time of the plane waves in 2D and 3D, in periods.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    periods: f64,
    /// Correction of the SPH operators.
    #[arg(long, value_enum)]
    correction: Option<CorrectionName>,
    /// Time integrator.
    #[arg(long, value_enum, default_value_t = IntegratorName::LeapFrog)]
    integrator: IntegratorName,
    /// Courant number c0 dt / h (default 0.1; the scheme's with `--scheme`).
    #[arg(long, allow_negative_numbers = true)]
    courant: Option<f64>,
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
fn write_table(
    args: &Args,
    options: &nd::Options,
) -> Result<Vec<String>, Box<dyn std::error::Error>> {
    let mut lines = vec![
        "| kernel | h/dx | correction | 10 ppw | 20 ppw | 20 ppw (simulated) | 40 ppw | long-wave limit |".to_string(),
        "|---|---|---|---|---|---|---|---|".to_string(),
    ];
    let mut rows = Vec::new();
    for (k, kernel) in KernelName::ALL.into_iter().enumerate() {
        for h_ratio in [1.3, 2.0, 2.6, 3.25, 4.0] {
            for (c, correction) in [CorrectionName::None, CorrectionName::Kgc]
                .into_iter()
                .enumerate()
            {
                let local = nd::Options {
                    kernel,
                    correction,
                    h_ratio,
                    ..*options
                };
                let scheme = local.scheme();
                let predict = |ppw: f64| nd::predict::<1>(&local, ppw, [1.0]);
                let case = WaveCase {
                    ppw: 20.0,
                    h_ratio,
                    courant: options.courant,
                    periods: 2.0,
                    window: 4.0,
                };
                let simulated = scheme
                    .dispatch(1.0, 1.0, Run(case))
                    .and_then(|r| r)
                    .map(|o| o.phase_speed_ratio)
                    .unwrap_or(f64::NAN);
                let values = [
                    predict(10.0),
                    predict(20.0),
                    simulated,
                    predict(40.0),
                    nd::long_wave_limit::<1>(&local),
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

/// Points per wavelength in the table.
const PPW: [f64; 14] = [
    4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 16.0, 20.0, 25.0, 32.0, 40.0, 50.0, 64.0, 100.0,
];

fn main() -> ExitCode {
    let args = Args::parse();
    let preset = args.scheme.unwrap_or(SchemeName::Standard);
    let h_ratio = args.h_ratio.or(args.scheme.and_then(SchemeName::h_ratio));
    let h_ratio = h_ratio.unwrap_or(if args.dim == 1 { 3.25 } else { 2.0 });
    let courant = args
        .courant
        .or(args.scheme.and_then(SchemeName::courant))
        .unwrap_or(0.1);
    let kernel = args.kernel.unwrap_or(preset.kernel());
    let correction = args.correction.unwrap_or(preset.correction());
    let scheme_name = match args.scheme {
        Some(s) if kernel == s.kernel() && correction == s.correction() => s.name(),
        None if kernel == KernelName::Cubic && correction == CorrectionName::None => "standard",
        _ => "custom",
    };
    if !(h_ratio.is_finite() && h_ratio > 0.0 && courant.is_finite() && courant > 0.0) {
        eprintln!("error: --h-ratio and --courant must be finite and > 0");
        return ExitCode::from(2);
    }
    if !(1..=3).contains(&args.dim) {
        eprintln!("error: --dim must be 1, 2 or 3 (got {})", args.dim);
        return ExitCode::from(2);
    }
    if !(args.angle_deg.abs() <= 360.0 && args.elevation_deg.abs() <= 90.0) {
        eprintln!(
            "error: --angle-deg must be within [-360, 360] and --elevation-deg within [-90, 90]"
        );
        return ExitCode::from(2);
    }
    // A phase measured over less than a quarter period is round-off, not a speed.
    if !(args.periods.is_finite() && args.periods >= 0.25 && args.periods <= 100.0) {
        eprintln!("error: --periods must be in [0.25, 100]");
        return ExitCode::from(2);
    }
    if let Some(ppw) = args.ppw {
        if !(ppw.is_finite() && (2.0..=1000.0).contains(&ppw)) {
            eprintln!("error: --ppw must be in [2, 1000] (got {ppw:e})");
            return ExitCode::from(2);
        }
    }
    let options = nd::Options {
        scheme_name,
        kernel,
        correction,
        integrator: args.integrator,
        h_ratio,
        courant,
        periods: args.periods,
    };
    let outcome = match (args.dim, args.ppw) {
        (1, None) => return sweep_1d(&args, &options),
        (1, Some(ppw)) => single::<1>(&options, &args, ppw),
        (2, Some(ppw)) => single::<2>(&options, &args, ppw),
        (_, Some(ppw)) => single::<3>(&options, &args, ppw),
        (2, None) => multi::<2>(&options, &args),
        (_, None) => multi::<3>(&options, &args),
    };
    match outcome {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// One plane wave: its summary line (and `dispersion_case.csv`).
fn single<const D: usize>(
    options: &nd::Options,
    args: &Args,
    ppw: f64,
) -> Result<String, Box<dyn std::error::Error>> {
    let direction = common::wave_nd::direction::<D>(args.angle_deg, args.elevation_deg);
    let outcome = nd::run_case::<D>(options, ppw, direction)?;
    let (azimuth, elevation) = common::wave_nd::angles(&outcome.k);
    let dir = common::out_dir(&args.out)?;
    common::write_csv(
        &dir.join("dispersion_case.csv"),
        &[
            "dim",
            "ppw",
            "azimuth_deg",
            "elevation_deg",
            "predicted_ratio",
            "phase_speed_ratio",
            "amplitude_ratio",
            "wall_s",
        ],
        [vec![
            D as f64,
            ppw,
            azimuth,
            elevation,
            outcome.predicted_ratio,
            outcome.phase_speed_ratio,
            outcome.amplitude_ratio,
            outcome.wall_s,
        ]],
    )?;
    Ok(nd::case_line(options, ppw, &outcome))
}

/// The anisotropy study (and the table with `--table`) in 2D or 3D.
fn multi<const D: usize>(
    options: &nd::Options,
    args: &Args,
) -> Result<String, Box<dyn std::error::Error>> {
    let start = Instant::now();
    let dir = common::out_dir(&args.out)?;
    let line = nd::anisotropy::<D>(options, &dir)?;
    if args.table {
        for l in nd::table::<D>(options, &dir)? {
            println!("{l}");
        }
    }
    println!("wrote {}", dir.display());
    Ok(format!(
        "{line} wall_s={:.3}",
        start.elapsed().as_secs_f64()
    ))
}

/// The 1D sweep over points per wavelength.
fn sweep_1d(args: &Args, options: &nd::Options) -> ExitCode {
    let (scheme, h_ratio) = (options.scheme(), options.h_ratio);
    let start = Instant::now();
    let mut rows = Vec::new();
    println!(
        "{:>6} {:>14} {:>14} {:>12}",
        "ppw", "c_sim/c0", "c_theory/c0", "amplitude"
    );
    for ppw in PPW {
        let case = WaveCase {
            ppw,
            h_ratio,
            courant: options.courant,
            periods: 2.0,
            window: 4.0,
        };
        let predicted = nd::predict::<1>(options, ppw, [1.0]);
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
        match write_table(args, options) {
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
            options.kernel, h_ratio, options.correction, args.integrator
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
