//! A tone from a source moving through still fluid: the frequencies ahead of and behind
//! it against the Doppler shifts `f / (1 - M)` and `f / (1 + M)`.
//!
//! ```text
//! cargo run --release --example moving_source -- --mach 0.5
//! cargo run --release --example moving_source -- --sweep      # Mach 0.05 to 0.5
//! cargo run --release --example moving_source -- --mach 0.5 --dim 2
//! ```
//!
//! 1D: a line of 200 particles per wavelength, standard SPH (cubic spline, h/dx 2).
//! 2D: the half-plane above the path (a mirror wall through it), 40 particles per
//! wavelength, `--scheme fourth-order` by default (`--scheme standard` is the paper's
//! cubic spline at h/dx 2 and needs far more particles for the same error).
//!
//! Writes `probes.csv` (time, pressure ahead and behind) and `probes.png` into `--out`;
//! with `--sweep` also `sweep.csv` and `sweep.png`. Last line:
//!
//! `f_ahead=.. f_ahead_exact=.. f_behind=.. f_behind_exact=.. err_ahead=.. err_behind=.. f_ahead_predicted=.. f_behind_predicted=.. amplitude_ratio=.. amplitude_ratio_exact=.. mach=.. dim=.. ppw=.. scheme=.. particles=.. steps=.. wall_s=..`
//!
//! (`amplitude_ratio_exact=none` in 2D, where it has no closed form; frequencies in
//! Hz, fitted by least squares over whole periods after the switch-on,
//! `sph_acoustics::fit_tone`; `err_*` relative; `f_*_predicted` the Doppler shift with
//! the scheme's own phase speed at the emitted wavelength, from the lattice dispersion
//! relation.)

mod common;

use clap::Parser;
use common::plot::{Mark, Plot, Series};
use common::schemes::{Choice, KernelVisitor, SchemeName};
use sph_acoustics::scene::{MovingSource1d, MovingSource2d, MovingSourceOutcome};
use sph_acoustics::Kernel;
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// A source moving through still fluid, radiating a tone.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Source speed over the speed of sound, in [0, 1).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    mach: f64,
    /// Dimension: 1 (a source moving along a line) or 2 (through a plane).
    #[arg(long, default_value_t = 1)]
    dim: u32,
    /// The 2D scheme (1D runs standard SPH at 200 particles per wavelength).
    #[arg(long, value_enum, default_value_t = SchemeName::FourthOrder)]
    scheme: SchemeName,
    /// Frequency of the tone (Hz).
    #[arg(long, default_value_t = 340.0, allow_negative_numbers = true)]
    freq: f64,
    /// Particles per wavelength of the tone at rest [default: 200 in 1D, 40 in 2D].
    #[arg(long, allow_negative_numbers = true)]
    ppw: Option<f64>,
    /// Periods of the tone measured ahead.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    periods: f64,
    /// Also run Mach 0.05, 0.1, 0.2, 0.3, 0.4 and 0.5 and plot the errors.
    #[arg(long)]
    sweep: bool,
    /// Output folder.
    #[arg(long, default_value = "out/moving_source")]
    out: PathBuf,
}

/// The scheme of a 2D run and its overrides (standard SPH at h/dx 2, C 0.5).
fn choice(args: &Args) -> Choice {
    Choice::resolve(args.scheme, None, (None, None), (2.0, 0.5))
}

fn ppw(args: &Args) -> f64 {
    args.ppw.unwrap_or(if args.dim == 2 { 40.0 } else { 200.0 })
}

/// One run at `mach`.
fn case(args: &Args, mach: f64) -> sph_acoustics::Result<MovingSourceOutcome> {
    if args.dim == 1 {
        return MovingSource1d {
            mach,
            frequency: args.freq,
            ppw: ppw(args),
            periods: args.periods,
            ..MovingSource1d::default()
        }
        .run::<f64>();
    }
    let choice = choice(args);
    struct Run(MovingSource2d);
    impl KernelVisitor<2> for Run {
        type Output = sph_acoustics::Result<MovingSourceOutcome>;
        fn visit<K: Kernel<f64, 2> + Copy>(self, kernel: K) -> Self::Output {
            self.0.run_with::<f64, _>(kernel)
        }
    }
    let scene = MovingSource2d {
        mach,
        frequency: args.freq,
        ppw: ppw(args),
        periods: args.periods,
        h_ratio: choice.h_ratio,
        courant: choice.courant,
        operators: choice.scheme.operators(),
        ..MovingSource2d::default()
    };
    choice.kernel.with(choice.h_ratio, Run(scene))?
}

/// The exact amplitude ratio, `none` in 2D.
fn exact_ratio(o: &MovingSourceOutcome) -> String {
    if o.amplitude_ratio_exact.is_finite() {
        format!("{:.5}", o.amplitude_ratio_exact)
    } else {
        "none".to_string()
    }
}

/// Relative errors ahead and behind.
fn errors(o: &MovingSourceOutcome) -> (f64, f64) {
    (
        o.f_ahead / o.f_ahead_exact - 1.0,
        o.f_behind / o.f_behind_exact - 1.0,
    )
}

