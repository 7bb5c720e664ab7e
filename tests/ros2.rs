//! `mrr ros2` packages checked by independent readers: pinocchio's URDF and
//! SRDF readers load them, coal (through pinocchio) finds no collision of
//! a never-colliding pair on fresh samples of the URDF's own geometry, and
//! the YAML files name the URDF's joints (`tests/ros2/check_package.py`).
//! urdfdom's `check_urdf` accepts each URDF. Each `<robot>_moveit_config`
//! beside it parses (YAML, RViz, package.xml, the launch file as Python),
//! names the SRDF's group and the URDF's joints, and declares every package
//! its launch file uses. No file is xacro, so none needs expanding. A
//! checker that cannot fail is no check: a pair that does collide, marked
//! "Never" by hand, and a dependency cut from package.xml must fail it.
//!
//! pinocchio (PyPI `pin`, pinned) and PyYAML are installed by `.ci/run`;
//! without them the test says so and skips, except under CI.

use crate::common::mrr;
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrr-ros2-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

const WHO: [&str; 2] = ["--maintainer", "Ada Lovelace <ada@lab.org>"];

fn package(assembly: &str, dir: &Path, extra: &[&str]) {
    let mut args = vec!["ros2", "--assembly", assembly, "-o", dir.to_str().unwrap()];
    args.extend(WHO);
    args.extend(extra);
    let (code, out, err) = mrr(&args);
    assert_eq!(code, 0, "{args:?}: {err}");
    assert!(out.contains("wrote ROS 2 package"), "{out}");
}

/// The robot package `mrr ros2 -o DIR` wrote into DIR (beside it, its
/// `_moveit_config`).
fn robot_pkg(dir: &Path) -> PathBuf {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            p.join("package.xml").is_file() && !p.to_string_lossy().ends_with("_moveit_config")
        })
        .unwrap_or_else(|| panic!("no robot package in {}", dir.display()))
}

