//! The sweep runner of the `paper` example: one [`Case`] is one run of the paper's pipe;
//! [`Runner::run`] runs a list of them in parallel (rayon), shows a progress bar
//! (indicatif), caches outcomes so that figures sharing a case run it once, and keeps
//! going when a case fails: the failure is printed with its error and kept in the
//! outcome, never dropped.

use crate::common::schemes::{self, CorrectionName, KernelName, SchemeVisitor};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use sph_acoustics::{AcousticEquations, AllPairs, Integrator, Kernel, Pipe1d};
use std::collections::HashMap;
use std::fmt;
use std::sync::Mutex;
use std::time::Instant;

/// The time integrators the crate offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, clap::ValueEnum)]
pub enum Scheme {
    /// Symplectic kick-drift-kick leap-frog.
    LeapFrog,
    /// Liu & Liu predictor-corrector leap-frog.
    PredictorCorrector,
}

impl Scheme {
    /// Short name for legends and CSV files.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::LeapFrog => "leap-frog",
            Scheme::PredictorCorrector => "predictor-corrector",
        }
    }

    /// Numeric code for CSV files (0 leap-frog, 1 predictor-corrector).
    pub fn code(self) -> f64 {
        match self {
            Scheme::LeapFrog => 0.0,
            Scheme::PredictorCorrector => 1.0,
        }
    }
}

/// Which clock measures the cost of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Clock {
    /// CPU time of the thread that ran the case (insensitive to other jobs on the
    /// machine; equals the wall time of a serial run on an idle core).
    Cpu,
    /// Wall-clock time of the case.
    Wall,
}

/// One run of the paper's pipe: the parameters the figures vary, Table 1 for the rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// Particle spacing (m).
    pub dx: f64,
    /// h / dx.
    pub h_ratio: f64,
    /// Courant number c0 dt / h.
    pub courant: f64,
    /// Angular frequency (rad/s).
    pub omega: f64,
    /// Pressure amplitude (Pa).
    pub amplitude: f64,
    /// End time (s).
    pub t_end: f64,
    /// Time integrator.
    pub scheme: Scheme,
    /// Smoothing kernel.
    pub kernel: KernelName,
    /// Correction of the SPH operators.
    pub correction: CorrectionName,
}

type Key = (
    u64,
    u64,
    u64,
    u64,
    u64,
    u64,
    Scheme,
    KernelName,
    CorrectionName,
);

impl Case {
    /// Table 1 of the paper with the leap-frog.
    pub fn table1() -> Self {
        let p = Pipe1d::table1();
        Self {
            dx: p.dx,
            h_ratio: p.h_ratio,
            courant: p.courant,
            omega: p.omega,
            amplitude: p.amplitude,
            t_end: p.t_end,
            scheme: Scheme::LeapFrog,
            kernel: KernelName::Cubic,
            correction: CorrectionName::None,
        }
    }

    /// The scene of this case: the paper's whole pipe (no trimming), so that run times
    /// compare with the paper's cost study.
    pub fn pipe(&self) -> Pipe1d {
        Pipe1d {
            trim: false,
            dx: self.dx,
            h_ratio: self.h_ratio,
            courant: self.courant,
            omega: self.omega,
            amplitude: self.amplitude,
            t_end: self.t_end,
            ..Pipe1d::table1()
        }
    }

    fn key(&self) -> Key {
        (
            self.dx.to_bits(),
            self.h_ratio.to_bits(),
            self.courant.to_bits(),
            self.omega.to_bits(),
            self.amplitude.to_bits(),
            self.t_end.to_bits(),
            self.scheme,
            self.kernel,
            self.correction,
        )
    }

    /// Relative cost estimate (steps times particles), to start long cases first.
    fn cost_estimate(&self) -> f64 {
        1.0 / (self.courant * self.h_ratio * self.dx * self.dx) * self.t_end
    }

    /// The `pipe_1d` command line that reruns this case alone.
    pub fn command(&self) -> String {
        format!(
            "cargo run --release --example pipe_1d -- --dx {} --h-ratio {} --courant {} \
             --omega {} --amplitude {} --t-end {} --integrator {} --kernel {} --correction {}",
            self.dx,
            self.h_ratio,
            self.courant,
            self.omega,
            self.amplitude,
            self.t_end,
            self.scheme.name(),
            self.kernel.name(),
            self.correction.name()
        )
    }
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {} {} dx={} h/dx={} C={} w={} pA={} t={}",
            self.scheme.name(),
            self.kernel.name(),
            self.correction.name(),
            self.dx,
            self.h_ratio,
            self.courant,
            self.omega,
            self.amplitude,
            self.t_end
        )
    }
}

/// What one successful case measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Eq (15) over the reached region.
    pub eps_wave: f64,
    /// Eq (15) over the whole propagation region.
    pub eps_domain: f64,
    /// RMS error over the reached region, relative to pA.
    pub rms: f64,
    /// Largest error, relative to pA.
    pub max: f64,
    /// Time steps.
    pub steps: u64,
    /// Particles (all roles).
    pub particles: usize,
    /// Pair interactions evaluated.
    pub interactions: u64,
    /// Wall time of build + run + error evaluation (s).
    pub wall_s: f64,
    /// Thread CPU time of the same (s); the wall time where no thread clock exists.
    pub cpu_s: f64,
}

impl Measured {
    /// The cost on the chosen clock (s).
    pub fn time(&self, clock: Clock) -> f64 {
        match clock {
            Clock::Cpu => self.cpu_s,
            Clock::Wall => self.wall_s,
        }
    }
}

/// A case's result: measurements, or the error the library returned.
pub type Outcome = Result<Measured, String>;

