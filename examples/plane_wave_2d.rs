//! A plane wave at an oblique angle through a periodic 2D box: phase speed, amplitude
//! and error against the exact travelling wave after several periods.
//!
//! ```text
//! cargo run --release --example plane_wave_2d -- --dx 0.025 --angle-deg 30
//! cargo run --release --example plane_wave_2d -- --convergence   # three spacings, fitted order
//! cargo run --release --example plane_wave_2d -- --scheme standard
//! cargo run --release --example plane_wave_2d -- --pareto        # error against wall time
//! ```
//!
//! `--scheme fourth-order` (the default) runs the lattice-tuned cubic spline with the
//! adjoint pair of corrected operators at h/dx 1.3 and c0 dt / dx = 0.5; `--scheme
//! standard` the paper's standard SPH (cubic spline, h/dx 2, C 1). `--kernel`, `--h-ratio` and
//! `--courant` override the scheme's parts. `--pareto` runs both schemes at 10 to 80
//! points per wavelength (standard to 226) and writes `pareto.csv`/`pareto.png` (rel_err against wall
//! time). `--jitter J` displaces every particle randomly by up to `J dx` along each
//! axis (the scheme off the lattice; `--convergence` then gives its order there).
//!
//! The scene is `scene::PlaneWave2d` (tested in `tests/plane_wave_2d.rs`): a box
//! `Lx x Ly` with `Lx = lambda / cos(theta)`, `Ly = lambda / sin(theta)` (rounded to
//! whole numbers of particles, which fixes the actual angle and wavelength, both
//! reported), periodic along both axes, so exactly one wavelength fits along each axis
//! and the wave never meets a boundary. Strictly linear equations (fixed particles),
//! the scheme's kernel and operators, cell-list search, leap-frog. The phase is followed step by step from
//! the field's projection on `sin(k.x)` and `cos(k.x)`, and compared with the lattice
//! analysis (`stability::lattice_symbol` and the leap-frog's `sin(w dt/2)`).
//! The summary line names the scheme (`scheme=`).
//! Writes `field.csv` and `field.png` (the pressure at the end) into `--out`; the last
//! line is `scheme=.. kernel=.. h_ratio=.. courant=.. rel_err=.. phase_speed_ratio=..
//! predicted_ratio=.. amplitude_ratio=.. angle_deg=.. particles=.. steps=.. wall_s=..`
//! (and `order=..` with `--convergence`).

mod common;

use clap::Parser;
use common::plot::{Legend, Mark, Plot, Series};
use common::schemes::{Choice, KernelName, KernelVisitor, SchemeName};
use sph_acoustics::scene::PlaneWave2d;
use sph_acoustics::scene::PlaneWave2dOutcome;
use sph_acoustics::{Kernel, Result};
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
    /// The scheme: kernel, operators, h/dx and time step.
    #[arg(long, value_enum, default_value_t = SchemeName::FourthOrder)]
    scheme: SchemeName,
    /// Smoothing kernel (default: the scheme's).
    #[arg(long, value_enum)]
    kernel: Option<KernelName>,
    /// Smoothing length over spacing, h/dx (default: the scheme's, 2 for standard).
    #[arg(long, allow_negative_numbers = true)]
    h_ratio: Option<f64>,
    /// Courant number c0 dt / h (default: the scheme's, 1 for standard).
    #[arg(long, allow_negative_numbers = true)]
    courant: Option<f64>,
    /// Random displacement of the particles from the lattice, a fraction of dx (0 to 0.25).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    jitter: f64,
    /// Run both schemes at 10 to 80 points per wavelength (standard to 226): pareto.csv
    /// and pareto.png.
    #[arg(long)]
    pareto: bool,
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
    warnings: Vec<String>,
}

/// The scheme and its overrides (the example's standard SPH: h/dx 2, C 1).
fn choice(args: &Args, scheme: SchemeName) -> Choice {
    Choice::resolve(
        scheme,
        args.kernel,
        (args.h_ratio, args.courant),
        (2.0, 1.0),
    )
}

fn run(args: &Args, choice: Choice, dx: f64) -> Result<Outcome> {
    let wave = PlaneWave2d {
        dx,
        angle_deg: args.angle_deg,
        h_ratio: choice.h_ratio,
        courant: choice.courant,
        periods: args.periods,
        operators: choice.scheme.operators(),
        jitter: args.jitter,
        ..PlaneWave2d::default()
    };
    let start = Instant::now();
    struct Run(PlaneWave2d);
    impl KernelVisitor<2> for Run {
        type Output = Result<PlaneWave2dOutcome>;
        fn visit<K: Kernel<f64, 2> + Copy>(self, kernel: K) -> Self::Output {
            self.0.run_with::<f64, _>(kernel)
        }
    }
    let o = choice.kernel.with(choice.h_ratio, Run(wave))??;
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
        warnings: o.warnings.iter().map(|w| w.to_string()).collect(),
    })
}

