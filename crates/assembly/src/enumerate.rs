//! Port assemblies of a layout: a bijection between a mixed-radix index and
//! the port choices of every joint, a lazy iterator over them, and their ids.
//!
//! Joint `j` offers `r_j = inputs_j x outputs_j` choices (4 for the thesis's
//! joints, 2 for the ESI cubes); choice `c_j = input_index * outputs_j +
//! output_index`, in catalog port order. The index of an assembly is
//! `sum_j c_j prod_{k > j} r_k`: the first joint is the most significant
//! digit, so index order is the lexical order of ids.

use crate::error::{Diagnostic, Error, Problem};
use crate::graph::{Assembly, Draft, DraftMate, twist_allowed};
use mrr_catalog::{Catalog, Layout, Module, Port, PortKind, Role, Side};
use std::ops::Range;

/// All port assemblies of one layout.
#[derive(Debug, Clone)]
pub struct Enumeration<'c> {
    layout: &'c Layout,
    modules: Vec<&'c Module>,
    /// Element index of each joint.
    joints: Vec<usize>,
    /// Per joint: (input ports, output ports), in catalog order.
    options: Vec<(Vec<&'c Port>, Vec<&'c Port>)>,
    /// Key twist of each mate `k` (element k to k + 1), rad.
    twists: Vec<f64>,
    count: u64,
}

fn fixed_port(m: &Module, side: Side) -> Option<&Port> {
    m.ports_on(side).next()
}

impl<'c> Enumeration<'c> {
    /// The port assemblies of `layout` with its own twists.
    pub fn new(catalog: &'c Catalog, layout: &str) -> Result<Self, Error> {
        Self::with_twists(catalog, layout, None)
    }

    /// The port assemblies of `layout`, with `twists` (one per mate, rad)
    /// replacing the layout's where given. Checks that every port choice of
    /// every mate fits, so that every index is a valid assembly.
    pub fn with_twists(
        catalog: &'c Catalog,
        layout: &str,
        twists: Option<&[f64]>,
    ) -> Result<Self, Error> {
        let layout = catalog
            .layouts
            .get(layout)
            .ok_or_else(|| Error::UnknownLayout {
                name: layout.to_owned(),
            })?;
        let modules = layout_modules(catalog, layout)?;
        let mates = modules.len() - 1;
        let given = twists.is_some();
        let twists: Vec<f64> = match twists {
            Some(t) if t.len() == mates => t.to_vec(),
            Some(t) => {
                return Err(Error::BadId {
                    id: layout.name.clone(),
                    reason: format!("{} twists given, the layout has {mates} mates", t.len()),
                });
            }
            None => layout.elements[1..].iter().map(|e| e.twist).collect(),
        };
        let diags = mate_mismatches(layout, &modules, &twists, given);
        if !diags.is_empty() {
            return Err(Error::Invalid { diagnostics: diags });
        }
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
            .ok_or_else(|| Error::BadId {
                id: layout.name.clone(),
                reason: "more port assemblies than fit in 64 bits".into(),
            })?;
        Ok(Enumeration {
            layout,
            modules,
            joints,
            options,
            twists,
            count,
        })
    }

