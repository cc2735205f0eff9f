//! The 2D mapper: from the sample stream (time, pose, wrench), seen in a [`Plane`], and the tool
//! geometry to a [`ContourMap`]. It sees only what a real robot gives, never the scene; fed
//! sample by sample during `explore` or from a log offline, it is the same code and gives the
//! same map.
//!
//! Per sample ([`MapBuilder::push`]):
//! 1. the sample is seen in the plane: sensor origin, roller axis and wrench (F_u, F_v, τ_n) in
//!    world axes;
//! 2. the tool's inertia is taken off the wrench, when its mass is known
//!    ([`inertia`](crate::map::inertia)), and the wrench is smoothed by a zero-lag symmetric FIR
//!    ([`filter`](crate::map::filter));
//! 3. contact: |F| above `contact_on`, until it falls below `contact_off`;
//! 4. normal n = F/|F| (optionally corrected for rolling friction by the sign of the axis
//!    velocity); contact point p = a − r·n with a the roller axis;
//! 5. the torque a force through the axis would make, (a − s) × F, is checked against the
//!    measured τ_y: a large residual means the contact is not on the roller (the shaft on an edge)
//!    and the sample is not mapped;
//! 6. the contact goes to the [`segmenter`], which labels it face, convex or concave and grows
//!    faces and corner events ([`accumulate`]); [`MapBuilder::finish`] turns them into the map:
//!    the faces' geometry ([`face`]), the corners ([`corner`]) and the polyline ([`assemble`]).

pub mod accumulate;
pub mod assemble;
pub mod corner;
pub mod face;
pub mod segmenter;

use super::model::{ContourMap, Discontinuity, Source, ToolInfo};
use super::{Mapper, Preview};
use crate::map::filter::Smoother;
use crate::map::inertia::Inertia;
use crate::math::{angle, moment_y, Point, Vector};
use crate::robot::{PlanarSample, Plane, Sample, Tool};
use accumulate::Contact;
use segmenter::Segmenter;
use serde::{Deserialize, Serialize};

/// Two contact samples whose roller axes are farther apart than this did not follow each other
/// along the surface (the log jumped): the stream breaks between them \[m\].
pub const MAX_AXIS_STEP: f64 = 0.005;

/// Settings of the mapper.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MapParams {
    /// |F| above which the roller is in contact \[N\] (default 2).
    pub contact_on: f64,
    /// |F| below which contact ends \[N\] (default 1).
    pub contact_off: f64,
    /// Length of the Hann smoothing window on the wrench \[samples\] (default 9: ~25 Hz at 250 Hz).
    pub smoothing_taps: usize,
    /// A time gap that restarts the smoothing and the classification \[s\] (default 0.1).
    pub max_gap: f64,
    /// Torque residual that marks a contact off the roller: this \[N·m\] plus `torque_fraction`
    /// of L·|F| (default 0.03).
    pub torque_tolerance: f64,
    /// See `torque_tolerance` (default 0.1).
    pub torque_fraction: f64,
    /// Rolling-resistance coefficient to correct the normal for; 0 = no correction (default 0).
    pub friction: f64,
    /// Motion over which a sample's normal turn is judged \[m\] (default 0.002).
    pub scale: f64,
    /// Share of the window's motion that must be turning (r·Δφ) for a corner \[-\] (default 0.35).
    pub turn_share: f64,
    /// Convex: the contact point moves less than this times r·Δφ; concave: the axis does
    /// (default 0.4).
    pub signature: f64,
    /// Smallest corner turn \[rad\] (default 15°): smaller turns are stops and noise.
    pub min_turn: f64,
    /// Faces shorter than this merge the corner events around them \[m\] (default 0.003).
    pub min_face: f64,
    /// Faces shorter than this take their direction from the force (the tangent of their mean
    /// normal) rather than from their points \[m\] (default 0.005).
    pub short_face: f64,
    /// RMS residual under which a face is a straight line \[m\] (default 0.0003).
    pub line_tolerance: f64,
    /// Reach of the end tangent of a curved face when no circle fits \[m\] (default 0.005).
    pub end_reach: f64,
    /// Reach of the circle fitted to a curved face's end \[m\] (default 0.015): its tangent gives
    /// the face's direction at a corner, and it extrapolates the face into a concave corner.
    pub curve_reach: f64,
    /// Tolerance of the simplified polyline of a curved face \[m\] (default 0.0002).
    pub simplify_tolerance: f64,
    /// Spacing of the contact points kept per face \[m\] (default 0.00025).
    pub point_spacing: f64,
    /// Keep decimated samples in the map (default true).
    pub keep_samples: bool,
    /// Axis travel between kept samples \[m\] (default 0.001).
    pub sample_spacing: f64,
    /// Mass below the sensor, centred on the roller axis, whose inertia (from the pose stream's
    /// acceleration) is taken off the wrench before the contact test \[kg\] (default 0: none;
    /// a haptimap run sets its tool's, and records it in its log).
    pub tool_mass: f64,
}

