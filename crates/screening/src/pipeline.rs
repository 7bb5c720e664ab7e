//! One assembly's screening, at each base, and a range of them in parallel.

use crate::coarse::coarse;
use crate::collide::ranges::joint_ranges;
use crate::judge::judge;
use crate::sweep::{Plan, line_distance, sample_sweep};
use crate::task::reach_task;
use crate::torque::torque_sweep;
use crate::twists::search_twists;
use crate::{
    AssemblyResult, Collider, Config, Error, FloorContact, ObstacleContact, PointGoal, Stage,
    SweepFigures, Task, TaskResult,
};
use mrr_assembly::{Assembly, Enumeration};
use mrr_dynamics::{Payload, Rigid};
use mrr_kinematics::sample::{self, joint_sample};
use mrr_kinematics::{Model, Pose};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Screen one assembly (its verdict and class are completed by [`crate::classify`]).
pub fn screen_assembly(
    asm: &Assembly<'_>,
    index: u64,
    cfg: &Config,
) -> Result<AssemblyResult, Error> {
    cfg.check()?;
    let model = Model::new(asm)?;
    let n = model.dof();
    if n > sample::PRIMES.len() {
        return Err(Error::Config {
            name: "joints",
            why: format!(
                "{n} joints; the Halton sample covers at most {}",
                sample::PRIMES.len()
            ),
        });
    }
    if cfg.coarse > 0
        && let Some(r) = coarse(asm, index, &model, cfg)
    {
        return Ok(r);
    }
    if cfg.bases.is_empty() {
        return Ok(screen_at(asm, index, &model, cfg, None));
    }
    // The first base under which the assembly is not rejected, else the
    // first base's record.
    let mut first = None;
    for (name, base) in &cfg.bases {
        let r = screen_at(asm, index, &model, cfg, Some((name, base)));
        if !judge(&r).reject {
            return Ok(r);
        }
        first.get_or_insert(r);
    }
    first.ok_or(Error::Config {
        name: "bases",
        why: "no base to screen at".into(),
    })
}

/// The task in the root frame of one base mounting: the pose of the root
/// frame in the task's frame, the task points, their goals and the
/// obstacles.
struct TaskFrame {
    pose: Pose,
    points: Vec<(String, Vector3<f64>)>,
    goals: Vec<PointGoal>,
    obstacles: Vec<(mrr_kinematics::Shape, Pose)>,
}

impl TaskFrame {
    /// The task of `cfg` seen from a root frame at `pose`.
    fn new(cfg: &Config, pose: Pose) -> TaskFrame {
        let points: Vec<(String, Vector3<f64>)> = cfg
            .task_points
            .iter()
            .map(|(name, p)| (name.clone(), pose.rot.transpose() * (p - pose.pos)))
            .collect();
        // Their axes and tolerances, the axes in the root frame too.
        let goals = (0..points.len())
            .map(|i| {
                let (axis, tol) = cfg
                    .task_axes
                    .get(i)
                    .copied()
                    .unwrap_or((None, mrr_catalog::Tolerance::DEFAULT));
                (axis.map(|a| pose.rot.transpose() * a), tol)
            })
            .collect();
        let to_root = pose.inverse();
        let obstacles = cfg
            .obstacles
            .iter()
            .map(|(_, shape, frame)| (*shape, to_root * *frame))
            .collect();
        TaskFrame {
            pose,
            points,
            goals,
            obstacles,
        }
    }
}

/// What meets what at the home pose (all `None` without a collider).
struct Home {
    floor: Option<FloorContact>,
    parts: Option<[String; 2]>,
    obstacle: Option<ObstacleContact>,
}

impl Home {
    fn at(model: &Model, collider: Option<&mut Collider>, cfg: &Config) -> Home {
        let zero = vec![0.0; model.dof()];
        let home = collider.map(|c| c.contacts(model, &zero));
        let name = |p: usize| model.parts[p].name.clone();
        Home {
            floor: home.and_then(|h| h.floor).map(|(p, depth)| FloorContact {
                part: name(p),
                depth_m: depth,
            }),
            parts: home.and_then(|h| h.parts).map(|(a, b)| [name(a), name(b)]),
            obstacle: home.and_then(|h| h.obstacle).map(|(p, o)| ObstacleContact {
                part: name(p),
                obstacle: cfg.obstacles[o].0.clone(),
            }),
        }
    }

    fn collides(&self) -> bool {
        self.floor.is_some() || self.parts.is_some() || self.obstacle.is_some()
    }
}

/// The reach, at least the distance of every task point reached (a tool
/// position the sample may have missed), and its margin beyond the
/// farthest task point, both from the first joint axis.
fn reach_and_margin(
    model: &Model,
    points: &[(String, Vector3<f64>)],
    task: &TaskResult,
    sampled: f64,
) -> (f64, Option<f64>) {
    let n = model.dof();
    let mut axes = vec![(Vector3::zeros(), Vector3::z()); n];
    model.axes(&vec![0.0; n], &mut axes);
    let (o1, u1) = axes[0];
    let dist: Vec<f64> = points
        .iter()
        .map(|(_, p)| line_distance(p, &o1, &u1))
        .collect();
    let reach = task
        .points
        .iter()
        .zip(&dist)
        .filter(|(p, _)| p.reachable)
        .fold(sampled, |r, (_, d)| r.max(*d));
    let margin = dist.iter().copied().reduce(f64::max).map(|far| reach - far);
    (reach, margin)
}

