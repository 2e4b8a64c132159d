//! Cost against problem size: time per step, pair interactions per second and time per
//! particle per step for growing N in 1D, 2D and 3D, for each neighbour search.
//!
//! ```text
//! cargo run --release --example scaling                          # serial
//! cargo run --release --features parallel --example scaling -- --out out/scaling-par
//! cargo run --release --example scaling -- --max-n 100000 --dims 2,3
//! # the 2D/3D linearity check, 1e4..1e6, a few minutes:
//! cargo run --release --example scaling -- --no-table1 --dims 2,3 --min-n 10000 --max-n-all-pairs 0
//! # the parallel check (run the serial one just before, on the same machine):
//! RAYON_NUM_THREADS=2 cargo run --release --features parallel --example scaling -- \
//!     --no-table1 --dims 2,3 --min-n 100000 --max-n-all-pairs 0 --out out/scaling-par
//! # stored gradients against gradients evaluated in the rate loops:
//! cargo run --release --example scaling -- --no-table1 --no-steps --rates
//! # every equation on the pair engine, on one 2D scene of 1e5 particles:
//! cargo run --release --example scaling -- --no-table1 --dims 2 --min-n 100000 \
//!     --max-n 100000 --max-n-all-pairs 0 --equations linear,kgc,walls,sponge,damped,media
//! # over MPI (feature `mpi`; docs/distributed.md): strong scaling, then weak scaling
//! cargo build --release --features mpi --example scaling
//! mpirun -n 2 target/release/examples/scaling --no-table1 --dims 3 --min-n 1000000 \
//!     --max-n 1000000 --max-n-all-pairs 0 --equations strict --seconds 3
//! mpirun -n 2 target/release/examples/scaling --no-table1 --dims 3 --per-rank \
//!     --min-n 100000 --max-n 1000000 --max-n-all-pairs 0 --equations strict --seconds 3
//! ```
//!
//! Under `mpirun` every case runs over the ranks, timed with the wall clock of the
//! slowest rank; each line adds `ranks=`, the halo bytes the busiest rank sent a step,
//! its time in the exchanges and `overlap=` (`--overlap`: the interior pairs evaluated
//! while the halo travels), and only rank 0 prints and writes files.
//!
//! Time per step is the best of `--runs` (default 3) timed runs: the thread's CPU time
//! in a serial build (so that other jobs on a shared machine do not count, though their
//! cache and memory traffic still does), wall time with `parallel`. With `parallel` the main
//! thread joins rayon's pool as a worker (`ThreadPoolBuilder::use_current_thread`), as
//! an application driving the solver from its own thread is advised to do.
//!
//! The scene is a lattice of fluid particles (spacing 1 cm; h = 3.25 dx in 1D as in the
//! paper, 1.3 dx in 2D and 3D) carrying a standing wave (`drho = A sin(k x)`), advanced
//! with the default leap-frog and the paper's linearisation (particles move, so the
//! gradients are recomputed every step; the Verlet list is rebuilt when needed and its
//! cost is included). Writes `scaling.csv` and `scaling.png` (log-log) into the output
//! folder and ends with a `key=value` summary line.
//!
//! `--huge-pages` asks Linux to back large allocations with 2 MiB transparent huge pages
//! (through this example's global allocator, [`HugePages`]); it matters where the
//! system's setting is `madvise` (`/sys/kernel/mm/transparent_hugepage/enabled`), the
//! common default. The library allocates through the global allocator like any other
//! code, so an application gets the same effect from a huge-page aware allocator or
//! from the system setting `always`.

mod common;

use clap::Parser;
use common::plot::{Mark, Plot, Series};
use sph_acoustics::{
    permuted, spatial_order, AcousticEquations, AllPairs, CellList, CorrectedAcoustics,
    CubicSpline, Domain, GradientStorage, Integrator, Kernel, LinearAcoustics, Linearisation,
    MediaAcoustics, Medium, MirrorWalls, NeighborList, NeighborSearch, NoSource, Open, PairContext,
    PairEngine, PairList, Particles, Pipe1d, PlaneWave, Region, Role, Simulation,
    SimulationBuilder, Source, Sponge, SpongeLayer, Trim, Wall,
};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Measures the cost per step against N.
#[derive(Debug, Parser)]
#[command(long_about = None)]
struct Args {
    /// Largest number of particles.
    #[arg(long, default_value_t = 1_000_000)]
    max_n: usize,
    /// Largest N for the all-pair search (its builds cost N^2).
    #[arg(long, default_value_t = 20_000)]
    max_n_all_pairs: usize,
    /// Dimensions to run, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    dims: Vec<usize>,
    /// Equations of the whole-step runs, comma separated: `linear` (the paper's),
    /// `kgc` (kernel gradient correction), `walls` (rigid mirror walls on every face of
    /// the lattice), `sponge` (an absorbing layer a tenth of the side deep on every face),
    /// `damped` (linear acoustics with a volume damping, an equation written in this
    /// example as a user would).
    /// Each case's line gives its ns per pair and, after `linear`, the ratio to it.
    #[arg(long, value_delimiter = ',', default_value = "linear")]
    equations: Vec<Equations>,
    /// Target measuring time per case (s), split over `--runs` runs of at least 2 steps.
    #[arg(long, default_value_t = 0.4)]
    seconds: f64,
    /// Timed runs per case; the best time per step counts, so more runs filter out more
    /// of a busy machine's noise.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    runs: u64,
    /// Repeats of each Table 1 run (the best wall time is reported).
    #[arg(long, default_value_t = 7)]
    repeats: usize,
    /// Smallest number of particles of the scaling runs.
    #[arg(long, default_value_t = 1_000)]
    min_n: usize,
    /// Time serial runs with the wall clock too (to compare with a parallel build).
    #[arg(long)]
    wall: bool,
    /// Skip the Table 1 section.
    #[arg(long)]
    no_table1: bool,
    /// Skip the whole-step scaling runs (with `--rates`: only the rate comparison).
    #[arg(long)]
    no_steps: bool,
    /// Also compare the rate loops with stored gradients and with gradients evaluated
    /// on the fly (one gradient update and both rates, and both rates alone), per D
    /// and N, interleaved, best of `--repeats`.
    #[arg(long)]
    rates: bool,
    /// Ask for transparent huge pages (2 MiB) on allocations of 4 MiB and more: the
    /// pair list and the particle arrays of large scenes then need far fewer TLB entries.
    #[arg(long)]
    huge_pages: bool,
    /// Under `mpirun`: the sizes are per rank (N = size x ranks), for weak scaling.
    #[arg(long)]
    per_rank: bool,
    /// Under `mpirun`: evaluate the pairs without a halo particle while the halo
    /// travels (`Distributed::overlap`; results within round-off of one process).
    #[arg(long)]
    overlap: bool,
    /// Output folder for scaling.csv and scaling.png.
    #[arg(long, default_value = "out/scaling")]
    out: PathBuf,
}

