//! A deterministic low-discrepancy sample of joint space: the Halton
//! sequence (radical inverses in the first primes), scaled to the joint
//! limits. Index 0 is skipped, so no sample sits exactly on the lower limits.

/// The bases of the Halton sequence: one prime per joint.
pub const PRIMES: [u64; 24] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89,
];

/// The radical inverse of `i` in base `b`: `i`'s digits mirrored about the point.
pub fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    let inv = 1.0 / b as f64;
    while i > 0 {
        f *= inv;
        r += f * (i % b) as f64;
        i /= b;
    }
    r
}

/// Sample `k` (from 0) of the Halton sequence in `dims` dimensions, into `out`.
///
/// # Panics
/// If `dims` exceeds the supported dimensions (`PRIMES.len()`).
pub fn halton(k: usize, out: &mut [f64]) {
    assert!(out.len() <= PRIMES.len(), "at most {} joints", PRIMES.len());
    for (d, o) in out.iter_mut().enumerate() {
        *o = radical_inverse(k as u64 + 1, PRIMES[d]);
    }
}

/// Joint values of sample `k` within `limits`, into `q`.
pub fn joint_sample(k: usize, limits: &[(f64, f64)], q: &mut [f64]) {
    halton(k, q);
    for (x, (lo, hi)) in q.iter_mut().zip(limits) {
        *x = lo + (hi - lo) * *x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverse_mirrors_digits() {
        assert_eq!(radical_inverse(1, 2), 0.5);
        assert_eq!(radical_inverse(6, 2), 0.375); // 110 -> 0.011
        assert!((radical_inverse(5, 3) - 7.0 / 9.0).abs() < 1e-15); // 12 -> 0.21
    }

    #[test]
    fn halton_is_low_discrepancy_in_2d() {
        // Every cell of a 16 x 16 grid gets a point among the first 256 (+ the
        // skipped origin): the stratification that random samples lack.
        let mut hit = [[false; 16]; 16];
        let mut p = [0.0; 2];
        for k in 0..1024 {
            halton(k, &mut p);
            hit[(p[0] * 16.0) as usize][(p[1] * 16.0) as usize] = true;
        }
        assert!(hit.iter().flatten().all(|&h| h));
    }
}
