//! The Python package (`crates/python`): maturin builds its wheel, pip
//! installs it into a fresh virtual environment, and pytest runs its
//! suite (`crates/python/tests`) there against this build's `mrr`
//! binary, whose JSON the bindings must equal; pinocchio, in the same
//! environment, is the independent library for kinematics and dynamics.
//!
//! maturin, pytest and pandas are installed by `.ci/run`; without maturin
//! or pytest the test says so and skips, except under CI. It installs
//! nothing itself: the venv sees the system's packages
//! (`--system-site-packages`) and receives only the wheel it built.
//! The wheel's build keeps its own target folder, `target/python`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn python_has(modules: &str) -> bool {
    Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .status()
        .is_ok_and(|s| s.success())
}

fn run(cmd: &mut Command, what: &str) -> String {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{what} failed:\n{text}");
    text
}

#[test]
fn the_python_package_builds_and_passes_its_pytest_suite() {
    if !python_has("maturin, pytest") {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install maturin and pytest for the Python package's tests"
        );
        eprintln!("maturin or pytest missing: skipping the Python package's tests");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp: PathBuf = std::env::temp_dir().join(format!("mrr-python-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let (venv, wheels) = (tmp.join("venv"), tmp.join("wheels"));
    run(
        Command::new("python3")
            .args(["-m", "venv", "--system-site-packages"])
            .arg(&venv),
        "python3 -m venv",
    );
    run(
        Command::new("python3")
            .args(["-m", "maturin", "build", "--release", "--quiet", "-o"])
            .arg(&wheels)
            .arg("--manifest-path")
            .arg(root.join("crates/python/Cargo.toml"))
            .env("CARGO_TARGET_DIR", root.join("target/python")),
        "maturin build",
    );
    let wheel = std::fs::read_dir(&wheels)
        .expect("the wheel folder")
        .map(|e| e.expect("an entry").path())
        .find(|p| p.extension().is_some_and(|x| x == "whl"))
        .expect("maturin wrote a wheel");
    let name = wheel.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.starts_with("mrr-") && name.contains("-cp39-abi3-"),
        "an abi3 wheel for CPython 3.9 or later: {name}"
    );
    let py = venv.join("bin/python");
    run(
        Command::new(&py)
            .args(["-m", "pip", "install", "--quiet", "--no-deps", "--no-index"])
            .arg(&wheel),
        "pip install of the wheel",
    );
    let out = run(
        Command::new(&py)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
            .arg(root.join("crates/python/tests"))
            .env("MRR_BIN", env!("CARGO_BIN_EXE_mrr"))
            .current_dir(&tmp),
        "pytest crates/python/tests",
    );
    eprintln!("{}", out.lines().last().unwrap_or_default());
    // pinocchio is the independent library: under CI its tests must run.
    if std::env::var_os("CI").is_some() {
        assert!(
            !out.contains(" skipped"),
            "a test was skipped under CI:\n{out}"
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
