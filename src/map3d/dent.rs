//! The dent of a soft surface, measured where the ball wraps an edge, and taken out of the
//! contact points.
//!
//! Contact is elastic (docs/design.md, "The simulator's physical model"): a force F presses the tool
//! δ = F/k into a surface of stiffness k, so the contact point c − r·n lies δ inside the
//! surface. Wood (1e5 N/m) dents 0.1 mm at 10 N; the cardboard of `box3d` (3e3 N/m) 3.3 mm,
//! more than the 2 mm a crease may be off. One force level does not tell k on a face: the
//! points of a face pressed δ in are those of a face δ farther. An edge does. While the ball
//! wraps an edge its centre circles it at r − δ, and its contact points c − r·n, which would
//! stay on the edge, lie δ = κ·|F| inside it along n: seen along the edge (the turn's axis
//! a, on which an oblique edge's contact also slides),
//!
//!   P(p_i) = e − κ·P(|F_i|·n_i),   P(v) = v − a(a·v),
//!
//! a line in the unknowns e (the edge, where it crosses each wrap) and κ, the compliance
//! 1/k, which least squares gives from the normals' spread over the wrap (`compliance`).
//!
//! A compliance belongs to a body. A sweep's contacts are split into runs where the ball
//! may pass from one body to another: at a concave corner (a wall rising from the table, a
//! step), where it is wedged, and where it leaves the surface (a gap). A run's wraps give its
//! compliance; each of its points is moved out by κ·|F|·n. A run with no wrap (the table, a
//! dome) keeps its points: there is nothing to measure its dent by.

use super::sweep::Contact3d;
use super::wrap::Wrap;
use crate::math::Vector3;

/// A wrap must turn this much for its compliance to be measured \[deg\] (a 90° wrap's samples
/// fix the cardboard's dent within 0.1 mm under realistic noise; a shallow one barely spreads
/// its normals, and the noise is all it sees).
pub const MIN_WRAP_TURN_DEG: f64 = 45.0;
/// A wrap whose fit leaves a residual more than this times the scan's median (over its wraps)
/// is not the ball on one edge \[-\]: on the yawed house the wraps where an eave meets a gable
/// left 0.33–9 mm, beside 0.09–0.12 mm for those of an edge alone (0.16–0.18 mm on cardboard;
/// the residual is the force noise's, and scales with it).
pub const RESIDUAL_LIMIT: f64 = 1.5;
/// Contacts this far apart in a row are not touching one surface \[m\] (the sweep keeps one
/// per 0.1 mm of travel: the ball lifted off, or dropped).
pub const JUMP: f64 = 0.001;

/// The compliance fit of one wrap, with its own edge e: sums over its samples of the centred
/// y = P(p) and u = −P(|F|·n).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrapFit {
    /// Index of the wrap's middle sample.
    pub middle: usize,
    /// Σ y·u \[m·N\].
    pub sxy: f64,
    /// Σ u·u \[N²\].
    pub sxx: f64,
    /// The RMS distance of the points from the fitted line \[m\].
    pub residual: f64,
    /// Σ |F| over the samples \[N\], and how many samples.
    pub force: (f64, usize),
}

impl WrapFit {
    /// The compliance this wrap alone shows \[m/N\] (noise can make it negative).
    pub fn compliance(&self) -> f64 {
        self.sxy / self.sxx
    }
}

/// The compliance fit of wrap `w` of `c` (see the module doc), when it turns at least
/// [`MIN_WRAP_TURN_DEG`] about a well-defined axis.
pub fn fit(c: &[Contact3d], w: &Wrap) -> Option<WrapFit> {
    if w.turn < MIN_WRAP_TURN_DEG.to_radians() {
        return None;
    }
    let a = c[w.first].normal.cross(&c[w.last].normal).try_normalize(1e-9)?;
    let proj = |v: Vector3| v - a * a.dot(&v);
    let run = &c[w.first..=w.last];
    let k = run.len() as f64;
    // (y, u) of each sample, then centred on their means.
    let mut yu: Vec<(Vector3, Vector3)> =
        run.iter().map(|x| (proj(x.point.coords), proj(-x.normal * x.force))).collect();
    let (my, mu) = yu.iter().fold((Vector3::zeros(), Vector3::zeros()), |(a, b), (y, u)| (a + y, b + u));
    let (my, mu) = (my / k, mu / k);
    yu.iter_mut().for_each(|(y, u)| (*y, *u) = (*y - my, *u - mu));
    let sxy: f64 = yu.iter().map(|(y, u)| y.dot(u)).sum();
    let sxx: f64 = yu.iter().map(|(_, u)| u.dot(u)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let kappa = sxy / sxx;
    let residual = (yu.iter().map(|(y, u)| (y - u * kappa).norm_squared()).sum::<f64>() / k).sqrt();
    let force = (run.iter().map(|x| x.force).sum(), run.len());
    Some(WrapFit { middle: w.middle, sxy, sxx, residual, force })
}

/// The residual fits may leave: [`RESIDUAL_LIMIT`] times the median of theirs (`None` when
/// there are none).
pub fn residual_limit<'a>(fits: impl Iterator<Item = &'a WrapFit>) -> Option<f64> {
    let mut r: Vec<f64> = fits.map(|f| f.residual).collect();
    r.sort_by(f64::total_cmp);
    r.get(r.len() / 2).map(|m| RESIDUAL_LIMIT * m)
}

