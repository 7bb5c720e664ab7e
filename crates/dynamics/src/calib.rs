//! Calibration fits of thesis section 3.2: flexspline stiffness from
//! torque/torsion data (figure 3.5) and viscous plus Coulomb friction from
//! velocity/torque data in both directions (figure 3.6).
//!
//! Both are linear least squares (QR): stiffness `tau = K1 theta + K3 theta^3`;
//! friction `tau = F_v v + F_c sign(v)`, fitted on all data and on each
//! direction alone (`tau = F_v v + F_c` for v > 0, `F_v v - F_c` for v < 0).
//! Confidence intervals are 95 %, from the parameter covariance
//! `s^2 (X^T X)^-1` and Student's t with n - p degrees of freedom.

use crate::error::Error;
use crate::flex::FlexJoint;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// One fitted parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Value.
    pub value: f64,
    /// Standard error.
    pub std_error: f64,
    /// 95 % confidence interval.
    pub ci: (f64, f64),
}

impl Estimate {
    /// Whether `x` is inside the interval.
    pub fn contains(&self, x: f64) -> bool {
        self.ci.0 <= x && x <= self.ci.1
    }
    /// Why this data cannot identify a coefficient that must be positive
    /// (a stiffness, a hardening cubic term): its 95 % interval contains
    /// zero, or the estimate is not positive. `None`: identified.
    pub fn not_identified(&self) -> Option<String> {
        if self.contains(0.0) {
            Some(format!(
                "its 95 % interval [{:.4e}, {:.4e}] contains zero",
                self.ci.0, self.ci.1
            ))
        } else if self.value <= 0.0 {
            Some(format!(
                "{:.4e} has the wrong sign for a stiffening spring",
                self.value
            ))
        } else {
            None
        }
    }
    fn overlaps(&self, o: &Estimate) -> bool {
        self.ci.0 <= o.ci.1 && o.ci.0 <= self.ci.1
    }
}

/// A linear least-squares fit.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearFit {
    /// One estimate per regressor.
    pub params: Vec<Estimate>,
    /// Root mean square residual.
    pub rms_residual: f64,
    /// Number of points.
    pub points: usize,
}

fn least_squares(
    what: &'static str,
    x: &DMatrix<f64>,
    y: &DVector<f64>,
) -> Result<LinearFit, Error> {
    let (n, p) = x.shape();
    if n <= p {
        return Err(Error::Degenerate {
            what,
            why: format!("{n} points cannot determine {p} parameters with a residual"),
        });
    }
    // Scale columns so that conditioning reflects the data, not the units.
    let scales: Vec<f64> = (0..p).map(|j| x.column(j).norm()).collect();
    if scales.iter().any(|s| *s == 0.0 || !s.is_finite()) {
        return Err(Error::Degenerate {
            what,
            why: "a regressor is zero on every point".into(),
        });
    }
    let mut xs = x.clone();
    for (j, s) in scales.iter().enumerate() {
        xs.column_mut(j).scale_mut(1.0 / s);
    }
    let svd = xs.clone().svd(true, true);
    let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
    if smin <= smax * 1e-10 {
        return Err(Error::Degenerate {
            what,
            why: "the regressors are collinear on this data".into(),
        });
    }
    let beta_s = svd.solve(y, 1e-14).map_err(|e| Error::Degenerate {
        what,
        why: e.to_string(),
    })?;
    let resid = y - &xs * &beta_s;
    let rss = resid.norm_squared();
    let dof = (n - p) as f64;
    let s2 = rss / dof;
    let xtx_inv = (xs.transpose() * &xs)
        .try_inverse()
        .ok_or_else(|| Error::Degenerate {
            what,
            why: "singular normal equations".into(),
        })?;
    let t = StudentsT::new(0.0, 1.0, dof)
        .map_err(|e| Error::Degenerate {
            what,
            why: e.to_string(),
        })?
        .inverse_cdf(0.975);
    let params = (0..p)
        .map(|j| {
            let value = beta_s[j] / scales[j];
            let std_error = (s2 * xtx_inv[(j, j)]).sqrt() / scales[j];
            Estimate {
                value,
                std_error,
                ci: (value - t * std_error, value + t * std_error),
            }
        })
        .collect();
    Ok(LinearFit {
        params,
        rms_residual: (rss / n as f64).sqrt(),
        points: n,
    })
}

