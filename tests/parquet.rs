//! Parquet shards (cargo feature `parquet`): `screen --shard K/N --out
//! F.parquet` writes them, `screen merge` reads them to the same result as
//! JSON-lines shards and as one unsharded run, and an independent reader
//! (pyarrow) groups their rows by `class_key` into the same classes.
//!
//! Run by `.ci/run` as `cargo test -p mrr --features parquet --test parquet`;
//! pyarrow is installed there. Without it, the pyarrow test says so and
//! passes, except under CI.

mod common;
use common::mrr;

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("mrr-parquet-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&p).unwrap();
    p
}

const BASE: &[&str] = &["screen", "--layout", "thesis", "--samples", "64"];

/// Write the shards `1/n..n/n` of `thesis` as `ext` files in `dir`.
fn shards(dir: &std::path::Path, n: usize, ext: &str) -> Vec<String> {
    (1..=n)
        .map(|k| {
            let f = dir.join(format!("shard{k}.{ext}")).display().to_string();
            let s = format!("{k}/{n}");
            let mut args = BASE.to_vec();
            args.extend(["--shard", &s, "--out", &f]);
            let (code, out, err) = mrr(&args);
            assert_eq!(code, 0, "{err}");
            assert!(out.is_empty(), "--out writes nothing to standard output");
            f
        })
        .collect()
}

fn merge(files: &[String]) -> String {
    let mut args = vec!["screen", "merge"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--format", "json"]);
    let (code, out, err) = mrr(&args);
    assert_eq!(code, 0, "{err}");
    out
}

#[test]
fn parquet_shards_merge_to_the_unsharded_run() {
    let dir = tmp("merge");
    let (code, whole, err) = mrr(&[BASE, &["--format", "json"][..]].concat());
    assert_eq!(code, 0, "{err}");
    let mut pq = shards(&dir, 3, "parquet");
    pq.reverse();
    assert_eq!(merge(&pq), whole, "Parquet shards, in any order");
    let jl = shards(&dir, 3, "jsonl");
    assert_eq!(merge(&jl), whole, "JSON-lines shards");
    // Streamed, the Parquet rows come out as the whole run's assemblies.
    let mut args = vec!["screen", "merge", "--lines"];
    args.extend(pq.iter().map(String::as_str));
    let lines = common::json_lines(&args);
    let w: Value = serde_json::from_str(&whole).unwrap();
    assert_eq!(
        &lines[1..lines.len() - 1],
        w["assemblies"].as_array().unwrap().as_slice()
    );
    // A missing shard is an error.
    let (code, _, err) = mrr(&["screen", "merge", &pq[0], &pq[1]]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing"), "{err}");
    // A file that is not Parquet is named.
    let bad = dir.join("bad.parquet");
    std::fs::write(&bad, "not parquet").unwrap();
    let (code, _, err) = mrr(&["screen", "merge", &bad.display().to_string()]);
    assert_ne!(code, 0);
    assert!(err.contains("bad.parquet"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn pyarrow_groups_parquet_rows_by_class_key_into_mrr_classes() {
    let have = Command::new("python3")
        .args(["-c", "import pyarrow.parquet"])
        .status()
        .is_ok_and(|s| s.success());
    if !have {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install pyarrow for the Parquet reader test"
        );
        eprintln!("skipped: no pyarrow");
        return;
    }
    let dir = tmp("pyarrow");
    // 4 shards of thesis-wrist's 4096 assemblies at 16 samples.
    let files: Vec<String> = (1..=4)
        .map(|k| {
            let f = dir.join(format!("s{k}.parquet")).display().to_string();
            let s = format!("{k}/4");
            let (code, _, err) = mrr(&[
                "screen",
                "--layout",
                "thesis-wrist",
                "--samples",
                "16",
                "--no-collision",
                "--task-points",
                "none",
                "--shard",
                &s,
                "--out",
                &f,
            ]);
            assert_eq!(code, 0, "{err}");
            f
        })
        .collect();
    let merged: Value = serde_json::from_str(&merge(&files)).unwrap();
    let ours: BTreeSet<Vec<String>> = merged["classes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let mut m: Vec<String> = c["members"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_str().unwrap().to_owned())
                .collect();
            m.sort();
            m
        })
        .collect();
    assert_eq!(ours.iter().map(Vec::len).sum::<usize>(), 4096);
    let script = r#"
import json, sys
import pyarrow as pa, pyarrow.parquet as pq
t = pa.concat_tables([pq.read_table(f, columns=["index", "id", "verdict", "class_key"]) for f in sys.argv[1:]])
assert t.schema.field("class_key").type.equals(pa.binary(t.column("class_key")[0].as_py().__len__())), t.schema
g = t.group_by("class_key").aggregate([("id", "list")])
print(json.dumps({"rows": t.num_rows, "classes": [sorted(x) for x in g.column("id_list").to_pylist()],
                  "verdicts": dict(zip(t.column("id").to_pylist(), t.column("verdict").to_pylist()))}))
"#;
    let out = Command::new("python3")
        .arg("-c")
        .arg(script)
        .args(&files)
        .output()
        .expect("run python3");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["rows"], 4096);
    let theirs: BTreeSet<Vec<String>> = v["classes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            c.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_str().unwrap().to_owned())
                .collect()
        })
        .collect();
    assert_eq!(theirs, ours, "a GROUP BY on class_key gives mrr's classes");
    // Each row's verdict is the merged one, but for duplicates, which
    // the merge alone can mark.
    let verdicts = v["verdicts"].as_object().unwrap();
    assert_eq!(verdicts.len(), 4096);
    for a in merged["assemblies"].as_array().unwrap() {
        let row = verdicts[a["id"].as_str().unwrap()].as_str().unwrap();
        match a["verdict"].as_str().unwrap() {
            "duplicate" => assert_eq!(row, "accept", "{}", a["id"]),
            merged => assert_eq!(row, merged, "{}", a["id"]),
        }
    }
    std::fs::remove_dir_all(dir).ok();
}
