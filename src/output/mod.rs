//! Shared rendering: the output formats, standard output, files, and the
//! number formatting every document uses. Each command's document type and
//! its text table live with the command.

use crate::args::Format;
use crate::failure::Failure;
use mrr_report::Rounded;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

pub mod folder;

/// A row-major 4x4 homogeneous transform, metres.
pub type Matrix4 = [[f64; 4]; 4];

/// Round-off below 1e-12 (of metres or radians) prints as 0, so that
/// outputs do not carry float noise such as `-0.000000` or `4e-17`.
pub fn snap(x: f64) -> f64 {
    if x.abs() < 1e-12 { 0.0 } else { x }
}

/// A pose as a snapped row-major matrix.
pub fn rows(p: &mrr_kinematics::Pose) -> Matrix4 {
    p.to_rows().map(|r| r.map(snap))
}

/// A matrix as indented text rows under `name`.
pub fn matrix(out: &mut String, name: &str, m: &Matrix4) {
    let _ = writeln!(out, "{name}:");
    for row in m {
        let _ = writeln!(
            out,
            "  [{:>10.6} {:>10.6} {:>10.6} {:>10.6}]",
            Rounded(row[0]),
            Rounded(row[1]),
            Rounded(row[2]),
            Rounded(row[3])
        );
    }
}

/// Text tables of each document.
pub trait Table {
    fn table(&self) -> String;
}

/// Print `doc` in the chosen format.
pub fn emit<T: Serialize + Table>(format: Format, doc: &T) -> Result<(), Failure> {
    let text = match format {
        Format::Table => doc.table(),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(doc).map_err(Failure::internal)?;
            s.push('\n');
            s
        }
        Format::Yaml => serde_yaml::to_string(doc).map_err(Failure::internal)?,
    };
    stdout(&text)
}

/// Write to standard output. A closed pipe (`mrr ... | head`) ends the
/// output quietly, as for any Unix filter; other write errors are failures.
pub fn stdout(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(stdout_failed(e)),
    }
}

/// A failed write to standard output: the environment's, as a failed
/// write to a file is (exit 6).
pub fn stdout_failed(e: std::io::Error) -> Failure {
    Failure::Io(anyhow::Error::new(e).context("cannot write to standard output"))
}

/// Write `text` to `path`, or an error naming it.
pub fn write_file(path: &Path, text: &str) -> Result<(), Failure> {
    std::fs::write(path, text).map_err(|e| Failure::write(path, e))
}

/// Check, before any work, that `path` can be written: its folder exists
/// and the file can be created (an existing file is left as it is until
/// the real write replaces it).
pub fn check_writable(flag: &str, path: &Path) -> Result<(), Failure> {
    if path.is_dir() {
        return Err(anyhow::anyhow!("{flag} `{}` is a folder, not a file", path.display()).into());
    }
    let existed = path.exists();
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(|e| Failure::write(path, e))?;
    if !existed {
        let _ = std::fs::remove_file(path);
    }
    Ok(())
}

/// Write `text` to `path`, or to standard output without one.
pub fn to_file_or_stdout(path: Option<&Path>, text: &str) -> Result<(), Failure> {
    match path {
        Some(p) => write_file(p, text),
        None => stdout(text),
    }
}

/// An SVG chart into `path`.
pub fn write_svg(path: &Path, chart: &mrr_report::Chart) -> Result<(), Failure> {
    let svg = mrr_report::svg(chart, 800, 480).map_err(Failure::internal)?;
    write_file(path, &svg)
}

/// The exit of a closed-loop run, after its report is printed: a failed
/// boot, or no control cycle at all, did not start (exit 4); any other
/// reaction ended the run early (exit 3); otherwise it ran as planned.
pub fn outcome(reaction: Option<&mrr_nodes::Reaction>, cycles: u64) -> Result<(), Failure> {
    match reaction {
        Some(r) if r.kind == mrr_nodes::ReactionKind::BootFailed => Err(Failure::NotStarted(
            anyhow::anyhow!("the run could not start: {r}"),
        )),
        Some(r) => Err(Failure::Reaction(anyhow::anyhow!(
            "the run ended in a reaction: {r}"
        ))),
        None if cycles == 0 => Err(Failure::NotStarted(anyhow::anyhow!(
            "the run could not start: no control cycle ran (the drives never reached operation)"
        ))),
        None => Ok(()),
    }
}

/// Refuse `--format` on a command whose output has one form only (URDF,
/// EDS, CSV): asking for JSON or YAML there is a mistake, not a default.
pub fn only_native(format: Format, command: &str, what: &str) -> Result<(), Failure> {
    if format == Format::Table {
        return Ok(());
    }
    Err(anyhow::anyhow!(
        "--format {}: `mrr {command}` writes {what}, which has no other format",
        match format {
            Format::Json => "json",
            Format::Yaml => "yaml",
            Format::Table => "table",
        }
    )
    .into())
}