fn check(dirs: &[PathBuf]) -> (bool, String) {
    let out = Command::new("python3")
        .arg("tests/ros2/check_package.py")
        .args(["2000", "7"])
        .args(dirs)
        .output()
        .expect("run python3");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

#[test]
fn packages_load_in_pinocchio_and_never_pairs_stay_apart_under_coal() {
    let root = temp("check");
    let bounds = root.join("puma.yaml");
    std::fs::create_dir_all(&root).unwrap();
    let (code, yaml, err) = mrr(&["bounds", "--assembly", "puma", "--format", "yaml"]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(&bounds, yaml).unwrap();
    let mut dirs = Vec::new();
    for a in [
        "puma",
        "puma6",
        "esi-config1",
        "esi-config2",
        "thesis#5",
        "thesis#40",
    ] {
        let d = root.join(a.replace('#', "_"));
        package(a, &d, &[]);
        dirs.push(d);
    }
    let canopen = root.join("puma-canopen");
    package(
        "puma",
        &canopen,
        &[
            "--hardware",
            "canopen",
            "--bounds",
            bounds.to_str().unwrap(),
        ],
    );
    for f in [
        "config/bus/bus.yml",
        "config/bus/large.eds",
        "config/bus/small.eds",
    ] {
        assert!(robot_pkg(&canopen).join(f).is_file(), "{f}");
    }
    dirs.push(canopen);
    // urdfdom reads every URDF with its ros2_control block.
    if Command::new("check_urdf").arg("--help").output().is_ok() {
        for d in &dirs {
            let urdf = std::fs::read_dir(robot_pkg(d).join("urdf"))
                .unwrap()
                .next()
                .unwrap()
                .unwrap()
                .path();
            let out = Command::new("check_urdf").arg(&urdf).output().unwrap();
            assert!(
                out.status.success()
                    && String::from_utf8_lossy(&out.stdout).contains("Successfully Parsed"),
                "{}: {}",
                urdf.display(),
                String::from_utf8_lossy(&out.stderr)
            );
        }
    } else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install check_urdf"
        );
    }
    if !crate::common::have_pinocchio("the ROS 2 package check") {
        return;
    }
    let (ok, text) = check(&dirs);
    assert!(ok, "{text}");
    assert_eq!(text.matches(": ok").count(), dirs.len(), "{text}");
    assert_eq!(
        text.matches(": moveit config ok").count(),
        dirs.len(),
        "{text}"
    );

    // esi-config1 leaves pairs checked (they collide somewhere in its
    // range): call one "Never" by hand, and the checker must catch it.
    let esi = &dirs[2];
    let srdf_path = std::fs::read_dir(robot_pkg(esi).join("srdf"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let srdf = std::fs::read_to_string(&srdf_path).unwrap();
    let urdf = std::fs::read_to_string(
        std::fs::read_dir(robot_pkg(esi).join("urdf"))
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path(),
    )
    .unwrap();
    // Links with geometry: those written with a body, not as `<link .../>`.
    let links: Vec<&str> = urdf
        .split("<link name=\"")
        .skip(1)
        .filter_map(|r| r.split_once("\">").map(|(n, _)| n))
        .filter(|n| !n.contains('"'))
        .collect();
    let listed = |a: &str, b: &str| {
        srdf.contains(&format!("link1=\"{a}\" link2=\"{b}\""))
            || srdf.contains(&format!("link1=\"{b}\" link2=\"{a}\""))
    };
    let checked: Vec<(&str, &str)> = links
        .iter()
        .enumerate()
        .flat_map(|(i, a)| links[i + 1..].iter().map(move |b| (*a, *b)))
        .filter(|(a, b)| !listed(a, b))
        .collect();
    assert!(!checked.is_empty(), "esi-config1 leaves no pair checked");
    let wrong: String = checked
        .iter()
        .map(|(a, b)| {
            format!("  <disable_collisions link1=\"{a}\" link2=\"{b}\" reason=\"Never\"/>\n")
        })
        .collect();
    std::fs::write(
        &srdf_path,
        srdf.replace("</robot>", &format!("{wrong}</robot>")),
    )
    .unwrap();
    let (ok, text) = check(std::slice::from_ref(esi));
    assert!(!ok && text.contains("'Never' pair"), "{text}");

    // A MoveIt package whose package.xml leaves out a package its launch
    // file starts must fail the checker too.
    let puma = &dirs[0];
    let xml = puma.join("puma_moveit_config/package.xml");
    let text = std::fs::read_to_string(&xml).unwrap();
    let cut = text.replace("  <exec_depend>moveit_ros_move_group</exec_depend>\n", "");
    assert_ne!(cut, text);
    std::fs::write(&xml, cut).unwrap();
    let (ok, text) = check(std::slice::from_ref(puma));
    assert!(
        !ok && text.contains("needs moveit_ros_move_group, which package.xml does not declare"),
        "{text}"
    );
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn the_same_seed_writes_the_same_package_and_bad_requests_are_refused() {
    let (a, b) = (temp("seed-a"), temp("seed-b"));
    package("puma6", &a, &["--samples", "500", "--seed", "3"]);
    package("puma6", &b, &["--samples", "500", "--seed", "3"]);
    for f in [
        "puma6/srdf/puma6.srdf",
        "puma6/urdf/puma6.urdf",
        "puma6/config/joint_limits.yaml",
        "puma6_moveit_config/config/joint_limits.yaml",
        "puma6_moveit_config/launch/demo.launch.py",
    ] {
        assert_eq!(
            std::fs::read_to_string(a.join(f)).unwrap(),
            std::fs::read_to_string(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let out = a.to_str().unwrap();
    // Each mistake named, all at once; nothing written.
    let bad = temp("bad");
    let (code, _, err) = mrr(&[
        "ros2",
        "--assembly",
        "puma",
        "-o",
        bad.to_str().unwrap(),
        "--hardware",
        "canopen",
        "--maintainer",
        "nobody",
        "--nodes",
        "1,2",
    ]);
    assert_eq!(code, 2, "{err}");
    for want in [
        "--maintainer `nobody`",
        "--hardware canopen needs --bounds",
        "--nodes: 2 ids given",
    ] {
        assert!(err.contains(want), "{want}: {err}");
    }
    assert!(!bad.exists(), "a refused request wrote files");
    // A bounds file for another assembly is refused.
    let (code, yaml, _) = mrr(&["bounds", "--assembly", "puma6", "--format", "yaml"]);
    assert_eq!(code, 0);
    let f = a.join("b.yaml");
    std::fs::write(&f, yaml).unwrap();
    let (code, _, err) = mrr(&[
        "ros2",
        "--assembly",
        "puma",
        "-o",
        out,
        "--hardware",
        "canopen",
        "--bounds",
        f.to_str().unwrap(),
        WHO[0],
        WHO[1],
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("it is for"), "{err}");
    // An unreadable bounds file is reported with the other problems.
    let (code, _, err) = mrr(&[
        "ros2",
        "--assembly",
        "puma",
        "-o",
        out,
        "--bounds",
        "/nonexistent/bounds.yaml",
        "--maintainer",
        "mrr user <user@example.com>",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("reserved for examples") && err.contains("/nonexistent/bounds.yaml"),
        "{err}"
    );
    for d in [a, b] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// `mrr ik` solutions put pinocchio's `tcp` frame on the target, from the
/// URDF `mrr urdf` writes: full poses of puma6 and scara and a
/// position of the thesis arm, each target the FK of joint values inside
/// the limits.
#[test]
fn ik_solutions_are_confirmed_by_pinocchios_fk() {
    if !crate::common::have_pinocchio("the ROS 2 package check") {
        return;
    }
    let root = temp("ik");
    std::fs::create_dir_all(&root).unwrap();
    for (a, q, kind) in [
        ("puma6", "0.3,0.2,-0.4,0.5,0.3,1.0", "pose"),
        ("scara", "0.4,0.3,0.5", "pose"),
        ("puma", "-1.2,0.4,-0.6", "position"),
    ] {
        let urdf = root.join(format!("{a}.urdf"));
        let (code, text, err) = mrr(&["urdf", "--assembly", a, "-o", urdf.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}{text}");
        let fk = crate::common::json(&["fk", "--assembly", a, "--q", q]);
        let t = &fk["tool"];
        let target = match kind {
            "pose" => vec!["--target".to_owned(), t.to_string()],
            _ => vec![
                "--position".to_owned(),
                format!("{},{},{}", t[0][3], t[1][3], t[2][3]),
            ],
        };
        let mut args = vec!["ik", "--assembly", a, "--format", "json"];
        args.extend(target.iter().map(String::as_str));
        let (code, out, err) = mrr(&args);
        assert_eq!(code, 0, "{a}: {err}");
        let doc = root.join(format!("{a}.json"));
        std::fs::write(&doc, &out).unwrap();
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(!v["solutions"].as_array().unwrap().is_empty(), "{a}");
        let check = Command::new("python3")
            .arg("tests/ros2/check_ik.py")
            .args([&urdf, &doc])
            .arg("1e-9")
            .output()
            .unwrap();
        assert!(
            check.status.success(),
            "{a}: {}{}",
            String::from_utf8_lossy(&check.stdout),
            String::from_utf8_lossy(&check.stderr)
        );
    }
    std::fs::remove_dir_all(&root).ok();
}
