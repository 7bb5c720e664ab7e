//! CANopen conformance against independent code, over `mrr bus serve` on
//! 127.0.0.1 with python-can's socketcand interface:
//! - python-canopen, loading only our EDS, brings the emulated drive from
//!   boot to operation enabled in mode 10, reads its objects by SDO and
//!   exchanges PDOs (`tests/conformance/canopen_master.py`);
//! - python-canopen's `BaseNode402`, with no PDO mapping the controlword
//!   or the statusword, enables the drive by SDO alone with its state
//!   machine API (`tests/conformance/cia402_sdo_master.py`);
//! - our controller node configures and runs an independent CiA 402 node
//!   (python-canopen's LocalNode with the profile's state machine written
//!   in `tests/conformance/cia402_node.py`).
//!
//! The Python packages are pinned; `.ci/run` installs them. The test
//! installs nothing: without them it says so and skips (and fails under
//! CI, which must have them).

use crate::common;
use common::{json_of, serve, stop};

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The pinned packages `.ci/run` installs.
const PY_PACKAGES: [&str; 2] = ["python-can==4.6.1", "canopen==2.4.1"];

/// Whether `import can, canopen` works; outside CI a missing package skips
/// the test with a message, under CI it fails.
fn have_python_canopen() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import can, canopen"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install {PY_PACKAGES:?} for the conformance tests"
        );
        eprintln!("python-can or canopen missing ({PY_PACKAGES:?}): skipping the conformance test");
    }
    ok
}

