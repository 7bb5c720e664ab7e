//! A whole screening run from its [`Settings`]: the request the CLI and the
//! Python bindings share, checked once here, and the [`Screening`] document
//! both of them emit.

use crate::{
    AssemblyResult, Class, Config, Error, Ranking, Settings, Task, Weights, classify,
    rank_accepted, screen_range,
};
use mrr_assembly::Enumeration;
use mrr_catalog::Catalog;
use mrr_kinematics::Pose;
use serde::{Deserialize, Serialize};

impl Settings {
    /// The default settings for screening every port assembly of `layout`
    /// (`mrr screen`'s defaults: 2048 samples, the task rows by joint
    /// count, the `back-seat` task points, collision checked, 5 cm voxels,
    /// near-singular below 0.01, the task's payload, the coarse stage on). `count` is 0 until
    /// [`screen`] fills it in.
    pub fn for_layout(layout: &str) -> Settings {
        let d = Config::default();
        Settings {
            layout: layout.to_owned(),
            samples: d.samples,
            task: None,
            task_points: "back-seat".to_owned(),
            collision: d.collision,
            voxel: d.voxel,
            near_singular: d.near_singular,
            payload_kg: None,
            coarse: crate::COARSE_SAMPLES,
            twist_search: false,
            count: 0,
        }
    }

    /// The screening configuration these settings ask for, with the task
    /// (its points, its base mountings, and its payload unless the
    /// settings name one) looked up in `cat`; `keep_samples` keeps
    /// per-sample data for a report's plots, and turns the coarse stage off
    /// (a report plots every assembly's full sample). The first setting out
    /// of range is the error, by its field name.
    pub fn config(&self, cat: &Catalog, keep_samples: bool) -> Result<Config, Error> {
        let bad = |name: &'static str, why: String| Err(Error::Config { name, why });
        if self.samples == 0 {
            return bad("samples", "at least 1".into());
        }
        if !(self.voxel.is_finite() && self.voxel > 0.0) {
            return bad("voxel", format!("{} must be a positive length", self.voxel));
        }
        if !(self.near_singular.is_finite() && (0.0..=1.0).contains(&self.near_singular)) {
            return bad(
                "near_singular",
                format!(
                    "{} must be an inverse condition number in [0, 1]",
                    self.near_singular
                ),
            );
        }
        let task = self.task_rows()?;
        let found = self.named_task(cat)?;
        let task_points = found.map_or_else(Vec::new, |t| {
            t.points
                .iter()
                .map(|p| (p.name.clone(), p.position))
                .collect()
        });
        let task_axes = found.map_or_else(Vec::new, |t| {
            t.points.iter().map(|p| (p.axis, p.tolerance)).collect()
        });
        let bases = found.map_or_else(Vec::new, |t| {
            t.bases
                .iter()
                .map(|b| (b.name.clone(), Pose::from_isometry(&b.pose)))
                .collect()
        });
        let obstacles = found.map_or_else(Vec::new, |t| {
            t.obstacles
                .iter()
                .map(|o| (o.name.clone(), o.shape, Pose::from_isometry(&o.pose)))
                .collect()
        });
        let payload_kg = self
            .payload_kg
            .or_else(|| found.and_then(|t| t.payload_kg))
            .unwrap_or(0.0);
        Ok(Config {
            samples: self.samples,
            task,
            near_singular: self.near_singular,
            voxel: self.voxel,
            collision: self.collision,
            task_points,
            task_axes,
            bases,
            obstacles,
            keep_samples,
            payload_kg,
            coarse: if keep_samples { 0 } else { self.coarse },
            twist_search: self.twist_search,
            ..Config::default()
        })
    }

    /// The task rows asked for: `None` (by joint count), position or pose.
    fn task_rows(&self) -> Result<Option<Task>, Error> {
        match self.task.as_deref() {
            None => Ok(None),
            Some("position") => Ok(Some(Task::Position)),
            Some("pose") => Ok(Some(Task::Pose)),
            Some(other) => Err(Error::Config {
                name: "task",
                why: format!("`{other}` is not `position` or `pose`"),
            }),
        }
    }

    /// The catalog task the task points name, `None` for `none`.
    fn named_task<'c>(&self, cat: &'c Catalog) -> Result<Option<&'c mrr_catalog::Task>, Error> {
        match self.task_points.as_str() {
            "none" => Ok(None),
            name => cat.tasks.get(name).map(Some).ok_or_else(|| Error::Config {
                name: "task_points",
                why: format!(
                    "the catalog has no task `{name}` (tasks: {}; or `none`)",
                    cat.tasks.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            }),
        }
    }
}

/// The result of screening a whole layout: `mrr screen --format json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Screening {
    /// Layout name.
    pub layout: String,
    /// Joint-space samples per assembly.
    pub samples: usize,
    /// What was asked for.
    pub settings: Settings,
    /// One per port assembly, in index order, classified.
    pub assemblies: Vec<AssemblyResult>,
    /// The kinematic equivalence classes.
    pub classes: Vec<Class>,
    /// The accepted assemblies ranked, when asked for ([`Screening::rank`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranking: Option<Ranking>,
}

