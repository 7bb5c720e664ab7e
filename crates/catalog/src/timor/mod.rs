//! Timor-python's module databases (`modules.json`, the format of the CoBRA
//! benchmark): modules of bodies (mass, inertia, centre of mass, collision
//! and visual geometry), connectors (pose, gender, type, size) and joints
//! (revolute, prismatic or fixed, between two bodies of a module).
//!
//! A database is read as Timor reads it: every field of the schema is taken,
//! the bare `Infinity` Python writes is a number, mesh files are relative to
//! the database's folder. Every problem names its file, line, column and
//! field (`modules[3].bodies[0].mass`), and all of them are reported at once.

mod body;
mod connector;
mod export;
mod geometry;
mod joint;
mod json;
mod module;
mod reader;

pub use body::Body;
pub use connector::{Connector, Gender};
pub use export::{from_catalog, to_json, variant_id};
pub use geometry::{Geometry, GeometryShape};
pub use joint::{Joint, JointType};
pub use module::{Module, ModuleDb};

use crate::error::{Diagnostic, Error, Problem};
use json::Kind;
use reader::Reader;
use std::path::{Path, PathBuf};

/// Whether `text` is a Timor module database rather than YAML: a JSON
/// object with a `modules` array, or a JSON array of modules.
pub fn is_module_db(text: &str) -> bool {
    let t = text.trim_start();
    (t.starts_with('{') && t.contains("\"modules\""))
        || (t.starts_with('[') && t.contains("\"header\""))
}

/// The database file a path names: the file itself, or `modules.json` in
/// the folder, when its content is a Timor database.
pub fn locate(path: &Path) -> Option<PathBuf> {
    let file = if path.is_dir() {
        path.join("modules.json")
    } else {
        path.to_path_buf()
    };
    if !file.is_file() {
        return None;
    }
    // Only the head is needed to tell JSON from YAML.
    let text = std::fs::read_to_string(&file).ok()?;
    is_module_db(&text).then_some(file)
}

/// The largest database read, bytes (IMPROV's is 0.1 MB).
pub const MAX_DB_BYTES: usize = 64 << 20;

/// Read a database file.
pub fn load(file: &Path) -> Result<ModuleDb, Error> {
    let text = std::fs::read_to_string(file).map_err(|source| Error::Io {
        path: file.to_path_buf(),
        source,
    })?;
    load_text(file, &text)
}

/// Read a database from its text; `file` names it in messages and anchors
/// mesh paths. Never panics, for any text.
pub fn load_text(file: &Path, text: &str) -> Result<ModuleDb, Error> {
    let mut r = Reader {
        file,
        dir: file.parent().unwrap_or(Path::new("")).to_path_buf(),
        diags: Vec::new(),
    };
    let name = r
        .dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut db = ModuleDb {
        file: file.to_path_buf(),
        name,
        ignore_collisions: None,
        modules: Vec::new(),
    };
    if text.len() > MAX_DB_BYTES {
        r.diags.push(Diagnostic {
            source: r.src(1, 1, ""),
            problem: Problem::TooLarge {
                bytes: text.len(),
                max: MAX_DB_BYTES,
            },
        });
        return r.finish(db);
    }
    let root = match json::parse(text) {
        Ok(v) => v,
        Err(e) => {
            r.diags.push(Diagnostic {
                source: r.src(e.line, e.column, ""),
                problem: Problem::Parse { message: e.message },
            });
            return r.finish(db);
        }
    };
    let modules = match &root.kind {
        Kind::Array(_) => Some(&root),
        Kind::Object(_) => {
            let m = r.object(&root, "", &["modules", "ignore_collisions", "name"]);
            db.ignore_collisions = m
                .as_ref()
                .and_then(|m| m.opt("ignore_collisions"))
                .and_then(|v| r.string(v, "ignore_collisions"));
            if let Some(v) = &db.ignore_collisions
                && !matches!(v.as_str(), "rigid" | "via_joint" | "rigid_via_joint")
            {
                let at = m.as_ref().and_then(|m| m.opt("ignore_collisions"));
                r.invalid(
                    at.unwrap_or(&root),
                    "ignore_collisions",
                    v,
                    "`rigid`, `via_joint` or `rigid_via_joint`",
                );
            }
            m.and_then(|m| m.req(&mut r, "modules"))
        }
        _ => {
            r.parse(
                &root,
                "",
                "expected an object with `modules`, or an array of modules",
            );
            None
        }
    };
    if let Some(list) = modules.and_then(|v| r.array(v, "modules")) {
        for (i, v) in list.iter().enumerate() {
            if let Some(m) = r.module(v, &format!("modules[{i}]")) {
                db.modules.push(m);
            }
        }
    }
    r.unique(&db);
    r.finish(db)
}