    /// The layout.
    pub fn layout(&self) -> &'c Layout {
        self.layout
    }

    /// Number of port assemblies (4^n for the thesis's joints).
    pub fn len(&self) -> u64 {
        self.count
    }

    /// Whether there are none (never, for a valid layout).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Number of joints.
    pub fn joint_count(&self) -> usize {
        self.joints.len()
    }

    /// Per-joint `(input index, output index)` of assembly `index`.
    pub fn choices(&self, index: u64) -> Result<Vec<(usize, usize)>, Error> {
        if index >= self.count {
            return Err(Error::IndexOutOfRange {
                layout: self.layout.name.clone(),
                index,
                count: self.count,
            });
        }
        let mut rest = index;
        let mut out = vec![(0, 0); self.joints.len()];
        for (j, (ins, outs)) in self.options.iter().enumerate().rev() {
            let r = (ins.len() * outs.len()) as u64;
            let c = (rest % r) as usize;
            rest /= r;
            out[j] = (c / outs.len(), c % outs.len());
        }
        Ok(out)
    }

    /// The index of a choice vector; `None` if a choice is out of range.
    pub fn index_of(&self, choices: &[(usize, usize)]) -> Option<u64> {
        if choices.len() != self.joints.len() {
            return None;
        }
        let mut index = 0u64;
        for ((i, o), (ins, outs)) in choices.iter().zip(&self.options) {
            if *i >= ins.len() || *o >= outs.len() {
                return None;
            }
            index = index * (ins.len() * outs.len()) as u64 + (i * outs.len() + o) as u64;
        }
        Some(index)
    }

    /// Choices from port kinds, `(input, output)` per joint.
    pub fn choices_of_kinds(
        &self,
        kinds: &[(PortKind, PortKind)],
    ) -> Result<Vec<(usize, usize)>, String> {
        if kinds.len() != self.joints.len() {
            return Err(format!(
                "{} port choices given, layout `{}` has {} joints",
                kinds.len(),
                self.layout.name,
                self.joints.len()
            ));
        }
        kinds
            .iter()
            .zip(&self.options)
            .enumerate()
            .map(|(j, ((ki, ko), (ins, outs)))| {
                let i = ins.iter().position(|p| p.kind == *ki);
                let o = outs.iter().position(|p| p.kind == *ko);
                i.zip(o).ok_or_else(|| {
                    format!(
                        "joint {} (`{}`) has no {} input and {} output",
                        j + 1,
                        self.modules[self.joints[j]].name,
                        ki.letter(),
                        ko.letter()
                    )
                })
            })
            .collect()
    }

    /// The readable id of assembly `index`: `LAYOUT:XY-XY-...`, one input and
    /// output kind letter (A axial, R radial) per joint, and `@t1,t2,...`
    /// (twists in degrees) where the twists are not the layout's own.
    pub fn id(&self, index: u64) -> Result<String, Error> {
        let choices = self.choices(index)?;
        Ok(self.id_of(&choices))
    }

    fn id_of(&self, choices: &[(usize, usize)]) -> String {
        let mut s = format!("{}:", self.layout.name);
        for (j, (i, o)) in choices.iter().enumerate() {
            if j > 0 {
                s.push('-');
            }
            s.push(self.options[j].0[*i].kind.letter());
            s.push(self.options[j].1[*o].kind.letter());
        }
        let own: Vec<f64> = self.layout.elements[1..].iter().map(|e| e.twist).collect();
        let differs = own
            .iter()
            .zip(&self.twists)
            .any(|(a, b)| (a - b).abs() > 1e-12);
        if differs {
            let t: Vec<String> = self
                .twists
                .iter()
                .map(|t| format!("{}", t.to_degrees().round() as i64))
                .collect();
            s.push('@');
            s.push_str(&t.join(","));
        }
        s
    }

    /// Port assembly `index`.
    pub fn get(&self, index: u64) -> Result<Assembly<'c>, Error> {
        let choices = self.choices(index)?;
        self.build(&choices, None)
    }

    /// The assembly of the given choices, named `name` if it is a named assembly.
    pub fn build(
        &self,
        choices: &[(usize, usize)],
        name: Option<String>,
    ) -> Result<Assembly<'c>, Error> {
        let id = self.id_of(choices);
        let n = self.modules.len();
        let mut names = Vec::with_capacity(n);
        let (mut nj, mut nl) = (0, 0);
        for m in &self.modules {
            names.push(match m.role {
                Role::Base => "base".to_owned(),
                Role::Tool => "tool".to_owned(),
                Role::Joint => {
                    nj += 1;
                    format!("j{nj}")
                }
                Role::Tube => {
                    nl += 1;
                    format!("l{nl}")
                }
            });
        }
        let mut out_port: Vec<Option<&Port>> = self
            .modules
            .iter()
            .map(|m| fixed_port(m, Side::Output))
            .collect();
        let mut in_port: Vec<Option<&Port>> = self
            .modules
            .iter()
            .map(|m| fixed_port(m, Side::Input))
            .collect();
        for (j, &e) in self.joints.iter().enumerate() {
            let (i, o) = choices[j];
            in_port[e] = Some(self.options[j].0[i]);
            out_port[e] = Some(self.options[j].1[o]);
        }
        let drafts = (0..n)
            .map(|k| Draft {
                name: names[k].clone(),
                module: Some(self.modules[k]),
                source: Some(&self.layout.elements[k].source),
            })
            .collect();
        let mates = (0..n - 1)
            .map(|k| DraftMate {
                parent: (
                    names[k].clone(),
                    out_port[k].map(|p| p.name.clone()).unwrap_or_default(),
                ),
                child: (
                    names[k + 1].clone(),
                    in_port[k + 1].map(|p| p.name.clone()).unwrap_or_default(),
                ),
                twist: self.twists[k],
                source: Some(&self.layout.elements[k + 1].source),
            })
            .collect();
        Assembly::build(id, name, drafts, mates)
    }

    /// All port assemblies, lazily, in index order.
    pub fn iter(&self) -> impl Iterator<Item = Result<Assembly<'c>, Error>> + '_ {
        self.range(0..self.count)
    }

    /// The port assemblies of an index range, lazily (clamped to the count),
    /// so that a range can be processed on its own.
    pub fn range(&self, r: Range<u64>) -> impl Iterator<Item = Result<Assembly<'c>, Error>> + '_ {
        (r.start.min(self.count)..r.end.min(self.count)).map(move |i| self.get(i))
    }
}

/// The ports a module offers on `side`: every one of a joint's, the one
/// fixed port of a tube or flange.
fn side_options(m: &Module, side: Side) -> Vec<&Port> {
    if m.role == Role::Joint {
        m.ports_on(side).collect()
    } else {
        fixed_port(m, side).into_iter().collect()
    }
}

/// A layout's modules, every unknown one and an empty layout reported.
fn layout_modules<'c>(catalog: &'c Catalog, layout: &'c Layout) -> Result<Vec<&'c Module>, Error> {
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
fn mate_mismatches(
    layout: &Layout,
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
                        .then(|| layout.elements[k + 1].source.clone()),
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