fn main() -> ExitCode {
    let args = Args::parse();
    let choice = choice(&args, args.scheme);
    let checks = [
        ("--dx", args.dx > 0.0 && args.dx <= 0.25),
        ("--angle-deg", (0.0..=90.0).contains(&args.angle_deg)),
        (
            "--h-ratio",
            choice.h_ratio > 0.0 && choice.h_ratio.is_finite(),
        ),
        (
            "--courant",
            choice.courant > 0.0 && choice.courant.is_finite(),
        ),
        ("--periods", args.periods > 0.0 && args.periods.is_finite()),
    ];
    if let Some((name, _)) = checks.iter().find(|(_, ok)| !ok) {
        eprintln!("error: {name} out of range (dx in (0, 0.25] m, angle in [0, 90] degrees, others finite and > 0)");
        return ExitCode::from(2);
    }
    if args.pareto {
        return match pareto(&args) {
            Ok(line) => {
                println!("{line}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        };
    }
    let spacings: Vec<f64> = if args.convergence {
        vec![args.dx, args.dx / 2.0, args.dx / 4.0]
    } else {
        vec![args.dx]
    };
    let mut outcomes = Vec::new();
    for &dx in &spacings {
        match run(&args, choice, dx) {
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
    for warning in &first.warnings {
        eprintln!("warning: {warning}");
    }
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
        "scheme={} kernel={} h_ratio={} courant={:.4} rel_err={:.4e} phase_speed_ratio={:.6} predicted_ratio={:.6} amplitude_ratio={:.6} angle_deg={:.3} particles={} steps={} wall_s={:.3}{order}",
        choice.name(), choice.kernel.name(), choice.h_ratio, choice.courant, first.rel_err, first.phase_speed_ratio, first.predicted_ratio, first.amplitude_ratio, first.angle_deg, first.particles, first.steps, first.wall_s
    );
    ExitCode::SUCCESS
}

/// Points per wavelength of the accuracy-per-second study: the fourth-order scheme's, and
/// the standard scheme's (which needs more to reach 1%).
const PARETO_PPW: [f64; 7] = [10.0, 14.0, 20.0, 28.0, 40.0, 57.0, 80.0];
const PARETO_PPW_STANDARD: [f64; 10] = [
    10.0, 14.0, 20.0, 28.0, 40.0, 57.0, 80.0, 113.0, 160.0, 226.0,
];

/// Both schemes over `PARETO_PPW`: `pareto.csv`, `pareto.png` and a summary line with the
/// cheapest run of each scheme that reaches rel_err 1%.
fn pareto(args: &Args) -> std::result::Result<String, Box<dyn std::error::Error>> {
    let schemes = [SchemeName::Standard, SchemeName::FourthOrder];
    let mut rows = Vec::new();
    let mut series = Vec::new();
    let mut cheapest = Vec::new();
    let mut slowest_standard = 0.0;
    for (s, scheme) in schemes.into_iter().enumerate() {
        let choice = choice(args, scheme);
        let mut points = Vec::new();
        let mut best: Option<f64> = None;
        let list: &[f64] = match scheme {
            SchemeName::Standard => &PARETO_PPW_STANDARD,
            SchemeName::FourthOrder => &PARETO_PPW,
        };
        for &ppw in list {
            let o = run(args, choice, 1.0 / ppw)?;
            println!(
                "scheme={} ppw={ppw} rel_err={:.4e} wall_s={:.4} particles={} steps={}",
                scheme.name(),
                o.rel_err,
                o.wall_s,
                o.particles,
                o.steps
            );
            rows.push(vec![
                s as f64,
                ppw,
                o.rel_err,
                o.wall_s,
                o.particles as f64,
                o.steps as f64,
            ]);
            points.push((o.wall_s, o.rel_err));
            if o.rel_err <= 0.01 {
                best = Some(best.map_or(o.wall_s, |b: f64| b.min(o.wall_s)));
            }
        }
        if scheme == SchemeName::Standard {
            slowest_standard = points.iter().fold(0.0, |m: f64, p| m.max(p.0));
        }
        series.push(Series::new(scheme.name(), points, Mark::LinePoints));
        cheapest.push(best);
    }
    let dir = common::out_dir(&args.out)?;
    common::write_csv(
        &dir.join("pareto.csv"),
        &[
            "scheme_index",
            "ppw",
            "rel_err",
            "wall_s",
            "particles",
            "steps",
        ],
        rows,
    )?;
    let mut plot = Plot::new(
        format!(
            "plane_wave_2d: error against wall time, {} periods at {} degrees",
            args.periods, args.angle_deg
        ),
        "wall time (s)",
        "rel_err",
    );
    for s in series {
        plot = plot.with(s);
    }
    plot.log_log()
        .legend_at(Legend::UpperRight)
        .write_png(&dir.join("pareto.png"), 900, 600)?;
    println!("wrote {}", dir.display());
    let show = |v: Option<f64>| v.map_or("none".to_string(), |t| format!("{t:.4}"));
    // Without a standard run at 1%, its slowest run bounds the speed-up from below.
    let ratio = match (cheapest[0], cheapest[1]) {
        (Some(a), Some(b)) => format!("{:.1}", a / b),
        (None, Some(b)) => format!(">{:.0}", slowest_standard / b),
        _ => "none".to_string(),
    };
    Ok(format!(
        "wall_s_at_1pct_standard={} wall_s_at_1pct_fourth_order={} speedup_at_1pct={ratio}",
        show(cheapest[0]),
        show(cheapest[1])
    ))
}