/// The equations of a whole-step run (`--equations`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Equations {
    /// The paper's linear acoustics.
    Linear,
    /// Strictly linear acoustics (`Linearisation::Strict`: fixed particles, every
    /// density factor `rho0`), the one-medium scheme `media` extends.
    Strict,
    /// Linear acoustics with the kernel gradient correction.
    Kgc,
    /// Linear acoustics in a box of rigid mirror walls.
    Walls,
    /// Linear acoustics with absorbing layers on every face.
    Sponge,
    /// Linear acoustics with a volume damping, written in this example ([`Damped`]):
    /// an equation from outside the crate, on the same engine.
    Damped,
    /// Two media (`MediaAcoustics`): a slower fluid of the same density in the upper
    /// half along the first axis (each particle's medium looked up by its index).
    Media,
}

impl Equations {
    fn name(self) -> &'static str {
        match self {
            Equations::Linear => "linear",
            Equations::Strict => "strict",
            Equations::Kgc => "kgc",
            Equations::Walls => "walls",
            Equations::Sponge => "sponge",
            Equations::Damped => "damped",
            Equations::Media => "media",
        }
    }
}

/// Linear acoustics with a volume damping `-gamma drho`, `-gamma u`: an equation written
/// outside the crate, as a user would, on the crate's pair engine.
#[derive(Debug, Clone, Copy)]
struct Damped {
    inner: LinearAcoustics<f64>,
    /// Damping rate (1/s).
    gamma: f64,
}

impl<const D: usize> sph_acoustics::PairEquation<f64, D, sph_acoustics::Continuity> for Damped {
    type Values = <LinearAcoustics<f64> as sph_acoustics::PairEquation<
        f64,
        D,
        sph_acoustics::Continuity,
    >>::Values;
    type Sum = f64;
    type Rate = f64;

    fn initialize(&self, particle: &sph_acoustics::ParticleState<f64, D>) -> Self::Values {
        sph_acoustics::PairEquation::<f64, D, sph_acoustics::Continuity>::initialize(
            &self.inner,
            particle,
        )
    }

    fn empty_sum(&self) -> f64 {
        0.0
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &sph_acoustics::Pair<f64, D>,
        a: &Self::Values,
        b: &Self::Values,
        sum_i: &mut f64,
        sum_j: &mut f64,
    ) {
        sph_acoustics::PairEquation::<f64, D, sph_acoustics::Continuity>::pair(
            &self.inner,
            pair,
            a,
            b,
            sum_i,
            sum_j,
        )
    }

    fn finish(&self, particle: &sph_acoustics::ParticleState<f64, D>, sum: f64) -> f64 {
        sph_acoustics::PairEquation::<f64, D, sph_acoustics::Continuity>::finish(
            &self.inner,
            particle,
            sum,
        ) - self.gamma * particle.drho
    }
}

impl<const D: usize> sph_acoustics::PairEquation<f64, D, sph_acoustics::Momentum> for Damped {
    type Values = <LinearAcoustics<f64> as sph_acoustics::PairEquation<
        f64,
        D,
        sph_acoustics::Momentum,
    >>::Values;
    type Sum = [f64; D];
    type Rate = [f64; D];

    fn initialize(&self, particle: &sph_acoustics::ParticleState<f64, D>) -> Self::Values {
        sph_acoustics::PairEquation::<f64, D, sph_acoustics::Momentum>::initialize(
            &self.inner,
            particle,
        )
    }

    fn empty_sum(&self) -> [f64; D] {
        [0.0; D]
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &sph_acoustics::Pair<f64, D>,
        a: &Self::Values,
        b: &Self::Values,
        sum_i: &mut [f64; D],
        sum_j: &mut [f64; D],
    ) {
        sph_acoustics::PairEquation::<f64, D, sph_acoustics::Momentum>::pair(
            &self.inner,
            pair,
            a,
            b,
            sum_i,
            sum_j,
        )
    }