impl Default for MapParams {
    fn default() -> Self {
        MapParams {
            contact_on: 2.0,
            contact_off: 1.0,
            smoothing_taps: 9,
            max_gap: 0.1,
            torque_tolerance: 0.03,
            torque_fraction: 0.1,
            friction: 0.0,
            scale: 0.002,
            turn_share: 0.35,
            signature: 0.4,
            min_turn: 15f64.to_radians(),
            min_face: 0.003,
            short_face: 0.005,
            line_tolerance: 0.0003,
            end_reach: 0.005,
            curve_reach: 0.015,
            simplify_tolerance: 0.0002,
            point_spacing: 0.00025,
            keep_samples: true,
            sample_spacing: 0.001,
            tool_mass: 0.0,
        }
    }
}

impl MapParams {
    /// Checks every setting against its range (so that settings read from a log's metadata
    /// cannot ask for absurd windows or allocations).
    ///
    /// # Errors
    /// [`crate::Error::ConfigInvalid`] naming the setting `map.NAME` and its range.
    pub fn validate(&self) -> crate::Result<()> {
        use crate::error::Error;
        let within = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(Error::config(format!("map.{name}"), format!("{v} is outside [{lo}, {hi}]")))
            }
        };
        within("contact_on", self.contact_on, 0.0, 1e4)?;
        within("contact_off", self.contact_off, 0.0, self.contact_on)?;
        if !(1..=MAX_SMOOTHING_TAPS).contains(&self.smoothing_taps) {
            return Err(Error::config(
                "map.smoothing_taps",
                format!("{} is outside [1, {MAX_SMOOTHING_TAPS}]", self.smoothing_taps),
            ));
        }
        within("max_gap", self.max_gap, 1e-4, 60.0)?;
        within("torque_tolerance", self.torque_tolerance, 0.0, 1e3)?;
        within("torque_fraction", self.torque_fraction, 0.0, 10.0)?;
        within("friction", self.friction, 0.0, 1.0)?;
        within("scale", self.scale, 1e-5, 0.1)?;
        within("turn_share", self.turn_share, 0.0, 1.0)?;
        within("signature", self.signature, 0.0, 10.0)?;
        within("min_turn", self.min_turn, 0.0, std::f64::consts::PI)?;
        for (name, v) in [
            ("min_face", self.min_face),
            ("short_face", self.short_face),
            ("line_tolerance", self.line_tolerance),
            ("end_reach", self.end_reach),
            ("curve_reach", self.curve_reach),
            ("simplify_tolerance", self.simplify_tolerance),
        ] {
            within(name, v, 0.0, 1.0)?;
        }
        // Spacings bound the points kept: never finer than a micrometre.
        within("point_spacing", self.point_spacing, 1e-6, 1.0)?;
        within("sample_spacing", self.sample_spacing, 1e-6, 1.0)?;
        within("tool_mass", self.tool_mass, 0.0, 100.0)?;
        Ok(())
    }
}

/// The longest smoothing window \[samples\] (4 s at 250 Hz).
pub const MAX_SMOOTHING_TAPS: usize = 1001;

/// Counts of what the mapper did with the samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MapStats {
    /// Samples pushed.
    pub samples: u64,
    /// Samples in contact.
    pub contact: u64,
    /// Contact samples refused by the torque check (contact off the roller).
    pub off_roller: u64,
    /// Samples refused because a number was not finite.
    pub non_finite: u64,
}

/// Builds a contour map from a sample stream, one sample at a time.
#[derive(Clone, Debug)]
pub struct MapBuilder {
    p: MapParams,
    tool: Tool,
    plane: Plane,
    inertia: Option<Inertia>,
    settled: Vec<PlanarSample>,
    smoother: Smoother,
    released: Vec<PlanarSample>,
    in_contact: bool,
    last: Option<Contact>,
    last_t_ns: Option<u64>,
    phi_unwrapped: f64,
    s_axis: f64,
    segmenter: Segmenter,
    stats: MapStats,
}

impl MapBuilder {
    /// A mapper for `tool` moving in `plane`, with settings `p`.
    pub fn new(tool: &Tool, plane: Plane, p: MapParams) -> Self {
        MapBuilder {
            p,
            tool: *tool,
            plane,
            inertia: (p.tool_mass > 0.0).then(|| Inertia::new(p.tool_mass, p.max_gap)),
            settled: Vec::new(),
            smoother: Smoother::new(p.smoothing_taps, p.max_gap),
            released: Vec::new(),
            in_contact: false,
            last: None,
            last_t_ns: None,
            phi_unwrapped: 0.0,
            s_axis: 0.0,
            segmenter: Segmenter::new(p, tool.radius),
            stats: MapStats::default(),
        }
    }

