//! Cross references over the merged catalog: interfaces, layouts, named
//! assemblies.

use super::push;
use crate::error::{Diagnostic, Problem};
use crate::locate::Locator;
use crate::model::*;
use std::collections::{BTreeMap, BTreeSet};

/// Names declared in catalog files that could not be read.
#[derive(Debug, Default)]
pub(crate) struct Unread {
    interfaces: BTreeSet<String>,
    modules: BTreeSet<String>,
    layouts: BTreeSet<String>,
}

impl Unread {
    /// Every name `loc`'s file declares.
    pub(crate) fn add(&mut self, loc: &Locator) {
        self.interfaces.extend(loc.keys_of("interfaces"));
        self.modules.extend(loc.keys_of("joints"));
        self.modules.extend(loc.keys_of("links"));
        self.layouts.extend(loc.keys_of("layouts"));
    }

    /// Whether `p` only repeats that a name of an unread file is missing.
    fn follows_on(&self, p: &Problem) -> bool {
        match p {
            Problem::UnknownInterface { name } => self.interfaces.contains(name),
            Problem::UnknownModule { name } => self.modules.contains(name),
            Problem::UnknownLayout { name } => self.layouts.contains(name),
            _ => false,
        }
    }
}

/// Cross-reference checks over the merged catalog: interfaces, layouts,
/// named assemblies. A reference to a name that an unreadable file
/// declares is not reported again: that file's error is the problem.
pub(crate) fn cross_check(cat: &Catalog, unread: &Unread, diags: &mut Vec<Diagnostic>) {
    let mut found = Vec::new();
    cross_check_all(cat, &mut found);
    diags.extend(found.into_iter().filter(|d| !unread.follows_on(&d.problem)));
}

fn cross_check_all(cat: &Catalog, diags: &mut Vec<Diagnostic>) {
    check_interfaces(cat, diags);
    for l in cat.layouts.values() {
        check_layout(cat, l, diags);
    }
    for a in cat.assemblies.values() {
        match &a.form {
            AssemblyForm::Layout {
                layout,
                ports,
                twists,
                ..
            } => check_layout_assembly(cat, a, (layout, ports, twists.as_deref()), diags),
            AssemblyForm::Graph { instances, mates } => {
                check_graph_assembly(cat, instances, mates, diags);
            }
        }
    }
}

/// Interfaces: declared, and each fits a port of the other side somewhere.
fn check_interfaces(cat: &Catalog, diags: &mut Vec<Diagnostic>) {
    let mut by_side: BTreeMap<(Side, &str), usize> = BTreeMap::new();
    for m in cat.modules.values() {
        for p in &m.ports {
            *by_side.entry((p.side, p.interface.as_str())).or_default() += 1;
        }
    }
    for m in cat.modules.values() {
        for p in &m.ports {
            if !cat.interfaces.contains_key(&p.interface) {
                push(
                    diags,
                    &p.source,
                    Some(&format!("{}.interface", p.source.field)),
                    Problem::UnknownInterface {
                        name: p.interface.clone(),
                    },
                );
                continue;
            }
            let other = match p.side {
                Side::Input => Side::Output,
                Side::Output => Side::Input,
            };
            if !by_side.contains_key(&(other, p.interface.as_str())) {
                let side = if other == Side::Input {
                    "input"
                } else {
                    "output"
                };
                push(
                    diags,
                    &p.source,
                    Some(&format!("{}.interface", p.source.field)),
                    Problem::InterfaceFitsNothing {
                        interface: p.interface.clone(),
                        side,
                    },
                );
            }
        }
    }
}

/// A layout: known modules, a base flange first and a tool flange last, a
/// joint; for a rule, each named module in the role its field gives it.
fn check_layout(cat: &Catalog, l: &Layout, diags: &mut Vec<Diagnostic>) {
    match &l.rule {
        Some(r) => check_rule(cat, r, diags),
        None => check_sequence(cat, l, diags),
    }
}

/// A layout's rule: each named module in the role its field gives it.
fn check_rule(cat: &Catalog, r: &SequenceRule, diags: &mut Vec<Diagnostic>) {
    let roles = [
        (&r.base, Role::Base, "a base flange"),
        (&r.tool, Role::Tool, "a tool flange"),
    ];
    let listed = r
        .joints
        .iter()
        .map(|e| (e, Role::Joint, "a joint"))
        .chain(r.tubes.iter().map(|e| (e, Role::Tube, "a tube")));
    for (e, role, what) in roles.into_iter().chain(listed) {
        match cat.modules.get(&e.module) {
            None => push(
                diags,
                &e.source,
                None,
                Problem::UnknownModule {
                    name: e.module.clone(),
                },
            ),
            Some(m) if m.role != role => push(
                diags,
                &e.source,
                None,
                Problem::Structure {
                    message: format!("`{}` is not {what}", e.module),
                },
            ),
            Some(_) => {}
        }
    }
}

