//! The loop across processes, in wall-clock time: `mrr bus serve`,
//! `mrr drive emulate` and `mrr control run` on 127.0.0.1, at 500 Hz for
//! 20 s, then with the robust law, then with the drive process killed
//! mid-run. In the `wallclock` test binary, whose tests take the cores one
//! at a time (`common::exclusive`); it checks function, not timing, and
//! passes with both cores hogged by busy loops.

use crate::common;

use serde_json::Value;

/// Watchdogs for a shared machine: the controller allows 0.5 s without
/// complete feedback and 3 s without a heartbeat, the drives 250 SYNCs
/// (0.5 s) without a fresh command. The commands' defaults (50 ms, 1 s, 50
/// SYNCs) suit a quiet machine, as the README runs them; a CI host with
/// other jobs on its cores has stalled a drive's answers past 50 ms. This
/// test checks function, so its deadlines are generous; the timing soak
/// runs the defaults.
const CONTROL_WATCHDOGS: [&str; 4] = ["--watchdog", "0.5", "--heartbeat-timeout", "3"];
const DRIVE_WATCHDOG: [&str; 2] = ["--watchdog", "250"];

/// One run over a fresh `mrr bus serve`: drives for `seconds + 4` s (they
/// outlive the controller), `control run` at 500 Hz for `seconds` with
/// the generous watchdogs; the controller's and the drives' reports.
fn run_loop(bounds: &std::path::Path, seconds: u32) -> (Value, Value) {
    common::run_three(
        bounds,
        (500, seconds),
        common::Extra {
            drive: &DRIVE_WATCHDOG,
            control: &CONTROL_WATCHDOGS,
            ..Default::default()
        },
    )
}

