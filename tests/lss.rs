//! CiA 305 LSS against independent code: python-canopen's LSS master
//! (`network.lss`), over python-can's socketcand interface and
//! `mrr bus serve` on 127.0.0.1, fast-scans drives that `mrr drive emulate
//! --unconfigured` booted without node ids in another process, finds one
//! identity per joint module, and configures them; the drives then boot up
//! and answer SDO at their new ids (`tests/conformance/lss_master.py`).
//!
//! A test binary of its own (it keeps wall-clock timeouts); every wait is
//! bounded and every process it starts is killed when it ends, pass or
//! fail. Without python-can and canopen it says so and skips (and fails
//! under CI, which installs them).

mod common;

use serde_json::Value;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// The pinned packages `.ci/run` installs for the conformance tests.
const PY_PACKAGES: [&str; 2] = ["python-can==4.6.1", "canopen==2.4.1"];

/// The emulated drives' vendor id (`mrr_nodes::identity::VENDOR_ID`).
const VENDOR_ID: u64 = 0x0A5E;

/// Kills the processes it holds when dropped, so a failed assertion
/// leaves none behind.
struct Processes(Vec<Child>);

impl Drop for Processes {
    fn drop(&mut self) {
        for c in &mut self.0 {
            c.kill().ok();
            c.wait().ok();
        }
    }
}

fn have_python_canopen() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import can, canopen"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install {PY_PACKAGES:?} for the LSS conformance test"
        );
        eprintln!("python-can or canopen missing ({PY_PACKAGES:?}): skipping");
    }
    ok
}

/// The python-canopen LSS master against `assembly`'s drives, booted
/// unconfigured: its report.
fn python_lss_master(assembly: &str, joints: usize, modules: &str) -> Value {
    let (server, addr) = common::serve("150");
    let mut procs = Processes(vec![server]);
    let (host, port) = addr.rsplit_once(':').unwrap();
    procs.0.push(common::spawn(&[
        "drive",
        "emulate",
        "--bus",
        &addr,
        "--assembly",
        assembly,
        "--unconfigured",
        "--duration",
        "140",
        "--format",
        "json",
    ]));
    // Give the drives' process a moment to join the bus.
    std::thread::sleep(Duration::from_millis(500));
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/conformance/lss_master.py"
    );
    let master = Command::new("python3")
        .arg(script)
        .args([host, port, &joints.to_string(), "10", "0.2", modules])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (code, out, err) = common::wait_bounded(master, Duration::from_secs(120));
    drop(procs);
    assert_eq!(
        code,
        Some(0),
        "LSS master (None: killed at 120 s): {out}\n{err}"
    );
    let last = out.lines().last().unwrap_or_default();
    serde_json::from_str(last).unwrap_or_else(|e| panic!("{e}: {out}\n{err}"))
}

#[test]
fn python_canopen_lss_master_finds_and_configures_unconfigured_drives() {
    let _one_at_a_time = common::exclusive();
    if !have_python_canopen() {
        return;
    }
    // puma: one drive per joint, of the large, medium and small modules.
    let m = python_lss_master("puma", 3, "small,medium,large,esi_j1,esi_j2");
    assert_eq!(m["ok"], true, "{m}");
    let seen = &m["seen"];
    assert_eq!(seen["none_left"], true, "a fourth scan found nobody: {m}");
    let found = seen["found"].as_array().unwrap();
    assert_eq!(found.len(), 3, "{m}");
    let mut modules: Vec<&str> = found
        .iter()
        .map(|f| f["module"].as_str().unwrap_or("(unknown product code)"))
        .collect();
    modules.sort_unstable();
    assert_eq!(modules, ["large", "medium", "small"], "{m}");
    let mut serials = Vec::new();
    for (k, f) in found.iter().enumerate() {
        let ident = [&f["vendor"], &f["product"], &f["revision"], &f["serial"]];
        assert_eq!(f["vendor"], VENDOR_ID, "{f}");
        assert_eq!(f["revision"], 1, "{f}");
        // The scan, the inquiries and the SDO reads at the new id agree.
        assert_eq!(
            f["inquired"].as_array().unwrap().iter().collect::<Vec<_>>(),
            ident
        );
        assert_eq!(
            f["sdo_identity"]
                .as_array()
                .unwrap()
                .iter()
                .collect::<Vec<_>>(),
            ident
        );
        assert_eq!(f["node_id_before"], 0xFF, "unconfigured: {f}");
        assert_eq!(f["out_of_range"], "LSS Error: 1", "{f}");
        assert_eq!(f["node_id"], 10 + k, "{f}");
        assert_eq!(f["bootup"], true, "boot-up at the new id: {f}");
        serials.push(f["serial"].as_u64().unwrap());
    }
    // Fastscan finds the lowest address first.
    let products: Vec<u64> = found
        .iter()
        .map(|f| f["product"].as_u64().unwrap())
        .collect();
    assert!(products.windows(2).all(|w| w[0] <= w[1]), "{products:?}");
    serials.sort_unstable();
    serials.dedup();
    assert_eq!(serials.len(), 3, "each drive its own serial");
    assert_eq!(seen["selected_node_id"], 10, "switch state selective: {m}");
}

