//! One sweep's mapper: the 2D contour of the sweep (the 2D mapper, fed unchanged) and the
//! sweep's 3D contact samples.
//!
//! The 3D contacts come from the same wrench handling as the 2D mapper's, applied to all three
//! force components: the sample is seen in two planes, x–z (F_x, F_z, τ_y) and y–z (F_y, F_z,
//! −τ_x), and each view goes through the 2D mapper's public stages — the tool's inertia off the
//! wrench ([`crate::map::inertia`], when `map.tool_mass` > 0) and the zero-lag Hann
//! smoothing ([`crate::map::filter`]). Both views see the same times, so the stages
//! release the same samples in step; together they give the full force F in world axes and the
//! tool point c in 3D. Then, as in 2D: contact by |F| with hysteresis, the torque check in both
//! planes (a force through the tool point makes (c − s) × F), the normal n = F/|F| and the
//! contact point c − r·n (a ball) or c − r·n_xz/|n_xz| (a roller, whose contact lies in its
//! plane).

use super::Map3dParams;
use crate::map::filter::Smoother;
use crate::map::inertia::Inertia;
use crate::map::{ContourMap, MapBuilder, MapStats, Mapper, Source};
use crate::math::{moment_y, Point, Point3, Vector3};
use crate::robot::{PlanarSample, Plane, Sample, Tool, ToolShape, ROLLER_WIDTH};

/// A contact sample of a sweep, as the 3D mapper keeps it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact3d {
    /// Time \[s\].
    pub t: f64,
    /// Contact point in the world \[m\].
    pub point: Point3,
    /// Unit contact normal (the force direction, from the surface toward the tool), world axes.
    pub normal: Vector3,
    /// The force's magnitude |F| \[N\].
    pub force: f64,
    /// The same contact as the 2D mapper sees it, (x, z) \[m\]: the tool point minus r times
    /// the in-plane force direction (the points of the sweep's 2D map).
    pub planar: Point,
}

/// A roller's force leaning more than this out of the sweep plane is that of a face sloped
/// across the sweep, touched by the roller's rim (realistic noise leans it by a few tenths of
/// a degree on a face square to the plane) \[deg\].
const RIM_LEAN_DEG: f64 = 2.0;

/// Where along its axis (world y, from its middle) the roller touches a face with normal `n`:
/// at the rim on the side the face rises to, ±[`ROLLER_WIDTH`]/2, when the face is sloped
/// across the sweep (the cylinder's support point in the direction −n); in the middle of a
/// line contact otherwise \[m\]. (It was always taken in the middle: on the pyramid's faces,
/// sloped 30° across the sweeps, the cloud came out 4.9 mm off at p95.)
fn roller_rim(n: &Vector3) -> f64 {
    if n.y.abs() < RIM_LEAN_DEG.to_radians().sin() {
        0.0
    } else {
        -n.y.signum() * ROLLER_WIDTH / 2.0
    }
}

/// What a sweep's mapper makes.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepResult {
    /// The sweep plane's y \[m\].
    pub y: f64,
    /// The sweep's 2D contour map in x–z.
    pub map: ContourMap,
    /// The kept contact samples, in time order.
    pub contacts: Vec<Contact3d>,
    /// What the 2D mapper did with the samples.
    pub stats: MapStats,
}

/// One view's wrench stages (inertia, smoothing), as the 2D mapper has them.
#[derive(Clone, Debug)]
struct Stage {
    inertia: Option<Inertia>,
    smoother: Smoother,
    settled: Vec<PlanarSample>,
    out: Vec<PlanarSample>,
}

impl Stage {
    fn new(p: &crate::map::MapParams) -> Self {
        Stage {
            inertia: (p.tool_mass > 0.0).then(|| Inertia::new(p.tool_mass, p.max_gap)),
            smoother: Smoother::new(p.smoothing_taps, p.max_gap),
            settled: Vec::new(),
            out: Vec::new(),
        }
    }

    /// Feeds a sample; what the stages release is appended to `self.out`.
    fn push(&mut self, s: &PlanarSample) {
        match self.inertia.as_mut() {
            Some(stage) => {
                stage.push(s, &mut self.settled);
                for q in self.settled.drain(..) {
                    self.smoother.push(&q, &mut self.out);
                }
            }
            None => self.smoother.push(s, &mut self.out),
        }
    }

    /// Releases everything held.
    fn flush(&mut self) {
        if let Some(stage) = self.inertia.as_mut() {
            stage.flush(&mut self.settled);
            for q in self.settled.drain(..) {
                self.smoother.push(&q, &mut self.out);
            }
        }
        self.smoother.flush(&mut self.out);
    }
}

/// The mapper of one sweep: the 2D map in x–z and the 3D contact samples.
#[derive(Clone, Debug)]
pub struct SweepMapper {
    y: f64,
    tool: Tool,
    p: Map3dParams,
    builder: MapBuilder,
    xz: Stage,
    yz: Stage,
    in_contact: bool,
    contacts: Vec<Contact3d>,
}

impl SweepMapper {
    /// A mapper for the sweep in the plane y = `y` \[m\], felt with `tool`, with settings `params`
    /// (its `map` settings go to the 2D mapper).
    pub fn new(y: f64, tool: &Tool, params: &Map3dParams) -> Self {
        SweepMapper {
            y,
            tool: *tool,
            p: *params,
            builder: MapBuilder::new(tool, Plane::Xz, params.map),
            xz: Stage::new(&params.map),
            yz: Stage::new(&params.map),
            in_contact: false,
            contacts: Vec::new(),
        }
    }

