//! Assemblies of a Timor module database: serial chains joined by
//! connectors, as Timor's `ModuleAssembly.from_serial_modules` joins them,
//! and the space of Timor's `Science2019` iterator (Althoff et al., Science
//! Robotics 2019), walked in Timor's order without holding it.

use crate::error::Error;
use mrr_catalog::timor::{Gender, Module, ModuleDb};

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
        let refs = |pos: usize, m: &Module| -> Vec<ConnectorRef> {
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
        };
        let get = |r: &ConnectorRef| {
            &db.modules[modules[r.module]].bodies[r.body].connectors[r.connector]
        };
        let base_module = &db.modules[first];
        let bases: Vec<_> = refs(0, base_module)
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
        let mut free: Vec<ConnectorRef> = refs(0, base_module)
            .into_iter()
            .filter(|r| *r != base)
            .collect();
        let mut mates = Vec::with_capacity(modules.len() - 1);
        for (pos, &mi) in modules.iter().enumerate().skip(1) {
            let m = &db.modules[mi];
            let own = refs(pos, m);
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
        let last = modules.len() - 1;
        let on_last: Vec<ConnectorRef> =
            free.iter().copied().filter(|r| r.module == last).collect();
        let eef: Vec<ConnectorRef> = on_last
            .iter()
            .copied()
            .filter(|r| get(r).kind == "eef")
            .collect();
        let tool = match (eef.as_slice(), on_last.as_slice()) {
            ([t], _) | ([], [t]) => *t,
            _ => {
                return Err(bad(format!(
                    "the last module `{}` has {} free connectors and {} of type `eef`: no unique tool frame",
                    db.modules[modules[last]].id,
                    on_last.len(),
                    eef.len()
                )));
            }
        };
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

/// The settings of Timor's `Science2019` iterator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpaceSettings {
    /// Fewest degrees of freedom.
    pub min_dof: usize,
    /// Most degrees of freedom.
    pub max_dof: usize,
    /// Fewest links between two joint modules.
    pub min_links_between: usize,
    /// Most links between two joint modules.
    pub max_links_between: usize,
    /// Most links between the base and the first joint module.
    pub max_links_before: usize,
    /// Most links between the last joint module and the end-effector.
    pub max_links_after: usize,
}

impl Default for SpaceSettings {
    /// Timor's defaults: up to 6 DoF, up to 3 links between joints.
    fn default() -> Self {
        SpaceSettings {
            min_dof: 0,
            max_dof: 6,
            min_links_between: 0,
            max_links_between: 3,
            max_links_before: 0,
            max_links_after: 0,
        }
    }
}

/// What a module is in the Science2019 space (Timor's
/// `module_classification`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModuleClass {
    /// Has a `base` connector.
    Base,
    /// Has no joint.
    Link,
    /// Has joints.
    Joint,
    /// Has an `eef` connector.
    EndEffector,
}

/// Classify a module as Timor does, refusing the ambiguous ones.
pub fn classify(m: &Module) -> Result<ModuleClass, String> {
    let n_conn = m.connectors().count();
    let has = |k: &str| m.connectors().any(|(_, c)| c.kind == k);
    let (class, unique) = if has("base") {
        (
            ModuleClass::Base,
            m.bodies.len() == 1
                && m.joints.is_empty()
                && n_conn == 2
                && !m.connectors().all(|(_, c)| c.kind == "base"),
        )
    } else if has("eef") {
        (
            ModuleClass::EndEffector,
            m.bodies.len() == 1 && m.joints.is_empty() && n_conn == 2,
        )
    } else if !m.joints.is_empty() {
        // A serial module: bodies in a line of joints, one connector at
        // each end (Timor's degree test on the module graph).
        let mut degree = vec![0usize; m.bodies.len()];
        for j in &m.joints {
            degree[j.parent] += 1;
            degree[j.child] += 1;
        }
        for (b, body) in m.bodies.iter().enumerate() {
            degree[b] += body.connectors.len();
        }
        (
            ModuleClass::Joint,
            m.bodies.len() == m.joints.len() + 1 && degree.iter().all(|&d| d == 2),
        )
    } else {
        (ModuleClass::Link, m.bodies.len() == 1)
    };
    if unique {
        Ok(class)
    } else {
        Err(format!(
            "module `{}` ({}) is not clearly a base, link, joint or end-effector module",
            m.id, m.name
        ))
    }
}

