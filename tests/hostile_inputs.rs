//! The quick half of the hostile-input suite: every example's every flag with NaN,
//! infinities, text, an empty string and bogus choices (`examples/hostile_inputs.rs
//! --quick`). Each must be refused, with a message naming the flag (or the quantity it
//! sets, with its limit), and nothing may
//! panic, abort, hang or print a non-finite summary value.
//!
//! It runs the example binaries that `cargo test` builds next to the test binaries
//! (`target/<profile>/examples`), so run it as part of the whole suite
//! (`cargo test --profile ci`), which builds them first.

use std::path::PathBuf;
use std::process::Command;

/// `key=value` of the summary line.
fn value(line: &str, key: &str) -> usize {
    line.split_whitespace()
        .find_map(|pair| pair.strip_prefix(&format!("{key}=")))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no {key}= in the summary line {line:?}"))
}

#[test]
fn every_flag_refuses_non_numbers_naming_the_flag() {
    let deps = std::env::current_exe().expect("the test binary's path");
    let profile_dir = deps
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>/deps");
    let harness: PathBuf = profile_dir.join("examples").join("hostile_inputs");
    assert!(
        harness.exists(),
        "{} is missing: run the whole suite (`cargo test --profile ci`), which builds the examples",
        harness.display()
    );
    let out = std::env::temp_dir().join(format!("sph-hostile-{}", std::process::id()));
    let output = Command::new(&harness)
        .args(["--quick", "--timeout-s", "60", "--out"])
        .arg(&out)
        .output()
        .expect("run the hostile-input harness");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let _ = std::fs::remove_dir_all(&out);
    let summary = stdout.lines().last().unwrap_or("");
    assert!(
        output.status.success(),
        "the harness failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let cases = value(summary, "cases");
    assert!(cases >= 400, "only {cases} cases: {summary}");
    for key in ["panics", "aborts", "hangs", "nonfinite", "accepted", "ok"] {
        assert_eq!(value(summary, key), 0, "{key} in {summary}\n{stdout}");
    }
    assert_eq!(
        value(summary, "named"),
        value(summary, "refused"),
        "{stdout}"
    );
}
