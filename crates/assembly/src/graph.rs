//! The assembly graph: module instances as nodes, port mates as edges
//! (parent output port to child input port, with the key twist).

use crate::error::{Diagnostic, Error, Problem};
use mrr_catalog::{Module, Port, Role, Side, Source};
use petgraph::Direction;
use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};
use petgraph::visit::EdgeRef;
use std::collections::BTreeMap;
use std::f64::consts::TAU;

/// A module instance.
#[derive(Debug, Clone)]
pub struct Node<'c> {
    /// Instance name, unique in the assembly (`base`, `j1`, `l1`, `tool`, ...).
    pub name: String,
    /// The catalog module.
    pub module: &'c Module,
}

/// A port mate: the parent's output port carries the child's input port.
#[derive(Debug, Clone, Copy)]
pub struct Mate<'c> {
    /// Port on the parent instance.
    pub parent_port: &'c Port,
    /// Port on the child instance.
    pub child_port: &'c Port,
    /// Key twist about the parent port's normal, rad.
    pub twist: f64,
}

/// How a joint is used, from its geometry: the direction in which its driven
/// link leaves it, relative to its axis (thesis section 1.3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// The output link runs along the joint axis.
    Rotational,
    /// The output link leaves perpendicular to the joint axis.
    Pivotal,
}

impl std::fmt::Display for JointKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl JointKind {
    /// `rotational` or `pivotal`.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Rotational => "rotational",
            JointKind::Pivotal => "pivotal",
        }
    }

    /// Classify an output port by the angle between its normal and the joint
    /// axis (module z): within 45 deg of the axis is rotational.
    pub fn of_output(port: &Port) -> JointKind {
        let n = port.frame.rotation * nalgebra::Vector3::z();
        if n.z.abs() >= std::f64::consts::FRAC_1_SQRT_2 {
            JointKind::Rotational
        } else {
            JointKind::Pivotal
        }
    }
}

/// A validated assembly: a tree of module instances rooted at a base flange.
#[derive(Debug, Clone)]
pub struct Assembly<'c> {
    /// Its id (a layout id, or a graph-form assembly's name).
    pub id: String,
    /// The named assembly it was made from, if any.
    pub name: Option<String>,
    graph: DiGraph<Node<'c>, Mate<'c>>,
    root: NodeIndex,
    /// Nodes in depth-first order from the root.
    order: Vec<NodeIndex>,
}

/// One node of [`Assembly::walk`].
#[derive(Debug, Clone, Copy)]
pub struct Visit<'a, 'c> {
    /// Position of this node in the walk.
    pub index: usize,
    /// The instance.
    pub node: &'a Node<'c>,
    /// Position of its parent in the walk, and the mate, except for the root.
    pub parent: Option<(usize, &'a Mate<'c>)>,
}

/// An instance of a graph under construction.
pub(crate) struct Draft<'c> {
    pub name: String,
    pub module: Option<&'c Module>,
    pub source: Option<&'c Source>,
}

/// A mate of a graph under construction, by names.
pub(crate) struct DraftMate<'c> {
    pub parent: (String, String),
    pub child: (String, String),
    pub twist: f64,
    pub source: Option<&'c Source>,
}

/// Do the keyways of two ports allow this twist? The child's keyway `b`
/// points, in the parent port's frame, at angle `twist - b`; it must meet a
/// parent keyway `a`, so `twist = a + b (mod 2 pi)`.
pub fn twist_allowed(parent: &Port, child: &Port, twist: f64) -> bool {
    parent.keyways.iter().any(|a| {
        child.keyways.iter().any(|b| {
            let d = (twist - a - b).rem_euclid(TAU);
            d.min(TAU - d) < 1e-9
        })
    })
}

