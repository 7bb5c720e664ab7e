//! The options every command shares (`--format`, `--catalog`): a leaf
//! module that `cli.rs`, `cmd/`, `input.rs` and `output/` all read, so that
//! the imports among src/ files form no cycle.

use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Options every command takes.
#[derive(Debug, Args)]
pub struct Global {
    /// Output format.
    #[arg(long, global = true, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// A catalog folder (or file) to use instead of the embedded one.
    #[arg(long, global = true, value_name = "DIR")]
    pub catalog: Option<PathBuf>,
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    Table,
    /// JSON, field names as documented in docs/json.md.
    Json,
    /// The same structure as JSON, in YAML.
    Yaml,
}

/// A parser of whole numbers from `lo` to `hi` for an option. Every option
/// takes a leading `-` as a value (`cli::parse`), so that `--samples -5`
/// meets this check and hears its limits, not "unexpected argument".
pub fn count(
    lo: u64,
    hi: u64,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |s: &str| {
        let v: i128 = s
            .trim()
            .parse()
            .map_err(|_| format!("`{s}` is not a whole number"))?;
        if v < i128::from(lo) || v > i128::from(hi) {
            return Err(limits(lo, hi));
        }
        usize::try_from(v).map_err(|_| limits(lo, hi))
    }
}

/// A seed: any whole number from 0 to 2^64 - 1.
pub fn seed(s: &str) -> Result<u64, String> {
    let v: i128 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    u64::try_from(v).map_err(|_| format!("must be 0 to {}", u64::MAX))
}

fn limits(lo: u64, hi: u64) -> String {
    match (lo, hi) {
        (1, u64::MAX) => "must be > 0".to_owned(),
        (0, u64::MAX) => "must be >= 0".to_owned(),
        (lo, hi) => format!("must be {lo} to {hi}"),
    }
}

/// A parser of finite numbers within `lo..=hi` (`lo` itself excluded when
/// `open_below`): `--voxel 1e-9` and `--rate -1` hear the limits.
pub fn real(
    lo: f64,
    hi: f64,
    open_below: bool,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |s: &str| {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("`{s}` is not a number"))?;
        let above = if open_below { v > lo } else { v >= lo };
        if v.is_finite() && above && v <= hi {
            return Ok(v);
        }
        let low = if open_below { ">" } else { ">=" };
        Err(if hi == f64::INFINITY || hi == f64::MAX {
            format!("must be a number {low} {lo}")
        } else {
            format!("must be a number {low} {lo} and <= {hi}")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_speak_for_negative_and_absurd_values() {
        let c = count(1, 100);
        assert_eq!(c("7"), Ok(7));
        assert_eq!(c("-5").unwrap_err(), "must be 1 to 100");
        assert_eq!(c("101").unwrap_err(), "must be 1 to 100");
        assert!(c("x").unwrap_err().contains("not a whole number"));
        assert_eq!(count(1, u64::MAX)("-5").unwrap_err(), "must be > 0");
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
        assert!(seed("-1").is_err());
        let positive = real(0.0, f64::MAX, true);
        assert_eq!(positive("2.5"), Ok(2.5));
        for bad in ["-1", "0", "nan", "inf"] {
            assert_eq!(positive(bad).unwrap_err(), "must be a number > 0", "{bad}");
        }
        let v = real(0.001, 1.0, false);
        assert_eq!(v("1e-9").unwrap_err(), "must be a number >= 0.001 and <= 1");
        assert_eq!(v("0.001"), Ok(0.001));
    }
}