/// `mrr discover` against `mrr drive emulate --unconfigured` in another
/// process: its exit code and standard output.
fn discover_across_processes(
    assembly: &str,
    extra: &[&str],
    discover_extra: &[&str],
) -> (Option<i32>, String, String) {
    let cmd = [
        &["discover", "--timeout", "0.1", "--format", "json"][..],
        discover_extra,
    ]
    .concat();
    against_unconfigured_drives(assembly, extra, &cmd)
}

/// `mrr CMD --bus ADDR` against the drives of `assembly`, started
/// unconfigured (`mrr drive emulate --unconfigured EXTRA`) in another
/// process: its exit code and output.
fn against_unconfigured_drives(
    assembly: &str,
    extra: &[&str],
    cmd: &[&str],
) -> (Option<i32>, String, String) {
    let (server, addr) = common::serve("60");
    let mut procs = Processes(vec![server]);
    let args = [
        "drive",
        "emulate",
        "--bus",
        &addr,
        "--assembly",
        assembly,
        "--unconfigured",
        "--duration",
        "55",
    ];
    procs.0.push(common::spawn(&[&args[..], extra].concat()));
    std::thread::sleep(Duration::from_millis(500));
    let (name, rest) = cmd.split_first().expect("a command");
    let head: &[&str] = match *name {
        "control" => &["control", "run"],
        other => &[other][..],
    };
    let rest = if *name == "control" { &rest[1..] } else { rest };
    let d = common::spawn(&[head, &["--bus", &addr], rest].concat());
    let r = common::wait_bounded(d, Duration::from_secs(50));
    drop(procs);
    r
}

#[test]
fn mrr_discover_returns_the_assembly_the_drives_were_started_with_across_processes() {
    let _one_at_a_time = common::exclusive();
    for (name, id) in [
        ("puma", "thesis:AA-RR-RR"),
        ("scara", "thesis:AR-RR-RA@0,0,0,0,180,0"),
    ] {
        let dir = std::env::temp_dir().join(format!("mrr-discover-{name}-{}", std::process::id()));
        let (code, out, err) = discover_across_processes(name, &[], &["-o", dir.to_str().unwrap()]);
        assert_eq!(code, Some(0), "{name}: {out}\n{err}");
        let d: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(d["assembly"], id, "{d}");
        let nodes = d["nodes"].as_array().unwrap();
        let ids: Vec<u64> = nodes
            .iter()
            .map(|n| n["node_id"].as_u64().unwrap())
            .collect();
        assert_eq!(ids, [1, 2, 3], "{d}");
        let modules: Vec<&str> = nodes
            .iter()
            .map(|n| n["module"].as_str().unwrap())
            .collect();
        assert_eq!(modules, ["large", "medium", "small"], "{d}");
        // -o DIR: the URDF (urdf-rs reads it: three revolute joints), the
        // bounds file of the assembly found, and bus.yml at the ids given.
        let urdf = urdf_rs::read_file(dir.join("robot.urdf")).unwrap();
        let revolute = urdf
            .joints
            .iter()
            .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute))
            .count();
        assert_eq!(revolute, 3);
        let bounds = std::fs::read_to_string(dir.join("bounds.yaml")).unwrap();
        assert!(bounds.contains(id), "the bounds file names {id}");
        let bus = std::fs::read_to_string(dir.join("bus.yml")).unwrap();
        for k in 1..=3 {
            assert!(bus.contains(&format!("j{k}:\n  node_id: {k}\n")), "{bus}");
        }
        for m in ["large", "medium", "small"] {
            assert!(dir.join(format!("{m}.eds")).is_file());
        }
        std::fs::remove_dir_all(&dir).ok();
    }
    // Six drives, one mate twisted by 90 deg: puma6.
    let (code, out, err) = discover_across_processes("puma6", &[], &[]);
    assert_eq!(code, Some(0), "puma6: {out}\n{err}");
    let d: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        d["assembly"], "thesis-wrist:AA-RR-RR-AR-RR-AA@0,0,0,0,0,0,90,0,0",
        "{d}"
    );
    assert_eq!(d["nodes"].as_array().unwrap().len(), 6, "{d}");
}

