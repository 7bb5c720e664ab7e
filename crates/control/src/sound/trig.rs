//! Trigonometric polynomials of degree 2 per angle: a term's exact
//! representation from its samples.

/// A trigonometric polynomial of degree at most 2 in each of `d` angles:
/// coefficients on the basis `1, cos x, sin x, cos 2x, sin 2x` per angle,
/// index `sum_k b_k 5^k`. The angles are `vars` of the search's box; the
/// ones a term does not depend on are left out (their coefficients are
/// round-off, counted in `pad`).
pub(super) struct TrigPoly {
    pub(super) d: usize,
    pub(super) vars: Vec<usize>,
    pub(super) c: Vec<f64>,
    /// Global bounds of the second derivatives, `d x d`.
    pub(super) s2: Vec<f64>,
    /// Round-off allowance, plus the coefficients left out.
    pub(super) pad: f64,
}

/// Basis values and derivatives at `x`.
fn basis(x: f64) -> ([f64; 5], [f64; 5]) {
    let (s, c) = x.sin_cos();
    let (s2, c2) = (2.0 * x).sin_cos();
    ([1.0, c, s, c2, s2], [0.0, -s, c, -2.0 * s2, 2.0 * c2])
}

const FREQ: [f64; 5] = [0.0, 1.0, 1.0, 2.0, 2.0];

impl TrigPoly {
    /// From the values on the grid `2 pi j / 5` in every angle (index `sum_k
    /// j_k 5^k`), by a 5-point real DFT along each angle.
    pub(super) fn from_samples(d: usize, mut v: Vec<f64>) -> TrigPoly {
        let size = v.len();
        let grid: Vec<[f64; 5]> = (0..5)
            .map(|j| basis(std::f64::consts::TAU * j as f64 / 5.0).0)
            .collect();
        let mut fiber = [0.0; 5];
        for axis in 0..d {
            let stride = 5usize.pow(axis as u32);
            for start in (0..size).filter(|s| (s / stride).is_multiple_of(5)) {
                for (j, f) in fiber.iter_mut().enumerate() {
                    *f = v[start + j * stride];
                }
                for b in 0..5 {
                    let w = if b == 0 { 0.2 } else { 0.4 };
                    v[start + b * stride] = w * (0..5).map(|j| fiber[j] * grid[j][b]).sum::<f64>();
                }
            }
        }
        let total: f64 = v.iter().map(|c| c.abs()).sum();
        // An angle the term does not depend on: every coefficient with a
        // nonzero frequency in it is round-off. Leave those coefficients
        // out and count them in the pad (a basis product is at most 1).
        let negligible = 1e-13 * total;
        let mut dropped = 0.0;
        let mut keep: Vec<usize> = Vec::with_capacity(d);
        let mut digits: Vec<usize> = (0..d).collect();
        let mut c = v;
        let mut dd = d;
        let mut axis = 0;
        while axis < dd {
            let stride = 5usize.pow(axis as u32);
            let outside: f64 = c
                .iter()
                .enumerate()
                .filter(|(idx, _)| !(idx / stride).is_multiple_of(5))
                .map(|(_, x)| x.abs())
                .sum();
            if outside <= negligible {
                dropped += outside;
                c = c
                    .iter()
                    .enumerate()
                    .filter(|(idx, _)| (idx / stride).is_multiple_of(5))
                    .map(|(_, &x)| x)
                    .collect();
                digits.remove(axis);
                dd -= 1;
            } else {
                keep.push(digits[axis]);
                axis += 1;
            }
        }
        let d = dd;
        let mut s2 = vec![0.0; d * d];
        for (idx, &x) in c.iter().enumerate() {
            let f: Vec<f64> = (0..d)
                .map(|k| FREQ[(idx / 5usize.pow(k as u32)) % 5])
                .collect();
            for k in 0..d {
                for m in 0..d {
                    s2[k * d + m] += x.abs() * f[k] * f[m];
                }
            }
        }
        TrigPoly {
            d,
            vars: keep,
            c,
            s2,
            pad: 1e-10 * total + 1e-12 + dropped * (1.0 + 1e-12),
        }
    }

    /// Coefficients a box evaluation passes over.
    pub(super) fn len(&self) -> usize {
        self.c.len()
    }

    /// Value and gradient (over this term's own angles) at the point `x`
    /// of the search's box, contracting one angle at a time (the first
    /// angle is the fastest index).
    #[cfg(test)]
    pub(super) fn eval(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        // tensors[0]: contracted with the basis so far; tensors[1 + k]: with
        // the derivative's basis on angle k.
        let mut tensors: Vec<Vec<f64>> = vec![self.c.clone()];
        for (axis, &var) in self.vars.iter().enumerate() {
            let (b, db) = basis(x[var]);
            let len = tensors[0].len() / 5;
            let contract = |t: &[f64], w: &[f64; 5]| -> Vec<f64> {
                (0..len)
                    .map(|g| (0..5).map(|j| t[5 * g + j] * w[j]).sum())
                    .collect()
            };
            let mut next: Vec<Vec<f64>> = Vec::with_capacity(axis + 2);
            next.push(contract(&tensors[0], &b));
            for t in &tensors[1..] {
                next.push(contract(t, &b));
            }
            next.push(contract(&tensors[0], &db));
            tensors = next;
        }
        for (k, g) in grad.iter_mut().enumerate().take(self.d) {
            *g = tensors[1 + k][0];
        }
        tensors[0].first().copied().unwrap_or(0.0)
    }
}
