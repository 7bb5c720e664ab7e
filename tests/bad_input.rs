//! Every kind of bad catalog input, run through the real binary: exit 2, a
//! message naming file, line and field, and no panic.

use crate::common;
use common::mrr;

/// (fixture, line, field, words of the message).
const CASES: &[(&str, usize, &str, &str)] = &[
    (
        "malformed_yaml",
        10,
        "joints.j.description",
        "mapping values are not allowed",
    ),
    (
        "missing_field",
        11,
        "joints.j.motor",
        "missing field `rated_power_w`",
    ),
    (
        "wrong_type",
        21,
        "joints.j.harmonic_drive.ratio",
        "invalid type: string \"one hundred\", expected f64",
    ),
    (
        "unknown_field",
        38,
        "joints.j.mass",
        "unknown field `rotr_kg`",
    ),
    (
        "unknown_module",
        75,
        "layouts.two.sequence[2].module",
        "unknown module `tub`",
    ),
    (
        "unknown_port",
        87,
        "assemblies.graph.mates[2].child",
        "module `j` has no port `in_radail`",
    ),
    (
        "tube_fits_no_port",
        56,
        "links.tube.ports[1].interface",
        "interface `i2` fits no input port of any module",
    ),
    (
        "port_used_twice",
        88,
        "assemblies.graph.mates[3]",
        "port `j1.out_radial` is used by more than one mate",
    ),
    (
        "implausible_mass",
        49,
        "links.tube.mass_kg",
        "beyond any module of a modular arm (at most 1000 kg)",
    ),
    (
        "stribeck_without_velocity",
        19,
        "joints.j.harmonic_drive.stribeck_velocity_rad_s",
        "a Stribeck excess needs its velocity",
    ),
    (
        "negative_mass",
        49,
        "links.tube.mass_kg",
        "must be positive, is -1.5",
    ),
    (
        "zero_mass",
        35,
        "joints.j.mass.rotational_kg",
        "must be positive, is 0",
    ),
    (
        "non_finite",
        25,
        "joints.j.harmonic_drive.stiffness_k1_nm_per_rad",
        "inf is not a finite number",
    ),
    (
        "empty_layout",
        72,
        "layouts.two.sequence",
        "layout has no modules",
    ),
    (
        "ranges_per_joint",
        82,
        "assemblies.arm.ranges_deg",
        "1 ranges for 2 joints: one per joint",
    ),
    (
        "negative_task_payload",
        91,
        "tasks.reach.payload_kg",
        "must not be negative, is -2",
    ),
    (
        "task_obstacle_zero_size",
        97,
        "tasks.reach.obstacles[0].shape.box.size_mm[1]",
        "must be positive, is 0",
    ),
    (
        "task_point_axis_not_unit",
        94,
        "tasks.reach.points[0].axis",
        "is not a unit vector",
    ),
    (
        "rule_chooses_a_tube_as_joint",
        73,
        "layouts.two.joints.from[1]",
        "`tube` is not a joint",
    ),
    (
        "rule_zero_joints",
        74,
        "layouts.two.joints.count",
        "a rule chooses 1 to 12 joints",
    ),
    (
        "rule_without_tool",
        71,
        "layouts.two",
        "missing field `tool`",
    ),
    (
        "cycle",
        89,
        "assemblies.graph.mates[4]",
        "mates form a cycle through j1 -> j2 -> t -> j1",
    ),
];

#[test]
fn every_bad_fixture_is_reported_with_file_line_and_field() {
    let dir = std::fs::read_dir("tests/fixtures/bad").unwrap();
    let mut files: Vec<String> = dir
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut expected: Vec<String> = CASES.iter().map(|c| format!("{}.yaml", c.0)).collect();
    expected.sort();
    assert_eq!(
        files, expected,
        "every fixture has a case and every case a fixture"
    );
    for (name, line, field, words) in CASES {
        let path = format!("tests/fixtures/bad/{name}.yaml");
        let (code, _, err) = mrr(&["--catalog", &path, "catalog", "validate"]);
        assert_eq!(code, 2, "{name}: exit code; stderr: {err}");
        assert!(!err.contains("panicked"), "{name} panicked: {err}");
        let located = format!("{path}:{line}:");
        let line_of_error = err
            .lines()
            .find(|l| l.contains(&located))
            .unwrap_or_else(|| panic!("{name}: no `{located}` in: {err}"));
        assert!(
            line_of_error.contains(&format!("`{field}`")),
            "{name}: field `{field}` not named: {line_of_error}"
        );
        assert!(
            line_of_error.contains(words),
            "{name}: `{words}` not said: {line_of_error}"
        );
    }
}