/// CPU time of the calling thread (s), from the `cpu-time` crate.
pub fn thread_cpu_s() -> Option<f64> {
    cpu_time::ThreadTime::try_now()
        .ok()
        .map(|t| t.as_duration().as_secs_f64())
}

/// Runs the pipe with the parts a [`Case`] names.
struct Simulate<'a>(&'a Pipe1d);

impl SchemeVisitor<1> for Simulate<'_> {
    type Output = Outcome;
    fn visit<K, E, I>(self, kernel: K, equations: E, integrator: I) -> Outcome
    where
        K: Kernel<f64, 1> + Copy,
        E: AcousticEquations<f64, 1>,
        I: Integrator<f64, 1>,
    {
        simulate(self.0, kernel, equations, integrator)
    }
}

fn simulate<K, E, I>(pipe: &Pipe1d, kernel: K, equations: E, integrator: I) -> Outcome
where
    K: Kernel<f64, 1>,
    E: AcousticEquations<f64, 1>,
    I: Integrator<f64, 1>,
{
    let cpu0 = thread_cpu_s();
    let start = Instant::now();
    let mut sim = pipe
        .build_with_equations(kernel, AllPairs, equations, integrator)
        .map_err(|e| e.to_string())?;
    let stats = sim.run(pipe.t_end).map_err(|e| e.to_string())?;
    let e = pipe.errors(&sim);
    let wall_s = start.elapsed().as_secs_f64();
    let cpu_s = match (cpu0, thread_cpu_s()) {
        (Some(a), Some(b)) => b - a,
        _ => wall_s,
    };
    if !e.eps_wave.is_finite() {
        return Err(format!(
            "error norm eps_wave = {} is not finite (n_wave = {})",
            e.eps_wave, e.n_wave
        ));
    }
    Ok(Measured {
        eps_wave: e.eps_wave,
        eps_domain: e.eps_domain,
        rms: e.rms,
        max: e.max,
        steps: stats.steps,
        particles: stats.particles,
        interactions: stats.interactions,
        wall_s,
        cpu_s,
    })
}

/// The most worker threads `--jobs` may ask for.
pub const MAX_JOBS: usize = 256;

/// Runs one case on the calling thread.
pub fn run_case(case: &Case) -> Outcome {
    let pipe = case.pipe();
    let parts = schemes::Scheme {
        kernel: case.kernel,
        correction: case.correction,
        integrator: match case.scheme {
            Scheme::LeapFrog => schemes::IntegratorName::LeapFrog,
            Scheme::PredictorCorrector => schemes::IntegratorName::PredictorCorrector,
        },
        linearisation: pipe.linearisation,
        h_ratio: pipe.h_ratio,
    };
    parts
        .dispatch(pipe.rho0, pipe.c0, Simulate(&pipe))
        .unwrap_or_else(|e| Err(e.to_string()))
}

/// Runs cases in parallel with a progress bar and a cache shared by all figures.
pub struct Runner {
    pool: rayon::ThreadPool,
    cache: Mutex<HashMap<Key, Outcome>>,
    /// Every failure seen, in the order found.
    pub failures: Mutex<Vec<(Case, String)>>,
    /// Cases actually run (not served from the cache).
    pub executed: Mutex<usize>,
    quiet: bool,
}

impl Runner {
    /// A runner with `jobs` worker threads (0: one per core), at most [`MAX_JOBS`]: the
    /// sweeps have a few hundred cases, and more threads than cores only share them.
    pub fn new(jobs: usize, quiet: bool) -> Result<Self, Box<dyn std::error::Error>> {
        if jobs > MAX_JOBS {
            return Err(format!("--jobs {jobs} is above {MAX_JOBS} (0 uses one per core)").into());
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
        Ok(Self {
            pool,
            cache: Mutex::new(HashMap::new()),
            failures: Mutex::new(Vec::new()),
            executed: Mutex::new(0),
            quiet,
        })
    }

    /// Threads in the pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Runs `cases` (those not already cached), longest first, and returns one outcome
    /// per case in the order given. Failures are printed as they happen.
    pub fn run(&self, label: &str, cases: &[Case]) -> Vec<Outcome> {
        let mut todo: Vec<Case> = {
            let cache = self.cache.lock().expect("cache lock");
            let mut seen = std::collections::HashSet::new();
            cases
                .iter()
                .filter(|c| !cache.contains_key(&c.key()) && seen.insert(c.key()))
                .copied()
                .collect()
        };
        todo.sort_by(|a, b| b.cost_estimate().total_cmp(&a.cost_estimate()));
        if !todo.is_empty() {
            let bar = if self.quiet {
                ProgressBar::hidden()
            } else {
                ProgressBar::new(todo.len() as u64)
            };
            bar.set_style(
                ProgressStyle::with_template(
                    "{prefix:>8} [{elapsed_precise}] {bar:40} {pos}/{len} cases (eta {eta})",
                )
                .expect("valid template"),
            );
            bar.set_prefix(label.to_string());
            let results: Vec<(Case, Outcome)> = self.pool.install(|| {
                todo.par_iter()
                    .map(|case| {
                        let outcome = run_case(case);
                        if let Err(e) = &outcome {
                            bar.suspend(|| eprintln!("FAILED {case}: {e}"));
                        }
                        bar.inc(1);
                        (*case, outcome)
                    })
                    .collect()
            });
            bar.finish_and_clear();
            let mut cache = self.cache.lock().expect("cache lock");
            let mut failures = self.failures.lock().expect("failures lock");
            *self.executed.lock().expect("count lock") += results.len();
            for (case, outcome) in results {
                if let Err(e) = &outcome {
                    failures.push((case, e.clone()));
                }
                cache.insert(case.key(), outcome);
            }
        }
        let cache = self.cache.lock().expect("cache lock");
        cases.iter().map(|c| cache[&c.key()].clone()).collect()
    }
}
