//! One module sequence of a layout: its port choices, its twists, and
//! whether every mate of it fits.

use crate::error::{Diagnostic, Error, Problem};
use crate::graph::twist_allowed;
use mrr_catalog::{Catalog, Element, Layout, Module, Port, Role, Side};

/// One module sequence of a layout and its port choices.
#[derive(Debug, Clone)]
pub(super) struct Sequence<'c> {
    /// Its part of an id: the modules between the flanges joined by `.`;
    /// empty for a fixed layout, whose ids need none.
    pub code: String,
    pub elements: Vec<&'c Element>,
    pub modules: Vec<&'c Module>,
    /// Element index of each joint.
    pub joints: Vec<usize>,
    /// Per joint: (input ports, output ports), in catalog order.
    pub options: Vec<(Vec<&'c Port>, Vec<&'c Port>)>,
    /// Key twist of each mate `k` (element k to k + 1), rad.
    pub twists: Vec<f64>,
    pub count: u64,
}

pub(super) fn fixed_port(m: &Module, side: Side) -> Option<&Port> {
    m.ports_on(side).next()
}

impl<'c> Sequence<'c> {
    pub(super) fn new(
        code: String,
        elements: Vec<&'c Element>,
        modules: Vec<&'c Module>,
        twists: Vec<f64>,
        name: &str,
    ) -> Result<Self, Error> {
        let joints: Vec<usize> = (0..modules.len())
            .filter(|&i| modules[i].role == Role::Joint)
            .collect();
        let options: Vec<_> = joints
            .iter()
            .map(|&i| {
                (
                    side_options(modules[i], Side::Input),
                    side_options(modules[i], Side::Output),
                )
            })
            .collect();
        let count = options
            .iter()
            .try_fold(1u64, |acc, (i, o)| {
                acc.checked_mul((i.len() * o.len()) as u64)
            })
            .ok_or_else(|| too_many(name))?;
        Ok(Sequence {
            code,
            elements,
            modules,
            joints,
            options,
            twists,
            count,
        })
    }
}

pub(super) fn too_many(layout: &str) -> Error {
    Error::BadId {
        id: layout.to_owned(),
        reason: "more port assemblies than fit in 64 bits".into(),
    }
}

/// The ports a module offers on `side`: every one of a joint's, the one
/// fixed port of a tube or flange.
pub(super) fn side_options(m: &Module, side: Side) -> Vec<&Port> {
    if m.role == Role::Joint {
        m.ports_on(side).collect()
    } else {
        fixed_port(m, side).into_iter().collect()
    }
}

/// The one sequence of a fixed layout, with `twists` (from an id) in place
/// of its own where given.
pub(super) fn fixed_sequence<'c>(
    layout: &'c Layout,
    modules: Vec<&'c Module>,
    twists: Option<&[f64]>,
) -> Result<Sequence<'c>, Error> {
    let elements: Vec<&Element> = layout.elements.iter().collect();
    let twists = given_twists(&layout.name, &elements, twists)?;
    let diags = mate_mismatches(&elements, &modules, &twists.0, twists.1);
    if !diags.is_empty() {
        return Err(Error::Invalid { diagnostics: diags });
    }
    Sequence::new(
        String::new(),
        layout.elements.iter().collect(),
        modules,
        twists.0,
        &layout.name,
    )
}

/// The twists of a sequence: `given` (one per mate) or its elements' own;
/// and whether they were given.
pub(super) fn given_twists(
    name: &str,
    elements: &[&Element],
    given: Option<&[f64]>,
) -> Result<(Vec<f64>, bool), Error> {
    let mates = elements.len().saturating_sub(1);
    match given {
        Some(t) if t.len() == mates => Ok((t.to_vec(), true)),
        Some(t) => Err(Error::BadId {
            id: name.to_owned(),
            reason: format!("{} twists given, the layout has {mates} mates", t.len()),
        }),
        None => Ok((elements.iter().skip(1).map(|e| e.twist).collect(), false)),
    }
}

/// A layout's modules, every unknown one and an empty layout reported.
pub(super) fn layout_modules<'c>(
    catalog: &'c Catalog,
    layout: &'c Layout,
) -> Result<Vec<&'c Module>, Error> {
    let mut diags = Vec::new();
    let mut modules = Vec::with_capacity(layout.elements.len());
    for e in &layout.elements {
        match catalog.module(&e.module) {
            Some(m) => modules.push(m),
            None => diags.push(Diagnostic {
                source: Some(e.source.clone()),
                problem: Problem::UnknownModule {
                    instance: e.module.clone(),
                    module: e.module.clone(),
                },
            }),
        }
    }
    if layout.elements.is_empty() {
        diags.push(Diagnostic {
            source: Some(layout.source.clone()),
            problem: Problem::Empty,
        });
    }
    if diags.is_empty() {
        Ok(modules)
    } else {
        Err(Error::Invalid { diagnostics: diags })
    }
}

/// Every port choice of every mate that does not fit: interfaces that
/// differ, or a twist no pair of keyways allows. A twist `given` by the
/// caller (an id's `@` list) is blamed on the id, not on the layout's file;
/// each problem is reported once, however many port pairs share it.
pub(super) fn mate_mismatches(
    elements: &[&Element],
    modules: &[&Module],
    twists: &[f64],
    given: bool,
) -> Vec<Diagnostic> {
    let mut diags: Vec<Diagnostic> = Vec::new();
    for k in 0..modules.len() - 1 {
        let (a, b) = (modules[k], modules[k + 1]);
        for pp in side_options(a, Side::Output) {
            for cp in side_options(b, Side::Input) {
                let message = if pp.interface != cp.interface {
                    format!(
                        "`{}` port `{}` ({}) does not fit `{}` port `{}` ({}); every port choice of a layout must fit",
                        a.name, pp.name, pp.interface, b.name, cp.name, cp.interface
                    )
                } else if !twist_allowed(pp, cp, twists[k]) {
                    let whose = if given {
                        format!("the id's twist {} ({} deg)", k + 1, twists[k].to_degrees())
                    } else {
                        format!("key twist {} deg", twists[k].to_degrees())
                    };
                    format!(
                        "{whose} between `{}` and `{}` matches no pair of keyways",
                        a.name, b.name
                    )
                } else {
                    continue;
                };
                let d = Diagnostic {
                    source: (!given || pp.interface != cp.interface)
                        .then(|| elements[k + 1].source.clone()),
                    problem: Problem::LayoutMismatch {
                        element: k + 1,
                        message,
                    },
                };
                if !diags.contains(&d) {
                    diags.push(d);
                }
            }
        }
    }
    diags
}