    fn finish(&self, particle: &sph_acoustics::ParticleState<f64, D>, sum: [f64; D]) -> [f64; D] {
        let rate = sph_acoustics::PairEquation::<f64, D, sph_acoustics::Momentum>::finish(
            &self.inner,
            particle,
            sum,
        );
        core::array::from_fn(|k| rate[k] - self.gamma * particle.u[k])
    }
}

impl<const D: usize> AcousticEquations<f64, D> for Damped {
    fn pressure(&self, drho: f64) -> f64 {
        AcousticEquations::<f64, D>::pressure(&self.inner, drho)
    }
}

/// The example's global allocator: the system allocator, except that allocations of at
/// least [`HugePages::MIN_BYTES`] are aligned to 2 MiB (always, so that `dealloc` can
/// tell their layout from their size alone) and, once [`HugePages::enable`] was called,
/// advised as huge-page candidates (`madvise(MADV_HUGEPAGE)`, Linux only) before their
/// first use.
struct HugePages;

/// Set by `--huge-pages`.
static HUGE_PAGES: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

impl HugePages {
    /// The smallest allocation given 2 MiB alignment (and, when enabled, the advice).
    const MIN_BYTES: usize = 4 << 20;
    /// A transparent huge page on x86-64.
    const ALIGN: usize = 2 << 20;

    fn enable() {
        HUGE_PAGES.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    fn layout(layout: std::alloc::Layout) -> std::alloc::Layout {
        if layout.size() >= Self::MIN_BYTES {
            // Fails only for sizes within 2 MiB of `isize::MAX`; those keep their own
            // layout, in `alloc` and `dealloc` alike.
            std::alloc::Layout::from_size_align(layout.size(), layout.align().max(Self::ALIGN))
                .unwrap_or(layout)
        } else {
            layout
        }
    }
}

// SAFETY: every call is forwarded to `System` with a layout of the same size and an
// alignment at least the requested one, chosen from the size alone, so `dealloc` and
// `realloc` see the layout `alloc` used.
unsafe impl std::alloc::GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let layout = Self::layout(layout);
        // SAFETY: forwarded; `layout` has a non-zero size as the caller's.
        let p = unsafe { std::alloc::System.alloc(layout) };
        #[cfg(target_os = "linux")]
        if !p.is_null()
            && layout.size() >= Self::MIN_BYTES
            && HUGE_PAGES.load(std::sync::atomic::Ordering::Relaxed)
        {
            // SAFETY: `p` starts a mapping of `layout.size()` bytes that this process
            // owns; the advice only changes how the kernel backs it (and a failure, as
            // where huge pages are off, leaves it as it was).
            unsafe { libc::madvise(p.cast(), layout.size(), libc::MADV_HUGEPAGE) };
        }
        p
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: forwarded, with the layout `alloc` used for this size.
        unsafe { std::alloc::System.dealloc(p, Self::layout(layout)) }
    }
}

#[global_allocator]
static ALLOCATOR: HugePages = HugePages;

/// One measured case.
struct Row {
    dim: usize,
    search: &'static str,
    equations: Equations,
    n: usize,
    pairs: usize,
    steps: u64,
    build_s: f64,
    step_s: f64,
    interactions_per_s: f64,
    ns_per_particle_step: f64,
    /// Time per step over the pairs of the half list (the same pairs for every
    /// equation of a scene).
    ns_per_pair: f64,
    /// The ranks it ran on (1 for one process).
    ranks: usize,
    /// Halo bytes the busiest rank sent per step (0 for one process).
    halo_bytes_per_step: f64,
    /// The slowest rank's wall time in halo exchanges per step (s), over all timed runs.
    halo_s_per_step: f64,
    /// Whether the interior pairs were evaluated while the halo travelled.
    overlap: bool,
}

/// A lattice of about `n` particles in `D` dimensions with a standing wave.
fn lattice<const D: usize>(n: usize, dx: f64) -> Particles<f64, D> {
    let side = (n as f64).powf(1.0 / D as f64).round().max(1.0) as usize;
    let total = side.pow(D as u32);
    let length = side as f64 * dx;
    let x: Vec<[f64; D]> = (0..total)
        .map(|m| core::array::from_fn(|k| ((m / side.pow(k as u32)) % side) as f64 * dx))
        .collect();
    let k = 2.0 * std::f64::consts::PI / length;
    let drho = x.iter().map(|x| 1e-4 * (k * x[0]).sin() + 5e-5).collect();
    Particles::new(
        x,
        vec![[0.0; D]; total],
        drho,
        vec![dx.powi(D as i32); total],
        vec![Role::Fluid; total],
    )
    .expect("a valid lattice")
}

