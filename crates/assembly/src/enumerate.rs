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
use mrr_catalog::{Catalog, Element, Layout, Module, Port, PortKind, Role, SequenceRule, Side};
use std::ops::Range;

/// The most module sequences a rule may expand to before enumeration is
/// refused: each costs a few hundred bytes, and a million sequences of six
/// joints already hold 4e9 port assemblies.
pub const MAX_SEQUENCES: usize = 1_000_000;

/// All port assemblies of one layout: of its one module sequence, or, for
/// a layout with a [`SequenceRule`], of every sequence the rule allows, one
/// after another.
///
/// A rule's sequences come in the lexical order of (joint 1, what joins it
/// to the base, joint 2, what joins it to joint 1, ..., what joins the
/// tool), each choice numbered in catalog order: the rule's joints as
/// listed, a direct mate before the listed tubes. Assembly `index` is the
/// sequence's first index plus its port index, so ids and indices are as
/// stable as the catalog.
#[derive(Debug, Clone)]
pub struct Enumeration<'c> {
    layout: &'c Layout,
    seqs: Vec<Sequence<'c>>,
    /// First index of each sequence, then the count.
    starts: Vec<u64>,
}

/// One module sequence of a layout and its port choices.
#[derive(Debug, Clone)]
struct Sequence<'c> {
    /// Its part of an id: the modules between the flanges joined by `.`;
    /// empty for a fixed layout, whose ids need none.
    code: String,
    elements: Vec<&'c Element>,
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

