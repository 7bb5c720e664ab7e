//! Folders a command writes (`ros2 -o`, `screen --report`, `experiment
//! thesis --report`): checked and created before any work, and never at
//! the cost of the user's files.
//!
//! Each such folder holds a manifest, `.mrr-manifest`: one line per file
//! the command wrote, its FNV-1a hash and its path. A later run into the
//! same folder
//! - refuses a folder with files and no manifest (mrr did not write it),
//! - refuses when a file it wrote has been edited since (its hash differs),
//! - refuses to write over a file the manifest does not list,
//!
//! unless `--force`; then it removes the files of the manifest (and the
//! folders they leave empty) before writing, so nothing of an earlier
//! robot or report is left behind. A file the manifest does not list is
//! never removed, `--force` or not.

use crate::failure::Failure;
use anyhow::anyhow;
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Component, Path, PathBuf};

/// The manifest's file name.
pub const MANIFEST: &str = ".mrr-manifest";

/// A folder made ready for a command's files.
#[derive(Debug)]
pub struct Folder {
    dir: PathBuf,
    flag: &'static str,
    force: bool,
    /// The files an earlier run wrote, by path inside the folder.
    earlier: BTreeMap<String, u64>,
    manifest: std::fs::File,
}

/// FNV-1a, 64 bits: the manifest's hash (stable across builds, unlike
/// std's hasher).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A relative path without `..` or a root: the only kind a manifest may
/// name, so that no run removes anything outside its folder.
fn inside(rel: &str) -> bool {
    let p = Path::new(rel);
    !rel.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)))
}

/// Every file under `dir`, relative to it, sorted.
fn files_under(dir: &Path) -> Result<Vec<String>, Failure> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let rd = std::fs::read_dir(&d).map_err(|e| Failure::read(&d, e))?;
        for entry in rd {
            let entry = entry.map_err(|e| Failure::read(&d, e))?;
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if let Ok(rel) = path.strip_prefix(dir) {
                out.push(rel.to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    Ok(out)
}

fn read_manifest(path: &Path) -> Result<BTreeMap<String, u64>, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| Failure::read(path, e))?;
    let mut m = BTreeMap::new();
    for line in text.lines() {
        if let Some((h, rel)) = line.split_once("  ")
            && let Ok(h) = u64::from_str_radix(h, 16)
            && inside(rel)
        {
            m.insert(rel.to_owned(), h);
        }
    }
    Ok(m)
}

/// At most `n` names, then how many more.
fn some(names: &[String], n: usize) -> String {
    let mut s = names
        .iter()
        .take(n)
        .map(|x| format!("`{x}`"))
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > n {
        s.push_str(&format!(" and {} more", names.len() - n));
    }
    s
}

impl Folder {
    /// Check `dir` for the option `flag` and make it ready: created when
    /// missing; refused when it holds files mrr did not write or edited
    /// since, unless `force`; the earlier run's files removed.
    pub fn prepare(dir: &Path, flag: &'static str, force: bool) -> Result<Folder, Failure> {
        let shown = dir.display();
        if dir.exists() && !dir.is_dir() {
            return Err(anyhow!("{flag} `{shown}` is a file, not a folder").into());
        }
        let mpath = dir.join(MANIFEST);
        let earlier = if mpath.is_file() {
            read_manifest(&mpath)?
        } else {
            BTreeMap::new()
        };
        if dir.is_dir() {
            let present = files_under(dir)?;
            if !mpath.is_file() && !present.is_empty() && !force {
                return Err(anyhow!(
                    "{flag} `{shown}` holds files mrr did not write ({}); give a new or empty folder, or --force to write beside them (mrr removes only files it wrote)",
                    some(&present, 3)
                )
                .into());
            }
            let edited: Vec<String> = earlier
                .iter()
                .filter(|(rel, h)| std::fs::read(dir.join(rel)).is_ok_and(|b| fnv1a(&b) != **h))
                .map(|(rel, _)| rel.clone())
                .collect();
            if !edited.is_empty() && !force {
                return Err(anyhow!(
                    "{flag} `{shown}`: {} changed since mrr wrote it; move the changes elsewhere, or --force to replace them",
                    some(&edited, 5)
                )
                .into());
            }
        }
        std::fs::create_dir_all(dir).map_err(|e| Failure::write(dir, e))?;
        // The earlier run's files go now, so that none is left behind;
        // the folders they leave empty go with them.
        for rel in earlier.keys() {
            let p = dir.join(rel);
            match std::fs::remove_file(&p) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(Failure::write(&p, e));
                }
                _ => {}
            }
            let mut parent = p.parent();
            while let Some(d) = parent.filter(|d| *d != dir) {
                if std::fs::remove_dir(d).is_err() {
                    break;
                }
                parent = d.parent();
            }
        }
        let manifest = std::fs::File::create(&mpath).map_err(|e| Failure::write(&mpath, e))?;
        Ok(Folder {
            dir: dir.to_path_buf(),
            flag,
            force,
            earlier,
            manifest,
        })
    }

    /// Write `text` to `rel` inside the folder, and list it in the
    /// manifest. A file there that no run of mrr wrote is refused, unless
    /// `--force`.
    pub fn write(&mut self, rel: &str, text: &str) -> Result<(), Failure> {
        if !inside(rel) {
            return Err(Failure::internal(anyhow!(
                "`{rel}` is not a path inside a folder"
            )));
        }
        let path = self.dir.join(rel);
        if path.exists() && !self.force && !self.earlier.contains_key(rel) {
            return Err(anyhow!(
                "{} `{}`: `{rel}` is there and mrr did not write it; move it away, or --force to replace it",
                self.flag,
                self.dir.display()
            )
            .into());
        }
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Failure::write(parent, e))?;
        }
        std::fs::write(&path, text).map_err(|e| Failure::write(&path, e))?;
        let line = format!("{:016x}  {rel}\n", fnv1a(text.as_bytes()));
        self.manifest
            .write_all(line.as_bytes())
            .map_err(|e| Failure::write(&self.dir.join(MANIFEST), e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // From the FNV reference (isthe.com/chongo/tech/comp/fnv).
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn manifest_paths_stay_inside() {
        assert!(inside("config/a.yaml"));
        assert!(!inside("../a"));
        assert!(!inside("/etc/passwd"));
        assert!(!inside(""));
    }
}