/// Measures `kind` on the lattice of about `n` particles (spacing 1 cm): the walls sit
/// half a spacing outside the lattice's faces, the sponge layers start a tenth of the
/// side inside them.
fn measure<const D: usize, N>(
    search: N,
    name: &'static str,
    kind: Equations,
    n: usize,
    timing: &Timing,
) -> Row
where
    N: NeighborSearch<f64, D>,
{
    let dx = 0.01;
    let side = lattice::<D>(n, dx)
        .x()
        .iter()
        .fold(0.0_f64, |m, x| m.max(x[0]))
        + dx;
    let linear = LinearAcoustics::new(1.0, 340.0).expect("valid equations");
    // Planes at `low` and `high` along every axis, with their normals into the lattice.
    let faces = |low: f64, high: f64| -> Vec<([f64; D], [f64; D])> {
        (0..D)
            .flat_map(|k| {
                let unit: [f64; D] = core::array::from_fn(|c| if c == k { 1.0 } else { 0.0 });
                [
                    (unit.map(|c| c * low), unit),
                    (unit.map(|c| c * high), unit.map(|c| -c)),
                ]
            })
            .collect()
    };
    match kind {
        Equations::Linear => measure_with::<D, _, _>(search, name, kind, n, timing, linear),
        Equations::Strict => {
            let strict = linear.with_linearisation(Linearisation::Strict);
            measure_with::<D, _, _>(search, name, kind, n, timing, strict)
        }
        Equations::Kgc => {
            let kgc = CorrectedAcoustics::new(1.0, 340.0).expect("valid equations");
            measure_with::<D, _, _>(search, name, kind, n, timing, kgc)
        }
        Equations::Walls => {
            let walls = faces(-0.5 * dx, side - 0.5 * dx)
                .into_iter()
                .map(|(point, normal)| Wall::rigid(point, normal).expect("a valid wall"))
                .collect();
            let walls = MirrorWalls::new(linear, walls);
            measure_with::<D, _, _>(search, name, kind, n, timing, walls)
        }
        Equations::Sponge => {
            let depth = 0.1 * side;
            let layers = faces(depth, side - depth)
                .into_iter()
                .map(|(point, normal)| {
                    let inward = normal.map(|c| -c);
                    SpongeLayer::with_round_trip(point, inward, depth, 340.0, 1e-3)
                        .expect("a valid layer")
                })
                .collect();
            let sponge = Sponge::new(linear, layers);
            measure_with::<D, _, _>(search, name, kind, n, timing, sponge)
        }
        Equations::Damped => {
            let damped = Damped {
                inner: linear,
                gamma: 10.0,
            };
            measure_with::<D, _, _>(search, name, kind, n, timing, damped)
        }
        Equations::Media => {
            let background = Medium::new(1.0, 340.0).expect("a valid medium");
            let slower = Medium::new(1.0, 300.0).expect("a valid medium");
            let mut point = [0.0; D];
            point[0] = 0.5 * side;
            let mut normal = [0.0; D];
            normal[0] = 1.0;
            let media = MediaAcoustics::new(background)
                .with_region(
                    Region::half_space(point, normal).expect("a valid region"),
                    slower,
                )
                .expect("two media");
            measure_with::<D, _, _>(search, name, kind, n, timing, media)
        }
    }
}

/// How the whole-step cases are timed: `seconds` of measuring over `runs` runs, on
/// `ranks`.
struct Timing<'a> {
    seconds: f64,
    runs: u64,
    ranks: &'a common::ranks::Ranks,
    /// `--overlap` (read by the distributed runs only).
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    overlap: bool,
}

fn measure_with<const D: usize, N, E>(
    search: N,
    name: &'static str,
    kind: Equations,
    n: usize,
    timing: &Timing,
    equations: E,
) -> Row
where
    N: NeighborSearch<f64, D>,
    E: AcousticEquations<f64, D>,
{
    let dx = 0.01;
    let h = if D == 1 { 3.25 * dx } else { 1.3 * dx };
    let c0 = 340.0;
    let dt = 0.05 * h / c0;
    let particles = lattice::<D>(n, dx);
    let start = Instant::now();
    let builder = SimulationBuilder::new(particles, equations, NoSource, h, dt).search(search);
    #[cfg(feature = "mpi")]
    if let Some(comm) = timing.ranks.comm() {
        let domain = sph_acoustics::distributed::Distributed::new(comm).overlap(timing.overlap);
        let sim = builder.domain(domain).build().expect("a valid scene");
        let build_s = timing.ranks.max(start.elapsed().as_secs_f64());
        return time_steps(sim, name, kind, build_s, dt, timing);
    }
    let sim = builder.build().expect("a valid scene");
    let build_s = start.elapsed().as_secs_f64();
    time_steps(sim, name, kind, build_s, dt, timing)
}

