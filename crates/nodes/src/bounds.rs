//! A bounds file from its request: the joint bounds proven over the joint
//! ranges, the motion box and the payload range, and the controller
//! configured on them. What `mrr bounds` writes and the Python bindings'
//! `mrr.bounds` return, from one place.

use crate::{Error, MAX_RATE_HZ, default_settings};
use mrr_catalog::Catalog;
use mrr_control::{BoundsFile, DeltaF, LawKind, RobustParams, SineSpec, Tube};
use mrr_kinematics::Model;

/// What a bounds file is for; [`Default`] is `mrr bounds`'s defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundsRequest {
    /// Largest payload at the tool centre point, kg (the bounds cover 0 to this).
    pub payload_kg: f64,
    /// The desired motion of every joint (eq. 5.3).
    pub trajectory: SineSpec,
    /// The robust law's link gain as a multiple of the collocated gain.
    pub link_gain: f64,
    /// The bound search's relative tolerance.
    pub tolerance: f64,
    /// The bound search's work per bound, in coefficient passes.
    pub work: usize,
    /// The control rate the controller's parameters are for, Hz.
    pub rate_hz: f64,
    /// The law the controller runs on every joint.
    pub law: LawKind,
    /// Take the robust law's parameters from the thesis's table 5.7
    /// instead of from the bounds.
    pub thesis_5_7: bool,
    /// The robust law's compensation term of eq. 4.21.
    pub delta_f: DeltaF,
    /// The error tube of every joint, the region the bounds cover beyond
    /// the desired motion; `None`: none, the desired motion alone.
    pub tube: Option<Tube>,
    /// Relative spread of the friction the bounds cover (each trial's or
    /// each unit's friction within `1 +- spread` of the catalog's).
    pub friction_spread: f64,
}

/// The friction spread of the experiment's trials (10 %), what `mrr
/// bounds --friction-spread` is usually given.
pub const FRICTION_SPREAD: f64 = 0.1;

impl Default for BoundsRequest {
    fn default() -> Self {
        BoundsRequest {
            payload_kg: 13.6,
            trajectory: SineSpec {
                amplitude_deg: 90.0,
                period: 10.0,
            },
            link_gain: 1.0,
            tolerance: mrr_control::Config::TOLERANCE,
            work: mrr_control::Config::WORK,
            rate_hz: 500.0,
            law: LawKind::Pid,
            thesis_5_7: false,
            delta_f: DeltaF::AsPrinted,
            tube: None,
            friction_spread: 0.0,
        }
    }
}

impl BoundsRequest {
    /// The tube every joint gets: the request's, or none.
    pub fn tube(&self) -> Tube {
        self.tube.unwrap_or(Tube::NONE)
    }

    /// The trajectory's default tube ([`Tube::for_sinusoid`]).
    pub fn default_tube(&self) -> Tube {
        Tube::for_sinusoid(
            self.trajectory.amplitude_deg.to_radians(),
            self.trajectory.period,
        )
    }
}

impl BoundsRequest {
    /// Every request value out of range, by field name, before any work.
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut p = Vec::new();
        if !(self.payload_kg.is_finite() && self.payload_kg >= 0.0) {
            p.push((
                "payload_kg",
                format!("{} must be a finite mass >= 0", self.payload_kg),
            ));
        }
        if self.work == 0 {
            p.push(("work", "must be positive".to_owned()));
        }
        if !(self.link_gain.is_finite() && self.link_gain > 0.0) {
            p.push(("link_gain", format!("{} must be positive", self.link_gain)));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            p.push((
                "tolerance",
                format!("{} must be a finite fraction >= 0", self.tolerance),
            ));
        }
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= MAX_RATE_HZ) {
            p.push((
                "rate_hz",
                format!(
                    "{}: a control rate is positive and at most {MAX_RATE_HZ} Hz",
                    self.rate_hz
                ),
            ));
        }
        if let Some(t) = &self.tube {
            for why in t.problems("") {
                p.push(("tube", why));
            }
        }
        if !(self.friction_spread.is_finite() && (0.0..1.0).contains(&self.friction_spread)) {
            p.push((
                "friction_spread",
                format!("{} must be in [0, 1)", self.friction_spread),
            ));
        }
        p
    }
}

/// The bounds file of assembly `id` (whose model is `model`) for
/// `request`: the proven joint bounds and the controller configured on
/// them. A request out of range is refused with every problem
/// ([`Error::Request`]) before any work.
pub fn bounds_file(
    id: &str,
    model: &Model,
    cat: &Catalog,
    request: &BoundsRequest,
) -> Result<BoundsFile, Error> {
    let problems = request.problems();
    if !problems.is_empty() {
        return Err(Error::Request { problems });
    }
    let motion = request.trajectory.motion();
    let cfg = mrr_control::Config {
        payload_max: request.payload_kg,
        motion: vec![motion; model.dof()],
        link_gain: request.link_gain,
        tolerance: request.tolerance,
        work: request.work,
        tube: vec![request.tube(); model.dof()],
        friction_spread: request.friction_spread,
    };
    let joints = mrr_control::joint_bounds(model, cat, &cfg)?;
    let preset = request
        .thesis_5_7
        .then(|| RobustParams::thesis_5_7(joints.len()));
    let controller = default_settings(
        &joints,
        request.rate_hz,
        request.law,
        request.delta_f,
        request.link_gain,
        preset.as_deref(),
    );
    Ok(BoundsFile {
        assembly: id.to_owned(),
        payload_max_kg: request.payload_kg,
        trajectory: request.trajectory.to_string(),
        motion,
        tolerance: request.tolerance,
        work: request.work,
        joints,
        controller,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_problem_of_a_request_is_named_at_once() {
        let r = BoundsRequest {
            payload_kg: -1.0,
            work: 0,
            link_gain: f64::NAN,
            tolerance: -0.1,
            rate_hz: 1e9,
            ..BoundsRequest::default()
        };
        let names: Vec<&str> = r.problems().iter().map(|p| p.0).collect();
        assert_eq!(
            names,
            ["payload_kg", "work", "link_gain", "tolerance", "rate_hz"]
        );
        assert!(BoundsRequest::default().problems().is_empty());
        let cat = mrr_catalog::embedded().unwrap();
        let asm = mrr_assembly::resolve(&cat, "puma").unwrap();
        let model = Model::new(&asm).unwrap();
        match bounds_file("puma", &model, &cat, &r) {
            Err(e @ Error::Request { .. }) => {
                let text = e.to_string();
                for n in names {
                    assert!(text.contains(&format!("{n}: ")), "{n} in {text}");
                }
            }
            other => panic!("{other:?}"),
        }
    }
}
