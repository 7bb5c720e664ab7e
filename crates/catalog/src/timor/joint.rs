//! Joints between two bodies of a module: type, poses, limits and drive.

use super::json::{Kind, Value};
use super::reader::{Obj, Reader};
use crate::error::{Problem, Source};
use nalgebra::Matrix4;
use std::collections::BTreeMap;

/// How a joint moves its child body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// About the joint frame's z (also `continuous`, `revolute_active`).
    Revolute,
    /// Along the joint frame's z (also `prismatic_active`).
    Prismatic,
    /// Rigid.
    Fixed,
}

impl JointType {
    /// The name Timor writes.
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
        }
    }
}

/// A joint between two bodies of one module.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Unique within its module.
    pub id: String,
    /// Type.
    pub kind: JointType,
    /// Index of the parent body in the module's `bodies`.
    pub parent: usize,
    /// Index of the child body.
    pub child: usize,
    /// The joint frame in the parent body's frame (`poseParent`).
    pub parent_pose: Matrix4<f64>,
    /// The child body's frame in the joint frame (`poseChild`).
    pub child_pose: Matrix4<f64>,
    /// Lower position limit, rad or m (may be -inf).
    pub lower: f64,
    /// Upper position limit, rad or m (may be inf).
    pub upper: f64,
    /// Velocity limit, rad/s or m/s (may be inf).
    pub velocity: f64,
    /// Acceleration limit (may be inf).
    pub acceleration: f64,
    /// Peak torque or force, N m or N (may be inf).
    pub peak_torque: f64,
    /// Gear ratio, input over output speed.
    pub gear_ratio: f64,
    /// Motor (rotor) inertia, kg m^2.
    pub motor_inertia: f64,
    /// Coulomb friction, N m.
    pub friction_coulomb: f64,
    /// Viscous friction, N m s/rad.
    pub friction_viscous: f64,
    /// Where it is defined.
    pub source: Source,
}

impl Joint {
    /// A fixed joint from body `parent` to body `child`, the two poses the
    /// identity, with Timor's defaults for what a fixed joint never uses
    /// (unbounded limits, gear ratio 1, no motor, no friction).
    pub fn fixed(id: String, parent: usize, child: usize, source: Source) -> Joint {
        Joint {
            id,
            kind: JointType::Fixed,
            parent,
            child,
            parent_pose: Matrix4::identity(),
            child_pose: Matrix4::identity(),
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            acceleration: f64::INFINITY,
            peak_torque: f64::INFINITY,
            gear_ratio: 1.0,
            motor_inertia: 0.0,
            friction_coulomb: 0.0,
            friction_viscous: 0.0,
            source,
        }
    }
}