/// Times whole steps of `sim` (its build took `build_s`): the best of `timing.runs`
/// runs. Over several ranks the wall time of the slowest rank counts, and the pairs are
/// those of every rank's list (a pair across two slabs on both).
fn time_steps<const D: usize, K, N, E, I, S, B>(
    mut sim: Simulation<f64, D, K, N, E, I, S, B>,
    name: &'static str,
    kind: Equations,
    build_s: f64,
    dt: f64,
    timing: &Timing,
) -> Row
where
    K: Kernel<f64, D>,
    N: NeighborSearch<f64, D>,
    E: AcousticEquations<f64, D>,
    I: Integrator<f64, D>,
    S: Source<f64, D>,
    B: Domain<f64, D>,
{
    let ranks = timing.ranks;
    let distributed = ranks.size() > 1;
    // Warm-up: the first step also evaluates the initial velocity rate.
    let warm = sim.run(sim.t() + 2.0 * dt).expect("a stable run");
    let n = warm.particles;
    let probe = Instant::now();
    sim.run(sim.t() + dt).expect("a stable run");
    let one = ranks.max(probe.elapsed().as_secs_f64().max(1e-9));
    // `runs` timed runs of about `seconds / runs` each (2 to 700 steps); the best time
    // per step counts (thread CPU time in a serial build, wall time with `parallel` or
    // over several ranks; see `Clock`).
    let steps = ((timing.seconds / one / timing.runs as f64).ceil() as u64).clamp(2, 700);
    let mut step_s = f64::INFINITY;
    let mut interactions_per_step = 0.0;
    let mut total_steps = 0;
    let traffic_before = sim.traffic();
    for _ in 0..timing.runs {
        let clock = Clock::now(distributed);
        let stats = sim.run(sim.t() + steps as f64 * dt).expect("a stable run");
        let t = ranks.max(clock.seconds()) / stats.steps as f64;
        step_s = step_s.min(t);
        interactions_per_step = stats.interactions as f64 / stats.steps as f64;
        total_steps += stats.steps;
    }
    let traffic = sim.traffic();
    let bytes_per_step =
        ranks.max((traffic.bytes_sent() - traffic_before.bytes_sent()) as f64 / total_steps as f64);
    let halo_s_per_step =
        ranks.max((traffic.seconds - traffic_before.seconds) / total_steps as f64);
    let local_pairs = sim.pairs().pair_count() + sim.halo_pairs().map_or(0, |p| p.pair_count());
    let pairs = ranks.sum(local_pairs as f64) as usize;
    Row {
        dim: D,
        search: name,
        equations: kind,
        n,
        pairs,
        ns_per_pair: step_s / pairs.max(1) as f64 * 1e9,
        steps: total_steps,
        build_s,
        step_s,
        interactions_per_s: interactions_per_step / step_s,
        ns_per_particle_step: step_s / n as f64 * 1e9,
        ranks: ranks.size(),
        halo_bytes_per_step: bytes_per_step,
        halo_s_per_step,
        overlap: sim.halo_pairs().is_some(),
    }
}

fn sizes(min_n: usize, max_n: usize) -> Vec<usize> {
    [1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000]
        .into_iter()
        .filter(|&n| n >= min_n && n <= max_n)
        .collect()
}

/// Set by `--wall`.
static WALL_CLOCK: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Serial builds time with the thread's CPU time (preemption by other jobs on the
/// shared machine is not counted; their cache and memory traffic still is), parallel
/// builds with the wall clock.
enum Clock {
    Cpu(cpu_time::ThreadTime),
    Wall(Instant),
}

impl Clock {
    /// `wall`: time with the wall clock whatever the build (runs over several ranks,
    /// whose waits for each other count).
    fn now(wall: bool) -> Self {
        if wall
            || cfg!(feature = "parallel")
            || WALL_CLOCK.load(std::sync::atomic::Ordering::Relaxed)
        {
            Clock::Wall(Instant::now())
        } else {
            Clock::Cpu(cpu_time::ThreadTime::now())
        }
    }

    fn seconds(&self) -> f64 {
        match self {
            Clock::Cpu(t) => t.elapsed().as_secs_f64(),
            Clock::Wall(t) => t.elapsed().as_secs_f64(),
        }
    }
}

/// One line of the rate comparison: ns per pair of one gradient update plus both rates
/// (moving particles) and of both rates alone (particles at rest), with stored
/// gradients and with gradients evaluated in the rate loops.
fn compare_rates<const D: usize>(n: usize, repeats: usize) {
    let dx = 0.01;
    let h = if D == 1 { 3.25 * dx } else { 1.3 * dx };
    let mut particles = lattice::<D>(n, dx);
    {
        // Some velocity, so that the density rate is not trivially zero.
        let f = particles.fields_mut();
        for (m, u) in f.u.iter_mut().enumerate() {
            u[0] = 1e-3 * ((m % 17) as f64 - 8.0);
        }
    }
    let eq = LinearAcoustics::new(1.0, 340.0).expect("valid equations");
    let mut full = NeighborList::new();
    CellList::new().find(particles.x(), 2.0 * h * 1.05, &mut full);
    let lists: Vec<PairList<f64, D>> = [GradientStorage::Stored, GradientStorage::OnTheFly]
        .into_iter()
        .map(|storage| {
            let mut pairs = PairList::with_storage(storage);
            pairs.build(&full, particles.role());
            pairs
        })
        .collect();
    let len = particles.len();
    let mut engine = PairEngine::new();
    let mut drho_rate = vec![0.0; len];
    let mut u_rate = vec![[0.0; D]; len];
    let reps = ((2e7 / (lists[0].pair_count() as f64 + 1.0)).ceil() as usize).clamp(1, 200);
    let mut best = [[f64::INFINITY; 2]; 2];
    let mut check = [0.0; 2];
    for _ in 0..repeats.max(1) {
        for (v, pairs) in lists.iter().enumerate() {
            let mut pairs = pairs.clone();
            for (moving, best) in best[v].iter_mut().enumerate() {
                let moving = moving == 0;
                pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
                let start = Clock::now(false);
                for _ in 0..reps {
                    if moving {
                        pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
                    }
                    let context = PairContext {
                        kernel: &CubicSpline,
                        h,
                        neighbors: &full,
                        pairs: &pairs,
                    };
                    engine.velocity_rate(&eq, &context, &particles, &mut u_rate);
                    engine.density_rate(&eq, &context, &particles, &mut drho_rate);
                }
                let t = start.seconds() / reps as f64;
                *best = best.min(t);
                check[v] = drho_rate.iter().map(|r: &f64| r.abs()).sum::<f64>()
                    + u_rate.iter().flatten().map(|r: &f64| r.abs()).sum::<f64>();
            }
        }
    }
    let per_pair = |t: f64| t / lists[0].pair_count().max(1) as f64 * 1e9;
    println!(
        "rates D={D} N={len:>8} pairs={:>9} stored_bytes={:>10} moving_stored_ns_per_pair={:.3} \
         moving_fly_ns_per_pair={:.3} static_stored_ns_per_pair={:.3} static_fly_ns_per_pair={:.3} \
         same_rates={}",
        lists[0].pair_count(),
        lists[0].factors().len() * 8,
        per_pair(best[0][0]),
        per_pair(best[1][0]),
        per_pair(best[0][1]),
        per_pair(best[1][1]),
        check[0] == check[1],
    );
}