fn run(args: &Args) -> Result<String, Box<dyn Error>> {
    if args.dim != 1 && args.dim != 2 {
        return Err(format!("--dim must be 1 or 2, not {}", args.dim).into());
    }
    let start = Instant::now();
    let o = case(args, args.mach)?;
    let wall_s = start.elapsed().as_secs_f64();
    let dir = common::out_dir(&args.out)?;
    common::write_csv(
        &dir.join("probes.csv"),
        &["t_s", "p_ahead_pa", "p_behind_pa"],
        o.times
            .iter()
            .zip(o.ahead.iter().zip(&o.behind))
            .map(|(&t, (&a, &b))| vec![t, a, b]),
    )?;
    let ms = |series: &[f64]| -> Vec<(f64, f64)> {
        o.times
            .iter()
            .zip(series)
            .map(|(&t, &p)| (t * 1e3, p))
            .collect()
    };
    Plot::new(
        format!(
            "Mach {}: f ahead {:.3} Hz (exact {:.3}), behind {:.3} Hz (exact {:.3})",
            args.mach, o.f_ahead, o.f_ahead_exact, o.f_behind, o.f_behind_exact
        ),
        "t (ms)",
        "p (Pa)",
    )
    .with(Series::new(
        format!("ahead, x = {:.2} m", o.probes.0),
        ms(&o.ahead),
        Mark::Line,
    ))
    .with(Series::new(
        format!("behind, x = {:.2} m", o.probes.1),
        ms(&o.behind),
        Mark::Dashed,
    ))
    .write_png(&dir.join("probes.png"), 1000, 560)?;
    if args.sweep {
        sweep(args, &dir)?;
    }
    let (err_ahead, err_behind) = errors(&o);
    Ok(common::summary_line(&[
        ("f_ahead", format!("{:.4}", o.f_ahead)),
        ("f_ahead_exact", format!("{:.4}", o.f_ahead_exact)),
        ("f_behind", format!("{:.4}", o.f_behind)),
        ("f_behind_exact", format!("{:.4}", o.f_behind_exact)),
        ("err_ahead", common::sci(err_ahead)),
        ("err_behind", common::sci(err_behind)),
        ("f_ahead_predicted", format!("{:.4}", o.f_ahead_predicted)),
        ("f_behind_predicted", format!("{:.4}", o.f_behind_predicted)),
        ("amplitude_ratio", format!("{:.5}", o.amplitude_ratio)),
        ("amplitude_ratio_exact", exact_ratio(&o)),
        ("mach", common::number(args.mach)),
        ("dim", args.dim.to_string()),
        ("ppw", common::number(ppw(args))),
        (
            "scheme",
            if args.dim == 1 {
                "standard".to_string()
            } else {
                choice(args).name().to_string()
            },
        ),
        ("particles", o.particles.to_string()),
        ("steps", o.steps.to_string()),
        ("wall_s", format!("{wall_s:.3}")),
    ]))
}

/// Frequency errors against the Mach number.
fn sweep(args: &Args, dir: &std::path::Path) -> Result<(), Box<dyn Error>> {
    let mut rows = Vec::new();
    for mach in [0.05, 0.1, 0.2, 0.3, 0.4, 0.5] {
        let o = case(args, mach)?;
        let (a, b) = errors(&o);
        println!(
            "mach={mach} f_ahead={:.4} f_ahead_exact={:.4} f_ahead_predicted={:.4} f_behind={:.4} f_behind_exact={:.4} f_behind_predicted={:.4} err_ahead={a:.3e} err_behind={b:.3e} amplitude_ratio={:.5} amplitude_ratio_exact={}",
            o.f_ahead, o.f_ahead_exact, o.f_ahead_predicted, o.f_behind, o.f_behind_exact, o.f_behind_predicted, o.amplitude_ratio, exact_ratio(&o)
        );
        rows.push(vec![
            mach,
            o.f_ahead,
            o.f_ahead_exact,
            o.f_behind,
            o.f_behind_exact,
            a,
            b,
            o.amplitude_ratio,
            o.amplitude_ratio_exact,
        ]);
    }
    common::write_csv(
        &dir.join("sweep.csv"),
        &[
            "mach",
            "f_ahead_hz",
            "f_ahead_exact_hz",
            "f_behind_hz",
            "f_behind_exact_hz",
            "err_ahead",
            "err_behind",
            "amplitude_ratio",
            "amplitude_ratio_exact",
        ],
        rows.clone(),
    )?;
    Plot::new(
        format!(
            "Doppler shift of a moving source ({}D): |f / f_exact - 1|",
            args.dim
        ),
        "Mach number",
        "relative frequency error",
    )
    .log_log()
    .with(Series::new(
        "ahead",
        rows.iter().map(|r| (r[0], r[5].abs().max(1e-9))).collect(),
        Mark::LinePoints,
    ))
    .with(Series::new(
        "behind",
        rows.iter().map(|r| (r[0], r[6].abs().max(1e-9))).collect(),
        Mark::LinePoints,
    ))
    .write_png(&dir.join("sweep.png"), 900, 560)?;
    Ok(())
}

fn main() -> ExitCode {
    common::finish(run(&Args::parse()))
}
