//! The hostile-input suite: every example's every flag with values meant to break it.
//!
//! ```text
//! cargo build --release --examples
//! cargo run --release --example hostile_inputs                 # the whole battery
//! cargo run --release --example hostile_inputs -- --quick      # refusals only, seconds
//! ```
//!
//! The battery reads each example's `--help`, and for every flag that takes a value
//! runs the example once per hostile value (zero, negative, NaN, infinities, 1e-308,
//! 1e308, huge integers, text, an empty string; every listed choice and a bogus one for
//! a flag with choices), the other flags at a cheap base configuration. Each run is
//! classified:
//!
//! - `panic`: exit code 101 or `panicked at` on stderr;
//! - `abort`: killed by a signal (a failed allocation aborts);
//! - `hang`: still running after `--timeout-s` (killed);
//! - `nonfinite`: exit code 0 and `NaN` or `inf` among the last line's values;
//! - `refused`: a non-zero exit code with a message; `named` if the message names the
//!   flag (its name, or clap's `'--flag <VALUE>'`), `derived` if instead it names the
//!   quantity the flags set together and its limit (the run's steps, the particles,
//!   the neighbour list's size, the stable time step), `unnamed` otherwise;
//! - `accepted`: exit code 0 for a value every flag must refuse (NaN, an infinity,
//!   text, an empty string, a bogus choice);
//! - `ok`: exit code 0 and finite values.
//!
//! Writes `cases.csv` (example, flag, value, outcome, named, seconds, the message's
//! last line) into `--out`, and ends with
//!
//! `cases=.. ok=.. refused=.. named=.. derived=.. unnamed=.. panics=.. aborts=.. hangs=.. nonfinite=.. accepted=.. slowest_s=.. wall_s=..`
//!
//! and exits with 1 if anything panicked, aborted, hung, printed a non-finite value or
//! accepted what it must refuse.
//!
//! It runs the example binaries next to its own (build them first, in the same profile).
//! With `--quick` only the values every example must refuse at once (NaN, infinities,
//! text, an empty string, a bogus choice) run: the suite's test
//! (`tests/hostile_inputs.rs`) runs that.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use clap::Parser;

mod common;

/// Runs every example's flags with hostile values and counts what breaks.
#[derive(Debug, Parser)]
#[command(about)]
struct Args {
    /// Only the values that must be refused at once (NaN, infinities, text, empty,
    /// bogus choices)
    #[arg(long)]
    quick: bool,
    /// Seconds a run may take before it counts as a hang (1 to 3600)
    #[arg(long, default_value_t = 60.0)]
    timeout_s: f64,
    /// Runs at a time (1 to 16)
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Only the examples whose name contains this
    #[arg(long)]
    only: Option<String>,
    /// Output folder
    #[arg(long, default_value = "out/hostile_inputs")]
    out: PathBuf,
}

/// An example and the flags that make its base run cheap.
struct Target {
    name: &'static str,
    base: &'static [&'static str],
}

/// Every example with a cheap base configuration; `OUT` is replaced by a scratch folder.
const TARGETS: &[Target] = &[
    Target {
        name: "pipe_1d",
        base: &["--dx", "0.1", "--no-output", "--out", "OUT"],
    },
    Target {
        name: "plane_wave_2d",
        base: &["--dx", "0.1", "--out", "OUT"],
    },
    Target {
        name: "point_source",
        base: &["--dim", "2", "--out", "OUT"],
    },
    Target {
        name: "wall_reflection_2d",
        base: &["--out", "OUT"],
    },
    Target {
        name: "dispersion",
        base: &["--dim", "2", "--ppw", "10", "--out", "OUT"],
    },
    Target {
        name: "reflection_1d",
        base: &["--dx", "0.005", "--no-output", "--out", "OUT"],
    },
    Target {
        name: "standing_wave",
        base: &["--dx", "0.02", "--no-output", "--out", "OUT"],
    },
    Target {
        name: "interference",
        base: &["--dx", "0.0025", "--no-output", "--out", "OUT"],
    },
    Target {
        name: "convergence",
        base: &["--periods", "1", "--out", "OUT"],
    },
    Target {
        name: "paper",
        base: &["fig2", "--out", "OUT", "--quiet"],
    },
    Target {
        name: "scaling",
        base: &[
            "--no-table1",
            "--dims",
            "1",
            "--min-n",
            "100",
            "--max-n",
            "1000",
            "--max-n-all-pairs",
            "1000",
            "--seconds",
            "0.01",
            "--runs",
            "1",
            "--out",
            "OUT",
        ],
    },
    Target {
        name: "interface_1d",
        base: &["--rho-ratio", "10", "--out", "OUT"],
    },
    Target {
        name: "refraction_2d",
        base: &["--ppw", "12", "--out", "OUT"],
    },
    Target {
        name: "stability",
        base: &["--out", "OUT"],
    },
    Target {
        name: "moving_source",
        base: &[
            "--ppw",
            "40",
            "--mach",
            "0.2",
            "--periods",
            "6",
            "--out",
            "OUT",
        ],
    },
    Target {
        name: "moving_reflector",
        base: &[
            "--ppw",
            "40",
            "--mach",
            "0.2",
            "--periods",
            "6",
            "--out",
            "OUT",
        ],
    },
    Target {
        name: "piston_1d",
        base: &["--dx", "0.05", "--out", "OUT"],
    },
];