/// The compliance 1/k \[m/N\] the wrap fits `fits` show together: never below 0, and never so
/// large that their mean force would dent the surface by more than half the tool's radius
/// `r`. `None` when there are none.
pub fn compliance(fits: &[&WrapFit], r: f64) -> Option<f64> {
    let (sxy, sxx) = fits.iter().fold((0.0, 0.0), |(a, b), f| (a + f.sxy, b + f.sxx));
    let (f, n) = fits.iter().fold((0.0, 0), |(a, b), x| (a + x.force.0, b + x.force.1));
    (sxx > 0.0 && f > 0.0).then(|| (sxy / sxx).clamp(0.0, 0.5 * r * n as f64 / f))
}

/// The runs of `c` a ball may touch one body over (see the module doc): index ranges split
/// where it is `wedged` (those samples are in no run), where a concave corner's time (of
/// `concave`) falls, and where it jumps.
fn runs(c: &[Contact3d], wedged: &[bool], concave: &[f64]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for k in 0..c.len() {
        let split = k > 0
            && ((c[k].point - c[k - 1].point).norm() > JUMP
                || concave.iter().any(|&t| c[k - 1].t < t && t <= c[k].t));
        if wedged[k] || split {
            if let Some(s) = start.take() {
                out.push(s..k);
            }
        }
        if !wedged[k] && start.is_none() {
            start = Some(k);
        }
    }
    if let Some(s) = start {
        out.push(s..c.len());
    }
    out
}

