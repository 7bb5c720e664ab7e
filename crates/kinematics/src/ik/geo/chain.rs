//! A 6-joint chain in product-of-exponentials form, and its candidate
//! solutions.

use super::Line;
use crate::pose::Pose;

/// A 6-joint chain in product-of-exponentials form, possibly read
/// backwards.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Chain {
    pub lines: [Line; 6],
    pub home: Pose,
    /// Read from the tool: chain joint i is model joint 6 - i, with the
    /// opposite sign, and targets are inverted.
    pub mirrored: bool,
}

impl Chain {
    pub fn new(lines: [Line; 6], home: Pose) -> Chain {
        Chain {
            lines,
            home,
            mirrored: false,
        }
    }

    /// The same arm read from the tool: `B_i` is axis `7 - i` seen from
    /// the tool frame at q = 0.
    pub fn mirror(&self) -> Chain {
        let inv = self.home.inverse();
        let mut lines = self.lines;
        for (i, l) in lines.iter_mut().enumerate() {
            let (p, k) = self.lines[5 - i];
            *l = (inv.transform_point(&p), inv.rot * k);
        }
        Chain {
            lines,
            home: inv,
            mirrored: !self.mirrored,
        }
    }

    /// The chain's target for a model's target.
    pub fn target(&self, t: &Pose) -> Pose {
        if self.mirrored { t.inverse() } else { *t }
    }

    /// A chain joint vector as the model's.
    pub fn model_q(&self, q: &[f64; 6]) -> [f64; 6] {
        if self.mirrored {
            let mut m = [0.0; 6];
            for i in 0..6 {
                m[i] = -q[5 - i];
            }
            m
        } else {
            *q
        }
    }

    /// The model joint index of chain joint `i`.
    pub fn model_joint(&self, i: usize) -> usize {
        if self.mirrored { 5 - i } else { i }
    }
}

/// A candidate solution in chain joint order.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Candidate {
    pub q: [f64; 6],
    pub ls: bool,
    pub free: bool,
}
