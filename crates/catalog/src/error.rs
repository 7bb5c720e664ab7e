//! Errors of catalog loading. Every problem names its file, line, column and
//! field; validation collects all problems before it returns.

use std::fmt;
use std::path::PathBuf;

/// Where a catalog item or field came from.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Source {
    /// The file, as given to the loader (`embedded:joints.yaml` for the embedded catalog).
    pub file: PathBuf,
    /// Line, from 1 (0 when unknown).
    pub line: usize,
    /// Column, from 1 (0 when unknown).
    pub column: usize,
    /// The field path, e.g. `joints.small.mass.rotor_kg`.
    pub field: String,
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)?;
        if !self.field.is_empty() {
            write!(f, ": `{}`", self.field)?;
        }
        Ok(())
    }
}

/// What is wrong at one place.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
#[allow(
    missing_docs,
    reason = "each variant is documented; its fields are the values it names"
)]
pub enum Problem {
    /// Not valid YAML, or not of the catalog's schema (a missing or unknown
    /// field, a wrong type). `message` is the parser's own description.
    Parse { message: String },
    /// A number that must be finite is not.
    NotFinite { value: f64 },
    /// A number that must be positive is not.
    NotPositive { value: f64 },
    /// A value far beyond any module's (a typo such as 1e300 kg).
    Implausible {
        value: f64,
        max: f64,
        unit: &'static str,
    },
    /// A file too large to be a module catalog.
    TooLarge { bytes: usize, max: usize },
    /// A file that is not text (not UTF-8): its first bad byte.
    NotText { byte: usize },
    /// A file whose top level is not a mapping of catalog sections (`found`
    /// says what it is): another kind of file, such as `/etc/passwd`.
    NotACatalog { found: &'static str },
    /// A number that must not be negative is.
    Negative { value: f64 },
    /// A value outside its allowed set.
    InvalidValue {
        value: String,
        expected: &'static str,
    },
    /// A direction that is zero or not of unit length.
    NotUnitVector { value: [f64; 3] },
    /// A port's normal and key are not perpendicular.
    NotPerpendicular,
    /// A range whose lower bound is not below its upper bound.
    EmptyRange { lower: f64, upper: f64 },
    /// Two items of one kind share a name.
    Duplicate {
        kind: &'static str,
        name: String,
        first: String,
    },
    /// A reference to a module that the catalog does not have.
    UnknownModule { name: String },
    /// A reference to a port that the module does not have.
    UnknownPort { module: String, port: String },
    /// A reference to an interface that the catalog does not declare.
    UnknownInterface { name: String },
    /// A reference to a layout that the catalog does not have.
    UnknownLayout { name: String },
    /// A port whose interface is used by no port on the other side of any
    /// module: nothing can ever mate with it.
    InterfaceFitsNothing {
        interface: String,
        side: &'static str,
    },
    /// A layout with no elements.
    EmptyLayout,
    /// A structural rule of layouts or modules.
    Structure { message: String },
    /// A list of the wrong length.
    WrongLength { expected: usize, found: usize },
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::Parse { message } => write!(f, "{message}"),
            Problem::NotFinite { value } => write!(f, "{value} is not a finite number"),
            Problem::NotPositive { value } => write!(f, "must be positive, is {value}"),
            Problem::Implausible { value, max, unit } => write!(
                f,
                "{value} {unit} is beyond any module of a modular arm (at most {max} {unit}); a typo?"
            ),
            Problem::TooLarge { bytes, max } => write!(
                f,
                "{bytes} bytes: a catalog file is at most {max} bytes (the shipped catalog's files are a few kB)"
            ),
            Problem::NotText { byte } => write!(
                f,
                "not a catalog file: not UTF-8 text (byte {byte} of the file)"
            ),
            Problem::NotACatalog { found } => write!(
                f,
                "not a catalog file: its top level is {found}, not a mapping of sections ({})",
                SECTIONS.join(", ")
            ),
            Problem::Negative { value } => write!(f, "must not be negative, is {value}"),
            Problem::InvalidValue { value, expected } => write!(f, "`{value}` is not {expected}"),
            Problem::NotUnitVector { value } => write!(f, "{value:?} is not a unit vector"),
            Problem::NotPerpendicular => write!(f, "port normal and key must be perpendicular"),
            Problem::EmptyRange { lower, upper } => write!(f, "range [{lower}, {upper}] is empty"),
            Problem::Duplicate { kind, name, first } => {
                write!(f, "{kind} `{name}` is defined twice (first at {first})")
            }
            Problem::UnknownModule { name } => write!(f, "unknown module `{name}`"),
            Problem::UnknownPort { module, port } => {
                write!(f, "module `{module}` has no port `{port}`")
            }
            Problem::UnknownInterface { name } => write!(f, "unknown interface `{name}`"),
            Problem::UnknownLayout { name } => write!(f, "unknown layout `{name}`"),
            Problem::InterfaceFitsNothing { interface, side } => write!(
                f,
                "interface `{interface}` fits no {side} port of any module: this port can never mate"
            ),
            Problem::EmptyLayout => write!(f, "layout has no modules"),
            Problem::Structure { message } => write!(f, "{message}"),
            Problem::WrongLength { expected, found } => {
                write!(f, "expected {expected} entries, found {found}")
            }
        }
    }
}