/// The contacts `c` of a sweep with the dent taken out: in each run (see the module doc) whose
/// wraps' `fits` (those whose middle is in it, with a residual under `limit`) show a
/// compliance κ, every point moved out by κ·|F|·n. `wedged` marks the samples of a ball
/// between two surfaces, `concave` the times of the sweep's concave corners, `r` is the tool's
/// radius. The 2D points (`planar`) stay as the 2D mapper made them; the 3D points lifted from
/// them take the dent with the offset.
pub fn undent(
    c: &[Contact3d],
    fits: &[WrapFit],
    limit: f64,
    wedged: &[bool],
    concave: &[f64],
    r: f64,
) -> Vec<Contact3d> {
    let mut out = c.to_vec();
    for run in runs(c, wedged, concave) {
        let own: Vec<&WrapFit> =
            fits.iter().filter(|f| run.contains(&f.middle) && f.residual <= limit).collect();
        let Some(kappa) = compliance(&own, r) else { continue };
        for x in &mut out[run] {
            x.point += x.normal * (kappa * x.force);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::synth::Noise;
    use super::*;
    use crate::math::{Point, Point3};

    /// A ball of radius r pressed by force F into a 90° edge along `axis` of a surface of
    /// stiffness k: its centre circles the edge at r − F/k while the force turns from +z to
    /// +x; its contact point c − r·n lies F/k inside the edge, along n. Force noise σ per
    /// axis (N) tilts the measured normal and changes |F|.
    fn wrap_samples(k: f64, axis: Vector3, sigma: f64, seed: u64) -> Vec<Contact3d> {
        let (r, f) = (0.02, 10.0);
        let mut rng = Noise::new(seed);
        let edge = Point3::new(0.2, 0.0, 0.1);
        // Two directions square to the edge, the first up.
        let up = (Vector3::z() - axis * axis.z).normalize();
        let out = axis.cross(&up);
        (0..=90)
            .map(|i| {
                let phi = (i as f64).to_radians();
                let n = up * phi.cos() + out * phi.sin();
                let force = f + rng.gauss(0.05);
                // The contact slides along an oblique edge: 0.2 mm a sample.
                let centre = edge + axis * (0.0002 * i as f64) + n * (r - force / k);
                let measured = n * force + Vector3::new(rng.gauss(sigma), rng.gauss(sigma), rng.gauss(sigma));
                let normal = measured.normalize();
                Contact3d {
                    t: i as f64,
                    point: centre - normal * r,
                    normal,
                    force: measured.norm(),
                    planar: Point::new(0.0, 0.0),
                }
            })
            .collect()
    }

    fn whole(c: &[Contact3d]) -> Wrap {
        super::super::wrap::wrap_over(c, 0, c.len() - 1)
    }

    /// The compliance of a noiseless wrap is 1/k exactly, on an edge square to the sweep and
    /// on one at 30° to it. Under realistic noise (σ 0.05 N per axis) the dent at 10 N comes
    /// out within 0.1 mm, on cardboard (3e3 N/m, 3.3 mm) and on wood (1e5 N/m, 0.1 mm): the
    /// normals' noise, 0.005 rad, moves c − r·n by 0.1 mm a sample, which over the 91 samples
    /// of a 90° wrap leaves the dent a standard error of 0.034 mm.
    #[test]
    fn a_wrap_measures_the_surface_compliance() {
        let oblique = Vector3::new(0.5, 3f64.sqrt() / 2.0, 0.0);
        for axis in [Vector3::y(), oblique] {
            for k in [3e3, 1e5] {
                let c = wrap_samples(k, axis, 0.0, 1);
                let f = fit(&c, &whole(&c)).expect("a 90° wrap");
                assert!(f.residual < 1e-12, "{f:?}");
                let kappa = compliance(&[&f], 0.02).unwrap();
                assert!((kappa * k - 1.0).abs() < 1e-6, "{kappa} for {}", 1.0 / k);
            }
            for seed in 0..5 {
                let c = wrap_samples(3e3, axis, 0.05, seed);
                let kappa = fit(&c, &whole(&c)).unwrap().compliance();
                assert!((kappa - 1.0 / 3e3).abs() * 10.0 < 1e-4, "cardboard {kappa}");
                let c = wrap_samples(1e5, axis, 0.05, seed);
                let kappa = fit(&c, &whole(&c)).unwrap().compliance();
                assert!((kappa - 1e-5).abs() * 10.0 < 1e-4, "wood {kappa}");
            }
        }
    }

    /// A wrap turning less than [`MIN_WRAP_TURN_DEG`] measures nothing; an edge whose points
    /// move outward as the normal turns (no dent does that) measures 0, never less.
    #[test]
    fn a_shallow_wrap_measures_nothing_and_a_rigid_edge_nothing_negative() {
        let c = wrap_samples(3e3, Vector3::y(), 0.0, 1);
        let part = super::super::wrap::wrap_over(&c, 0, 30);
        assert_eq!(fit(&c, &part), None);
        let mut rigid = c.clone();
        for (i, x) in rigid.iter_mut().enumerate() {
            let phi = (i as f64).to_radians();
            x.point = Point3::new(0.2, 0.0, 0.1) + Vector3::new(0.0, 0.0, -1e-4) * phi.sin();
        }
        let f = fit(&rigid, &whole(&rigid)).unwrap();
        assert!(f.compliance() < 0.0);
        assert_eq!(compliance(&[&f], 0.02), Some(0.0));
    }

    /// Undented, a wrap's contact points lie on its edge (the line x = 0.2, z = 0.1); the samples of another body after a
    /// concave corner (here: the table, after a wedged sample) keep theirs.
    #[test]
    fn undent_moves_the_wrapped_body_and_not_the_next() {
        let k = 3e3;
        let mut c = wrap_samples(k, Vector3::y(), 0.0, 1);
        let n = c.len();
        let table = |t: f64| Contact3d {
            t,
            point: Point3::new(0.3, 0.0, -1e-4),
            normal: Vector3::z(),
            force: 10.0,
            planar: Point::new(0.0, 0.0),
        };
        c.extend((0..3).map(|i| table((n + i) as f64)));
        let mut wedged = vec![false; c.len()];
        wedged[n] = true;
        let w = super::super::wrap::wrap_over(&c, 0, n - 1);
        let f = [fit(&c, &w).unwrap()];
        let out = undent(&c, &f, f64::INFINITY, &wedged, &[], 0.02);
        let on_edge = |p: &Point3| (p.x - 0.2).hypot(p.z - 0.1) < 1e-9;
        for x in &out[..n] {
            assert!(on_edge(&x.point), "{:?}", x.point);
        }
        assert!(c[..n].iter().all(|x| !on_edge(&x.point)));
        assert_eq!(&out[n..], &c[n..]);
        // A concave corner's time splits the same way, and so does a jump.
        let out = undent(&c, &f, f64::INFINITY, &vec![false; c.len()], &[n as f64 - 0.5], 0.02);
        assert_eq!(&out[n..], &c[n..]);
        assert!(on_edge(&out[0].point));
        let out = undent(&c, &f, f64::INFINITY, &vec![false; c.len()], &[], 0.02);
        assert_eq!(&out[n..], &c[n..], "the jump to the table splits the run");
        // A fit whose residual is over the limit measures nothing.
        assert_eq!(undent(&c, &f, f[0].residual - 1e-15, &wedged, &[], 0.02), c);
    }
}