/// ns per pair of one gradient update and both rates (`GradientStorage::Auto`) for
/// `particles`, best of `repeats`.
fn time_rates<const D: usize>(
    particles: &Particles<f64, D>,
    h: f64,
    repeats: usize,
) -> (f64, usize) {
    let eq = LinearAcoustics::new(1.0, 340.0).expect("valid equations");
    let mut full = NeighborList::new();
    CellList::new().find(particles.x(), 2.0 * h * 1.05, &mut full);
    let mut pairs = PairList::new();
    pairs.build(&full, particles.role());
    let len = particles.len();
    let mut engine = PairEngine::new();
    let mut drho_rate = vec![0.0; len];
    let mut u_rate = vec![[0.0; D]; len];
    let reps = ((2e7 / (pairs.pair_count() as f64 + 1.0)).ceil() as usize).clamp(1, 200);
    let mut best = f64::INFINITY;
    for _ in 0..repeats.max(1) {
        let start = Clock::now(false);
        for _ in 0..reps {
            pairs.update_gradients(&CubicSpline, h, &Open, particles.x());
            let context = PairContext {
                kernel: &CubicSpline,
                h,
                neighbors: &full,
                pairs: &pairs,
            };
            engine.velocity_rate(&eq, &context, particles, &mut u_rate);
            engine.density_rate(&eq, &context, particles, &mut drho_rate);
        }
        best = best.min(start.seconds() / reps as f64);
    }
    (
        best / pairs.pair_count().max(1) as f64 * 1e9,
        pairs.pair_count(),
    )
}

/// The lattice in a random order, then in `spatial_order` (cells of h / 2), then in
/// lattice order: ns per pair of one gradient update and both rates.
fn compare_order<const D: usize>(n: usize, repeats: usize) {
    let dx = 0.01;
    let h = if D == 1 { 3.25 * dx } else { 1.3 * dx };
    let lattice = lattice::<D>(n, dx);
    let len = lattice.len();
    // A deterministic shuffle.
    let mut order: Vec<usize> = (0..len).collect();
    let mut state = 17u64;
    for i in (1..len).rev() {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        order.swap(i, (state >> 33) as usize % (i + 1));
    }
    let reorder = |p: &Particles<f64, D>, order: &[usize]| {
        Particles::new(
            permuted(p.x(), order),
            permuted(p.u(), order),
            permuted(p.drho(), order),
            permuted(p.mass(), order),
            permuted(p.role(), order),
        )
        .expect("a valid permutation")
    };
    let shuffled = reorder(&lattice, &order);
    let (t_shuffled, pairs) = time_rates(&shuffled, h, repeats);
    // Cells of about the particle spacing: measured faster than cells of the search
    // radius (2D, 1e5: 5.5 against 7.4 ns per pair), as rows then follow the lattice.
    let cell_order = spatial_order(shuffled.x(), 0.5 * h).expect("a valid cell");
    let ordered = reorder(&shuffled, &cell_order);
    let (t_ordered, _) = time_rates(&ordered, h, repeats);
    let (t_lattice, _) = time_rates(&lattice, h, repeats);
    println!(
        "order D={D} N={len:>8} pairs={pairs:>9} shuffled_ns_per_pair={t_shuffled:.3} \
         spatial_order_ns_per_pair={t_ordered:.3} lattice_order_ns_per_pair={t_lattice:.3}"
    );
}

fn run_rates<const D: usize>(args: &Args) {
    for n in sizes(args.min_n, args.max_n) {
        compare_rates::<D>(n, args.repeats);
        compare_order::<D>(n, args.repeats);
    }
}

fn run_dim<const D: usize>(args: &Args, ranks: &common::ranks::Ranks, rows: &mut Vec<Row>) {
    let timing = Timing {
        seconds: args.seconds,
        runs: args.runs,
        ranks,
        overlap: args.overlap,
    };
    let scale = if args.per_rank { ranks.size() } else { 1 };
    for n in sizes(args.min_n, args.max_n).into_iter().map(|n| n * scale) {
        // Every equation on the same scene, one after the other, so that their ratios
        // come from one process on one machine state.
        let mut linear_ns = None;
        for &kind in &args.equations {
            let row = measure::<D, _>(CellList::new(), "cell", kind, n, &timing);
            if kind == Equations::Linear {
                linear_ns = Some(row.ns_per_pair);
            }
            if ranks.is_root() {
                report(&row, linear_ns);
            }
            rows.push(row);
            if n <= args.max_n_all_pairs {
                let row = measure::<D, _>(AllPairs, "all", kind, n, &timing);
                if ranks.is_root() {
                    report(&row, None);
                }
                rows.push(row);
            }
        }
    }
}