/// The sections of a catalog file, its top-level keys.
pub const SECTIONS: [&str; 6] = [
    "interfaces",
    "joints",
    "links",
    "layouts",
    "assemblies",
    "tasks",
];

/// The most characters of a quoted value (`"..."` or `` `...` ``) that a
/// parser's message keeps; a longer one is replaced by its length, so a
/// message never carries a file's contents.
pub const MAX_QUOTED: usize = 40;

/// `text` with every quoted span (between `"` or `` ` ``) longer than
/// [`MAX_QUOTED`] characters replaced by its length.
pub(crate) fn shorten_quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4096));
    let mut rest = text;
    while let Some(open) = rest.find(['"', '`']) {
        let q = &rest[open..=open];
        out.push_str(&rest[..=open]);
        let after = &rest[open + 1..];
        let Some(close) = after.find(q) else {
            rest = after;
            break;
        };
        let quoted = &after[..close];
        let n = quoted.chars().count();
        if n > MAX_QUOTED {
            out.push_str(&format!("...{q} ({n} characters)"));
        } else {
            out.push_str(quoted);
            out.push_str(q);
        }
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    out
}

/// One located problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Where.
    pub source: Source,
    /// What.
    pub problem: Problem,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.source, self.problem)
    }
}

/// A catalog that could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be read.
    #[error("cannot read `{}`", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The catalog folder holds no YAML file.
    #[error("no catalog files (*.yaml) in `{}`", path.display())]
    Empty {
        /// The folder.
        path: PathBuf,
    },
    /// One or more problems in the files; all of them, in file order.
    #[error("{}", render(diagnostics))]
    Invalid {
        /// Every problem found.
        diagnostics: Vec<Diagnostic>,
    },
}

fn render(diagnostics: &[Diagnostic]) -> String {
    let n = diagnostics.len();
    let mut s = format!(
        "{n} problem{} in the catalog",
        if n == 1 { "" } else { "s" }
    );
    for d in diagnostics {
        s.push_str("\n  ");
        s.push_str(&d.to_string());
    }
    s
}

impl Error {
    /// The located problems, if this error has any.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            Error::Invalid { diagnostics } => diagnostics,
            _ => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_quoted_spans_are_cut_short_ones_kept() {
        let long = "x".repeat(41);
        assert_eq!(
            shorten_quoted(&format!("invalid type: string \"{long}\", expected x")),
            "invalid type: string \"...\" (41 characters), expected x"
        );
        assert_eq!(
            shorten_quoted(&format!("unknown field `{long}`, expected `a`")),
            "unknown field `...` (41 characters), expected `a`"
        );
        assert_eq!(shorten_quoted(r#"a "ok" b"#), r#"a "ok" b"#);
        assert_eq!(shorten_quoted(r#"a "open"#), r#"a "open"#);
    }
}
