//! Serial chains of a database's modules, joined as Timor joins them.

use crate::error::Error;
use mrr_catalog::timor::{Connector, Module, ModuleDb};

/// A connector of a chain: the module's position in the chain, the body
/// index in the module, the connector index in the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConnectorRef {
    /// Position in the chain.
    pub module: usize,
    /// Body index in the module.
    pub body: usize,
    /// Connector index in the body.
    pub connector: usize,
}

/// A serial chain of modules of a Timor database, each joined to the one
/// before it by the only pair of connectors that mate (types and sizes
/// equal, genders opposite); mated connector frames differ by `rotX(pi)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TimorChain<'c> {
    /// The database.
    pub db: &'c ModuleDb,
    /// Database indices of the modules, base first.
    pub modules: Vec<usize>,
    /// The base module's `base` connector: the root frame is this
    /// connector's frame turned by `rotX(pi)` (Timor's identity placement).
    pub base: ConnectorRef,
    /// `mates[k]`: the connector of an earlier module and that of module
    /// `k + 1` that join them.
    pub mates: Vec<(ConnectorRef, ConnectorRef)>,
    /// The tool frame: the last module's free connector (its `eef`
    /// connector when it has one), Timor's `tcp`.
    pub tool: ConnectorRef,
    /// `modules:ID,ID,...`.
    pub id: String,
}

/// The prefix of a chain's id: `modules:1,21,4`.
pub const CHAIN_PREFIX: &str = "modules:";

impl<'c> TimorChain<'c> {
    /// Resolve `modules:ID,ID,...` (or the bare id list).
    pub fn parse(db: &'c ModuleDb, id: &str) -> Result<Self, Error> {
        let list = id.strip_prefix(CHAIN_PREFIX).unwrap_or(id);
        let mut modules = Vec::new();
        for name in list.split(',').map(str::trim) {
            match db.index_of(name) {
                Some(i) => modules.push(i),
                None => {
                    return Err(Error::BadId {
                        id: id.to_owned(),
                        reason: format!("database `{}` has no module `{name}`", db.name),
                    });
                }
            }
        }
        Self::from_serial(db, &modules)
    }

    /// Join modules (database indices) as Timor's `from_serial_modules`
    /// does: the first module's only `base` connector is the base; each
    /// next module goes on the one pair of connectors, one of its own and
    /// one free connector of the chain so far, that mate, and that free
    /// connector must be on the module before it.
    pub fn from_serial(db: &'c ModuleDb, modules: &[usize]) -> Result<Self, Error> {
        let id = format!(
            "{CHAIN_PREFIX}{}",
            modules
                .iter()
                .map(|&i| db.modules[i].id.as_str())
                .collect::<Vec<_>>()
                .join(",")
        );
        let bad = |reason: String| Error::BadId {
            id: id.clone(),
            reason,
        };
        let Some(&first) = modules.first() else {
            return Err(bad("no modules".into()));
        };
        let get = |r: &ConnectorRef| connector(db, modules, r);
        let base_module = &db.modules[first];
        let bases: Vec<_> = connector_refs(0, base_module)
            .into_iter()
            .filter(|r| get(r).kind == "base")
            .collect();
        if bases.len() != 1 {
            return Err(bad(format!(
                "module `{}` has {} `base` connectors; a chain's first module needs exactly one",
                base_module.id,
                bases.len()
            )));
        }
        let base = bases[0];
        let mut free: Vec<ConnectorRef> = connector_refs(0, base_module)
            .into_iter()
            .filter(|r| *r != base)
            .collect();
        let mut mates = Vec::with_capacity(modules.len() - 1);
        for (pos, &mi) in modules.iter().enumerate().skip(1) {
            let m = &db.modules[mi];
            let own = connector_refs(pos, m);
            let options: Vec<(ConnectorRef, ConnectorRef)> = own
                .iter()
                .flat_map(|o| free.iter().map(move |f| (*f, *o)))
                .filter(|(f, o)| get(o).mates(get(f)))
                .collect();
            if options.len() != 1 {
                return Err(bad(format!(
                    "there is no unique way to add module `{}` to the chain ({} connector pairs mate)",
                    m.id,
                    options.len()
                )));
            }
            let (f, o) = options[0];
            if f.module != pos - 1 {
                return Err(bad(format!(
                    "module `{}` joins module `{}`, not the one before it: the modules do not form a chain",
                    m.id, db.modules[modules[f.module]].id
                )));
            }
            free.retain(|x| *x != f);
            free.extend(own.into_iter().filter(|x| *x != o));
            mates.push((f, o));
        }
        let tool = tool_connector(db, modules, &free).map_err(bad)?;
        Ok(TimorChain {
            db,
            modules: modules.to_vec(),
            base,
            mates,
            tool,
            id,
        })
    }

    /// The module at chain position `pos`.
    pub fn module(&self, pos: usize) -> &'c Module {
        &self.db.modules[self.modules[pos]]
    }

    /// The module ids, base first.
    pub fn module_ids(&self) -> Vec<&'c str> {
        self.modules
            .iter()
            .map(|&i| self.db.modules[i].id.as_str())
            .collect()
    }
}

/// Every connector of module `m` at chain position `pos`.
fn connector_refs(pos: usize, m: &Module) -> Vec<ConnectorRef> {
    m.bodies
        .iter()
        .enumerate()
        .flat_map(|(b, body)| {
            (0..body.connectors.len()).map(move |c| ConnectorRef {
                module: pos,
                body: b,
                connector: c,
            })
        })
        .collect()
}

/// The connector `r` names in the chain of `modules`.
fn connector<'c>(db: &'c ModuleDb, modules: &[usize], r: &ConnectorRef) -> &'c Connector {
    &db.modules[modules[r.module]].bodies[r.body].connectors[r.connector]
}

/// The tool frame of a chain whose `free` connectors are left: the last
/// module's `eef` connector, or its only free one.
fn tool_connector(
    db: &ModuleDb,
    modules: &[usize],
    free: &[ConnectorRef],
) -> Result<ConnectorRef, String> {
    let last = modules.len() - 1;
    let on_last: Vec<ConnectorRef> = free.iter().copied().filter(|r| r.module == last).collect();
    let eef: Vec<ConnectorRef> = on_last
        .iter()
        .copied()
        .filter(|r| connector(db, modules, r).kind == "eef")
        .collect();
    let tool = match (eef.as_slice(), on_last.as_slice()) {
        ([t], _) | ([], [t]) => *t,
        _ => {
            return Err(format!(
                "the last module `{}` has {} free connectors and {} of type `eef`: no unique tool frame",
                db.modules[modules[last]].id,
                on_last.len(),
                eef.len()
            ));
        }
    };
    Ok(tool)
}
