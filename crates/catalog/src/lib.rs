//! The module catalog of modular and reconfigurable robots.
//!
//! A catalog is a folder of YAML files (`modules-catalog/` in the repository)
//! holding joint modules, link tubes and flanges, their ports and
//! interfaces, layouts (module sequences with open port choices), named
//! assemblies and task points. This crate parses and validates it into typed
//! values in SI units; it knows nothing about assemblies or kinematics.
//!
//! Every problem is reported with its file, line, column and field path, and
//! validation reports all problems it finds at once.
//!
//! ```
//! let catalog = mrr_catalog::embedded().expect("the shipped catalog is valid");
//! let small = catalog.module("small").unwrap();
//! let drive = &small.joint.as_ref().unwrap().drive;
//! assert_eq!(drive.ratio, 100.0); // CSF-32-100, thesis table 2.3
//! assert_eq!(drive.k1, 4.0e4);    // K_s1, thesis section 3.2.1
//! ```

mod convert;
mod error;
mod locate;
mod model;
mod raw;
pub mod timor;

pub use convert::frame_from;
pub use error::{Diagnostic, Error, MAX_QUOTED, Problem, SECTIONS, Source};
pub use locate::{Locator, Position};
pub use model::*;

use std::path::{Path, PathBuf};

/// The shipped catalog, compiled into every binary: `(file name, text)`.
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "interfaces.yaml",
        include_str!("../../../modules-catalog/interfaces.yaml"),
    ),
    (
        "joints.yaml",
        include_str!("../../../modules-catalog/joints.yaml"),
    ),
    (
        "links.yaml",
        include_str!("../../../modules-catalog/links.yaml"),
    ),
    (
        "esi.yaml",
        include_str!("../../../modules-catalog/esi.yaml"),
    ),
    (
        "layouts.yaml",
        include_str!("../../../modules-catalog/layouts.yaml"),
    ),
    (
        "tasks.yaml",
        include_str!("../../../modules-catalog/tasks.yaml"),
    ),
];

/// Load the embedded catalog.
pub fn embedded() -> Result<Catalog, Error> {
    let sources: Vec<(PathBuf, String)> = EMBEDDED
        .iter()
        .map(|(name, text)| {
            (
                PathBuf::from(format!("embedded:{name}")),
                (*text).to_owned(),
            )
        })
        .collect();
    load_sources(&sources)
}

/// Load every `*.yaml` / `*.yml` file below `dir`, in path order.
pub fn load_dir(dir: &Path) -> Result<Catalog, Error> {
    let mut files = Vec::new();
    collect(dir, &mut files)?;
    files.sort();
    if files.is_empty() {
        return Err(Error::Empty {
            path: dir.to_path_buf(),
        });
    }
    let mut sources = Vec::with_capacity(files.len());
    let mut diags = Vec::new();
    for f in files {
        match read_source(&f)? {
            Ok(text) => sources.push((f, text)),
            Err(d) => diags.push(d),
        }
    }
    load_all(&sources, diags)
}

/// A catalog file's text, or the problem that makes it none: too large
/// (read no further than the limit, so `/dev/zero` ends), or not UTF-8.
fn read_source(path: &Path) -> Result<Result<String, Diagnostic>, Error> {
    use std::io::Read as _;
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    let at = |line, column, problem| Diagnostic {
        source: Source {
            file: path.to_path_buf(),
            line,
            column,
            field: String::new(),
        },
        problem,
    };
    if bytes.len() > MAX_FILE_BYTES {
        return Ok(Err(at(
            1,
            1,
            Problem::TooLarge {
                // A device or pipe has no length: what was read.
                bytes: std::fs::metadata(path)
                    .map_or(0, |m| m.len() as usize)
                    .max(bytes.len()),
                max: MAX_FILE_BYTES,
            },
        )));
    }
    Ok(String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = 1 + good.iter().filter(|&&b| b == b'\n').count();
        let start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        // Valid UTF-8 up to the bad byte: its column in characters.
        let column = 1 + String::from_utf8_lossy(&good[start..]).chars().count();
        at(
            line,
            column,
            Problem::NotText {
                byte: good.len() + 1,
            },
        )
    }))
}

/// What the top level of a YAML text is, when it is not a mapping (or
/// empty), and where it starts.
fn not_a_mapping(text: &str) -> Option<(&'static str, usize, usize)> {
    use saphyr_parser::{Event, Parser};
    for item in Parser::new_from_str(text) {
        let (event, span) = item.ok()?;
        let found = match event {
            Event::StreamStart | Event::DocumentStart(_) | Event::Nothing => continue,
            Event::MappingStart(..) | Event::StreamEnd | Event::DocumentEnd => return None,
            Event::SequenceStart(..) => "a list",
            Event::Scalar(..) | Event::Alias(_) => "a single value",
            _ => return None,
        };
        return Some((found, span.start.line(), span.start.col() + 1));
    }
    None
}

