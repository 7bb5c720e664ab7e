//! Layouts: a fixed sequence of modules, or a rule that chooses joints.

use super::Ctx;
use crate::error::Problem;
use crate::model::{Element, Layout, SequenceRule};
use crate::raw;

impl Ctx<'_> {
    pub fn layout(&mut self, name: &str, l: &raw::Layout) -> Layout {
        let f = format!("layouts.{name}");
        let rule = self.sequence_rule(&f, l);
        if l.sequence.is_empty() && rule.is_none() && l.joints.is_none() {
            self.err(&format!("{f}.sequence"), Problem::EmptyLayout);
        }
        let elements = l
            .sequence
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let ef = format!("{f}.sequence[{i}]");
                let twist = self.twist(&format!("{ef}.twist_deg"), e.twist_deg);
                Element {
                    module: e.module.clone(),
                    twist,
                    source: self.at(&format!("{ef}.module")),
                }
            })
            .collect();
        Layout {
            name: name.to_owned(),
            description: l.description.clone(),
            elements,
            rule,
            source: self.at(&f),
        }
    }

    /// The sequence rule of a layout that gives `joints` (with `base`,
    /// `tool` and optional `tubes`), every missing or misplaced field
    /// reported; `None` for a fixed sequence.
    fn sequence_rule(&mut self, f: &str, l: &raw::Layout) -> Option<SequenceRule> {
        /// The most joints a rule may choose: 3 sizes give 3^12 x 4^12
        /// (8.9e12) assemblies, past any run, still well inside 64 bits.
        const MAX_JOINTS: usize = 12;
        let rule_fields =
            l.joints.is_some() || l.base.is_some() || l.tool.is_some() || !l.tubes.is_empty();
        if !rule_fields {
            return None;
        }
        if !l.sequence.is_empty() {
            self.err(
                &format!("{f}.sequence"),
                Problem::Structure {
                    message: "a layout gives either a fixed `sequence`, or `base`, `joints` (count and from), `tubes` and `tool`, not both".into(),
                },
            );
            return None;
        }
        let mut missing = |name: &str| {
            self.err(
                f,
                Problem::Parse {
                    message: format!("missing field `{name}` (a layout that chooses its joints names its base flange, joints and tool flange)"),
                },
            )
        };
        let (Some(base), Some(joints), Some(tool)) = (&l.base, &l.joints, &l.tool) else {
            for (given, name) in [
                (l.base.is_some(), "base"),
                (l.joints.is_some(), "joints"),
                (l.tool.is_some(), "tool"),
            ] {
                if !given {
                    missing(name);
                }
            }
            return None;
        };
        if joints.count == 0 || joints.count > MAX_JOINTS {
            self.err(
                &format!("{f}.joints.count"),
                Problem::Structure {
                    message: format!("{}: a rule chooses 1 to {MAX_JOINTS} joints", joints.count),
                },
            );
        }
        if joints.from.is_empty() {
            self.err(
                &format!("{f}.joints.from"),
                Problem::Structure {
                    message: "names no joint module to choose from".into(),
                },
            );
        }
        let element = |c: &Self, module: &str, field: String| Element {
            module: module.to_owned(),
            twist: 0.0,
            source: c.at(&field),
        };
        let list = |c: &Self, names: &[String], field: &str| -> Vec<Element> {
            names
                .iter()
                .enumerate()
                .map(|(i, m)| element(c, m, format!("{f}.{field}[{i}]")))
                .collect()
        };
        Some(SequenceRule {
            base: element(self, base, format!("{f}.base")),
            count: joints.count,
            joints: list(self, &joints.from, "joints.from"),
            tubes: list(self, &l.tubes, "tubes"),
            tool: element(self, tool, format!("{f}.tool")),
            source: self.at(&format!("{f}.joints")),
        })
    }
}
