//! Every example under `examples/` runs: `cargo test` builds the examples,
//! and this test runs the binaries it built. The README's library tour is
//! `examples/library.rs`, so the README's code is compiled and run.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn every_example_runs() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut names: Vec<String> = std::fs::read_dir(format!("{root}/examples"))
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let stem = p.file_stem()?.to_str()?.to_owned();
            (p.extension()? == "rs").then_some(stem)
        })
        .collect();
    names.sort();
    assert!(names.iter().any(|n| n == "library"), "{names:?}");
    // Examples sit beside the binary: target/<profile>/examples/NAME.
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_mrr"));
    let dir = bin.parent().unwrap().join("examples");
    for name in names {
        let exe = dir.join(&name);
        assert!(exe.exists(), "{} was not built", exe.display());
        let out = Command::new(&exe).output().expect("run the example");
        assert!(
            out.status.success(),
            "example {name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// The scheduler examples run as their schedulers would run them: the Slurm
/// batch script as task 3 of its array, the Kubernetes Job's command as
/// index 0 of its completions; each writes the shard `--shard K/N` names.
#[test]
fn the_slurm_and_kubernetes_examples_write_their_shards() {
    let root = env!("CARGO_MANIFEST_DIR");
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_mrr"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let work = std::env::temp_dir().join(format!("mrr-sched-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    let header = |file: &PathBuf| -> serde_json::Value {
        let text = std::fs::read_to_string(file).unwrap();
        serde_json::from_str(text.lines().next().unwrap()).unwrap()
    };

    let sbatch = std::fs::read_to_string(format!("{root}/examples/slurm/screen.sbatch")).unwrap();
    let array = sbatch
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array="))
        .expect("an --array line");
    let (lo, hi) = array.split_once('-').unwrap();
    let (lo, hi): (u64, u64) = (lo.parse().unwrap(), hi.parse().unwrap());
    let out = Command::new("bash")
        .arg(format!("{root}/examples/slurm/screen.sbatch"))
        .current_dir(&work)
        .env("PATH", &path)
        .env("SLURM_ARRAY_TASK_ID", "3")
        .env("SLURM_ARRAY_TASK_MIN", lo.to_string())
        .env("SLURM_ARRAY_TASK_MAX", hi.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", (hi - lo + 1).to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let h = header(&work.join("shards/thesis-wrist-3.jsonl"));
    assert_eq!(h["shard"], format!("{}/{}", 3 - lo + 1, hi - lo + 1));

    let job: serde_yaml::Value = serde_yaml::from_str(
        &std::fs::read_to_string(format!("{root}/examples/kubernetes/screen-job.yaml")).unwrap(),
    )
    .unwrap();
    let spec = &job["spec"];
    assert_eq!(job["kind"].as_str(), Some("Job"));
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    let n = spec["completions"].as_u64().unwrap();
    let c = &spec["template"]["spec"]["containers"][0];
    let script = c["args"][0].as_str().unwrap();
    assert!(
        script.contains(&format!("--shard auto --shards {n}")),
        "{script}"
    );
    let script = script.replace("/shards", work.to_str().unwrap());
    let out = Command::new("/bin/sh")
        .args(["-c", &script])
        .env("PATH", &path)
        .env("JOB_COMPLETION_INDEX", "0")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let h = header(&work.join("thesis-wrist-0.jsonl"));
    assert_eq!(h["shard"], format!("1/{n}"));
    std::fs::remove_dir_all(&work).ok();
}
