//! The joint-space sweep: at every sample the task Jacobian's singular
//! values, the reach from the first axis, the occupied voxel and, with a
//! collider, the contacts. The full treatment sweeps a Halton sample; the
//! coarse stage sweeps random samples of the same box and stops as soon as
//! the task rank is full.

use crate::{Collider, Config, Manipulability, SamplePoint, Stats, Task, rank, singular_values};
use mrr_kinematics::Model;
use nalgebra::{Matrix6xX, Vector3};
use std::collections::HashSet;

/// Distance of `p` from the line through `o` along unit `u`.
pub(crate) fn line_distance(p: &Vector3<f64>, o: &Vector3<f64>, u: &Vector3<f64>) -> f64 {
    let d = p - o;
    (d - u * u.dot(&d)).norm()
}

/// How a sweep runs: how many samples, over how many of them the full
/// Jacobian's rank is taken, whether it stops at full task rank, and
/// whether it keeps per-sample data.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plan {
    /// Samples to draw.
    pub samples: usize,
    /// The full Jacobian's rank is taken over the first this many samples.
    pub generic_samples: usize,
    /// Stop as soon as the task rank reaches min(n, task rows).
    pub stop_at_full_rank: bool,
    /// Keep a [`SamplePoint`] per sample.
    pub keep: bool,
}

/// What the joint-space sample of one assembly gave.
pub(crate) struct SampleSweep {
    pub manip: Vec<f64>,
    pub invc: Vec<f64>,
    pub generic_rank: usize,
    pub task_rank: usize,
    pub near: usize,
    pub free: usize,
    pub floor: usize,
    pub obstacle: usize,
    pub parts: usize,
    pub reach: f64,
    pub voxels: HashSet<[i64; 3]>,
    pub kept: Vec<SamplePoint>,
    /// The sweep stopped early at full task rank ([`Plan::stop_at_full_rank`]).
    pub stopped: bool,
}

impl SampleSweep {
    fn new(samples: usize) -> SampleSweep {
        SampleSweep {
            manip: Vec::with_capacity(samples),
            invc: Vec::with_capacity(samples),
            generic_rank: 0,
            task_rank: 0,
            near: 0,
            free: 0,
            floor: 0,
            obstacle: 0,
            parts: 0,
            reach: 0.0,
            voxels: HashSet::with_capacity(samples),
            kept: Vec::new(),
            stopped: false,
        }
    }

    /// The singular-value statistics over `samples` samples.
    pub(crate) fn manipulability(&mut self, samples: usize, cfg: &Config) -> Manipulability {
        Manipulability {
            manipulability: Stats::of(&mut self.manip),
            inverse_condition: Stats::of(&mut self.invc),
            near_singular_fraction: self.near as f64 / samples as f64,
            near_singular_threshold: cfg.near_singular,
        }
    }
}

/// Every sample `draw` gives (`draw(s, q)` fills sample `s`): singular
/// values of the task Jacobian (and, over the first
/// `plan.generic_samples`, of the full one), reach from the first axis,
/// occupied voxels, and contacts when a collider is given.
pub(crate) fn sample_sweep(
    model: &Model,
    task: Task,
    cfg: &Config,
    plan: Plan,
    mut draw: impl FnMut(usize, &mut [f64]),
    mut collider: Option<&mut Collider>,
) -> SampleSweep {
    let n = model.dof();
    let k = task.rows().min(n);
    let mut q = vec![0.0; n];
    let mut jac = Matrix6xX::zeros(n);
    let mut sv = vec![0.0; k];
    let mut sv6 = vec![0.0; n.min(6)];
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
    model.axes(&q, &mut axes);
    let (o1, u1) = axes[0];
    let mut sw = SampleSweep::new(plan.samples);
    for s in 0..plan.samples {
        draw(s, &mut q);
        let tool = model.jacobian(&q, &mut jac);
        singular_values(&jac, task, &mut sv);
        sw.task_rank = sw.task_rank.max(rank(&sv, cfg.rank_tolerance));
        if plan.stop_at_full_rank && sw.task_rank >= k {
            sw.stopped = true;
            return sw;
        }
        // The chain's mobility is generic after a few samples.
        if s < plan.generic_samples {
            // For the pose task the task rows are all six: the same values.
            if task != Task::Pose {
                singular_values(&jac, Task::Pose, &mut sv6);
            } else {
                let m = sv6.len();
                sv6.copy_from_slice(&sv[..m]);
            }
            sw.generic_rank = sw.generic_rank.max(rank(&sv6, cfg.rank_tolerance));
        }
        let w: f64 = sv.iter().product();
        let ic = if sv[0] > 0.0 { sv[k - 1] / sv[0] } else { 0.0 };
        if ic < cfg.near_singular {
            sw.near += 1;
        }
        sw.manip.push(w);
        sw.invc.push(ic);
        sw.reach = sw.reach.max(line_distance(&tool.pos, &o1, &u1));
        sw.voxels
            .insert([0, 1, 2].map(|i| (tool.pos[i] / cfg.voxel).floor() as i64));
        let contacts = collider.as_deref_mut().map(|c| c.contacts(model, &q));
        let (floor, parts, obstacle) = contacts.map_or((false, false, false), |c| {
            (c.floor.is_some(), c.parts.is_some(), c.obstacle.is_some())
        });
        sw.floor += usize::from(floor);
        sw.parts += usize::from(parts);
        sw.obstacle += usize::from(obstacle);
        let is_free = !(floor || parts || obstacle);
        sw.free += usize::from(is_free);
        if plan.keep {
            sw.kept.push(SamplePoint {
                tool: [tool.pos.x, tool.pos.y, tool.pos.z],
                manipulability: w,
                inverse_condition: ic,
                free: is_free,
            });
        }
    }
    sw
}