/// Timor's Science2019 space of a database: every serial chain of a base
/// (and up to `max_links_before` links), joint modules with up to
/// `max_links_between` links between each two, and (up to
/// `max_links_after` links and) an end-effector, with a total DoF in
/// `min_dof..=max_dof`. The same assemblies, counted and ordered as Timor's
/// iterator: links fastest, then joint combinations, end-effectors, bases.
#[derive(Debug, Clone)]
pub struct Science2019<'c> {
    db: &'c ModuleDb,
    settings: SpaceSettings,
    /// `follows[a][b]`: a male connector of module a mates a female one of b.
    follows: Vec<Vec<bool>>,
    link_combinations: Vec<Vec<usize>>,
    /// Per (parent joint, child joint) module indices: the link
    /// combinations (indices into `link_combinations`) between them.
    between: Vec<Vec<u32>>,
    joint_combinations: Vec<Vec<usize>>,
    augmented_bases: Vec<Vec<usize>>,
    augmented_eefs: Vec<Vec<usize>>,
    /// Per (augmented base, augmented eef): valid joint combinations.
    combos: Vec<Vec<u32>>,
    /// Number of joint modules.
    nj: usize,
    /// The joint modules (database indices), sorted by id.
    joints: Vec<usize>,
}

/// The most link combinations the space sets up (Timor refuses 1e8).
const MAX_LINK_COMBINATIONS: f64 = 1e8;

/// The most joint-module sequences the space tries while it sets up.
const MAX_JOINT_SEQUENCES: u64 = 20_000_000;

