//! The one seam between errors and exit codes: every failure of a command
//! is a [`Failure`] of one kind, and each library error is given its kind
//! here, by what went wrong, never by where it surfaced. docs/cli.md
//! ("Exit codes") lists the same table.
//!
//! | kind | code |
//! |---|---|
//! | [`Failure::Internal`] | 1 |
//! | [`Failure::Input`] | 2 |
//! | [`Failure::Reaction`] | 3 |
//! | [`Failure::NotStarted`] | 4 |
//! | [`Failure::NotFound`] | 5 |
//! | [`Failure::Io`] | 6 |

use std::io::ErrorKind;
use std::path::Path;

/// A failure, classified for the exit code.
#[derive(Debug)]
pub enum Failure {
    /// Something failed that input cannot explain: exit 1.
    Internal(anyhow::Error),
    /// The user's input is wrong, or the request impossible: exit 2.
    Input(anyhow::Error),
    /// A run ended in a safety reaction; its report was printed: exit 3.
    Reaction(anyhow::Error),
    /// A run could not start (a failed boot, no drive answering, a bus
    /// that cannot be reached or an address that cannot be bound): exit 4.
    NotStarted(anyhow::Error),
    /// A search found nothing (`mrr ik` with no solution); its report was
    /// printed: exit 5.
    NotFound(anyhow::Error),
    /// The environment failed: a file or stream that cannot be written (a
    /// full disk, a closed or full standard output, no permission), or an
    /// input that exists but cannot be read: exit 6.
    Io(anyhow::Error),
}

impl Failure {
    /// An internal failure from any error.
    pub fn internal(e: impl Into<anyhow::Error>) -> Failure {
        Failure::Internal(e.into())
    }

    /// The exit code of this kind, and its error.
    pub fn into_parts(self) -> (u8, anyhow::Error) {
        match self {
            Failure::Internal(e) => (1, e),
            Failure::Input(e) => (2, e),
            Failure::Reaction(e) => (3, e),
            Failure::NotStarted(e) => (4, e),
            Failure::NotFound(e) => (5, e),
            Failure::Io(e) => (6, e),
        }
    }

    /// The error, whatever its kind.
    pub fn error(&self) -> &anyhow::Error {
        match self {
            Failure::Internal(e)
            | Failure::Input(e)
            | Failure::Reaction(e)
            | Failure::NotStarted(e)
            | Failure::NotFound(e)
            | Failure::Io(e) => e,
        }
    }

    /// Reading `path` failed: a path that names no file is the user's
    /// input (exit 2), any other failure the environment's (exit 6).
    pub fn read(path: &Path, e: std::io::Error) -> Failure {
        let what = format!("cannot read `{}`", path.display());
        match e.kind() {
            ErrorKind::NotFound | ErrorKind::IsADirectory | ErrorKind::NotADirectory => {
                Failure::Input(anyhow::Error::new(e).context(what))
            }
            _ => Failure::Io(anyhow::Error::new(e).context(what)),
        }
    }

    /// Writing or creating `path` failed (exit 6).
    pub fn write(path: &Path, e: std::io::Error) -> Failure {
        Failure::Io(anyhow::Error::new(e).context(format!("cannot write `{}`", path.display())))
    }
}

/// The CLI's own messages about the user's input (`anyhow!(...)`): exit 2.
impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Input(e)
    }
}

/// Catalog files: one that cannot be read is the environment's, unless the
/// path names nothing; an invalid one is input.
impl From<mrr_catalog::Error> for Failure {
    fn from(e: mrr_catalog::Error) -> Self {
        let kind = match &e {
            mrr_catalog::Error::Io { source, .. } => Some(source.kind()),
            _ => None,
        };
        let missing = matches!(
            kind,
            None | Some(ErrorKind::NotFound | ErrorKind::IsADirectory | ErrorKind::NotADirectory)
        );
        if !missing {
            return Failure::Io(e.into());
        }
        // The catalog's messages show no file's contents (a file that is no
        // catalog, such as /etc/passwd, is said to be none).
        Failure::Input(e.into())
    }
}

/// Names, ids and layouts that do not resolve are input.
impl From<mrr_assembly::Error> for Failure {
    fn from(e: mrr_assembly::Error) -> Self {
        Failure::Input(e.into())
    }
}

/// An assembly the kinematics cannot model, or joint values outside it.
impl From<mrr_kinematics::Error> for Failure {
    fn from(e: mrr_kinematics::Error) -> Self {
        Failure::Input(e.into())
    }
}

/// A simulated state that turned non-finite is internal (docs/cli.md);
/// every other dynamics error is about the request.
impl From<mrr_dynamics::Error> for Failure {
    fn from(e: mrr_dynamics::Error) -> Self {
        match e {
            e @ mrr_dynamics::Error::NonFinite { .. } => Failure::Internal(e.into()),
            e => Failure::Input(e.into()),
        }
    }
}

impl From<mrr_control::Error> for Failure {
    fn from(e: mrr_control::Error) -> Self {
        match e {
            mrr_control::Error::Dynamics(d) => d.into(),
            e => Failure::Input(e.into()),
        }
    }
}

impl From<mrr_screening::Error> for Failure {
    fn from(e: mrr_screening::Error) -> Self {
        Failure::Input(e.into())
    }
}

/// Shards that do not make one whole are input.
impl From<mrr_screening::shard::MergeError> for Failure {
    fn from(e: mrr_screening::shard::MergeError) -> Self {
        Failure::Input(e.into())
    }
}

/// A Parquet file that does not read as a shard is input.
#[cfg(feature = "parquet")]
impl From<mrr_screening::parquet::Error> for Failure {
    fn from(e: mrr_screening::parquet::Error) -> Self {
        Failure::Input(e.into())
    }
}

/// A document that cannot be written is the environment's; settings the
/// package cannot take are input.
impl From<mrr_urdf::Error> for Failure {
    fn from(e: mrr_urdf::Error) -> Self {
        match e {
            e @ mrr_urdf::Error::Write { .. } => Failure::Io(e.into()),
            e => Failure::Input(e.into()),
        }
    }
}

impl From<mrr_experiment::Error> for Failure {
    fn from(e: mrr_experiment::Error) -> Self {
        match e {
            mrr_experiment::Error::Dynamics(d) => d.into(),
            mrr_experiment::Error::Control(c) => c.into(),
            e => Failure::Input(e.into()),
        }
    }
}

/// A transport that failed mid-run is internal; anything else the nodes
/// refuse is the request's.
impl From<mrr_nodes::Error> for Failure {
    fn from(e: mrr_nodes::Error) -> Self {
        match e {
            e @ mrr_nodes::Error::Transport(_) => Failure::Internal(e.into()),
            mrr_nodes::Error::Dynamics(d) => d.into(),
            mrr_nodes::Error::Control(c) => c.into(),
            e => Failure::Input(e.into()),
        }
    }
}

/// A chart that cannot be drawn is internal: the data came from us.
impl From<mrr_report::Error> for Failure {
    fn from(e: mrr_report::Error) -> Self {
        Failure::Internal(e.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_input_is_input_and_a_failed_write_is_io() {
        let p = Path::new("x");
        let (code, _) = Failure::read(p, ErrorKind::NotFound.into()).into_parts();
        assert_eq!(code, 2);
        let (code, _) = Failure::read(p, ErrorKind::PermissionDenied.into()).into_parts();
        assert_eq!(code, 6);
        let (code, _) = Failure::write(p, ErrorKind::StorageFull.into()).into_parts();
        assert_eq!(code, 6);
    }
}
