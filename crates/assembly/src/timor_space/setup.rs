//! Setting up the Science2019 space: which module follows which, and the
//! link and joint combinations, each refused past its limit.

use super::space::{ModuleClass, SpaceSettings, classify};
use mrr_catalog::timor::{Gender, ModuleDb};

/// The most link combinations the space sets up (Timor refuses 1e8).
const MAX_LINK_COMBINATIONS: f64 = 1e8;

/// The most joint-module sequences the space tries while it sets up.
const MAX_JOINT_SEQUENCES: u64 = 20_000_000;

/// Settings whose fewest is above their most are refused.
pub(super) fn check_settings(settings: &SpaceSettings) -> Result<(), String> {
    if settings.min_dof > settings.max_dof {
        return Err(format!(
            "--min-dof {} is above --max-dof {}",
            settings.min_dof, settings.max_dof
        ));
    }
    if settings.min_links_between > settings.max_links_between {
        return Err("the fewest links between joints is above the most".into());
    }
    Ok(())
}

/// The modules of a database by their class in the space, each sorted by
/// id (database indices).
pub(super) struct Classes {
    pub(super) bases: Vec<usize>,
    pub(super) links: Vec<usize>,
    pub(super) joints: Vec<usize>,
    pub(super) eefs: Vec<usize>,
}

impl Classes {
    /// Every module classified; refused, a database without one of each
    /// class, or a link or joint module that cannot sit in a serial chain.
    pub(super) fn of(db: &ModuleDb) -> Result<Classes, String> {
        let mut c = Classes {
            bases: Vec::new(),
            links: Vec::new(),
            joints: Vec::new(),
            eefs: Vec::new(),
        };
        for (i, m) in db.modules.iter().enumerate() {
            match classify(m)? {
                ModuleClass::Base => c.bases.push(i),
                ModuleClass::Link => c.links.push(i),
                ModuleClass::Joint => c.joints.push(i),
                ModuleClass::EndEffector => c.eefs.push(i),
            }
        }
        let by_id =
            |v: &mut Vec<usize>| v.sort_by(|&a, &b| db.modules[a].id.cmp(&db.modules[b].id));
        by_id(&mut c.bases);
        by_id(&mut c.links);
        by_id(&mut c.joints);
        by_id(&mut c.eefs);
        if c.bases.is_empty() || c.links.is_empty() || c.joints.is_empty() || c.eefs.is_empty() {
            return Err(format!(
                "the space needs at least one base, link, joint and end-effector module; the database has {}, {}, {} and {}",
                c.bases.len(),
                c.links.len(),
                c.joints.len(),
                c.eefs.len()
            ));
        }
        for &i in c.links.iter().chain(&c.joints) {
            let m = &db.modules[i];
            let g: Vec<Gender> = m.connectors().map(|(_, c)| c.gender).collect();
            if g.len() != 2 || !g.contains(&Gender::Male) || !g.contains(&Gender::Female) {
                return Err(format!(
                    "module `{}` needs one male and one female connector to sit in a serial chain",
                    m.id
                ));
            }
        }
        Ok(c)
    }
}

/// `follows[a][b]`: a male connector of module a mates a female one of
/// b; refused, hermaphroditic connectors and a module joined to none of
/// the others (Timor's weak connectivity).
pub(super) fn follows(db: &ModuleDb) -> Result<Vec<Vec<bool>>, String> {
    let n = db.modules.len();
    let mut follows = vec![vec![false; n]; n];
    let mut adjacent = vec![vec![false; n]; n];
    for a in 0..n {
        for b in 0..n {
            for (_, ca) in db.modules[a].connectors() {
                for (_, cb) in db.modules[b].connectors() {
                    if ca.mates(cb) {
                        if ca.gender == Gender::Hermaphroditic {
                            return Err(format!(
                                "module `{}`: hermaphroditic connectors do not give a direction along a chain",
                                db.modules[a].id
                            ));
                        }
                        adjacent[a][b] = true;
                        if ca.gender == Gender::Male {
                            follows[a][b] = true;
                        }
                    }
                }
            }
        }
    }
    let mut seen = vec![false; n];
    let mut stack = vec![0];
    seen[0] = true;
    while let Some(a) = stack.pop() {
        for b in 0..n {
            if (adjacent[a][b] || adjacent[b][a]) && !seen[b] {
                seen[b] = true;
                stack.push(b);
            }
        }
    }
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(format!(
            "module `{}` connects to no chain of the others",
            db.modules[i].id
        ));
    }
    Ok(follows)
}

