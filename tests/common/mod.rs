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

/// Run `mrr ARGS --format json`, which must exit with `code`, and parse
/// the report it printed.
pub fn json_exit(args: &[&str], code: i32) -> Value {
    let mut a = args.to_vec();
    a.extend(["--format", "json"]);
    let (got, out, err) = mrr(&a);
    assert_eq!(got, code, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

/// Start `mrr bus serve` on a free loopback port for `seconds`; the child
/// and the address it printed.
pub fn serve(seconds: &str) -> (std::process::Child, String) {
    serve_with(seconds, &[])
}

/// [`serve`] with more options (`--rt`, say).
pub fn serve_with(seconds: &str, extra: &[&str]) -> (std::process::Child, String) {
    use std::io::BufRead as _;
    let mut server = Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args([
            "bus",
            "serve",
            "--listen",
            "127.0.0.1:0",
            "--duration",
            seconds,
        ])
        .args(extra)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("run mrr bus serve");
    let mut line = String::new();
    std::io::BufReader::new(server.stdout.take().expect("piped"))
        .read_line(&mut line)
        .expect("its first line");
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("not `listening on ADDR`: {line}"))
        .to_string();
    (server, addr)
}

/// Wait for `child`, which must succeed, and parse the last line of its
/// standard output as JSON; `what` names it in failures.
pub fn json_of(child: std::process::Child, what: &str) -> Value {
    let out = child.wait_with_output().expect("wait");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{what}: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let last = text.lines().last().unwrap_or_default();
    // A pretty-printed document spans lines: then take it whole.
    serde_json::from_str(last)
        .or_else(|_| serde_json::from_str(&text))
        .unwrap_or_else(|e| panic!("{what}: {e}: {text}"))
}

/// End a helper process now rather than at its `--duration`.
pub fn stop(mut child: std::process::Child) {
    child.kill().ok();
    child.wait().ok();
}

/// Write `mrr bounds --assembly ID --trajectory TRAJ` as YAML into `dir`;
/// the file's path.
pub fn bounds_file(dir: &std::path::Path, assembly: &str, trajectory: &str) -> std::path::PathBuf {
    bounds_file_with(dir, assembly, trajectory, &[], assembly)
}

/// [`bounds_file`] with more `mrr bounds` options (`--law robust`, ...),
/// written to `DIR/NAME.yaml`.
pub fn bounds_file_with(
    dir: &std::path::Path,
    assembly: &str,
    trajectory: &str,
    extra: &[&str],
    name: &str,
) -> std::path::PathBuf {
    let mut args = vec![
        "bounds",
        "--assembly",
        assembly,
        "--trajectory",
        trajectory,
        "--format",
        "yaml",
    ];
    args.extend_from_slice(extra);
    let (code, yaml, err) = mrr(&args);
    assert_eq!(code, 0, "{err}");
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, yaml).expect("write the bounds file");
    path
}

/// Start `mrr ARGS` with its standard output and error piped.
pub fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_mrr"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run mrr")
}

/// `mrr drive emulate` of puma's three drives on `addr` for `seconds`,
/// reporting JSON, with `extra` options.
pub fn spawn_drives(addr: &str, seconds: u32, extra: &[&str]) -> std::process::Child {
    let s = seconds.to_string();
    let args = [
        "drive",
        "emulate",
        "--bus",
        addr,
        "--assembly",
        "puma",
        "--duration",
        &s,
        "--format",
        "json",
    ];
    spawn(&[&args[..], extra].concat())
}

/// The options of each process of [`run_three`]: `all` goes to every
/// process (`--rt`), `drive` to `drive emulate`, `control` to `control run`.
#[derive(Default, Clone, Copy)]
pub struct Extra<'a> {
    pub all: &'a [&'a str],
    pub drive: &'a [&'a str],
    pub control: &'a [&'a str],
}

/// The three processes of the loop on a fresh `mrr bus serve`, with the
/// commands' defaults and `extra`: drives for `seconds + 4` s (they outlive
/// the controller), `control run` at `rate` for `seconds`. The controller's
/// report (whatever its exit) and the drives'.
pub fn run_three(
    bounds: &std::path::Path,
    (rate, seconds): (u32, u32),
    extra: Extra,
) -> (Value, Value) {
    let (all, control) = (extra.all, extra.control);
    let spawn = |args: &[&str]| spawn(&[args, all].concat());
    let (server, addr) = serve_with(&(seconds + 8).to_string(), all);
    let (rate_s, secs) = (rate.to_string(), seconds.to_string());
    let drives = spawn_drives(&addr, seconds + 4, &[all, extra.drive].concat());
    let mut args = vec![
        "control",
        "run",
        "--bus",
        &addr,
        "--bounds",
        bounds.to_str().unwrap(),
        "--rate",
        &rate_s,
        "--duration",
        &secs,
        "--format",
        "json",
    ];
    args.extend_from_slice(control);
    let out = spawn(&args).wait_with_output().unwrap();
    let c: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "control run {control:?}: {e}: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let d = json_of(drives, "drive emulate");
    stop(server);
    eprintln!(
        "control {control:?} (exit {:?}): {c}\ndrives: {d}",
        out.status.code()
    );
    (c, d)
}