fn report(r: &Row, linear_ns_per_pair: Option<f64>) {
    let ratio = match linear_ns_per_pair {
        Some(linear) if r.equations != Equations::Linear => {
            format!(" ratio_to_linear={:.3}", r.ns_per_pair / linear)
        }
        _ => String::new(),
    };
    let halo = if r.ranks > 1 {
        format!(
            " ranks={} halo_bytes_per_step={} halo_s_per_step={:.3e} overlap={}",
            r.ranks,
            common::sci(r.halo_bytes_per_step),
            r.halo_s_per_step,
            r.overlap
        )
    } else {
        String::new()
    };
    println!(
        "D={} search={:<4} equations={:<6} N={:>8} pairs={:>9} steps={:>5} build_s={:.4} \
         step_s={:.3e} interactions_per_s={:.3e} ns_per_particle_step={:.2} ns_per_pair={:.3}{ratio}{halo}",
        r.dim,
        r.search,
        r.equations.name(),
        r.n,
        r.pairs,
        r.steps,
        r.build_s,
        r.step_s,
        r.interactions_per_s,
        r.ns_per_particle_step,
        r.ns_per_pair,
    );
}

fn write_outputs(
    args: &Args,
    rows: &[Row],
    threads: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let dir = common::out_dir(&args.out)?;
    let csv = dir.join("scaling.csv");
    common::write_csv(
        &csv,
        &[
            "dim",
            "search_cell1_all0",
            "threads",
            "n",
            "pairs",
            "steps",
            "build_s",
            "step_s",
            "interactions_per_s",
            "ns_per_particle_step",
        ],
        rows.iter().map(|r| {
            vec![
                r.dim as f64,
                if r.search == "cell" { 1.0 } else { 0.0 },
                threads as f64,
                r.n as f64,
                r.pairs as f64,
                r.steps as f64,
                r.build_s,
                r.step_s,
                r.interactions_per_s,
                r.ns_per_particle_step,
            ]
        }),
    )?;
    let mut plot = Plot::new(
        format!("Time per particle per step ({threads} thread(s))"),
        "particles N",
        "time per particle per step (ns)",
    )
    .log_log();
    for dim in [1, 2, 3] {
        for search in ["cell", "all"] {
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.dim == dim && r.search == search)
                .map(|r| (r.n as f64, r.ns_per_particle_step))
                .collect();
            if !points.is_empty() {
                let label = format!(
                    "{dim}D, {}",
                    if search == "cell" {
                        "cell list"
                    } else {
                        "all pairs"
                    }
                );
                let mark = if search == "cell" {
                    Mark::LinePoints
                } else {
                    Mark::Dashed
                };
                plot = plot.with(Series::new(label, points, mark));
            }
        }
    }
    let png = dir.join("scaling.png");
    plot.write_png(&png, 1000, 650)?;
    println!("wrote {} and {}", csv.display(), png.display());
    Ok(())
}

/// Largest over smallest time per particle per step for the cell list between 1e4 and
/// 1e6 particles in dimension `dim` (NaN when fewer than two sizes ran).
fn spread(rows: &[Row], dim: usize) -> Option<f64> {
    let t: Vec<f64> = rows
        .iter()
        .filter(|r| r.dim == dim && r.search == "cell" && r.n >= 9_000)
        .map(|r| r.ns_per_particle_step)
        .collect();
    if t.len() < 2 {
        return None;
    }
    let max = t.iter().cloned().fold(f64::MIN, f64::max);
    let min = t.iter().cloned().fold(f64::MAX, f64::min);
    Some(max / min)
}

/// Best wall time (s) over `repeats` builds and runs of `pipe`, with its eps_wave.
fn time_pipe<N>(
    pipe: &Pipe1d,
    search: impl Fn() -> N,
    trim: bool,
    repeats: usize,
) -> (f64, f64, usize)
where
    N: NeighborSearch<f64, 1>,
{
    let mut best = f64::INFINITY;
    let mut eps = f64::NAN;
    let mut particles = 0;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let equations = LinearAcoustics::new(pipe.rho0, pipe.c0)
            .expect("valid equations")
            .with_linearisation(pipe.linearisation);
        let source = PlaneWave::new(pipe.amplitude, pipe.omega, pipe.c0, pipe.rho0, [1.0])
            .expect("a valid source");
        let trim_rule = if trim {
            Trim::wave(pipe.c0, pipe.t_end, pipe.h())
        } else {
            Trim::none()
        };
        let mut sim = SimulationBuilder::new(
            pipe.particles().expect("valid pipe"),
            equations,
            source,
            pipe.h(),
            pipe.dt(),
        )
        .search(search())
        .trim(trim_rule)
        .build()
        .expect("a valid pipe");
        sim.run(pipe.t_end).expect("a stable run");
        best = best.min(start.elapsed().as_secs_f64());
        particles = sim.particles().len();
        let exact = pipe.solution::<f64>();
        let front = exact.front(sim.t());
        let p = sim.particles();
        let samples = (0..p.len())
            .filter(|&i| p.role()[i] == Role::Fluid)
            .map(|i| {
                let x = p.x()[i][0];
                (x <= front, sim.pressure(i), exact.pressure(x, sim.t()))
            });
        eps = sph_acoustics::ErrorNorms::from_samples(samples, pipe.amplitude).eps_wave;
    }
    (best, eps, particles)
}

