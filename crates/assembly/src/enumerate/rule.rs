//! The module sequences a layout's rule allows: `count` joints from a
//! list, each joined to the one before directly or by one of the listed
//! tubes, between a base and a tool flange.

use super::MAX_SEQUENCES;
use super::sequence::{Sequence, given_twists, mate_mismatches, side_options};
use crate::error::{Diagnostic, Error, Problem};
use crate::graph::twist_allowed;
use mrr_catalog::{Catalog, Element, Layout, Module, SequenceRule, Side};

/// A module of a sequence and the element that names it.
type Placed<'c> = (&'c Module, &'c Element);

/// Whether every port `a` offers on its output fits every port `b` offers
/// on its input at twist 0: the same interface and a pair of keyways.
fn mate_fits(a: &Module, b: &Module) -> bool {
    side_options(a, Side::Output).iter().all(|pp| {
        side_options(b, Side::Input)
            .iter()
            .all(|cp| pp.interface == cp.interface && twist_allowed(pp, cp, 0.0))
    })
}

/// The modules a rule names, each with its element.
struct Parts<'c> {
    base: Placed<'c>,
    tool: Placed<'c>,
    joints: Vec<Placed<'c>>,
    tubes: Vec<Placed<'c>>,
}

impl<'c> Parts<'c> {
    /// The rule's modules, looked up in `catalog`; the first unknown one is
    /// an error.
    fn of(catalog: &'c Catalog, rule: &'c SequenceRule) -> Result<Self, Error> {
        let module = |e: &'c Element| -> Result<Placed<'c>, Error> {
            catalog
                .module(&e.module)
                .map(|m| (m, e))
                .ok_or_else(|| Error::Invalid {
                    diagnostics: vec![Diagnostic {
                        source: Some(e.source.clone()),
                        problem: Problem::UnknownModule {
                            instance: e.module.clone(),
                            module: e.module.clone(),
                        },
                    }],
                })
        };
        let base = module(&rule.base)?;
        let tool = module(&rule.tool)?;
        let joints = rule.joints.iter().map(module).collect::<Result<_, _>>()?;
        let tubes = rule.tubes.iter().map(module).collect::<Result<_, _>>()?;
        Ok(Parts {
            base,
            tool,
            joints,
            tubes,
        })
    }

    /// What may join `a` to `b`: nothing (a direct mate), then each tube.
    fn links(&self, a: &Module, b: &Module) -> Vec<Option<Placed<'c>>> {
        let direct = mate_fits(a, b).then_some(None);
        direct
            .into_iter()
            .chain(
                self.tubes
                    .iter()
                    .filter(|(t, _)| mate_fits(a, t) && mate_fits(t, b))
                    .map(|&t| Some(t)),
            )
            .collect()
    }

    /// Every path from the base through `count` joints to the tool, depth
    /// first in the stated order; `None` past [`MAX_SEQUENCES`].
    fn paths(&self, count: usize) -> Option<Vec<Vec<Placed<'c>>>> {
        let mut found = Vec::new();
        let mut overflow = false;
        self.walk(&mut vec![self.base], count, &mut found, &mut overflow);
        (!overflow).then_some(found)
    }

    /// Extend `path` (module, element) by `left` more joints and the tool,
    /// each way the links allow, into `found`.
    fn walk(
        &self,
        path: &mut Vec<Placed<'c>>,
        left: usize,
        found: &mut Vec<Vec<Placed<'c>>>,
        overflow: &mut bool,
    ) {
        if *overflow {
            return;
        }
        let last = path.last().expect("the base is first").0;
        let next: &[Placed<'c>] = if left == 0 {
            std::slice::from_ref(&self.tool)
        } else {
            &self.joints
        };
        for &(m, e) in next {
            for link in self.links(last, m) {
                let mark = path.len();
                path.extend(link);
                path.push((m, e));
                if left == 0 {
                    if found.len() == MAX_SEQUENCES {
                        *overflow = true;
                        return;
                    }
                    found.push(path.clone());
                } else {
                    self.walk(path, left - 1, found, overflow);
                }
                path.truncate(mark);
            }
        }
    }
}