impl<'c> Sequence<'c> {
    fn new(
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

fn too_many(layout: &str) -> Error {
    Error::BadId {
        id: layout.to_owned(),
        reason: "more port assemblies than fit in 64 bits".into(),
    }
}

impl<'c> Enumeration<'c> {
    /// The port assemblies of `layout` with its own twists.
    pub fn new(catalog: &'c Catalog, layout: &str) -> Result<Self, Error> {
        Self::with_twists(catalog, layout, None)
    }

    /// The port assemblies of `layout`, with `twists` (one per mate, rad)
    /// replacing the layout's where given. Checks that every port choice of
    /// every mate fits, so that every index is a valid assembly. A layout
    /// that chooses its modules takes twists only for one of its sequences
    /// ([`Enumeration::of_sequence`]).
    pub fn with_twists(
        catalog: &'c Catalog,
        layout: &str,
        twists: Option<&[f64]>,
    ) -> Result<Self, Error> {
        let l = find_layout(catalog, layout)?;
        match &l.rule {
            None => {
                let modules = layout_modules(catalog, l)?;
                let seq = fixed_sequence(l, modules, twists)?;
                Ok(Self::of(l, vec![seq]))
            }
            Some(_) if twists.is_some() => Err(Error::BadId {
                id: l.name.clone(),
                reason: format!(
                    "layout `{}` chooses its modules: twists go with one of its sequences (`{}/MODULES:PORTS@TWISTS`)",
                    l.name, l.name
                ),
            }),
            Some(rule) => Ok(Self::of(l, rule_sequences(catalog, l, rule, None, None)?)),
        }
    }

    /// The port assemblies of one module sequence of a layout that chooses
    /// its modules: `code` names the modules between the flanges, joined by
    /// `.` (`large.tube_lm.medium`), as in the sequence's ids.
    pub fn of_sequence(
        catalog: &'c Catalog,
        layout: &str,
        code: &str,
        twists: Option<&[f64]>,
    ) -> Result<Self, Error> {
        let l = find_layout(catalog, layout)?;
        let Some(rule) = &l.rule else {
            return Err(Error::BadId {
                id: format!("{layout}/{code}"),
                reason: format!("layout `{layout}` has a fixed sequence; its ids name no modules"),
            });
        };
        Ok(Self::of(
            l,
            rule_sequences(catalog, l, rule, Some(code), twists)?,
        ))
    }

    fn of(layout: &'c Layout, seqs: Vec<Sequence<'c>>) -> Self {
        let mut starts = Vec::with_capacity(seqs.len() + 1);
        let mut at = 0u64;
        for s in &seqs {
            starts.push(at);
            at += s.count;
        }
        starts.push(at);
        Enumeration {
            layout,
            seqs,
            starts,
        }
    }

    /// The layout.
    pub fn layout(&self) -> &'c Layout {
        self.layout
    }

    /// Number of port assemblies (4^n for the thesis's joints), over every
    /// module sequence.
    pub fn len(&self) -> u64 {
        self.starts[self.seqs.len()]
    }

    /// Whether there are none (never, for a valid layout).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of joints (the same in every sequence).
    pub fn joint_count(&self) -> usize {
        self.seqs[0].joints.len()
    }

    /// Number of module sequences: 1 for a fixed layout.
    pub fn sequences(&self) -> usize {
        self.seqs.len()
    }

    /// Sequence `s`'s part of an id (empty for a fixed layout).
    pub fn sequence_code(&self, s: usize) -> &str {
        &self.seqs[s].code
    }

    /// Sequence `s`'s modules, base flange first.
    pub fn sequence_modules(&self, s: usize) -> impl Iterator<Item = &'c Module> + '_ {
        self.seqs[s].modules.iter().copied()
    }

    /// Sequence `s`'s index range.
    pub fn sequence_range(&self, s: usize) -> Range<u64> {
        self.starts[s]..self.starts[s + 1]
    }

    /// The module sequence of assembly `index` and its per-joint `(input
    /// index, output index)`.
    pub fn locate(&self, index: u64) -> Result<(usize, Vec<(usize, usize)>), Error> {
        if index >= self.len() {
            return Err(Error::IndexOutOfRange {
                layout: self.layout.name.clone(),
                index,
                count: self.len(),
            });
        }
        let s = self.starts.partition_point(|&st| st <= index) - 1;
        let seq = &self.seqs[s];
        let mut rest = index - self.starts[s];
        let mut out = vec![(0, 0); seq.joints.len()];
        for (j, (ins, outs)) in seq.options.iter().enumerate().rev() {
            let r = (ins.len() * outs.len()) as u64;
            let c = (rest % r) as usize;
            rest /= r;
            out[j] = (c / outs.len(), c % outs.len());
        }
        Ok((s, out))
    }

    /// Per-joint `(input index, output index)` of assembly `index`.
    pub fn choices(&self, index: u64) -> Result<Vec<(usize, usize)>, Error> {
        Ok(self.locate(index)?.1)
    }

    /// The index of a choice vector of sequence `s`; `None` if a choice is
    /// out of range.
    pub fn index_of(&self, s: usize, choices: &[(usize, usize)]) -> Option<u64> {
        let seq = self.seqs.get(s)?;
        if choices.len() != seq.joints.len() {
            return None;
        }
        let mut index = 0u64;
        for ((i, o), (ins, outs)) in choices.iter().zip(&seq.options) {
            if *i >= ins.len() || *o >= outs.len() {
                return None;
            }
            index = index * (ins.len() * outs.len()) as u64 + (i * outs.len() + o) as u64;
        }
        Some(self.starts[s] + index)
    }

    /// Choices of sequence `s` from port kinds, `(input, output)` per joint.
    pub fn choices_of_kinds(
        &self,
        s: usize,
        kinds: &[(PortKind, PortKind)],
    ) -> Result<Vec<(usize, usize)>, String> {
        let seq = &self.seqs[s];
        if kinds.len() != seq.joints.len() {
            return Err(format!(
                "{} port choices given, layout `{}` has {} joints",
                kinds.len(),
                self.layout.name,
                seq.joints.len()
            ));
        }
        kinds
            .iter()
            .zip(&seq.options)
            .enumerate()
            .map(|(j, ((ki, ko), (ins, outs)))| {
                let i = ins.iter().position(|p| p.kind == *ki);
                let o = outs.iter().position(|p| p.kind == *ko);
                i.zip(o).ok_or_else(|| {
                    format!(
                        "joint {} (`{}`) has no {} input and {} output",
                        j + 1,
                        seq.modules[seq.joints[j]].name,
                        ki.letter(),
                        ko.letter()
                    )
                })
            })
            .collect()
    }

    /// The readable id of assembly `index`: `LAYOUT:XY-XY-...`, one input and
    /// output kind letter (A axial, R radial) per joint, and `@t1,t2,...`
    /// (twists in degrees) where the twists are not the layout's own. A
    /// layout that chooses its modules names them: `LAYOUT/MODULES:XY-...`,
    /// the modules between the flanges joined by `.`.
    pub fn id(&self, index: u64) -> Result<String, Error> {
        let (s, choices) = self.locate(index)?;
        Ok(self.id_of(s, &choices))
    }

    fn id_of(&self, s: usize, choices: &[(usize, usize)]) -> String {
        self.id_with(s, choices, &self.seqs[s].twists)
    }

    fn id_with(&self, s: usize, choices: &[(usize, usize)], twists: &[f64]) -> String {
        let seq = &self.seqs[s];
        let mut id = if seq.code.is_empty() {
            format!("{}:", self.layout.name)
        } else {
            format!("{}/{}:", self.layout.name, seq.code)
        };
        for (j, (i, o)) in choices.iter().enumerate() {
            if j > 0 {
                id.push('-');
            }
            id.push(seq.options[j].0[*i].kind.letter());
            id.push(seq.options[j].1[*o].kind.letter());
        }
        let differs = seq.elements[1..]
            .iter()
            .zip(twists)
            .any(|(a, b)| (a.twist - b).abs() > 1e-12);
        if differs {
            let t: Vec<String> = twists
                .iter()
                .map(|t| format!("{}", t.to_degrees().round() as i64))
                .collect();
            id.push('@');
            id.push_str(&t.join(","));
        }
        id
    }

    /// Port assembly `index`.
    pub fn get(&self, index: u64) -> Result<Assembly<'c>, Error> {
        let (s, choices) = self.locate(index)?;
        self.build(s, &choices, None)
    }

