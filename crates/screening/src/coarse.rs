//! The coarse stage: the task rank over a few random samples first, so that
//! only assemblies that reach full rank get the full treatment.

use crate::sweep::{Plan, sample_sweep};
use crate::{AssemblyResult, Config, Stage, SweepFigures, Task};
use mrr_assembly::Assembly;
use mrr_kinematics::Model;

/// The coarse stage ([`crate::COARSE_SAMPLES`]): the task rank over
/// `cfg.coarse` uniformly random samples of the joint box (ChaCha8 seeded
/// by the index), stopping as soon as it reaches min(n, task rows). `None`
/// when it does (the assembly goes on to the full treatment); otherwise the
/// coarse record of a structurally singular assembly.
pub(crate) fn coarse(
    asm: &Assembly<'_>,
    index: u64,
    model: &Model,
    cfg: &Config,
) -> Option<AssemblyResult> {
    use rand::{RngExt, SeedableRng};
    let task = cfg.task.unwrap_or(Task::default_for(model.dof()));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(index);
    let draw = |_: usize, q: &mut [f64]| {
        for (qi, j) in q.iter_mut().zip(&model.joints) {
            *qi = rng.random_range(j.lower..=j.upper);
        }
    };
    let plan = Plan {
        samples: cfg.coarse,
        // Every coarse sample counts toward the chain's mobility.
        generic_samples: cfg.coarse,
        stop_at_full_rank: true,
        keep: false,
    };
    let mut sw = sample_sweep(model, task, cfg, plan, draw, None);
    if sw.stopped {
        return None;
    }
    let sweep = SweepFigures {
        generic_rank: sw.generic_rank,
        task_rank: sw.task_rank,
        manipulability: sw.manipulability(cfg.coarse, cfg),
        reach: sw.reach,
        voxels: sw.voxels.len(),
        voxel: cfg.voxel,
    };
    Some(AssemblyResult::pending(
        asm,
        index,
        model,
        (Stage::Coarse, cfg.coarse),
        task,
        sweep,
    ))
}
