//! Walking the Science2019 space in Timor's order.

use super::space::Science2019;

/// Walks a [`Science2019`] space; each step writes the next assembly's
/// module sequence (database indices) into a buffer it lends out, so a
/// walk of millions allocates nothing after the first few.
#[derive(Debug, Clone)]
pub struct Cursor<'s, 'c> {
    pub(super) space: &'s Science2019<'c>,
    /// Index of the (augmented base, augmented eef) pair.
    pub(super) pair: usize,
    /// Index into that pair's joint combinations.
    pub(super) jc: usize,
    /// Per neighbouring joint pair, the index of its link combination.
    pub(super) links: Vec<usize>,
    pub(super) started: bool,
    pub(super) buf: Vec<usize>,
}

impl Cursor<'_, '_> {
    /// The next assembly's modules, base first, or `None` at the end.
    #[allow(clippy::should_implement_trait, reason = "it lends its buffer")]
    pub fn next(&mut self) -> Option<&[usize]> {
        let s = self.space;
        if self.started {
            self.advance();
        } else {
            self.started = true;
            self.skip_empty();
        }
        if self.pair >= s.combos.len() {
            return None;
        }
        let ne = s.augmented_eefs.len();
        let (b, e) = (self.pair / ne, self.pair % ne);
        let jc = &s.joint_combinations[s.combos[self.pair][self.jc] as usize];
        self.buf.clear();
        self.buf.extend_from_slice(&s.augmented_bases[b]);
        for (i, &j) in jc.iter().enumerate() {
            self.buf.push(s.joints[j]);
            if i + 1 < jc.len() {
                let lcs = &s.between[j * s.nj + jc[i + 1]];
                let lc = &s.link_combinations[lcs[self.links[i]] as usize];
                self.buf.extend_from_slice(lc);
            }
        }
        self.buf.extend_from_slice(&s.augmented_eefs[e]);
        Some(&self.buf)
    }

    /// Move past pairs without joint combinations; reset the link indices.
    fn skip_empty(&mut self) {
        let s = self.space;
        while self.pair < s.combos.len() && self.jc >= s.combos[self.pair].len() {
            self.pair += 1;
            self.jc = 0;
        }
        self.reset_links();
    }

    fn reset_links(&mut self) {
        let s = self.space;
        self.links.clear();
        if self.pair < s.combos.len() {
            let jc = &s.joint_combinations[s.combos[self.pair][self.jc] as usize];
            self.links.resize(jc.len().saturating_sub(1), 0);
        }
    }

    fn advance(&mut self) {
        let s = self.space;
        let jc = &s.joint_combinations[s.combos[self.pair][self.jc] as usize];
        // Links fastest, the last joint pair's first.
        for i in (0..self.links.len()).rev() {
            let n = s.between[jc[i] * s.nj + jc[i + 1]].len();
            if self.links[i] + 1 < n {
                self.links[i] += 1;
                return;
            }
            self.links[i] = 0;
        }
        self.jc += 1;
        self.skip_empty();
    }
}