impl<'c> Assembly<'c> {
    /// Build and validate a graph. Reports every problem at once.
    pub(crate) fn build(
        id: String,
        name: Option<String>,
        drafts: Vec<Draft<'c>>,
        mates: Vec<DraftMate<'c>>,
    ) -> Result<Self, Error> {
        let mut diags = Vec::new();
        let mut push = |source: Option<&Source>, problem| {
            diags.push(Diagnostic {
                source: source.cloned(),
                problem,
            });
        };
        if drafts.is_empty() {
            push(None, Problem::Empty);
        }
        let mut graph: DiGraph<Node<'c>, Mate<'c>> =
            DiGraph::with_capacity(drafts.len(), mates.len());
        let mut by_name: BTreeMap<&str, (NodeIndex, Option<&'c Source>)> = BTreeMap::new();
        for d in &drafts {
            let Some(module) = d.module else { continue };
            let ix = graph.add_node(Node {
                name: d.name.clone(),
                module,
            });
            by_name.insert(d.name.as_str(), (ix, d.source));
        }
        // (node, port) pairs already mated, by the port's address in the catalog.
        let mut used: Vec<(NodeIndex, *const Port)> = Vec::with_capacity(2 * mates.len());
        // Source of each edge, by edge index, to locate cycles.
        let mut edge_sources: Vec<Option<&'c Source>> = Vec::with_capacity(mates.len());
        for m in &mates {
            let mut ends = [None, None];
            for (k, ((inst, port), expected)) in
                [(&m.parent, Side::Output), (&m.child, Side::Input)]
                    .into_iter()
                    .enumerate()
            {
                let Some((ix, _)) = by_name.get(inst.as_str()) else {
                    if !drafts.iter().any(|d| &d.name == inst) {
                        push(
                            m.source,
                            Problem::UnknownInstance {
                                instance: inst.clone(),
                            },
                        );
                    }
                    continue;
                };
                let module = graph[*ix].module;
                let Some(p) = module.port(port) else {
                    push(
                        m.source,
                        Problem::UnknownPort {
                            instance: inst.clone(),
                            port: port.clone(),
                        },
                    );
                    continue;
                };
                if p.side != expected {
                    let expected = if expected == Side::Input {
                        "input"
                    } else {
                        "output"
                    };
                    push(
                        m.source,
                        Problem::WrongSide {
                            port: format!("{inst}.{port}"),
                            expected,
                        },
                    );
                }
                let key = (*ix, std::ptr::from_ref(p));
                if used.contains(&key) {
                    push(
                        m.source,
                        Problem::PortUsedTwice {
                            instance: inst.clone(),
                            port: port.clone(),
                        },
                    );
                }
                used.push(key);
                ends[k] = Some((*ix, p));
            }
            let [Some((pi, pp)), Some((ci, cp))] = ends else {
                continue;
            };
            let (pname, cname) = (
                format!("{}.{}", m.parent.0, m.parent.1),
                format!("{}.{}", m.child.0, m.child.1),
            );
            if pp.interface != cp.interface {
                push(
                    m.source,
                    Problem::InterfaceMismatch {
                        parent: pname.clone(),
                        parent_interface: pp.interface.clone(),
                        child: cname.clone(),
                        child_interface: cp.interface.clone(),
                    },
                );
            }
            if !twist_allowed(pp, cp, m.twist) {
                push(
                    m.source,
                    Problem::BadTwist {
                        parent: pname,
                        child: cname,
                        twist_deg: m.twist.to_degrees(),
                    },
                );
            }
            graph.add_edge(
                pi,
                ci,
                Mate {
                    parent_port: pp,
                    child_port: cp,
                    twist: m.twist,
                },
            );
            edge_sources.push(m.source);
        }
        // Tree rooted at the one base flange.
        let bases: Vec<NodeIndex> = graph
            .node_indices()
            .filter(|&i| graph[i].module.role == Role::Base)
            .collect();
        if bases.len() != 1 && graph.node_count() > 0 {
            push(None, Problem::BaseCount { count: bases.len() });
        }
        for i in graph.node_indices() {
            let parents = graph.neighbors_directed(i, Direction::Incoming).count();
            let src = by_name.get(graph[i].name.as_str()).and_then(|(_, s)| *s);
            if graph[i].module.role == Role::Base && parents > 0 {
                push(
                    src,
                    Problem::BaseHasParent {
                        instance: graph[i].name.clone(),
                    },
                );
            } else if parents > 1 {
                push(
                    src,
                    Problem::SeveralParents {
                        instance: graph[i].name.clone(),
                    },
                );
            }
        }
        for scc in petgraph::algo::tarjan_scc(&graph) {
            let is_cycle = scc.len() > 1 || scc.iter().any(|&i| graph.contains_edge(i, i));
            if is_cycle {
                let mut names: Vec<String> = scc.iter().map(|&i| graph[i].name.clone()).collect();
                names.sort();
                names.push(names[0].clone());
                // Locate the cycle at the first mate (in file order) that closes it.
                let source = graph
                    .edge_indices()
                    .filter(|&e| {
                        graph
                            .edge_endpoints(e)
                            .is_some_and(|(a, b)| scc.contains(&a) && scc.contains(&b))
                    })
                    .filter_map(|e| edge_sources.get(e.index()).copied().flatten())
                    .max_by_key(|s| (s.line, s.column));
                push(source, Problem::Cycle { instances: names });
            }
        }
        let root = bases.first().copied();
        let mut order = Vec::with_capacity(graph.node_count());
        if let Some(root) = root {
            // Depth-first, children in mate order; a visited set guards cycles.
            let mut seen = vec![false; graph.node_count()];
            let mut stack = vec![root];
            while let Some(n) = stack.pop() {
                if std::mem::replace(&mut seen[n.index()], true) {
                    continue;
                }
                order.push(n);
                let mut kids: Vec<(EdgeIndex, NodeIndex)> = graph
                    .edges_directed(n, Direction::Outgoing)
                    .map(|e| (e.id(), e.target()))
                    .collect();
                kids.sort_by_key(|(e, _)| std::cmp::Reverse(e.index()));
                stack.extend(kids.into_iter().map(|(_, t)| t));
            }
            for i in graph.node_indices() {
                if !seen[i.index()] && graph[i].module.role != Role::Base {
                    let src = by_name.get(graph[i].name.as_str()).and_then(|(_, s)| *s);
                    push(
                        src,
                        Problem::Unreachable {
                            instance: graph[i].name.clone(),
                        },
                    );
                }
            }
        }
        match root {
            Some(root) if diags.is_empty() => Ok(Assembly {
                id,
                name,
                graph,
                root,
                order,
            }),
            _ => Err(Error::Invalid { diagnostics: diags }),
        }
    }

    /// The base flange instance.
    pub fn root(&self) -> &Node<'c> {
        &self.graph[self.root]
    }

