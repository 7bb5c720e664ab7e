//! `mrr catalog validate|list`.

use crate::args::Global;
use crate::failure::Failure;
use crate::output::{Table, emit};
use anyhow::anyhow;
use clap::Subcommand;
use mrr_assembly::Enumeration;
use mrr_catalog::{Catalog, Role};
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(Debug, Subcommand)]
pub enum Action {
    /// Validate every file, layout and named assembly; report every problem.
    Validate,
    /// List modules, layouts, named assemblies and tasks.
    List,
    /// Write the catalog's modules as another tool's module database:
    /// `--to timor -o DIR` writes DIR/modules.json, which Timor-python
    /// loads (each joint module once per port choice, `NAME-XY`).
    Export(ExportArgs),
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The database format (not `--format`, which is how mrr prints what
    /// it did).
    #[arg(long, value_enum)]
    pub to: ExportFormat,
    /// The folder to write: created when missing; one with files mrr did
    /// not write is refused unless --force.
    #[arg(short, long, value_name = "DIR")]
    pub output: std::path::PathBuf,
    /// Write into a folder that holds files mrr did not write.
    #[arg(long)]
    pub force: bool,
}

/// `catalog export --to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// Timor-python's `modules.json` (the CoBRA benchmark's format).
    Timor,
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    match &a.action {
        Action::Validate => validate(g, cat),
        Action::List => list(g, cat),
        Action::Export(e) => export(g, cat, e),
    }
}

/// What `catalog export` prints: where it wrote and what.
#[derive(Debug, Serialize)]
pub struct ExportDoc {
    pub format: &'static str,
    pub file: String,
    pub modules: Vec<String>,
}

impl Table for ExportDoc {
    fn table(&self) -> String {
        format!(
            "{}: {} {} modules ({})\n",
            self.file,
            self.modules.len(),
            self.format,
            self.modules.join(", ")
        )
    }
}

fn export(g: &Global, cat: &Catalog, a: &ExportArgs) -> Result<(), Failure> {
    let ExportFormat::Timor = a.to;
    if cat.timor.is_some() {
        return Err(anyhow!(
            "the catalog is already a Timor module database ({}): nothing to export",
            cat.timor
                .as_ref()
                .map_or(String::new(), |d| d.file.display().to_string())
        )
        .into());
    }
    let mut folder = crate::output::folder::Folder::prepare(&a.output, "--output", a.force)?;
    let name = a
        .output
        .file_name()
        .map_or_else(|| "mrr".to_owned(), |n| n.to_string_lossy().into_owned());
    let file = a.output.join("modules.json");
    let db = mrr_catalog::timor::from_catalog(cat, &name, file.clone());
    folder.write("modules.json", &mrr_catalog::timor::to_json(&db))?;
    emit(
        g.format,
        &ExportDoc {
            format: "timor",
            file: file.display().to_string(),
            modules: db.modules.iter().map(|m| m.id.clone()).collect(),
        },
    )
}

#[derive(Debug, Serialize)]
pub struct ValidateDoc {
    pub valid: bool,
    pub modules: usize,
    pub layouts: usize,
    pub assemblies: usize,
    pub tasks: usize,
}

impl Table for ValidateDoc {
    fn table(&self) -> String {
        format!(
            "catalog valid: {} modules, {} layouts, {} named assemblies, {} tasks\n",
            self.modules, self.layouts, self.assemblies, self.tasks
        )
    }
}

fn validate(g: &Global, cat: &Catalog) -> Result<(), Failure> {
    // A Timor database was checked whole when it was read.
    if let Some(db) = &cat.timor {
        return emit(
            g.format,
            &ValidateDoc {
                valid: true,
                modules: db.modules.len(),
                layouts: 0,
                assemblies: 0,
                tasks: 0,
            },
        );
    }
    let errors = mrr_assembly::validate_catalog(cat);
    if !errors.is_empty() {
        let text: Vec<String> = errors.iter().map(ToString::to_string).collect();
        return Err(Failure::Input(anyhow!("{}", text.join("\n"))));
    }
    emit(
        g.format,
        &ValidateDoc {
            valid: true,
            modules: cat.modules.len(),
            layouts: cat.layouts.len(),
            assemblies: cat.assemblies.len(),
            tasks: cat.tasks.len(),
        },
    )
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
    /// The task's payload, kg; `null` when it names none.
    pub payload_kg: Option<f64>,
    /// Its candidate base mountings, in order.
    pub bases: Vec<String>,
    /// Its obstacles' names.
    pub obstacles: Vec<String>,
    pub description: String,
}