/// Fit of `tau = K1 theta + K3 theta^3`.
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessFit {
    /// K1, N m/rad.
    pub k1: Estimate,
    /// K3, N m/rad^3.
    pub k3: Estimate,
    /// RMS residual, N m.
    pub rms_residual: f64,
    /// Points used.
    pub points: usize,
}

fn check_range(what: &'static str, name: &str, v: &[f64]) -> Result<(), Error> {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if hi - lo <= 0.0 || (hi - lo).is_nan() {
        return Err(Error::Degenerate {
            what,
            why: format!("{name} has no range (every point is {lo})"),
        });
    }
    Ok(())
}

/// Fit flexspline stiffness from `(torsion rad, torque N m)` points.
pub fn fit_stiffness(torsion: &[f64], torque: &[f64]) -> Result<StiffnessFit, Error> {
    const WHAT: &str = "stiffness fit";
    check_range(WHAT, "torque", torque)?;
    check_range(WHAT, "torsion", torsion)?;
    let distinct = {
        let mut a: Vec<u64> = torsion.iter().map(|t| t.abs().to_bits()).collect();
        a.sort_unstable();
        a.dedup();
        a.len()
    };
    if distinct < 2 {
        return Err(Error::Degenerate {
            what: WHAT,
            why: "one torsion magnitude only: K1 and K3 cannot be separated".into(),
        });
    }
    let x = DMatrix::from_fn(torsion.len(), 2, |i, j| {
        if j == 0 {
            torsion[i]
        } else {
            torsion[i].powi(3)
        }
    });
    let f = least_squares(WHAT, &x, &DVector::from_column_slice(torque))?;
    Ok(StiffnessFit {
        k1: f.params[0],
        k3: f.params[1],
        rms_residual: f.rms_residual,
        points: f.points,
    })
}

/// Viscous and Coulomb friction of one fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionParams {
    /// Viscous coefficient, N m s/rad.
    pub viscous: Estimate,
    /// Coulomb level, N m.
    pub coulomb: Estimate,
    /// RMS residual, N m.
    pub rms_residual: f64,
    /// Points used.
    pub points: usize,
}

/// Fit of friction in both directions.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionFit {
    /// All data, symmetric model.
    pub both: FrictionParams,
    /// Positive velocities only.
    pub positive: FrictionParams,
    /// Negative velocities only (Coulomb level as a positive number).
    pub negative: FrictionParams,
}

impl FrictionFit {
    /// Whether the two directions differ: their 95 % intervals are disjoint
    /// for the viscous or the Coulomb coefficient.
    pub fn asymmetric(&self) -> bool {
        !self.positive.viscous.overlaps(&self.negative.viscous)
            || !self.positive.coulomb.overlaps(&self.negative.coulomb)
    }
}

fn friction_params(
    what: &'static str,
    v: &[f64],
    tau: &[f64],
    sign: Option<f64>,
) -> Result<FrictionParams, Error> {
    let mut speeds: Vec<u64> = v.iter().map(|x| x.to_bits()).collect();
    speeds.sort_unstable();
    speeds.dedup();
    if speeds.len() < 2 {
        return Err(Error::Degenerate {
            what,
            why: "one velocity only: viscous and Coulomb friction cannot be separated".into(),
        });
    }
    let x = DMatrix::from_fn(v.len(), 2, |i, j| {
        if j == 0 {
            v[i]
        } else {
            sign.unwrap_or(v[i].signum())
        }
    });
    let f = least_squares(what, &x, &DVector::from_column_slice(tau))?;
    Ok(FrictionParams {
        viscous: f.params[0],
        coulomb: f.params[1],
        rms_residual: f.rms_residual,
        points: f.points,
    })
}

/// Fit friction from `(velocity rad/s, torque N m)` points in both directions.
/// Points at zero velocity carry no direction and are left out.
pub fn fit_friction(velocity: &[f64], torque: &[f64]) -> Result<FrictionFit, Error> {
    const WHAT: &str = "friction fit";
    check_range(WHAT, "torque", torque)?;
    let split = |pos: bool| -> (Vec<f64>, Vec<f64>) {
        velocity
            .iter()
            .zip(torque)
            .filter(|(v, _)| if pos { **v > 0.0 } else { **v < 0.0 })
            .map(|(v, t)| (*v, *t))
            .unzip()
    };
    let (vp, tp) = split(true);
    let (vn, tn) = split(false);
    if vp.is_empty() || vn.is_empty() {
        let missing = if vp.is_empty() {
            "positive"
        } else {
            "negative"
        };
        return Err(Error::Degenerate {
            what: WHAT,
            why: format!("no {missing} velocities: friction is fitted in both directions"),
        });
    }
    let (va, ta): (Vec<f64>, Vec<f64>) = vp
        .iter()
        .chain(&vn)
        .copied()
        .zip(tp.iter().chain(&tn).copied())
        .unzip();
    // Each direction first: its degeneracies say more than the joint fit's.
    let positive = friction_params("friction fit, positive direction", &vp, &tp, Some(1.0))?;
    let negative = friction_params("friction fit, negative direction", &vn, &tn, Some(-1.0))?;
    Ok(FrictionFit {
        both: friction_params("friction fit", &va, &ta, None)?,
        positive,
        negative,
    })
}

