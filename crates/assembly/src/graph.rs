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
    /// Joint ranges overriding the ports', one per joint, rad.
    ranges: Option<Vec<(f64, f64)>>,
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

/// A graph under construction, with every problem found so far.
struct Builder<'c> {
    graph: DiGraph<Node<'c>, Mate<'c>>,
    by_name: BTreeMap<String, (NodeIndex, Option<&'c Source>)>,
    /// (node, port) pairs already mated, by the port's address in the catalog.
    used: Vec<(NodeIndex, *const Port)>,
    /// Source of each edge, by edge index, to locate cycles.
    edge_sources: Vec<Option<&'c Source>>,
    diags: Vec<Diagnostic>,
}

impl<'c> Builder<'c> {
    fn push(&mut self, source: Option<&Source>, problem: Problem) {
        self.diags.push(Diagnostic {
            source: source.cloned(),
            problem,
        });
    }

    fn source_of(&self, i: NodeIndex) -> Option<&'c Source> {
        self.by_name
            .get(self.graph[i].name.as_str())
            .and_then(|(_, s)| *s)
    }

    /// One end of a mate: the instance's port, on the side it must be.
    fn end(
        &mut self,
        drafts: &[Draft<'c>],
        m: &DraftMate<'c>,
        (inst, port): &(String, String),
        expected: Side,
    ) -> Option<(NodeIndex, &'c Port)> {
        let Some(&(ix, _)) = self.by_name.get(inst.as_str()) else {
            if !drafts.iter().any(|d| &d.name == inst) {
                let instance = inst.clone();
                self.push(m.source, Problem::UnknownInstance { instance });
            }
            return None;
        };
        let module = self.graph[ix].module;
        let Some(p) = module.port(port) else {
            let (instance, port) = (inst.clone(), port.clone());
            self.push(m.source, Problem::UnknownPort { instance, port });
            return None;
        };
        if p.side != expected {
            let expected = if expected == Side::Input {
                "input"
            } else {
                "output"
            };
            let port = format!("{inst}.{port}");
            self.push(m.source, Problem::WrongSide { port, expected });
        }
        let key = (ix, std::ptr::from_ref(p));
        if self.used.contains(&key) {
            let (instance, port) = (inst.clone(), port.clone());
            self.push(m.source, Problem::PortUsedTwice { instance, port });
        }
        self.used.push(key);
        Some((ix, p))
    }

    /// A mate: both ends, matching interfaces, a twist the keyways allow.
    fn mate(&mut self, drafts: &[Draft<'c>], m: &DraftMate<'c>) {
        let parent = self.end(drafts, m, &m.parent, Side::Output);
        let child = self.end(drafts, m, &m.child, Side::Input);
        let (Some((pi, pp)), Some((ci, cp))) = (parent, child) else {
            return;
        };
        let (pname, cname) = (
            format!("{}.{}", m.parent.0, m.parent.1),
            format!("{}.{}", m.child.0, m.child.1),
        );
        if pp.interface != cp.interface {
            let problem = Problem::InterfaceMismatch {
                parent: pname.clone(),
                parent_interface: pp.interface.clone(),
                child: cname.clone(),
                child_interface: cp.interface.clone(),
            };
            self.push(m.source, problem);
        }
        if !twist_allowed(pp, cp, m.twist) {
            let problem = Problem::BadTwist {
                parent: pname,
                child: cname,
                twist_deg: m.twist.to_degrees(),
            };
            self.push(m.source, problem);
        }
        let mate = Mate {
            parent_port: pp,
            child_port: cp,
            twist: m.twist,
        };
        self.graph.add_edge(pi, ci, mate);
        self.edge_sources.push(m.source);
    }

    /// A tree rooted at the one base flange: the base has no parent, every
    /// other instance at most one. Returns the bases.
    fn check_tree(&mut self) -> Vec<NodeIndex> {
        let g = &self.graph;
        let bases: Vec<NodeIndex> = g
            .node_indices()
            .filter(|&i| g[i].module.role == Role::Base)
            .collect();
        if bases.len() != 1 && g.node_count() > 0 {
            self.push(None, Problem::BaseCount { count: bases.len() });
        }
        for i in self.graph.node_indices() {
            let parents = self
                .graph
                .neighbors_directed(i, Direction::Incoming)
                .count();
            let (src, instance) = (self.source_of(i), self.graph[i].name.clone());
            if self.graph[i].module.role == Role::Base && parents > 0 {
                self.push(src, Problem::BaseHasParent { instance });
            } else if parents > 1 {
                self.push(src, Problem::SeveralParents { instance });
            }
        }
        bases
    }

    /// Every cycle (Tarjan SCC), located at the last mate in file order
    /// that closes it.
    fn check_cycles(&mut self) {
        let g = &self.graph;
        let mut found = Vec::new();
        for scc in petgraph::algo::tarjan_scc(g) {
            let is_cycle = scc.len() > 1 || scc.iter().any(|&i| g.contains_edge(i, i));
            if !is_cycle {
                continue;
            }
            let mut names: Vec<String> = scc.iter().map(|&i| g[i].name.clone()).collect();
            names.sort();
            names.push(names[0].clone());
            let source = g
                .edge_indices()
                .filter(|&e| {
                    g.edge_endpoints(e)
                        .is_some_and(|(a, b)| scc.contains(&a) && scc.contains(&b))
                })
                .filter_map(|e| self.edge_sources.get(e.index()).copied().flatten())
                .max_by_key(|s| (s.line, s.column));
            found.push((source, names));
        }
        for (source, instances) in found {
            self.push(source, Problem::Cycle { instances });
        }
    }

    /// Depth-first order from `root`, children in mate order (a visited set
    /// guards cycles); every instance it does not reach is reported.
    fn order(&mut self, root: NodeIndex) -> Vec<NodeIndex> {
        let g = &self.graph;
        let mut order = Vec::with_capacity(g.node_count());
        let mut seen = vec![false; g.node_count()];
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n.index()], true) {
                continue;
            }
            order.push(n);
            let mut kids: Vec<(EdgeIndex, NodeIndex)> = g
                .edges_directed(n, Direction::Outgoing)
                .map(|e| (e.id(), e.target()))
                .collect();
            kids.sort_by_key(|(e, _)| std::cmp::Reverse(e.index()));
            stack.extend(kids.into_iter().map(|(_, t)| t));
        }
        for i in self.graph.node_indices() {
            if !seen[i.index()] && self.graph[i].module.role != Role::Base {
                let instance = self.graph[i].name.clone();
                self.push(self.source_of(i), Problem::Unreachable { instance });
            }
        }
        order
    }
}

