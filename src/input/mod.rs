//! Shared input helpers: the catalog, assemblies and their models, joint
//! lists, files. The leaf module every command reads its input through.

use crate::args::Global;
use crate::failure::Failure;
use anyhow::anyhow;
use clap::Args;
use mrr_assembly::Assembly;
use mrr_catalog::Catalog;
use mrr_kinematics::Model;
use std::path::Path;
use std::str::FromStr;

mod bus;

pub use bus::{BUS_HELP, BusSpec, OnBus, RtArgs, on_bus};

/// The catalog `--catalog` names, or the embedded one.
pub fn load_catalog(g: &Global) -> Result<Catalog, Failure> {
    match &g.catalog {
        Some(path) => Ok(mrr_catalog::load_path(path)?),
        None => mrr_catalog::embedded()
            .map_err(|e| Failure::Internal(anyhow!(e).context("the embedded catalog is invalid"))),
    }
}

/// `--assembly ID`.
#[derive(Debug, Args)]
pub struct AssemblyArg {
    /// A named assembly (puma), an id (thesis:AA-RR-RR) or LAYOUT#INDEX;
    /// with a Timor module database, a chain of module ids
    /// (modules:1,21,4,22,5,23,12).
    #[arg(long, short = 'a', value_name = "ID")]
    pub assembly: String,
}

impl AssemblyArg {
    /// The assembly and its kinematic model.
    pub fn model<'c>(&self, cat: &'c Catalog) -> Result<(Assembly<'c>, Model), Failure> {
        let asm = mrr_assembly::resolve(cat, &self.assembly).map_err(|e| named(cat, e))?;
        let model = Model::new(&asm)?;
        Ok((asm, model))
    }

    /// The assembly's id and model, for a catalog of either kind: a Timor
    /// database's chain of module ids, or what [`AssemblyArg::model`] takes.
    pub fn id_and_model(&self, cat: &Catalog) -> Result<(String, Option<String>, Model), Failure> {
        match &cat.timor {
            Some(db) => {
                let chain = mrr_assembly::TimorChain::parse(db, &self.assembly)?;
                let model = Model::from_timor(&chain)?;
                Ok((chain.id, None, model))
            }
            None => {
                let (asm, model) = self.model(cat)?;
                Ok((asm.id, asm.name, model))
            }
        }
    }
}

/// An assembly error, with the catalog's closest name where a name was not
/// found: `PUMA` and `pumaa` hear "did you mean `puma`?".
pub fn named(cat: &Catalog, e: mrr_assembly::Error) -> Failure {
    let (given, pool): (&str, Vec<&str>) = match &e {
        mrr_assembly::Error::UnknownAssembly { id } => (
            id,
            cat.assemblies
                .keys()
                .chain(cat.layouts.keys())
                .map(String::as_str)
                .collect(),
        ),
        mrr_assembly::Error::UnknownLayout { name } => {
            (name, cat.layouts.keys().map(String::as_str).collect())
        }
        _ => return e.into(),
    };
    match closest(given, &pool) {
        Some(c) => Failure::Input(anyhow!("{e}; did you mean `{c}`?")),
        None => e.into(),
    }
}

/// The name of `pool` nearest `given`: the same but for case, else within
/// an edit distance of a third of its length (at least 1).
fn closest<'p>(given: &str, pool: &[&'p str]) -> Option<&'p str> {
    let g = given.to_lowercase();
    if let Some(same) = pool.iter().find(|p| p.to_lowercase() == g) {
        return Some(same);
    }
    pool.iter()
        .map(|p| (edit_distance(&g, &p.to_lowercase()), *p))
        .filter(|(d, p)| *d <= (p.chars().count() / 3).max(1))
        .min()
        .map(|(_, p)| p)
}

/// Levenshtein distance, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = (up + 1).min(row[j] + 1).min(diag + usize::from(ca != *cb));
            diag = up;
        }
    }
    row[b.len()]
}

