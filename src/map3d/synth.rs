//! Synthetic sweeps for the tests: a ball of radius r rolled over a known shape in the plane
//! y = y_k, its centre on the shape's offset surface (distance r), the sensor reading the exact
//! contact force along the true normal (optionally with Gaussian noise), and the shapes' truth.

use super::truth::{SurfaceTruth, TrueCrease};
use crate::map::CornerKind;
use crate::math::{Isometry3, Point3, Vector3, Wrench6};
use crate::robot::{Sample, Tool, ToolShape};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::SharedShape;

/// The ball of the scans: r = 0.02 m, 0.10 m below the sensor.
pub fn ball() -> Tool {
    Tool { shape: ToolShape::Ball, radius: 0.02, axis_offset: Vector3::new(0.0, 0.0, -0.10) }
}

/// A union of convex solids on the table z = 0, with its creases listed by hand.
pub struct Shape {
    pub solids: Vec<SharedShape>,
    pub creases: Vec<TrueCrease>,
}

fn crease(kind: CornerKind, a: [f64; 3], b: [f64; 3], dihedral_deg: f64) -> TrueCrease {
    TrueCrease { kind, a: Point3::from(a), b: Point3::from(b), dihedral_deg }
}

fn hull(points: &[[f64; 3]]) -> SharedShape {
    let pts: Vec<Point3> = points.iter().map(|p| Point3::from(*p)).collect();
    SharedShape::convex_hull(&pts).expect("a convex hull")
}

impl Shape {
    /// The stool's box: x 0.10–0.34, y ±0.10, z 0–0.11.
    pub fn stool() -> Self {
        let (x0, x1, h) = (0.10, 0.34, 0.11);
        let mut pts = Vec::new();
        for x in [x0, x1] {
            for y in [-0.1, 0.1] {
                for z in [0.0, h] {
                    pts.push([x, y, z]);
                }
            }
        }
        let mut creases = Vec::new();
        for x in [x0, x1] {
            creases.push(crease(CornerKind::Convex, [x, -0.1, h], [x, 0.1, h], 90.0));
            creases.push(crease(CornerKind::Concave, [x, -0.1, 0.0], [x, 0.1, 0.0], 90.0));
        }
        for y in [-0.1, 0.1] {
            creases.push(crease(CornerKind::Convex, [x0, y, h], [x1, y, h], 90.0));
            creases.push(crease(CornerKind::Concave, [x0, y, 0.0], [x1, y, 0.0], 90.0));
        }
        Shape { solids: vec![hull(&pts)], creases }
    }

    /// A 45° ramp (a prism over y ±0.1): up from (0.10, 0) to (0.20, 0.10), a wall down at 0.20.
    pub fn ramp() -> Self {
        let mut pts = Vec::new();
        for y in [-0.1, 0.1] {
            pts.extend([[0.10, y, 0.0], [0.20, y, 0.0], [0.20, y, 0.10]]);
        }
        let creases = vec![
            crease(CornerKind::Concave, [0.10, -0.1, 0.0], [0.10, 0.1, 0.0], 135.0),
            crease(CornerKind::Convex, [0.20, -0.1, 0.10], [0.20, 0.1, 0.10], 45.0),
            crease(CornerKind::Concave, [0.20, -0.1, 0.0], [0.20, 0.1, 0.0], 90.0),
        ];
        Shape { solids: vec![hull(&pts)], creases }
    }

    /// A tent: a ridge 0.5 long at `yaw_deg` from +x through (0.25, 0), faces sloped 45°
    /// (half-width and height 0.05).
    pub fn tent(yaw_deg: f64) -> Self {
        let (s, c) = yaw_deg.to_radians().sin_cos();
        let d = Vector3::new(c, s, 0.0);
        let e = Vector3::new(-s, c, 0.0);
        let o = Point3::new(0.25, 0.0, 0.0);
        let at = |u: f64, w: f64, z: f64| -> [f64; 3] {
            let p = o + d * u + e * w + Vector3::z() * z;
            [p.x, p.y, p.z]
        };
        let (l, w, h) = (0.25, 0.05, 0.05);
        let pts =
            [at(-l, -w, 0.0), at(-l, w, 0.0), at(-l, 0.0, h), at(l, -w, 0.0), at(l, w, 0.0), at(l, 0.0, h)];
        let mut creases = vec![
            crease(CornerKind::Convex, at(-l, 0.0, h), at(l, 0.0, h), 90.0),
            crease(CornerKind::Concave, at(-l, -w, 0.0), at(l, -w, 0.0), 135.0),
            crease(CornerKind::Concave, at(-l, w, 0.0), at(l, w, 0.0), 135.0),
        ];
        for u in [-l, l] {
            creases.push(crease(CornerKind::Convex, at(u, -w, 0.0), at(u, 0.0, h), 90.0));
            creases.push(crease(CornerKind::Convex, at(u, w, 0.0), at(u, 0.0, h), 90.0));
            creases.push(crease(CornerKind::Concave, at(u, -w, 0.0), at(u, w, 0.0), 90.0));
        }
        Shape { solids: vec![hull(&pts)], creases }
    }