#[test]
fn the_good_fixture_is_valid_and_its_assemblies_build() {
    let (code, out, err) = mrr(&[
        "--catalog",
        "tests/fixtures/good/mini.yaml",
        "catalog",
        "validate",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("catalog valid"));
    for a in ["arm", "graph", "two:AR-RA"] {
        let (code, _, err) = mrr(&[
            "--catalog",
            "tests/fixtures/good/mini.yaml",
            "dh",
            "--assembly",
            a,
        ]);
        assert_eq!(code, 0, "{a}: {err}");
    }
}

#[test]
fn problems_in_several_files_are_all_reported() {
    let dir = std::env::temp_dir().join(format!("mrr-bad-many-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mini = std::fs::read_to_string("tests/fixtures/good/mini.yaml").unwrap();
    // Two mistakes in one file, and a third file that does not parse.
    let two = mini
        .replace("    mass_kg: 1.5\n", "    mass_kg: -1.5\n")
        .replace("      ratio: 100\n", "      ratio: -100\n");
    std::fs::write(dir.join("a.yaml"), two).unwrap();
    std::fs::write(dir.join("b.yaml"), "tasks: [unclosed\n").unwrap();
    let (code, _, err) = mrr(&["--catalog", dir.to_str().unwrap(), "catalog", "validate"]);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(code, 2);
    assert!(err.contains("3 problems"), "{err}");
    assert!(
        err.contains("a.yaml:")
            && err.contains("`links.tube.mass_kg`")
            && err.contains("`joints.j.harmonic_drive.ratio`"),
        "{err}"
    );
    assert!(err.contains("b.yaml:"), "{err}");
}

#[test]
fn bad_command_line_input_exits_2_without_panic() {
    let cases: &[&[&str]] = &[
        &["dh", "--assembly", "nonesuch"],
        &["dh", "--assembly", "thesis:AA-RR"],
        &["dh", "--assembly", "thesis:AX-RR-RR"],
        &["dh", "--assembly", "thesis#64"],
        &["dh", "--assembly", "thesis:AA-RR-RR@0,45,0,0,0,0"],
        &["fk", "--assembly", "puma", "--q", "1,2"],
        &["fk", "--assembly", "puma", "--q", "a,b,c"],
        &["fk", "--assembly", "puma", "--q", "0,2,0"],
        &["fk", "--assembly", "puma", "--q", "0,inf,0"],
        &["enumerate", "--layout", "nonesuch"],
        &["screen", "--samples", "0"],
        &["screen", "--voxel", "-1"],
        &["screen", "--near-singular", "2"],
        &["screen", "--task-points", "moon"],
        &["experiment", "thesis", "--rate", "3"],
        &["experiment", "thesis", "--sweep", "50,30000"],
        &["experiment", "thesis", "--trials", "0"],
        &["experiment", "thesis", "--delta-f", "saturated:-1"],
        &["experiment", "thesis", "--delta-f", "sideways"],
        &["demo", "--law", "lqr"],
        &["ik", "--assembly", "puma"],
        &[
            "ik",
            "--assembly",
            "puma",
            "--pose",
            "1,2,3",
            "--position",
            "1,2,3",
        ],
        &["ik", "--assembly", "puma", "--pose", "1,2,3"],
        &["ik", "--assembly", "puma", "--position", "1,2"],
        &[
            "ik",
            "--assembly",
            "puma",
            "--target",
            "[[1,0,0,0],[0,1,0,0]]",
        ],
        &[
            "ik",
            "--assembly",
            "puma",
            "--target",
            "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]",
        ],
        &[
            "ik",
            "--assembly",
            "puma",
            "--position",
            "1,0,1",
            "--starts",
            "0",
        ],
        &[
            "ik",
            "--assembly",
            "puma",
            "--position",
            "1,0,1",
            "--tolerance",
            "-1",
        ],
        &[
            "ros2",
            "--assembly",
            "puma",
            "-o",
            "/tmp/x",
            "--samples",
            "0",
        ],
        &["--catalog", "/nonexistent/catalog", "catalog", "list"],
    ];
    for args in cases {
        let (code, _, err) = mrr(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

/// Each kind of mistake in a bounds file, for `mrr control run`, `mrr demo`
/// and `mrr experiment run` alike: exit 2,
/// the file named, the line and column for syntax and type errors, every
/// out-of-range value at once; and bad bus and node settings, refused
/// before any bus is opened.
#[test]
fn control_run_and_drive_emulate_refuse_bad_input_before_the_bus() {
    let dir = "tests/fixtures/bounds";
    let cases: &[(&str, &[&str])] = &[
        ("syntax.yaml", &["syntax.yaml:12:12", "mapping values"]),
        (
            "unknown_field.yaml",
            &["unknown_field.yaml:13:3", "gain_schedule"],
        ),
        ("wrong_type.yaml", &["wrong_type.yaml:9:7", "work"]),
        // A JSON bounds file is read as JSON, its place named the same way.
        ("syntax.json", &["syntax.json:5:3", "expected `,`"]),
        (
            "out_of_range.yaml",
            &["joints[0] (j1).ratio", "joints[1] (j2).torque_limit"],
        ),
        ("no_such_file.yaml", &["no_such_file.yaml", "cannot read"]),
        (
            "bad_controller.yaml",
            &[
                "controller.rate_hz: -5",
                "controller.supervision.watchdog_s: NaN",
                "controller.robust[0].k32: 0",
            ],
        ),
        // A law constant that is not a number, a friction below zero:
        // both named, with the joint.
        (
            "nan_constant.yaml",
            &[
                "joints[0] (j1).constants.link_kd: NaN",
                "joints[0] (j1).friction.coulomb: -9.5",
            ],
        ),
        // A file from before the bounds file carried the controller.
        ("old_format.yaml", &["old_format.yaml:8:1", "link_kp"]),
    ];
    for (file, needles) in cases {
        let path = format!("{dir}/{file}");
        // Every loop that reads a bounds file refuses it the same way.
        // Port 1 on loopback: nothing listens, but nothing may get that far.
        for args in [
            &["control", "run", "--bus", "127.0.0.1:1", "--bounds", &path][..],
            &["demo", "--bounds", &path],
            &["experiment", "run", "--bounds", &path],
        ] {
            let (code, _, err) = mrr(args);
            assert_eq!(code, 2, "{args:?}: {err}");
            for n in *needles {
                assert!(err.contains(n), "{args:?}: `{n}` not in {err}");
            }
        }
    }
    let good = format!("{dir}/good.yaml");
    let more: &[(&[&str], &str)] = &[
        (
            &[
                "control",
                "run",
                "--bus",
                "127.0.0.1:1",
                "--bounds",
                &good,
                "--trajectory",
                "sine:20,2",
            ],
            "faster than the bounds",
        ),
        (
            &[
                "control",
                "run",
                "--bus",
                "127.0.0.1:1",
                "--bounds",
                &good,
                "--trajectory",
                "sine:-1,2",
            ],
            "sine:AMPLITUDE_DEG,PERIOD_S",
        ),
        (
            &[
                "control",
                "run",
                "--bus",
                "127.0.0.1:1",
                "--bounds",
                &good,
                "--rate",
                "0",
            ],
            "--rate",
        ),
        (
            &["control", "run", "--bus", "nowhere", "--bounds", &good],
            "--bus `nowhere`",
        ),
        (
            &[
                "drive",
                "emulate",
                "--bus",
                "127.0.0.1:1",
                "--assembly",
                "puma",
                "--nodes",
                "1,1,2",
            ],
            "given twice",
        ),
        (
            &[
                "drive",
                "emulate",
                "--bus",
                "127.0.0.1:1",
                "--assembly",
                "puma",
                "--nodes",
                "1,2",
            ],
            "2 node ids for 3 joints",
        ),
        (
            &[
                "drive",
                "emulate",
                "--bus",
                "127.0.0.1:1",
                "--assembly",
                "nonesuch",
            ],
            "nonesuch",
        ),
    ];
    for (args, needle) in more {
        let (code, _, err) = mrr(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    // The good file is good: it gets as far as the bus, which is not there:
    // the run could not start (exit 4), the address named.
    let (code, _, err) = mrr(&["control", "run", "--bus", "127.0.0.1:1", "--bounds", &good]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("--bus 127.0.0.1:1: no bus answers"), "{err}");
}

/// One unreadable file is one problem: the names it declares are not
/// reported again as unknown wherever the other files use them.
#[test]
fn an_unreadable_file_is_reported_once_without_follow_on_unknowns() {
    let dir = std::env::temp_dir().join(format!("mrr-followon-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for e in std::fs::read_dir("modules-catalog").unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        // A type error in links.yaml: serde cannot read the file at all.
        let text = if p.ends_with("links.yaml") {
            text.replacen("mass_kg: ", "mass_kg: heavy #", 1)
        } else {
            text
        };
        std::fs::write(dir.join(p.file_name().unwrap()), text).unwrap();
    }
    let (code, _, err) = mrr(&["--catalog", dir.to_str().unwrap(), "catalog", "validate"]);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("1 problem in the catalog"), "{err}");
    assert!(
        err.contains("links.yaml:") && err.contains("mass_kg"),
        "{err}"
    );
    assert!(!err.contains("unknown module"), "{err}");
}

/// The bad inputs a new user hit, each refused with its reason (exit 2).
#[test]
fn requests_that_cannot_be_what_was_meant_are_refused() {
    let dir = std::env::temp_dir().join(format!("mrr-refuse-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("other")).unwrap();
    std::fs::write(dir.join("other/notes.txt"), "mine").unwrap();
    let other = dir.join("other");
    let cases: &[(&[&str], &str)] = &[
        // A fault that can never fire.
        (&["demo", "--fault", "lost:99@0.5"], "drives 1 to 3"),
        (
            &["demo", "--duration", "1", "--fault", "lost:2@5"],
            "never happen",
        ),
        // --report with --shard would write a report of a part.
        (
            &["screen", "--shard", "1/4", "--report", "/tmp/x"],
            "cannot be used with",
        ),
        // --format where the output has one form.
        (
            &["urdf", "-a", "puma", "--format", "json"],
            "no other format",
        ),
        (&["drive", "eds", "--format", "yaml"], "no other format"),
        (
            &[
                "calibrate",
                "synth",
                "--kind",
                "friction",
                "--format",
                "json",
            ],
            "no other format",
        ),
        // A report into a folder that holds something else.
        (
            &[
                "screen",
                "--samples",
                "16",
                "--no-collision",
                "--report",
                other.to_str().unwrap(),
            ],
            "mrr did not write",
        ),
    ];
    for (args, needle) in cases {
        let (code, out, err) = mrr(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?} printed {out}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("other/notes.txt")).unwrap(),
        "mine"
    );
    // Negative numbers need no `=`, for a list and for a single value.
    let (code, _, err) = mrr(&[
        "dynamics",
        "-a",
        "puma",
        "--q",
        "-0.5,0,0",
        "--payload",
        "-5",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("-5 kg is not a mass"), "{err}");
    // The same for the torque check's payload in screening.
    for bad in ["-5", "NaN", "1e6"] {
        let (code, _, err) = mrr(&[
            "screen",
            "--samples",
            "4",
            "--no-collision",
            "--payload",
            bad,
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("payload") && err.contains("kg"),
            "{bad}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A bad key twist given in an id is the id's problem, reported once, not
/// an error of the embedded layouts.yaml.
#[test]
fn a_bad_twist_in_an_id_is_blamed_on_the_id_once() {
    let (code, _, err) = mrr(&["dh", "-a", "thesis:AA-RR-RR@0,0,0,0,45,0"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("1 problem") && err.contains("the id's twist 5 (45 deg)"),
        "{err}"
    );
    assert!(!err.contains("layouts.yaml"), "{err}");
}

/// A catalog file too large to be one is refused without being parsed.
#[test]
fn a_catalog_file_over_the_size_limit_is_refused() {
    let path = std::env::temp_dir().join(format!("mrr-huge-{}.yaml", std::process::id()));
    let big = "# padding\n".repeat((1 << 20) / 10 + 1);
    std::fs::write(&path, big).unwrap();
    let (code, _, err) = mrr(&["--catalog", path.to_str().unwrap(), "catalog", "validate"]);
    std::fs::remove_file(&path).ok();
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("a catalog file is at most 1048576 bytes"),
        "{err}"
    );
}

/// Lines of a file that looks like /etc/passwd, and their fields: what a
/// message must not show.
const PASSWD: &str = "root:x:0:0:root:/root:/bin/bash\n\
daemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n\
mrrtester:x:1000:1000:Secret Person,,,:/home/mrrtester:/bin/zsh\n";

/// Every piece of `text` of 5 or more characters (its lines, and their
/// `:`- and space-separated fields) that `message` repeats.
fn echoed<'a>(text: &'a str, message: &str) -> Vec<&'a str> {
    text.lines()
        .flat_map(|l| std::iter::once(l).chain(l.split([':', ' '])))
        .filter(|piece| piece.len() >= 5 && message.contains(piece))
        .collect()
}

/// `--catalog` on a file that is no catalog (issue 32's `/etc/passwd`):
/// exit 2, the file and line named, said to be no catalog, and none of its
/// contents in the message, which is one short line. The same in a folder
/// of YAML files beside a good one: a sentence, a list, bytes that are not
/// UTF-8 (named at their line, counted here), and a value past 40
/// characters in a real catalog field.
#[test]
fn a_file_that_is_no_catalog_is_named_and_not_pasted() {
    let dir = std::env::temp_dir().join(format!("mrr-not-a-catalog-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let passwd = dir.join("passwd");
    std::fs::write(&passwd, PASSWD).unwrap();
    let mut files = vec![(passwd.to_str().unwrap().to_owned(), PASSWD.to_owned())];
    if let Ok(real) = std::fs::read_to_string("/etc/passwd") {
        files.push(("/etc/passwd".into(), real));
    }
    for (path, text) in &files {
        let (code, out, err) = mrr(&["--catalog", path, "catalog", "validate"]);
        assert_eq!(code, 2, "{path}: {err}");
        assert!(out.is_empty(), "{out}");
        assert!(err.contains(&format!("{path}:1:")), "{err}");
        assert!(err.contains("not a catalog file"), "{err}");
        assert_eq!(echoed(text, &err), Vec::<&str>::new(), "{err}");
        assert_eq!(err.lines().count(), 2, "{err}");
        assert!(err.len() < 300, "{} bytes: {err}", err.len());
    }
    // A folder: a good catalog file and four bad ones.
    let folder = dir.join("catalog");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::copy("tests/fixtures/good/mini.yaml", folder.join("mini.yaml")).unwrap();
    let sentence = "remember to order more harmonic drives\n";
    let list = "# shopping\n- flexsplines\n- wave generators\n";
    let binary: &[u8] = b"ok: 1\nstill: ascii\nhere \xff\xfe comes a bad byte\n";
    let long = "w".repeat(300);
    let mini = std::fs::read_to_string("tests/fixtures/good/mini.yaml").unwrap();
    let field = mini.replacen(
        "    mass_kg: 1.5\n",
        &format!("    mass_kg: \"{long}\"\n"),
        1,
    );
    assert_ne!(field, mini);
    std::fs::write(folder.join("notes.yaml"), sentence).unwrap();
    std::fs::write(folder.join("list.yml"), list).unwrap();
    std::fs::write(folder.join("blob.yaml"), binary).unwrap();
    let (code, _, err) = mrr(&["--catalog", folder.to_str().unwrap(), "catalog", "validate"]);
    assert_eq!(code, 2, "{err}");
    let f = |name: &str| folder.join(name).display().to_string();
    assert!(
        err.contains(&format!("{}:1:1: not a catalog file", f("notes.yaml"))),
        "{err}"
    );
    // The list starts on line 2, after its comment.
    assert!(
        err.contains(&format!("{}:2:1: not a catalog file", f("list.yml"))),
        "{err}"
    );
    let bad_line = 1 + binary[..binary.iter().position(|&b| b == 0xff).unwrap()]
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    assert_eq!(bad_line, 3);
    assert!(
        err.contains(&format!("{}:{bad_line}:", f("blob.yaml"))) && err.contains("not UTF-8"),
        "{err}"
    );
    for text in [sentence, list] {
        assert_eq!(echoed(text, &err), Vec::<&str>::new(), "{err}");
    }
    assert!(
        !err.contains("comes a bad byte") && !err.contains(&long),
        "{err}"
    );
    // A long value in a real field: its length, not the value.
    std::fs::remove_dir_all(&folder).unwrap();
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("mini.yaml"), &field).unwrap();
    let (code, _, err) = mrr(&["--catalog", folder.to_str().unwrap(), "catalog", "validate"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        !err.contains("wwwww") && err.contains("(300 characters)"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A sample count past the option's range is refused (exit 2) with the
/// range, before any buffer is sized, not an abort (134).
#[test]
fn a_sample_count_too_large_for_memory_is_refused_with_the_limit() {
    let (code, _, err) = mrr(&["screen", "--samples", "100000000000"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("must be 1 to 10000000"), "{err}");
}