/// The rigid-body model with the payload, gravity along the task frame's
/// -z, in the root frame at `pose`.
fn rigid_at(model: &Model, cfg: &Config, pose: &Pose) -> Rigid {
    let payload = (cfg.payload_kg > 0.0).then(|| Payload::point(cfg.payload_kg));
    let mut rigid = Rigid::new(model, payload.as_ref());
    let g = rigid.gravity();
    rigid.set_gravity(pose.rot.transpose() * g);
    rigid
}

/// Screen one assembly with its base flange at `base` (name, its frame in
/// the task's frame, whose z = 0 is the floor) or, without one, standing
/// on the floor at the task frame's origin.
fn screen_at(
    asm: &Assembly<'_>,
    index: u64,
    model: &Model,
    cfg: &Config,
    base: Option<(&String, &Pose)>,
) -> AssemblyResult {
    let frame = TaskFrame::new(cfg, base.map_or(Pose::IDENTITY, |b| *b.1));
    let task = cfg.task.unwrap_or(Task::default_for(model.dof()));
    let mut collider = cfg.collision.then(|| {
        Collider::new(model, cfg.margin)
            .with_base(&frame.pose)
            .with_obstacles(&frame.obstacles)
    });
    let limits: Vec<(f64, f64)> = model.limits().collect();
    let plan = Plan {
        samples: cfg.samples,
        generic_samples: 32,
        stop_at_full_rank: false,
        keep: cfg.keep_samples,
    };
    let halton = |s: usize, q: &mut [f64]| joint_sample(s, &limits, q);
    let mut sw = sample_sweep(model, task, cfg, plan, halton, collider.as_mut());
    let home = Home::at(model, collider.as_mut(), cfg);
    let home_collides = home.collides();
    let joint_ranges = joint_ranges(model, collider.as_mut(), home_collides, cfg.range_step);
    let mut rigid = rigid_at(model, cfg, &frame.pose);
    let torque = torque_sweep(model, &mut rigid, cfg);
    let goals = (&frame.points[..], &frame.goals[..]);
    let task_result = reach_task(model, collider.as_mut(), &mut rigid, goals, task);
    let (reach, reach_margin_m) = reach_and_margin(model, &frame.points, &task_result, sw.reach);
    let samples = cfg.samples as f64;
    // Not checked is not "free": no figure without the check.
    let fraction = |count: usize| cfg.collision.then(|| count as f64 / samples);
    AssemblyResult {
        base: base.map(|b| b.0.clone()),
        reach_margin_m,
        collision_free_fraction: fraction(sw.free),
        floor_contact_fraction: fraction(sw.floor),
        obstacle_contact_fraction: fraction(sw.obstacle).filter(|_| !cfg.obstacles.is_empty()),
        self_collision_fraction: fraction(sw.parts),
        home_collides: cfg.collision.then_some(home_collides),
        home_floor: home.floor,
        home_obstacle: home.obstacle,
        home_parts: home.parts,
        joint_ranges: Some(joint_ranges),
        task: Some(task_result),
        torque: Some(torque),
        samples: std::mem::take(&mut sw.kept),
        ..AssemblyResult::pending(
            asm,
            index,
            model,
            (Stage::Full, cfg.samples),
            task,
            SweepFigures {
                generic_rank: sw.generic_rank,
                task_rank: sw.task_rank,
                manipulability: sw.manipulability(cfg.samples, cfg),
                reach,
                voxels: sw.voxels.len(),
                voxel: cfg.voxel,
            },
        )
    }
}

/// Screen the assemblies `range` of a layout in parallel (rayon), calling
/// `progress` once per assembly done. Results come back in index order,
/// unclassified.
pub fn screen_range(
    e: &Enumeration<'_>,
    range: std::ops::Range<u64>,
    cfg: &Config,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<AssemblyResult>, Error> {
    let end = range.end.min(e.len());
    (range.start.min(end)..end)
        .into_par_iter()
        .map(|i| {
            let asm = e.get(i)?;
            let mut r = screen_assembly(&asm, i, cfg);
            if cfg.twist_search
                && let Ok(got) = &r
                && got.stage == Stage::Full
                && judge(got).reject
            {
                r = r.and_then(|got| search_twists(e, i, got, cfg));
            }
            progress();
            r
        })
        .collect()
}

/// The ids of a layout's assemblies that are not structurally singular
/// (their task rank is full somewhere in the workspace), in index order:
/// the set the controller tests run on. Samples 64 poses each, without the
/// collision check.
pub fn regular_ids(e: &Enumeration<'_>) -> Result<Vec<String>, Error> {
    let cfg = Config {
        samples: 64,
        collision: false,
        ..Default::default()
    };
    Ok(screen_range(e, 0..e.len(), &cfg, &|| {})?
        .into_iter()
        .filter(|r| !r.structurally_singular)
        .map(|r| r.id)
        .collect())
}