#[test]
fn the_loop_runs_across_processes_at_500_hz_for_20_s_then_with_the_robust_law() {
    let _one_at_a_time = common::exclusive();
    let dir = std::env::temp_dir().join(format!("mrr-mp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bounds = common::bounds_file(&dir, "puma", "sine:10,2");
    let (c, d) = run_loop(&bounds, 20);
    let f = |v: &Value| v.as_f64().unwrap();
    assert!(c["reaction"].is_null(), "{}", c["reaction"]);
    let boot = f(&c["boot_s"]);
    assert!(boot > 0.0 && boot < 1.0, "boot {boot}");
    // Function, not timing: the loop ran for its duration, every slot of
    // its SYNC grid either a control cycle or one it dropped while not
    // scheduled (a busy machine stalls processes). Deadline misses and
    // jitter are reported, not asserted: the timing soak measures them.
    let slots = f(&c["cycles"]) + f(&c["skipped_cycles"]);
    let expected = (20.0 - boot) * 500.0;
    assert!(
        (slots - expected).abs() < 0.1 * expected,
        "{slots} cycles and skipped, {expected} expected"
    );
    let j = &c["cycle_time_us"];
    assert_eq!(f(&j["period"]), 2000.0);
    assert!(f(&j["std"]) > 0.0, "{j}");
    // The controller read each drive's rated torque and resolution.
    let joints = c["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 3);
    let rated: Vec<f64> = joints.iter().map(|j| f(&j["rated_torque_nm"])).collect();
    assert_eq!(rated, [4.08, 1.96, 0.81]);
    for j in joints {
        assert_eq!(f(&j["counts_per_rev"]), f64::from(1u32 << 20));
        assert!(f(&j["mse_deg2"]) < 5.0, "{j}");
    }
    // The drives outlive the controller by 4 s: with its SYNC gone they
    // quick-stopped themselves (to switch on disabled) instead of staying
    // enabled with no torque.
    assert!(
        d["final_states"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s == "SwitchOnDisabled"),
        "{}",
        d["final_states"]
    );
    assert_eq!(f(&d["bad_frames"]), 0.0);
    // Then the robust law (saturated reading) over the same bus for 6 s:
    // the boot maps each drive's link encoder into TPDO2, and every cycle
    // needs both feedback frames.
    let robust = common::bounds_file_with(
        &dir,
        "puma",
        "sine:10,2",
        &["--law", "robust", "--delta-f", "saturated"],
        "puma-robust",
    );
    let (r, _) = run_loop(&robust, 6);
    assert!(r["reaction"].is_null(), "{}", r["reaction"]);
    let slots = f(&r["cycles"]) + f(&r["skipped_cycles"]);
    assert!(slots > 0.9 * 500.0 * (6.0 - f(&r["boot_s"])), "{slots}");
    for j in r["joints"].as_array().unwrap() {
        assert!(f(&j["mse_deg2"]) < 2.0, "{j}");
    }
    // A drive killed in operation: the controller sees its feedback stop,
    // quick-stops, prints its report and exits 3.
    killed_drive_is_caught(&bounds);
    std::fs::remove_dir_all(&dir).ok();
}

/// `control run` for 6 s with the drive process killed 2 s in.
fn killed_drive_is_caught(bounds: &std::path::Path) {
    let (server, addr) = common::serve("14");
    let drives = common::spawn_drives(&addr, 10, &DRIVE_WATCHDOG);
    let args = [
        "control",
        "run",
        "--bus",
        &addr,
        "--bounds",
        bounds.to_str().unwrap(),
        "--duration",
        "6",
        "--format",
        "json",
    ];
    let control = common::spawn(&[&args[..], &CONTROL_WATCHDOGS].concat());
    std::thread::sleep(std::time::Duration::from_secs(2));
    common::stop(drives);
    let out = control.wait_with_output().unwrap();
    common::stop(server);
    let c: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("control run: {e}: {}", String::from_utf8_lossy(&out.stderr)));
    assert_eq!(out.status.code(), Some(3), "{c}");
    let r = &c["reaction"];
    assert!(
        r["kind"] == "missing_feedback" || r["kind"] == "heartbeat_lost",
        "{r}"
    );
    // After the kill (2 s after the spawn, a little less in the
    // controller's time), within the 0.5 s watchdog and the 3 s heartbeat
    // timeout: the watchdog's, usually.
    let at = r["at"].as_f64().unwrap();
    assert!((1.5..5.5).contains(&at), "reaction at {at} s: {c}");
}

/// The loop's edges across processes. `control run` ends by resetting
/// every node (NMT reset node), so the drives are left as they boot, and
/// reports where each joint started; `drive emulate --exit-on-reset`
/// then ends by itself (`ended: nmt_reset`), its drives in switch on
/// disabled. And a drive emulation whose bus closes ends, exit 0
/// (`ended: bus_closed`), instead of waiting forever or failing.
#[test]
fn the_drives_end_with_the_controller_and_with_the_bus() {
    let _one_at_a_time = common::exclusive();
    let dir = std::env::temp_dir().join(format!("mrr-edges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bounds = common::bounds_file(&dir, "puma", "sine:10,2");
    let (server, addr) = common::serve("40");
    let drives = common::spawn_drives(
        &addr,
        30,
        &[&DRIVE_WATCHDOG[..], &["--exit-on-reset"]].concat(),
    );
    let args = [
        "control",
        "run",
        "--bus",
        &addr,
        "--bounds",
        bounds.to_str().unwrap(),
        "--duration",
        "2",
        // Function, not timing: a busy machine's missed deadlines are
        // the timing soak's business.
        "--miss-budget",
        "100",
        "--format",
        "json",
    ];
    let c = common::json_of(
        common::spawn(&[&args[..], &CONTROL_WATCHDOGS].concat()),
        "control run",
    );
    let (code, out, err) = common::wait_bounded(drives, std::time::Duration::from_secs(10));
    assert_eq!(
        code,
        Some(0),
        "the drives did not end with the controller: {err}"
    );
    let d: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(d["ended"], "nmt_reset", "{d}");
    assert!(
        d["final_states"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s == "SwitchOnDisabled"),
        "{d}"
    );
    // Where each joint started, as its drive's encoder read it: puma's
    // drives boot at the plant's rest angles, which the emulation reports
    // at its end too, moved by at most the run's motion (10 deg).
    let joints = c["joints"].as_array().unwrap();
    for (j, q) in joints.iter().zip(d["final_q"].as_array().unwrap()) {
        let start = j["start_rad"].as_f64().unwrap_or_else(|| panic!("{j}"));
        assert!(
            (start - q.as_f64().unwrap()).abs() < 12f64.to_radians(),
            "{j} {q}"
        );
    }
    common::stop(server);

    let (server, addr) = common::serve("3");
    let drives = common::spawn_drives(&addr, 30, &DRIVE_WATCHDOG);
    let (code, out, err) = common::wait_bounded(drives, std::time::Duration::from_secs(15));
    common::stop(server);
    assert_eq!(code, Some(0), "{err}");
    let d: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(d["ended"], "bus_closed", "{d}");
    std::fs::remove_dir_all(&dir).ok();
}
