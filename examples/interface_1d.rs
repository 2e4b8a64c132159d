//! A Gaussian pulse crossing from one fluid into another in 1D: the reflected and
//! transmitted pressure against `R = (Z2 - Z1) / (Z2 + Z1)` and `T = 2 Z2 / (Z1 + Z2)`.
//!
//! ```text
//! cargo run --release --example interface_1d -- --rho-ratio 10
//! cargo run --release --example interface_1d -- --rho-ratio 2 --c-ratio 0.5
//! cargo run --release --example interface_1d -- --media air-water   # h/dx 1.3, 40 per sigma
//! cargo run --release --example interface_1d -- --sweep       # R, T against resolution
//! ```
//!
//! Writes `profile.csv` (x, SPH pressure, fitted templates) and `interface.png` into
//! `--out`; with `--sweep` also `sweep.csv` and `sweep.png`. Last line:
//!
//! `r_measured=.. r_exact=.. t_measured=.. t_exact=.. r_err=.. t_err=.. shape_err=.. speed_ratio=.. residue_1=.. residue_2=.. z_ratio=.. particles_per_sigma=.. h_ratio=.. courant=.. particles=.. steps=.. wall_s=..`
//!
//! (`r_err` and `t_err` relative to `|R|` and `T`; `speed_ratio` the transmitted pulse's
//! speed over `c2`; `residue_1`, `residue_2` the largest |p| left near the interface on
//! each side over the reflected and transmitted amplitude; `wall_s` the three runs: the
//! interface and the two templates.)

mod common;

use clap::{Parser, ValueEnum};
use common::plot::{Mark, Plot, Series};
use sph_acoustics::scene::Interface1d;
use sph_acoustics::Medium;
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Named pairs of media.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Media {
    /// Air (1.204 kg/m^3, 343 m/s) into water (998.2 kg/m^3, 1482 m/s): Z2 / Z1 = 3582.
    AirWater,
    /// Water into air.
    WaterAir,
}

/// A pulse crossing an interface between two fluids.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// rho2 / rho1.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    rho_ratio: f64,
    /// c2 / c1.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    c_ratio: f64,
    /// A named pair of media instead of the ratios.
    #[arg(long, value_enum)]
    media: Option<Media>,
    /// Particles per standard deviation of the narrower pulse [default: 20; 40 with
    /// --media].
    #[arg(long, allow_negative_numbers = true)]
    particles_per_sigma: Option<f64>,
    /// Smoothing length over spacing, h/dx [default: 3.25; 1.3 with --media, which
    /// keeps the interface residue in the stiff medium small].
    #[arg(long, allow_negative_numbers = true)]
    h_ratio: Option<f64>,
    /// Courant number c_max dt / h over sqrt(rho_min / rho_max).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    courant: f64,
    /// Most neighbour-list entries times steps of each run (the library's default
    /// bounds a run to about 10 s here; air-water at 80 per sigma needs 1.3e10).
    #[arg(long, default_value_t = sph_acoustics::DEFAULT_MAX_PAIR_STEPS, allow_negative_numbers = true)]
    max_pair_steps: f64,
    /// Also run 10, 20, 40 and 80 particles per sigma and plot the errors.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/interface_1d")]
    out: PathBuf,
}

fn case(args: &Args, particles_per_sigma: f64) -> Interface1d {
    let (medium1, rho_ratio, c_ratio) = match args.media {
        None => (Interface1d::default().medium1, args.rho_ratio, args.c_ratio),
        Some(pair) => {
            let (a, b) = match pair {
                Media::AirWater => (Medium::<f64>::air(), Medium::<f64>::water()),
                Media::WaterAir => (Medium::<f64>::water(), Medium::<f64>::air()),
            };
            (a, b.rho0() / a.rho0(), b.c0() / a.c0())
        }
    };
    Interface1d {
        medium1,
        rho_ratio,
        c_ratio,
        particles_per_sigma,
        h_ratio: args
            .h_ratio
            .unwrap_or(if args.media.is_some() { 1.3 } else { 3.25 }),
        courant: args.courant,
        max_pair_steps: args.max_pair_steps,
        ..Interface1d::default()
    }
}

