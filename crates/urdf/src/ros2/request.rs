//! What a ROS 2 package needs checked before it is built: the maintainer,
//! the drives' node ids, the collision search's size and the bounds file's
//! fit to the assembly. Every problem is reported, all at once.

use std::fmt;
use std::str::FromStr;

/// package.xml's `<maintainer>`: a name and an e-mail address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Maintainer {
    /// The name.
    pub name: String,
    /// The e-mail address.
    pub email: String,
}

/// Domains reserved for examples (RFC 2606, RFC 6761): an address there is
/// a placeholder, not a maintainer.
const PLACEHOLDER_DOMAINS: [&str; 6] = [
    "example.com",
    "example.org",
    "example.net",
    "example",
    "invalid",
    "localhost",
];

impl FromStr for Maintainer {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--maintainer `{s}`: expected \"Name <e-mail>\"");
        let (name, rest) = s.split_once('<').ok_or_else(bad)?;
        let email = rest.strip_suffix('>').ok_or_else(bad)?.trim();
        let name = name.trim();
        let (user, domain) = email.split_once('@').ok_or_else(bad)?;
        if name.is_empty() || user.is_empty() || !domain.contains('.') && domain != "localhost" {
            return Err(bad());
        }
        let domain = domain.to_ascii_lowercase();
        if PLACEHOLDER_DOMAINS
            .iter()
            .any(|d| domain == *d || domain.ends_with(&format!(".{d}")))
        {
            return Err(format!(
                "--maintainer `{s}`: `{domain}` is reserved for examples; give the address of whoever answers for the package"
            ));
        }
        Ok(Maintainer {
            name: name.to_owned(),
            email: email.to_owned(),
        })
    }
}

impl fmt::Display for Maintainer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} <{}>", self.name, self.email)
    }
}

/// Joint-space samples above which the never-colliding search is refused
/// (10^7 samples of a 6-joint arm take minutes).
pub const MAX_SAMPLES: usize = 10_000_000;

/// The parts of a package request that can be wrong before anything is
/// computed.
#[derive(Debug, Clone)]
pub struct Request<'a> {
    /// The assembly's id.
    pub assembly: &'a str,
    /// Its joints.
    pub dof: usize,
    /// `--maintainer` as given.
    pub maintainer: &'a str,
    /// `--nodes`, when given.
    pub nodes: Option<&'a [u8]>,
    /// Whether the package drives CANopen hardware.
    pub canopen: bool,
    /// Whether a bounds file was given.
    pub has_bounds: bool,
    /// Samples of the never-colliding search.
    pub samples: usize,
}

/// What a bounds file says about its robot.
#[derive(Debug, Clone)]
pub struct BoundsFit<'a> {
    /// Where it came from, for the message.
    pub path: &'a str,
    /// The assembly it is for.
    pub assembly: &'a str,
    /// Its joint bounds.
    pub joints: usize,
    /// Its PID gains.
    pub gains: usize,
    /// Its own problems, already found.
    pub problems: Vec<String>,
}

impl Request<'_> {
    /// Every problem of the request (empty: it can be built), with the
    /// maintainer and the node ids it names.
    pub fn check(
        &self,
        bounds: Option<BoundsFit<'_>>,
    ) -> (Vec<String>, Option<Maintainer>, Vec<u8>) {
        let mut problems = Vec::new();
        let n = self.dof;
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            problems.push(format!(
                "--samples {}: must be 1 to {MAX_SAMPLES}",
                self.samples
            ));
        }
        let maintainer = self
            .maintainer
            .parse::<Maintainer>()
            .map_err(|e| problems.push(e))
            .ok();
        let nodes: Vec<u8> = match self.nodes {
            Some(ids) => {
                if ids.len() != n {
                    problems.push(format!(
                        "--nodes: {} ids given, the assembly has {n} joints",
                        ids.len()
                    ));
                }
                ids.to_vec()
            }
            None => (1..=n)
                .map(|i| u8::try_from(i).unwrap_or(u8::MAX))
                .collect(),
        };
        if self.canopen && !self.has_bounds {
            problems.push(
                "--hardware canopen needs --bounds FILE (from `mrr bounds`): the SYNC period, the heartbeat timeout and the trajectory controller's gains come from it".into(),
            );
        }
        if let Some(b) = bounds {
            let mut bad = b.problems;
            if b.assembly != self.assembly {
                bad.push(format!(
                    "it is for `{}`, not `{}`",
                    b.assembly, self.assembly
                ));
            }
            if b.joints != n || b.gains != n {
                bad.push(format!("{} joints, the assembly has {n}", b.joints));
            }
            if !bad.is_empty() {
                problems.push(format!("--bounds `{}`: {}", b.path, bad.join("; ")));
            }
        }
        (problems, maintainer, nodes)
    }
}

/// The SRDF's comment on how its disabled pairs were found.
pub fn collision_note(
    total: usize,
    (adjacent, default, never): (usize, usize, usize),
    samples: usize,
    seed: u64,
    padding_m: f64,
) -> String {
    format!(
        "Disabled collision pairs by mrr: of {total} pairs of links with geometry, {adjacent} adjacent, {default} in collision at home, {never} in collision at none of {samples} samples (seed {seed}, shapes padded {} mm); the other {} stay checked.",
        padding_m * 1000.0,
        total - adjacent - default - never
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maintainers_are_parsed_and_placeholders_refused() {
        let m: Maintainer = "Ada Lovelace <ada@lab.org>".parse().unwrap();
        assert_eq!(
            (m.name.as_str(), m.email.as_str()),
            ("Ada Lovelace", "ada@lab.org")
        );
        assert_eq!(m.to_string(), "Ada Lovelace <ada@lab.org>");
        for bad in ["nobody", "x <y>", "<a@b.org>", "x <a@b.org"] {
            assert!(
                bad.parse::<Maintainer>().unwrap_err().contains("expected"),
                "{bad}"
            );
        }
        for placeholder in [
            "mrr user <user@example.com>",
            "x <a@mail.EXAMPLE.org>",
            "x <a@b.invalid>",
        ] {
            assert!(
                placeholder
                    .parse::<Maintainer>()
                    .unwrap_err()
                    .contains("reserved"),
                "{placeholder}"
            );
        }
    }

    #[test]
    fn every_problem_is_reported_at_once() {
        let r = Request {
            assembly: "thesis:AA-RR-RR",
            dof: 3,
            maintainer: "nobody",
            nodes: Some(&[1, 2]),
            canopen: true,
            has_bounds: false,
            samples: 0,
        };
        let (p, m, nodes) = r.check(Some(BoundsFit {
            path: "b.yaml",
            assembly: "thesis:RR-RR-AA",
            joints: 6,
            gains: 6,
            problems: vec!["own".into()],
        }));
        assert!(m.is_none());
        assert_eq!(nodes, [1, 2]);
        let all = p.join("\n");
        for want in [
            "--samples 0",
            "--maintainer `nobody`",
            "--nodes: 2 ids",
            "needs --bounds",
            "own",
            "it is for",
            "6 joints",
        ] {
            assert!(all.contains(want), "{want}: {all}");
        }
    }

    #[test]
    fn the_note_counts_the_pairs_left_checked() {
        let n = collision_note(10, (3, 1, 2), 500, 7, 0.001);
        assert!(
            n.contains("of 10 pairs")
                && n.contains("the other 4 stay checked")
                && n.contains("padded 1 mm"),
            "{n}"
        );
    }
}
