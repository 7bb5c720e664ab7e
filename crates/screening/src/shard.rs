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
    /// Payload of the torque check, kg; `None`: the task's payload, or
    /// none when the task names none.
    #[serde(default)]
    pub payload_kg: Option<f64>,
    /// Random samples of the coarse rank stage (0: off).
    #[serde(default)]
    pub coarse: usize,
    /// Key twists searched, one mate at a time, where the layout's are
    /// rejected.
    #[serde(default)]
    pub twist_search: bool,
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

/// What `--shard` names: a fixed `K/N`, or `auto`, the index a job
/// scheduler gives each task of an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardSpec {
    /// `K/N`.
    Fixed(Shard),
    /// `auto`: see [`Shard::from_scheduler`].
    Auto,
}

impl FromStr for ShardSpec {
    type Err = Error;
    fn from_str(s: &str) -> Result<ShardSpec, Error> {
        if s.trim() == "auto" {
            Ok(ShardSpec::Auto)
        } else {
            s.parse().map(ShardSpec::Fixed)
        }
    }
}

impl Shard {
    /// This task's shard from a job scheduler's environment, read through
    /// `var` (the caller passes `std::env::var`, tests a table):
    /// - **Slurm job arrays**: `SLURM_ARRAY_TASK_ID` among
    ///   `SLURM_ARRAY_TASK_MIN..=SLURM_ARRAY_TASK_MAX` (or
    ///   `SLURM_ARRAY_TASK_COUNT` tasks from the minimum, 0 without one):
    ///   K = id - min + 1, N = the count. A stepped array
    ///   (`SLURM_ARRAY_TASK_STEP` other than 1) is refused: its ids do not
    ///   number the shards.
    /// - **Kubernetes Indexed Jobs**: `JOB_COMPLETION_INDEX` (from 0), with
    ///   N from `shards` (`--shards`, the Job's `completions`).
    ///
    /// `shards`, when given with Slurm, must equal the array's count.
    pub fn from_scheduler(
        var: &dyn Fn(&str) -> Option<String>,
        shards: Option<u64>,
    ) -> Result<Shard, Error> {
        let bad = |why: String| Error::Config { name: "shard", why };
        let num = |name: &str| -> Result<Option<u64>, Error> {
            var(name)
                .map(|v| {
                    v.trim()
                        .parse::<u64>()
                        .map_err(|_| bad(format!("auto: {name}=`{v}` is not a whole number")))
                })
                .transpose()
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            if let Some(step) = num("SLURM_ARRAY_TASK_STEP")?
                && step != 1
            {
                return Err(bad(format!(
                    "auto: SLURM_ARRAY_TASK_STEP={step}; shards need a contiguous array (--array=1-N)"
                )));
            }
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let count = match (num("SLURM_ARRAY_TASK_COUNT")?, num("SLURM_ARRAY_TASK_MAX")?) {
                (Some(c), _) => c,
                (None, Some(max)) if max >= min => max - min + 1,
                _ => {
                    return Err(bad(
                        "auto: SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor SLURM_ARRAY_TASK_MAX".into(),
                    ));
                }
            };
            if id < min || id - min >= count {
                return Err(bad(format!(
                    "auto: SLURM_ARRAY_TASK_ID={id} is outside the array's {count} tasks from {min}"
                )));
            }
            if let Some(n) = shards
                && n != count
            {
                return Err(bad(format!(
                    "auto: --shards {n}, but the Slurm array has {count} tasks"
                )));
            }
            return Shard::new(id - min + 1, count);
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let Some(n) = shards else {
                return Err(bad(
                    "auto: JOB_COMPLETION_INDEX is set; give the Job's completions as --shards N"
                        .into(),
                ));
            };
            if index >= n {
                return Err(bad(format!(
                    "auto: JOB_COMPLETION_INDEX={index} with --shards {n}: the index must be below N"
                )));
            }
            return Shard::new(index + 1, n);
        }
        Err(bad(
            "auto: no scheduler index (SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX) in the environment"
                .into(),
        ))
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

/// One class of a streamed merge: its name (the id of its first member)
/// and how many assemblies it holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClassSize {
    /// The id of its first member (lowest index).
    pub name: String,
    /// Members.
    pub size: usize,
}

/// A merge of shards that streams: results go in one at a time in index
/// order ([`Merger::push`]) and come out classified, as [`merge`] and
/// [`crate::classify`] would give them. It holds one key, name and count
/// per class, the index ranges missing so far, and the accepted results
/// (for the ranking, without their samples): its memory grows with the
/// classes and the accepted, not with the assemblies.
#[derive(Debug)]
pub struct Merger {
    settings: Settings,
    next: u64,
    held: usize,
    missing: Vec<Range<u64>>,
    classes: crate::Classifier,
    sizes: Vec<usize>,
    keep_accepted: bool,
    accepted: Vec<AssemblyResult>,
}

/// What a streamed merge ends with.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The classes, in order of their first member.
    pub classes: Vec<ClassSize>,
    /// The accepted results, in index order, without their samples (none
    /// unless kept).
    pub accepted: Vec<AssemblyResult>,
}

