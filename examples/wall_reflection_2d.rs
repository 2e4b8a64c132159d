//! A wave packet reflecting from a flat rigid wall in 2D at an oblique angle: the angle
//! of reflection and the reflection coefficient.
//!
//! ```text
//! cargo run --release --example wall_reflection_2d -- [--angle-deg 30] [--dx 0.05] [--out DIR]
//! cargo run --release --example wall_reflection_2d -- --scheme standard
//! ```
//!
//! A Gaussian packet (sigma 1 m) with a carrier (wavelength 1 m) travels at
//! `--angle-deg` from the normal towards the rigid wall `y = 0` (`MirrorWalls`), in
//! strictly linear acoustics (`--scheme fourth-order`, the default: the lattice-tuned
//! cubic spline with the adjoint corrected operators, h/dx 1.3, c0 dt / dx = 0.5;
//! `--scheme standard`: cubic spline, h/dx 2, C 1; cell list, leap-frog); a
//! second run without the wall (the fluid continued below `y = 0`) is the free
//! reference. See `scene::WallReflection2d` for what is measured. Writes into `--out`:
//! `field_before.png`, `field_during.png`, `field_after.png` (the wall run's pressure at
//! the start, when the packet's centre meets the wall and at the end),
//! `field_free.png` (the free run at the end), `path.png` (the packet's centroid),
//! `fields.csv` and `path.csv`. The last line is `angle_measured=.. angle_exact=..
//! r_measured=.. r_exact=.. .. scheme=.. kernel=.. h_ratio=.. courant=.. .. wall_s=..`.

mod common;

use clap::Parser;
use common::plot::{Legend, Mark, Plot, Series};
use common::schemes::{Choice, KernelName, KernelVisitor, SchemeName};
use sph_acoustics::scene::{WallReflection2d, WallReflectionOutcome};
use sph_acoustics::Kernel;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// A wave packet reflecting from a flat rigid wall at an angle: angle of reflection and
/// reflection coefficient (against a free run without the wall).
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Angle of incidence from the wall's normal (degrees, strictly between 0 and 90).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    angle_deg: f64,
    /// Particle spacing dx (m); the carrier wavelength is 1 m (at most 1/6 m).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    dx: f64,
    /// The scheme: kernel, operators, h/dx and time step.
    #[arg(long, value_enum, default_value_t = SchemeName::FourthOrder)]
    scheme: SchemeName,
    /// Smoothing kernel (default: the scheme's).
    #[arg(long, value_enum)]
    kernel: Option<KernelName>,
    /// Smoothing length over spacing, h/dx (default: the scheme's; 2 for standard).
    #[arg(long, allow_negative_numbers = true)]
    h_ratio: Option<f64>,
    /// Courant number c0 dt / h (default: the scheme's; 1 for standard).
    #[arg(long, allow_negative_numbers = true)]
    courant: Option<f64>,
    /// Standard deviation of the packet's envelope (m), at least one wavelength.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    sigma: f64,
    /// Rotation of the particle lattice against the wall (degrees, in [0, 90)): 0 puts
    /// the wall midway between two rows; otherwise it cuts the lattice in a staircase.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    lattice_angle_deg: f64,
    /// Output folder.
    #[arg(long, default_value = "out/wall_reflection_2d")]
    out: PathBuf,
}

