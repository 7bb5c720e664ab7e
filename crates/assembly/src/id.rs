//! Resolving what a user names: a named assembly, `LAYOUT:PORTS[@TWISTS]`
//! (`LAYOUT/MODULES:PORTS[@TWISTS]` for a layout that chooses its
//! modules), or `LAYOUT#INDEX`.

use crate::enumerate::Enumeration;
use crate::error::{Diagnostic, Error, Problem};
use crate::graph::{Assembly, Draft, DraftMate};
use mrr_catalog::{AssemblyDef, AssemblyForm, Catalog, PortKind};

/// The assembly `id` names: a named assembly of the catalog, a layout id
/// such as `thesis:AA-RR-RR` (with `@0,0,0,0,180,0` for other twists, in
/// degrees), or an enumeration index such as `thesis#15`.
pub fn resolve<'c>(catalog: &'c Catalog, id: &str) -> Result<Assembly<'c>, Error> {
    let id = id.trim();
    if let Some(def) = catalog.assemblies.get(id) {
        return from_def(catalog, def);
    }
    if let Some((layout, index)) = id.split_once('#') {
        let index: u64 = index.parse().map_err(|_| Error::BadId {
            id: id.into(),
            reason: format!("`{index}` is not an index"),
        })?;
        return Enumeration::new(catalog, layout)?.get(index);
    }
    let Some((layout, rest)) = id.split_once(':') else {
        return Err(Error::UnknownAssembly { id: id.into() });
    };
    let (ports, twists) = match rest.split_once('@') {
        Some((p, t)) => (p, Some(t)),
        None => (rest, None),
    };
    let twists = twists
        .map(|t| {
            t.split(',')
                .map(|x| x.trim().parse::<f64>().map(f64::to_radians))
                .collect::<Result<Vec<f64>, _>>()
                .map_err(|_| Error::BadId {
                    id: id.into(),
                    reason: format!("`{t}` is not a list of twists in degrees"),
                })
        })
        .transpose()?;
    let kinds = parse_ports(ports).map_err(|reason| Error::BadId {
        id: id.into(),
        reason,
    })?;
    let e = match layout.split_once('/') {
        Some((layout, code)) => Enumeration::of_sequence(catalog, layout, code, twists.as_deref())?,
        None => Enumeration::with_twists(catalog, layout, twists.as_deref())?,
    };
    if e.sequences() != 1 {
        return Err(Error::BadId {
            id: id.into(),
            reason: format!(
                "layout `{layout}` chooses its modules: name them, `{layout}/MODULES:PORTS` (see `mrr enumerate --layout {layout}`)"
            ),
        });
    }
    let choices = e
        .choices_of_kinds(0, &kinds)
        .map_err(|reason| Error::BadId {
            id: id.into(),
            reason,
        })?;
    e.build(0, &choices, None)
}

/// `AA-RR-RA` to kind pairs.
pub fn parse_ports(s: &str) -> Result<Vec<(PortKind, PortKind)>, String> {
    if s.is_empty() {
        return Err("no port choices".into());
    }
    s.split('-')
        .map(|pair| {
            let mut c = pair.chars();
            match (
                c.next().and_then(PortKind::from_letter),
                c.next().and_then(PortKind::from_letter),
                c.next(),
            ) {
                (Some(i), Some(o), None) => Ok((i, o)),
                _ => Err(format!(
                    "`{pair}` is not an input/output pair of port kinds (AA, AR, RA or RR)"
                )),
            }
        })
        .collect()
}

/// The assembly of a catalog definition.
pub fn from_def<'c>(catalog: &'c Catalog, def: &'c AssemblyDef) -> Result<Assembly<'c>, Error> {
    match &def.form {
        AssemblyForm::Layout {
            layout,
            ports,
            twists,
            ranges,
        } => {
            let e = Enumeration::with_twists(catalog, layout, twists.as_deref())?;
            let kinds: Vec<_> = ports.iter().map(|c| (c.input, c.output)).collect();
            let choices = e
                .choices_of_kinds(0, &kinds)
                .map_err(|reason| Error::Invalid {
                    diagnostics: vec![Diagnostic {
                        source: Some(def.source.clone()),
                        problem: Problem::LayoutMismatch {
                            element: 0,
                            message: reason,
                        },
                    }],
                })?;
            Ok(e.build(0, &choices, Some(def.name.clone()))?
                .with_ranges(ranges.clone()))
        }
        AssemblyForm::Graph { instances, mates } => {
            let mut diags = Vec::new();
            let drafts = instances
                .iter()
                .map(|i| {
                    let module = catalog.module(&i.module);
                    if module.is_none() {
                        diags.push(Diagnostic {
                            source: Some(i.source.clone()),
                            problem: Problem::UnknownModule {
                                instance: i.name.clone(),
                                module: i.module.clone(),
                            },
                        });
                    }
                    Draft {
                        name: i.name.clone(),
                        module,
                        source: Some(&i.source),
                    }
                })
                .collect();
            let mates = mates
                .iter()
                .map(|m| DraftMate {
                    parent: m.parent.clone(),
                    child: m.child.clone(),
                    twist: m.twist,
                    source: Some(&m.source),
                })
                .collect();
            match Assembly::build(def.name.clone(), Some(def.name.clone()), drafts, mates) {
                Ok(a) if diags.is_empty() => Ok(a),
                Ok(_) => Err(Error::Invalid { diagnostics: diags }),
                Err(Error::Invalid { diagnostics }) => {
                    diags.extend(diagnostics);
                    Err(Error::Invalid { diagnostics: diags })
                }
                Err(e) => Err(e),
            }
        }
    }
}

/// Validate every layout and named assembly of a catalog; every problem.
pub fn validate_catalog(catalog: &Catalog) -> Vec<Error> {
    let mut errors = Vec::new();
    for name in catalog.layouts.keys() {
        if let Err(e) = Enumeration::new(catalog, name) {
            errors.push(e);
        }
    }
    for def in catalog.assemblies.values() {
        if let Err(e) = from_def(catalog, def) {
            errors.push(e);
        }
    }
    errors
}
