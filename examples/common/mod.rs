//! Helpers shared by the examples: output folders, CSV files and PNG plots.
//!
//! Each example does `mod common;`. Nothing here is part of the library.

#![allow(dead_code)]

pub mod plot;
pub mod ranks;
pub mod schemes;
pub mod wave_1d;
pub mod wave_nd;

use std::error::Error;
use std::fs;
use std::path::{Path, PathBuf};

/// Creates `dir` (and parents) and returns it.
pub fn out_dir(dir: &Path) -> Result<PathBuf, Box<dyn Error>> {
    fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create output folder {}: {e}", dir.display()))?;
    Ok(dir.to_path_buf())
}

/// Writes a CSV file with a header row and rows of numbers.
pub fn write_csv<I>(path: &Path, header: &[&str], rows: I) -> Result<(), Box<dyn Error>>
where
    I: IntoIterator<Item = Vec<f64>>,
{
    let mut writer = csv::Writer::from_path(path)?;
    writer.write_record(header)?;
    for row in rows {
        writer.write_record(row.iter().map(|v| format!("{v:.9e}")))?;
    }
    writer.flush()?;
    Ok(())
}

/// Formats a `key=value` summary line with values in short scientific notation.
pub fn summary_line(pairs: &[(&str, String)]) -> String {
    pairs
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Ends an example: prints the summary line of `result` and exits with 0, or prints its
/// error (`error: ...`) and exits with 2.
pub fn finish(result: Result<String, Box<dyn Error>>) -> std::process::ExitCode {
    match result {
        Ok(line) => {
            println!("{line}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

/// Scientific notation with 4 significant digits.
pub fn sci(v: f64) -> String {
    format!("{v:.4e}")
}

/// A value as `{}` prints it between 1e-4 and 1e6 (and 0), in scientific notation
/// outside, so that 1e-308 is not printed as 300 digits.
pub fn number(v: f64) -> String {
    if v == 0.0 || (1e-4..1e6).contains(&v.abs()) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
