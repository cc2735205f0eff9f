//! The nearest sample before or after another whose normal has turned a given angle from its
//! own: the question the wrap test ([`super::wrap`]) and the wedge test (`fuse::wedged`) ask
//! of every contact sample, over windows of 200 samples. On a flat face no sample there has
//! turned, and the plain scan reads the whole window for every sample (it was 57–68% of the
//! fusion's time on a 17-sweep stool log). The samples are grouped in blocks of [`BLOCK`], each with a cone that
//! holds its normals (its mean direction and the largest angle from it); a block whose cone
//! lies wholly within the angle of the query normal cannot hold the sample sought, and is
//! skipped. Every sample that may be the answer is still tested exactly as the plain scan
//! tests it, so the answers are the same, to the bit.

use super::sweep::Contact3d;
use crate::math::Vector3;

/// Samples per block.
pub const BLOCK: usize = 16;
/// A block is skipped only when its cone is this much inside the angle, in cosine: far more
/// than the rounding of the products (1e-16), far less than any angle that matters.
const MARGIN: f64 = 1e-9;

/// The normals of a sweep's contacts, with their blocks' cones.
pub struct Turns<'a> {
    c: &'a [Contact3d],
    /// Per block: the cone's axis (unit), and the cosine and sine of its half-angle.
    cones: Vec<(Vector3, f64, f64)>,
}

impl<'a> Turns<'a> {
    /// The index of `c`'s normals.
    pub fn new(c: &'a [Contact3d]) -> Self {
        let cones = c
            .chunks(BLOCK)
            .map(|b| {
                let sum: Vector3 = b.iter().map(|x| x.normal).sum();
                let axis = sum.try_normalize(1e-12).unwrap_or(b[0].normal);
                let cos = b.iter().map(|x| x.normal.dot(&axis)).fold(1.0, f64::min).clamp(-1.0, 1.0);
                (axis, cos, (1.0 - cos * cos).max(0.0).sqrt())
            })
            .collect();
        Turns { c, cones }
    }

    /// Whether block `b` may hold a normal at `theta` = acos `cos` or more from `n` (`sin` =
    /// sin `theta`): unless the block's half-angle h is under theta and its axis is within
    /// theta − h of `n` (cos(theta − h) = cos·cos h + sin·sin h).
    fn may_hold(&self, b: usize, n: &Vector3, cos: f64, sin: f64) -> bool {
        let (axis, cos_h, sin_h) = self.cones[b];
        cos_h <= cos || axis.dot(n) <= cos * cos_h + sin * sin_h + MARGIN
    }

    /// The first j in `k + 1 .. k + 1 + window` (and in the samples) whose normal's dot product
    /// with sample k's is at most `cos`: `(k + 1..).take(window).find(…)`.
    pub fn first_after(&self, k: usize, window: usize, cos: f64) -> Option<usize> {
        let n = self.c[k].normal;
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let end = self.c.len().min(k + 1 + window);
        let mut j = k + 1;
        while j < end {
            if j.is_multiple_of(BLOCK) && j + BLOCK <= end && !self.may_hold(j / BLOCK, &n, cos, sin) {
                j += BLOCK;
                continue;
            }
            if self.c[j].normal.dot(&n) <= cos {
                return Some(j);
            }
            j += 1;
        }
        None
    }

    /// The last j in `k − window .. k` (from 0) whose normal's dot product with sample k's is at
    /// most `cos`: `(k.saturating_sub(window)..k).rev().find(…)`.
    pub fn last_before(&self, k: usize, window: usize, cos: f64) -> Option<usize> {
        let n = self.c[k].normal;
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let start = k.saturating_sub(window);
        let mut j = k;
        // j is one past the next sample to test.
        while j > start {
            if j.is_multiple_of(BLOCK) && j >= start + BLOCK && !self.may_hold(j / BLOCK - 1, &n, cos, sin) {
                j -= BLOCK;
                continue;
            }
            if self.c[j - 1].normal.dot(&n) <= cos {
                return Some(j - 1);
            }
            j -= 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Point, Point3};
    use proptest::prelude::*;

    fn contacts(normals: &[Vector3]) -> Vec<Contact3d> {
        normals
            .iter()
            .enumerate()
            .map(|(k, n)| Contact3d {
                t: k as f64,
                point: Point3::origin(),
                normal: *n,
                force: 10.0,
                planar: Point::new(0.0, 0.0),
            })
            .collect()
    }

    proptest! {
        /// The same answers as the plain scans, for normals that wander (random steps of up to
        /// `step` rad, so that flat runs, slow turns and sudden ones all occur), every sample,
        /// windows and angles of every size.
        #[test]
        fn the_blocks_find_what_the_plain_scan_finds(
            steps in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, 0.0f64..1.0), 1..400),
            step in 0.0f64..0.2,
            window in 1usize..250,
            deg in 0.1f64..20.0,
        ) {
            let mut n = Vector3::z();
            let normals: Vec<Vector3> = steps
                .iter()
                .map(|(a, b, jump)| {
                    let s = if *jump > 0.95 { 10.0 * step } else { step * jump };
                    n = (n + Vector3::new(*a, *b, 0.0) * s).normalize();
                    n
                })
                .collect();
            let c = contacts(&normals);
            let turns = Turns::new(&c);
            let cos = deg.to_radians().cos();
            for k in 0..c.len() {
                let nk = c[k].normal;
                let after = (k + 1..c.len().min(k + 1 + window)).find(|&j| c[j].normal.dot(&nk) <= cos);
                let before = (k.saturating_sub(window)..k).rev().find(|&j| c[j].normal.dot(&nk) <= cos);
                prop_assert_eq!(turns.first_after(k, window, cos), after, "after {}", k);
                prop_assert_eq!(turns.last_before(k, window, cos), before, "before {}", k);
            }
        }
    }

    /// On a flat run no block holds a turned normal; a single turned sample deep in it is found
    /// from both sides.
    #[test]
    fn a_lone_turned_sample_in_a_flat_run_is_found() {
        let mut normals = vec![Vector3::z(); 500];
        normals[333] = Vector3::new(0.1, 0.0, 1.0).normalize();
        let c = contacts(&normals);
        let turns = Turns::new(&c);
        let cos = 3f64.to_radians().cos();
        assert_eq!(turns.first_after(200, 200, cos), Some(333));
        assert_eq!(turns.last_before(450, 200, cos), Some(333));
        assert_eq!(turns.first_after(0, 200, cos), None);
        assert_eq!(turns.first_after(333, 200, cos), Some(334));
    }
}
