//! Every command of README.md's "A short tour", run exactly as written by
//! `sh`, one after the other in one fresh folder, with this build's `mrr`
//! first on PATH. A line whose comment says `exit N` must end N; every
//! other line 0. A line that needs a cargo feature is skipped, with that
//! reason, in a build without it; the slow lines (minutes of 2 cores) run
//! when `MRR_README_SLOW=1`, and are skipped with that reason otherwise.

use std::process::Command;

/// Lines that take minutes, by a fragment of the line, and why.
const SLOW: [(&str, &str); 2] = [
    (
        "screen --layout arm6 --rank",
        "86,016 assemblies: about 3 minutes of 2 cores",
    ),
    (
        "experiment thesis",
        "the whole of chapter 5: 1 to 2 minutes of 2 cores",
    ),
];

/// The tour's command lines, as written.
fn tour() -> Vec<String> {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let start = readme.find("## A short tour").expect("a tour in README.md");
    let block = &readme[start..];
    let open = block.find("```sh\n").expect("a sh block in the tour") + 6;
    let close = open + block[open..].find("```").unwrap();
    block[open..close]
        .lines()
        .filter(|l| l.starts_with("mrr "))
        .map(str::to_owned)
        .collect()
}

/// The exit code a line's comment promises: `exit N`, else 0.
fn promised(line: &str) -> i32 {
    let comment = line.split_once("  #").map_or("", |(_, c)| c);
    comment
        .split("exit ")
        .nth(1)
        .and_then(|r| r.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// Why a line does not run in this build, if it does not.
fn skipped(line: &str) -> Option<String> {
    if line.contains("--features parquet") && !cfg!(feature = "parquet") {
        return Some("needs mrr built with --features parquet".into());
    }
    let slow = std::env::var_os("MRR_README_SLOW").is_some_and(|v| v == "1");
    SLOW.iter()
        .find(|(frag, _)| !slow && line.contains(frag))
        .map(|(_, why)| format!("{why}; runs with MRR_README_SLOW=1"))
}

#[test]
fn the_promised_codes_are_read_from_the_comments() {
    assert_eq!(
        promised("mrr demo --fault x  # lost at 1 s: a reaction, exit 3"),
        3
    );
    assert_eq!(promised("mrr dh -a puma   # standard DH table"), 0);
}

#[test]
fn every_line_of_the_readme_tour_runs_as_written() {
    let lines = tour();
    assert!(
        lines.len() > 15,
        "the tour is shorter than it was: {lines:?}"
    );
    let dir = std::env::temp_dir().join(format!("mrr-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_mrr"))
        .parent()
        .unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    for line in &lines {
        if let Some(why) = skipped(line) {
            eprintln!("skipped: {line}\n  because it {why}");
            continue;
        }
        let out = Command::new("sh")
            .args(["-c", line])
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .expect("run sh");
        let code = out.status.code().unwrap_or(-1);
        assert_eq!(
            code,
            promised(line),
            "{line}\nstderr: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        ran += 1;
    }
    assert!(ran >= lines.len() - 3, "{ran} of {} lines ran", lines.len());
    std::fs::remove_dir_all(&dir).ok();
}