impl<'c> Science2019<'c> {
    /// Set up the space: classify the modules, find which follows which,
    /// and the link and joint combinations.
    pub fn new(db: &'c ModuleDb, settings: SpaceSettings) -> Result<Self, Error> {
        let space = |reason: String| Error::Space {
            database: db.name.clone(),
            reason,
        };
        if settings.min_dof > settings.max_dof {
            return Err(space(format!(
                "--min-dof {} is above --max-dof {}",
                settings.min_dof, settings.max_dof
            )));
        }
        if settings.min_links_between > settings.max_links_between {
            return Err(space(
                "the fewest links between joints is above the most".into(),
            ));
        }
        let mut bases = Vec::new();
        let mut links = Vec::new();
        let mut joints = Vec::new();
        let mut eefs = Vec::new();
        for (i, m) in db.modules.iter().enumerate() {
            match classify(m).map_err(&space)? {
                ModuleClass::Base => bases.push(i),
                ModuleClass::Link => links.push(i),
                ModuleClass::Joint => joints.push(i),
                ModuleClass::EndEffector => eefs.push(i),
            }
        }
        let by_id =
            |v: &mut Vec<usize>| v.sort_by(|&a, &b| db.modules[a].id.cmp(&db.modules[b].id));
        by_id(&mut bases);
        by_id(&mut links);
        by_id(&mut joints);
        by_id(&mut eefs);
        if bases.is_empty() || links.is_empty() || joints.is_empty() || eefs.is_empty() {
            return Err(space(format!(
                "the space needs at least one base, link, joint and end-effector module; the database has {}, {}, {} and {}",
                bases.len(),
                links.len(),
                joints.len(),
                eefs.len()
            )));
        }
        for &i in links.iter().chain(&joints) {
            let m = &db.modules[i];
            let g: Vec<Gender> = m.connectors().map(|(_, c)| c.gender).collect();
            if g.len() != 2 || !g.contains(&Gender::Male) || !g.contains(&Gender::Female) {
                return Err(space(format!(
                    "module `{}` needs one male and one female connector to sit in a serial chain",
                    m.id
                )));
            }
        }
        let n = db.modules.len();
        let mut follows = vec![vec![false; n]; n];
        let mut adjacent = vec![vec![false; n]; n];
        for a in 0..n {
            for b in 0..n {
                for (_, ca) in db.modules[a].connectors() {
                    for (_, cb) in db.modules[b].connectors() {
                        if ca.mates(cb) {
                            if ca.gender == Gender::Hermaphroditic {
                                return Err(space(format!(
                                    "module `{}`: hermaphroditic connectors do not give a direction along a chain",
                                    db.modules[a].id
                                )));
                            }
                            adjacent[a][b] = true;
                            if ca.gender == Gender::Male {
                                follows[a][b] = true;
                            }
                        }
                    }
                }
            }
        }
        // Every module joined to the others (Timor's weak connectivity).
        let mut seen = vec![false; n];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(a) = stack.pop() {
            for b in 0..n {
                if (adjacent[a][b] || adjacent[b][a]) && !seen[b] {
                    seen[b] = true;
                    stack.push(b);
                }
            }
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(space(format!(
                "module `{}` connects to no chain of the others",
                db.modules[i].id
            )));
        }
        if (links.len() as f64).powi(settings.max_links_between as i32) > MAX_LINK_COMBINATIONS {
            return Err(space(format!(
                "{} links up to {} between joints: too many link combinations to set up",
                links.len(),
                settings.max_links_between
            )));
        }
        // Link combinations: by length, then in lexicographic order; each
        // link followed by one it carries.
        let mut link_combinations = Vec::new();
        for len in settings.min_links_between..=settings.max_links_between {
            let mut combo = Vec::with_capacity(len);
            sequences(
                &links,
                len,
                &mut combo,
                &mut |c| c.windows(2).all(|w| follows[w[0]][w[1]]),
                &mut |c| link_combinations.push(c.to_vec()),
            );
        }
        let nj = joints.len();
        let mut between = vec![Vec::new(); nj * nj];
        for (p, &pj) in joints.iter().enumerate() {
            for (c, &cj) in joints.iter().enumerate() {
                for (k, lc) in link_combinations.iter().enumerate() {
                    let ok = match (lc.first(), lc.last()) {
                        (Some(&f), Some(&l)) => follows[pj][f] && follows[l][cj],
                        _ => follows[pj][cj],
                    };
                    if ok {
                        between[p * nj + c].push(k as u32);
                    }
                }
            }
        }
        let joint_pos = |m: usize| joints.iter().position(|&j| j == m).unwrap_or(0);
        let can_attach = |set: &[usize], j: usize| {
            set.iter()
                .any(|&e| db.modules[j].can_connect(&db.modules[e]))
        };
        let dof: Vec<usize> = (0..n).map(|i| db.modules[i].dof()).collect();
        let mut joint_combinations = Vec::new();
        // Sequences of joint modules tried: a --max-dof far beyond the
        // modules' would otherwise run for ever.
        let mut tried = 0u64;
        for len in 0..=settings.max_dof {
            let mut combo = Vec::with_capacity(len);
            sequences(
                &joints,
                len,
                &mut combo,
                &mut |c| {
                    tried += 1;
                    tried <= MAX_JOINT_SEQUENCES
                        && c.iter().map(|&j| dof[j]).sum::<usize>() <= settings.max_dof
                        && c.windows(2)
                            .all(|w| !between[joint_pos(w[0]) * nj + joint_pos(w[1])].is_empty())
                },
                &mut |c| {
                    let d: usize = c.iter().map(|&j| dof[j]).sum();
                    let ends = match (c.first(), c.last()) {
                        (Some(&f), Some(&l)) => can_attach(&eefs, l) && can_attach(&bases, f),
                        _ => true,
                    };
                    if d >= settings.min_dof && ends {
                        joint_combinations.push(c.to_vec());
                    }
                },
            );
        }
        if tried > MAX_JOINT_SEQUENCES {
            return Err(space(format!(
                "{} joint modules up to {} DoF: more than {MAX_JOINT_SEQUENCES} joint sequences to set up",
                joints.len(),
                settings.max_dof
            )));
        }
        let mut augmented_bases = Vec::new();
        for &b in &bases {
            augmented_bases.push(vec![b]);
            for lc in &link_combinations {
                if !lc.is_empty() && lc.len() <= settings.max_links_before && follows[b][lc[0]] {
                    augmented_bases.push(std::iter::once(b).chain(lc.iter().copied()).collect());
                }
            }
        }
        let mut augmented_eefs = Vec::new();
        for &e in &eefs {
            augmented_eefs.push(vec![e]);
            for lc in &link_combinations {
                if !lc.is_empty()
                    && lc.len() <= settings.max_links_after
                    && follows[lc[lc.len() - 1]][e]
                {
                    augmented_eefs.push(lc.iter().copied().chain(std::iter::once(e)).collect());
                }
            }
        }
        let empty = joint_combinations.iter().position(Vec::is_empty);
        let mut combos = Vec::with_capacity(augmented_bases.len() * augmented_eefs.len());
        for b in &augmented_bases {
            let bl = b[b.len() - 1];
            for e in &augmented_eefs {
                let e0 = e[0];
                let mut v: Vec<u32> = joint_combinations
                    .iter()
                    .enumerate()
                    .filter(|(_, j)| {
                        !j.is_empty() && follows[bl][j[0]] && follows[j[j.len() - 1]][e0]
                    })
                    .map(|(i, _)| i as u32)
                    .collect();
                // Timor appends the joint-less chain last.
                if let Some(i) = empty
                    && follows[bl][e0]
                {
                    v.push(i as u32);
                }
                combos.push(v);
            }
        }
        let joint_combinations = joint_combinations
            .into_iter()
            .map(|c| c.into_iter().map(joint_pos).collect())
            .collect();
        Ok(Science2019 {
            db,
            settings,
            follows,
            link_combinations,
            between,
            joint_combinations,
            augmented_bases,
            augmented_eefs,
            combos,
            nj,
            joints,
        })
    }