/// Link combinations: by length, then in lexicographic order; each link
/// followed by one it carries.
pub(super) fn link_combinations(
    links: &[usize],
    settings: &SpaceSettings,
    follows: &[Vec<bool>],
) -> Result<Vec<Vec<usize>>, String> {
    if (links.len() as f64).powi(settings.max_links_between as i32) > MAX_LINK_COMBINATIONS {
        return Err(format!(
            "{} links up to {} between joints: too many link combinations to set up",
            links.len(),
            settings.max_links_between
        ));
    }
    let mut link_combinations = Vec::new();
    for len in settings.min_links_between..=settings.max_links_between {
        let mut combo = Vec::with_capacity(len);
        sequences(
            links,
            len,
            &mut combo,
            &mut |c| c.windows(2).all(|w| follows[w[0]][w[1]]),
            &mut |c| link_combinations.push(c.to_vec()),
        );
    }
    Ok(link_combinations)
}

/// Per (parent joint, child joint) positions in `joints`: the link
/// combinations (indices) that fit between them.
pub(super) fn between(
    joints: &[usize],
    link_combinations: &[Vec<usize>],
    follows: &[Vec<bool>],
) -> Vec<Vec<u32>> {
    let nj = joints.len();
    let mut between = vec![Vec::new(); nj * nj];
    for (p, &pj) in joints.iter().enumerate() {
        for (c, &cj) in joints.iter().enumerate() {
            for (k, lc) in link_combinations.iter().enumerate() {
                let ok = match (lc.first(), lc.last()) {
                    (Some(&f), Some(&l)) => follows[pj][f] && follows[l][cj],
                    _ => follows[pj][cj],
                };
                if ok {
                    between[p * nj + c].push(k as u32);
                }
            }
        }
    }
    between
}

/// The sequences of joint modules (database indices) within the DoF
/// range, each pair with links that fit between them and the ends
/// attachable to an end-effector and a base; refused past
/// [`MAX_JOINT_SEQUENCES`] tried (a `--max-dof` far beyond the modules'
/// would otherwise run for ever).
pub(super) fn joint_combinations(
    db: &ModuleDb,
    settings: &SpaceSettings,
    classes: &Classes,
    between: &[Vec<u32>],
) -> Result<Vec<Vec<usize>>, String> {
    let joints = &classes.joints;
    let nj = joints.len();
    let joint_pos = |m: usize| joints.iter().position(|&j| j == m).unwrap_or(0);
    let can_attach = |set: &[usize], j: usize| {
        set.iter()
            .any(|&e| db.modules[j].can_connect(&db.modules[e]))
    };
    let dof: Vec<usize> = (0..db.modules.len()).map(|i| db.modules[i].dof()).collect();
    let mut joint_combinations = Vec::new();
    let mut tried = 0u64;
    for len in 0..=settings.max_dof {
        let mut combo = Vec::with_capacity(len);
        sequences(
            joints,
            len,
            &mut combo,
            &mut |c| {
                tried += 1;
                tried <= MAX_JOINT_SEQUENCES
                    && c.iter().map(|&j| dof[j]).sum::<usize>() <= settings.max_dof
                    && c.windows(2)
                        .all(|w| !between[joint_pos(w[0]) * nj + joint_pos(w[1])].is_empty())
            },
            &mut |c| {
                let d: usize = c.iter().map(|&j| dof[j]).sum();
                let ends = match (c.first(), c.last()) {
                    (Some(&f), Some(&l)) => {
                        can_attach(&classes.eefs, l) && can_attach(&classes.bases, f)
                    }
                    _ => true,
                };
                if d >= settings.min_dof && ends {
                    joint_combinations.push(c.to_vec());
                }
            },
        );
    }
    if tried > MAX_JOINT_SEQUENCES {
        return Err(format!(
            "{} joint modules up to {} DoF: more than {MAX_JOINT_SEQUENCES} joint sequences to set up",
            joints.len(),
            settings.max_dof
        ));
    }
    Ok(joint_combinations)
}

