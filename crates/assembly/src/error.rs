//! Errors of assembly construction and validation.

use mrr_catalog::Source;
use std::fmt;

/// What is wrong with an assembly graph, at one place.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Problem {
    /// An instance names a module the catalog does not have.
    UnknownModule {
        /// Instance.
        instance: String,
        /// Module name.
        module: String,
    },
    /// A mate names an instance the assembly does not have.
    UnknownInstance {
        /// Instance name.
        instance: String,
    },
    /// A mate names a port the module does not have.
    UnknownPort {
        /// Instance.
        instance: String,
        /// Port name.
        port: String,
    },
    /// A port takes part in more than one mate.
    PortUsedTwice {
        /// Instance.
        instance: String,
        /// Port name.
        port: String,
    },
    /// The mated ports have different interfaces.
    InterfaceMismatch {
        /// Parent end, `instance.port`.
        parent: String,
        /// Its interface.
        parent_interface: String,
        /// Child end.
        child: String,
        /// Its interface.
        child_interface: String,
    },
    /// A mate must run from a parent's output port to a child's input port.
    WrongSide {
        /// `instance.port`.
        port: String,
        /// The side it should be on.
        expected: &'static str,
    },
    /// The key twist matches no pair of keyways.
    BadTwist {
        /// Parent end.
        parent: String,
        /// Child end.
        child: String,
        /// Twist, degrees.
        twist_deg: f64,
    },
    /// The assembly has no base flange, or more than one.
    BaseCount {
        /// How many it has.
        count: usize,
    },
    /// The base flange is carried by another instance.
    BaseHasParent {
        /// The base instance.
        instance: String,
    },
    /// An instance is carried by more than one parent.
    SeveralParents {
        /// Instance.
        instance: String,
    },
    /// Instances that form a cycle of mates.
    Cycle {
        /// The instances on the cycle.
        instances: Vec<String>,
    },
    /// An instance that no chain of mates joins to the base.
    Unreachable {
        /// Instance.
        instance: String,
    },
    /// A layout whose port choices do not all fit together.
    LayoutMismatch {
        /// Element index of the parent.
        element: usize,
        /// Why.
        message: String,
    },
    /// The assembly has no instances.
    Empty,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::UnknownModule { instance, module } => {
                write!(f, "instance `{instance}`: unknown module `{module}`")
            }
            Problem::UnknownInstance { instance } => write!(f, "unknown instance `{instance}`"),
            Problem::UnknownPort { instance, port } => {
                write!(f, "instance `{instance}` has no port `{port}`")
            }
            Problem::PortUsedTwice { instance, port } => {
                write!(f, "port `{instance}.{port}` is used by more than one mate")
            }
            Problem::InterfaceMismatch {
                parent,
                parent_interface,
                child,
                child_interface,
            } => write!(
                f,
                "`{parent}` ({parent_interface}) cannot mate with `{child}` ({child_interface}): interfaces differ"
            ),
            Problem::WrongSide { port, expected } => {
                write!(
                    f,
                    "`{port}` must be an {expected} port at this end of a mate"
                )
            }
            Problem::BadTwist {
                parent,
                child,
                twist_deg,
            } => write!(
                f,
                "key twist {twist_deg} deg between `{parent}` and `{child}` matches no pair of keyways"
            ),
            Problem::BaseCount { count } => {
                write!(
                    f,
                    "an assembly needs exactly one base flange, this one has {count}"
                )
            }
            Problem::BaseHasParent { instance } => {
                write!(
                    f,
                    "base flange `{instance}` cannot be carried by another instance"
                )
            }
            Problem::SeveralParents { instance } => {
                write!(
                    f,
                    "instance `{instance}` is carried by more than one parent"
                )
            }
            Problem::Cycle { instances } => {
                write!(f, "mates form a cycle through {}", instances.join(" -> "))
            }
            Problem::Unreachable { instance } => {
                write!(f, "instance `{instance}` is not joined to the base")
            }
            Problem::LayoutMismatch { element, message } => {
                write!(f, "element {element}: {message}")
            }
            Problem::Empty => write!(f, "the assembly has no instances"),
        }
    }
}

/// A located problem. `source` is where the catalog defines the offending
/// item; it is `None` for assemblies made from an id on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Where in the catalog, if anywhere.
    pub source: Option<Source>,
    /// What.
    pub problem: Problem,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.source {
            Some(s) => write!(f, "{s}: {}", self.problem),
            None => write!(f, "{}", self.problem),
        }
    }
}

/// Why an assembly could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Neither a named assembly, nor a layout id.
    #[error(
        "`{id}` is not a named assembly or an assembly id (LAYOUT:PORTS, e.g. thesis:AA-RR-RR, or LAYOUT#INDEX)"
    )]
    UnknownAssembly {
        /// What was given.
        id: String,
    },
    /// An id that does not parse.
    #[error("assembly id `{id}`: {reason}")]
    BadId {
        /// What was given.
        id: String,
        /// Why.
        reason: String,
    },
    /// A layout the catalog does not have.
    #[error("unknown layout `{name}`")]
    UnknownLayout {
        /// Name.
        name: String,
    },
    /// An enumeration index past the end.
    #[error("index {index} is out of range: layout `{layout}` has {count} port assemblies")]
    IndexOutOfRange {
        /// Layout.
        layout: String,
        /// Index given.
        index: u64,
        /// Count.
        count: u64,
    },
    /// A Timor database that does not fit the Science2019 space, or
    /// settings it cannot take.
    #[error("database `{database}`: {reason}")]
    Space {
        /// The database's name.
        database: String,
        /// Why.
        reason: String,
    },
    /// The graph breaks the assembly rules; every problem found.
    #[error("{}", render(diagnostics))]
    Invalid {
        /// Every problem found.
        diagnostics: Vec<Diagnostic>,
    },
}

fn render(d: &[Diagnostic]) -> String {
    let mut s = format!(
        "{} problem{} in the assembly",
        d.len(),
        if d.len() == 1 { "" } else { "s" }
    );
    for x in d {
        s.push_str("\n  ");
        s.push_str(&x.to_string());
    }
    s
}
