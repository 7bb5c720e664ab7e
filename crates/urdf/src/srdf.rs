//! SRDF: MoveIt's semantic description of a model. One planning group
//! `arm`, the chain from the root link to the tool centre point; the end
//! effector `tool` (the tool's links, attached to the last joint's rotor
//! side); a `home` state at zero; and the pairs of links whose collision
//! checks MoveIt may skip, each with its reason, as MoveIt Setup Assistant
//! writes them.

use crate::{Error, Xml, element};
use mrr_kinematics::{Model, PartJoint};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};

/// Why a pair of links need not be checked (MoveIt's reasons).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Reason {
    /// Joined directly, or through links without geometry.
    Adjacent,
    /// In collision at the home state (they touch by design).
    Default,
    /// Never in collision over the sampled states.
    Never,
}

impl Reason {
    /// The reason attribute MoveIt writes.
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Adjacent => "Adjacent",
            Reason::Default => "Default",
            Reason::Never => "Never",
        }
    }
}

/// A pair of links whose collision checks are disabled.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DisabledPair {
    /// First link.
    pub link1: String,
    /// Second link.
    pub link2: String,
    /// Why.
    pub reason: Reason,
}

/// The links of the end effector: the parts after the last revolute
/// joint's rotor body that carry the tool (from the first part of the
/// last body that is not the rotor or its bracket), and the part they hang
/// from.
fn end_effector(model: &Model) -> (Vec<&str>, &str) {
    let last = model.dof();
    let body: Vec<&mrr_kinematics::Part> = model.parts.iter().filter(|p| p.body == last).collect();
    let tool: Vec<&str> = body
        .iter()
        .filter(|p| {
            !matches!(p.joint, PartJoint::Revolute(_))
                && !p.name.ends_with("_rotor")
                && !p.name.ends_with("_bracket")
        })
        .map(|p| p.name.as_str())
        .collect();
    let parent = body
        .iter()
        .find(|p| tool.first() == Some(&p.name.as_str()))
        .and_then(|p| p.parent)
        .map_or("base", |k| model.parts[k].name.as_str());
    (tool, parent)
}

/// The SRDF text of a model named `name` with its disabled pairs.
pub fn to_string(model: &Model, name: &str, disabled: &[DisabledPair]) -> Result<String, Error> {
    write(model, name, disabled)
        .map(|b| String::from_utf8(b).unwrap_or_default())
        .map_err(|source| Error::Write {
            robot: name.to_owned(),
            what: "SRDF",
            source,
        })
}

fn write(model: &Model, name: &str, disabled: &[DisabledPair]) -> std::io::Result<Vec<u8>> {
    let root = model
        .parts
        .iter()
        .find(|p| p.parent.is_none())
        .map_or("base", |p| p.name.as_str());
    let tip = model.parts.last().map_or(root, |p| p.name.as_str());
    let (tool, tool_parent) = end_effector(model);
    let mut w: Xml = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("utf-8"), None)))?;
    w.create_element("robot")
        .with_attribute(("name", name))
        .write_inner_content(|w| {
            w.create_element("group")
                .with_attribute(("name", "arm"))
                .write_inner_content(|w| {
                    element(w, "chain", &[("base_link", root), ("tip_link", tip)])
                })?;
            if !tool.is_empty() {
                w.create_element("group")
                    .with_attribute(("name", "tool"))
                    .write_inner_content(|w| {
                        for l in &tool {
                            element(w, "link", &[("name", l)])?;
                        }
                        Ok(())
                    })?;
            }
            w.create_element("group_state")
                .with_attributes([("name", "home"), ("group", "arm")])
                .write_inner_content(|w| {
                    for j in &model.joints {
                        element(w, "joint", &[("name", &j.name), ("value", "0")])?;
                    }
                    Ok(())
                })?;
            if !tool.is_empty() {
                element(
                    w,
                    "end_effector",
                    &[
                        ("name", "tool"),
                        ("parent_link", tool_parent),
                        ("group", "tool"),
                        ("parent_group", "arm"),
                    ],
                )?;
            }
            for p in disabled {
                element(
                    w,
                    "disable_collisions",
                    &[
                        ("link1", &p.link1),
                        ("link2", &p.link2),
                        ("reason", p.reason.as_str()),
                    ],
                )?;
            }
            Ok(())
        })?;
    let mut out = w.into_inner();
    out.push(b'\n');
    Ok(out)
}