    /// Takes one sample.
    pub fn push(&mut self, s: &Sample) {
        self.builder.push(s);
        if !s.is_finite() {
            return;
        }
        self.xz.push(&Plane::Xz.sample(s, &self.tool));
        self.yz.push(&Plane::Yz.sample(s, &self.tool));
        self.drain();
    }

    /// The contact samples kept so far.
    pub fn contacts(&self) -> &[Contact3d] {
        &self.contacts
    }

    /// Processes the samples both views released (in step: the same times).
    fn drain(&mut self) {
        let (xz, yz) = (std::mem::take(&mut self.xz.out), std::mem::take(&mut self.yz.out));
        debug_assert_eq!(xz.len(), yz.len(), "both views release in step");
        for (a, b) in xz.iter().zip(&yz) {
            debug_assert_eq!(a.t_ns, b.t_ns);
            self.process(a, b);
        }
        self.xz.out = xz;
        self.yz.out = yz;
        self.xz.out.clear();
        self.yz.out.clear();
    }

    /// One smoothed sample seen in x–z (`a`) and y–z (`b`).
    fn process(&mut self, a: &PlanarSample, b: &PlanarSample) {
        let mp = &self.p.map;
        let f = Vector3::new(a.wrench.force.x, b.wrench.force.x, a.wrench.force.y);
        let mag = f.norm();
        self.in_contact = if self.in_contact { mag >= mp.contact_off } else { mag > mp.contact_on };
        if !self.in_contact {
            return;
        }
        for q in [a, b] {
            let tol = mp.torque_tolerance + mp.torque_fraction * q.axis_offset.norm() * mag;
            if (q.wrench.torque_y - moment_y(q.axis_offset, q.wrench.force)).abs() > tol {
                return; // the contact is not on the tool's surface
            }
        }
        let (ca, cb) = (a.axis(), b.axis());
        let centre = Point3::new(ca.x, cb.x, ca.y);
        let normal = f / mag;
        let r = self.tool.radius;
        let f2 = a.wrench.force;
        let planar = if f2.norm() > 0.0 { ca - f2 / f2.norm() * r } else { ca };
        let point = match self.tool.shape {
            ToolShape::Ball => centre - normal * r,
            ToolShape::Roller => Point3::new(planar.x, centre.y + roller_rim(&normal), planar.y),
        };
        let c = Contact3d { t: a.t(), point, normal, force: mag, planar };
        let keep = self.contacts.last().is_none_or(|l| {
            (l.point - c.point).norm() >= self.p.keep_spacing
                || l.normal.dot(&c.normal) <= self.p.keep_turn_deg.to_radians().cos()
        });
        if keep {
            self.contacts.push(c);
        }
    }

    /// Ends the stream and makes the sweep's result.
    pub fn finish(mut self, source: Source) -> SweepResult {
        self.xz.flush();
        self.yz.flush();
        self.drain();
        let stats = self.builder.stats();
        let map = self.builder.finish(source);
        self.contacts.shrink_to_fit();
        SweepResult { y: self.y, map, contacts: self.contacts, stats }
    }
}

impl Mapper for SweepMapper {
    type Map = SweepResult;

    fn push(&mut self, s: &Sample) {
        SweepMapper::push(self, s)
    }

    fn finish(self, source: Source) -> SweepResult {
        SweepMapper::finish(self, source)
    }
}

#[cfg(test)]
mod roller {
    use super::*;

    /// A roller (radius r, width w, axis along y) on a face sloped 30° across the sweep, normal
    /// n = (0, −sin 30°, cos 30°): its deepest point, the cylinder's support point along −n, is
    /// the rim at +w/2, r below the axis. The mapper's point c + rim − r·n_xz/|n_xz| is that
    /// point, on the face; a face square to the sweep (n_y within noise of 0) is touched along a
    /// line, taken at its middle.
    #[test]
    fn a_roller_on_a_face_sloped_across_the_sweep_touches_at_its_rim() {
        let r = 0.02;
        let n = Vector3::new(0.0, -0.5, 3f64.sqrt() / 2.0);
        // The face through the origin, n·p = 0: p.z = p.y·tan 30°.
        let touch = Point3::new(0.1, 0.03, 0.03 * 30f64.to_radians().tan());
        assert!(n.dot(&touch.coords).abs() < 1e-12);
        let centre = touch + Vector3::new(0.0, -ROLLER_WIDTH / 2.0, r);
        // Every point of the roller's rim circles lies on or above the face.
        for k in 0..360 {
            let a = (k as f64).to_radians();
            for side in [-1.0, 1.0] {
                let q = centre + Vector3::new(r * a.cos(), side * ROLLER_WIDTH / 2.0, r * a.sin());
                assert!(n.dot(&q.coords) >= -1e-12, "{q:?} under the face");
            }
        }
        let nxz = Vector3::new(n.x, 0.0, n.z).normalize();
        let mapped = Point3::new(centre.x - r * nxz.x, centre.y + roller_rim(&n), centre.z - r * nxz.z);
        assert!((mapped - touch).norm() < 1e-12, "{mapped:?} for {touch:?}");
        assert_eq!(roller_rim(&Vector3::new(0.01, 0.02, 1.0).normalize()), 0.0);
        assert_eq!(roller_rim(&Vector3::new(0.0, 0.5, 0.866)), -ROLLER_WIDTH / 2.0);
    }
}
