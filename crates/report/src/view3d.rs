//! The 3-D view on an assembly page: three.js (vendored, r159, MIT, one
//! classic script `three.min.js` beside the pages, which loads from
//! `file://` where ES modules do not) draws the model's own primitives.
//!
//! The kinematics is exported as data: each part's transform from its
//! parent at q = 0 (the URDF joint origin) and the joint that turns it about
//! its z axis. The page composes `world = world(parent) * origin * Rz(q)`,
//! the URDF's rule, and nothing else. The data also carries the pose of
//! every part at one check configuration, so the page's composition is
//! compared with the model's own forward kinematics (`#selftest`).

use mrr_kinematics::{Model, Part, PartJoint, Pose, Shape};
use mrr_screening::AssemblyResult;
use serde::Serialize;

/// three.js r159's `build/three.min.js` (npm `three@0.159.0`), unmodified.
pub const THREE_JS: &str = include_str!("../assets/three.min.js");
/// Its licence (MIT).
pub const THREE_LICENSE: &str = include_str!("../assets/three.LICENSE");
/// The page's script: builds the scene from the data block.
const VIEW_JS: &str = include_str!("../assets/view3d.js");

#[derive(Debug, Serialize)]
struct PartData {
    name: String,
    /// Index of the parent part, or -1 for the root.
    parent: i64,
    /// The transform from the parent at q = 0, row-major 3 x 4.
    origin: [f64; 12],
    /// The joint that turns this part about its z axis, or -1.
    joint: i64,
    /// `cylinder` or `box`, or empty for a frame without geometry.
    shape: &'static str,
    /// Cylinder radius and length, or box sizes, m.
    size: [f64; 3],
    /// The shape's centre in the part frame, m.
    center: [f64; 3],
    /// `housing`, `rotor` or `link`.
    material: &'static str,
}

#[derive(Debug, Serialize)]
struct JointData {
    name: String,
    lower: f64,
    upper: f64,
}

#[derive(Debug, Serialize)]
struct TaskData {
    name: String,
    position: [f64; 3],
    reachable: bool,
    /// The screening's solution for the point, if reached.
    q: Option<Vec<f64>>,
}

#[derive(Debug, Serialize)]
struct SceneData {
    parts: Vec<PartData>,
    joints: Vec<JointData>,
    /// A configuration and every part's world pose there (row-major 3 x 4)
    /// by the model's forward kinematics.
    check_q: Vec<f64>,
    check_poses: Vec<[f64; 12]>,
    /// Workspace samples: tool positions and manipulability.
    cloud: Vec<[f64; 4]>,
    /// The largest manipulability of the cloud (the colour bar's top).
    manipulability_max: f64,
    tasks: Vec<TaskData>,
    /// The parts that meet (or reach below the floor) at home.
    colliding: Vec<String>,
}

fn rows(p: &Pose) -> [f64; 12] {
    let (r, t) = (&p.rot, &p.pos);
    [
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        t.x,
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        t.y,
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
        t.z,
    ]
}

fn poses(model: &Model, q: &[f64]) -> Vec<Pose> {
    let mut frames = vec![Pose::IDENTITY; model.dof()];
    let mut poses = vec![Pose::IDENTITY; model.parts.len()];
    model.part_poses(q, &mut frames, &mut poses);
    poses
}

/// Part `k`'s entry: its origin in its parent's frame at home, its joint,
/// shape and material.
fn part_data(home: &[Pose], k: usize, p: &Part) -> PartData {
    let origin = match p.parent {
        Some(q) => home[q].inverse() * home[k],
        None => home[k],
    };
    let (shape, size) = match p.geometry.as_ref().map(|g| g.shape) {
        Some(Shape::Cylinder { radius, length })
        | Some(Shape::Tube {
            outer_radius: radius,
            length,
            ..
        }) => ("cylinder", [radius, length, 0.0]),
        Some(Shape::Box { size }) => ("box", [size.x, size.y, size.z]),
        None => ("", [0.0; 3]),
    };
    let c = p.geometry.as_ref().map_or([0.0; 3], |g| g.center.into());
    PartData {
        name: p.name.clone(),
        parent: p.parent.map_or(-1, |q| q as i64),
        origin: rows(&origin),
        joint: match p.joint {
            PartJoint::Revolute(i) => i as i64,
            _ => -1,
        },
        shape,
        size,
        center: c,
        material: if p.name.ends_with("_rotor") || p.name.ends_with("_bracket") {
            "rotor"
        } else if p.name.ends_with("_stator") {
            "housing"
        } else {
            "link"
        },
    }
}

