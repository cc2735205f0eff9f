//! Total-least-squares lines kept as running sums (O(1) per point, mergeable), their
//! intersections and projections.

use crate::math::{Point, Vector};

/// A total-least-squares line fit kept as running sums: O(1) per point, mergeable.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LineFit {
    origin: Option<Point>,
    n: f64,
    sx: f64,
    sz: f64,
    sxx: f64,
    sxz: f64,
    szz: f64,
}

/// A fitted line: a point on it and a unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// The centroid of the fitted points.
    pub point: Point,
    /// Unit direction (sign arbitrary until oriented).
    pub dir: Vector,
    /// RMS distance of the points from the line \[m\].
    pub rms: f64,
    /// Spread of the points along the line: standard deviation \[m\].
    pub spread: f64,
}

impl LineFit {
    /// Adds a point.
    pub fn add(&mut self, p: Point) {
        let o = *self.origin.get_or_insert(p);
        let (x, z) = (p.x - o.x, p.y - o.y);
        self.n += 1.0;
        self.sx += x;
        self.sz += z;
        self.sxx += x * x;
        self.sxz += x * z;
        self.szz += z * z;
    }

    /// Adds every point of `other`.
    pub fn merge(&mut self, other: &LineFit) {
        let Some(oo) = other.origin else { return };
        let o = *self.origin.get_or_insert(oo);
        // Shift other's sums from its origin to ours.
        let (dx, dz) = (oo.x - o.x, oo.y - o.y);
        let n = other.n;
        self.n += n;
        self.sx += other.sx + n * dx;
        self.sz += other.sz + n * dz;
        self.sxx += other.sxx + 2.0 * dx * other.sx + n * dx * dx;
        self.sxz += other.sxz + dx * other.sz + dz * other.sx + n * dx * dz;
        self.szz += other.szz + 2.0 * dz * other.sz + n * dz * dz;
    }

    /// Number of points.
    pub fn count(&self) -> usize {
        self.n as usize
    }

    /// The best line, if there are at least two distinct points.
    pub fn line(&self) -> Option<Line> {
        let o = self.origin?;
        if self.n < 2.0 {
            return None;
        }
        let (mx, mz) = (self.sx / self.n, self.sz / self.n);
        let cxx = self.sxx / self.n - mx * mx;
        let cxz = self.sxz / self.n - mx * mz;
        let czz = self.szz / self.n - mz * mz;
        let theta = 0.5 * (2.0 * cxz).atan2(cxx - czz);
        let dir = Vector::new(theta.cos(), theta.sin());
        let half_tr = 0.5 * (cxx + czz);
        let det = cxx * czz - cxz * cxz;
        let disc = (half_tr * half_tr - det).max(0.0).sqrt();
        let (big, small) = (half_tr + disc, (half_tr - disc).max(0.0));
        if big <= 0.0 {
            return None;
        }
        Some(Line { point: Point::new(o.x + mx, o.y + mz), dir, rms: small.sqrt(), spread: big.sqrt() })
    }
}

impl Line {
    /// The line with its direction flipped, if needed, to point along `along`.
    pub fn oriented(mut self, along: Vector) -> Line {
        if self.dir.dot(&along) < 0.0 {
            self.dir = -self.dir;
        }
        self
    }

    /// Signed distance of `p` from the line (positive to the left of `dir`).
    pub fn offset(&self, p: &Point) -> f64 {
        self.dir.perp(&(p - self.point))
    }

    /// The foot of the perpendicular from `p`.
    pub fn project(&self, p: &Point) -> Point {
        self.point + self.dir * (p - self.point).dot(&self.dir)
    }

    /// Where two lines cross, unless they are within `min_angle` \[rad\] of parallel.
    pub fn intersect(&self, other: &Line, min_angle: f64) -> Option<Point> {
        let d = self.dir.perp(&other.dir);
        if d.abs() < min_angle.sin() {
            return None;
        }
        let t = (other.point - self.point).perp(&other.dir) / d;
        Some(self.point + self.dir * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::pt;
    use proptest::prelude::*;

    #[test]
    fn fits_a_known_line() {
        let mut f = LineFit::default();
        for k in 0..11 {
            let x = 0.1 + 0.01 * k as f64;
            f.add(pt(x, 0.5 * x + 0.02 + if k % 2 == 0 { 1e-4 } else { -1e-4 }));
        }
        let l = f.line().unwrap().oriented(Vector::new(1.0, 0.0));
        assert!((l.dir.y / l.dir.x - 0.5).abs() < 1e-3, "{:?}", l.dir);
        assert!((l.rms - 1e-4 / (1.25f64).sqrt()).abs() < 2e-6, "rms {}", l.rms);
    }

    #[test]
    fn intersection_of_a_floor_and_a_wall() {
        let floor = Line { point: pt(0.0, 0.0), dir: Vector::new(1.0, 0.0), rms: 0.0, spread: 1.0 };
        let wall = Line { point: pt(0.1, 0.05), dir: Vector::new(0.0, 1.0), rms: 0.0, spread: 1.0 };
        let p = floor.intersect(&wall, 0.1).unwrap();
        assert!((p - pt(0.1, 0.0)).norm() < 1e-15);
        assert!(floor.intersect(&floor, 0.1).is_none());
    }

    proptest! {
        /// Merging two fits equals fitting all the points at once.
        #[test]
        fn merge_equals_one_fit(a in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 2..20),
                                b in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 2..20)) {
            let (mut fa, mut fb, mut all) = (LineFit::default(), LineFit::default(), LineFit::default());
            for &(x, z) in &a { fa.add(pt(x, z)); all.add(pt(x, z)); }
            for &(x, z) in &b { fb.add(pt(x, z)); all.add(pt(x, z)); }
            fa.merge(&fb);
            let (l1, l2) = (fa.line().unwrap(), all.line().unwrap());
            prop_assert!((l1.point - l2.point).norm() < 1e-9);
            prop_assert!(l1.dir.perp(&l2.dir).abs() < 1e-6 || (l1.rms - l2.rms).abs() < 1e-9);
            prop_assert!((l1.rms - l2.rms).abs() < 1e-9);
        }
    }
}
