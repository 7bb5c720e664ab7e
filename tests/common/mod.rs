//! Helpers shared by the end-to-end tests: run the real binary.

#![allow(
    dead_code,
    reason = "each test file uses its own subset of the helpers"
)]

use serde_json::Value;
use std::process::Command;

/// Run `mrr` with `args`: (exit code, stdout, stderr).
pub fn mrr(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args(args)
        .output()
        .expect("run mrr");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Run `mrr ARGS --format json`, which must succeed, and parse its output.
pub fn json(args: &[&str]) -> Value {
    let mut a = args.to_vec();
    a.extend(["--format", "json"]);
    let (code, out, err) = mrr(&a);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}