    /// The assembly of sequence `s` with the given choices, named `name` if
    /// it is a named assembly.
    pub fn build(
        &self,
        s: usize,
        choices: &[(usize, usize)],
        name: Option<String>,
    ) -> Result<Assembly<'c>, Error> {
        self.build_with(s, choices, name, &self.seqs[s].twists)
    }

    /// The key twists of assembly `index`'s mates, rad.
    pub fn twists(&self, index: u64) -> Result<&[f64], Error> {
        let (s, _) = self.locate(index)?;
        Ok(&self.seqs[s].twists)
    }

    /// The key twists each mate of assembly `index` allows, rad: the
    /// quarter turns (0, 90, 180, 270 deg) at which a keyway of the parent's
    /// port meets one of the child's, for the ports the assembly uses.
    pub fn twist_options(&self, index: u64) -> Result<Vec<Vec<f64>>, Error> {
        let (s, choices) = self.locate(index)?;
        let seq = &self.seqs[s];
        let (ins, outs) = self.ports_of(s, &choices);
        Ok((0..seq.modules.len() - 1)
            .map(|k| {
                (0..4)
                    .map(|t| f64::from(t) * std::f64::consts::FRAC_PI_2)
                    .filter(|&t| match (outs[k], ins[k + 1]) {
                        (Some(pp), Some(cp)) => twist_allowed(pp, cp, t),
                        _ => false,
                    })
                    .collect()
            })
            .collect())
    }

    /// Assembly `index` with `twists` (one per mate, rad) in place of its
    /// own: the same modules and port choices, another mounting at the
    /// mates; its id carries the twists after `@`.
    pub fn get_with_twists(&self, index: u64, twists: &[f64]) -> Result<Assembly<'c>, Error> {
        let (s, choices) = self.locate(index)?;
        let mates = self.seqs[s].twists.len();
        if twists.len() != mates {
            return Err(Error::BadId {
                id: self.id_of(s, &choices),
                reason: format!(
                    "{} twists given, the assembly has {mates} mates",
                    twists.len()
                ),
            });
        }
        self.build_with(s, &choices, None, twists)
    }

    /// The (input, output) port of every element of sequence `s` with
    /// `choices`: a joint's chosen ones, another module's fixed ones.
    fn ports_of(&self, s: usize, choices: &[(usize, usize)]) -> Ports<'c> {
        let seq = &self.seqs[s];
        let mut in_port: Vec<Option<&Port>> = seq
            .modules
            .iter()
            .map(|m| fixed_port(m, Side::Input))
            .collect();
        let mut out_port: Vec<Option<&Port>> = seq
            .modules
            .iter()
            .map(|m| fixed_port(m, Side::Output))
            .collect();
        for (j, &e) in seq.joints.iter().enumerate() {
            let (i, o) = choices[j];
            in_port[e] = Some(seq.options[j].0[i]);
            out_port[e] = Some(seq.options[j].1[o]);
        }
        (in_port, out_port)
    }

    fn build_with(
        &self,
        s: usize,
        choices: &[(usize, usize)],
        name: Option<String>,
        twists: &[f64],
    ) -> Result<Assembly<'c>, Error> {
        let id = self.id_with(s, choices, twists);
        let seq = &self.seqs[s];
        let n = seq.modules.len();
        let mut names = Vec::with_capacity(n);
        let (mut nj, mut nl) = (0, 0);
        for m in &seq.modules {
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
        let (in_port, out_port) = self.ports_of(s, choices);
        let drafts = (0..n)
            .map(|k| Draft {
                name: names[k].clone(),
                module: Some(seq.modules[k]),
                source: Some(&seq.elements[k].source),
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
                twist: twists[k],
                source: Some(&seq.elements[k + 1].source),
            })
            .collect();
        Assembly::build(id, name, drafts, mates)
    }

    /// All port assemblies, lazily, in index order.
    pub fn iter(&self) -> impl Iterator<Item = Result<Assembly<'c>, Error>> + '_ {
        self.range(0..self.len())
    }

    /// The port assemblies of an index range, lazily (clamped to the count),
    /// so that a range can be processed on its own.
    pub fn range(&self, r: Range<u64>) -> impl Iterator<Item = Result<Assembly<'c>, Error>> + '_ {
        (r.start.min(self.len())..r.end.min(self.len())).map(move |i| self.get(i))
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

fn find_layout<'c>(catalog: &'c Catalog, layout: &str) -> Result<&'c Layout, Error> {
    catalog
        .layouts
        .get(layout)
        .ok_or_else(|| Error::UnknownLayout {
            name: layout.to_owned(),
        })
}