/// Values every flag must refuse at once.
const QUICK_VALUES: &[&str] = &["NaN", "inf", "-inf", "abc", ""];
/// The rest of the battery: extremes that may be valid, and must then run bounded.
const FULL_VALUES: &[&str] = &[
    "0",
    "-1",
    "-0",
    "1e-308",
    "1e308",
    "1e999",
    "1e-12",
    "1e12",
    "0.5",
    "3",
    "18446744073709551617",
    "4294967297",
];

/// A flag taking a value, and its listed choices (empty for a number or a path).
struct Flag {
    name: String,
    choices: Vec<String>,
}

/// The flags with a value in an example's `--help`, with their choices.
fn flags(help: &str) -> Vec<Flag> {
    let mut out: Vec<Flag> = Vec::new();
    let mut in_values = false;
    for line in help.lines() {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        if let Some(rest) = trimmed.strip_prefix("--").or_else(|| {
            trimmed
                .strip_prefix("-")
                .and_then(|r| r.split_once(", --").map(|(_, b)| b))
        }) {
            in_values = false;
            let mut words = rest.split_whitespace();
            let name = words.next().unwrap_or("");
            if words.next().is_some_and(|w| w.starts_with('<')) && name != "help" {
                out.push(Flag {
                    name: name.to_string(),
                    choices: Vec::new(),
                });
            }
        } else if trimmed.starts_with("Possible values:") {
            in_values = true;
        } else if in_values && indent > 0 {
            if let Some(choice) = trimmed.strip_prefix("- ") {
                let choice = choice.split(':').next().unwrap_or("").trim();
                if let Some(flag) = out.last_mut() {
                    flag.choices.push(choice.to_string());
                }
            }
        } else if let Some(list) = trimmed
            .split_once("[possible values: ")
            .map(|(_, b)| b.trim_end_matches(']'))
        {
            if let Some(flag) = out.last_mut() {
                flag.choices = list.split(", ").map(str::to_string).collect();
            }
        }
    }
    out
}

/// Refusals of a quantity the flags set together, each naming that quantity and its
/// limit (the step count, the particle count, the list size, the work, the stable step).
const DERIVED: &[&str] = &[
    "the run needs",
    "too many particles",
    "neighbour-list entries",
    "neighbour-pair steps",
    "exceeds the stability limit",
];

/// Other names a message may use for a flag.
fn aliases(flag: &str) -> &'static [&'static str] {
    match flag {
        "h-ratio" => &["h/dx"],
        "ppw" => &["points_per_wavelength", "points per wavelength"],
        "dims" | "dim" => &["dimension"],
        _ => &[],
    }
}

/// One run of the battery.
struct Case {
    example: &'static str,
    flag: String,
    value: String,
    args: Vec<String>,
}

/// How a run ended.
struct Outcome {
    kind: &'static str,
    /// The message names the flag.
    named: bool,
    /// The message does not name the flag but a quantity it sets, with its limit.
    derived: bool,
    seconds: f64,
    message: String,
}