/// Each base alone, then followed by each link combination of up to
/// `max_links_before` links that it carries.
pub(super) fn augmented_bases(
    bases: &[usize],
    link_combinations: &[Vec<usize>],
    settings: &SpaceSettings,
    follows: &[Vec<bool>],
) -> Vec<Vec<usize>> {
    let mut augmented_bases = Vec::new();
    for &b in bases {
        augmented_bases.push(vec![b]);
        for lc in link_combinations {
            if !lc.is_empty() && lc.len() <= settings.max_links_before && follows[b][lc[0]] {
                augmented_bases.push(std::iter::once(b).chain(lc.iter().copied()).collect());
            }
        }
    }
    augmented_bases
}

/// Each end-effector alone, then after each link combination of up to
/// `max_links_after` links that carries it.
pub(super) fn augmented_eefs(
    eefs: &[usize],
    link_combinations: &[Vec<usize>],
    settings: &SpaceSettings,
    follows: &[Vec<bool>],
) -> Vec<Vec<usize>> {
    let mut augmented_eefs = Vec::new();
    for &e in eefs {
        augmented_eefs.push(vec![e]);
        for lc in link_combinations {
            if !lc.is_empty()
                && lc.len() <= settings.max_links_after
                && follows[lc[lc.len() - 1]][e]
            {
                augmented_eefs.push(lc.iter().copied().chain(std::iter::once(e)).collect());
            }
        }
    }
    augmented_eefs
}

/// Per (augmented base, augmented eef): the joint combinations that fit
/// between them, the joint-less chain last as Timor appends it.
pub(super) fn combos(
    augmented_bases: &[Vec<usize>],
    augmented_eefs: &[Vec<usize>],
    joint_combinations: &[Vec<usize>],
    follows: &[Vec<bool>],
) -> Vec<Vec<u32>> {
    let empty = joint_combinations.iter().position(Vec::is_empty);
    let mut combos = Vec::with_capacity(augmented_bases.len() * augmented_eefs.len());
    for b in augmented_bases {
        let bl = b[b.len() - 1];
        for e in augmented_eefs {
            let e0 = e[0];
            let mut v: Vec<u32> = joint_combinations
                .iter()
                .enumerate()
                .filter(|(_, j)| !j.is_empty() && follows[bl][j[0]] && follows[j[j.len() - 1]][e0])
                .map(|(i, _)| i as u32)
                .collect();
            if let Some(i) = empty
                && follows[bl][e0]
            {
                v.push(i as u32);
            }
            combos.push(v);
        }
    }
    combos
}

/// Every sequence of `len` items of `from`, in lexicographic order, whose
/// prefixes pass `keep`; `emit` gets each full one.
fn sequences(
    from: &[usize],
    len: usize,
    combo: &mut Vec<usize>,
    keep: &mut dyn FnMut(&[usize]) -> bool,
    emit: &mut dyn FnMut(&[usize]),
) {
    if combo.len() == len {
        emit(combo);
        return;
    }
    for &x in from {
        combo.push(x);
        if keep(combo) {
            sequences(from, len, combo, keep, emit);
        }
        combo.pop();
    }
}