/// A sequence's part of an id: the modules between the flanges, joined by
/// `.`.
fn code_of(path: &[Placed<'_>]) -> String {
    let names: Vec<&str> = path[1..path.len() - 1]
        .iter()
        .map(|(m, _)| m.name.as_str())
        .collect();
    names.join(".")
}

fn names(list: &[Element]) -> String {
    let v: Vec<String> = list.iter().map(|e| format!("`{}`", e.module)).collect();
    v.join(", ")
}

/// Every sequence `rule` allows (only the one named `only`, when given),
/// in the order [`super::Enumeration`] states; a rule that allows none, or
/// more than [`MAX_SEQUENCES`], is an error.
pub(super) fn rule_sequences<'c>(
    catalog: &'c Catalog,
    layout: &'c Layout,
    rule: &'c SequenceRule,
    only: Option<&str>,
    twists: Option<&[f64]>,
) -> Result<Vec<Sequence<'c>>, Error> {
    let Some(mut found) = Parts::of(catalog, rule)?.paths(rule.count) else {
        return Err(Error::BadId {
            id: layout.name.clone(),
            reason: format!(
                "its rule allows more than {MAX_SEQUENCES} module sequences; choose fewer joints or fewer modules"
            ),
        });
    };
    if let Some(code) = only {
        found.retain(|p| code_of(p) == code);
        if found.is_empty() {
            return Err(not_a_sequence(layout, rule, code));
        }
    }
    if found.is_empty() {
        return Err(no_sequence_fits(rule));
    }
    found
        .into_iter()
        .map(|path| sequence(layout, &path, twists))
        .collect()
}

/// The sequence of `path`, with `twists` (from an id) in place of its
/// elements' own where given, and then checked.
fn sequence<'c>(
    layout: &Layout,
    path: &[Placed<'c>],
    twists: Option<&[f64]>,
) -> Result<Sequence<'c>, Error> {
    let elements: Vec<&'c Element> = path.iter().map(|(_, e)| *e).collect();
    let modules: Vec<&'c Module> = path.iter().map(|(m, _)| *m).collect();
    let (twists, given) = given_twists(&layout.name, &elements, twists)?;
    if given {
        let diags = mate_mismatches(&elements, &modules, &twists, true);
        if !diags.is_empty() {
            return Err(Error::Invalid { diagnostics: diags });
        }
    }
    Sequence::new(code_of(path), elements, modules, twists, &layout.name)
}

/// An id's module sequence `code` that the rule does not allow.
fn not_a_sequence(layout: &Layout, rule: &SequenceRule, code: &str) -> Error {
    Error::BadId {
        id: format!("{}/{code}", layout.name),
        reason: format!(
            "`{code}` is not a module sequence of layout `{}`: {} joints from {}, joined directly or by {}, between `{}` and `{}`",
            layout.name,
            rule.count,
            names(&rule.joints),
            if rule.tubes.is_empty() {
                "no tube".to_owned()
            } else {
                names(&rule.tubes)
            },
            rule.base.module,
            rule.tool.module
        ),
    }
}

/// A rule whose joints, tubes and flanges join in no sequence.
fn no_sequence_fits(rule: &SequenceRule) -> Error {
    Error::Invalid {
        diagnostics: vec![Diagnostic {
            source: Some(rule.source.clone()),
            problem: Problem::LayoutMismatch {
                element: 0,
                message: format!(
                    "no sequence of {} joints from {} fits between `{}` and `{}`: no interface chain joins them with the tubes listed",
                    rule.count,
                    names(&rule.joints),
                    rule.base.module,
                    rule.tool.module
                ),
            },
        }],
    }
}
