//! `mrr screen` end to end: JSON shape, shards merged byte for byte, and the
//! HTML report rendered by headless Chromium with no missing resources.

use crate::common;
use common::mrr;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("mrr-screen-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&p).unwrap();
    p
}

#[test]
fn screen_json_has_the_documented_shape() {
    let (code, out, err) = mrr(&["screen", "--samples", "64", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["layout"], "thesis");
    assert_eq!(v["samples"], 64);
    assert!(v.get("ranking").is_none(), "no ranking unless --rank");
    let list = v["assemblies"].as_array().unwrap();
    assert_eq!(list.len(), 64);
    for key in [
        "id",
        "structurally_singular",
        "generic_rank",
        "equivalence_class",
        "manipulability",
        "reach",
        "workspace_volume",
        "collision_free_fraction",
        "joint_ranges",
        "task",
        "verdict",
        "reasons",
        "mass_kg",
        "modules",
        "reach_margin_m",
    ] {
        assert!(list[0].get(key).is_some(), "field {key}");
    }
    assert_eq!(
        v["classes"].as_array().unwrap().len(),
        64,
        "every thesis port assembly is its own robot"
    );
    let puma = list.iter().find(|a| a["id"] == "thesis:AA-RR-RR").unwrap();
    assert_eq!(puma["verdict"], "accept");
    let rot = &list[0];
    assert_eq!(rot["id"], "thesis:AA-AA-AA");
    assert_eq!(rot["structurally_singular"], true);
    assert_eq!(rot["generic_rank"], 1);
}

#[test]
fn merged_shards_equal_one_unsharded_run_byte_for_byte() {
    let dir = tmp("shards");
    let common = ["screen", "--samples", "48", "--format", "json"];
    let (code, whole, err) = mrr(&common);
    assert_eq!(code, 0, "{err}");
    let mut files = Vec::new();
    // Out of order on purpose: merge sorts by index.
    for k in [3, 1, 2] {
        let mut args = common.to_vec();
        let s = format!("{k}/3");
        args.extend(["--shard", &s]);
        let (code, lines, err) = mrr(&args);
        assert_eq!(code, 0, "{err}");
        assert!(lines.lines().count() > 1);
        let f = dir.join(format!("shard{k}.jsonl"));
        std::fs::write(&f, lines).unwrap();
        files.push(f.display().to_string());
    }
    let mut args = vec!["screen", "merge"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--format", "json"]);
    let (code, merged, err) = mrr(&args);
    assert_eq!(code, 0, "{err}");
    if merged != whole {
        let at = merged
            .lines()
            .zip(whole.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(0);
        let (m, w): (Vec<&str>, Vec<&str>) = (merged.lines().collect(), whole.lines().collect());
        panic!(
            "merged differs from unsharded at line {}: `{}` vs `{}`",
            at + 1,
            m.get(at).unwrap_or(&""),
            w.get(at).unwrap_or(&"")
        );
    }
    // A missing shard is an error, not a short result.
    let (code, _, err) = mrr(&["screen", "merge", &files[0], &files[1]]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing") || err.contains("of 64"), "{err}");
    // Streamed, the same assemblies come one per line, and the classes'
    // sizes and the ranking are the whole run's.
    let (code, ranked, err) = mrr(&[&common[..], &["--rank"]].concat());
    assert_eq!(code, 0, "{err}");
    let ranked: Value = serde_json::from_str(&ranked).unwrap();
    let mut args = vec!["screen", "merge", "--lines", "--rank"];
    args.extend(files.iter().map(String::as_str));
    let lines = common::json_lines(&args);
    let w: Value = serde_json::from_str(&whole).unwrap();
    assert_eq!(lines.len(), 1 + 64 + 1);
    assert_eq!(lines[0]["settings"], w["settings"]);
    assert_eq!(
        &lines[1..65],
        w["assemblies"].as_array().unwrap().as_slice()
    );
    let sizes: Vec<(Value, usize)> = w["classes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["name"].clone(), c["members"].as_array().unwrap().len()))
        .collect();
    let streamed: Vec<(Value, usize)> = lines[65]["classes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["name"].clone(), c["size"].as_u64().unwrap() as usize))
        .collect();
    assert_eq!(streamed, sizes);
    assert_eq!(lines[65]["ranking"], ranked["ranking"]);
    // A gap is an error after the lines before it: exit 2, not a short
    // result.
    let (code, _, err) = mrr(&["screen", "merge", "--lines", &files[0], &files[2]]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing"), "{err}");
    let (code, _, err) = mrr(&["screen", "merge", "--lines", &files[0], &files[0]]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("appears twice"), "{err}");
    std::fs::remove_dir_all(dir).ok();
}

/// The distinct local targets of a page's links and sources, in order.
fn local_refs(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["href=\"", "src=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            let end = rest.find('"').unwrap_or(0);
            let target = &rest[..end];
            if !target.starts_with("http")
                && !target.starts_with('#')
                && !target.is_empty()
                && !out.iter().any(|o| o == target)
            {
                out.push(target.to_owned());
            }
        }
    }
    out
}

/// Headless Chromium with the flags this machine's closed network needs
/// and a fresh profile.
fn headless(browser: &str, profile: &Path) -> Command {
    let mut c = Command::new(browser);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

/// The summary table's rows of an index page: (index, marked accepted).
fn summary_rows(index: &str) -> Vec<(usize, bool)> {
    let at = index.find("<table id=\"summary\">").expect("summary table");
    let table = &index[at..at + index[at..].find("</table>").unwrap()];
    table
        .split("<tr")
        .skip(2)
        .map(|row| {
            let highlighted = row.starts_with(" class=\"accepted\"");
            let cell = row.split("<td>").nth(1).unwrap();
            let cell = &cell[..cell.find("</td>").unwrap()];
            let starred = cell.starts_with("* ");
            assert_eq!(highlighted, starred, "marked one way only: {row}");
            (cell.trim_start_matches("* ").parse().unwrap(), starred)
        })
        .collect()
}

/// The checker sees each glitch it is for, and passes clean markup: the
/// report tests' "no glitch" means something.
#[test]
fn report_glitches_sees_each_glitch() {
    let text = |x: u32, y: u32, size: &str, anchor: &str, t: &str| {
        format!(
            "<text x=\"{x}\" y=\"{y}\" text-anchor=\"{anchor}\" font-size=\"{size}\">\n{t}\n</text>"
        )
    };
    let clean = format!(
        "<p>MSE 0.00, az -0.9, 2-0 win</p><svg>{}{}{}{}</svg>",
        text(100, 300, "12.5", "middle", "100"),
        text(160, 300, "12.5", "middle", "200"),
        text(60, 100, "12.5", "end", "0.1"),
        text(60, 130, "12.5", "end", "0.2")
    );
    assert_eq!(
        common::report_glitches("clean", &clean),
        Vec::<String>::new()
    );
    for (bad, what) in [
        (
            clean.replace("12.5\">\n100", "9.67741935483871\">\n100"),
            "px",
        ),
        (clean.replace("MSE 0.00", "MSE -0.00"), "minus zero"),
        (clean.replace("MSE 0.00", "MSE -0"), "minus zero"),
        (clean.replace("<p>", "<p><td>Pid</td>"), "Pid"),
        (clean.replace("x=\"160\"", "x=\"115\""), "overlap"),
        (clean.replace("y=\"130\"", "y=\"108\""), "overlap"),
    ] {
        let found = common::report_glitches("bad", &bad);
        assert!(
            found.len() == 1 && found[0].contains(what),
            "{what}: {found:?}"
        );
    }
}

/// `mrr screen --layout thesis --report DIR`, as issue 32 ran it: the
/// accepted assemblies (by the JSON's verdicts) are the table's first rows
/// and the only ones marked, the others follow in index order; no page
/// has small text, a minus zero or overlapping ticks.
#[test]
fn the_thesis_report_lists_the_accepted_first_and_reads_cleanly() {
    let dir = tmp("thesis-report");
    let (code, _, err) = mrr(&[
        "screen",
        "--layout",
        "thesis",
        "--report",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v = common::json(&["screen", "--layout", "thesis"]);
    let accepted: Vec<usize> = v["assemblies"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|a| a["verdict"] == "accept")
        .map(|a| a["index"].as_u64().unwrap() as usize)
        .collect();
    assert!(!accepted.is_empty(), "the thesis layout accepts an arm");
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let rows = summary_rows(&index);
    assert_eq!(rows.len(), 64);
    let (first, rest) = rows.split_at(accepted.len());
    assert_eq!(first.iter().map(|r| r.0).collect::<Vec<_>>(), accepted);
    assert!(
        first.iter().all(|r| r.1) && rest.iter().all(|r| !r.1),
        "{rows:?}"
    );
    assert!(rest.windows(2).all(|w| w[0].0 < w[1].0), "{rest:?}");
    let mut glitches = common::report_glitches("index.html", &index);
    for e in std::fs::read_dir(dir.join("assemblies")).unwrap() {
        let p = e.unwrap().path();
        let html = std::fs::read_to_string(&p).unwrap();
        glitches.extend(common::report_glitches(&p.display().to_string(), &html));
    }
    assert!(
        glitches.is_empty(),
        "{} glitches: {:#?}",
        glitches.len(),
        &glitches[..glitches.len().min(20)]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_report_is_self_contained_and_renders_in_headless_chromium() {
    let dir = tmp("report");
    let (code, _, err) = mrr(&[
        "screen",
        "--samples",
        "64",
        "--rank",
        "--report",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // Every local link of every page resolves; nothing points off the machine.
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    // The top ranks side by side: the one accepted assembly, linked.
    assert!(
        index.contains("<h2>Top ranks</h2>")
            && index.contains("<table id=\"ranking\">")
            && index.contains("1 <a href=\"assemblies/"),
        "ranking table"
    );
    let mut pages = vec![(dir.join("index.html"), index.clone())];
    for r in local_refs(&index) {
        let p = dir.join(&r);
        assert!(p.exists(), "index.html links {r}, which is missing");
        if r.ends_with(".html") {
            pages.push((p.clone(), std::fs::read_to_string(&p).unwrap()));
        }
    }
    assert_eq!(pages.len(), 65);
    // The plots as an engineer reads them: classes sorted and counted,
    // colour bars with their unit, the parts meeting at home named.
    assert!(
        index.contains("classes with more than one member"),
        "class count"
    );
    for (path, html) in &pages[1..] {
        assert!(
            html.contains("\nmanipulability\n</text>") && html.contains("(m^3)"),
            "{} colour bar",
            path.display()
        );
        assert!(
            html.contains("At home"),
            "{} names what meets at home",
            path.display()
        );
    }
    for (path, html) in &pages {
        assert!(
            !html.contains("http://") && !html.contains("https://")
                || html
                    .matches("http")
                    .all(|_| html.contains("xmlns=\"http://www.w3.org/2000/svg\"")),
            "{} reaches the network",
            path.display()
        );
        let base = path.parent().unwrap();
        for r in local_refs(html) {
            assert!(
                base.join(&r).exists() || Path::new(&r).is_absolute(),
                "{} links {r}, which is missing",
                path.display()
            );
        }
    }
    let Some(browser) = chromium() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install Debian's chromium for this test"
        );
        eprintln!("chromium not installed: skipping the rendering half outside CI");
        return;
    };
    let profile = tmp("chromium-profile");
    let out = headless(browser, &profile)
        .arg("--dump-dom")
        .arg(format!("file://{}", dir.join("index.html").display()))
        .output()
        .expect("run chromium");
    let dom = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let at = dom
        .find("id=\"summary\"")
        .expect("the summary table rendered");
    let summary = &dom[at..at + dom[at..].find("</table>").unwrap()];
    // A header and 64 rows, the accepted one `<tr class="accepted">`.
    assert_eq!(summary.matches("<tr").count(), 65, "a header and 64 rows");
    // The ranking: a header row and one row per term and the cost.
    let at = dom
        .find("id=\"ranking\"")
        .expect("the ranking table rendered");
    let ranking = &dom[at..at + dom[at..].find("</table>").unwrap()];
    assert_eq!(ranking.matches("<tr>").count(), 7, "{ranking}");
    assert!(dom.contains("thesis:AA-RR-RR"));
    // The 3-D view in software WebGL: it draws, the sliders move it, and its
    // composition of the exported transforms equals the model's FK. A
    // screenshot of each page goes to target/test-artefacts/view3d.
    let shots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("../test-artefacts/view3d");
    std::fs::create_dir_all(&shots).unwrap();
    for page in [5, 15, 20, 40, 63] {
        let url = format!(
            "file://{}#selftest",
            dir.join(format!("assemblies/{page}.html")).display()
        );
        let run = |extra: &[String]| {
            headless(browser, &profile)
                .args([
                    "--use-angle=swiftshader",
                    "--enable-unsafe-swiftshader",
                    "--virtual-time-budget=5000",
                ])
                .args(extra)
                .arg(&url)
                .output()
                .expect("run chromium")
        };
        let out = run(&["--dump-dom".into()]);
        let dom = String::from_utf8_lossy(&out.stdout);
        let report = dom
            .split("<pre id=\"view3d-selftest\">")
            .nth(1)
            .and_then(|r| r.split("</pre>").next())
            .unwrap_or_default();
        let v: serde_json::Value = serde_json::from_str(report)
            .unwrap_or_else(|e| panic!("page {page}: no self-test report ({e}): {report}"));
        let pixels = v["pixels"].as_f64().unwrap();
        assert!(
            v["drawn"].as_f64().unwrap() > 0.01 * pixels,
            "page {page}: blank canvas: {v}"
        );
        assert!(
            v["changed"].as_f64().unwrap() > 0.002 * pixels,
            "page {page}: the sliders moved nothing: {v}"
        );
        assert!(
            v["fk_error"].as_f64().unwrap() < 1e-9,
            "page {page}: the view's pose differs from the model's: {v}"
        );
        // Page 15 is the accepted thesis:AA-RR-RR: its task buttons put
        // the tool on each screw (the screening's IK stops at 1e-5 m).
        if page == 15 {
            let e = v["task_error"].as_f64().unwrap_or(f64::INFINITY);
            assert!(
                e < 1e-5,
                "page 15: a task button misses its point by {e} m: {v}"
            );
        }
        let png = shots.join(format!("{page}.png"));
        let shot = run(&[
            "--window-size=1300,1500".into(),
            format!("--screenshot={}", png.display()),
        ]);
        assert!(
            shot.status.success() && png.is_file(),
            "page {page}: no screenshot"
        );
    }
    std::fs::remove_dir_all(dir).ok();
    std::fs::remove_dir_all(profile).ok();
}

/// `--payload` carries the torque check: the thesis arm with its 13.6 kg
/// wrist stays accepted, with a torque warning in the JSON and the table.
#[test]
fn screen_payload_warns_of_the_thesis_shoulder_torque() {
    let args = ["screen", "--samples", "256", "--payload", "13.6"];
    let (code, out, err) = mrr(&[&args[..], &["--format", "json"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["settings"]["payload_kg"], 13.6);
    let arm = v["assemblies"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == "thesis:AA-RR-RR")
        .unwrap();
    assert_eq!(arm["verdict"], "accept", "{}", arm["reasons"]);
    assert_eq!(arm["torque"]["payload_kg"], 13.6);
    let w = arm["warnings"][0].as_str().unwrap();
    assert!(
        w.contains("torque") && w.contains("j2") && w.contains("196"),
        "{w}"
    );
    let (code, table, err) = mrr(&args);
    assert_eq!(code, 0, "{err}");
    assert!(table.contains("warning: torque: j2"), "{table}");
}

/// Without the collision check there is no collision figure: the three
/// fractions are `null`, the table prints `-`, and nothing is rejected
/// for a contact no one looked for.
#[test]
fn no_collision_reports_no_collision_figures() {
    let (code, out, err) = mrr(&[
        "screen",
        "--samples",
        "64",
        "--no-collision",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for a in v["assemblies"].as_array().unwrap() {
        for f in [
            "collision_free_fraction",
            "floor_contact_fraction",
            "self_collision_fraction",
            "home_collides",
        ] {
            assert!(a[f].is_null(), "{}: {f} = {}", a["id"], a[f]);
        }
        assert!(
            !a["reasons"].to_string().contains("floor"),
            "{}",
            a["reasons"]
        );
    }
    // Checked: a figure for every assembly the full stage screened (the
    // coarse stage stops the structurally singular before any collision
    // check, and says so; `--coarse 0` checks them all).
    let checked = common::json(&["screen", "--samples", "64"]);
    for a in checked["assemblies"].as_array().unwrap() {
        let full = a["stage"] == "full";
        assert_eq!(a["collision_free_fraction"].is_f64(), full, "{}", a["id"]);
        assert_eq!(a["home_collides"].is_boolean(), full, "{}", a["id"]);
        if !full {
            assert_eq!(a["stage"], "coarse");
            assert!(a["task"].is_null() && a["torque"].is_null(), "{}", a["id"]);
            assert!(
                a["reasons"][0]
                    .as_str()
                    .unwrap()
                    .contains("coarse stage, 16 random samples"),
                "{}",
                a["reasons"]
            );
        }
    }
    let all = common::json(&["screen", "--samples", "64", "--coarse", "0"]);
    assert!(all["assemblies"][0]["collision_free_fraction"].is_f64());
    assert_eq!(all["assemblies"][0]["stage"], "full");
}

/// `--shard auto` under a Slurm array and a Kubernetes Indexed Job writes
/// exactly the shard `K/N` would: same header, same lines.
#[test]
fn shard_auto_takes_its_index_from_slurm_or_kubernetes() {
    let run = |env: &[(&str, &str)], args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_mrr"))
            .args(["screen", "--samples", "32"])
            .args(args)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .envs(env.iter().copied())
            .output()
            .unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, fixed, err) = run(&[], &["--shard", "2/4"]);
    assert_eq!(code, 0, "{err}");
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_MAX", "4"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ];
    let (code, auto, err) = run(&slurm, &["--shard", "auto"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(auto, fixed, "Slurm task 2 of 1-4 is shard 2/4");
    let (code, k8s, err) = run(
        &[("JOB_COMPLETION_INDEX", "1")],
        &["--shard", "auto", "--shards", "4"],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(k8s, fixed, "Kubernetes index 1 of 4 is shard 2/4");
    // No index, or an index without its count: exit 2, the variable named.
    let (code, _, err) = run(&[], &["--shard", "auto"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX"),
        "{err}"
    );
    let (code, _, err) = run(&[("JOB_COMPLETION_INDEX", "1")], &["--shard", "auto"]);
    assert_eq!(code, 2);
    assert!(err.contains("--shards"), "{err}");
}

/// The worst torque margin of a record as the ranking defines it,
/// recomputed from the record's own figures: the least `1 - |tau| / rated`
/// over the joints at the task solutions.
fn torque_margin(r: &Value) -> f64 {
    let rated: Vec<f64> = r["torque"]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["rated_nm"].as_f64().unwrap())
        .collect();
    r["task"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| {
            let tau: Vec<f64> = p["torque_nm"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| t.as_f64().unwrap())
                .collect();
            tau.into_iter()
                .zip(rated.clone())
                .map(|(t, rt)| 1.0 - t.abs() / rt)
                .collect::<Vec<_>>()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn rank_orders_the_accepted_assemblies_by_the_weighted_cost() {
    let args = [
        "screen",
        "--layout",
        "thesis-wrist",
        "--samples",
        "32",
        "--no-collision",
        "--payload",
        "13.6",
        "--format",
        "json",
    ];
    let mut ranked_args = args.to_vec();
    ranked_args.push("--rank");
    let (code, out, err) = mrr(&ranked_args);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&out).unwrap();
    let accepted: Vec<&Value> = doc["assemblies"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["verdict"] == "accept")
        .collect();
    assert!(accepted.len() > 10, "{}", accepted.len());
    let ranked = doc["ranking"]["ranked"].as_array().unwrap();
    let mut ids: Vec<&str> = ranked.iter().map(|e| e["id"].as_str().unwrap()).collect();
    ids.sort_unstable();
    let mut want: Vec<&str> = accepted.iter().map(|r| r["id"].as_str().unwrap()).collect();
    want.sort_unstable();
    assert_eq!(ids, want, "exactly the accepted assemblies");
    let mut last = f64::NEG_INFINITY;
    for (k, e) in ranked.iter().enumerate() {
        assert_eq!(e["rank"].as_u64().unwrap(), k as u64 + 1);
        let cost = e["cost"].as_f64().unwrap();
        assert!(cost >= last, "costs ascend");
        last = cost;
        // The cost is the mean of the terms' costs (all weights 1).
        let terms: f64 = ["mass", "modules", "torque", "manipulability", "reach"]
            .iter()
            .map(|t| e[t]["cost"].as_f64().unwrap())
            .sum();
        assert!((cost - terms / 5.0).abs() < 1e-12, "{e}");
        // Every accepted assembly reached its task points: the reach
        // extends at least to the farthest.
        assert!(e["reach"]["value"].as_f64().unwrap() >= 0.0, "{e}");
    }
    // Torque alone: the order of the worst margins recomputed from the
    // records, largest margin first.
    ranked_args.extend(["--weights", "mass=0,modules=0,manipulability=0,reach=0"]);
    let (code, out, err) = mrr(&ranked_args);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&out).unwrap();
    let by_index: std::collections::HashMap<u64, &Value> = accepted
        .iter()
        .map(|r| (r["index"].as_u64().unwrap(), *r))
        .collect();
    let margins: Vec<f64> = doc["ranking"]["ranked"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let m = torque_margin(by_index[&e["index"].as_u64().unwrap()]);
            assert!((m - e["torque"]["value"].as_f64().unwrap()).abs() < 1e-12);
            m
        })
        .collect();
    assert!(margins.windows(2).all(|w| w[0] >= w[1]), "{margins:?}");
    // Bad weights, all at once; weights without --rank.
    let (code, _, err) = mrr(&["screen", "--rank", "--weights", "mass=-1,speed=2"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("not a finite weight") && err.contains("`speed` is not a term"),
        "{err}"
    );
    let (code, _, err) = mrr(&["screen", "--weights", "mass=1"]);
    assert_eq!(code, 2, "{err}");
}

/// A task as data: points 700 mm above the back-seat's, a 13.6 kg payload
/// and two candidate bases, the floor and a 700 mm pedestal. The thesis
/// arm is accepted on the pedestal with the same joint solutions as on
/// the back-seat task from the floor (the same points in its root frame),
/// and checks torques with the task's payload unless --payload says
/// otherwise.
#[test]
fn a_tasks_bases_and_payload_are_screened() {
    let dir = tmp("task-bases");
    std::fs::create_dir_all(&dir).unwrap();
    for e in std::fs::read_dir("modules-catalog").unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
    }
    std::fs::write(
        dir.join("raised.yaml"),
        "tasks:\n  raised:\n    payload_kg: 13.6\n    bases:\n      - {name: floor, position_mm: [0, 0, 0]}\n      - {name: pedestal, position_mm: [0, 0, 700]}\n    points:\n      - {name: screw-1, position_mm: [720, -220, 1850]}\n      - {name: screw-2, position_mm: [720, 220, 1850]}\n      - {name: screw-3, position_mm: [820, -220, 1850]}\n      - {name: screw-4, position_mm: [820, 220, 1850]}\n",
    )
    .unwrap();
    let cat = dir.to_str().unwrap();
    let listed = common::json(&["--catalog", cat, "catalog", "list"]);
    let raised = listed["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == "raised")
        .unwrap()
        .clone();
    assert_eq!(raised["payload_kg"], 13.6);
    assert_eq!(raised["bases"], serde_json::json!(["floor", "pedestal"]));
    let run = |extra: &[&str]| -> Value {
        let mut args = vec![
            "--catalog",
            cat,
            "screen",
            "--samples",
            "64",
            "--format",
            "json",
        ];
        args.extend(extra);
        let (code, out, err) = mrr(&args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str(&out).unwrap()
    };
    let find = |doc: &Value, id: &str| -> Value {
        doc["assemblies"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["id"] == id)
            .unwrap()
            .clone()
    };
    let raised = run(&["--task-points", "raised"]);
    assert!(raised["settings"]["payload_kg"].is_null());
    let arm = find(&raised, "thesis:AA-RR-RR");
    assert_eq!(arm["verdict"], "accept", "{}", arm["reasons"]);
    assert_eq!(arm["base"], "pedestal");
    assert_eq!(arm["torque"]["payload_kg"], 13.6);
    let plain = find(&run(&["--payload", "13.6"]), "thesis:AA-RR-RR");
    assert!(plain["base"].is_null());
    for (a, b) in arm["task"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(plain["task"]["points"].as_array().unwrap())
    {
        for (x, y) in a["q"]
            .as_array()
            .unwrap()
            .iter()
            .zip(b["q"].as_array().unwrap())
        {
            assert!(
                (x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 1e-9,
                "{a} {b}"
            );
        }
    }
    let light = find(
        &run(&["--task-points", "raised", "--payload", "0"]),
        "thesis:AA-RR-RR",
    );
    assert_eq!(light["torque"]["payload_kg"], 0.0);
    std::fs::remove_dir_all(dir).ok();
}

/// `--out F.jsonl` writes what standard output would; other endings are
/// refused before any screening, and `.parquet` in a build without the
/// feature says how to get it.
#[test]
fn shard_out_writes_json_lines_and_refuses_what_it_cannot_write() {
    let dir = tmp("out");
    let base = ["screen", "--samples", "16", "--shard", "1/8"];
    let (code, stdout_rows, err) = mrr(&base);
    assert_eq!(code, 0, "{err}");
    let f = dir.join("s.jsonl");
    let fs = f.display().to_string();
    let (code, out, err) = mrr(&[&base[..], &["--out", &fs]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(out.is_empty());
    assert_eq!(std::fs::read_to_string(&f).unwrap(), stdout_rows);
    // Each row carries its own verdict and its class key.
    let row: Value = serde_json::from_str(stdout_rows.lines().nth(1).unwrap()).unwrap();
    assert!(["accept", "reject"].contains(&row["verdict"].as_str().unwrap()));
    assert_eq!(row["class_key"].as_str().unwrap().len(), 16 * (4 * 3 + 24));
    let (code, _, err) = mrr(&[&base[..], &["--out", "x.csv"]].concat());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("must end in `.parquet` or `.jsonl`"), "{err}");
    let (code, _, err) = mrr(&["screen", "--out", "x.jsonl"]);
    assert_eq!(code, 2, "--out needs --shard: {err}");
    if !cfg!(feature = "parquet") {
        let (code, _, err) = mrr(&[&base[..], &["--out", "x.parquet"]].concat());
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("--features parquet"), "{err}");
    }
    std::fs::remove_dir_all(dir).ok();
}

/// The screening counts the assemblies whose inverse kinematics has a
/// closed form, and each record names its family. Checked against the DH
/// table of the same record, by hand: a spherical wrist is three axes
/// through one point, `a4 = a5 = d5 = 0` in standard DH (joints 4, 5, 6;
/// or, read from the tool, `a1 = a2 = d2 = 0`), with the axes not all one
/// line. Every assembly called `spherical-wrist` passes that test, and
/// every one of full mobility (generic rank 6) that passes it is called
/// `spherical-wrist` (a wrist on a singular arm has no closed form: its
/// first three joints cannot place the wrist centre).
#[test]
fn the_screening_counts_the_closed_forms_and_each_is_a_spherical_wrist() {
    let v = common::json(&[
        "screen",
        "--layout",
        "thesis-wrist",
        "--samples",
        "16",
        "--no-collision",
        "--coarse",
        "0",
    ]);
    let records = v["assemblies"].as_array().unwrap();
    let small = |x: &Value| x.as_f64().unwrap().abs() < 1e-9;
    let mut wrists = 0;
    for r in records {
        let dh = r["dh"].as_array().unwrap();
        assert_eq!(dh.len(), 6, "{}", r["id"]);
        // Rows are [a, alpha, d, theta offset]; joint i is row i - 1.
        let meet = |j: usize| {
            // Axes of joints j, j + 1, j + 2 (1-based) through one point,
            // and not one line: the middle mate turns the axis.
            let (rj, rk) = (&dh[j], &dh[j + 1]);
            small(&rj[0]) && small(&rk[0]) && small(&rk[2]) && !small(&rj[1]) && !small(&rk[1])
        };
        let spherical = meet(3) || meet(0);
        let family = r["ik_family"].as_str().unwrap();
        let called = family == "spherical-wrist";
        assert!(!called || spherical, "{}: {family}, DH {dh:?}", r["id"]);
        if r["generic_rank"] == 6 {
            assert_eq!(called, spherical, "{}: {family}, DH {dh:?}", r["id"]);
        }
        wrists += usize::from(called);
    }
    assert!(wrists > 0);
    let (code, table, err) = mrr(&[
        "screen",
        "--layout",
        "thesis-wrist",
        "--samples",
        "16",
        "--no-collision",
        "--coarse",
        "0",
    ]);
    assert_eq!(code, 0, "{err}");
    let line = format!(
        "inverse kinematics: {wrists} of {} in closed form (spherical-wrist {wrists})",
        records.len()
    );
    assert!(table.contains(&line), "{line} not in the summary");
}