/// The data block of a model's view.
fn scene(model: &Model, r: &AssemblyResult, tasks: &[(String, [f64; 3])]) -> SceneData {
    let home = poses(model, &vec![0.0; model.dof()]);
    let parts = model
        .parts
        .iter()
        .enumerate()
        .map(|(k, p)| part_data(&home, k, p))
        .collect();
    // The check configuration: 80 % of the way up each range.
    let check_q: Vec<f64> = model
        .joints
        .iter()
        .map(|j| j.lower + 0.8 * (j.upper - j.lower))
        .collect();
    let check_poses = poses(model, &check_q).iter().map(rows).collect();
    let cloud: Vec<[f64; 4]> = r
        .samples
        .iter()
        .map(|s| [s.tool[0], s.tool[1], s.tool[2], s.manipulability])
        .collect();
    let manipulability_max = cloud.iter().map(|c| c[3]).fold(0.0, f64::max);
    let mut colliding: Vec<String> = r.home_parts.iter().flatten().cloned().collect();
    colliding.extend(r.home_floor.iter().map(|f| f.part.clone()));
    SceneData {
        parts,
        joints: model
            .joints
            .iter()
            .map(|j| JointData {
                name: j.name.clone(),
                lower: j.lower,
                upper: j.upper,
            })
            .collect(),
        check_q,
        check_poses,
        cloud,
        manipulability_max,
        tasks: tasks
            .iter()
            .map(|(name, position)| {
                let found = r
                    .task
                    .iter()
                    .flat_map(|t| &t.points)
                    .find(|p| p.name == *name);
                TaskData {
                    name: name.clone(),
                    position: *position,
                    reachable: found.is_some_and(|p| p.reachable),
                    q: found.filter(|p| p.reachable).and_then(|p| p.q.clone()),
                }
            })
            .collect(),
        colliding,
    }
}

/// Every `-0.0` in `v` made `0.0`: the page's data carries no negative
/// zero (rotation entries of exactly -0 are common).
fn positive_zeros(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Number(n)
            if n.as_f64().is_some_and(|x| x == 0.0 && x.is_sign_negative()) =>
        {
            *v = serde_json::json!(0.0);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(positive_zeros),
        serde_json::Value::Object(o) => o.values_mut().for_each(positive_zeros),
        _ => {}
    }
}

/// The view's HTML: the canvas, the sliders and overlay toggles, the data
/// block and the script. `three` is the path of `three.min.js` from the
/// page.
pub fn html(
    model: &Model,
    r: &AssemblyResult,
    tasks: &[(String, [f64; 3])],
    three: &str,
) -> String {
    let mut value = serde_json::to_value(scene(model, r, tasks)).unwrap_or_default();
    positive_zeros(&mut value);
    let data = value
        .to_string()
        // The block must not end the script element early.
        .replace("</", "<\\/");
    format!(
        r#"<div id="view3d"><canvas id="view3d-canvas" width="720" height="520"></canvas>
<div id="view3d-panel"><div id="view3d-sliders"></div>
<label><input type="checkbox" id="show-cloud"> workspace, coloured by manipulability</label><br>
<label><input type="checkbox" id="show-tasks" checked> task points (green reached, red not)</label><br>
<label><input type="checkbox" id="show-colliding" checked> parts meeting at home (red)</label>
<div id="view3d-bar"><span>manipulability (m^3)</span><div class="bar"></div><span id="bar-lo">0</span><span id="bar-hi"></span></div>
<div id="view3d-tasks"></div>
<p>Drag to turn, wheel to zoom.</p></div></div>
<pre id="view3d-selftest"></pre>
<script src="{three}"></script>
<script type="application/json" id="scene-data">{data}</script>
<script>{VIEW_JS}</script>
"#
    )
}
