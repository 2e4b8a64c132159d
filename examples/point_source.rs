//! A point-like source radiating into open 2D or 3D space, against the exact radiated
//! field (spherical wave in 3D, the 2D Green's function in 2D), transient included.
//!
//! ```text
//! cargo run --release --example point_source -- --dim 3
//! cargo run --release --example point_source -- --dim 2 --dx 0.025
//! cargo run --release --example point_source -- --dim 2 --convergence   # three spacings, fitted order
//! cargo run --release --example point_source -- --dim 3 --scheme standard
//! # over MPI (feature `mpi`): the same numbers, printed by rank 0 with ranks=2
//! cargo build --release --features mpi --example point_source
//! mpirun -n 2 target/release/examples/point_source --dim 3
//! ```
//!
//! The scene is `sph_acoustics::scene::PointSource` (wavelength 1 m, source radius
//! 0.35 m, a tone switched on over half a period, 2.25 periods, strictly linear
//! equations, cell list, leap-frog; `--scheme fourth-order`, the default: the lattice-tuned
//! cubic spline with the adjoint corrected operators at h/dx 1.3 and c0 dt / dx = 0.5,
//! dx 1/24 (2D) and 1/12 (3D); `--scheme standard`: cubic spline at h/dx 1.3, C 1, dx 1/40
//! and 1/16). Writes into `--out`: `field.csv`/`field.png` (the
//! pressure at the end time in the plane z = 0, or the whole 2D domain),
//! `profile.csv`/`profile.png` (p against r at the end time, SPH and exact),
//! `microphones.csv`/`decay.png` (the peak |p| over the run at particles on rays from the
//! centre, SPH and exact, with the analytic `a/r` (3D) or far-field `sqrt(a/r)` (2D)
//! amplitude curve). The last line is `dim=.. rel_err=.. decay_measured=..
//! decay_exact=.. decay_theory=.. amp_err=.. edge_p=.. dx=.. scheme=.. kernel=..
//! h_ratio=.. courant=.. particles=.. steps=.. ranks=.. precision=.. solve_s=.. wall_s=..` (and
//! `order=..` with `--convergence`): `solve_s` is the build and the run, what the
//! solution costs; `wall_s` adds the exact field's evaluation for the error measures
//! (in 2D a quadrature per microphone and time).

mod common;

use clap::Parser;
use common::plot::{Legend, Mark, Plot, Series};
use common::schemes::{Choice, KernelName, KernelVisitor, SchemeName};
use sph_acoustics::scene::{PointSource, PointSourceOutcome};
use sph_acoustics::*;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// A point-like source in open 2D or 3D space against the exact radiated field.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Dimension: 2 or 3.
    #[arg(long, allow_negative_numbers = true)]
    dim: i64,
    /// The scheme: kernel, operators, h/dx and time step.
    #[arg(long, value_enum, default_value_t = SchemeName::FourthOrder)]
    scheme: SchemeName,
    /// Particle spacing dx (m); the wavelength is 1 m. Default for the fourth-order
    /// scheme 1/24 (2D) and 1/12 (3D); for standard 1/40 (2D) and 1/16 (3D).
    #[arg(long, allow_negative_numbers = true)]
    dx: Option<f64>,
    /// Smoothing length over spacing, h/dx (default: the scheme's; 1.3 for standard).
    #[arg(long, allow_negative_numbers = true)]
    h_ratio: Option<f64>,
    /// Courant number c0 dt / h (default: the scheme's; 1 for standard, where the
    /// builder's stability estimate runs above 1).
    #[arg(long, allow_negative_numbers = true)]
    courant: Option<f64>,
    /// Simulated time in wave periods.
    #[arg(long, default_value_t = 2.25, allow_negative_numbers = true)]
    periods: f64,
    /// Duration of the switch-on ramp in periods.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    ramp_periods: f64,
    /// Source radius a (m).
    #[arg(long, default_value_t = 0.35, allow_negative_numbers = true)]
    source_radius: f64,
    /// Smoothing kernel (default: the scheme's).
    #[arg(long, value_enum)]
    kernel: Option<KernelName>,
    /// Also run at finer spacings and fit the order of rel_err: dx / 2^(1/2) and dx / 2
    /// in 2D, 0.8 dx and 0.64 dx in 3D (dx / 2 would take 8 times the particles).
    #[arg(long)]
    convergence: bool,
    /// Run the particles in single precision (`f32`; the exact field and the error
    /// measures stay in `f64`).
    #[arg(long)]
    f32: bool,
    /// Output folder (default out/point_source_<dim>d).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The scheme and its overrides (the example's standard SPH: h/dx 1.3, C 1).