/// The base arguments with `flag value` put in (replacing the base's own value).
fn arguments(target: &Target, flag: &str, value: &str) -> Vec<String> {
    let own = format!("--{flag}");
    let mut args = Vec::new();
    let mut words = target.base.iter();
    while let Some(&word) = words.next() {
        if word == own {
            words.next(); // the base's own value
        } else {
            args.push(word.to_string());
        }
    }
    // `--flag=value`, so that a value starting with `-` reaches the flag.
    args.push(format!("--{flag}={value}"));
    args
}

/// Whether a summary line carries a NaN or infinite value.
fn nonfinite(line: &str) -> bool {
    line.split_whitespace().any(|pair| {
        let value = pair
            .split_once('=')
            .map_or(pair, |(_, v)| v)
            .to_ascii_lowercase();
        value.contains("nan") || value.contains("inf")
    })
}

/// Runs one case under the time limit.
fn run_case(binary: &Path, case: &Case, scratch: &Path, timeout: Duration) -> Outcome {
    let stdout_path = scratch.join("stdout.txt");
    let stderr_path = scratch.join("stderr.txt");
    let start = Instant::now();
    let spawned = (|| -> std::io::Result<_> {
        let stdout = fs::File::create(&stdout_path)?;
        let stderr = fs::File::create(&stderr_path)?;
        Command::new(binary)
            .args(&case.args)
            .stdin(Stdio::null())
            .stdout(stdout)
            .stderr(stderr)
            .spawn()
    })();
    let mut child = match spawned {
        Ok(child) => child,
        Err(e) => {
            return Outcome {
                kind: "harness",
                named: false,
                derived: false,
                seconds: 0.0,
                message: format!("cannot start {}: {e}", binary.display()),
            }
        }
    };
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) if start.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(_) => break None,
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let stdout = fs::read_to_string(&stdout_path).unwrap_or_default();
    let stderr = fs::read_to_string(&stderr_path).unwrap_or_default();
    let last = |text: &str| {
        text.lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("")
            .to_string()
    };
    let flag_named = {
        let lower = stderr.to_ascii_lowercase();
        let dashed = case.flag.to_ascii_lowercase();
        let underscored = dashed.replace('-', "_");
        let spaced = dashed.replace('-', " ");
        lower.contains(&dashed)
            || lower.contains(&underscored)
            || lower.contains(&spaced)
            || aliases(&case.flag).iter().any(|a| lower.contains(a))
    };
    let derived = DERIVED.iter().any(|d| stderr.contains(d));
    let (kind, message) = match status {
        None => ("hang", last(&stderr)),
        Some(status) if stderr.contains("panicked at") || status.code() == Some(101) => {
            ("panic", last(&stderr))
        }
        Some(status) if status.code().is_none() => {
            ("abort", format!("{status}: {}", last(&stderr)))
        }
        Some(status) if status.success() => {
            let line = last(&stdout);
            (if nonfinite(&line) { "nonfinite" } else { "ok" }, line)
        }
        Some(_) => (
            "refused",
            stderr
                .lines()
                .find(|l| l.contains("error"))
                .map_or_else(|| last(&stderr), str::to_string),
        ),
    };
    Outcome {
        kind,
        named: kind == "refused" && flag_named,
        derived: kind == "refused" && !flag_named && derived,
        seconds,
        message,
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(clean) => {
            if clean {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs the battery; `Ok(true)` when nothing panicked, aborted, hung or printed NaN.
fn run(args: &Args) -> Result<bool, Box<dyn std::error::Error>> {
    if !(args.timeout_s.is_finite() && (1.0..=3600.0).contains(&args.timeout_s)) {
        return Err(format!("--timeout-s must be 1 to 3600 s, not {}", args.timeout_s).into());
    }
    if !(1..=16).contains(&args.jobs) {
        return Err(format!("--jobs must be 1 to 16, not {}", args.jobs).into());
    }
    let out = common::out_dir(&args.out)?;
    let bin_dir = std::env::current_exe()?
        .parent()
        .ok_or("the harness binary has no folder")?
        .to_path_buf();
    let start = Instant::now();
    let mut cases = Vec::new();
    for target in TARGETS {
        if args
            .only
            .as_deref()
            .is_some_and(|o| !target.name.contains(o))
        {
            continue;
        }
        let binary = bin_dir.join(target.name);
        let help = Command::new(&binary).arg("--help").output().map_err(|e| {
            format!(
                "cannot run {} ({e}): build the examples first (cargo build --release --examples)",
                binary.display()
            )
        })?;
        let help = String::from_utf8_lossy(&help.stdout);
        for flag in flags(&help) {
            let mut values: Vec<String> = QUICK_VALUES.iter().map(|v| v.to_string()).collect();
            if flag.choices.is_empty() {
                if !args.quick {
                    values.extend(FULL_VALUES.iter().map(|v| v.to_string()));
                }
            } else {
                values.push("bogus".to_string());
                if !args.quick {
                    values.extend(flag.choices.iter().cloned());
                }
            }
            if flag.name == "out" || flag.name == "vtk" {
                if args.quick {
                    continue;
                }
                values = vec!["".into(), "/proc/version/x".into(), "/dev/null/x".into()];
            }
            for value in values {
                cases.push(Case {
                    example: target.name,
                    args: arguments(target, &flag.name, &value),
                    flag: flag.name.clone(),
                    value,
                });
            }
        }
    }
    let timeout = Duration::from_secs_f64(args.timeout_s);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Outcome)>> = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for job in 0..args.jobs {
            let (cases, next, results, out, bin_dir) = (&cases, &next, &results, &out, &bin_dir);
            scope.spawn(move || {
                let scratch = out.join(format!("scratch{job}"));
                if fs::create_dir_all(&scratch).is_err() {
                    return;
                }
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(k) else { break };
                    let mut case_args = case.args.clone();
                    let run_out = scratch.join("run").display().to_string();
                    for a in &mut case_args {
                        if a == "OUT" {
                            a.clone_from(&run_out);
                        }
                    }
                    let binary = bin_dir.join(case.example);
                    let concrete = Case {
                        example: case.example,
                        flag: case.flag.clone(),
                        value: case.value.clone(),
                        args: case_args,
                    };
                    let mut outcome = run_case(&binary, &concrete, &scratch, timeout);
                    if outcome.kind == "ok" && QUICK_VALUES.contains(&case.value.as_str()) {
                        outcome.kind = "accepted";
                    }
                    if !matches!(outcome.kind, "ok" | "refused") {
                        println!(
                            "{}: {} --{} {:?}: {}",
                            outcome.kind, case.example, case.flag, case.value, outcome.message
                        );
                    }
                    results
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push((k, outcome));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    results.sort_by_key(|(k, _)| *k);
    let mut writer = csv::Writer::from_path(out.join("cases.csv"))?;
    writer.write_record([
        "example", "flag", "value", "outcome", "named", "derived", "seconds", "message",
    ])?;
    let count = |kind: &str| results.iter().filter(|(_, o)| o.kind == kind).count();
    for (k, o) in &results {
        let case = &cases[*k];
        writer.write_record([
            case.example,
            &case.flag,
            &case.value,
            o.kind,
            if o.named { "1" } else { "0" },
            if o.derived { "1" } else { "0" },
            &format!("{:.3}", o.seconds),
            &o.message,
        ])?;
    }
    writer.flush()?;
    for (k, o) in &results {
        if o.kind == "refused" && !o.named && !o.derived {
            let case = &cases[*k];
            println!(
                "unnamed: {} --{} {:?}: {}",
                case.example, case.flag, case.value, o.message
            );
        }
    }
    let named = results.iter().filter(|(_, o)| o.named).count();
    let derived = results.iter().filter(|(_, o)| o.derived).count();
    let unnamed = count("refused") - named - derived;
    let bad =
        count("panic") + count("abort") + count("hang") + count("nonfinite") + count("harness");
    let slowest = results.iter().map(|(_, o)| o.seconds).fold(0.0, f64::max);
    println!(
        "{}",
        common::summary_line(&[
            ("cases", results.len().to_string()),
            ("ok", count("ok").to_string()),
            ("refused", count("refused").to_string()),
            ("named", named.to_string()),
            ("derived", derived.to_string()),
            ("unnamed", unnamed.to_string()),
            ("panics", count("panic").to_string()),
            ("aborts", count("abort").to_string()),
            ("hangs", count("hang").to_string()),
            ("nonfinite", count("nonfinite").to_string()),
            ("accepted", count("accepted").to_string()),
            ("slowest_s", format!("{slowest:.2}")),
            ("wall_s", format!("{:.1}", start.elapsed().as_secs_f64())),
        ])
    );
    Ok(bad == 0)
}
