//! `screen --shard` files and `screen merge`: JSON lines or Parquet, out
//! and back in.

use super::finish;
use crate::args::Global;
use crate::failure::Failure;
use crate::input::read_text;
use crate::output::{stdout, stdout_failed, write_file};
use anyhow::{Context, anyhow};
use mrr_screening::shard::{Header, ShardFile};
use mrr_screening::{AssemblyResult, Settings, Shard, Weights};
use std::path::{Path, PathBuf};

/// Where `--out` writes a shard, by the file's ending; refused up front
/// when the ending is neither, or Parquet was left out of this build.
pub enum ShardOut {
    JsonLines(PathBuf),
    Parquet(PathBuf),
}

impl ShardOut {
    pub fn of(path: &Path) -> Result<ShardOut, Failure> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("jsonl") => Ok(ShardOut::JsonLines(path.to_owned())),
            Some("parquet") if cfg!(feature = "parquet") => Ok(ShardOut::Parquet(path.to_owned())),
            Some("parquet") => Err(anyhow!(
                "--out {}: this mrr was built without Parquet; build it with `--features parquet`, or write `.jsonl`",
                path.display()
            )
            .into()),
            _ => Err(anyhow!(
                "--out {}: the file must end in `.parquet` or `.jsonl`",
                path.display()
            )
            .into()),
        }
    }
}

/// A shard: its header, then its results, as JSON lines on standard output
/// or in a file, or as Parquet. Each row's `verdict` is its own, before
/// duplicates, and it carries its `class_key`.
pub fn write_shard(
    s: &Shard,
    settings: Settings,
    results: &[AssemblyResult],
    out: Option<&ShardOut>,
) -> Result<(), Failure> {
    let header = Header {
        shard: s.to_string(),
        settings,
    };
    let rows: Vec<AssemblyResult> = results
        .iter()
        .map(|r| AssemblyResult {
            verdict: mrr_screening::shard_verdict(r),
            ..r.clone()
        })
        .collect();
    if let Some(ShardOut::Parquet(path)) = out {
        return write_parquet(path, &header, &rows);
    }
    #[derive(serde::Serialize)]
    struct Row<'a> {
        #[serde(flatten)]
        result: &'a AssemblyResult,
        class_key: String,
    }
    let mut text = serde_json::to_string(&header).map_err(Failure::internal)?;
    text.push('\n');
    for r in &rows {
        let row = Row {
            result: r,
            class_key: mrr_screening::class_key(r),
        };
        text.push_str(&serde_json::to_string(&row).map_err(Failure::internal)?);
        text.push('\n');
    }
    match out {
        Some(ShardOut::JsonLines(path)) => write_file(path, &text),
        _ => stdout(&text),
    }
}

#[cfg(feature = "parquet")]
fn write_parquet(path: &Path, header: &Header, rows: &[AssemblyResult]) -> Result<(), Failure> {
    let file = std::fs::File::create(path).map_err(|e| Failure::write(path, e))?;
    mrr_screening::parquet::write(std::io::BufWriter::new(file), header, rows).map_err(|e| {
        Failure::Io(anyhow::Error::new(e).context(format!("cannot write `{}`", path.display())))
    })
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(path: &Path, _: &Header, _: &[AssemblyResult]) -> Result<(), Failure> {
    // ShardOut::of has refused it already; this is the same answer.
    ShardOut::of(path).map(|_| ())
}

#[cfg(feature = "parquet")]
fn read_parquet(f: &Path) -> Result<ShardFile, Failure> {
    let file = std::fs::File::open(f).map_err(|e| Failure::read(f, e))?;
    Ok(mrr_screening::parquet::read(
        &f.display().to_string(),
        file,
    )?)
}

#[cfg(not(feature = "parquet"))]
fn read_parquet(f: &Path) -> Result<ShardFile, Failure> {
    Err(anyhow!(
        "{}: this mrr was built without Parquet; build it with `--features parquet`",
        f.display()
    )
    .into())
}

/// Read one shard file: Parquet, or JSON lines (its header line and one
/// result per line).
fn read_shard(f: &Path) -> Result<ShardFile, Failure> {
    if f.extension().and_then(|e| e.to_str()) == Some("parquet") {
        return read_parquet(f);
    }
    let text = read_text(f)?;
    let name = f.display().to_string();
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, head) = lines
        .next()
        .ok_or_else(|| anyhow!("{name}:1: empty shard file"))?;
    let header: Header =
        serde_json::from_str(head).with_context(|| format!("{name}:1: not a shard header"))?;
    let mut results = Vec::new();
    for (i, l) in lines {
        results.push(
            serde_json::from_str(l)
                .with_context(|| format!("{name}:{}: not an assembly result", i + 1))?,
        );
    }
    Ok(ShardFile {
        name,
        header,
        results,
    })
}

/// A shard's results as they are read.
type Rows = Box<dyn Iterator<Item = Result<AssemblyResult, Failure>>>;