#[derive(Debug, Serialize)]
pub struct CatalogDoc {
    pub modules: Vec<ModuleEntry>,
    pub layouts: Vec<LayoutEntry>,
    pub assemblies: Vec<AssemblyEntry>,
    pub tasks: Vec<TaskEntry>,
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
            let _ = write!(s, "  {:<14} {} points", t.name, t.points);
            if let Some(kg) = t.payload_kg {
                let _ = write!(s, ", payload {kg} kg");
            }
            if !t.bases.is_empty() {
                let _ = write!(s, ", bases {}", t.bases.join(", "));
            }
            if !t.obstacles.is_empty() {
                let _ = write!(s, ", obstacles {}", t.obstacles.join(", "));
            }
            s.push('\n');
        }
        s
    }
}

fn role(r: Role) -> &'static str {
    match r {
        Role::Joint => "joint",
        Role::Tube => "tube",
        Role::Base => "base",
        Role::Tool => "tool",
    }
}

/// The catalog's modules, then a Timor database's by header ID with
/// Timor's classes.
fn module_entries(cat: &Catalog) -> Vec<ModuleEntry> {
    let mut modules: Vec<ModuleEntry> = cat
        .modules
        .values()
        .map(|m| ModuleEntry {
            name: m.name.clone(),
            family: m.family.clone(),
            role: role(m.role),
            mass_kg: m.mass,
            ports: m.ports.iter().map(|p| p.name.clone()).collect(),
            description: m.description.clone(),
        })
        .collect();
    // A Timor database's modules: by header ID, with Timor's classes.
    for m in cat.timor.iter().flat_map(|db| &db.modules) {
        use mrr_assembly::timor_space::{ModuleClass, classify};
        modules.push(ModuleEntry {
            name: m.id.clone(),
            family: cat
                .timor
                .as_ref()
                .map_or(String::new(), |db| db.name.clone()),
            role: match classify(m) {
                Ok(ModuleClass::Base) => "base",
                Ok(ModuleClass::Link) => "link",
                Ok(ModuleClass::Joint) => "joint",
                Ok(ModuleClass::EndEffector) => "end-effector",
                Err(_) => "unclassified",
            },
            mass_kg: m.bodies.iter().map(|b| b.mass).sum(),
            ports: m.connectors().map(|(_, c)| c.id.clone()).collect(),
            description: m.name.clone(),
        });
    }
    modules
}

/// The layouts, each with its count of port assemblies.
fn layout_entries(cat: &Catalog) -> Result<Vec<LayoutEntry>, Failure> {
    let mut layouts = Vec::new();
    for l in cat.layouts.values() {
        layouts.push(LayoutEntry {
            name: l.name.clone(),
            modules: match &l.rule {
                None => l.elements.iter().map(|e| e.module.clone()).collect(),
                Some(r) => vec![
                    r.base.module.clone(),
                    format!(
                        "{} of {{{}}}, joined directly or by {{{}}}",
                        r.count,
                        names(&r.joints),
                        names(&r.tubes)
                    ),
                    r.tool.module.clone(),
                ],
            },
            port_assemblies: Enumeration::new(cat, &l.name)?.len(),
            description: l.description.clone(),
        });
    }
    Ok(layouts)
}

fn list(g: &Global, cat: &Catalog) -> Result<(), Failure> {
    let modules = module_entries(cat);
    let layouts = layout_entries(cat)?;
    let mut assemblies = Vec::new();
    for a in cat.assemblies.values() {
        assemblies.push(AssemblyEntry {
            name: a.name.clone(),
            id: mrr_assembly::from_def(cat, a)?.id,
            description: a.description.clone(),
        });
    }
    let tasks = cat
        .tasks
        .values()
        .map(|t| TaskEntry {
            name: t.name.clone(),
            points: t.points.len(),
            payload_kg: t.payload_kg,
            bases: t.bases.iter().map(|b| b.name.clone()).collect(),
            obstacles: t.obstacles.iter().map(|o| o.name.clone()).collect(),
            description: t.description.clone(),
        })
        .collect();
    emit(
        g.format,
        &CatalogDoc {
            modules,
            layouts,
            assemblies,
            tasks,
        },
    )
}

fn names(list: &[mrr_catalog::Element]) -> String {
    let v: Vec<&str> = list.iter().map(|e| e.module.as_str()).collect();
    v.join(", ")
}
