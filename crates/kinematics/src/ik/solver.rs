//! [`IkSolver`]: a model's IK decomposed once ([`Decomposition`]), then
//! solved pose after pose with no allocation.

use super::geo::{Candidate, Chain, Family, Line, Pair, Place3, Spherical, TwoMeet, pair};
use super::{IkMethod, IkTarget, PoseIkOptions};
use crate::model::Model;
use crate::pose::Pose;
use nalgebra::{Matrix6xX, Vector3};

/// How a model's IK is solved: its family, whether base and tool were
/// swapped to fit it, the subproblems in order, and how its neighbouring
/// axes lie at q = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    /// The family.
    pub family: Family,
    /// Solved from the tool towards the base (the family fits the arm read
    /// backwards).
    pub mirrored: bool,
    /// The subproblems, in the order solved (joint numbers of the chain as
    /// solved: with `mirrored`, chain joint i is model joint n + 1 - i).
    pub steps: Vec<String>,
    /// Each pair of neighbouring axes: `meet`, `parallel`, `same` or
    /// `skew`, as `(i, j, how)` with 1-based joints.
    pub axes: Vec<(usize, usize, &'static str)>,
    /// The most solutions a target can have (0: no bound known).
    pub max_solutions: usize,
}

/// How a solution was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolutionInfo {
    /// Distance of the tool centre point from the target, m.
    pub position_error_m: f64,
    /// Angle between the tool orientation and the target's, rad.
    pub orientation_error_rad: f64,
    /// One of a continuum (a wrist or shoulder singularity: an angle that
    /// does not matter, set to one value).
    pub singular: bool,
}

/// What [`IkSolver::solve`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    /// How the solutions were found.
    pub method: IkMethod,
    /// How many (read them with [`IkSolver::solution`]).
    pub solutions: usize,
    /// Distinct solutions `accept` refused.
    pub refused: usize,
}

#[derive(Debug, Clone, Copy)]
enum Plan {
    Position3(Place3),
    Spherical(Spherical),
    TwoMeet(TwoMeet),
    General,
}

/// A model's inverse kinematics, decomposed once: [`IkSolver::solve`]
/// then takes a target at a time and allocates nothing (its buffers are
/// sized here for every solution a family can have and every start of the
/// numeric search).
#[derive(Debug, Clone)]
pub struct IkSolver<'m> {
    model: &'m Model,
    plan: Plan,
    decomposition: Decomposition,
    limits: Vec<(f64, f64)>,
    opts: PoseIkOptions,
    tolerance: f64,
    /// Fall back to the numeric search where the decomposition finds no
    /// exact solution.
    fallback: bool,
    cand: [Candidate; 16],
    qs: Vec<f64>,
    info: Vec<SolutionInfo>,
    refused: Vec<f64>,
    nearest: Vec<f64>,
    nearest_info: Option<SolutionInfo>,
    jac: Matrix6xX<f64>,
    start: Vec<f64>,
    q: Vec<f64>,
}

fn describe(p: Pair) -> &'static str {
    match p {
        Pair::Meet(_) => "meet",
        Pair::Parallel => "parallel",
        Pair::Same => "same",
        Pair::Skew => "skew",
    }
}