    /// The settings.
    pub fn settings(&self) -> SpaceSettings {
        self.settings
    }

    /// The database.
    pub fn db(&self) -> &'c ModuleDb {
        self.db
    }

    /// Whether module `a`'s male connector mates module `b`'s female one.
    pub fn follows(&self, a: usize, b: usize) -> bool {
        self.follows[a][b]
    }

    /// Number of assemblies (Timor's `len()`), without walking them.
    pub fn count(&self) -> u128 {
        let mut total = 0u128;
        for jcs in &self.combos {
            for &jc in jcs {
                let c = &self.joint_combinations[jc as usize];
                total += c
                    .windows(2)
                    .map(|w| self.between[w[0] * self.nj + w[1]].len() as u128)
                    .product::<u128>();
            }
        }
        total
    }

    /// A cursor over the assemblies, in Timor's order.
    pub fn cursor(&self) -> Cursor<'_, 'c> {
        Cursor {
            space: self,
            pair: 0,
            jc: 0,
            links: Vec::with_capacity(self.settings.max_dof),
            started: false,
            buf: Vec::with_capacity(16),
        }
    }
}

/// Every sequence of `len` items of `from`, in lexicographic order, whose
/// prefixes pass `keep`; `emit` gets each full one.
fn sequences(
    from: &[usize],
    len: usize,
    combo: &mut Vec<usize>,
    keep: &mut dyn FnMut(&[usize]) -> bool,
    emit: &mut dyn FnMut(&[usize]),
) {
    if combo.len() == len {
        emit(combo);
        return;
    }
    for &x in from {
        combo.push(x);
        if keep(combo) {
            sequences(from, len, combo, keep, emit);
        }
        combo.pop();
    }
}

/// Walks a [`Science2019`] space; each step writes the next assembly's
/// module sequence (database indices) into a buffer it lends out, so a
/// walk of millions allocates nothing after the first few.
#[derive(Debug, Clone)]
pub struct Cursor<'s, 'c> {
    space: &'s Science2019<'c>,
    /// Index of the (augmented base, augmented eef) pair.
    pair: usize,
    /// Index into that pair's joint combinations.
    jc: usize,
    /// Per neighbouring joint pair, the index of its link combination.
    links: Vec<usize>,
    started: bool,
    buf: Vec<usize>,
}

impl Cursor<'_, '_> {
    /// The next assembly's modules, base first, or `None` at the end.
    #[allow(clippy::should_implement_trait, reason = "it lends its buffer")]
    pub fn next(&mut self) -> Option<&[usize]> {
        let s = self.space;
        if self.started {
            self.advance();
        } else {
            self.started = true;
            self.skip_empty();
        }
        if self.pair >= s.combos.len() {
            return None;
        }
        let ne = s.augmented_eefs.len();
        let (b, e) = (self.pair / ne, self.pair % ne);
        let jc = &s.joint_combinations[s.combos[self.pair][self.jc] as usize];
        self.buf.clear();
        self.buf.extend_from_slice(&s.augmented_bases[b]);
        for (i, &j) in jc.iter().enumerate() {
            self.buf.push(s.joints[j]);
            if i + 1 < jc.len() {
                let lcs = &s.between[j * s.nj + jc[i + 1]];
                let lc = &s.link_combinations[lcs[self.links[i]] as usize];
                self.buf.extend_from_slice(lc);
            }
        }
        self.buf.extend_from_slice(&s.augmented_eefs[e]);
        Some(&self.buf)
    }

    /// Move past pairs without joint combinations; reset the link indices.
    fn skip_empty(&mut self) {
        let s = self.space;
        while self.pair < s.combos.len() && self.jc >= s.combos[self.pair].len() {
            self.pair += 1;
            self.jc = 0;
        }
        self.reset_links();
    }

    fn reset_links(&mut self) {
        let s = self.space;
        self.links.clear();
        if self.pair < s.combos.len() {
            let jc = &s.joint_combinations[s.combos[self.pair][self.jc] as usize];
            self.links.resize(jc.len().saturating_sub(1), 0);
        }
    }

    fn advance(&mut self) {
        let s = self.space;
        let jc = &s.joint_combinations[s.combos[self.pair][self.jc] as usize];
        // Links fastest, the last joint pair's first.
        for i in (0..self.links.len()).rev() {
            let n = s.between[jc[i] * s.nj + jc[i + 1]].len();
            if self.links[i] + 1 < n {
                self.links[i] += 1;
                return;
            }
            self.links[i] = 0;
        }
        self.jc += 1;
        self.skip_empty();
    }
}
