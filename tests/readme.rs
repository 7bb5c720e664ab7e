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
    let timor = link_timor_samples(&dir);
    // The batch-IK line reads poses.csv, a pose per line (the README says
    // so): the tour's own --pose.
    std::fs::write(
        dir.join("poses.csv"),
        "-0.4491,-0.5235,1.7732,-0.7348,1.0321,3.0661\n",
    )
    .unwrap();
    let (mut ran, mut skips) = (0, 0);
    for line in &lines {
        let why = skipped(line).or_else(|| {
            (line.contains("timor_sample_robots/") && !timor)
                .then(|| "needs timor-python's sample databases (MRR_TIMOR_PYTHON)".to_string())
        });
        if let Some(why) = why {
            eprintln!("skipped: {line}\n  because it {why}");
            skips += 1;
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
    assert_eq!(ran + skips, lines.len());
    assert!(skips <= 5, "{ran} of {} lines ran", lines.len());
    std::fs::remove_dir_all(&dir).ok();
}

/// The tour's Timor lines read `timor_sample_robots/`, the folder the
/// timor-python wheel ships: linked into `dir` from the interpreter
/// `MRR_TIMOR_PYTHON` (or `python3`) names. `false` when it has none; under
/// CI (`CI` set) that is a failure, since `.ci/run` installs it.
fn link_timor_samples(dir: &std::path::Path) -> bool {
    let python = std::env::var("MRR_TIMOR_PYTHON").unwrap_or_else(|_| "python3".into());
    let found = Command::new(&python)
        .args([
            "-c",
            "import timor_sample_robots as t; print(list(t.__path__)[0])",
        ])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .filter(|p| !p.is_empty());
    match found {
        Some(src) => {
            std::os::unix::fs::symlink(&src, dir.join("timor_sample_robots")).unwrap();
            true
        }
        None => {
            assert!(
                std::env::var_os("CI").is_none(),
                "no timor_sample_robots from `{python}` under CI"
            );
            false
        }
    }
}