impl<'m> IkSolver<'m> {
    /// Classify `model`'s axes and decompose its IK; `opts` and
    /// `tolerance` (m and rad: a solution's largest error) as for
    /// [`Model::ik_solve`].
    pub fn new(model: &'m Model, opts: &PoseIkOptions, tolerance: f64) -> IkSolver<'m> {
        let n = model.dof();
        let mut lines: Vec<Line> = vec![(Vector3::zeros(), Vector3::z()); n];
        model.axes(&vec![0.0; n], &mut lines);
        let home = model.tool_pose(&vec![0.0; n]);
        let axes = lines
            .windows(2)
            .enumerate()
            .map(|(i, w)| (i + 1, i + 2, describe(pair(&w[0], &w[1]))))
            .collect();
        let (plan, mirrored) = Self::plan(&lines, &home);
        let (family, steps) = match &plan {
            Plan::Position3(p) => (
                Family::Position3,
                p.steps(1)
                    .into_iter()
                    .filter(|s| !s.is_empty())
                    .collect::<Vec<_>>(),
            ),
            Plan::Spherical(s) => (Family::SphericalWrist, s.steps()),
            Plan::TwoMeet(t) => (Family::TwoIntersecting, t.steps()),
            Plan::General => (
                Family::General,
                vec![format!(
                    "numeric: damped least squares from {} Halton starts",
                    opts.starts
                )],
            ),
        };
        let cap = 16 + opts.starts;
        IkSolver {
            model,
            plan,
            decomposition: Decomposition {
                family,
                mirrored,
                steps,
                axes,
                max_solutions: family.max_solutions(),
            },
            limits: model.limits().collect(),
            opts: *opts,
            tolerance,
            fallback: true,
            cand: [Candidate::default(); 16],
            qs: Vec::with_capacity(cap * n),
            info: Vec::with_capacity(cap),
            refused: Vec::with_capacity(cap * n),
            nearest: vec![0.0; n],
            nearest_info: None,
            jac: Matrix6xX::zeros(n),
            start: vec![0.0; n],
            q: vec![0.0; n],
        }
    }

    fn plan(lines: &[Line], home: &Pose) -> (Plan, bool) {
        if lines.len() == 3 {
            if let Some(p) = Place3::new([lines[0], lines[1], lines[2]], home.pos) {
                return (Plan::Position3(p), false);
            }
            return (Plan::General, false);
        }
        if lines.len() != 6 {
            return (Plan::General, false);
        }
        let mut l = [lines[0]; 6];
        l.copy_from_slice(lines);
        let chain = Chain::new(l, *home);
        let back = chain.mirror();
        for c in [chain, back] {
            if let Some(s) = Spherical::new(c) {
                return (Plan::Spherical(s), c.mirrored);
            }
        }
        for c in [chain, back] {
            if let Some(t) = TwoMeet::new(c) {
                return (Plan::TwoMeet(t), c.mirrored);
            }
        }
        (Plan::General, false)
    }

    /// The decomposition chosen for the model.
    pub fn decomposition(&self) -> &Decomposition {
        &self.decomposition
    }

    /// Whether to run the numeric search when the decomposition finds no
    /// exact solution (the default: yes).
    pub fn set_fallback(&mut self, on: bool) {
        self.fallback = on;
    }

    /// Solution `i` of the last [`IkSolver::solve`]: joint values within
    /// the limits, and how good it is. Sorted by the joint values.
    ///
    /// # Panics
    /// If `i` is not below the report's `solutions`.
    pub fn solution(&self, i: usize) -> (&[f64], &SolutionInfo) {
        let n = self.model.dof();
        (&self.qs[i * n..(i + 1) * n], &self.info[i])
    }

    /// Where the last [`IkSolver::solve`] found no solution: the joint
    /// values (within the limits) that come nearest the target, and their
    /// errors (the least-squares answer, for a target just out of reach).
    pub fn nearest(&self) -> Option<(&[f64], &SolutionInfo)> {
        self.nearest_info.as_ref().map(|i| (&self.nearest[..], i))
    }

    /// Every solution of `target` within the limits: by the
    /// decomposition where there is one (and, when it finds none and the
    /// fallback is on, by the numeric search), else by the numeric search;
    /// those `accept` refuses are left out (it is asked once per distinct
    /// solution). Allocates nothing.
    pub fn solve(&mut self, target: &IkTarget, accept: &mut dyn FnMut(&[f64]) -> bool) -> IkReport {
        self.qs.clear();
        self.info.clear();
        self.refused.clear();
        self.nearest_info = None;
        let mut refused = 0;
        let analytic = matches!(
            (&self.plan, target),
            (Plan::Position3(_), IkTarget::Position(_))
                | (Plan::Spherical(_) | Plan::TwoMeet(_), IkTarget::Pose(_))
        );
        let mut method = IkMethod::Numeric;
        if analytic {
            method = match self.plan {
                Plan::TwoMeet(_) => IkMethod::Search,
                _ => IkMethod::ClosedForm,
            };
            refused += self.analytic(target, accept);
            if self.info.is_empty() && self.fallback {
                refused += self.numeric(target, accept);
                if !self.info.is_empty() {
                    method = IkMethod::Fallback;
                }
            }
        } else {
            refused += self.numeric(target, accept);
        }
        self.sort();
        IkReport {
            method,
            solutions: self.info.len(),
            refused,
        }
    }

    fn analytic(&mut self, target: &IkTarget, accept: &mut dyn FnMut(&[f64]) -> bool) -> usize {
        let tol = self.tolerance.max(1e-9);
        let Some((count, chain)) = self.candidates(target, tol) else {
            return 0;
        };
        let n = self.model.dof();
        let mut refused = 0;
        let mut best = f64::INFINITY;
        for k in 0..count {
            let c = self.cand[k];
            let mq = match chain {
                Some(ch) => ch.model_q(&c.q),
                None => c.q,
            };
            let mut inside = true;
            for i in 0..n {
                match within(mq[i], self.limits[i]) {
                    Some(v) => self.q[i] = v,
                    None => {
                        inside = false;
                        self.q[i] = mq[i].clamp(self.limits[i].0, self.limits[i].1);
                    }
                }
            }
            let (mut pe, mut oe) = self.errors(target);
            if inside && pe.max(oe) >= self.tolerance && pe.max(oe) < 1e-4 {
                // Rounding near a singularity: a few Gauss-Newton steps.
                (pe, oe) = self.polish(target);
            }
            if !(inside && pe < self.tolerance && oe < self.tolerance) {
                if pe + oe < best {
                    best = pe + oe;
                    self.nearest.copy_from_slice(&self.q);
                    self.nearest_info = Some(SolutionInfo {
                        position_error_m: pe,
                        orientation_error_rad: oe,
                        singular: c.free,
                    });
                }
                continue;
            }
            refused += self.keep(pe, oe, c.free, accept);
        }
        if !self.info.is_empty() {
            self.nearest_info = None;
        }
        refused
    }

    /// The decomposition's candidates for `target` into `self.cand`: how
    /// many, and the chain they are in the joint order of (`None`: the
    /// model's); `None` when the plan does not solve this kind of target.
    #[inline]
    fn candidates(&mut self, target: &IkTarget, tol: f64) -> Option<(usize, Option<Chain>)> {
        match (&self.plan, target) {
            (Plan::Position3(p), IkTarget::Position(g)) => {
                let mut br = [super::geo::Branch::default(); 4];
                p.solve(g, tol, &mut br);
                for (c, b) in self.cand.iter_mut().zip(&br) {
                    c.q[..3].copy_from_slice(&b.q);
                    c.ls = b.ls;
                    c.free = b.free;
                }
                Some((4, None))
            }
            (Plan::Spherical(s), IkTarget::Pose(t)) => {
                let ct = s.chain.target(t);
                Some((s.solve(&ct, tol, &mut self.cand), Some(s.chain)))
            }
            (Plan::TwoMeet(m), IkTarget::Pose(t)) => {
                let ct = m.chain.target(t);
                let j = m.chain.model_joint(0);
                let (lo, hi) = self.limits[j];
                let range = if m.chain.mirrored {
                    (-hi, -lo)
                } else {
                    (lo, hi)
                };
                Some((m.solve(&ct, range, tol, &mut self.cand), Some(m.chain)))
            }
            _ => None,
        }
    }

    /// A few Gauss-Newton steps from `self.q`, for a candidate that
    /// rounding near a singularity left just outside the tolerance: its
    /// errors after them.
    #[inline]
    fn polish(&mut self, target: &IkTarget) -> (f64, f64) {
        self.start.copy_from_slice(&self.q);
        let opts = PoseIkOptions {
            max_iterations: 8,
            tolerance: 1e-14,
            ..self.opts
        };
        match target {
            IkTarget::Pose(t) => {
                self.model
                    .ik_pose(t, &self.start, &mut self.q, &mut self.jac, &opts)
            }
            IkTarget::Position(p) => (
                self.model
                    .ik_point(p, &self.start, &mut self.q, &mut self.jac, &opts),
                0.0,
            ),
        }
    }

    /// The errors of `self.q` against the target.
    fn errors(&self, target: &IkTarget) -> (f64, f64) {
        let tool = self.model.tool_pose(&self.q);
        match target {
            IkTarget::Pose(t) => super::pose_errors(&tool, t),
            IkTarget::Position(p) => ((tool.pos - p).norm(), 0.0),
        }
    }

    /// Keep `self.q` unless it is already there (or refused); returns 1
    /// when `accept` refuses it.
    fn keep(
        &mut self,
        pe: f64,
        oe: f64,
        singular: bool,
        accept: &mut dyn FnMut(&[f64]) -> bool,
    ) -> usize {
        let n = self.model.dof();
        let d = self.opts.distinct;
        let same = |s: &[f64]| s.iter().zip(&self.q).all(|(a, b)| (a - b).abs() <= d);
        if self.qs.chunks(n).any(same) || self.refused.chunks(n).any(same) {
            return 0;
        }
        if !accept(&self.q) {
            if self.refused.len() + n <= self.refused.capacity() {
                self.refused.extend_from_slice(&self.q);
            }
            return 1;
        }
        if self.info.len() < self.info.capacity() {
            self.qs.extend_from_slice(&self.q);
            self.info.push(SolutionInfo {
                position_error_m: pe,
                orientation_error_rad: oe,
                singular,
            });
        }
        0
    }

    fn numeric(&mut self, target: &IkTarget, accept: &mut dyn FnMut(&[f64]) -> bool) -> usize {
        let first = (self.opts.seed as usize).saturating_mul(self.opts.starts);
        let mut refused = 0;
        for k in 0..self.opts.starts {
            crate::sample::joint_sample(first + k, &self.limits, &mut self.start);
            let (pe, oe) = match target {
                IkTarget::Pose(t) => {
                    self.model
                        .ik_pose(t, &self.start, &mut self.q, &mut self.jac, &self.opts)
                }
                IkTarget::Position(p) => (
                    self.model
                        .ik_point(p, &self.start, &mut self.q, &mut self.jac, &self.opts),
                    0.0,
                ),
            };
            if pe < self.tolerance && oe < self.tolerance {
                refused += self.keep(pe, oe, false, accept);
            }
        }
        refused
    }

    /// Solutions in the lexical order of their joint values (insertion
    /// sort in place: a handful of rows).
    fn sort(&mut self) {
        let n = self.model.dof();
        let m = self.info.len();
        let less = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .is_some_and(std::cmp::Ordering::is_lt)
        };
        for i in 1..m {
            let mut j = i;
            while j > 0 && less(&self.qs[j * n..(j + 1) * n], &self.qs[(j - 1) * n..j * n]) {
                for c in 0..n {
                    self.qs.swap(j * n + c, (j - 1) * n + c);
                }
                self.info.swap(j, j - 1);
                j -= 1;
            }
        }
    }
}

/// `angle` or a whole number of turns more or less, whichever lies in
/// `[lo, hi]` (the one nearest `angle`).
fn within(angle: f64, (lo, hi): (f64, f64)) -> Option<f64> {
    const SLACK: f64 = 1e-12;
    let tau = std::f64::consts::TAU;
    if (lo - SLACK..=hi + SLACK).contains(&angle) {
        return Some(angle.clamp(lo, hi));
    }
    // The representative just above lo.
    let a = angle - ((angle - lo) / tau).floor() * tau;
    let a = if a - tau >= lo - SLACK { a - tau } else { a };
    (a <= hi + SLACK).then(|| a.clamp(lo, hi))
}