/// Open one shard file without reading its results: its header and an
/// iterator over them (JSON lines one line at a time, Parquet one row
/// group at a time).
fn open_shard(f: &Path) -> Result<(Header, Rows), Failure> {
    let name = f.display().to_string();
    let file = std::fs::File::open(f).map_err(|e| Failure::read(f, e))?;
    if f.extension().and_then(|e| e.to_str()) == Some("parquet") {
        return open_parquet(&name, file);
    }
    use std::io::BufRead as _;
    let mut lines = std::io::BufReader::new(file)
        .lines()
        .enumerate()
        .filter(|(_, l)| l.as_ref().map_or(true, |l| !l.trim().is_empty()));
    let head = match lines.next() {
        Some((_, l)) => l.map_err(|e| Failure::read(f, e))?,
        None => return Err(anyhow!("{name}:1: empty shard file").into()),
    };
    let header: Header =
        serde_json::from_str(&head).with_context(|| format!("{name}:1: not a shard header"))?;
    let rows = lines.map(move |(i, l)| -> Result<AssemblyResult, Failure> {
        let l = l.map_err(|e| Failure::read(Path::new(&name), e))?;
        Ok(serde_json::from_str(&l)
            .with_context(|| format!("{name}:{}: not an assembly result", i + 1))?)
    });
    Ok((header, Box::new(rows)))
}

#[cfg(feature = "parquet")]
fn open_parquet(name: &str, file: std::fs::File) -> Result<(Header, Rows), Failure> {
    let (header, rows) = mrr_screening::parquet::open(name, file)?;
    Ok((header, Box::new(rows.map(|r| r.map_err(Failure::from)))))
}

#[cfg(not(feature = "parquet"))]
fn open_parquet(name: &str, _: std::fs::File) -> Result<(Header, Rows), Failure> {
    Err(
        anyhow!("{name}: this mrr was built without Parquet; build it with `--features parquet`")
            .into(),
    )
}

/// `screen merge --lines`: the shards streamed in index order through a
/// [`mrr_screening::shard::Merger`], each result written as it comes.
pub fn merge_lines(rank: Option<Weights>, files: &[PathBuf]) -> Result<(), Failure> {
    use mrr_screening::shard::{MergeError, Merger};
    use std::io::Write as _;
    let mut opened = Vec::with_capacity(files.len());
    for f in files {
        let (header, rows) = open_shard(f)?;
        opened.push((f.display().to_string(), header, rows));
    }
    let Some(first) = opened.first() else {
        return Err(MergeError::NoFiles.into());
    };
    let settings = first.1.settings.clone();
    for (name, h, _) in &opened {
        if h.settings != settings {
            return Err(MergeError::Settings {
                file: name.clone(),
                shard: h.shard.clone(),
            }
            .into());
        }
    }
    // In the order of the ranges the headers name; the merger checks the
    // indices themselves.
    let start = |h: &Header| -> u64 {
        h.shard
            .parse::<Shard>()
            .map_or(0, |s| s.range(settings.count).start)
    };
    opened.sort_by_key(|(_, h, _)| start(h));
    let mut merger = Merger::new(settings.clone(), rank.is_some());
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut line = |v: &dyn erased::Line| -> Result<(), Failure> {
        let text = v.json().map_err(Failure::internal)?;
        match writeln!(out, "{text}") {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(stdout_failed(e)),
            _ => Ok(()),
        }
    };
    line(&serde_json::json!({
        "layout": settings.layout,
        "samples": settings.samples,
        "settings": settings,
    }))?;
    for (_, _, rows) in opened {
        for r in rows {
            let mut r = merger.push(r?)?;
            r.samples.clear();
            line(&r)?;
        }
    }
    let merged = merger.finish()?;
    let ranking = rank.map(|w| mrr_screening::rank_accepted(&merged.accepted, &w));
    let mut tail = serde_json::json!({ "classes": merged.classes });
    if let Some(r) = ranking {
        tail["ranking"] = serde_json::to_value(r).map_err(Failure::internal)?;
    }
    line(&tail)?;
    match out.flush() {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(stdout_failed(e)),
        _ => Ok(()),
    }
}

/// Lines of `merge_lines`: anything serializable, behind one object-safe
/// trait so that one closure writes them all.
mod erased {
    pub trait Line {
        fn json(&self) -> serde_json::Result<String>;
    }
    impl<T: serde::Serialize> Line for T {
        fn json(&self) -> serde_json::Result<String> {
            serde_json::to_string(self)
        }
    }
}

pub fn merge(g: &Global, rank: Option<Weights>, files: &[PathBuf]) -> Result<(), Failure> {
    let shards = files
        .iter()
        .map(|f| read_shard(f))
        .collect::<Result<Vec<_>, _>>()?;
    let (st, results) = mrr_screening::shard::merge(shards)?;
    finish(g, st, results, rank, |_| Ok(()))
}
