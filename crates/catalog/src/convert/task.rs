//! Tasks: points, payload, base mountings and obstacles.

use super::{Ctx, MM};
use crate::error::Problem;
use crate::model::{Task, TaskBase, TaskObstacle, TaskPoint, Tolerance};
use crate::raw;

impl Ctx<'_> {
    pub fn task(&mut self, name: &str, t: &raw::Task) -> Task {
        let f = format!("tasks.{name}");
        if t.points.is_empty() {
            self.err(
                &format!("{f}.points"),
                Problem::WrongLength {
                    expected: 1,
                    found: 0,
                },
            );
        }
        let points = t
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| self.task_point(&format!("{f}.points[{i}]"), p))
            .collect();
        let payload_kg = t
            .payload_kg
            .map(|kg| self.non_negative(&format!("{f}.payload_kg"), kg, 1.0));
        self.unique_names(
            &format!("{f}.bases"),
            "base",
            t.bases.iter().map(|b| &b.name),
        );
        let bases = t
            .bases
            .iter()
            .enumerate()
            .map(|(i, b)| TaskBase {
                name: b.name.clone(),
                pose: self.pose_mm_deg(&format!("{f}.bases[{i}]"), b.position_mm, b.rpy_deg),
            })
            .collect();
        self.unique_names(
            &format!("{f}.obstacles"),
            "obstacle",
            t.obstacles.iter().map(|o| &o.name),
        );
        let obstacles = t
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let g = format!("{f}.obstacles[{i}]");
                TaskObstacle {
                    name: o.name.clone(),
                    shape: self.shape(&format!("{g}.shape"), &o.shape),
                    pose: self.pose_mm_deg(&g, o.position_mm, o.rpy_deg),
                }
            })
            .collect();
        Task {
            name: name.to_owned(),
            description: t.description.clone(),
            payload_kg,
            bases,
            obstacles,
            points,
        }
    }

    /// Task point `{g}`: its position, its axis and its tolerance.
    fn task_point(&mut self, g: &str, p: &raw::TaskPoint) -> TaskPoint {
        let tolerance = p
            .tolerance
            .as_ref()
            .map_or(Tolerance::DEFAULT, |t| Tolerance {
                position: self.positive(&format!("{g}.tolerance.position_mm"), t.position_mm, MM),
                angle: t.angle_deg.map_or(Tolerance::DEFAULT.angle, |a| {
                    self.positive(&format!("{g}.tolerance.angle_deg"), a, 1.0)
                        .to_radians()
                }),
            });
        TaskPoint {
            name: p.name.clone(),
            position: self.vec3(&format!("{g}.position_mm"), p.position_mm, MM),
            axis: p.axis.map(|a| self.unit(&format!("{g}.axis"), a)),
            tolerance,
        }
    }
}