fn choice(args: &Args) -> Choice {
    Choice::resolve(
        args.scheme,
        args.kernel,
        (args.h_ratio, args.courant),
        (1.3, 1.0),
    )
}

/// The default spacing (m) of `scheme` in `dim` dimensions.
fn default_dx(scheme: SchemeName, dim: i64) -> f64 {
    match (scheme, dim) {
        (SchemeName::FourthOrder, 2) => 1.0 / 24.0,
        (SchemeName::FourthOrder, _) => 1.0 / 12.0,
        (SchemeName::Standard, 2) => 1.0 / 40.0,
        (SchemeName::Standard, _) => 1.0 / 16.0,
    }
}

fn run(
    args: &Args,
    ranks: &common::ranks::Ranks,
    choice: Choice,
    dx: f64,
) -> Result<(PointSourceOutcome, f64)> {
    let case = PointSource {
        dx,
        h_ratio: choice.h_ratio,
        courant: choice.courant,
        operators: choice.scheme.operators(),
        periods: args.periods,
        source_radius: args.source_radius,
        ramp_periods: args.ramp_periods,
        ..PointSource::default()
    };
    let start = Instant::now();
    // Under `mpirun` (feature `mpi`) the scene runs over the ranks.
    #[cfg(feature = "mpi")]
    type Comm = Option<sph_acoustics::distributed::MpiComm>;
    #[cfg(not(feature = "mpi"))]
    type Comm = Option<sph_acoustics::distributed::SingleProcess>;
    #[cfg(feature = "mpi")]
    let comm: Comm = ranks.comm();
    #[cfg(not(feature = "mpi"))]
    let comm: Comm = {
        let _ = ranks;
        None
    };
    /// The case, the ranks, and whether in `f32`.
    struct Run2(PointSource, Comm, bool);
    impl KernelVisitor<2> for Run2 {
        type Output = Result<PointSourceOutcome>;
        fn visit<K: Kernel<f64, 2> + Kernel<f32, 2> + Copy>(self, kernel: K) -> Self::Output {
            match (self.1, self.2) {
                (Some(comm), false) => self.0.run_2d_distributed::<f64, _, _>(kernel, comm),
                (Some(comm), true) => self.0.run_2d_distributed::<f32, _, _>(kernel, comm),
                (None, false) => self.0.run_2d_with::<f64, _>(kernel),
                (None, true) => self.0.run_2d_with::<f32, _>(kernel),
            }
        }
    }
    struct Run3(PointSource, Comm, bool);
    impl KernelVisitor<3> for Run3 {
        type Output = Result<PointSourceOutcome>;
        fn visit<K: Kernel<f64, 3> + Kernel<f32, 3> + Copy>(self, kernel: K) -> Self::Output {
            match (self.1, self.2) {
                (Some(comm), false) => self.0.run_3d_distributed::<f64, _, _>(kernel, comm),
                (Some(comm), true) => self.0.run_3d_distributed::<f32, _, _>(kernel, comm),
                (None, false) => self.0.run_3d_with::<f64, _>(kernel),
                (None, true) => self.0.run_3d_with::<f32, _>(kernel),
            }
        }
    }
    let outcome = if args.dim == 2 {
        choice
            .kernel
            .with(choice.h_ratio, Run2(case, comm, args.f32))??
    } else {
        choice
            .kernel
            .with(choice.h_ratio, Run3(case, comm, args.f32))??
    };
    // The slowest rank's wall time.
    Ok((outcome, ranks.max(start.elapsed().as_secs_f64())))
}