/// Load one catalog file, or a folder of them; a Timor module database
/// (`modules.json`, or the folder that holds one) is told by its content.
pub fn load_path(path: &Path) -> Result<Catalog, Error> {
    if let Some(file) = timor::locate(path) {
        return Ok(Catalog {
            timor: Some(timor::load(&file)?),
            ..Catalog::default()
        });
    }
    if path.is_dir() {
        return load_dir(path);
    }
    match read_source(path)? {
        Ok(text) => load_sources(&[(path.to_path_buf(), text)]),
        Err(d) => load_all(&[], vec![d]),
    }
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    let io = |source| Error::Io {
        path: dir.to_path_buf(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.is_dir() {
            collect(&path, out)?;
        } else if matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("yaml" | "yml")
        ) {
            out.push(path);
        }
    }
    Ok(())
}

/// The largest catalog file read, bytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// Load a catalog from in-memory files `(name, text)`. Never panics, for any
/// bytes: every problem of every file comes back in [`Error::Invalid`].
pub fn load_sources(files: &[(PathBuf, String)]) -> Result<Catalog, Error> {
    load_all(files, Vec::new())
}

/// [`load_sources`], after the problems `diags` of files that could not
/// be read as text.
fn load_all(files: &[(PathBuf, String)], mut diags: Vec<Diagnostic>) -> Result<Catalog, Error> {
    let mut cat = Catalog::default();
    // Names declared in files serde could not read: a reference to one is
    // a follow-on of that file's error, not a problem of its own.
    let mut unread = convert::Unread::default();
    for (path, text) in files {
        if text.len() > MAX_FILE_BYTES {
            diags.push(Diagnostic {
                source: Source {
                    file: path.clone(),
                    line: 1,
                    column: 1,
                    field: String::new(),
                },
                problem: Problem::TooLarge {
                    bytes: text.len(),
                    max: MAX_FILE_BYTES,
                },
            });
            continue;
        }
        let loc = Locator::new(text);
        let parsed: raw::File =
            if text.trim().is_empty() || loc.find("").is_none() && !has_content(text) {
                raw::File::default()
            } else {
                match serde_yaml::from_str(text) {
                    Ok(f) => f,
                    Err(e) => {
                        unread.add(&loc);
                        diags.push(parse_diagnostic(path, text, &loc, &e));
                        continue;
                    }
                }
            };
        let mut ctx = convert::Ctx {
            file: path,
            loc: &loc,
            diags: &mut diags,
        };
        ctx.merge(&mut cat, &parsed);
    }
    convert::cross_check(&cat, &unread, &mut diags);
    if diags.is_empty() {
        Ok(cat)
    } else {
        Err(Error::Invalid { diagnostics: diags })
    }
}

/// The diagnostic of a file serde could not read: another kind of file
/// altogether is said to be one, showing none of it; otherwise serde's
/// message at its place, with the field path it names.
fn parse_diagnostic(
    path: &std::path::Path,
    text: &str,
    loc: &Locator,
    e: &serde_yaml::Error,
) -> Diagnostic {
    let at = |line, column, field| Source {
        file: path.to_path_buf(),
        line,
        column,
        field,
    };
    if let Some((found, line, column)) = not_a_mapping(text) {
        return Diagnostic {
            source: at(line, column, String::new()),
            problem: Problem::NotACatalog { found },
        };
    }
    let (line, column) = e.location().map_or((0, 0), |l| (l.line(), l.column()));
    let message = error::shorten_quoted(&strip_location(&e.to_string()));
    // serde prefixes nested errors with the field path; prefer it to our
    // positional guess.
    let (field, message) = match message.split_once(": ") {
        Some((p, rest)) if !p.is_empty() && !p.contains(' ') => (p.to_owned(), rest.to_owned()),
        _ => (loc.field_at(Position { line, column }), message),
    };
    Diagnostic {
        source: at(line, column, field),
        problem: Problem::Parse { message },
    }
}

/// A file of comments only is an empty catalog file, not an error.
fn has_content(text: &str) -> bool {
    text.lines().any(|l| {
        let t = l.trim();
        !t.is_empty() && !t.starts_with('#') && t != "---" && t != "..."
    })
}

/// serde's message ends with " at line L column C"; we report those apart.
fn strip_location(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_owned(),
        None => msg.to_owned(),
    }
}