/// A comma-separated list of finite numbers: `--q 0.1,-0.2,0`.
#[derive(Debug, Clone, PartialEq)]
pub struct NumberList(pub Vec<f64>);

impl FromStr for NumberList {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let mut v = Vec::new();
        for (i, s) in text.split(',').enumerate() {
            let x: f64 = s
                .trim()
                .parse()
                .map_err(|_| format!("value {} (`{s}`) is not a number", i + 1))?;
            if !x.is_finite() {
                return Err(format!("value {} is not finite", i + 1));
            }
            v.push(x);
        }
        Ok(NumberList(v))
    }
}

impl NumberList {
    /// One value per joint of a model with `n` joints, in radians (`deg`:
    /// the list is in degrees).
    pub fn per_joint(&self, name: &str, n: usize, deg: bool) -> Result<Vec<f64>, Failure> {
        if self.0.len() != n {
            return Err(anyhow!(
                "{name}: {} values given, the assembly has {n} joints",
                self.0.len()
            )
            .into());
        }
        Ok(self
            .0
            .iter()
            .map(|x| if deg { x.to_radians() } else { *x })
            .collect())
    }
}

/// An optional per-joint list, zeros when absent.
pub fn per_joint_or_zero(
    list: Option<&NumberList>,
    name: &str,
    n: usize,
    deg: bool,
) -> Result<Vec<f64>, Failure> {
    list.map_or(Ok(vec![0.0; n]), |l| l.per_joint(name, n, deg))
}

/// `--q`, `--deg`, `--ignore-limits`: joint values checked against the ranges.
#[derive(Debug, Args)]
pub struct JointArgs {
    /// Joint values, comma separated, in radians (degrees with --deg);
    /// negative values need no `=`: --q -0.5,1,0
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    pub q: NumberList,
    /// Read --q in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Accept joint values outside the joint ranges.
    #[arg(long)]
    pub ignore_limits: bool,
}

impl JointArgs {
    /// One finite value per joint, within its range unless `--ignore-limits`.
    pub fn values(&self, model: &Model) -> Result<Vec<f64>, Failure> {
        let q = self.q.per_joint("--q", model.dof(), self.deg)?;
        if !self.ignore_limits {
            model.check_limits(&q).map_err(|e| {
                let why = match e {
                    // In the unit the values were given in.
                    mrr_kinematics::Error::OutsideRange {
                        joint,
                        value,
                        lower,
                        upper,
                        kind,
                    } if self.deg => format!(
                        "joint {joint} = {:.4} deg is outside its range [{:.4}, {:.4}] deg ({kind} joint)",
                        value.to_degrees(),
                        lower.to_degrees(),
                        upper.to_degrees()
                    ),
                    e => e.to_string(),
                };
                anyhow!("{why}; pass --ignore-limits to accept")
            })?;
        }
        Ok(q)
    }
}

/// A payload in kg: finite and not negative; `None` for 0.
pub fn payload(kg: f64) -> Result<Option<mrr_dynamics::Payload>, Failure> {
    if !kg.is_finite() || kg < 0.0 {
        return Err(anyhow!("--payload: {kg} kg is not a mass").into());
    }
    Ok((kg > 0.0).then(|| mrr_dynamics::Payload::point(kg)))
}

/// Refuse any of `values` (flag, value) that is not a positive number.
pub fn positive(values: &[(&str, f64)]) -> Result<(), Failure> {
    for (name, v) in values {
        if !(v.is_finite() && *v > 0.0) {
            return Err(anyhow!("{name}: {v} must be a positive number").into());
        }
    }
    Ok(())
}

/// A file's text, or an error naming it.
pub fn read_text(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path).map_err(|e| Failure::read(path, e))
}

