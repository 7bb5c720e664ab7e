//! Screening in shards: a layout's index range cut into `N` contiguous
//! parts ([`Shard`], `K/N`), each screened on its own and written as JSON
//! lines (a [`Header`] with the [`Settings`], then one unclassified
//! [`AssemblyResult`] per line), and [`merge`], which checks that the
//! shards agree and cover the layout exactly once. Classification after
//! the merge equals that of one whole run.

use crate::{AssemblyResult, Error};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Range;
use std::str::FromStr;

/// The settings a result depends on; shards must agree on them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Layout name.
    pub layout: String,
    /// Joint-space samples per assembly.
    pub samples: usize,
    /// Task rows asked for (`position`, `pose`), or the default by joints.
    pub task: Option<String>,
    /// Task points (a catalog task name or `none`).
    pub task_points: String,
    /// Self-collision checked.
    pub collision: bool,
    /// Voxel edge, m.
    pub voxel: f64,
    /// Near-singular threshold of the inverse condition number.
    pub near_singular: f64,
    /// Payload of the torque check, kg.
    #[serde(default)]
    pub payload_kg: f64,
    /// Port assemblies of the layout.
    pub count: u64,
}

/// The first line of a shard file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// `K/N`.
    pub shard: String,
    /// What it was screened with.
    pub settings: Settings,
}

/// The `K`-th (1-based) of `N` contiguous index ranges: `K/N`.
///
/// ```
/// let s: mrr_screening::Shard = "2/3".parse().unwrap();
/// assert_eq!(s.range(64), 21..42);
/// assert!("4/3".parse::<mrr_screening::Shard>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based index.
    pub k: u64,
    /// Number of shards.
    pub n: u64,
}

impl Shard {
    /// A shard, `1 <= k <= n`.
    pub fn new(k: u64, n: u64) -> Result<Shard, Error> {
        if n == 0 || k == 0 || k > n {
            return Err(Error::Config {
                name: "shard",
                why: format!("{k}/{n}: K must be in 1..=N"),
            });
        }
        Ok(Shard { k, n })
    }

    /// Its index range of `0..count`.
    pub fn range(&self, count: u64) -> Range<u64> {
        count * (self.k - 1) / self.n..count * self.k / self.n
    }
}

impl FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Shard, Error> {
        let bad = || Error::Config {
            name: "shard",
            why: format!("`{s}` is not K/N with whole numbers, e.g. 2/4"),
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k = k.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(k, n)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// One shard file as read: its name, header and results.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardFile {
    /// File name, for messages.
    pub name: String,
    /// Its header.
    pub header: Header,
    /// Its results, unclassified.
    pub results: Vec<AssemblyResult>,
}

/// Why shards could not be merged; each names the file and line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// No file was given.
    #[error("no shard files")]
    NoFiles,
    /// A shard was screened with other settings than the first file.
    #[error("{file}:1: shard {shard} was screened with other settings than the first file")]
    Settings {
        /// File name.
        file: String,
        /// Its `K/N`.
        shard: String,
    },
    /// An assembly appears in two shards.
    #[error("the shards do not cover the layout once: assembly {index} appears twice")]
    Twice {
        /// Enumeration index.
        index: u64,
    },
    /// A result whose index is past the layout's count: a shard of another layout.
    #[error("assembly {index} is past the layout's {count} port assemblies")]
    Beyond {
        /// Enumeration index.
        index: u64,
        /// The layout's count.
        count: u64,
    },
    /// Index ranges no shard holds.
    #[error("the shards hold {held} of {count} assemblies: missing {}", ranges(.missing))]
    Missing {
        /// Assemblies held.
        held: usize,
        /// The layout's count.
        count: u64,
        /// Missing index ranges.
        missing: Vec<Range<u64>>,
    },
}

fn ranges(r: &[Range<u64>]) -> String {
    r.iter()
        .map(|r| {
            if r.end == r.start + 1 {
                r.start.to_string()
            } else {
                format!("{}..={}", r.start, r.end - 1)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The ranges of `0..count` that sorted, distinct `indices` (all below
/// `count`) leave out.
fn gaps(indices: impl Iterator<Item = u64>, count: u64) -> Vec<Range<u64>> {
    let mut missing = Vec::new();
    let mut next = 0;
    for i in indices.chain(std::iter::once(count)) {
        if i > next {
            missing.push(next..i);
        }
        next = i + 1;
    }
    missing
}

/// Merge shards, in any order: the common settings and every result in
/// index order, or the first problem (settings that differ, an assembly
/// twice, the index ranges no shard holds).
pub fn merge(files: Vec<ShardFile>) -> Result<(Settings, Vec<AssemblyResult>), MergeError> {
    let mut settings: Option<Settings> = None;
    let mut results: Vec<AssemblyResult> = Vec::new();
    for f in files {
        match &settings {
            None => settings = Some(f.header.settings),
            Some(s) if *s != f.header.settings => {
                return Err(MergeError::Settings {
                    file: f.name,
                    shard: f.header.shard,
                });
            }
            Some(_) => {}
        }
        results.extend(f.results);
    }
    let st = settings.ok_or(MergeError::NoFiles)?;
    results.sort_by_key(|r| r.index);
    if let Some(w) = results.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(MergeError::Twice { index: w[0].index });
    }
    if let Some(r) = results.last().filter(|r| r.index >= st.count) {
        return Err(MergeError::Beyond {
            index: r.index,
            count: st.count,
        });
    }
    let missing = gaps(results.iter().map(|r| r.index), st.count);
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            held: results.len(),
            count: st.count,
            missing,
        });
    }
    Ok((st, results))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_ranges_are_named() {
        assert_eq!(ranges(&[0..1, 5..9]), "0, 5..=8");
        assert_eq!(gaps([1, 2, 3, 9].into_iter(), 10), [0..1, 4..9]);
        assert_eq!(gaps([0, 1, 2].into_iter(), 3), []);
        assert_eq!(
            gaps([].into_iter(), 2),
            vec![std::ops::Range { start: 0, end: 2 }]
        );
        let s: Shard = "3/3".parse().unwrap();
        assert_eq!(s.range(64), 42..64);
        for bad in ["0/3", "3/0", "x/2", "1", "1/2/3"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