fn write_outputs(
    args: &Args,
    dir: &std::path::Path,
    o: &PointSourceOutcome,
    dx: f64,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let case = PointSource {
        source_radius: args.source_radius,
        ..PointSource::default()
    };
    let a = case.source_radius;
    let periods = o.t_end * case.c0 / case.wavelength;
    common::write_csv(
        &dir.join("field.csv"),
        &["x_m", "y_m", "p_pa"],
        o.slice.iter().map(|&(x, y, p)| vec![x, y, p]),
    )?;
    common::write_csv(
        &dir.join("profile.csv"),
        &["r_m", "p_pa", "p_exact_pa"],
        o.profile.iter().map(|&(r, p, e)| vec![r, p, e]),
    )?;
    // The analytic amplitude: exact a/r in 3D, the steady far field in 2D.
    let analytic = |r: f64| {
        if o.dim == 3 {
            case.amplitude * a / r
        } else {
            case.amplitude * (a / r).sqrt()
        }
    };
    common::write_csv(
        &dir.join("microphones.csv"),
        &["r_m", "ray", "peak_pa", "peak_exact_pa", "analytic_pa"],
        o.microphones
            .iter()
            .map(|&(r, ray, p, e)| vec![r, ray as f64, p, e, analytic(r)]),
    )?;
    let plane = if o.dim == 3 {
        " in the plane z = 0"
    } else {
        ""
    };
    common::plot::write_field_png(
        &dir.join("field.png"),
        &format!(
            "{}D point source: p{plane} after {periods:.2} periods, dx {dx:.4} m (lambda 1 m)",
            o.dim
        ),
        &o.slice,
        dx,
        o.profile.iter().map(|m| m.1.abs()).fold(0.0, f64::max),
        (900, 860),
    )?;
    // Profile: the slice's fluid particles (3D) or a thinned set (2D), against the exact.
    let slice_r: Vec<(f64, f64)> = o
        .slice
        .iter()
        .map(|&(x, y, p)| ((x * x + y * y).sqrt(), p))
        .filter(|&(r, _)| r >= a)
        .collect();
    let step = (slice_r.len() / 4000).max(1);
    let mut exact: Vec<(f64, f64)> = o.profile.iter().map(|&(r, _, e)| (r, e)).collect();
    exact.sort_by(|p, q| p.0.total_cmp(&q.0));
    exact.dedup_by(|p, q| (p.0 - q.0).abs() < 1e-9);
    Plot::new(
        format!(
            "{}D point source: p(r) at t = {periods:.2} periods (dx {dx:.4} m)",
            o.dim
        ),
        "r (m)",
        "p (Pa)",
    )
    .with(Series::new(
        "SPH (particles)",
        slice_r.into_iter().step_by(step).collect(),
        Mark::Points,
    ))
    .with(Series::new("exact", exact, Mark::Line).with_color((0, 0, 0)))
    .write_png(&dir.join("profile.png"), 1000, 600)?;
    let mut plot = Plot::new(
        format!(
            "{}D point source: peak |p| over the run, fit {:.2}..{:.2} m: slope {:.3} (exact {:.3})",
            o.dim, o.fit_range.0, o.fit_range.1, o.decay_measured, o.decay_exact
        ),
        "r (m)",
        "peak |p| (Pa)",
    )
    .legend_at(Legend::UpperRight);
    let names = ["x axis", "xy diagonal", "xyz diagonal"];
    let marks = [Mark::Points, Mark::Triangles, Mark::Crosses];
    for ray in 0..o.dim.min(3) {
        let pts: Vec<(f64, f64)> = o
            .microphones
            .iter()
            .filter(|m| m.1 == ray && m.0 <= o.fit_range.1 + 0.5)
            .map(|m| (m.0, m.2))
            .collect();
        plot = plot.with(Series::new(format!("SPH, {}", names[ray]), pts, marks[ray]));
    }
    let mut exact_peaks: Vec<(f64, f64)> = o
        .microphones
        .iter()
        .filter(|m| m.0 <= o.fit_range.1 + 0.5)
        .map(|m| (m.0, m.3))
        .collect();
    exact_peaks.sort_by(|p, q| p.0.total_cmp(&q.0));
    let r_max = o.fit_range.1 + 0.5;
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|i| {
            let r = a + (r_max - a) * i as f64 / 100.0;
            (r, analytic(r))
        })
        .collect();
    let label = if o.dim == 3 {
        "analytic A a / r"
    } else {
        "analytic far field A sqrt(a / r)"
    };
    plot = plot
        .with(
            Series::new("exact field, same samples", exact_peaks, Mark::Line).with_color((0, 0, 0)),
        )
        .with(Series::new(label, curve, Mark::Dashed).with_color((120, 120, 120)));
    plot.write_png(&dir.join("decay.png"), 1000, 650)?;
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    let ranks = match common::ranks::Ranks::start() {
        Ok(ranks) => ranks,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let root = ranks.is_root();
    let choice = choice(&args);
    let dx = args.dx.unwrap_or(default_dx(choice.scheme, args.dim));
    let checks = [
        ("--dim (2 or 3)", args.dim == 2 || args.dim == 3),
        ("--dx (in (0, 0.25] m)", dx > 0.0 && dx <= 0.25),
        (
            "--h-ratio (> 0)",
            choice.h_ratio > 0.0 && choice.h_ratio.is_finite(),
        ),
        (
            "--courant (> 0)",
            choice.courant > 0.0 && choice.courant.is_finite(),
        ),
        (
            "--periods (> 0)",
            args.periods > 0.0 && args.periods.is_finite(),
        ),
        (
            "--ramp-periods (>= 0)",
            args.ramp_periods >= 0.0 && args.ramp_periods.is_finite(),
        ),
        (
            "--source-radius (> 0)",
            args.source_radius > 0.0 && args.source_radius.is_finite(),
        ),
    ];
    if let Some((name, _)) = checks.iter().find(|(_, ok)| !ok) {
        eprintln!("error: {name} out of range");
        return ExitCode::from(2);
    }
    let spacings: Vec<f64> = if args.convergence {
        if args.dim == 2 {
            vec![dx, dx / 2f64.sqrt(), dx / 2.0]
        } else {
            vec![dx, 0.8 * dx, 0.64 * dx]
        }
    } else {
        vec![dx]
    };
    let mut outcomes = Vec::new();
    for &dx in &spacings {
        match run(&args, &ranks, choice, dx) {
            Ok((o, wall_s)) if !root => outcomes.push((o, wall_s, dx)),
            Ok((o, wall_s)) => {
                println!(
                    "dx={dx:.5} particles={} steps={} rel_err={:.4e} decay_measured={:.4} decay_exact={:.4} amp_err={:.3e} edge_p={:.2e} solve_s={:.3} wall_s={wall_s:.3}",
                    o.stats.particles, o.stats.steps, o.rel_err, o.decay_measured, o.decay_exact, o.amp_err, o.edge_p, o.solve_s
                );
                for warning in &o.warnings {
                    eprintln!("warning: {warning}");
                }
                outcomes.push((o, wall_s, dx));
            }
            Err(e) => {
                // Every rank fails alike; rank 0 reports it.
                if root {
                    eprintln!("error: {e}");
                }
                return ExitCode::from(2);
            }
        }
    }
    if !root {
        return ExitCode::SUCCESS;
    }
    let (first, wall_s, dx) = &outcomes[0];
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/point_source_{}d", args.dim)));
    let written = common::out_dir(&dir).and_then(|dir| write_outputs(&args, &dir, first, *dx));
    if let Err(e) = written {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    println!("wrote {}", dir.display());
    let order = if outcomes.len() > 1 {
        let (a, b) = (&outcomes[0], &outcomes[outcomes.len() - 1]);
        format!(
            " order={:.3}",
            (a.0.rel_err / b.0.rel_err).ln() / (a.2 / b.2).ln()
        )
    } else {
        String::new()
    };
    println!(
        "dim={} rel_err={:.4e} decay_measured={:.4} decay_exact={:.4} decay_theory={} amp_err={:.3e} edge_p={:.2e} dx={:.5} scheme={} kernel={} h_ratio={} courant={:.4} particles={} steps={} ranks={} precision={} solve_s={:.3} wall_s={:.3}{order}",
        first.dim,
        first.rel_err,
        first.decay_measured,
        first.decay_exact,
        first.decay_theory,
        first.amp_err,
        first.edge_p,
        dx,
        choice.name(),
        choice.kernel.name(),
        choice.h_ratio,
        choice.courant,
        first.stats.particles,
        first.stats.steps,
        first.stats.ranks,
        if args.f32 { "f32" } else { "f64" },
        first.solve_s,
        wall_s
    );
    ExitCode::SUCCESS
}
