//! Polylines: distances to them, arc-length parameters, clipping, resampling, and
//! Douglas–Peucker simplification; and the even–odd crossing count of one segment, which the
//! polygon tests sum over their edges.

use crate::math::Point;

/// The count edge (a, b) adds to the even–odd crossing test of `p`: 1 when a ray from `p` to
/// +x crosses it, by [`parry2d_f64::utils::point_in_poly2d`]'s rule (so that a test built on it
/// answers as parry's does, to the last bit), else 0.
pub fn crossing(p: &Point, a: Point, b: Point) -> i32 {
    let dpt = p - a;
    let perp = dpt.perp(&(b - a));
    match (dpt.y >= 0.0, b.y > p.y) {
        (true, true) if perp < 0.0 => 1,
        (false, false) if perp > 0.0 => 1,
        _ => 0,
    }
}

/// Distance from `q` to a polyline \[m\] (infinite when it has no point).
pub fn distance_to_polyline(points: &[Point], q: &Point) -> f64 {
    match points.len() {
        0 => f64::INFINITY,
        1 => (points[0] - q).norm(),
        _ => points.windows(2).map(|w| distance_to_segment(&w[0], &w[1], q)).fold(f64::INFINITY, f64::min),
    }
}

/// Distance from `q` to the segment a–b \[m\].
pub fn distance_to_segment(a: &Point, b: &Point, q: &Point) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let u = if len2 > 0.0 { ((q - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * u - q).norm()
}

/// Arc-length parameter of the point of `poly` nearest to `q` \[m\].
pub fn arc_param(poly: &[Point], q: &Point) -> f64 {
    let (mut best, mut best_s, mut s) = (f64::INFINITY, 0.0, 0.0);
    for w in poly.windows(2) {
        let ab = w[1] - w[0];
        let len = ab.norm();
        let u = if len > 0.0 { ((q - w[0]).dot(&ab) / (len * len)).clamp(0.0, 1.0) } else { 0.0 };
        let d = (w[0] + ab * u - q).norm();
        if d < best {
            best = d;
            best_s = s + u * len;
        }
        s += len;
    }
    best_s
}

/// The piece of `poly` between arc lengths `s0` and `s1`.
pub fn clip(poly: &[Point], s0: f64, s1: f64) -> Vec<Point> {
    let mut out = Vec::new();
    let mut s = 0.0;
    for w in poly.windows(2) {
        let len = (w[1] - w[0]).norm();
        let (a, b) = (s, s + len);
        if b >= s0 && a <= s1 && len > 0.0 {
            let at = |x: f64| w[0] + (w[1] - w[0]) * ((x - a) / len).clamp(0.0, 1.0);
            if out.is_empty() {
                out.push(at(s0.max(a)));
            }
            out.push(at(s1.min(b)));
        }
        s = b;
    }
    out
}

/// Points every `step` along a polyline (its vertices included).
pub fn resample(poly: &[Point], step: f64) -> Vec<Point> {
    let mut out = Vec::new();
    for w in poly.windows(2) {
        let len = (w[1] - w[0]).norm();
        let n = (len / step).ceil().max(1.0) as usize;
        for k in 0..n {
            out.push(w[0] + (w[1] - w[0]) * (k as f64 / n as f64));
        }
    }
    if let Some(l) = poly.last() {
        out.push(*l);
    }
    out
}

/// Douglas–Peucker: the subset of `points` (first and last kept) within `tol` \[m\] of the original.
pub fn simplify(points: &[Point], tol: f64) -> Vec<Point> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0usize, points.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (points[a], points[b]);
        let mut worst = (0.0, a);
        for (k, p) in points.iter().enumerate().take(b).skip(a + 1) {
            let d = distance_to_segment(&pa, &pb, p);
            if d > worst.0 {
                worst = (d, k);
            }
        }
        if worst.0 > tol {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
    points.iter().zip(keep).filter(|(_, k)| *k).map(|(p, _)| *p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::pt;

    #[test]
    fn simplify_keeps_corners_and_drops_collinear_points() {
        let pts: Vec<Point> = (0..=10)
            .map(|k| pt(k as f64 * 0.01, 0.0))
            .chain((1..=10).map(|k| pt(0.1, k as f64 * 0.01)))
            .collect();
        let s = simplify(&pts, 1e-6);
        assert_eq!(s, vec![pt(0.0, 0.0), pt(0.1, 0.0), pt(0.1, 0.1)]);
    }

    #[test]
    fn distances_arc_parameters_and_clips_of_an_l() {
        // An L: 0.1 m along x, then 0.1 m up.
        let l = [pt(0.0, 0.0), pt(0.1, 0.0), pt(0.1, 0.1)];
        assert!((distance_to_polyline(&l, &pt(0.05, 0.02)) - 0.02).abs() < 1e-15);
        assert!((distance_to_polyline(&l, &pt(0.13, 0.05)) - 0.03).abs() < 1e-15);
        assert!((distance_to_segment(&l[0], &l[1], &pt(-0.03, 0.04)) - 0.05).abs() < 1e-15);
        assert_eq!(distance_to_polyline(&[], &pt(0.0, 0.0)), f64::INFINITY);
        assert!((arc_param(&l, &pt(0.12, 0.04)) - 0.14).abs() < 1e-15);
        let c = clip(&l, 0.05, 0.15);
        assert_eq!(c.len(), 3);
        assert!((c[0] - pt(0.05, 0.0)).norm() < 1e-15 && (c[2] - pt(0.1, 0.05)).norm() < 1e-15);
        // Binary-exact lengths: two 0.5 m legs every 0.125 m are 4 + 4 points and the last vertex.
        let r = resample(&[pt(0.0, 0.0), pt(0.5, 0.0), pt(0.5, 0.5)], 0.125);
        assert_eq!(r.len(), 9);
        assert_eq!(r[5], pt(0.5, 0.125));
    }
}
