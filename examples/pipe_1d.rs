//! The paper's 1D pipe (section 3, Table 1, Figure 2), any case from the command line.
//!
//! ```text
//! cargo run --release --example pipe_1d                      # Table 1
//! cargo run --release --example pipe_1d -- --no-trim          # Table 1, whole domain
//! cargo run --release --example pipe_1d -- --dx 0.06 --omega 100 --out out/case
//! ```
//!
//! Writes `profile.csv` (position, SPH and exact pressure of every fluid particle) and
//! `figure2.png` into the output folder, and prints as its last line:
//!
//! `eps_wave=.. eps_domain=.. rms=.. max=.. steps=.. particles=.. simulated=.. trimmed=.. interactions=.. wall_s=..`
//!
//! - `eps_wave`, `eps_domain`, `rms`, `max`: the error norms of
//!   [`ErrorNorms`](sph_acoustics::ErrorNorms) over the whole pipe (trimmed particles
//!   counted at rest, see [`Pipe1d::errors`]);
//! - `steps`: time steps; `particles`: particles of the pipe, driven and fluid, from
//!   `x_min` to `x_max`; `simulated`: those the simulation kept; `trimmed`: those it
//!   left out (`--no-trim`: none);
//! - `interactions`: pair interactions evaluated; `wall_s`: wall time of build and run
//!   (s), without the error evaluation and the output.

mod common;

use clap::{Parser, ValueEnum};
use common::plot::{Mark, Plot, Series};
use common::schemes::{CorrectionName, IntegratorName, KernelName, Scheme, SchemeVisitor};
use sph_acoustics::{AcousticEquations, AllPairs, Integrator, Kernel, Linearisation, Pipe1d};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Density factors of the equations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum LinearisationName {
    /// The paper's eqs (10)-(11), moving particles.
    Paper,
    /// Strictly linear, fixed particles.
    Strict,
}

/// Runs the paper's 1D pipe and compares it with the exact solution.
///
/// Last line: eps_wave, eps_domain, rms, max (error norms over the whole pipe, trimmed
/// particles counted at rest), steps, particles (of the pipe, -10 m to 70 m), simulated
/// (kept by the simulation), trimmed (left out: particles - simulated), interactions
/// (pair interactions evaluated) and wall_s (build and run, s).
#[derive(Debug, Parser)]
#[command(about, long_about)]
struct Args {
    /// Particle spacing dx (m).
    #[arg(long, default_value_t = 0.04, allow_negative_numbers = true)]
    dx: f64,
    /// Smoothing length over spacing, h/dx.
    #[arg(long, default_value_t = 3.25, allow_negative_numbers = true)]
    h_ratio: f64,
    /// Courant number C = c0 dt / h.
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    courant: f64,
    /// Angular frequency w (rad/s).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    omega: f64,
    /// Pressure amplitude pA (Pa).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    amplitude: f64,
    /// End time (s).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    t_end: f64,
    /// Time integrator.
    #[arg(long, value_enum, default_value_t = IntegratorName::LeapFrog)]
    integrator: IntegratorName,
    /// Smoothing kernel.
    #[arg(long, value_enum, default_value_t = KernelName::Cubic)]
    kernel: KernelName,
    /// Correction of the SPH operators.
    #[arg(long, value_enum, default_value_t = CorrectionName::None)]
    correction: CorrectionName,
    /// Density factors of the equations.
    #[arg(long, value_enum, default_value_t = LinearisationName::Paper)]
    linearisation: LinearisationName,
    /// Output folder for profile.csv and figure2.png.
    #[arg(long, default_value = "out/pipe_1d")]
    out: PathBuf,
    /// Skip the CSV and PNG output (timing runs).
    #[arg(long)]
    no_output: bool,
    /// Simulate the whole domain, as the paper does, instead of leaving out the driven
    /// particles far from the fluid and the far field the wave cannot reach by t_end.
    #[arg(long)]
    no_trim: bool,
}

/// Pressure profile and summary of one run.
struct Outcome {
    profile: Vec<[f64; 3]>,
    errors: sph_acoustics::ErrorNorms,
    stats: sph_acoustics::RunStats,
    wall_s: f64,
}

/// Runs the pipe with whatever parts the command line chose.
struct RunPipe<'a>(&'a Pipe1d);

impl SchemeVisitor<1> for RunPipe<'_> {
    type Output = sph_acoustics::Result<Outcome>;
    fn visit<K, E, I>(self, kernel: K, equations: E, integrator: I) -> Self::Output
    where
        K: Kernel<f64, 1> + Copy,
        E: AcousticEquations<f64, 1>,
        I: Integrator<f64, 1>,
    {
        run(self.0, kernel, equations, integrator)
    }
}