impl Merger {
    /// A merge of shards screened with `settings`; `keep_accepted` keeps
    /// the accepted results for a ranking.
    pub fn new(settings: Settings, keep_accepted: bool) -> Merger {
        Merger {
            keep_accepted,
            settings,
            next: 0,
            held: 0,
            missing: Vec::new(),
            classes: crate::Classifier::default(),
            sizes: Vec::new(),
            accepted: Vec::new(),
        }
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The next result, with an index above the last one's; it comes back
    /// classified. An index at or below the last is an assembly twice (or
    /// shards out of order), one past the layout is another layout's; a
    /// gap is held as missing and reported by [`Merger::finish`].
    pub fn push(&mut self, mut r: AssemblyResult) -> Result<AssemblyResult, MergeError> {
        if r.index < self.next {
            return Err(MergeError::Twice { index: r.index });
        }
        if r.index >= self.settings.count {
            return Err(MergeError::Beyond {
                index: r.index,
                count: self.settings.count,
            });
        }
        if r.index > self.next {
            self.missing.push(self.next..r.index);
        }
        self.next = r.index + 1;
        self.held += 1;
        let c = self.classes.assign(&mut r);
        if c == self.sizes.len() {
            self.sizes.push(0);
        }
        self.sizes[c] += 1;
        if self.keep_accepted && r.verdict == crate::Verdict::Accept {
            let mut kept = r.clone();
            kept.samples.clear();
            self.accepted.push(kept);
        }
        Ok(r)
    }

    /// The classes and the accepted, or the index ranges no shard held.
    pub fn finish(mut self) -> Result<Merged, MergeError> {
        if self.next < self.settings.count {
            self.missing.push(self.next..self.settings.count);
        }
        if !self.missing.is_empty() {
            return Err(MergeError::Missing {
                held: self.held,
                count: self.settings.count,
                missing: self.missing,
            });
        }
        let classes = self
            .classes
            .names()
            .iter()
            .zip(&self.sizes)
            .map(|(name, &size)| ClassSize {
                name: name.clone(),
                size,
            })
            .collect();
        Ok(Merged {
            classes,
            accepted: self.accepted,
        })
    }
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

#[cfg(test)]
mod scheduler_tests {
    use super::Shard;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| (*v).to_owned())
        }
    }

    #[test]
    fn slurm_and_kubernetes_indices_become_shards() {
        let one = |v: &[(&str, &str)], n| Shard::from_scheduler(&env(v), n);
        // --array=1-8, task 3.
        let s = one(
            &[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_MAX", "8"),
                ("SLURM_ARRAY_TASK_COUNT", "8"),
            ],
            None,
        )
        .unwrap();
        assert_eq!((s.k, s.n), (3, 8));
        // --array=0-3, task 0, counted from MIN/MAX alone.
        let s = one(
            &[
                ("SLURM_ARRAY_TASK_ID", "0"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "3"),
            ],
            Some(4),
        )
        .unwrap();
        assert_eq!((s.k, s.n), (1, 4));
        // An Indexed Job of 5 completions, index 4.
        let s = one(&[("JOB_COMPLETION_INDEX", "4")], Some(5)).unwrap();
        assert_eq!((s.k, s.n), (5, 5));
        // Refused, each with the variable named.
        for (vars, n, want) in [
            (&[][..], None, "no scheduler index"),
            (&[("JOB_COMPLETION_INDEX", "2")][..], None, "--shards"),
            (&[("JOB_COMPLETION_INDEX", "5")][..], Some(5), "below N"),
            (
                &[("JOB_COMPLETION_INDEX", "x")][..],
                Some(5),
                "JOB_COMPLETION_INDEX=`x`",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "2"),
                    ("SLURM_ARRAY_TASK_MAX", "3"),
                    ("SLURM_ARRAY_TASK_STEP", "2"),
                ][..],
                None,
                "STEP=2",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "9"),
                    ("SLURM_ARRAY_TASK_MIN", "1"),
                    ("SLURM_ARRAY_TASK_COUNT", "8"),
                ][..],
                None,
                "outside",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "2"),
                    ("SLURM_ARRAY_TASK_COUNT", "8"),
                ][..],
                Some(4),
                "8 tasks",
            ),
            (&[("SLURM_ARRAY_TASK_ID", "2")][..], None, "neither"),
        ] {
            let e = one(vars, n).unwrap_err().to_string();
            assert!(e.contains(want), "{vars:?}: {e}");
        }
    }
}