    /// The pyramid: square base 0.16 yawed 45° (corners on the axes through (0.22, 0)), height
    /// 0.08: faces sloped 45°, ridges 120°, feet 135°.
    pub fn pyramid() -> Self {
        let a = 0.08 * 2f64.sqrt();
        let (cx, h) = (0.22, 0.08);
        let base = [[cx + a, 0.0, 0.0], [cx, a, 0.0], [cx - a, 0.0, 0.0], [cx, -a, 0.0]];
        let apex = [cx, 0.0, h];
        let mut pts = base.to_vec();
        pts.push(apex);
        let mut creases = Vec::new();
        for k in 0..4 {
            creases.push(crease(CornerKind::Convex, apex, base[k], 120.0));
            creases.push(crease(CornerKind::Concave, base[k], base[(k + 1) % 4], 135.0));
        }
        Shape { solids: vec![hull(&pts)], creases }
    }

    /// A dome: a sphere of radius 0.06 centred on the table at (0.22, 0).
    pub fn dome() -> Self {
        let ball = SharedShape::new(parry3d_f64::shape::Ball::new(0.06));
        let placed = SharedShape::compound(vec![(Isometry3::translation(0.22, 0.0, 0.0), ball)]);
        Shape { solids: vec![placed], creases: Vec::new() }
    }

    /// The nearest surface point to `p` outside the solids: (distance, unit normal toward `p`)
    /// for each solid and the table.
    fn contacts(&self, p: &Point3) -> Vec<(f64, Vector3)> {
        let mut out = vec![(p.z, Vector3::z())];
        for s in &self.solids {
            let q = s.project_point(&Isometry3::identity(), p, false).point;
            let d = p - q;
            if d.norm() > 0.0 {
                out.push((d.norm(), d / d.norm()));
            }
        }
        out
    }

    fn distance_outside(&self, p: &Point3) -> f64 {
        self.contacts(p).iter().map(|c| c.0).fold(f64::INFINITY, f64::min)
    }

    /// The ball's contact at centre `c`: the nearest surface and its normal; where two touch at
    /// once (a concave corner), the normal turned farthest counter-clockwise in x–z (the face
    /// the sweep goes on to).
    fn contact(&self, c: &Point3, r: f64) -> (f64, Vector3) {
        let all = self.contacts(c);
        let d = all.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
        let touching = all.iter().filter(|x| x.0 <= d.max(r) + 1e-7);
        let n = touching
            .map(|x| x.1)
            .max_by(|a, b| a.z.atan2(a.x).total_cmp(&b.z.atan2(b.x)))
            .expect("the table");
        (d, n)
    }

    /// The ball centre's path in the plane y = `y` from x = `x0` to `x1`, every `step` of travel.
    pub fn path(&self, y: f64, x0: f64, x1: f64, r: f64, step: f64) -> Vec<(Point3, Vector3)> {
        // Lowered from above at x0.
        let mut z = 1.0;
        while self.distance_outside(&Point3::new(x0, y, z - 0.001)) > r {
            z -= 0.001;
        }
        let (mut lo, mut hi) = (z - 0.001, z);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.distance_outside(&Point3::new(x0, y, mid)) > r {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let mut c = Point3::new(x0, y, hi);
        let mut out = Vec::new();
        let mut guard = 0;
        while c.x < x1 && guard < 1_000_000 {
            guard += 1;
            let (_, n) = self.contact(&c, r);
            out.push((c, n));
            let m = Vector3::new(n.x, 0.0, n.z).normalize();
            c += Vector3::new(m.z, 0.0, -m.x) * step;
            for _ in 0..6 {
                let (d, n) = self.contact(&c, r);
                let nxz = n.x.hypot(n.z).max(0.3);
                let m = Vector3::new(n.x, 0.0, n.z) / n.x.hypot(n.z);
                c -= m * ((d - r) / nxz);
            }
        }
        out
    }
}

impl SurfaceTruth for Shape {
    fn distance(&self, p: &Point3) -> f64 {
        let mut d = p.z.abs();
        for s in &self.solids {
            d = d.min(s.distance_to_point(&Isometry3::identity(), p, false));
        }
        d
    }

    fn height(&self, x: f64, y: f64) -> Option<f64> {
        let ray = Ray::new(Point3::new(x, y, 10.0), -Vector3::z());
        let top = self
            .solids
            .iter()
            .filter_map(|s| s.cast_ray(&Isometry3::identity(), &ray, 20.0, true))
            .map(|toi| 10.0 - toi)
            .fold(0.0, f64::max);
        Some(top)
    }

    fn creases(&self) -> Vec<TrueCrease> {
        self.creases.clone()
    }
}

/// A small seeded Gaussian source (xorshift64* and Box–Muller).
pub struct Noise(u64);

impl Noise {
    pub fn new(seed: u64) -> Self {
        Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    pub fn gauss(&mut self, sigma: f64) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        sigma * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The sample stream of a sweep at `y` over `shape` with `tool` (centre every 0.1 mm, 4 ms
/// apart), pressing with `force` N along the true normal, plus noise of `sigma` N per axis.
pub fn sweep(
    shape: &Shape,
    tool: &Tool,
    y: f64,
    force: f64,
    noise: Option<(&mut Noise, f64)>,
) -> Vec<Sample> {
    let path = shape.path(y, 0.0, 0.46, tool.radius, 0.0001);
    let mut noise = noise;
    path.iter()
        .enumerate()
        .map(|(k, (c, n))| {
            let mut f = n * force;
            if let Some((rng, sigma)) = noise.as_mut() {
                f += Vector3::new(rng.gauss(*sigma), rng.gauss(*sigma), rng.gauss(*sigma));
            }
            let s = c - tool.axis_offset;
            Sample {
                t_ns: k as u64 * 4_000_000,
                pose: Isometry3::translation(s.x, s.y, s.z),
                wrench: Wrench6::new(f, tool.axis_offset.cross(&f)),
            }
        })
        .collect()
}