fn write_outputs(
    dir: &Path,
    case: &WallReflection2d,
    o: &WallReflectionOutcome,
) -> Result<(), Box<dyn std::error::Error>> {
    let dir = common::out_dir(dir)?;
    common::write_csv(
        &dir.join("fields.csv"),
        &["x_m", "y_m", "p_start_pa", "p_hit_pa", "p_end_pa"],
        o.x.iter().enumerate().map(|(i, x)| {
            vec![
                x[0],
                x[1],
                o.snapshots[0].p[i],
                o.snapshots[1].p[i],
                o.snapshots[2].p[i],
            ]
        }),
    )?;
    common::write_csv(
        &dir.join("path.csv"),
        &["t_s", "x_m", "y_m", "reflected"],
        o.incident
            .iter()
            .map(|s| vec![s.t, s.x[0], s.x[1], 0.0])
            .chain(o.reflected.iter().map(|s| vec![s.t, s.x[0], s.x[1], 1.0])),
    )?;
    // Field maps at a common aspect ratio: width 1000 px, height from the domain.
    let (lx, ly) = o.x.iter().fold((0.0_f64, 0.0_f64), |(a, b), x| {
        (a.max(x[0] + 0.5 * o.dx), b.max(x[1] + 0.5 * o.dx))
    });
    let size = |ly: f64| {
        (
            1000,
            (120.0 + 880.0 * ly / lx).round().clamp(300.0, 1400.0) as u32,
        )
    };
    let names = ["before", "during", "after"];
    let labels = [
        "at the start",
        "as its centre meets the wall",
        "after the reflection",
    ];
    for (k, snap) in o.snapshots.iter().enumerate() {
        let peak = snap.p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let points: Vec<(f64, f64, f64)> =
            o.x.iter()
                .zip(&snap.p)
                .map(|(x, &p)| (x[0], x[1], p))
                .collect();
        common::plot::write_field_png(
            &dir.join(format!("field_{}.png", names[k])),
            &format!(
                "p {} (t = {:.4} s), rigid wall y = 0, {:.0} deg; colour +-{:.2} Pa",
                labels[k], snap.t, case.angle_deg, peak
            ),
            &points,
            o.dx,
            peak,
            size(ly),
        )?;
    }
    let peak = o.free_end.iter().fold(0.0_f64, |m, v| m.max(v.2.abs()));
    common::plot::write_field_png(
        &dir.join("field_free.png"),
        &format!(
            "no wall (free run) at t = {:.4} s: nothing above y = 0 reflects; colour +-{:.2} Pa",
            o.t_end, peak
        ),
        &o.free_end,
        o.dx,
        peak,
        size(2.0 * ly),
    )?;
    // The path: measured centroids and the specular law.
    let start = case.start();
    let theta = case.angle_deg.to_radians();
    let hit = [start[0] + start[1] * theta.tan(), 0.0];
    let end = [hit[0] + start[1] * theta.tan(), start[1]];
    let mut path = Plot::new(
        format!(
            "packet path: angle {:.3} deg in, {:.3} deg out (exact {} deg)",
            o.angle_incident_deg, o.angle_measured_deg, case.angle_deg
        ),
        "x (m)",
        "y (m)",
    )
    .with(
        Series::new(
            "incident centroid (wall run)",
            o.incident.iter().map(|s| (s.x[0], s.x[1])).collect(),
            Mark::Points,
        )
        .with_color((31, 119, 180)),
    )
    .with(
        Series::new(
            "reflected centroid (p_wall - p_free)",
            o.reflected.iter().map(|s| (s.x[0], s.x[1])).collect(),
            Mark::Triangles,
        )
        .with_color((214, 39, 40)),
    )
    .with(
        Series::new(
            "specular path (exact)",
            vec![(start[0], start[1]), (hit[0], hit[1]), (end[0], end[1])],
            Mark::Dashed,
        )
        .with_color((80, 80, 80)),
    )
    .with(Series::new("rigid wall", vec![(0.0, 0.0), (lx, 0.0)], Mark::Line).with_color((0, 0, 0)))
    .legend_at(Legend::UpperRight);
    // Room above the path for the legend.
    path.y_range = Some((-0.05 * start[1], 1.45 * start[1]));
    path.write_png(&dir.join("path.png"), 900, 600)?;
    println!("wrote {}", dir.display());
    Ok(())
}

/// Scattered fraction of the reflected wave above which the example warns.
const SCATTERED_WARNING: f64 = 0.05;

fn main() -> ExitCode {
    let args = Args::parse();
    // The scheme and its overrides (the example's standard SPH: h/dx 2, C 1).
    let choice = Choice::resolve(
        args.scheme,
        args.kernel,
        (args.h_ratio, args.courant),
        (2.0, 1.0),
    );
    let case = WallReflection2d {
        dx: args.dx,
        angle_deg: args.angle_deg,
        h_ratio: choice.h_ratio,
        courant: choice.courant,
        operators: args.scheme.operators(),
        sigma: args.sigma,
        lattice_angle_deg: args.lattice_angle_deg,
        ..WallReflection2d::default()
    };
    if let Err(e) = case.validate() {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    let start = Instant::now();
    struct Run(WallReflection2d);
    impl KernelVisitor<2> for Run {
        type Output = sph_acoustics::Result<WallReflectionOutcome>;
        fn visit<K: Kernel<f64, 2> + Copy>(self, kernel: K) -> Self::Output {
            self.0.run_with::<f64, _>(kernel)
        }
    }
    let outcome = choice.kernel.with(case.h_ratio, Run(case)).and_then(|r| r);
    let o = match outcome {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let wall_s = start.elapsed().as_secs_f64();
    for warning in &o.warnings {
        eprintln!("warning: {warning}");
    }
    if o.scattered > SCATTERED_WARNING {
        eprintln!(
            "warning: {:.0}% of the reflected wave is scattered off the mirror direction \
             (a lattice not aligned with the wall?): the measured angle and r are unreliable",
            100.0 * o.scattered
        );
    }
    if let Err(e) = write_outputs(&args.out, &case, &o) {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    println!(
        "angle_measured={:.4} angle_incident={:.4} angle_lattice={:.4} angle_exact={} r_measured={:.9} r_exact={} scattered={:.3e} r_free={:.3e} group_speed_ratio={:.4} group_speed_lattice={:.4} travel_decay={:.4} lattice_angle={} dx={} scheme={} kernel={} h_ratio={} courant={:.4} particles={} steps={} wall_s={:.3}",
        o.angle_measured_deg,
        o.angle_incident_deg,
        o.angle_lattice_deg,
        common::number(o.angle_exact_deg),
        o.r_measured,
        o.r_exact,
        o.scattered,
        o.r_free,
        o.group_speed_ratio,
        o.group_speed_lattice,
        o.travel_decay,
        common::number(case.lattice_angle_deg),
        common::number(case.dx),
        choice.name(),
        choice.kernel.name(),
        case.h_ratio,
        case.courant,
        o.particles,
        o.stats.steps,
        wall_s
    );
    ExitCode::SUCCESS
}