#[test]
fn mrr_discover_refuses_two_drives_with_one_serial_with_exit_2() {
    let _one_at_a_time = common::exclusive();
    let (code, out, err) = discover_across_processes("puma", &["--serials", "5,5,6"], &[]);
    assert_eq!(code, Some(2), "{out}\n{err}");
    assert!(err.contains("two nodes have serial number 5"), "{err}");
}

#[test]
fn mrr_discover_on_a_bus_with_no_unconfigured_drive_exits_5() {
    let _one_at_a_time = common::exclusive();
    let (server, addr) = common::serve("20");
    let procs = Processes(vec![server]);
    let d = common::spawn(&["discover", "--bus", &addr, "--timeout", "0.1"]);
    let (code, out, err) = common::wait_bounded(d, Duration::from_secs(15));
    drop(procs);
    assert_eq!(code, Some(5), "{out}\n{err}");
    assert!(
        err.contains("no unconfigured node answered the LSS fastscan reset within 0.1 s"),
        "{err}"
    );
}

/// Plug and play to the end: `control run --discover` finds puma's drives
/// started unconfigured, names the assembly, computes its bounds and closes
/// the loop on them; a bounds file for another robot is refused (exit 2)
/// before any drive is enabled.
#[test]
fn control_run_discovers_the_robot_and_closes_the_loop_across_processes() {
    let _one_at_a_time = common::exclusive();
    let run = [
        "control",
        "run",
        "--discover",
        "--trajectory",
        "sine:10,2",
        "--duration",
        "1.5",
        // Function, not timing: a busy machine's missed deadlines are the
        // timing soak's business.
        "--miss-budget",
        "100",
        "--format",
        "json",
    ];
    let (code, out, err) = against_unconfigured_drives("puma", &[], &run);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["discovered"]["assembly"], "thesis:AA-RR-RR", "{v}");
    assert!(v["cycles"].as_u64().unwrap() > 100, "{v}");
    assert!(v["reaction"].is_null(), "{v}");
    assert_eq!(v["joints"].as_array().unwrap().len(), 3);

    let dir = std::env::temp_dir().join(format!("mrr-discover-wrong-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scara = common::bounds_file(&dir, "scara", "sine:10,2");
    let wrong = [&run[..], &["--bounds", scara.to_str().unwrap()]].concat();
    let (code, out, err) = against_unconfigured_drives("puma", &[], &wrong);
    assert_eq!(code, Some(2), "{out}\n{err}");
    assert!(
        err.contains("--bounds is for `thesis:AR-RR-RA") && err.contains("form `thesis:AA-RR-RR`"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The drives name modules of the embedded catalog; discovered against a
/// catalog without them (tests/fixtures/good/mini.yaml has one joint, `j`),
/// their product codes are refused by value and node, exit 2.
#[test]
fn mrr_discover_refuses_a_product_code_the_catalog_does_not_know_with_exit_2() {
    let _one_at_a_time = common::exclusive();
    let mini = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/good/mini.yaml");
    let (code, out, err) = against_unconfigured_drives(
        "puma",
        &[],
        &["discover", "--timeout", "0.1", "--catalog", mini],
    );
    assert_eq!(code, Some(2), "{out}\n{err}");
    assert!(err.contains("product code"), "{err}");
}
