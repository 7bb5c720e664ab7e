//! Port assemblies of a layout: a bijection between a mixed-radix index and
//! the port choices of every joint, a lazy iterator over them, and their ids.
//!
//! Joint `j` offers `r_j = inputs_j x outputs_j` choices (4 for the thesis's
//! joints, 2 for the ESI cubes); choice `c_j = input_index * outputs_j +
//! output_index`, in catalog port order. The index of an assembly is
//! `sum_j c_j prod_{k > j} r_k`: the first joint is the most significant
//! digit, so index order is the lexical order of ids.

use crate::error::Error;
use crate::graph::{Assembly, Draft, DraftMate, twist_allowed};
use mrr_catalog::{Catalog, Layout, Module, Port, PortKind, Role, Side};
use std::ops::Range;

mod rule;
mod sequence;

use rule::rule_sequences;
use sequence::{Sequence, fixed_port, fixed_sequence, layout_modules};

/// The most module sequences a rule may expand to before enumeration is
/// refused: each costs a few hundred bytes, and a million sequences of six
/// joints already hold 4e9 port assemblies.
pub const MAX_SEQUENCES: usize = 1_000_000;

/// All port assemblies of one layout: of its one module sequence, or, for
/// a layout with a [`mrr_catalog::SequenceRule`], of every sequence the
/// rule allows, one after another.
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

fn find_layout<'c>(catalog: &'c Catalog, layout: &str) -> Result<&'c Layout, Error> {
    catalog
        .layouts
        .get(layout)
        .ok_or_else(|| Error::UnknownLayout {
            name: layout.to_owned(),
        })
}

/// The input and the output port of each element of a sequence (`None`
/// for a flange's missing side).
type Ports<'c> = (Vec<Option<&'c Port>>, Vec<Option<&'c Port>>);
