//! Output documents: one serde type per command, the JSON shapes of the
//! README, and their text tables.

use crate::Failure;
use crate::args::Format;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// A row-major 4x4 homogeneous transform, metres.
pub type Matrix4 = [[f64; 4]; 4];

/// Round-off below 1e-12 (of metres or radians) prints as 0, so that
/// outputs do not carry float noise such as `-0.000000` or `4e-17`.
pub fn snap(x: f64) -> f64 {
    if x.abs() < 1e-12 { 0.0 } else { x }
}

/// A pose as a snapped row-major matrix.
pub fn rows(p: &mrr_kinematics::Pose) -> Matrix4 {
    p.to_rows().map(|r| r.map(snap))
}

#[derive(Debug, Serialize)]
pub struct JointPorts {
    pub joint: String,
    pub module: String,
    pub input: String,
    pub output: String,
}

#[derive(Debug, Serialize)]
pub struct EnumeratedAssembly {
    pub id: String,
    pub index: u64,
    pub ports: Vec<JointPorts>,
    pub joint_kinds: Vec<&'static str>,
}

#[derive(Debug, Serialize)]
pub struct EnumerateDoc {
    pub layout: String,
    pub count: u64,
    pub assemblies: Vec<EnumeratedAssembly>,
}

#[derive(Debug, Serialize)]
pub struct DhRowDoc {
    pub a: f64,
    pub alpha: f64,
    pub d: f64,
    pub theta_offset: f64,
}

#[derive(Debug, Serialize)]
pub struct DhDoc {
    pub assembly: String,
    pub convention: &'static str,
    pub rows: Vec<DhRowDoc>,
    pub base: Matrix4,
    pub tool: Matrix4,
}

#[derive(Debug, Serialize)]
pub struct FkDoc {
    pub assembly: String,
    pub q: Vec<f64>,
    pub tool: Matrix4,
    pub tool_link: String,
    pub links: BTreeMap<String, Matrix4>,
}

#[derive(Debug, Serialize)]
pub struct JacobianDoc {
    pub assembly: String,
    pub q: Vec<f64>,
    pub jacobian: Vec<Vec<f64>>,
}

#[derive(Debug, Serialize)]
pub struct ModuleEntry {
    pub name: String,
    pub family: String,
    pub role: &'static str,
    pub mass_kg: f64,
    pub ports: Vec<String>,
    pub description: String,
}

#[derive(Debug, Serialize)]
pub struct LayoutEntry {
    pub name: String,
    pub modules: Vec<String>,
    pub port_assemblies: u64,
    pub description: String,
}

#[derive(Debug, Serialize)]
pub struct AssemblyEntry {
    pub name: String,
    pub id: String,
    pub description: String,
}

#[derive(Debug, Serialize)]
pub struct TaskEntry {
    pub name: String,
    pub points: usize,
    pub description: String,
}

#[derive(Debug, Serialize)]
pub struct CatalogDoc {
    pub modules: Vec<ModuleEntry>,
    pub layouts: Vec<LayoutEntry>,
    pub assemblies: Vec<AssemblyEntry>,
    pub tasks: Vec<TaskEntry>,
}

#[derive(Debug, Serialize)]
pub struct ValidateDoc {
    pub valid: bool,
    pub modules: usize,
    pub layouts: usize,
    pub assemblies: usize,
    pub tasks: usize,
}

/// Text tables of each document.
pub trait Table {
    fn table(&self) -> String;
}

/// Print `doc` in the chosen format.
pub fn emit<T: Serialize + Table>(format: Format, doc: &T) -> Result<(), Failure> {
    let text = match format {
        Format::Table => doc.table(),
        Format::Json => {
            let mut s =
                serde_json::to_string_pretty(doc).map_err(|e| Failure::Internal(e.into()))?;
            s.push('\n');
            s
        }
        Format::Yaml => serde_yaml::to_string(doc).map_err(|e| Failure::Internal(e.into()))?,
    };
    stdout(&text)
}

/// Write to standard output. A closed pipe (`mrr ... | head`) ends the
/// output quietly, as for any Unix filter; other write errors are failures.
pub fn stdout(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Failure::Internal(
            anyhow::Error::new(e).context("cannot write to standard output"),
        )),
    }
}