impl Reader<'_> {
    pub(super) fn joint(
        &mut self,
        v: &Value,
        path: &str,
        bodies: &BTreeMap<String, usize>,
        bodies_ok: bool,
    ) -> Option<Joint> {
        let o = self.object(
            v,
            path,
            &[
                "ID",
                "parent",
                "child",
                "type",
                "passive",
                "poseParent",
                "poseChild",
                "limits",
                "gearRatio",
                "motorInertia",
                "frictionCoulomb",
                "frictionViscous",
            ],
        )?;
        let id = o.req(self, "ID").and_then(|x| self.id(x, &o.field("ID")));
        let parent = self.joint_body(&o, "parent", bodies, bodies_ok);
        let child = self.joint_body(&o, "child", bodies, bodies_ok);
        let kind = self.joint_type(&o);
        self.not_passive(&o);
        let parent_pose = self.joint_pose(&o, "poseParent");
        let child_pose = self.joint_pose(&o, "poseChild");
        // The defaults until the file says otherwise.
        let mut joint = Joint::fixed(String::new(), 0, 0, self.at(v, path));
        let mut ok = true;
        if let Some(lv) = o.req(self, "limits") {
            ok &= self.limits(lv, &o.field("limits"), &mut joint);
        }
        ok &= self.drive(&o, &mut joint);
        joint.id = id?;
        joint.kind = kind?;
        joint.parent = parent?;
        joint.child = child?;
        joint.parent_pose = parent_pose?;
        joint.child_pose = child_pose?;
        ok.then_some(joint)
    }

    /// The index of the body `key` (`parent` or `child`) names.
    fn joint_body(
        &mut self,
        o: &Obj<'_>,
        key: &str,
        bodies: &BTreeMap<String, usize>,
        bodies_ok: bool,
    ) -> Option<usize> {
        let x = o.req(self, key)?;
        let name = self.id(x, &o.field(key))?;
        match bodies.get(&name) {
            Some(&i) => Some(i),
            None if !bodies_ok => None, // a follow-on of the body's own error
            None => {
                self.parse(
                    x,
                    &o.field(key),
                    &format!("no body `{name}` in this module"),
                );
                None
            }
        }
    }

    fn joint_type(&mut self, o: &Obj<'_>) -> Option<JointType> {
        let x = o.req(self, "type")?;
        let s = self.string(x, &o.field("type"))?;
        match s.as_str() {
            "revolute" | "continuous" | "revolute_active" => Some(JointType::Revolute),
            "prismatic" | "prismatic_active" => Some(JointType::Prismatic),
            "fixed" => Some(JointType::Fixed),
            other => {
                self.invalid(
                    x,
                    &o.field("type"),
                    other,
                    "`revolute`, `prismatic` or `fixed`",
                );
                None
            }
        }
    }

    /// A joint marked passive is refused.
    fn not_passive(&mut self, o: &Obj<'_>) {
        if let Some(x) = o.opt("passive") {
            let passive = match &x.kind {
                Kind::Bool(b) => *b,
                Kind::String(s) => s == "True" || s == "true",
                _ => false,
            };
            if passive {
                self.parse(
                    x,
                    &o.field("passive"),
                    "passive joints are not supported (Timor refuses them too)",
                );
            }
        }
    }

    /// `poseParent` or `poseChild`: the identity where it is not given.
    fn joint_pose(&mut self, o: &Obj<'_>, key: &str) -> Option<Matrix4<f64>> {
        match o.opt(key) {
            Some(x) => self.pose(x, &o.field(key)),
            None => Some(Matrix4::identity()),
        }
    }

    /// The `limits` object into `joint`; whether it was valid.
    fn limits(&mut self, lv: &Value, lf: &str, joint: &mut Joint) -> bool {
        let Some(l) = self.object(
            lv,
            lf,
            &[
                "positionLower",
                "positionUpper",
                "lower",
                "upper",
                "peakTorque",
                "velocity",
                "acceleration",
            ],
        ) else {
            return false;
        };
        let mut ok = true;
        let bound = |r: &mut Self, keys: [&str; 2]| -> Option<f64> {
            match keys.iter().find_map(|k| l.opt(k).map(|v| (k, v))) {
                Some((k, v)) => r.number(v, &l.field(k)),
                None => {
                    r.parse(lv, lf, &format!("missing field `{}`", keys[0]));
                    None
                }
            }
        };
        match (
            bound(self, ["positionLower", "lower"]),
            bound(self, ["positionUpper", "upper"]),
        ) {
            (Some(lo), Some(hi)) if lo < hi => (joint.lower, joint.upper) = (lo, hi),
            (Some(lo), Some(hi)) => {
                self.push(
                    lv,
                    lf,
                    Problem::EmptyRange {
                        lower: lo,
                        upper: hi,
                    },
                );
                ok = false;
            }
            _ => ok = false,
        }
        for (key, out) in [
            ("peakTorque", &mut joint.peak_torque),
            ("velocity", &mut joint.velocity),
            ("acceleration", &mut joint.acceleration),
        ] {
            if let Some(x) = l.opt(key) {
                match self.positive_or_inf(x, &l.field(key)) {
                    Some(val) => *out = val,
                    None => ok = false,
                }
            }
        }
        ok
    }

    /// The gear ratio, motor inertia and friction into `joint`; whether they
    /// were valid.
    fn drive(&mut self, o: &Obj<'_>, joint: &mut Joint) -> bool {
        let mut ok = true;
        if let Some(x) = o.opt("gearRatio") {
            match self.positive(x, &o.field("gearRatio")) {
                Some(g) => joint.gear_ratio = g,
                None => ok = false,
            }
        }
        for (key, out) in [
            ("motorInertia", &mut joint.motor_inertia),
            ("frictionCoulomb", &mut joint.friction_coulomb),
            ("frictionViscous", &mut joint.friction_viscous),
        ] {
            if let Some(x) = o.opt(key) {
                match self.non_negative(x, &o.field(key), true) {
                    Some(val) => *out = val,
                    None => ok = false,
                }
            }
        }
        ok
    }

    fn positive_or_inf(&mut self, v: &Value, field: &str) -> Option<f64> {
        let x = self.number(v, field)?;
        if x <= 0.0 {
            self.push(v, field, Problem::NotPositive { value: x });
            return None;
        }
        Some(x)
    }
}