impl Assembly<'_> {
    /// Joint ranges `(lower, upper)` (rad, one per joint) that replace the
    /// ones its output ports give: a named assembly's `ranges_deg`.
    pub fn with_ranges(mut self, ranges: Option<Vec<(f64, f64)>>) -> Self {
        self.ranges = ranges;
        self
    }

    /// The joint ranges that replace the ports' (`None`: the ports').
    pub fn ranges(&self) -> Option<&[(f64, f64)]> {
        self.ranges.as_deref()
    }
}

impl<'c> Assembly<'c> {
    /// Build and validate a graph. Reports every problem at once.
    pub(crate) fn build(
        id: String,
        name: Option<String>,
        drafts: Vec<Draft<'c>>,
        mates: Vec<DraftMate<'c>>,
    ) -> Result<Self, Error> {
        let mut b = Builder {
            graph: DiGraph::with_capacity(drafts.len(), mates.len()),
            by_name: BTreeMap::new(),
            used: Vec::with_capacity(2 * mates.len()),
            edge_sources: Vec::with_capacity(mates.len()),
            diags: Vec::new(),
        };
        if drafts.is_empty() {
            b.push(None, Problem::Empty);
        }
        for d in &drafts {
            let Some(module) = d.module else { continue };
            let ix = b.graph.add_node(Node {
                name: d.name.clone(),
                module,
            });
            b.by_name.insert(d.name.clone(), (ix, d.source));
        }
        for m in &mates {
            b.mate(&drafts, m);
        }
        let bases = b.check_tree();
        b.check_cycles();
        let root = bases.first().copied();
        let order = root.map(|r| b.order(r)).unwrap_or_default();
        match root {
            Some(root) if b.diags.is_empty() => Ok(Assembly {
                id,
                name,
                graph: b.graph,
                root,
                order,
                ranges: None,
            }),
            _ => Err(Error::Invalid {
                diagnostics: b.diags,
            }),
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