fn matrix(out: &mut String, name: &str, m: &Matrix4) {
    let _ = writeln!(out, "{name}:");
    for row in m {
        let _ = writeln!(
            out,
            "  [{:>10.6} {:>10.6} {:>10.6} {:>10.6}]",
            row[0], row[1], row[2], row[3]
        );
    }
}

impl Table for EnumerateDoc {
    fn table(&self) -> String {
        let mut s = format!("layout {}: {} port assemblies\n", self.layout, self.count);
        let _ = writeln!(s, "{:>5}  {:<28}  joint kinds", "index", "id");
        for a in &self.assemblies {
            let _ = writeln!(
                s,
                "{:>5}  {:<28}  {}",
                a.index,
                a.id,
                a.joint_kinds.join(" ")
            );
        }
        s
    }
}

impl Table for DhDoc {
    fn table(&self) -> String {
        let mut s = format!("{}: {} DH (", self.assembly, self.convention);
        s.push_str(if self.convention == "standard" {
            "row i: Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta_i = q_i + theta_offset_i)\n"
        } else {
            "row i: Rx(alpha_i-1) Tx(a_i-1) Rz(theta_i) Tz(d_i), theta_i = q_i + theta_offset_i)\n"
        });
        let (ah, alh) = if self.convention == "standard" {
            ("a (m)", "alpha (deg)")
        } else {
            ("a_i-1 (m)", "alpha_i-1 (deg)")
        };
        let _ = writeln!(
            s,
            "{:>5} {:>12} {:>16} {:>12} {:>18}",
            "joint", ah, alh, "d (m)", "theta_offset (deg)"
        );
        for (i, r) in self.rows.iter().enumerate() {
            let _ = writeln!(
                s,
                "{:>5} {:>12.6} {:>16.3} {:>12.6} {:>18.3}",
                i + 1,
                r.a,
                r.alpha.to_degrees(),
                r.d,
                r.theta_offset.to_degrees()
            );
        }
        matrix(&mut s, "base (frame 0 in the root frame)", &self.base);
        matrix(&mut s, "tool (tool centre point in frame n)", &self.tool);
        s
    }
}

impl Table for FkDoc {
    fn table(&self) -> String {
        let mut s = format!("{} at q = {:?} rad\n", self.assembly, self.q);
        matrix(&mut s, &format!("tool ({})", self.tool_link), &self.tool);
        for (name, m) in &self.links {
            let _ = writeln!(
                s,
                "{:<14} position [{:>9.5} {:>9.5} {:>9.5}] m",
                name, m[0][3], m[1][3], m[2][3]
            );
        }
        s
    }
}

impl Table for JacobianDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "{} at q = {:?} rad (rows vx vy vz wx wy wz)\n",
            self.assembly, self.q
        );
        for row in &self.jacobian {
            for x in row {
                let _ = write!(s, " {x:>10.6}");
            }
            s.push('\n');
        }
        s
    }
}

impl Table for CatalogDoc {
    fn table(&self) -> String {
        let mut s = String::from("modules:\n");
        for m in &self.modules {
            let _ = writeln!(
                s,
                "  {:<12} {:<4} {:<6} {:>7.2} kg  {}",
                m.name,
                m.family,
                m.role,
                m.mass_kg,
                m.ports.join(" ")
            );
        }
        s.push_str("layouts:\n");
        for l in &self.layouts {
            let _ = writeln!(
                s,
                "  {:<14} {:>6} port assemblies  {}",
                l.name,
                l.port_assemblies,
                l.modules.join(" > ")
            );
        }
        s.push_str("assemblies:\n");
        for a in &self.assemblies {
            let _ = writeln!(s, "  {:<14} {}", a.name, a.id);
        }
        s.push_str("tasks:\n");
        for t in &self.tasks {
            let _ = writeln!(s, "  {:<14} {} points", t.name, t.points);
        }
        s
    }
}

impl Table for ValidateDoc {
    fn table(&self) -> String {
        format!(
            "catalog valid: {} modules, {} layouts, {} named assemblies, {} tasks\n",
            self.modules, self.layouts, self.assemblies, self.tasks
        )
    }
}