/// Read a bounds file: YAML or JSON (JSON is YAML); a syntax or type
/// error names the line and column.
pub fn read_bounds(path: &Path) -> Result<mrr_control::BoundsFile, Failure> {
    let text = read_text(path)?;
    // A JSON file (what `mrr bounds --format json` writes) is read as JSON:
    // YAML reads JSON's objects, but not an enum written as one (the
    // robust law's `"delta_f": {"saturated": {"eps": ..}}`).
    if text.trim_start().starts_with('{') {
        return serde_json::from_str(&text)
            .map_err(|e| anyhow!("{}:{}:{}: {e}", path.display(), e.line(), e.column()).into());
    }
    serde_yaml::from_str(&text).map_err(|e| {
        let at = e
            .location()
            .map_or_else(String::new, |l| format!(":{}:{}", l.line(), l.column()));
        anyhow!("{}{at}: {e}", path.display()).into()
    })
}

/// `--law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LawArg {
    /// PID on the link angle.
    Pid,
    /// The robust backstepping saturation-type law.
    Robust,
}

impl LawArg {
    /// The law this names.
    pub fn kind(self) -> mrr_control::LawKind {
        match self {
            LawArg::Pid => mrr_control::LawKind::Pid,
            LawArg::Robust => mrr_control::LawKind::Robust,
        }
    }
}

/// `--params`: where the robust law's parameters come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ParamsArg {
    /// From the bounds and the rate (`RobustParams::initial`): K'30 and
    /// K'31 from the bounds, the collocated link gain, the boundary layer
    /// from the encoders' noise.
    Bounds,
    /// Table 5.7 of the thesis as printed (joints past the third take its
    /// third row).
    #[value(name = "thesis-5.7")]
    Thesis57,
}

/// `--assembly` and `--q`: an assembly at one joint configuration.
#[derive(Debug, Args)]
pub struct AtJoints {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    #[command(flatten)]
    pub q: JointArgs,
}

/// `--max-error`, `--following-error`, `--following-error-time`: the
/// tracking supervision, over the bounds file's (or the defaults').
#[derive(Debug, Clone, Args)]
pub struct ErrorLimits {
    /// The largest tracking error of any joint, deg: past it the
    /// controller stops every drive, reaction `tracking_error` (default:
    /// the file's `supervision.max_error_deg`, 30 deg as `mrr bounds`
    /// writes it).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub max_error: Option<f64>,
    /// The following-error window, deg: a joint outside it for longer than
    /// `--following-error-time` stops every drive, reaction
    /// `following_error` (default: the file's, 15 deg).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub following_error: Option<f64>,
    /// How long a joint may stay outside the following-error window, s
    /// (default: the file's, 0.2 s).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub following_error_time: Option<f64>,
}

impl ErrorLimits {
    /// These limits over `s`.
    pub fn apply(&self, s: &mut mrr_control::Supervision) {
        s.max_error_deg = self.max_error.unwrap_or(s.max_error_deg);
        s.following_error_deg = self.following_error.unwrap_or(s.following_error_deg);
        s.following_error_timeout_s = self
            .following_error_time
            .unwrap_or(s.following_error_timeout_s);
    }

    /// These limits over a demo's.
    pub fn apply_demo(&self, d: &mut mrr_nodes::DemoConfig) {
        d.max_error_deg = self.max_error.unwrap_or(d.max_error_deg);
        d.following_error.0 = self.following_error.unwrap_or(d.following_error.0);
        d.following_error.1 = self.following_error_time.unwrap_or(d.following_error.1);
    }

    /// Each limit given, by flag, for the positivity check.
    pub fn given(&self) -> Vec<(&'static str, f64)> {
        [
            ("--max-error", self.max_error),
            ("--following-error", self.following_error),
            ("--following-error-time", self.following_error_time),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| (n, v)))
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_close_to_a_catalog_name_are_suggested() {
        let pool = ["puma", "puma6", "scara", "thesis"];
        assert_eq!(closest("PUMA", &pool), Some("puma"));
        assert_eq!(closest("pumaa", &pool), Some("puma"));
        assert_eq!(closest("thesys", &pool), Some("thesis"));
        assert_eq!(closest("robot", &pool), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