/// Two named columns of a CSV text, every value a finite number. Errors name
/// the file and line; the header must hold both columns.
pub fn read_columns(
    text: &str,
    file: &str,
    columns: [&str; 2],
) -> Result<(Vec<f64>, Vec<f64>), Error> {
    let err = |line: u64, message: String| Error::Csv {
        file: file.to_owned(),
        line,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| err(e.position().map_or(1, csv::Position::line), e.to_string()))?
        .clone();
    let mut idx = [0usize; 2];
    for (k, c) in columns.iter().enumerate() {
        idx[k] = headers.iter().position(|h| h == *c).ok_or_else(|| {
            err(
                1,
                format!(
                    "header has no column `{c}` (found: {}); expected columns {}",
                    headers.iter().collect::<Vec<_>>().join(","),
                    columns.join(",")
                ),
            )
        })?;
    }
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for rec in reader.records() {
        let rec =
            rec.map_err(|e| err(e.position().map_or(0, csv::Position::line), e.to_string()))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let mut vals = [0.0; 2];
        for k in 0..2 {
            let field = rec.get(idx[k]).unwrap_or("");
            let v: f64 = field.parse().map_err(|_| {
                err(
                    line,
                    format!("column `{}`: `{field}` is not a number", columns[k]),
                )
            })?;
            if !v.is_finite() {
                return Err(err(
                    line,
                    format!("column `{}`: `{field}` is not finite", columns[k]),
                ));
            }
            vals[k] = v;
        }
        a.push(vals[0]);
        b.push(vals[1]);
    }
    if a.is_empty() {
        return Err(err(1, "no data rows".into()));
    }
    Ok((a, b))
}

/// A seeded Gaussian noise source of standard deviation `noise` (0 when
/// negative or not finite).
fn noise_source(noise: f64, seed: u64) -> (ChaCha8Rng, Normal<f64>) {
    let std = if noise.is_finite() {
        noise.max(0.0)
    } else {
        0.0
    };
    let d =
        Normal::new(0.0, std).unwrap_or_else(|_| Normal::new(0.0, 0.0).expect("zero std is valid"));
    (ChaCha8Rng::seed_from_u64(seed), d)
}

/// Synthetic stiffness data of a joint: `points` torsions evenly spread in
/// `[-max, max]` rad, torque from K1 and K3 plus seeded Gaussian noise
/// (standard deviation `noise` N m).
pub fn synth_stiffness(
    joint: &FlexJoint,
    points: usize,
    max_torsion: f64,
    noise: f64,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let (mut rng, d) = noise_source(noise, seed);
    let torsion: Vec<f64> = (0..points)
        .map(|i| -max_torsion + 2.0 * max_torsion * i as f64 / (points.max(2) - 1) as f64)
        .collect();
    let torque = torsion
        .iter()
        .map(|t| joint.spring_torque(*t) + d.sample(&mut rng))
        .collect();
    (torsion, torque)
}

/// Synthetic friction data: `points` velocities evenly spread over
/// `[-max, -max/10]` and `[max/10, max]` rad/s, torque from the link-side
/// viscous and Coulomb friction (unsmoothed) plus seeded noise.
pub fn synth_friction(
    joint: &FlexJoint,
    points: usize,
    max_velocity: f64,
    noise: f64,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let (mut rng, d) = noise_source(noise, seed);
    let half = (points / 2).max(2);
    let mut v = Vec::with_capacity(2 * half);
    for i in 0..half {
        let s = max_velocity * (0.1 + 0.9 * i as f64 / (half - 1) as f64);
        v.push(s);
        v.push(-s);
    }
    let f = joint.link_friction;
    let tau = v
        .iter()
        .map(|x| f.viscous * x + f.coulomb * x.signum() + d.sample(&mut rng))
        .collect();
    (v, tau)
}
