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