fn run<K, E, I>(
    pipe: &Pipe1d,
    kernel: K,
    equations: E,
    integrator: I,
) -> sph_acoustics::Result<Outcome>
where
    K: Kernel<f64, 1>,
    E: AcousticEquations<f64, 1>,
    I: Integrator<f64, 1>,
{
    let start = Instant::now();
    let mut sim = pipe.build_with_equations(kernel, AllPairs, equations, integrator)?;
    let stats = sim.run(pipe.t_end)?;
    let wall_s = start.elapsed().as_secs_f64();
    let errors = pipe.errors(&sim);
    let profile = pipe.pressure_profile(&sim);
    Ok(Outcome {
        profile,
        errors,
        stats,
        wall_s,
    })
}

fn write_outputs(
    args: &Args,
    pipe: &Pipe1d,
    outcome: &Outcome,
) -> Result<(), Box<dyn std::error::Error>> {
    let dir = common::out_dir(&args.out)?;
    let csv = dir.join("profile.csv");
    common::write_csv(
        &csv,
        &["x_m", "p_sph_pa", "p_exact_pa"],
        outcome.profile.iter().map(|r| r.to_vec()),
    )?;
    let front = pipe.solution::<f64>().front(pipe.t_end);
    let x_hi = (front * 1.15)
        .min(pipe.x_max)
        .max(pipe.x_source_end + 4.0 * pipe.dx);
    let shown = |r: &&[f64; 3]| r[0] <= x_hi;
    // The paper plots every 12th SPH particle so that the exact line stays visible.
    let sph: Vec<(f64, f64)> = outcome
        .profile
        .iter()
        .filter(shown)
        .step_by(12)
        .map(|r| (r[0], r[1]))
        .collect();
    let exact: Vec<(f64, f64)> = outcome
        .profile
        .iter()
        .filter(shown)
        .map(|r| (r[0], r[2]))
        .collect();
    let a = pipe.amplitude.abs().max(f64::MIN_POSITIVE);
    let mut plot = Plot::new(
        format!(
            "Pressure at t = {} s (pA = {} Pa, w = {} rad/s, dx = {} m, C = {})",
            pipe.t_end, pipe.amplitude, pipe.omega, pipe.dx, pipe.courant
        ),
        "x (m)",
        "p (Pa)",
    )
    .with(Series::new("exact", exact, Mark::Line))
    .with(Series::new("SPH (every 12th particle)", sph, Mark::Points));
    plot.x_range = Some((pipe.x_source_end, x_hi));
    plot.y_range = Some((-1.35 * a, 1.35 * a));
    let png = dir.join("figure2.png");
    plot.write_png(&png, 1000, 600)?;
    println!("wrote {} and {}", csv.display(), png.display());
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    let pipe = Pipe1d {
        dx: args.dx,
        h_ratio: args.h_ratio,
        courant: args.courant,
        omega: args.omega,
        amplitude: args.amplitude,
        t_end: args.t_end,
        linearisation: match args.linearisation {
            LinearisationName::Paper => Linearisation::Paper,
            LinearisationName::Strict => Linearisation::Strict,
        },
        trim: !args.no_trim,
        ..Pipe1d::table1()
    };
    // What the library knows makes the answer unreliable, before the run.
    for warning in pipe.warnings() {
        eprintln!("warning: {warning}");
    }
    let scheme = Scheme {
        kernel: args.kernel,
        correction: args.correction,
        integrator: args.integrator,
        linearisation: pipe.linearisation,
        h_ratio: pipe.h_ratio,
    };
    let outcome = scheme
        .dispatch(pipe.rho0, pipe.c0, RunPipe(&pipe))
        .and_then(|r| r);
    let outcome = match outcome {
        Ok(outcome) => outcome,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if !args.no_output {
        if let Err(e) = write_outputs(&args, &pipe, &outcome) {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    }
    let e = &outcome.errors;
    let s = &outcome.stats;
    let particles = match pipe.particles::<f64>() {
        Ok(p) => p.len(),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    println!(
        "{}",
        common::summary_line(&[
            ("eps_wave", common::sci(e.eps_wave)),
            ("eps_domain", common::sci(e.eps_domain)),
            ("rms", common::sci(e.rms)),
            ("max", common::sci(e.max)),
            ("steps", s.steps.to_string()),
            ("particles", particles.to_string()),
            ("simulated", s.particles.to_string()),
            ("trimmed", (particles - s.particles).to_string()),
            ("interactions", s.interactions.to_string()),
            ("wall_s", format!("{:.4}", outcome.wall_s)),
        ])
    );
    ExitCode::SUCCESS
}
