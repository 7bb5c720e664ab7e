//! Named assemblies: on a layout by port kinds, or as a graph of mates.

use super::Ctx;
use crate::error::Problem;
use crate::model::{AssemblyDef, AssemblyForm, Instance, MateDef, PortChoice, PortKind};
use crate::raw;
use std::collections::BTreeMap;

impl Ctx<'_> {
    pub fn assembly(&mut self, name: &str, a: &raw::Assembly) -> Option<AssemblyDef> {
        let f = format!("assemblies.{name}");
        let form = match (&a.layout, &a.instances) {
            (Some(layout), None) => self.layout_form(&f, a, layout)?,
            (None, Some(instances)) => self.graph_form(&f, a, instances),
            _ => {
                self.err(&f, Problem::Structure { message: "an assembly gives either `layout` and `ports`, or `instances` and `mates`".into() });
                return None;
            }
        };
        Some(AssemblyDef {
            name: name.to_owned(),
            description: a.description.clone(),
            form,
            source: self.at(&f),
        })
    }

    /// An assembly `{f}` on `layout`: its port pairs, and its twists and
    /// ranges when given; `None` without ports.
    fn layout_form(&mut self, f: &str, a: &raw::Assembly, layout: &str) -> Option<AssemblyForm> {
        if a.mates.is_some() {
            self.err(&format!("{f}.mates"), Problem::Structure { message: "mates belong to graph-form assemblies (instances + mates), not to layout-form ones".into() });
        }
        let Some(ports) = &a.ports else {
            self.err(
                f,
                Problem::Parse {
                    message: "missing field `ports`".into(),
                },
            );
            return None;
        };
        let choices = self.port_choices(f, ports);
        let twists = a.twists_deg.as_ref().map(|t| {
            t.iter()
                .enumerate()
                .map(|(i, d)| self.twist(&format!("{f}.twists_deg[{i}]"), *d))
                .collect()
        });
        let ranges = a.ranges_deg.as_ref().map(|r| {
            // Against the ports as written, so a bad port entry
            // does not also make a count error here.
            if r.len() != ports.len() {
                self.err(
                    &format!("{f}.ranges_deg"),
                    Problem::Structure {
                        message: format!(
                            "{} ranges for {} joints: one per joint",
                            r.len(),
                            ports.len()
                        ),
                    },
                );
            }
            r.iter()
                .enumerate()
                .map(|(i, x)| self.angle_range(&format!("{f}.ranges_deg[{i}]"), *x))
                .collect()
        });
        Some(AssemblyForm::Layout {
            layout: layout.to_owned(),
            ports: choices,
            twists,
            ranges,
        })
    }

    /// Each joint's input/output port pair, `AA`, `AR`, `RA` or `RR`.
    fn port_choices(&mut self, f: &str, ports: &[String]) -> Vec<PortChoice> {
        let mut choices = Vec::with_capacity(ports.len());
        for (i, p) in ports.iter().enumerate() {
            let pf = format!("{f}.ports[{i}]");
            let mut cs = p.chars();
            let parsed = match (cs.next(), cs.next(), cs.next()) {
                (Some(a), Some(b), None) => PortKind::from_letter(a).zip(PortKind::from_letter(b)),
                _ => None,
            };
            match parsed {
                Some((input, output)) => choices.push(PortChoice {
                    input,
                    output,
                    source: self.at(&pf),
                }),
                None => self.err(
                    &pf,
                    Problem::InvalidValue {
                        value: p.clone(),
                        expected: "an input/output pair of port kinds: AA, AR, RA or RR",
                    },
                ),
            }
        }
        choices
    }

    /// An assembly `{f}` as a graph: its instances and mates.
    fn graph_form(
        &mut self,
        f: &str,
        a: &raw::Assembly,
        instances: &BTreeMap<String, String>,
    ) -> AssemblyForm {
        if a.ports.is_some() || a.twists_deg.is_some() || a.ranges_deg.is_some() {
            self.err(
                f,
                Problem::Structure {
                    message: "ports, twists_deg and ranges_deg belong to layout-form assemblies"
                        .into(),
                },
            );
        }
        let insts = instances
            .iter()
            .map(|(n, m)| Instance {
                name: n.clone(),
                module: m.clone(),
                source: self.at(&format!("{f}.instances.{n}")),
            })
            .collect();
        let mut mates = Vec::new();
        for (i, m) in a.mates.iter().flatten().enumerate() {
            let mf = format!("{f}.mates[{i}]");
            let parent = self.port_ref(&format!("{mf}.parent"), &m.parent);
            let child = self.port_ref(&format!("{mf}.child"), &m.child);
            let twist = self.twist(&format!("{mf}.twist_deg"), m.twist_deg);
            if let (Some(parent), Some(child)) = (parent, child) {
                mates.push(MateDef {
                    parent,
                    child,
                    twist,
                    source: self.at(&mf),
                });
            }
        }
        AssemblyForm::Graph {
            instances: insts,
            mates,
        }
    }

    fn port_ref(&mut self, field: &str, s: &str) -> Option<(String, String)> {
        match s.split_once('.') {
            Some((i, p)) if !i.is_empty() && !p.is_empty() => Some((i.to_owned(), p.to_owned())),
            _ => {
                self.err(
                    field,
                    Problem::InvalidValue {
                        value: s.into(),
                        expected: "INSTANCE.PORT",
                    },
                );
                None
            }
        }
    }
}
