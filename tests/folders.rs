//! Folders mrr writes (`ros2 -o`, `screen --report`, `experiment thesis
//! --report`) never cost the user a file: one mrr did not write is refused,
//! a file it wrote and the user edited is refused, `--force` replaces only
//! what mrr wrote, and a new robot leaves nothing of the old one
//! (docs/cli.md, "Folders mrr writes").

use crate::common::mrr;
use std::path::{Path, PathBuf};

const WHO: [&str; 2] = ["--maintainer", "Ada Lovelace <ada@lab.org>"];

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mrr-folders-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn ros2(assembly: &str, dir: &Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec![
        "ros2",
        "-a",
        assembly,
        "-o",
        dir.to_str().unwrap(),
        "--samples",
        "64",
    ];
    args.extend(WHO);
    args.extend(extra);
    let (code, _, err) = mrr(&args);
    (code, err)
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_new_robot_leaves_no_file_of_the_old_one() {
    let d = temp("robots");
    assert_eq!(ros2("puma", &d, &[]).0, 0);
    assert!(files(&d).iter().any(|f| f.contains("puma.urdf")));
    let (code, err) = ros2("puma6", &d, &[]);
    assert_eq!(code, 0, "{err}");
    let now = files(&d);
    assert!(
        !now.iter()
            .any(|f| f.contains("puma.") || f.contains("puma_")),
        "{now:?}"
    );
    assert!(now.iter().any(|f| f == "puma6/urdf/puma6.urdf"), "{now:?}");
    assert!(
        now.iter()
            .any(|f| f == "puma6_moveit_config/launch/demo.launch.py"),
        "{now:?}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_edited_file_is_refused_then_replaced_only_with_force() {
    let d = temp("edit");
    assert_eq!(ros2("puma", &d, &[]).0, 0);
    let edited = files(&d)
        .into_iter()
        .find(|f| f.ends_with("ros2_controllers.yaml"))
        .unwrap();
    let path = d.join(&edited);
    let mine = format!(
        "{}# tuned by hand\n",
        std::fs::read_to_string(&path).unwrap()
    );
    std::fs::write(&path, &mine).unwrap();
    let (code, err) = ros2("puma", &d, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(&edited) && err.contains("--force"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        mine,
        "the edit was lost"
    );
    // A file the user added beside the package is kept, --force or not.
    std::fs::write(d.join("NOTES.txt"), "mine").unwrap();
    let (code, err) = ros2("puma", &d, &["--force"]);
    assert_eq!(code, 0, "{err}");
    assert_ne!(std::fs::read_to_string(&path).unwrap(), mine);
    assert_eq!(
        std::fs::read_to_string(d.join("NOTES.txt")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_folder_mrr_did_not_write_is_refused_for_every_command_that_writes_one() {
    let d = temp("foreign");
    std::fs::create_dir_all(d.join("urdf")).unwrap();
    std::fs::write(d.join("urdf/robot.urdf"), "mine").unwrap();
    let dir = d.to_str().unwrap();
    let cases: [&[&str]; 3] = [
        &["ros2", "-a", "puma", "-o", dir, WHO[0], WHO[1]],
        &[
            "screen",
            "--samples",
            "16",
            "--no-collision",
            "--report",
            dir,
        ],
        &["experiment", "thesis", "--trials", "1", "--report", dir],
    ];
    for args in cases {
        let (code, out, err) = mrr(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(
            err.contains("mrr did not write") && err.contains("urdf/robot.urdf"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(files(&d), ["urdf/robot.urdf"]);
    // With --force mrr writes beside it, and a later run removes only its own.
    let (code, err) = ros2("puma", &d, &["--force"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = ros2("scara", &d, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(files(&d).contains(&"urdf/robot.urdf".to_owned()));
    assert_eq!(
        std::fs::read_to_string(d.join("urdf/robot.urdf")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// A report written where an earlier one was leaves none of its pages.
#[test]
fn a_report_replaces_an_earlier_one_without_stale_pages() {
    let d = temp("rereport");
    let run = |layout: &str| {
        let (code, _, err) = mrr(&[
            "screen",
            "--layout",
            layout,
            "--samples",
            "16",
            "--no-collision",
            "--report",
            d.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
    };
    run("thesis");
    assert!(d.join("assemblies/63.html").exists());
    // The bench layout has one assembly: page 63 of the thesis must go.
    run("bench");
    assert!(d.join("assemblies/0.html").exists());
    assert!(
        !d.join("assemblies/63.html").exists(),
        "a stale page survived"
    );
    std::fs::remove_dir_all(&d).ok();
}