    /// Number of instances.
    pub fn len(&self) -> usize {
        self.graph.node_count()
    }

    /// Whether the assembly has no instances (never true for a valid one).
    pub fn is_empty(&self) -> bool {
        self.graph.node_count() == 0
    }

    /// The instances depth-first from the base, each with its parent's
    /// position in the walk and the mate that carries it.
    pub fn walk(&self) -> impl Iterator<Item = Visit<'_, 'c>> + '_ {
        let pos = |n: NodeIndex| self.order.iter().position(|&m| m == n).unwrap_or(0);
        self.order.iter().enumerate().map(move |(index, &n)| {
            let parent = self
                .graph
                .edges_directed(n, Direction::Incoming)
                .next()
                .map(|e| (pos(e.source()), e.weight()));
            Visit {
                index,
                node: &self.graph[n],
                parent,
            }
        })
    }

    /// The joint instances in walk order, each with the kind its used output
    /// port gives it (a joint whose output carries nothing is rotational:
    /// it drives no link).
    pub fn joints(&self) -> Vec<(&Node<'c>, JointKind)> {
        self.order
            .iter()
            .filter(|&&n| self.graph[n].module.role == Role::Joint)
            .map(|&n| {
                let kind = self
                    .graph
                    .edges_directed(n, Direction::Outgoing)
                    .next()
                    .map_or(JointKind::Rotational, |e| {
                        JointKind::of_output(e.weight().parent_port)
                    });
                (&self.graph[n], kind)
            })
            .collect()
    }

    /// The kinds of the joints, in walk order.
    pub fn joint_kinds(&self) -> Vec<JointKind> {
        self.joints().into_iter().map(|(_, k)| k).collect()
    }

    /// Port names used by each joint, `(input, output)`, in walk order.
    pub fn joint_ports(&self) -> Vec<(String, Option<String>)> {
        self.order
            .iter()
            .filter(|&&n| self.graph[n].module.role == Role::Joint)
            .map(|&n| {
                let input = self
                    .graph
                    .edges_directed(n, Direction::Incoming)
                    .next()
                    .map(|e| e.weight().child_port.name.clone())
                    .unwrap_or_default();
                let output = self
                    .graph
                    .edges_directed(n, Direction::Outgoing)
                    .next()
                    .map(|e| e.weight().parent_port.name.clone());
                (input, output)
            })
            .collect()
    }

    /// The underlying petgraph graph.
    pub fn graph(&self) -> &DiGraph<Node<'c>, Mate<'c>> {
        &self.graph
    }
}