    /// Takes one sample.
    pub fn push(&mut self, s: &Sample) {
        self.stats.samples += 1;
        if !s.is_finite() {
            self.stats.non_finite += 1;
            return;
        }
        let seen = self.plane.sample(s, &self.tool);
        match self.inertia.as_mut() {
            Some(stage) => {
                let mut settled = std::mem::take(&mut self.settled);
                stage.push(&seen, &mut settled);
                for q in &settled {
                    self.smooth(q);
                }
                settled.clear();
                self.settled = settled;
            }
            None => self.smooth(&seen),
        }
    }

    fn smooth(&mut self, q: &PlanarSample) {
        let mut out = std::mem::take(&mut self.released);
        self.smoother.push(q, &mut out);
        for q in &out {
            self.process(q);
        }
        out.clear();
        self.released = out;
    }

    fn process(&mut self, s: &PlanarSample) {
        let gap = self.last_t_ns.is_some_and(|t| s.t_ns.saturating_sub(t) as f64 * 1e-9 > self.p.max_gap);
        self.last_t_ns = Some(s.t_ns);
        let f = s.wrench.force;
        let mag = f.norm();
        self.in_contact = if self.in_contact { mag >= self.p.contact_off } else { mag > self.p.contact_on };
        if !self.in_contact {
            return;
        }
        self.stats.contact += 1;
        // A force through the roller axis makes the torque (a − s) × F about the sensor origin.
        let predicted = moment_y(s.axis_offset, f);
        let tol = self.p.torque_tolerance + self.p.torque_fraction * s.axis_offset.norm() * mag;
        if (s.wrench.torque_y - predicted).abs() > tol {
            self.stats.off_roller += 1;
            return;
        }
        let mut normal = f / mag;
        let axis = s.axis();
        if self.p.friction > 0.0 {
            if let Some(last) = &self.last {
                // Rolling resistance tilts the force against the motion by atan(μ): undo it.
                let v = axis - last.axis;
                let t = Vector::new(normal.y, -normal.x);
                let tilt = self.p.friction.atan() * v.dot(&t).signum();
                normal = crate::math::unit(angle(normal) - tilt);
            }
        }
        let phi_raw = angle(normal);
        let jump = match &self.last {
            Some(last) => (axis - last.axis).norm() > MAX_AXIS_STEP,
            None => true,
        };
        if gap || jump {
            self.segmenter.break_stream();
        }
        self.phi_unwrapped = match &self.last {
            Some(_) if !(gap || jump) => {
                self.phi_unwrapped + crate::math::wrap_angle(phi_raw - self.phi_unwrapped)
            }
            _ => phi_raw,
        };
        if let Some(last) = &self.last {
            if !(gap || jump) {
                self.s_axis += (axis - last.axis).norm();
            }
        }
        let c = Contact {
            t: s.t(),
            axis,
            point: axis - normal * self.tool.radius,
            normal,
            phi: self.phi_unwrapped,
            force: mag,
            s_axis: self.s_axis,
        };
        self.last = Some(c);
        self.segmenter.push(c);
    }

    /// What the mapper did with the samples so far.
    pub fn stats(&self) -> MapStats {
        self.stats
    }

    /// The map so far, without consuming the builder (for previews during a run).
    pub fn snapshot(&self, source: Source) -> ContourMap {
        self.clone().finish(source)
    }

    /// Ends the stream and builds the map.
    pub fn finish(mut self, source: Source) -> ContourMap {
        if let Some(mut stage) = self.inertia.take() {
            let mut settled = Vec::new();
            stage.flush(&mut settled);
            for q in &settled {
                self.smooth(q);
            }
        }
        let mut rest = Vec::new();
        self.smoother.flush(&mut rest);
        for q in &rest {
            self.process(q);
        }
        let offset = self.plane.vector(&self.tool.axis_offset);
        let mut map = ContourMap::empty(
            ToolInfo { roller_radius: self.tool.radius, axis_offset: [offset.x, offset.y] },
            source,
        );
        map.plane = self.plane.as_str().into();
        self.segmenter.finish(&mut map);
        map
    }
}

impl Mapper for MapBuilder {
    type Map = ContourMap;

    fn push(&mut self, s: &Sample) {
        MapBuilder::push(self, s)
    }

    fn finish(self, source: Source) -> ContourMap {
        MapBuilder::finish(self, source)
    }
}

impl Preview for MapBuilder {
    fn points(&self) -> usize {
        self.segmenter.kept_len()
    }

    fn generation(&self) -> u32 {
        self.segmenter.kept_generation()
    }

    fn contour(&self, from: usize, to: usize) -> Vec<Point> {
        self.segmenter.kept_points(from).take(to.saturating_sub(from)).collect()
    }

    fn events(&self) -> usize {
        self.segmenter.events_closed()
    }

    fn corners(&self) -> Vec<Discontinuity> {
        self.snapshot(Source::new("preview")).discontinuities
    }
}