/// `(R, T)` errors relative to `|R|` (or 1 where R = 0) and `T`.
fn errors(o: &sph_acoustics::scene::InterfaceOutcome) -> (f64, f64) {
    let scale = if o.r_exact == 0.0 {
        1.0
    } else {
        o.r_exact.abs()
    };
    (
        (o.r_measured - o.r_exact).abs() / scale,
        (o.t_measured - o.t_exact).abs() / o.t_exact,
    )
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    if !(args.max_pair_steps.is_finite() && args.max_pair_steps > 0.0) {
        return Err(format!(
            "--max-pair-steps must be finite and > 0, not {:e}",
            args.max_pair_steps
        )
        .into());
    }
    let start = Instant::now();
    let particles_per_sigma =
        args.particles_per_sigma
            .unwrap_or(if args.media.is_some() { 40.0 } else { 20.0 });
    let case = case(args, particles_per_sigma);
    let o = case.run::<f64>()?;
    let wall_s = start.elapsed().as_secs_f64();
    let dir = common::out_dir(&args.out)?;
    common::write_csv(
        &dir.join("profile.csv"),
        &["x_m", "p_pa", "p_fitted_pa"],
        o.profile
            .iter()
            .zip(&o.fitted)
            .map(|(&(x, p), &f)| vec![x, p, f]),
    )?;
    let sigma = case.sigma;
    let sph: Vec<(f64, f64)> = o.profile.iter().map(|&(x, p)| (x / sigma, p)).collect();
    let fitted: Vec<(f64, f64)> = o
        .profile
        .iter()
        .zip(&o.fitted)
        .filter(|(_, f)| **f != 0.0)
        .map(|(&(x, _), &f)| (x / sigma, f))
        .collect();
    Plot::new(
        format!(
            "rho2/rho1 {:.4}, c2/c1 {:.4}: R = {:.4} (exact {:.4}), T = {:.4} (exact {:.4}), t = {:.3} ms",
            case.rho_ratio,
            case.c_ratio,
            o.r_measured,
            o.r_exact,
            o.t_measured,
            o.t_exact,
            o.t_end * 1e3
        ),
        "x / sigma (interface at 0)",
        "p (Pa)",
    )
    .with(Series::new("SPH (particles)", sph, Mark::Points))
    .with(Series::new("templates x fitted R, T", fitted, Mark::Dashed))
    .write_png(&dir.join("interface.png"), 1000, 560)?;
    if args.sweep {
        sweep(args, &dir)?;
    }
    let (r_err, t_err) = errors(&o);
    let z_ratio = case.rho_ratio * case.c_ratio;
    Ok(common::summary_line(&[
        ("r_measured", format!("{:.6}", o.r_measured)),
        ("r_exact", format!("{:.6}", o.r_exact)),
        ("t_measured", format!("{:.6}", o.t_measured)),
        ("t_exact", format!("{:.6}", o.t_exact)),
        ("r_err", common::sci(r_err)),
        ("t_err", common::sci(t_err)),
        ("shape_err", common::sci(o.shape_err)),
        ("speed_ratio", format!("{:.6}", o.speed_ratio)),
        ("residue_1", common::sci(o.residue.0)),
        ("residue_2", common::sci(o.residue.1)),
        ("z_ratio", common::number(z_ratio)),
        (
            "particles_per_sigma",
            common::number(case.particles_per_sigma),
        ),
        ("h_ratio", common::number(case.h_ratio)),
        ("courant", common::number(case.courant)),
        ("particles", o.profile.len().to_string()),
        ("steps", o.stats.steps.to_string()),
        ("wall_s", format!("{wall_s:.3}")),
    ]))
}

/// R and T errors against particles per sigma.
fn sweep(args: &Args, dir: &std::path::Path) -> Result<(), Box<dyn Error>> {
    let mut rows = Vec::new();
    for n in [10.0, 20.0, 40.0, 80.0] {
        let o = case(args, n).run::<f64>()?;
        let (r_err, t_err) = errors(&o);
        println!(
            "particles_per_sigma={n} r_measured={:.6} t_measured={:.6} r_err={r_err:.3e} t_err={t_err:.3e} speed_ratio={:.6}",
            o.r_measured, o.t_measured, o.speed_ratio
        );
        rows.push(vec![
            n,
            o.r_measured,
            o.t_measured,
            r_err,
            t_err,
            o.speed_ratio,
        ]);
    }
    common::write_csv(
        &dir.join("sweep.csv"),
        &[
            "particles_per_sigma",
            "r_measured",
            "t_measured",
            "r_err",
            "t_err",
            "speed_ratio",
        ],
        rows.clone(),
    )?;
    let floor = |v: f64| v.max(1e-9);
    Plot::new(
        "Interface coefficients against resolution",
        "particles per sigma",
        "relative error",
    )
    .log_log()
    .with(Series::new(
        "R",
        rows.iter().map(|r| (r[0], floor(r[3]))).collect(),
        Mark::LinePoints,
    ))
    .with(Series::new(
        "T",
        rows.iter().map(|r| (r[0], floor(r[4]))).collect(),
        Mark::LinePoints,
    ))
    .write_png(&dir.join("sweep.png"), 900, 560)?;
    Ok(())
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