/// The one sequence of a fixed layout, with `twists` (from an id) in place
/// of its own where given.
fn fixed_sequence<'c>(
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
fn given_twists(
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

/// Whether every port `a` offers on its output fits every port `b` offers
/// on its input at twist 0: the same interface and a pair of keyways.
fn mate_fits(a: &Module, b: &Module) -> bool {
    side_options(a, Side::Output).iter().all(|pp| {
        side_options(b, Side::Input)
            .iter()
            .all(|cp| pp.interface == cp.interface && twist_allowed(pp, cp, 0.0))
    })
}

/// The input and the output port of each element of a sequence (`None`
/// for a flange's missing side).
type Ports<'c> = (Vec<Option<&'c Port>>, Vec<Option<&'c Port>>);

/// A module of a sequence and the element that names it.
type Part<'c> = (&'c Module, &'c Element);

/// Every sequence `rule` allows (only the one named `only`, when given),
/// in the order [`Enumeration`] states; a rule that allows none, or more
/// than [`MAX_SEQUENCES`], is an error.
fn rule_sequences<'c>(
    catalog: &'c Catalog,
    layout: &'c Layout,
    rule: &'c SequenceRule,
    only: Option<&str>,
    twists: Option<&[f64]>,
) -> Result<Vec<Sequence<'c>>, Error> {
    let module = |e: &'c Element| -> Result<Part<'c>, Error> {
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
    let joints = rule
        .joints
        .iter()
        .map(module)
        .collect::<Result<Vec<_>, _>>()?;
    let tubes = rule
        .tubes
        .iter()
        .map(module)
        .collect::<Result<Vec<_>, _>>()?;
    // What may join `a` to `b`: nothing (a direct mate), then each tube.
    let links = |a: &Module, b: &Module| -> Vec<Option<Part<'c>>> {
        let direct = mate_fits(a, b).then_some(None);
        direct
            .into_iter()
            .chain(
                tubes
                    .iter()
                    .filter(|(t, _)| mate_fits(a, t) && mate_fits(t, b))
                    .map(|&t| Some(t)),
            )
            .collect()
    };
    // Depth-first, in the stated order; `path` holds (module, element).
    let mut found: Vec<Vec<Part<'c>>> = Vec::new();
    let mut too_many_seqs = false;
    fn walk<'c>(
        path: &mut Vec<Part<'c>>,
        left: usize,
        ctx: &Walk<'_, 'c>,
        found: &mut Vec<Vec<Part<'c>>>,
        overflow: &mut bool,
    ) {
        if *overflow {
            return;
        }
        let last = path.last().expect("the base is first").0;
        let next: &[Part<'c>] = if left == 0 {
            std::slice::from_ref(ctx.tool)
        } else {
            ctx.joints
        };
        for &(m, e) in next {
            for link in (ctx.links)(last, m) {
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
                    walk(path, left - 1, ctx, found, overflow);
                }
                path.truncate(mark);
            }
        }
    }
    struct Walk<'a, 'c> {
        joints: &'a [Part<'c>],
        tool: &'a Part<'c>,
        links: &'a dyn Fn(&Module, &Module) -> Vec<Option<Part<'c>>>,
    }
    let ctx = Walk {
        joints: &joints,
        tool: &tool,
        links: &links,
    };
    walk(
        &mut vec![base],
        rule.count,
        &ctx,
        &mut found,
        &mut too_many_seqs,
    );
    if too_many_seqs {
        return Err(Error::BadId {
            id: layout.name.clone(),
            reason: format!(
                "its rule allows more than {MAX_SEQUENCES} module sequences; choose fewer joints or fewer modules"
            ),
        });
    }
    let code_of = |path: &[(&Module, &Element)]| -> String {
        let names: Vec<&str> = path[1..path.len() - 1]
            .iter()
            .map(|(m, _)| m.name.as_str())
            .collect();
        names.join(".")
    };
    if let Some(code) = only {
        found.retain(|p| code_of(p) == code);
        if found.is_empty() {
            return Err(Error::BadId {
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
            });
        }
    }
    if found.is_empty() {
        return Err(Error::Invalid {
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
        });
    }
    found
        .into_iter()
        .map(|path| {
            let elements: Vec<&'c Element> = path.iter().map(|(_, e)| *e).collect();
            let modules = path.iter().map(|(m, _)| *m).collect();
            let (twists, given) = given_twists(&layout.name, &elements, twists)?;
            if given {
                let modules: Vec<&Module> = path.iter().map(|(m, _)| *m).collect();
                let diags = mate_mismatches(&elements, &modules, &twists, true);
                if !diags.is_empty() {
                    return Err(Error::Invalid { diagnostics: diags });
                }
            }
            Sequence::new(code_of(&path), elements, modules, twists, &layout.name)
        })
        .collect()
}

fn names(list: &[Element]) -> String {
    let v: Vec<String> = list.iter().map(|e| format!("`{}`", e.module)).collect();
    v.join(", ")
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
