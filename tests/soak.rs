//! The timing soaks: named opt-ins (`#[ignore]`), which `.ci/run` runs by
//! name; the default suite asserts nothing about wall-clock time.
//!
//! - `timing_soak_500_hz_loaded_with_rt`: the three processes with `--rt`
//!   for 20 s at 500 Hz while two busy loops hog both cores: no reaction,
//!   and at most 0.5 % of the cycles miss their deadline, in one of up to
//!   five runs (each printed).
//! - `timing_table`: SYNC jitter (p99 of |interval - period|), deadline
//!   misses and reactions for 20 s at 500 Hz and 1 kHz, quiet and loaded,
//!   each with and without `--rt`, as the table of docs/benchmarks.md.
//!
//! `cargo test --release --test wallclock -- --ignored timing` runs both.

use crate::common::{self, bounds_file, run_three};
use serde_json::Value;
use std::process::{Child, Command};

/// Busy loops, one per core, bounded by `timeout` and killed on drop.
struct Hogs(Vec<Child>);

impl Hogs {
    fn start(seconds: u32) -> Hogs {
        let cores = std::thread::available_parallelism().map_or(2, usize::from);
        Hogs(
            (0..cores)
                .map(|_| {
                    Command::new("timeout")
                        .args([&seconds.to_string(), "sh", "-c", "while :; do :; done"])
                        .spawn()
                        .expect("timeout and sh")
                })
                .collect(),
        )
    }
}

impl Drop for Hogs {
    /// SIGTERM to each `timeout`, which passes it on to its loop (a SIGKILL
    /// would orphan the loop, still spinning).
    fn drop(&mut self) {
        for c in &mut self.0 {
            Command::new("kill")
                .args(["-TERM", &c.id().to_string()])
                .status()
                .ok();
            c.wait().ok();
        }
    }
}

/// One run of the loop with the commands' defaults: the controller's
/// report.
fn run(rate: u32, seconds: u32, rt: bool) -> Value {
    let dir = std::env::temp_dir().join(format!("mrr-soak-{}-{rate}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bounds = bounds_file(&dir, "puma", "sine:10,2");
    let all: &[&str] = if rt { &["--rt"] } else { &[] };
    let (report, _) = run_three(
        &bounds,
        (rate, seconds),
        common::Extra {
            all,
            ..Default::default()
        },
    );
    std::fs::remove_dir_all(&dir).ok();
    report
}

fn row(r: &Value) -> (f64, f64, f64, String) {
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let cycles = f(&r["cycles"]);
    let misses = f(&r["deadline_misses"]);
    let reaction = if r["reaction"].is_null() {
        "none".to_string()
    } else {
        format!(
            "{} at {:.2} s",
            r["reaction"]["kind"].as_str().unwrap_or("?"),
            f(&r["reaction"]["at"])
        )
    };
    (
        f(&r["cycle_time_us"]["p99_abs_dev"]),
        cycles,
        misses,
        reaction,
    )
}

/// Runs of the soak before it fails: a run that meets the criterion
/// passes it. A virtual machine's host takes the cores now and then for
/// tens of milliseconds (steal time no priority here can preempt; 4 of 12
/// runs over one noisy quarter of an hour, docs/benchmarks.md), so one
/// bad run says less about the loop than several in a row. On 2026-12-20
/// three in a row failed once in CI (stalls of 35 to 60 ms, a feedback
/// watchdog each time) on code that passed the run before, and two of
/// three failed on this VM minutes later, the third meeting the criterion
/// with 0.2 % misses: five tries. Every run is printed.
const SOAK_TRIES: usize = 5;

#[test]
#[ignore = "a timing soak: run by name (.ci/run does)"]
fn timing_soak_500_hz_loaded_with_rt() {
    let _one_at_a_time = common::exclusive();
    let mut failures = Vec::new();
    for attempt in 1..=SOAK_TRIES {
        let hogs = Hogs::start(30);
        let r = run(500, 20, true);
        drop(hogs);
        let (p99, cycles, misses, reaction) = row(&r);
        eprintln!(
            "run {attempt}: 500 Hz, loaded, --rt: p99 {p99:.0} us, {misses} misses in {cycles} cycles, reaction {reaction}"
        );
        let why = if !r["reaction"].is_null() {
            format!("reaction {reaction}")
        } else if cycles <= 0.9 * 500.0 * 20.0 {
            format!("only {cycles} cycles")
        } else if misses > 0.005 * cycles {
            format!("{misses} of {cycles} cycles missed their deadline")
        } else {
            return;
        };
        failures.push(format!("run {attempt}: {why}: {r}"));
    }
    panic!(
        "{SOAK_TRIES} runs in a row failed:\n{}",
        failures.join("\n")
    );
}

#[test]
#[ignore = "a timing table for docs/benchmarks.md: run by name"]
fn timing_table() {
    let _one_at_a_time = common::exclusive();
    println!("| rate | machine | --rt | SYNC p99 abs dev (us) | deadline misses | reaction |");
    println!("|---|---|---|---|---|---|");
    for rate in [500, 1000] {
        for loaded in [false, true] {
            for rt in [false, true] {
                let hogs = loaded.then(|| Hogs::start(30));
                let r = run(rate, 20, rt);
                drop(hogs);
                let (p99, cycles, misses, reaction) = row(&r);
                println!(
                    "| {rate} Hz | {} | {} | {p99:.0} | {misses} of {cycles} ({:.2} %) | {reaction} |",
                    if loaded { "2 busy loops" } else { "quiet" },
                    if rt { "yes" } else { "no" },
                    100.0 * misses / cycles.max(1.0)
                );
            }
        }
    }
}