fn eds(dir: &std::path::Path) -> String {
    let path = dir.join("drive1.eds");
    let (code, _, err) = common::mrr(&[
        "drive",
        "eds",
        "--node",
        "1",
        "--joint",
        "small",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    path.to_str().unwrap().to_string()
}

fn script(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/conformance")
        .join(name)
        .to_str()
        .unwrap()
        .to_string()
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrr-conf-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn python_canopen_brings_the_emulated_drive_to_cst_operation_and_exchanges_pdos() {
    let _one_at_a_time = common::exclusive();
    if !have_python_canopen() {
        return;
    }
    let dir = tmpdir("master");
    let eds = eds(&dir);
    let (server, addr) = serve("40");
    let (host, port) = addr.rsplit_once(':').unwrap();
    // The master's RPDO timer runs beside its SYNC timer, not after it: the
    // drive tolerates 50 cycles without a fresh command.
    let drive = Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args([
            "drive",
            "emulate",
            "--bus",
            &addr,
            "--assembly",
            "small-bench",
            "--duration",
            "25",
            "--watchdog",
            "50",
            "--format",
            "json",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let master = Command::new("python3")
        .arg(script("canopen_master.py"))
        .args([host, port, &eds, "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let m = json_of(master, "python-canopen master");
    stop(drive);
    stop(server);
    assert_eq!(m["ok"], true, "{m}");
    let seen = &m["seen"];
    assert_eq!(seen["device_type"], 0x0002_0192);
    assert_eq!(seen["rated_torque_mnm"], 810, "the small joint's 0.81 N m");
    assert_eq!(
        seen["enable_path"],
        serde_json::json!(["ready_to_switch_on", "switched_on", "operation_enabled"])
    );
    assert_eq!(seen["mode_display"], 10);
    assert_eq!(seen["torque_actual_per_mille"], 250);
    assert_eq!(seen["torque_after_stop"], 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn our_controller_configures_and_runs_an_independent_cia_402_node() {
    let _one_at_a_time = common::exclusive();
    if !have_python_canopen() {
        return;
    }
    let dir = tmpdir("node");
    let eds = eds(&dir);
    let bounds = common::bounds_file(&dir, "small-bench", "sine:10,4");
    let (server, addr) = serve("40");
    let (host, port) = addr.rsplit_once(':').unwrap();
    let node = Command::new("python3")
        .arg(script("cia402_node.py"))
        .args([host, port, &eds, "1", "9"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Give the Python node a second to connect before the boot starts.
    std::thread::sleep(std::time::Duration::from_secs(1));
    let (code, out, err) = common::mrr(&[
        "control",
        "run",
        "--bus",
        &addr,
        "--bounds",
        bounds.to_str().unwrap(),
        "--rate",
        "100",
        "--duration",
        "5",
        "--watchdog",
        "10",
        "--heartbeat-timeout",
        "1",
        "--sdo-timeout",
        "0.2",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let c: Value = serde_json::from_str(&out).unwrap();
    let n = json_of(node, "CiA 402 node");
    stop(server);
    eprintln!("controller: {c}\nnode: {n}");
    assert!(c["reaction"].is_null(), "{}", c["reaction"]);
    // Function, not timing (a busy machine delays the Python node's
    // answers): the run covered its SYNC grid, and most of its cycles
    // closed the loop on the node's feedback.
    let f = |v: &Value| v.as_f64().unwrap();
    let cycles = f(&c["cycles"]);
    let slots = cycles + f(&c["skipped_cycles"]);
    let expected = 100.0 * (5.0 - f(&c["boot_s"]));
    assert!(
        slots > 0.9 * expected,
        "{slots} cycles and skipped of {expected}"
    );
    let closed = cycles - f(&c["deadline_misses"]);
    assert!(
        closed > 0.5 * cycles,
        "{closed} of {cycles} cycles had feedback"
    );
    // What it read from the node by SDO, and what it wrote there.
    assert_eq!(c["joints"][0]["rated_torque_nm"], 0.81);
    assert_eq!(c["joints"][0]["counts_per_rev"], f64::from(1u32 << 20));
    assert!(
        c["joints"][0]["mse_deg2"].as_f64().unwrap() < 2.0,
        "{}",
        c["joints"]
    );
    assert_eq!(n["mode"], 10);
    assert_eq!(n["heartbeat_ms"], 100);
    assert_eq!(n["rpdo1_mapping"], serde_json::json!(["0x6040", "0x6071"]));
    assert_eq!(
        n["tpdo1_mapping"],
        serde_json::json!(["0x6041", "0x6064", "0x6077"])
    );
    assert_eq!(
        n["states"],
        serde_json::json!([
            "switch_on_disabled",
            "ready_to_switch_on",
            "switched_on",
            "operation_enabled"
        ])
    );
    assert!(n["syncs"].as_f64().unwrap() >= cycles);
    // Torque commands stayed within the motor's limit (per mille of rated).
    let limit_pm = 1000.0 * 2.43 / 0.81;
    assert!(n["max_torque_per_mille"].as_f64().unwrap() <= limit_pm);
    std::fs::remove_dir_all(&dir).ok();
}

/// An independent CiA 402 master that writes the controlword and reads the
/// statusword by SDO only (python-canopen's `BaseNode402`) enables the
/// drive: a controlword by SDO takes effect at once, and a statusword read
/// by SDO is current.
#[test]
fn python_canopen_base_node_402_enables_the_drive_by_sdo_alone() {
    let _one_at_a_time = common::exclusive();
    if !have_python_canopen() {
        return;
    }
    let dir = tmpdir("sdo402");
    let eds = eds(&dir);
    let (server, addr) = serve("30");
    let (host, port) = addr.rsplit_once(':').unwrap();
    let drive = Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args([
            "drive",
            "emulate",
            "--bus",
            &addr,
            "--assembly",
            "small-bench",
            "--duration",
            "20",
            "--format",
            "json",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let master = Command::new("python3")
        .arg(script("cia402_sdo_master.py"))
        .args([host, port, &eds, "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let m = json_of(master, "python-canopen BaseNode402 master");
    stop(drive);
    stop(server);
    assert_eq!(m["ok"], true, "{m}");
    let seen = &m["seen"];
    assert_eq!(seen["start"], "SWITCH ON DISABLED");
    assert_eq!(seen["enabled"], "OPERATION ENABLED");
    assert_eq!(seen["mode_display"], 10);
    assert_eq!(seen["error_code"], 0);
    assert_eq!(seen["disabled"], "SWITCH ON DISABLED");
    std::fs::remove_dir_all(&dir).ok();
}
