//! A circle in the plane: the geometric least-squares fit the mapper models curved faces with,
//! its tangents, and where it crosses a line.

use super::line::Line;
use crate::math::{angle, Point, Vector};

/// A circle in the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre \[m\].
    pub centre: Point,
    /// Radius \[m\].
    pub radius: f64,
    /// RMS geometric residual of the fit \[m\].
    pub rms: f64,
}

impl Circle {
    /// The geometric least-squares circle through `pts` (algebraic fit, then Gauss–Newton).
    pub fn fit(pts: &[Point]) -> Option<Circle> {
        use crate::math::na::{Matrix3, Vector3};
        if pts.len() < 5 {
            return None;
        }
        let m = pts.len() as f64;
        let (mx, mz) = (pts.iter().map(|q| q.x).sum::<f64>() / m, pts.iter().map(|q| q.y).sum::<f64>() / m);
        let mut a = Matrix3::zeros();
        let mut b = Vector3::zeros();
        for q in pts {
            let (x, z) = (q.x - mx, q.y - mz);
            let row = Vector3::new(x, z, 1.0);
            a += row * row.transpose();
            b -= row * (x * x + z * z);
        }
        let sol = a.lu().solve(&b)?;
        let (mut cx, mut cz) = (-sol[0] / 2.0, -sol[1] / 2.0);
        let mut r = (cx * cx + cz * cz - sol[2]).max(0.0).sqrt();
        if !(r.is_finite() && r > 0.0) {
            return None;
        }
        for _ in 0..8 {
            let mut jtj = Matrix3::zeros();
            let mut jtr = Vector3::zeros();
            for q in pts {
                let (dx, dz) = (q.x - mx - cx, q.y - mz - cz);
                let d = (dx * dx + dz * dz).sqrt().max(1e-12);
                let res = d - r;
                let j = Vector3::new(-dx / d, -dz / d, -1.0);
                jtj += j * j.transpose();
                jtr += j * res;
            }
            let step = jtj.lu().solve(&(-jtr))?;
            cx += step[0];
            cz += step[1];
            r += step[2];
            if step.norm() < 1e-12 {
                break;
            }
        }
        let rms = (pts
            .iter()
            .map(|q| {
                let d = ((q.x - mx - cx).powi(2) + (q.y - mz - cz).powi(2)).sqrt() - r;
                d * d
            })
            .sum::<f64>()
            / m)
            .sqrt();
        (r.is_finite() && r > 0.0).then_some(Circle { centre: Point::new(mx + cx, mz + cz), radius: r, rms })
    }

    /// The unit tangent at `q` (sign arbitrary).
    pub fn tangent(&self, q: &Point) -> Vector {
        let d = (q - self.centre).normalize();
        Vector::new(-d.y, d.x)
    }

    /// The points where `line` crosses the circle.
    pub fn cross_line(&self, line: &Line) -> Vec<Point> {
        let w = line.point - self.centre;
        let bq = line.dir.dot(&w);
        let disc = bq * bq - (w.norm_squared() - self.radius * self.radius);
        if disc < 0.0 {
            return vec![];
        }
        let s = disc.sqrt();
        vec![line.point + line.dir * (-bq - s), line.point + line.dir * (-bq + s)]
    }

    /// Points along the shorter arc from `a` to `b` (both on or near the circle), every `step`,
    /// `a` and `b` excluded.
    pub fn arc_between(&self, a: &Point, b: &Point, step: f64) -> Vec<Point> {
        let (ta, tb) = (angle(a - self.centre), angle(b - self.centre));
        let sweep = crate::math::wrap_angle(tb - ta);
        let n = ((sweep.abs() * self.radius) / step).floor() as usize;
        (1..n)
            .map(|k| self.centre + crate::math::unit(ta + sweep * k as f64 / n as f64) * self.radius)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{pt, unit};

    #[test]
    fn circle_fit_recovers_an_arc() {
        // 20° of a circle of radius 5 cm centred at (0.2, 0), with ±20 µm of alternating noise.
        let pts: Vec<Point> = (0..40)
            .map(|k| {
                let a = 1.0 + 0.35 * k as f64 / 39.0;
                pt(0.2, 0.0) + unit(a) * (0.05 + if k % 2 == 0 { 2e-5 } else { -2e-5 })
            })
            .collect();
        let c = Circle::fit(&pts).unwrap();
        assert!((c.radius - 0.05).abs() < 2e-4, "{c:?}");
        assert!((c.centre - pt(0.2, 0.0)).norm() < 2e-4, "{c:?}");
        assert!(c.rms < 3e-5);
        // Crossing the table line z = 0 at x = 0.15 and 0.25.
        let table = Line { point: pt(0.0, 0.0), dir: Vector::new(1.0, 0.0), rms: 0.0, spread: 1.0 };
        let mut xs: Vec<f64> = c.cross_line(&table).iter().map(|q| q.x).collect();
        xs.sort_by(f64::total_cmp);
        assert!((xs[0] - 0.15).abs() < 5e-4 && (xs[1] - 0.25).abs() < 5e-4, "{xs:?}");
    }
}
