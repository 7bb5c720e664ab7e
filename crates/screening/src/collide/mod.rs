//! Self-collision of a model's collision geometry with parry3d-f64.
//!
//! Every part with geometry becomes a parry shape (cylinders turned from
//! parry's y axis to our z axis, tubes as their outer cylinder, boxes as
//! cuboids), shrunk by a margin so that parts that only touch, such as mated
//! faces, do not count. Pairs of parts on the same body never count (they
//! are one rigid piece), nor pairs joined directly in the part tree (a
//! joint's stator and rotor, a tube and the module it is bolted to touch by
//! design). Every other pair, including a forearm folding back onto its own
//! upper arm across one joint, is prefiltered by bounding spheres, then
//! tested by `intersection_test`. The
//! ground is the plane z = 0 of the root frame: a moving part whose lowest
//! point is below it collides. A task's obstacles are fixed shapes in the
//! world, tested against every moving part the same way.

mod matrix;
pub(crate) mod ranges;

pub use matrix::{CollisionMatrix, PairReason, collision_matrix};

use mrr_kinematics::{Model, Pose, Shape};
use nalgebra::Vector3;
use parry3d_f64::math::{Pose as PPose, Rot3, Vec3};
use parry3d_f64::query::intersection_test;
use parry3d_f64::shape::{Cuboid, Cylinder, Shape as PShape};

/// Margin by which shapes shrink before testing, m.
pub const DEFAULT_MARGIN: f64 = 0.002;

#[derive(Debug, Clone)]
enum Geom {
    Cylinder {
        radius: f64,
        half: f64,
        shape: Cylinder,
    },
    Cuboid {
        half: Vector3<f64>,
        shape: Cuboid,
    },
}

/// The `body` of an obstacle's item: fixed in the world, not a robot body.
const WORLD: usize = usize::MAX;

#[derive(Debug, Clone)]
struct Item {
    /// The part (an index into `Model::parts`), or for an obstacle its
    /// index among the obstacles.
    part: usize,
    body: usize,
    /// Shape centre (axes of the part) in the part frame.
    center: Vector3<f64>,
    /// The bounding capsule: half-length along `axis` (in the part frame)
    /// and radius.
    axis: Vector3<f64>,
    half: f64,
    radius: f64,
    /// Bounding-sphere radius.
    sphere: f64,
    geom: Geom,
}

impl Item {
    /// Part `part` of body `body`: `shape` centred at `center` (in the
    /// part's frame), shrunk by `margin`.
    fn of(part: usize, body: usize, center: Vector3<f64>, shape: &Shape, margin: f64) -> Item {
        let geom = match *shape {
            Shape::Cylinder { radius, length }
            | Shape::Tube {
                outer_radius: radius,
                length,
                ..
            } => {
                let (r, h) = (
                    (radius - margin).max(1e-4),
                    (length / 2.0 - margin).max(1e-4),
                );
                Geom::Cylinder {
                    radius: r,
                    half: h,
                    shape: Cylinder::new(h, r),
                }
            }
            Shape::Box { size } => {
                let half = (size / 2.0).map(|x| (x - margin).max(1e-4));
                Geom::Cuboid {
                    half,
                    shape: Cuboid::new(Vec3::new(half.x, half.y, half.z)),
                }
            }
        };
        // Capsule bound: the cylinder's axis, or the box's longest axis.
        let (axis, half, radius) = match &geom {
            Geom::Cylinder { radius, half, .. } => (Vector3::z(), *half, *radius),
            Geom::Cuboid { half, .. } => {
                let k = half.imax();
                let mut rest = *half;
                rest[k] = 0.0;
                (Vector3::ith(k, 1.0), half[k], rest.norm())
            }
        };
        Item {
            part,
            body,
            center,
            axis,
            half,
            radius,
            sphere: radius.hypot(half),
            geom,
        }
    }
}

