//! From the drives found to the assembly they form: one serial each, one
//! chain from the base, neighbours a catalog tube joins, and the layout
//! that has them.

use super::{DiscoverError, Node};

pub(super) fn check_serials(nodes: &[Node]) -> Result<(), DiscoverError> {
    for (i, a) in nodes.iter().enumerate() {
        if let Some(b) = nodes[i + 1..].iter().find(|b| b.serial == a.serial) {
            return Err(DiscoverError::DuplicateSerial {
                serial: a.serial,
                modules: (a.module.clone(), b.module.clone()),
            });
        }
    }
    Ok(())
}

/// The nodes' order from the base: the one drive with no drive on its
/// input side, then each drive's output neighbour, which must name it back.
pub(super) fn chain_order(nodes: &[Node]) -> Result<Vec<usize>, DiscoverError> {
    let not = |why: String| DiscoverError::NotAChain { why };
    let firsts: Vec<usize> = (0..nodes.len())
        .filter(|&k| nodes[k].input.neighbour_serial == 0)
        .collect();
    let &[first] = firsts.as_slice() else {
        return Err(not(format!(
            "{} drives have no drive on their input side (serials {:?}); a chain has one",
            firsts.len(),
            firsts.iter().map(|&k| nodes[k].serial).collect::<Vec<_>>()
        )));
    };
    let mut order = vec![first];
    let mut at = first;
    while nodes[at].output.neighbour_serial != 0 {
        let s = nodes[at].output.neighbour_serial;
        let Some(next) = nodes.iter().position(|n| n.serial == s) else {
            return Err(not(format!(
                "serial {} names serial {s} on its output side, which is not on the bus",
                nodes[at].serial
            )));
        };
        if nodes[next].input.neighbour_serial != nodes[at].serial || order.contains(&next) {
            return Err(not(format!(
                "serial {} names serial {s} on its output side, which names serial {} on its input side",
                nodes[at].serial, nodes[next].input.neighbour_serial
            )));
        }
        order.push(next);
        at = next;
    }
    if order.len() != nodes.len() {
        let off: Vec<u32> = (0..nodes.len())
            .filter(|k| !order.contains(k))
            .map(|k| nodes[k].serial)
            .collect();
        return Err(not(format!(
            "serials {off:?} are not on the chain from the base"
        )));
    }
    Ok(order)
}

/// The id of the catalog assembly that `chain` forms: the first layout
/// (in name order) whose joints are the chain's modules on its ports,
/// with the mates' twists the drives report.
/// The interface of `module`'s port on `side` of kind `letter`.
fn interface(
    catalog: &mrr_catalog::Catalog,
    module: &str,
    side: mrr_catalog::Side,
    letter: char,
) -> Option<String> {
    let kind = mrr_catalog::PortKind::from_letter(letter)?;
    let p = catalog.module(module)?.port_of(side, kind)?;
    Some(p.interface.clone())
}

/// Every pair of neighbours is joined: their interfaces are equal (a
/// direct mate) or a catalog tube takes the one to the other.
fn check_tubes(catalog: &mrr_catalog::Catalog, chain: &[Node]) -> Result<(), DiscoverError> {
    use mrr_catalog::{Role, Side};
    for w in chain.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (Some(out), Some(inp)) = (
            interface(catalog, &a.module, Side::Output, a.output.own_port),
            interface(catalog, &b.module, Side::Input, b.input.own_port),
        ) else {
            // A port the module does not have: the layout search names it.
            continue;
        };
        let tube = catalog.modules.values().any(|m| {
            m.role == Role::Tube
                && m.ports_on(Side::Input).any(|p| p.interface == out)
                && m.ports_on(Side::Output).any(|p| p.interface == inp)
        });
        if out != inp && !tube {
            return Err(DiscoverError::NoTube {
                upstream: a.node_id,
                upstream_port: a.output.own_port,
                upstream_interface: out,
                downstream: b.node_id,
                downstream_port: b.input.own_port,
                downstream_interface: inp,
            });
        }
    }
    Ok(())
}

pub(super) fn assembly_id(
    catalog: &mrr_catalog::Catalog,
    chain: &[Node],
) -> Result<String, DiscoverError> {
    check_tubes(catalog, chain)?;
    let ports: Vec<String> = chain
        .iter()
        .map(|n| format!("{}{}", n.input.own_port, n.output.own_port))
        .collect();
    let ports = ports.join("-");
    let modules: Vec<&str> = chain.iter().map(|n| n.module.as_str()).collect();
    for layout in catalog.layouts.keys() {
        let Ok(a) = mrr_assembly::resolve(catalog, &format!("{layout}:{ports}")) else {
            continue;
        };
        let joints: Vec<&str> = a
            .joints()
            .iter()
            .map(|(n, _)| n.module.name.as_str())
            .collect();
        if joints != modules {
            continue;
        }
        // The twists of the layout's mates, in walk order, as the drives
        // on either side report them.
        let visits: Vec<_> = a.walk().collect();
        let mut joint_at = vec![None; visits.len()];
        let mut k = 0;
        for v in &visits {
            if v.node.module.role == mrr_catalog::Role::Joint {
                joint_at[v.index] = Some(k);
                k += 1;
            }
        }
        let twists: Vec<String> = visits
            .iter()
            .filter_map(|v| v.parent.map(|(p, mate)| (v.index, p, mate)))
            .map(|(child, parent, mate)| {
                let t = match (joint_at[child], joint_at[parent]) {
                    (Some(j), _) => f64::from(chain[j].input.twist_deg),
                    (None, Some(j)) => f64::from(chain[j].output.twist_deg),
                    (None, None) => mate.twist.to_degrees(),
                };
                format!("{t}")
            })
            .collect();
        if let Ok(b) =
            mrr_assembly::resolve(catalog, &format!("{layout}:{ports}@{}", twists.join(",")))
        {
            return Ok(b.id);
        }
    }
    Err(DiscoverError::NoAssembly {
        modules: modules.join("."),
        ports,
    })
}