impl Screening {
    /// Classify complete results (every index of the layout, in order;
    /// one run's, or merged shards'). Kept samples stay until
    /// [`Screening::drop_samples`].
    pub fn new(settings: Settings, mut assemblies: Vec<AssemblyResult>) -> Screening {
        let classes = classify(&mut assemblies);
        Screening {
            layout: settings.layout.clone(),
            samples: settings.samples,
            settings,
            assemblies,
            classes,
            ranking: None,
        }
    }

    /// Rank the accepted assemblies by `weights` ([`mod@crate::rank`]).
    pub fn rank(&mut self, weights: &Weights) {
        self.ranking = Some(rank_accepted(&self.assemblies, weights));
    }

    /// How many assemblies each inverse-kinematics family has
    /// ([`ik_families`]).
    pub fn ik_families(&self) -> std::collections::BTreeMap<&str, usize> {
        ik_families(&self.assemblies)
    }

    /// [`ik_summary`] of its assemblies.
    pub fn ik_summary(&self) -> String {
        ik_summary(&self.assemblies)
    }

    /// Drop the per-sample data a report's plots used.
    pub fn drop_samples(&mut self) {
        for r in &mut self.assemblies {
            r.samples.clear();
        }
    }
}

/// Screen every port assembly of `settings.layout` in `cat`
/// (`settings.count` is set to the layout's size); `progress` is called
/// once per assembly, from the worker threads.
pub fn screen(
    cat: &Catalog,
    mut settings: Settings,
    progress: &(dyn Fn() + Sync),
) -> Result<Screening, Error> {
    let e = Enumeration::new(cat, &settings.layout)?;
    let cfg = settings.config(cat, false)?;
    settings.count = e.len();
    let results = screen_range(&e, 0..e.len(), &cfg, progress)?;
    Ok(Screening::new(settings, results))
}

/// How many of `results` each inverse-kinematics family has
/// ([`AssemblyResult::ik_family`]), by family name.
pub fn ik_families(results: &[AssemblyResult]) -> std::collections::BTreeMap<&str, usize> {
    let mut n = std::collections::BTreeMap::new();
    for r in results {
        *n.entry(r.ik_family.as_str()).or_insert(0) += 1;
    }
    n
}

/// [`ik_families`] in a sentence: how many assemblies have a closed form,
/// how many a 1-D search, how many only the numeric search.
pub fn ik_summary(results: &[AssemblyResult]) -> String {
    let n = ik_families(results);
    let get = |f: &str| n.get(f).copied().unwrap_or(0);
    let closed: Vec<String> = ["position-3r", "spherical-wrist"]
        .iter()
        .filter(|f| get(f) > 0)
        .map(|f| format!("{f} {}", get(f)))
        .collect();
    let closed_n = get("position-3r") + get("spherical-wrist");
    format!(
        "inverse kinematics: {closed_n} of {} in closed form{}, {} by a 1-D search (two-intersecting), {} by the numeric search only (general)",
        results.len(),
        if closed.is_empty() {
            String::new()
        } else {
            format!(" ({})", closed.join(", "))
        },
        get("two-intersecting"),
        get("general")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_out_of_range_is_named() {
        let cat = mrr_catalog::embedded().unwrap();
        let base = Settings::for_layout("thesis");
        type Spoil = fn(&mut Settings);
        let cases: [(&str, Spoil); 5] = [
            ("samples", |s| s.samples = 0),
            ("voxel", |s| s.voxel = f64::NAN),
            ("near_singular", |s| s.near_singular = 2.0),
            ("task", |s| s.task = Some("twist".into())),
            ("task_points", |s| s.task_points = "moon".into()),
        ];
        for (field, spoil) in cases {
            let mut s = base.clone();
            spoil(&mut s);
            match s.config(&cat, false) {
                Err(Error::Config { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        assert!(base.config(&cat, false).is_ok());
    }

    #[test]
    fn a_whole_run_equals_the_classified_range() {
        let cat = mrr_catalog::embedded().unwrap();
        let mut s = Settings::for_layout("thesis");
        s.samples = 16;
        s.collision = false;
        s.task_points = "none".into();
        let whole = screen(&cat, s.clone(), &|| {}).unwrap();
        assert_eq!(whole.settings.count, 64);
        let e = Enumeration::new(&cat, "thesis").unwrap();
        let mut parts = screen_range(&e, 0..64, &s.config(&cat, false).unwrap(), &|| {}).unwrap();
        let classes = classify(&mut parts);
        assert_eq!(whole.classes.len(), classes.len());
        for (a, b) in whole.assemblies.iter().zip(&parts) {
            assert_eq!((a.index, &a.id, a.verdict), (b.index, &b.id, b.verdict));
        }
    }
}