/// Distance between segments `p0 + s d0` and `p1 + t d1`, s, t in [-1, 1].
fn segment_distance(
    p0: &Vector3<f64>,
    d0: &Vector3<f64>,
    p1: &Vector3<f64>,
    d1: &Vector3<f64>,
) -> f64 {
    // Closest points of two segments (Ericson, Real-Time Collision Detection 5.1.9),
    // on the parametrisation x = centre + u * half-vector, u in [-1, 1].
    let r = p0 - p1;
    let (a, e, f) = (d0.dot(d0), d1.dot(d1), d1.dot(&r));
    let (s, t) = if a <= 1e-18 && e <= 1e-18 {
        (0.0, 0.0)
    } else if a <= 1e-18 {
        (0.0, (f / e).clamp(-1.0, 1.0))
    } else {
        let c = d0.dot(&r);
        if e <= 1e-18 {
            ((-c / a).clamp(-1.0, 1.0), 0.0)
        } else {
            let b = d0.dot(d1);
            let den = a * e - b * b;
            let mut s = if den > 1e-18 {
                ((b * f - c * e) / den).clamp(-1.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < -1.0 {
                t = -1.0;
                s = ((-b - c) / a).clamp(-1.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(-1.0, 1.0);
            }
            (s, t)
        }
    };
    ((p0 + d0 * s) - (p1 + d1 * t)).norm()
}

/// The collision model of one kinematic model, with scratch for poses.
#[derive(Debug, Clone)]
pub struct Collider {
    items: Vec<Item>,
    pairs: Vec<(usize, usize)>,
    /// Per pair, its answer at every pose when it is one: see
    /// [`Collider::turn_invariant`].
    fixed: Vec<Option<bool>>,
    frames: Vec<Pose>,
    parts: Vec<Pose>,
    world: Vec<(Vector3<f64>, nalgebra::Matrix3<f64>)>,
    /// The floor in the root frame: points `x` with `n . x + h = 0`, above
    /// it where positive.
    floor: (Vector3<f64>, f64),
    /// Pairs of a moving part's item and an obstacle's item.
    obstacle_pairs: Vec<(usize, usize)>,
    /// What every shape shrinks by, m (obstacles' too).
    margin: f64,
}

/// The contacts at one pose, each kind checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contacts {
    /// The part deepest below the floor (an index into `Model::parts`)
    /// and how deep, m.
    pub floor: Option<(usize, f64)>,
    /// The first pair of parts that meet.
    pub parts: Option<(usize, usize)>,
    /// The first part (an index into `Model::parts`) that meets an
    /// obstacle, and the obstacle (an index into the task's obstacles).
    pub obstacle: Option<(usize, usize)>,
}

/// What collided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hit {
    /// Two parts (indices into `Model::parts`).
    Parts(usize, usize),
    /// A part and the ground.
    Ground(usize),
    /// A part and an obstacle (its index among the task's obstacles).
    Obstacle(usize, usize),
}

impl Collider {
    /// The collision model of `model`, shapes shrunk by `margin`.
    pub fn new(model: &Model, margin: f64) -> Self {
        let joined = |a: usize, b: usize| {
            model.parts[a].parent == Some(b) || model.parts[b].parent == Some(a)
        };
        Self::with_pairs(model, margin, &|a, b| {
            model.parts[a].body != model.parts[b].body && !joined(a, b)
        })
    }

    /// The collision model of `model`, shapes shrunk by `margin` (a
    /// negative margin pads them), testing the pairs of parts (indices
    /// into `Model::parts`, with geometry) that `keep` accepts.
    pub fn with_pairs(model: &Model, margin: f64, keep: &dyn Fn(usize, usize) -> bool) -> Self {
        let mut items = Vec::new();
        for (k, p) in model.parts.iter().enumerate() {
            let Some(g) = &p.geometry else { continue };
            items.push(Item::of(k, p.body, g.center, &g.shape, margin));
        }
        let mut pairs = Vec::new();
        for a in 0..items.len() {
            for b in a + 1..items.len() {
                if keep(items[a].part, items[b].part) {
                    pairs.push((a, b));
                }
            }
        }
        let mut c = Collider {
            world: vec![(Vector3::zeros(), nalgebra::Matrix3::identity()); items.len()],
            fixed: vec![None; pairs.len()],
            items,
            pairs,
            frames: vec![Pose::IDENTITY; model.dof()],
            parts: vec![Pose::IDENTITY; model.parts.len()],
            floor: (Vector3::z(), 0.0),
            obstacle_pairs: Vec::new(),
            margin,
        };
        c.fixed = c.turn_invariant(model);
        c
    }

    /// The pairs whose answer is the same at every pose, with it: two
    /// shapes on neighbouring bodies move apart only by the turn of the
    /// joint between them, and where one of them is a cylinder on that
    /// joint's axis (a joint's housing, its rotor) the turn leaves the
    /// cylinder where it was, so the pair meets everywhere or nowhere.
    /// Answered once, at q = 0; `None` for every other pair. Such pairs
    /// sit close together by design, so they are the ones that most
    /// often get past the bounding capsules to GJK.
    fn turn_invariant(&mut self, model: &Model) -> Vec<Option<bool>> {
        let zeros = vec![0.0; model.dof()];
        self.place(model, &zeros);
        let mut axes = vec![(Vector3::zeros(), Vector3::z()); model.dof()];
        model.axes(&zeros, &mut axes);
        let on_axis = |k: usize, (o, u): &(Vector3<f64>, Vector3<f64>)| {
            let (c, r) = &self.world[k];
            matches!(self.items[k].geom, Geom::Cylinder { .. })
                && r.column(2).cross(u).norm() < 1e-9
                && (c - o).cross(u).norm() < 1e-9
        };
        self.pairs
            .iter()
            .map(|&(a, b)| {
                let (ba, bb) = (self.items[a].body, self.items[b].body);
                // Bodies j and j + 1 are parted by joint j alone.
                let j = ba.min(bb);
                (ba.abs_diff(bb) == 1 && (on_axis(a, &axes[j]) || on_axis(b, &axes[j])))
                    .then(|| self.meet(a, b))
            })
            .collect()
    }

    /// The same model with fixed obstacles: each a shape (centred on its
    /// frame, cylinders along z; a tube counts as its outer cylinder) and
    /// its frame in the root frame. Shapes shrink by the model's margin
    /// too. Every moving part is tested against each; the base's parts
    /// are not (they stand where the task puts them).
    /// A second call adds its obstacles after the first's (their indices
    /// continue).
    pub fn with_obstacles(mut self, obstacles: &[(Shape, Pose)]) -> Self {
        let margin = self.margin;
        let start = self.items.len();
        let before = self.items.iter().filter(|it| it.body == WORLD).count();
        for (k, (shape, pose)) in obstacles.iter().enumerate() {
            let item = Item::of(before + k, WORLD, Vector3::zeros(), shape, margin);
            self.world.push((pose.pos, pose.rot));
            self.items.push(item);
        }
        for a in 0..start {
            if self.items[a].body == 0 || self.items[a].body == WORLD {
                continue;
            }
            for b in start..self.items.len() {
                self.obstacle_pairs.push((a, b));
            }
        }
        self
    }

    /// The same model with the robot's base flange at `base` in a world
    /// whose floor is z = 0 (by default the base stands on it: the floor
    /// is the root frame's z = 0).
    pub fn with_base(mut self, base: &Pose) -> Self {
        self.floor = (base.rot.row(2).transpose(), base.pos.z);
        self
    }

    /// Number of part pairs that can collide.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// The first collision at `q`, if any: the floor first, then pairs of
    /// parts.
    pub fn check(&mut self, model: &Model, q: &[f64]) -> Option<Hit> {
        self.place(model, q);
        if let Some(k) = (0..self.items.len()).find(|&k| self.below_floor(k) > 0.0) {
            return Some(Hit::Ground(self.items[k].part));
        }
        if let Some((part, obstacle)) = self.meeting_obstacle() {
            return Some(Hit::Obstacle(part, obstacle));
        }
        self.meeting_parts().map(|(a, b)| Hit::Parts(a, b))
    }

    /// Both kinds of contact at `q`, each checked: the part deepest below
    /// the floor with its depth (m), and the first pair of parts that meet.
    pub fn contacts(&mut self, model: &Model, q: &[f64]) -> Contacts {
        self.place(model, q);
        let floor = (0..self.items.len())
            .map(|k| (self.items[k].part, self.below_floor(k)))
            .filter(|(_, d)| *d > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        Contacts {
            floor,
            parts: self.meeting_parts(),
            obstacle: self.meeting_obstacle(),
        }
    }

    /// Every shape's centre and axes in the root frame at `q`.
    fn place(&mut self, model: &Model, q: &[f64]) {
        model.part_poses(q, &mut self.frames, &mut self.parts);
        // Obstacles (last, fixed in the world) keep their frames.
        for (w, it) in self.world.iter_mut().zip(&self.items) {
            if it.body == WORLD {
                break;
            }
            let p = &self.parts[it.part];
            *w = (p.transform_point(&it.center), p.rot);
        }
    }

    /// How far shape `k`'s lowest point is below the floor (m; negative
    /// above it, and never for the base's parts).
    fn below_floor(&self, k: usize) -> f64 {
        let it = &self.items[k];
        if it.body == 0 || it.body == WORLD {
            return f64::NEG_INFINITY;
        }
        let (c, r) = &self.world[k];
        let (n, h) = &self.floor;
        // The floor's normal in the shape's axes.
        let z = r.transpose() * n;
        let depth = match &it.geom {
            // Lowest point: the axis ends, pushed down by the rim.
            Geom::Cylinder { radius, half, .. } => {
                let az = z[2];
                half * az.abs() + radius * (1.0 - az * az).max(0.0).sqrt()
            }
            Geom::Cuboid { half, .. } => {
                half.x * z[0].abs() + half.y * z[1].abs() + half.z * z[2].abs()
            }
        };
        depth - (n.dot(c) + h)
    }

    /// The first pair of parts (indices into `Model::parts`) that meet.
    fn meeting_parts(&self) -> Option<(usize, usize)> {
        self.pairs
            .iter()
            .zip(&self.fixed)
            .find(|&(&(a, b), fixed)| fixed.unwrap_or_else(|| self.meet(a, b)))
            .map(|(&(a, b), _)| (self.items[a].part, self.items[b].part))
    }

    /// The first moving part that meets an obstacle, and the obstacle.
    fn meeting_obstacle(&self) -> Option<(usize, usize)> {
        self.obstacle_pairs
            .iter()
            .find(|&&(a, b)| self.meet(a, b))
            .map(|&(a, b)| (self.items[a].part, self.items[b].part))
    }

    /// The pairs of parts tested, as indices into `Model::parts`.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.pairs
            .iter()
            .map(|&(a, b)| (self.items[a].part, self.items[b].part))
    }

    /// Whether each tested pair (in the order of [`Collider::pairs`]) whose
    /// `check` entry is true meets at `q`; the others are left false.
    pub fn meeting_pairs(&mut self, model: &Model, q: &[f64], check: &[bool], out: &mut [bool]) {
        self.place(model, q);
        for (k, &(a, b)) in self.pairs.iter().enumerate() {
            out[k] = check[k] && self.fixed[k].unwrap_or_else(|| self.meet(a, b));
        }
    }

    /// Whether shapes `a` and `b` (indices into the items) meet as placed.
    fn meet(&self, a: usize, b: usize) -> bool {
        let ((ca, ra), (cb, rb)) = (&self.world[a], &self.world[b]);
        let (ia, ib) = (&self.items[a], &self.items[b]);
        let rr = ia.radius + ib.radius;
        // Broad phase: bounding spheres, then bounding capsules.
        let s = ia.sphere + ib.sphere;
        if (ca - cb).norm_squared() > s * s {
            return false;
        }
        if segment_distance(ca, &(ra * ia.axis * ia.half), cb, &(rb * ib.axis * ib.half)) > rr {
            return false;
        }
        let (pa, pb) = (self.parry_pose(a), self.parry_pose(b));
        intersection_test(&pa, self.shape(a), &pb, self.shape(b))
            .map(|r| r.intersecting)
            .unwrap_or(false)
    }

    fn shape(&self, k: usize) -> &dyn PShape {
        match &self.items[k].geom {
            Geom::Cylinder { shape, .. } => shape,
            Geom::Cuboid { shape, .. } => shape,
        }
    }

    fn parry_pose(&self, k: usize) -> PPose {
        let (c, r) = &self.world[k];
        // parry's cylinders run along y; ours along z: turn +90 deg about x.
        let r = match self.items[k].geom {
            Geom::Cylinder { .. } => {
                r * nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0)
            }
            Geom::Cuboid { .. } => *r,
        };
        let m = parry3d_f64::math::Mat3::from_cols(
            Vec3::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]),
            Vec3::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]),
            Vec3::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]),
        );
        PPose::from_parts(Vec3::new(c.x, c.y, c.z), Rot3::from_mat3(&m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// A pair answered once for every pose is one whose shapes keep
    /// their distance (parry's) at every pose, and it answers as parry
    /// does, at each of 40 seeded random poses, on all 64 thesis
    /// assemblies, with the shapes shrunk as screening shrinks them and
    /// padded by 2 cm (so that some such pairs meet); and such pairs
    /// exist, meeting and not.
    #[test]
    fn turn_invariant_pairs_answer_as_parry_does_at_every_pose() {
        let cat = mrr_catalog::embedded().unwrap();
        let thesis = mrr_assembly::Enumeration::new(&cat, "thesis").unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut apart, mut meeting, mut other) = (0, 0, 0);
        for i in 0..thesis.len() {
            let model = Model::new(&thesis.get(i).unwrap()).unwrap();
            let mut q = vec![0.0; model.dof()];
            for margin in [DEFAULT_MARGIN, -0.02] {
                let mut c = Collider::new(&model, margin);
                let distance = |c: &Collider, a: usize, b: usize| {
                    parry3d_f64::query::distance(
                        &c.parry_pose(a),
                        c.shape(a),
                        &c.parry_pose(b),
                        c.shape(b),
                    )
                    .unwrap()
                    .distance
                };
                c.place(&model, &q);
                let at_home: Vec<f64> = c.pairs.iter().map(|&(a, b)| distance(&c, a, b)).collect();
                for f in &c.fixed {
                    match f {
                        Some(true) => meeting += 1,
                        Some(false) => apart += 1,
                        None => other += 1,
                    }
                }
                for _ in 0..40 {
                    for (x, j) in q.iter_mut().zip(&model.joints) {
                        *x = rng.random_range(j.lower..=j.upper);
                    }
                    c.place(&model, &q);
                    for (k, &(a, b)) in c.pairs.iter().enumerate() {
                        if let Some(f) = c.fixed[k] {
                            assert_eq!(f, c.meet(a, b), "{i}: pair {k} at {q:?}");
                            let d = distance(&c, a, b);
                            assert!(
                                (d - at_home[k]).abs() < 1e-6,
                                "{i}: pair {k} at {q:?}: {d} vs {}",
                                at_home[k]
                            );
                        }
                    }
                }
                q.fill(0.0);
            }
        }
        assert!(
            apart > 0 && meeting > 0 && other > 0,
            "{apart} {meeting} {other}"
        );
    }
}
