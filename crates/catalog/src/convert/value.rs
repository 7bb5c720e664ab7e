//! Scalars, vectors, ranges and frames: finite, in range and plausible.

use super::{Ctx, MM};
use crate::error::Problem;
use nalgebra::{Isometry3, Vector3};

impl Ctx<'_> {
    pub(super) fn finite(&mut self, field: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.err(field, Problem::NotFinite { value: v });
            false
        }
    }

    /// `v * scale`, which must be finite, > 0 and plausible.
    pub(super) fn positive(&mut self, field: &str, v: f64, scale: f64) -> f64 {
        if self.finite(field, v) {
            if v <= 0.0 {
                self.err(field, Problem::NotPositive { value: v });
            } else {
                self.plausible(field, v);
            }
        }
        v * scale
    }

    /// `v * scale`, which must be finite, >= 0 and plausible.
    pub(super) fn non_negative(&mut self, field: &str, v: f64, scale: f64) -> f64 {
        if self.finite(field, v) {
            if v < 0.0 {
                self.err(field, Problem::Negative { value: v });
            } else {
                self.plausible(field, v);
            }
        }
        v * scale
    }

    /// A value beyond anything a module of a modular arm has is a typo (a
    /// mass of 1e300 kg), refused with the limit for its unit.
    pub(super) fn plausible(&mut self, field: &str, v: f64) {
        let name = field.rsplit('.').next().unwrap_or(field);
        let name = name.split('[').next().unwrap_or(name);
        if let Some(&(_, max, unit)) = PLAUSIBLE.iter().find(|(suffix, ..)| name.ends_with(suffix))
        {
            if v.abs() > max {
                self.err(
                    field,
                    Problem::Implausible {
                        value: v,
                        max,
                        unit,
                    },
                );
            }
        } else if name == "ratio" && v > 1.0e4 {
            let (max, unit) = (1.0e4, "");
            self.err(
                field,
                Problem::Implausible {
                    value: v,
                    max,
                    unit,
                },
            );
        }
    }

    pub(super) fn vec3(&mut self, field: &str, v: [f64; 3], scale: f64) -> Vector3<f64> {
        for (i, x) in v.iter().enumerate() {
            let f = format!("{field}[{i}]");
            if self.finite(&f, *x) {
                self.plausible(&f, *x);
            }
        }
        Vector3::from(v) * scale
    }

    pub(super) fn unit(&mut self, field: &str, v: [f64; 3]) -> Vector3<f64> {
        let u = self.vec3(field, v, 1.0);
        let n = u.norm();
        if !n.is_finite() || (n - 1.0).abs() > 1e-6 {
            self.err(field, Problem::NotUnitVector { value: v });
            return Vector3::z();
        }
        u / n
    }

    pub(super) fn angle_range(&mut self, field: &str, r: [f64; 2]) -> (f64, f64) {
        let ok =
            self.finite(&format!("{field}[0]"), r[0]) & self.finite(&format!("{field}[1]"), r[1]);
        if ok && r[0] >= r[1] {
            self.err(
                field,
                Problem::EmptyRange {
                    lower: r[0],
                    upper: r[1],
                },
            );
        }
        (r[0].to_radians(), r[1].to_radians())
    }

    pub(super) fn twist(&mut self, field: &str, deg: f64) -> f64 {
        self.finite(field, deg);
        deg.to_radians()
    }

    /// Reports each entry of list `{list}` whose name an earlier entry has.
    pub(super) fn unique_names<'a>(
        &mut self,
        list: &str,
        kind: &'static str,
        names: impl Iterator<Item = &'a String>,
    ) {
        let mut seen: Vec<&str> = Vec::new();
        for (i, name) in names.enumerate() {
            if let Some(first) = seen.iter().position(|n| n == name) {
                self.err(
                    &format!("{list}[{i}].name"),
                    Problem::Duplicate {
                        kind,
                        name: name.clone(),
                        first: format!("{list}[{first}]"),
                    },
                );
            }
            seen.push(name);
        }
    }

    /// A frame from `{g}.position_mm` and `{g}.rpy_deg` (URDF's roll, pitch,
    /// yaw: R = Rz(yaw) Ry(pitch) Rx(roll)).
    pub(super) fn pose_mm_deg(
        &mut self,
        g: &str,
        position_mm: [f64; 3],
        rpy_deg: [f64; 3],
    ) -> Isometry3<f64> {
        let pos = self.vec3(&format!("{g}.position_mm"), position_mm, MM);
        let rpy = self.vec3(&format!("{g}.rpy_deg"), rpy_deg, 1.0_f64.to_radians());
        Isometry3::from_parts(
            nalgebra::Translation3::from(pos),
            nalgebra::UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
        )
    }
}

/// The largest plausible value by field-name unit: ten times anything a
/// module of a modular arm plausibly has (the thesis's largest joint is
/// 8.6 kg, 196 N m, 3.3e4 N m/rad, a metre long).
const PLAUSIBLE: [(&str, f64, &str); 10] = [
    // Bearing load ratings are in kg-force, far above any mass.
    ("_load_kg", 1.0e5, "kg"),
    ("_kg", 1.0e3, "kg"),
    ("_mm", 1.0e4, "mm"),
    ("_nm", 1.0e5, "N m"),
    ("_nms", 1.0e4, "N m s/rad"),
    ("_nm_per_rad", 1.0e8, "N m/rad"),
    ("_nm_per_rad3", 1.0e12, "N m/rad^3"),
    ("_rpm", 1.0e5, "rpm"),
    ("_kgm2", 1.0e2, "kg m^2"),
    ("_deg", 1.0e4, "deg"),
];
