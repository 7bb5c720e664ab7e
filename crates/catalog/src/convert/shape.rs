//! Envelopes: cylinders, tubes and boxes.

use super::{Ctx, MM};
use crate::error::Problem;
use crate::model::Shape;
use crate::raw;
use nalgebra::Vector3;

impl Ctx<'_> {
    pub(super) fn shape(&mut self, field: &str, s: &raw::Shape) -> Shape {
        match *s {
            raw::Shape::Cylinder {
                diameter_mm,
                length_mm,
            } => Shape::Cylinder {
                radius: self.positive(
                    &format!("{field}.cylinder.diameter_mm"),
                    diameter_mm,
                    MM / 2.0,
                ),
                length: self.positive(&format!("{field}.cylinder.length_mm"), length_mm, MM),
            },
            raw::Shape::Tube {
                outer_diameter_mm,
                wall_mm,
                length_mm,
            } => {
                let outer_radius = self.positive(
                    &format!("{field}.tube.outer_diameter_mm"),
                    outer_diameter_mm,
                    MM / 2.0,
                );
                let wall = self.positive(&format!("{field}.tube.wall_mm"), wall_mm, MM);
                if wall >= outer_radius && outer_radius > 0.0 {
                    self.err(
                        &format!("{field}.tube.wall_mm"),
                        Problem::Structure {
                            message: "tube wall is thicker than the tube's radius".into(),
                        },
                    );
                }
                Shape::Tube {
                    outer_radius,
                    inner_radius: (outer_radius - wall).max(0.0),
                    length: self.positive(&format!("{field}.tube.length_mm"), length_mm, MM),
                }
            }
            raw::Shape::Box { size_mm } => {
                for (i, x) in size_mm.iter().enumerate() {
                    self.positive(&format!("{field}.box.size_mm[{i}]"), *x, MM);
                }
                Shape::Box {
                    size: Vector3::from(size_mm) * MM,
                }
            }
        }
    }
}