/// The paper's base case with every search, full and trimmed, and the cheapest
/// configuration that reaches its error; prints one line each.
fn table1(repeats: usize) {
    let paper = Pipe1d::table1();
    // The cheapest leap-frog configuration reaching eps_wave <= 1.6e-4 in the
    // error-against-run-time study (examples/paper.rs, docs/validation.md).
    let cheapest = Pipe1d {
        dx: 0.112,
        h_ratio: 2.0,
        courant: 1.9,
        ..Pipe1d::table1()
    };
    for (case, pipe) in [("table1", &paper), ("cheapest", &cheapest)] {
        for trim in [false, true] {
            let (t, eps, n) = time_pipe(pipe, || AllPairs, trim, repeats);
            println!("{case} search=all  trimmed={trim:<5} particles={n:>5} eps_wave={eps:.4e} best_wall_s={t:.4}");
            let (t, eps, n) = time_pipe(pipe, CellList::new, trim, repeats);
            println!("{case} search=cell trimmed={trim:<5} particles={n:>5} eps_wave={eps:.4e} best_wall_s={t:.4}");
        }
    }
}

/// Refuses flags outside what a measurement can use, before anything runs.
fn check_args(args: &Args) -> Result<(), String> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 600.0) {
        return Err(format!(
            "--seconds must be in (0, 600] s, not {:e}",
            args.seconds
        ));
    }
    if !(1..=100).contains(&args.runs) {
        return Err(format!("--runs must be 1 to 100, not {}", args.runs));
    }
    if !(1..=1000).contains(&args.repeats) {
        return Err(format!("--repeats must be 1 to 1000, not {}", args.repeats));
    }
    if let Some(dim) = args.dims.iter().find(|d| !(1..=3).contains(*d)) {
        return Err(format!("--dims: dimension {dim} is not 1, 2 or 3"));
    }
    if args.min_n > args.max_n {
        return Err(format!(
            "--min-n {} is above --max-n {}: no size to run",
            args.min_n, args.max_n
        ));
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    if let Err(e) = check_args(&args) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    let ranks = match common::ranks::Ranks::start() {
        Ok(ranks) => ranks,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let distributed = ranks.size() > 1;
    if args.huge_pages {
        HugePages::enable();
    }
    WALL_CLOCK.store(args.wall, std::sync::atomic::Ordering::Relaxed);
    if cfg!(feature = "parallel") {
        // The main thread, which drives the simulation, becomes one of rayon's workers:
        // each parallel region then starts and ends without handing work to a sleeping
        // thread and back (on the project's machine that handover cost 15-60 us a
        // region, 10 % of a 2D step at 1e5 particles). `RAYON_NUM_THREADS` still counts.
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .use_current_thread()
            .build_global()
        {
            eprintln!("scaling: the thread pool was set up already ({e}); using it");
        }
    }
    let start = Instant::now();
    // Table 1 and the rate comparison are one-process measurements.
    if !args.no_table1 && !distributed {
        table1(args.repeats);
    }
    let threads = if cfg!(feature = "parallel") {
        std::env::var("RAYON_NUM_THREADS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    } else {
        1
    };
    if args.rates && !distributed {
        for &dim in &args.dims {
            match dim {
                1 => run_rates::<1>(&args),
                2 => run_rates::<2>(&args),
                3 => run_rates::<3>(&args),
                _ => {}
            }
        }
    }
    let mut rows = Vec::new();
    for &dim in &args.dims {
        if args.no_steps {
            break;
        }
        match dim {
            1 => run_dim::<1>(&args, &ranks, &mut rows),
            2 => run_dim::<2>(&args, &ranks, &mut rows),
            3 => run_dim::<3>(&args, &ranks, &mut rows),
            other => {
                eprintln!("error: dimension {other} is not 1, 2 or 3");
                return ExitCode::from(2);
            }
        }
    }
    if !ranks.is_root() {
        return ExitCode::SUCCESS;
    }
    if let Err(e) = write_outputs(&args, &rows, threads) {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    let best_1d = rows
        .iter()
        .filter(|r| r.dim == 1)
        .map(|r| r.interactions_per_s)
        .fold(0.0, f64::max);
    // The last case run (the largest N of the last dimension and equations).
    let last = rows
        .iter()
        .rev()
        .find(|r| r.search == "cell")
        .or(rows.last());
    let last_case = |value: fn(&Row) -> String| last.map_or_else(|| "none".to_string(), value);
    let spread_text =
        |dim| spread(&rows, dim).map_or_else(|| "none".to_string(), |s| format!("{s:.3}"));
    println!(
        "{}",
        common::summary_line(&[
            ("threads", threads.to_string()),
            ("ranks", ranks.size().to_string()),
            ("equations", last_case(|r| r.equations.name().to_string())),
            (
                "ns_per_pair",
                last_case(|r| format!("{:.3}", r.ns_per_pair))
            ),
            ("build_s", last_case(|r| format!("{:.4}", r.build_s))),
            ("step_s", last_case(|r| format!("{:.3e}", r.step_s))),
            (
                "halo_bytes_per_step",
                last_case(|r| common::sci(r.halo_bytes_per_step))
            ),
            ("huge_pages", args.huge_pages.to_string()),
            ("runs", args.runs.to_string()),
            ("cases", rows.len().to_string()),
            ("best_1d_interactions_per_s", common::sci(best_1d)),
            ("spread_2d", spread_text(2)),
            ("spread_3d", spread_text(3)),
            ("wall_s", format!("{:.2}", start.elapsed().as_secs_f64())),
        ])
    );
    ExitCode::SUCCESS
}
