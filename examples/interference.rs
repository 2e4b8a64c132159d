//! Two coherent sources in 1D: driven regions at both ends of a pipe send waves of the
//! same frequency towards each other; the standing pattern of nodes and antinodes
//! against the superposed analytic field.
//!
//! ```text
//! cargo run --release --example interference
//! cargo run --release --example interference -- --dx 0.00125 --sweep --out out/interference
//! ```
//!
//! Writes `field.csv` (x, SPH and exact pressure at the end time, SPH and exact
//! envelope) and `interference.png`; with `--sweep` also `convergence.csv` / `.png`.
//! Last line:
//!
//! `rel_err=.. node_err_m=.. nodes=.. dx=.. h_ratio=.. particles_per_wavelength=.. wall_s=..`

mod common;

use clap::Parser;
use common::plot::{Mark, Plot, Series};
use sph_acoustics::scene::Interference1d;
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Interference of two coherent sources at the ends of a pipe.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Particle spacing dx (m).
    #[arg(long, default_value_t = 0.000625, allow_negative_numbers = true)]
    dx: f64,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Courant number C = c0 dt / h.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    courant: f64,
    /// Wavelength (m).
    #[arg(long, default_value_t = 0.25, allow_negative_numbers = true)]
    wavelength: f64,
    /// Pipe length (m).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    length: f64,
    /// Also sweep dx (h/dx 3 and 3.25) and report the convergence order.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/interference")]
    out: PathBuf,
    /// Skip the CSV and PNG output.
    #[arg(long)]
    no_output: bool,
}

fn sweep(base: &Interference1d, args: &Args) -> Result<(), Box<dyn Error>> {
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for h_ratio in [3.0, 3.25] {
        let mut points: Vec<(f64, f64)> = Vec::new();
        for ppw in [50.0, 100.0, 200.0, 400.0] {
            let case = Interference1d {
                dx: base.wavelength / ppw,
                h_ratio,
                ..*base
            };
            let o = case.run::<f64>()?;
            let order = points
                .last()
                .map(|&(_, e_prev): &(f64, f64)| (10f64.powf(e_prev) / o.rel_err).log2());
            println!(
                "h/dx {h_ratio}, {ppw} particles per wavelength: rel_err = {:.3e}, node_err = {:.2e} m{}",
                o.rel_err,
                o.node_err,
                order.map(|p| format!(", order {p:.2}")).unwrap_or_default()
            );
            rows.push(vec![h_ratio, case.dx, ppw, o.rel_err, o.node_err]);
            points.push((ppw.log10(), o.rel_err.log10()));
        }
        series.push(Series::new(
            format!("h/dx = {h_ratio}"),
            points,
            Mark::LinePoints,
        ));
    }
    if !args.no_output {
        let dir = common::out_dir(&args.out)?;
        let csv = dir.join("convergence.csv");
        common::write_csv(
            &csv,
            &[
                "h_ratio",
                "dx_m",
                "particles_per_wavelength",
                "rel_err",
                "node_err_m",
            ],
            rows,
        )?;
        let mut plot = Plot::new(
            "Two coherent sources: relative L2 error against resolution",
            "log10 (particles per wavelength)",
            "log10 (rel_err)",
        );
        for s in series {
            plot = plot.with(s);
        }
        let png = dir.join("convergence.png");
        plot.write_png(&png, 1000, 600)?;
        println!("wrote {} and {}", csv.display(), png.display());
    }
    Ok(())
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    let start = Instant::now();
    let case = Interference1d {
        dx: args.dx,
        h_ratio: args.h_ratio,
        courant: args.courant,
        wavelength: args.wavelength,
        length: args.length,
        ..Interference1d::default()
    };
    let o = case.run::<f64>()?;
    let wall_s = start.elapsed().as_secs_f64();
    if !args.no_output {
        let dir = common::out_dir(&args.out)?;
        let csv = dir.join("field.csv");
        common::write_csv(
            &csv,
            &[
                "x_m",
                "p_sph_pa",
                "p_exact_pa",
                "envelope_sph_pa",
                "envelope_exact_pa",
            ],
            (0..o.x.len()).map(|i| {
                vec![
                    o.x[i],
                    o.p[i],
                    o.p_exact[i],
                    o.envelope[i],
                    o.envelope_exact[i],
                ]
            }),
        )?;
        let pick = |v: &[f64], keep: &dyn Fn(f64) -> bool| -> Vec<(f64, f64)> {
            o.x.iter()
                .zip(v)
                .filter(|(x, _)| keep(**x))
                .map(|(x, p)| (*x, *p))
                .collect()
        };
        let all = |_: f64| true;
        let inside = |x: f64| x >= o.overlap.0 && x <= o.overlap.1;
        let stride = (o.x.len() / 200).max(1);
        let sph: Vec<(f64, f64)> = pick(&o.p, &all).into_iter().step_by(stride).collect();
        let mut plot = Plot::new(
            format!(
                "Two sources, lambda = {} m, dx = {} m, h/dx = {}, t = {:.3} ms: rel_err = {:.2e}",
                case.wavelength,
                case.dx,
                case.h_ratio,
                o.t_end * 1e3,
                o.rel_err
            ),
            "x (m)",
            "p (Pa)",
        )
        .with(Series::new("exact p", pick(&o.p_exact, &all), Mark::Line))
        .with(Series::new("SPH p", sph, Mark::Points))
        .with(Series::new(
            "SPH envelope (max |p| over the last period)",
            pick(&o.envelope, &all),
            Mark::Line,
        ))
        .with(Series::new(
            "exact envelope 2 pA |cos k(x - L/2)| (where both waves are on)",
            pick(&o.envelope_exact, &inside),
            Mark::Dashed,
        ));
        plot.y_range = Some((-2.3, 3.2));
        let png = dir.join("interference.png");
        plot.write_png(&png, 1100, 600)?;
        println!("wrote {} and {}", csv.display(), png.display());
    }
    if args.sweep {
        sweep(&case, args)?;
    }
    Ok(common::summary_line(&[
        ("rel_err", common::sci(o.rel_err)),
        ("node_err_m", common::sci(o.node_err)),
        ("nodes", o.nodes.to_string()),
        ("dx", format!("{}", case.dx)),
        ("h_ratio", format!("{}", case.h_ratio)),
        (
            "particles_per_wavelength",
            format!("{:.0}", case.wavelength / case.dx),
        ),
        ("steps", o.stats.steps.to_string()),
        ("wall_s", format!("{:.4}", wall_s)),
    ]))
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