/// Held by each test of the `wallclock` binary for its whole run: they
/// keep wall-clock SYNC timing, so they take the two cores one at a time
/// rather than share them with one another (cargo runs the tests of one
/// binary on parallel threads). A panicked holder does not poison it.
pub fn exclusive() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Run `mrr ARGS`, which must succeed and print JSON lines, and parse
/// each line.
pub fn json_lines(args: &[&str]) -> Vec<Value> {
    let (code, out, err) = mrr(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    out.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{args:?}: {e}: {l}")))
        .collect()
}

/// Wait at most `limit` for `child`; its exit code and standard output
/// (`None` for the code when it had to be killed).
pub fn wait_bounded(
    mut child: std::process::Child,
    limit: std::time::Duration,
) -> (Option<i32>, String, String) {
    use std::io::Read as _;
    let start = std::time::Instant::now();
    let code = loop {
        match child.try_wait().expect("try_wait") {
            Some(s) => break s.code(),
            None if start.elapsed() > limit => {
                child.kill().ok();
                child.wait().ok();
                break None;
            }
            None => std::thread::sleep(std::time::Duration::from_millis(50)),
        }
    };
    let (mut out, mut err) = (String::new(), String::new());
    if let Some(mut s) = child.stdout.take() {
        s.read_to_string(&mut out).ok();
    }
    if let Some(mut s) = child.stderr.take() {
        s.read_to_string(&mut err).ok();
    }
    (code, out, err)
}

/// Whether python3 has pinocchio (pin 4.1.0), PyYAML and numpy, for the
/// test of `what`: a missing one fails under CI, which installs them
/// (`.ci/run`), and is skipped with a message otherwise.
pub fn have_pinocchio(what: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import pinocchio, yaml, numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must install pin==4.1.0 and PyYAML for {what}"
        );
        eprintln!("pinocchio or PyYAML missing (pin==4.1.0): skipping {what}");
    }
    ok
}

/// What a reader would call a glitch in an HTML report, read from its
/// markup: text below 12 px, a number that rounds to zero printed `-0` or
/// `-0.00`, a law spelled as Rust names it (`Pid`, `PdFf`), and two chart
/// tick labels that overlap (a label's digits taken as 0.6 em wide).
/// Empty when there is none.
pub fn report_glitches(page: &str, html: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (at, _) in html.match_indices("font-size=\"") {
        let size = &html[at + 11..];
        let size: f64 = size[..size.find('"').unwrap_or(0)].parse().unwrap_or(0.0);
        if size < 12.0 {
            found.push(format!("{page}: text of {size} px"));
        }
    }
    let b = html.as_bytes();
    for (at, _) in html.match_indices("-0") {
        let before = at.checked_sub(1).map(|i| b[i]);
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_') {
            continue;
        }
        let rest = &b[at + 2..];
        let zeros = rest.iter().take_while(|&&c| c == b'.' || c == b'0').count();
        if !rest.get(zeros).is_some_and(u8::is_ascii_digit) {
            let end = (at + 2 + zeros + 20).min(html.len());
            let start = at.saturating_sub(40);
            found.push(format!(
                "{page}: minus zero in `{}`",
                String::from_utf8_lossy(&b[start..end])
            ));
        }
    }
    for word in ["Pid", "PdFf", "Thesis57", "Robust"] {
        for (at, _) in html.match_indices(word) {
            let after = b.get(at + word.len()).copied().unwrap_or(b' ');
            let before = at.checked_sub(1).map_or(b' ', |i| b[i]);
            if !after.is_ascii_alphanumeric() && !before.is_ascii_alphanumeric() {
                found.push(format!("{page}: the law spelled `{word}`"));
            }
        }
    }
    for (k, svg) in html.split("<svg").skip(1).enumerate() {
        let svg = &svg[..svg.find("</svg>").unwrap_or(svg.len())];
        found.extend(
            overlapping_ticks(svg)
                .into_iter()
                .map(|m| format!("{page}: chart {k}: {m}")),
        );
    }
    found
}

/// Tick labels of one SVG chart that overlap: centred labels on one row
/// (x ticks) closer than half their widths, right-aligned labels in one
/// column (y ticks) closer than their height.
fn overlapping_ticks(svg: &str) -> Vec<String> {
    let attr = |tag: &str, name: &str| -> Option<f64> {
        let key = format!(" {name}=\"");
        let v = &tag[tag.find(&key)? + key.len()..];
        v[..v.find('"')?].parse().ok()
    };
    let mut rows: std::collections::BTreeMap<i64, Vec<(f64, f64, String)>> = Default::default();
    let mut cols: std::collections::BTreeMap<i64, Vec<(f64, f64, String)>> = Default::default();
    for t in svg.split("<text").skip(1) {
        let Some((tag, rest)) = t.split_once('>') else {
            continue;
        };
        let text = rest.split("</text>").next().unwrap_or("").trim().to_owned();
        let (Some(x), Some(y), Some(size)) =
            (attr(tag, "x"), attr(tag, "y"), attr(tag, "font-size"))
        else {
            continue;
        };
        let width = 0.6 * size * text.chars().count() as f64;
        if tag.contains("text-anchor=\"middle\"") {
            rows.entry(y as i64).or_default().push((x, width, text));
        } else if tag.contains("text-anchor=\"end\"") {
            cols.entry(x as i64).or_default().push((y, size, text));
        }
    }
    let mut out = Vec::new();
    for (along, mut labels) in rows
        .into_iter()
        .map(|r| (true, r.1))
        .chain(cols.into_iter().map(|c| (false, c.1)))
    {
        labels.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in labels.windows(2) {
            let need = if along {
                0.5 * (w[0].1 + w[1].1)
            } else {
                w[0].1
            };
            if w[1].0 - w[0].0 < need {
                out.push(format!("tick labels `{}` and `{}` overlap", w[0].2, w[1].2));
            }
        }
    }
    out
}