/// A fixed sequence: known modules, a base flange first and a tool flange
/// last, a joint.
fn check_sequence(cat: &Catalog, l: &Layout, diags: &mut Vec<Diagnostic>) {
    let n = l.elements.len();
    let mut joints = 0;
    for (i, e) in l.elements.iter().enumerate() {
        let Some(m) = cat.modules.get(&e.module) else {
            push(
                diags,
                &e.source,
                None,
                Problem::UnknownModule {
                    name: e.module.clone(),
                },
            );
            continue;
        };
        let (first, last) = (i == 0, i + 1 == n);
        let bad = match m.role {
            Role::Base if !first => Some("a base flange can only be the first element"),
            Role::Tool if !last => Some("a tool flange can only be the last element"),
            Role::Base | Role::Tool => None,
            _ if first => Some("the first element must be a base flange"),
            _ if last => Some("the last element must be a tool flange"),
            Role::Joint => {
                joints += 1;
                None
            }
            Role::Tube => None,
        };
        if let Some(message) = bad {
            push(
                diags,
                &e.source,
                None,
                Problem::Structure {
                    message: message.into(),
                },
            );
        }
    }
    if n > 0 && joints == 0 {
        push(
            diags,
            &l.source,
            None,
            Problem::Structure {
                message: "a layout needs at least one joint".into(),
            },
        );
    }
}

/// A named assembly on a layout: the layout exists, one port pair per
/// joint and each port exists, one twist per mate.
fn check_layout_assembly(
    cat: &Catalog,
    a: &AssemblyDef,
    (layout, ports, twists): (&String, &[PortChoice], Option<&[f64]>),
    diags: &mut Vec<Diagnostic>,
) {
    let Some(l) = cat.layouts.get(layout) else {
        push(
            diags,
            &a.source,
            Some(&format!("{}.layout", a.source.field)),
            Problem::UnknownLayout {
                name: layout.clone(),
            },
        );
        return;
    };
    if l.rule.is_some() {
        push(
            diags,
            &a.source,
            Some(&format!("{}.layout", a.source.field)),
            Problem::Structure {
                message: format!(
                    "layout `{layout}` chooses its modules; a named assembly needs a layout with a fixed `sequence`"
                ),
            },
        );
        return;
    }
    let joints: Vec<&Module> = l
        .elements
        .iter()
        .filter_map(|e| cat.modules.get(&e.module))
        .filter(|m| m.role == Role::Joint)
        .collect();
    if joints.len() != ports.len() {
        push(
            diags,
            &a.source,
            Some(&format!("{}.ports", a.source.field)),
            Problem::WrongLength {
                expected: joints.len(),
                found: ports.len(),
            },
        );
    }
    check_port_choices(&joints, ports, diags);
    if let Some(t) = twists {
        let mates = l.elements.len().saturating_sub(1);
        if t.len() != mates {
            push(
                diags,
                &a.source,
                Some(&format!("{}.twists_deg", a.source.field)),
                Problem::WrongLength {
                    expected: mates,
                    found: t.len(),
                },
            );
        }
    }
}

/// Each joint has the input and output port its pair names.
fn check_port_choices(joints: &[&Module], ports: &[PortChoice], diags: &mut Vec<Diagnostic>) {
    for (m, c) in joints.iter().zip(ports) {
        for (side, kind, word) in [
            (Side::Input, c.input, "in"),
            (Side::Output, c.output, "out"),
        ] {
            if m.port_of(side, kind).is_none() {
                let port = format!(
                    "{word}_{}",
                    if kind == PortKind::Axial {
                        "axial"
                    } else {
                        "radial"
                    }
                );
                push(
                    diags,
                    &c.source,
                    None,
                    Problem::UnknownPort {
                        module: m.name.clone(),
                        port,
                    },
                );
            }
        }
    }
}

/// A named assembly as an explicit graph: known modules, instances and ports.
fn check_graph_assembly(
    cat: &Catalog,
    instances: &[Instance],
    mates: &[MateDef],
    diags: &mut Vec<Diagnostic>,
) {
    let mut names = BTreeSet::new();
    for i in instances {
        names.insert(i.name.as_str());
        if !cat.modules.contains_key(&i.module) {
            push(
                diags,
                &i.source,
                None,
                Problem::UnknownModule {
                    name: i.module.clone(),
                },
            );
        }
    }
    for m in mates {
        for (end, (inst, port)) in [("parent", &m.parent), ("child", &m.child)] {
            let field = format!("{}.{end}", m.source.field);
            let Some(i) = instances.iter().find(|i| &i.name == inst) else {
                push(
                    diags,
                    &m.source,
                    Some(&field),
                    Problem::Structure {
                        message: format!("unknown instance `{inst}`"),
                    },
                );
                continue;
            };
            if let Some(module) = cat.modules.get(&i.module)
                && module.port(port).is_none()
            {
                push(
                    diags,
                    &m.source,
                    Some(&field),
                    Problem::UnknownPort {
                        module: module.name.clone(),
                        port: port.clone(),
                    },
                );
            }
        }
    }
}
