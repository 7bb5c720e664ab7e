//! The exit-code seam (src/failure.rs, docs/cli.md "Exit codes"): one
//! case per kind, each from a real mistake or a real outcome, and an I/O
//! failure that gets the same code whether it hits a file or standard
//! output.

use crate::common::{self, mrr};
use std::process::{Command, Stdio};

#[test]
fn bad_input_is_2_and_the_closest_name_is_suggested() {
    for (given, want) in [("PUMA", "puma"), ("pumaa", "puma")] {
        let (code, _, err) = mrr(&["dh", "-a", given]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(&format!("did you mean `{want}`?")), "{err}");
    }
    let (code, _, err) = mrr(&["enumerate", "--layout", "thesys"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("did you mean `thesis`?"), "{err}");
    // A name far from every catalog name gets no guess.
    let (code, _, err) = mrr(&["dh", "-a", "nonesuch"]);
    assert_eq!(code, 2);
    assert!(!err.contains("did you mean"), "{err}");
}

#[test]
fn a_safety_reaction_is_3() {
    let (code, out, err) = mrr(&["demo", "--assembly", "puma", "--fault", "lost:2@1.0"]);
    assert_eq!(code, 3, "{err}");
    assert!(!out.is_empty(), "the report is still printed");
}

#[test]
fn a_bus_that_cannot_be_reached_or_bound_is_4_with_its_address() {
    let dir = std::env::temp_dir().join(format!("mrr-exit4-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bounds = common::bounds_file(&dir, "puma", "sine:10,2");
    // A port nobody listens on: bind one, learn its number, close it.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let (code, out, err) = mrr(&[
        "control",
        "run",
        "--bus",
        &addr,
        "--bounds",
        bounds.to_str().unwrap(),
        "--duration",
        "1",
    ]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains(&addr), "{err}");
    assert!(out.is_empty(), "{out}");
    // An address already taken.
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let (code, _, err) = mrr(&["bus", "serve", "--listen", &addr, "--duration", "1"]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains(&addr) && err.contains("in use"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn drive_emulate_says_when_it_is_on_the_bus() {
    let (server, addr) = common::serve("10");
    let (code, out, err) = mrr(&[
        "drive",
        "emulate",
        "--bus",
        &addr,
        "--assembly",
        "puma",
        "--duration",
        "0.3",
    ]);
    common::stop(server);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(&format!("ready: drives 1,2,3 of `puma` on the bus {addr}")),
        "{err}"
    );
    assert!(
        !out.contains("ready:"),
        "the report stays on standard output alone"
    );
}

#[test]
fn control_run_with_no_drives_prints_no_figures_it_never_read() {
    let dir = std::env::temp_dir().join(format!("mrr-nofig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bounds = common::bounds_file(&dir, "puma", "sine:10,2");
    let (server, addr) = common::serve("10");
    let (code, out, err) = mrr(&[
        "control",
        "run",
        "--bus",
        &addr,
        "--bounds",
        bounds.to_str().unwrap(),
        "--duration",
        "1",
    ]);
    common::stop(server);
    assert_eq!(code, 4, "{err}");
    assert!(out.contains("node 1: never answered"), "{out}");
    assert!(!out.contains("rated 0.000"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_search_that_finds_nothing_is_5() {
    let (code, _, err) = mrr(&["ik", "--assembly", "puma", "--position", "10,0,0"]);
    assert_eq!(code, 5, "{err}");
}

/// `/dev/full` takes no byte: a file there and standard output there
/// fail alike, exit 6, never 2.
#[test]
fn a_failed_write_is_6_to_a_file_and_to_standard_output() {
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("no /dev/full here: skipping");
        return;
    }
    let (code, _, err) = mrr(&["urdf", "-a", "puma", "-o", "/dev/full"]);
    assert_eq!(code, 6, "{err}");
    assert!(err.contains("/dev/full"), "{err}");
    let out = Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args(["dh", "-a", "puma"])
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(6), "{err}");
    assert!(err.contains("standard output"), "{err}");
    // A folder that cannot be made fails before any work.
    let (code, _, err) = mrr(&[
        "screen",
        "--layout",
        "thesis-wrist",
        "--report",
        "/proc/mrr/x",
    ]);
    assert_eq!(code, 6, "{err}");
}

/// Every option that takes a number hears its limits, negative values
/// included, before anything runs.
#[test]
fn numbers_outside_their_range_are_refused_with_the_limit() {
    let cases: &[(&[&str], &str)] = &[
        (&["screen", "--samples", "-5"], "must be 1 to 10000000"),
        (
            &["screen", "--coarse", "100000000000"],
            "must be 0 to 1000000",
        ),
        (
            &["screen", "--voxel", "1e-9"],
            "must be a number >= 0.001 and <= 1",
        ),
        (
            &["screen", "--near-singular", "2"],
            "must be a number > 0 and <= 1",
        ),
        (&["screen", "--payload", "-5"], "0 to 1000 kg"),
        (
            &["bounds", "-a", "puma", "--payload", "1e9"],
            "0 to 1000 kg",
        ),
        (
            &["ik", "-a", "puma", "--position", "1,0,1", "--starts", "-1"],
            "must be 1 to 1000000",
        ),
        (
            &[
                "ros2",
                "-a",
                "puma",
                "-o",
                "/tmp/x",
                "--maintainer",
                "A <a@b.org>",
                "--samples",
                "-5",
            ],
            "must be 1 to 10000000",
        ),
        (
            &["calibrate", "synth", "--kind", "friction", "--points", "2"],
            "must be 4 to 1000000",
        ),
        (&["demo", "--seed", "-1"], "must be 0 to"),
        // Options whose negative value clap used to call an unknown
        // argument: now they reach their range.
        (
            &["simulate", "-a", "puma", "--sine", "-1"],
            "must be a number > 0",
        ),
        (
            &["calibrate", "synth", "--kind", "stiffness", "--max", "-1"],
            "must be a number > 0",
        ),
        (
            &["calibrate", "synth", "--kind", "stiffness", "--noise", "-1"],
            "must be a number >= 0",
        ),
        (&["bus", "serve", "--cpu", "-1"], "must be 0 to 4095"),
        (&["demo", "--duration", "-1"], "-1 must be positive"),
        (&["bus", "serve", "--duration", "-1"], "must be > 0"),
        (
            &[
                "control",
                "run",
                "--bus",
                "127.0.0.1:1",
                "--bounds",
                "x",
                "--miss-budget",
                "-1",
            ],
            "must be a number >= 0 and <= 100",
        ),
    ];
    for (args, needle) in cases {
        let (code, out, err) = mrr(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
    // Work past the estimate's threshold asks for --yes, with the estimate.
    let (code, _, err) = mrr(&["screen", "--samples", "5000000"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--yes") && err.contains("64 assemblies"),
        "{err}"
    );
}
