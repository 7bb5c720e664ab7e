//! Joint modules: motor, harmonic drive, bearing, output, masses, housing
//! and ports.

use super::{Ctx, MM, RPM};
use crate::error::Problem;
use crate::model::{
    Bearing, Driver, HarmonicDrive, JointSpec, Module, Motor, Output, Port, Role, Shape, Side,
};
use crate::raw;

/// A joint's masses: rotational, pivotal, the rotor's, the module's (the
/// rotational mass, else the pivotal) and the bracket's (their difference).
struct JointMass {
    rotational: Option<f64>,
    pivotal: Option<f64>,
    rotor: f64,
    module: f64,
    bracket: f64,
}

impl Ctx<'_> {
    pub fn joint(&mut self, name: &str, j: &raw::Joint) -> Module {
        let f = format!("joints.{name}");
        let motor = self.motor(&format!("{f}.motor"), &j.motor);
        let drive = self.harmonic_drive(&format!("{f}.harmonic_drive"), &j.harmonic_drive);
        let bearing = j
            .bearing
            .as_ref()
            .map(|b| self.bearing(&format!("{f}.bearing"), b));
        let driver = j.driver.as_ref().map(|d| Driver {
            power_input_vac: d.power_input_vac.clone(),
            control_modes: d.control_modes.clone(),
            feedback: d.feedback.clone(),
        });
        let output = self.output(&format!("{f}.output"), &j.output);
        let mass = self.joint_mass(&format!("{f}.mass"), &j.mass);
        let (envelope, rotor_length) = self.housing(&f, j);
        let ports = self.joint_ports(&f, &j.ports, mass.bracket);
        Module {
            name: name.to_owned(),
            family: j.family.clone().unwrap_or_else(|| "mrr".into()),
            description: j.description.clone(),
            role: Role::Joint,
            envelope,
            mass: mass.module,
            joint: Some(JointSpec {
                motor,
                drive,
                bearing,
                driver,
                output,
                mass_rotational: mass.rotational,
                mass_pivotal: mass.pivotal,
                rotor_mass: mass.rotor,
                rotor_length,
            }),
            tcp: None,
            ports,
            source: self.at(&f),
        }
    }

    /// The motor `{mf}`: ratings, rotor inertia and friction.
    fn motor(&mut self, mf: &str, m: &raw::Motor) -> Motor {
        let motor = Motor {
            model: m.model.clone(),
            rated_torque: self.positive(&format!("{mf}.rated_torque_nm"), m.rated_torque_nm, 1.0),
            rated_speed: self.positive(&format!("{mf}.rated_speed_rpm"), m.rated_speed_rpm, RPM),
            rated_power: self.positive(&format!("{mf}.rated_power_w"), m.rated_power_w, 1.0),
            peak_torque: self.positive(&format!("{mf}.peak_torque_nm"), m.peak_torque_nm, 1.0),
            rotor_inertia: self.positive(
                &format!("{mf}.rotor_inertia_kgm2"),
                m.rotor_inertia_kgm2,
                1.0,
            ),
            viscous_friction: self.non_negative(
                &format!("{mf}.viscous_friction_nms"),
                m.viscous_friction_nms,
                1.0,
            ),
            coulomb_friction: self.non_negative(
                &format!("{mf}.coulomb_friction_nm"),
                m.coulomb_friction_nm,
                1.0,
            ),
            stribeck_friction: self.non_negative(
                &format!("{mf}.stribeck_friction_nm"),
                m.stribeck_friction_nm,
                1.0,
            ),
            stribeck_velocity: self.stribeck_velocity(
                mf,
                m.stribeck_friction_nm,
                m.stribeck_velocity_rad_s,
            ),
        };
        if motor.peak_torque < motor.rated_torque {
            self.err(
                &format!("{mf}.peak_torque_nm"),
                Problem::Structure {
                    message: "peak torque is below rated torque".into(),
                },
            );
        }
        motor
    }

    /// The harmonic drive `{df}`: ratio, speed, torque, inertia, stiffness
    /// and friction.
    fn harmonic_drive(&mut self, df: &str, d: &raw::HarmonicDrive) -> HarmonicDrive {
        HarmonicDrive {
            model: d.model.clone(),
            ratio: self.positive(&format!("{df}.ratio"), d.ratio, 1.0),
            max_input_speed: self.positive(
                &format!("{df}.max_input_speed_rpm"),
                d.max_input_speed_rpm,
                RPM,
            ),
            rated_torque: self.positive(&format!("{df}.rated_torque_nm"), d.rated_torque_nm, 1.0),
            inertia: self.positive(&format!("{df}.inertia_kgm2"), d.inertia_kgm2, 1.0),
            k1: self.positive(
                &format!("{df}.stiffness_k1_nm_per_rad"),
                d.stiffness_k1_nm_per_rad,
                1.0,
            ),
            k3: self.non_negative(
                &format!("{df}.stiffness_k3_nm_per_rad3"),
                d.stiffness_k3_nm_per_rad3,
                1.0,
            ),
            viscous_friction: self.non_negative(
                &format!("{df}.viscous_friction_nms"),
                d.viscous_friction_nms,
                1.0,
            ),
            coulomb_friction: self.non_negative(
                &format!("{df}.coulomb_friction_nm"),
                d.coulomb_friction_nm,
                1.0,
            ),
            stribeck_friction: self.non_negative(
                &format!("{df}.stribeck_friction_nm"),
                d.stribeck_friction_nm,
                1.0,
            ),
            stribeck_velocity: self.stribeck_velocity(
                df,
                d.stribeck_friction_nm,
                d.stribeck_velocity_rad_s,
            ),
        }
    }

    /// A Stribeck velocity: positive when given; needed with an excess;
    /// 1 rad/s (unused) when there is no excess.
    fn stribeck_velocity(&mut self, section: &str, excess: f64, v: Option<f64>) -> f64 {
        let field = format!("{section}.stribeck_velocity_rad_s");
        match v {
            Some(v) => self.positive(&field, v, 1.0),
            None if excess > 0.0 => {
                self.err(
                    &field,
                    Problem::Structure {
                        message: "a Stribeck excess needs its velocity".into(),
                    },
                );
                1.0
            }
            None => 1.0,
        }
    }

    /// The output bearing `{bf}`: bore, diameter, load ratings and mass.
    fn bearing(&mut self, bf: &str, b: &raw::Bearing) -> Bearing {
        Bearing {
            model: b.model.clone(),
            bore: self.positive(&format!("{bf}.bore_mm"), b.bore_mm, MM),
            outside_diameter: self.positive(
                &format!("{bf}.outside_diameter_mm"),
                b.outside_diameter_mm,
                MM,
            ),
            static_radial_load_kg: self.positive(
                &format!("{bf}.static_radial_load_kg"),
                b.static_radial_load_kg,
                1.0,
            ),
            dynamic_radial_load_kg: self.positive(
                &format!("{bf}.dynamic_radial_load_kg"),
                b.dynamic_radial_load_kg,
                1.0,
            ),
            mass: self.positive(&format!("{bf}.mass_kg"), b.mass_kg, 1.0),
        }
    }

    /// The joint's output ratings `{of}`.
    fn output(&mut self, of: &str, o: &raw::Output) -> Output {
        Output {
            rated_power: self.positive(&format!("{of}.rated_power_w"), o.rated_power_w, 1.0),
            rated_speed: self.positive(&format!("{of}.rated_speed_rpm"), o.rated_speed_rpm, RPM),
            rated_torque: self.positive(&format!("{of}.rated_torque_nm"), o.rated_torque_nm, 1.0),
            peak_torque: self.positive(&format!("{of}.peak_torque_nm"), o.peak_torque_nm, 1.0),
        }
    }

    /// The masses `{massf}`: at least one of rotational and pivotal, the
    /// pivotal not below the rotational, the rotor below the module.
    fn joint_mass(&mut self, massf: &str, ms: &raw::JointMass) -> JointMass {
        let rotational = ms
            .rotational_kg
            .map(|v| self.positive(&format!("{massf}.rotational_kg"), v, 1.0));
        let pivotal = ms
            .pivotal_kg
            .map(|v| self.positive(&format!("{massf}.pivotal_kg"), v, 1.0));
        let rotor = self.positive(&format!("{massf}.rotor_kg"), ms.rotor_kg, 1.0);
        if rotational.is_none() && pivotal.is_none() {
            self.err(
                massf,
                Problem::Structure {
                    message: "give rotational_kg, pivotal_kg or both".into(),
                },
            );
        }
        if let (Some(r), Some(p)) = (rotational, pivotal)
            && p < r
        {
            self.err(
                &format!("{massf}.pivotal_kg"),
                Problem::Structure {
                    message: "pivotal mass is below rotational mass".into(),
                },
            );
        }
        let module = rotational.or(pivotal).unwrap_or(0.0);
        if rotor >= module && module > 0.0 {
            self.err(
                &format!("{massf}.rotor_kg"),
                Problem::Structure {
                    message: "rotor mass must be below the module mass".into(),
                },
            );
        }
        let bracket = match (rotational, pivotal) {
            (Some(r), Some(p)) => p - r,
            _ => 0.0,
        };
        JointMass {
            rotational,
            pivotal,
            rotor,
            module,
            bracket,
        }
    }

    /// The housing of joint `{f}` (a cylinder or a box) and its rotor
    /// length, shorter than the housing.
    fn housing(&mut self, f: &str, j: &raw::Joint) -> (Shape, f64) {
        let envelope = self.shape(&format!("{f}.housing"), &j.housing);
        if matches!(envelope, Shape::Tube { .. }) {
            self.err(
                &format!("{f}.housing"),
                Problem::Structure {
                    message: "a joint housing is a cylinder or a box".into(),
                },
            );
        }
        let rotor_length = self.positive(&format!("{f}.rotor_length_mm"), j.rotor_length_mm, MM);
        if rotor_length >= envelope.length() {
            self.err(
                &format!("{f}.rotor_length_mm"),
                Problem::Structure {
                    message: "rotor is longer than the housing".into(),
                },
            );
        }
        (envelope, rotor_length)
    }

    /// The ports of joint `{f}`: an input and an output at least, each
    /// output with its range.
    fn joint_ports(&mut self, f: &str, raw: &[raw::Port], bracket_mass: f64) -> Vec<Port> {
        let ports = self.ports(f, raw, bracket_mass);
        for side in [Side::Input, Side::Output] {
            if !ports.iter().any(|p| p.side == side) {
                self.err(
                    &format!("{f}.ports"),
                    Problem::Structure {
                        message: format!("a joint needs at least one {side:?} port").to_lowercase(),
                    },
                );
            }
        }
        for (i, p) in ports.iter().enumerate() {
            if p.side == Side::Output && p.range.is_none() {
                self.err(
                    &format!("{f}.ports[{i}]"),
                    Problem::Structure {
                        message: "a joint's output port needs range_deg".into(),
                    },
                );
            }
        }
        ports
    }
}
