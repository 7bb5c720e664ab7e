//! The text forms of the controller's settings, each with one parser:
//! a desired motion `sine:AMPLITUDE_DEG,PERIOD_S` ([`SineSpec`]) and the
//! robust law's compensation term `printed | saturated[:EPS]` ([`DeltaF`]).
//! The CLI's value parsers and the bounds file use these, so a library
//! caller and a command line accept exactly the same text.

use crate::{DeltaF, MotionBounds, Sinusoid};
use std::fmt;
use std::str::FromStr;

/// `sine:AMPLITUDE_DEG,PERIOD_S`: every joint follows `A sin(2 pi t / T)`
/// about its start (thesis eq. 5.3), A in degrees, T in seconds, both
/// positive and finite.
///
/// ```
/// let s: mrr_control::SineSpec = "sine:90,10".parse().unwrap();
/// assert_eq!(s.to_string(), "sine:90,10");
/// assert!("sine:90".parse::<mrr_control::SineSpec>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineSpec {
    /// Amplitude A, degrees.
    pub amplitude_deg: f64,
    /// Period T, s.
    pub period: f64,
}

/// Why a [`SineSpec`] or [`DeltaF`] text was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{text}`: {why}")]
pub struct SpecError {
    /// The text given.
    pub text: String,
    /// What is wrong, with the expected form.
    pub why: String,
}

impl SineSpec {
    /// The sinusoid about `offset` (rad).
    pub fn sinusoid(&self, offset: f64) -> Sinusoid {
        Sinusoid {
            amplitude: self.amplitude_deg.to_radians(),
            period: self.period,
            offset,
        }
    }

    /// Its bounds on speed, acceleration and jerk.
    pub fn motion(&self) -> MotionBounds {
        MotionBounds::sinusoid(self.amplitude_deg.to_radians(), self.period)
    }
}

impl FromStr for SineSpec {
    type Err = SpecError;
    fn from_str(s: &str) -> Result<Self, SpecError> {
        let bad = |why: &str| SpecError {
            text: s.to_owned(),
            why: format!("{why}; expected sine:AMPLITUDE_DEG,PERIOD_S, e.g. sine:90,10"),
        };
        let body = s.strip_prefix("sine:").ok_or_else(|| bad("not a sine"))?;
        let v: Vec<&str> = body.split(',').map(str::trim).collect();
        let [a, t] = v[..] else {
            return Err(bad("two values are needed"));
        };
        let num = |x: &str, what: &str| -> Result<f64, SpecError> {
            match x.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
                _ => Err(bad(&format!("the {what} `{x}` is not a positive number"))),
            }
        };
        Ok(SineSpec {
            amplitude_deg: num(a, "amplitude")?,
            period: num(t, "period")?,
        })
    }
}

impl fmt::Display for SineSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "sine:{},{}", self.amplitude_deg, self.period)
    }
}

/// The boundary layer of `saturated` without `:EPS`, rad/s.
pub const DEFAULT_EPS: f64 = 0.05;

impl FromStr for DeltaF {
    type Err = SpecError;
    /// `printed`, `saturated` (boundary layer [`DEFAULT_EPS`]) or
    /// `saturated:EPS` with EPS in rad/s.
    fn from_str(v: &str) -> Result<Self, SpecError> {
        let bad = |why: String| SpecError {
            text: v.to_owned(),
            why,
        };
        match v.split_once(':') {
            None if v == "printed" => Ok(DeltaF::AsPrinted),
            None if v == "saturated" => Ok(DeltaF::Saturated { eps: DEFAULT_EPS }),
            Some(("saturated", e)) => match e.parse::<f64>() {
                Ok(eps) if eps.is_finite() && eps > 0.0 => Ok(DeltaF::Saturated { eps }),
                _ => Err(bad(format!(
                    "the boundary layer `{e}` must be a positive number of rad/s"
                ))),
            },
            _ => Err(bad("expected printed, saturated or saturated:EPS".into())),
        }
    }
}

impl fmt::Display for DeltaF {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DeltaF::AsPrinted => f.write_str("printed"),
            DeltaF::Saturated { eps } => write!(f, "saturated:{eps}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_specs_round_trip_and_refuse_what_is_not_a_motion() {
        for ok in ["sine:90,10", "sine:0.5,2", "sine: 45 , 4"] {
            let s: SineSpec = ok.parse().unwrap();
            assert_eq!(s.to_string().parse::<SineSpec>().unwrap(), s);
        }
        for bad in [
            "sine:90",
            "sine:90,10,1",
            "sine:-1,10",
            "sine:90,0",
            "sine:nan,1",
            "sine:inf,1",
            "cos:90,10",
            "sine:a,b",
            "",
        ] {
            assert!(bad.parse::<SineSpec>().is_err(), "{bad}");
        }
        let s: SineSpec = "sine:90,10".parse().unwrap();
        let m = s.motion();
        let w = std::f64::consts::TAU / 10.0;
        assert!((m.velocity - std::f64::consts::FRAC_PI_2 * w).abs() < 1e-15);
    }

    #[test]
    fn delta_f_texts_round_trip() {
        for ok in ["printed", "saturated:0.05", "saturated:1"] {
            let d: DeltaF = ok.parse().unwrap();
            assert_eq!(d.to_string(), ok);
        }
        assert_eq!(
            "saturated".parse::<DeltaF>().unwrap(),
            DeltaF::Saturated { eps: DEFAULT_EPS }
        );
        for bad in [
            "saturated:0",
            "saturated:-1",
            "saturated:x",
            "sat",
            "printed:1",
        ] {
            assert!(bad.parse::<DeltaF>().is_err(), "{bad}");
        }
    }
}
