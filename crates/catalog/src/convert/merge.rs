//! One file's entries into the catalog, each name once.

use super::Ctx;
use crate::error::Problem;
use crate::model::{Catalog, Interface};
use crate::raw;
use std::collections::BTreeMap;

impl Ctx<'_> {
    /// Every entry of file `f` converted into `cat`; a name given twice is
    /// reported at the second.
    pub(crate) fn merge(&mut self, cat: &mut Catalog, f: &raw::File) {
        for (name, i) in &f.interfaces {
            let field = format!("interfaces.{name}");
            let v = Interface {
                name: name.clone(),
                description: i.description.clone(),
                source: self.at(&field),
            };
            let map = &mut cat.interfaces;
            self.insert(map, "interface", &field, name, v, |e| e.source.to_string());
        }
        for (name, j) in &f.joints {
            let m = self.joint(name, j);
            let field = format!("joints.{name}");
            self.insert(&mut cat.modules, "module", &field, name, m, |e| {
                e.source.to_string()
            });
        }
        for (name, l) in &f.links {
            let m = self.link(name, l);
            let field = format!("links.{name}");
            self.insert(&mut cat.modules, "module", &field, name, m, |e| {
                e.source.to_string()
            });
        }
        for (name, l) in &f.layouts {
            let v = self.layout(name, l);
            let field = format!("layouts.{name}");
            self.insert(&mut cat.layouts, "layout", &field, name, v, |e| {
                e.source.to_string()
            });
        }
        self.merge_assemblies(cat, f);
        for (name, t) in &f.tasks {
            let v = self.task(name, t);
            let field = format!("tasks.{name}");
            let first = |_: &_| "an earlier file".into();
            self.insert(&mut cat.tasks, "task", &field, name, v, first);
        }
    }

    /// The named assemblies of `f`: each name apart from every layout's.
    fn merge_assemblies(&mut self, cat: &mut Catalog, f: &raw::File) {
        for (name, a) in &f.assemblies {
            let field = format!("assemblies.{name}");
            if cat.layouts.contains_key(name) || f.layouts.contains_key(name) {
                // Ids resolve layouts and assemblies in one namespace.
                self.err(
                    &field,
                    Problem::Duplicate {
                        kind: "layout or assembly",
                        name: name.clone(),
                        first: "layouts".into(),
                    },
                );
                continue;
            }
            if let Some(v) = self.assembly(name, a) {
                self.insert(&mut cat.assemblies, "assembly", &field, name, v, |e| {
                    e.source.to_string()
                });
            }
        }
    }

    /// `value` under `name` in `map`, unless an entry has that name: then
    /// a duplicate at `field`, naming where the first was given.
    fn insert<T>(
        &mut self,
        map: &mut BTreeMap<String, T>,
        kind: &'static str,
        field: &str,
        name: &str,
        value: T,
        first: impl Fn(&T) -> String,
    ) {
        if let Some(existing) = map.get(name) {
            let first = first(existing);
            self.err(
                field,
                Problem::Duplicate {
                    kind,
                    name: name.to_owned(),
                    first,
                },
            );
        } else {
            map.insert(name.to_owned(), value);
        }
    }
}
