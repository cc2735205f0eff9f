//! Hand-computed sample streams of a roller (radius 0.02 m, axis 0.10 m below the sensor,
//! 250 Hz, 2 cm/s, 10 N) on known shapes, shared by both suites: the default suite checks what
//! the mapper makes of them (`map.rs`, `handheld.rs`), the conformance suite validates those maps
//! against the shipped JSON Schema.

use haptimap::map::{ContourMap, MapBuilder, MapParams, Source};
use haptimap::math::{moment_y, pt, unit, vec2, Isometry3, Point, Vector, Wrench};
use haptimap::robot::{Plane, Sample, Tool};
use std::f64::consts::FRAC_PI_2;

/// The roller's radius \[m\].
pub const R: f64 = 0.02;
/// The sample period \[s\].
pub const DT: f64 = 0.004;
/// The speed along the surface \[m/s\].
pub const V: f64 = 0.02;
/// Axis travel per sample at 2 cm/s \[m\].
pub const STEP: f64 = V * DT;

pub fn source() -> Source {
    Source::new("simulation")
}

/// A sample of a roller whose axis is at `axis`, pressed with `force` through the axis.
pub fn sample(k: usize, axis: Point, force: Vector) -> Sample {
    let offset = vec2(0.0, -0.10);
    let position = axis - offset;
    Sample {
        t_ns: (k as u64) * 4_000_000,
        pose: Isometry3::translation(position.x, 0.0, position.y),
        wrench: Plane::Xz.lift_wrench(&Wrench { force, torque_y: moment_y(offset, force) }),
    }
}

/// The roller rolling along the table z = 0 at 2 cm/s, pressed with 10 N, from x = 0 to `x_end`.
pub fn roll_on_table(x_end: f64) -> Vec<Sample> {
    (0..)
        .map(|k| k as f64 * V * DT)
        .take_while(|x| *x < x_end)
        .enumerate()
        .map(|(k, x)| sample(k, pt(x, R), vec2(0.0, 10.0)))
        .collect()
}

/// The map of `samples` with the default tool and parameters.
pub fn map_of(samples: &[Sample]) -> ContourMap {
    let mut b = MapBuilder::new(&Tool::default(), Plane::Xz, MapParams::default());
    for s in samples {
        b.push(s);
    }
    b.finish(source())
}

/// The table's right edge that [`wrapping_a_convex_edge`] wraps.
pub const CONVEX_EDGE: Point = Point::new(0.10, 0.0);

/// The roller rolls along a table (z = 0) at 2 cm/s, wraps the table's right edge at
/// [`CONVEX_EDGE`] — its axis on the circle of radius r round the edge while the normal turns
/// from up to +x, 10 N all along — and rolls down the cliff wall x = 0.10.
pub fn wrapping_a_convex_edge() -> Vec<Sample> {
    let edge = CONVEX_EDGE;
    let mut s = roll_on_table(edge.x);
    let mut k = s.len();
    let mut a = FRAC_PI_2;
    while a > 0.0 {
        let n = unit(a);
        s.push(sample(k, edge + n * R, n * 10.0));
        a -= STEP / R;
        k += 1;
    }
    let mut z = 0.0;
    while z > -0.08 {
        s.push(sample(k, pt(edge.x + R, z), vec2(10.0, 0.0)));
        z -= STEP;
        k += 1;
    }
    s
}

/// The foot of the wall of [`in_a_concave_corner`].
pub const CONCAVE_FOOT: Point = Point::new(0.10, 0.0);
/// Where the roller's axis sits while wedged in that corner: (0.10 − r, r).
pub const WEDGED: Point = Point::new(0.10 - R, R);

/// The roller rolls along the table into the foot of a wall at x = 0.10 ([`CONCAVE_FOOT`]),
/// sits there (axis at [`WEDGED`]) while the force moves from the table to the wall over 0.5 s,
/// then climbs.
pub fn in_a_concave_corner() -> Vec<Sample> {
    let mut s = roll_on_table(WEDGED.x);
    let mut k = s.len();
    for i in 0..=125 {
        // The table's share falls as the wall's rises: F = 10 (cos u · up + sin u · left).
        let u = FRAC_PI_2 * i as f64 / 125.0;
        s.push(sample(k, WEDGED, vec2(-10.0 * u.sin(), 10.0 * u.cos())));
        k += 1;
    }
    let mut z = R;
    while z < 0.10 {
        s.push(sample(k, pt(WEDGED.x, z), vec2(-10.0, 0.0)));
        z += STEP;
        k += 1;
    }
    s
}

/// 500 samples rolling along the table, of which samples 200–299 also feel a force that does
/// not pass through the roller axis (the shaft touching an edge 5 cm above the axis, pushed back
/// by 5 N there).
pub fn off_the_roller() -> Vec<Sample> {
    let mut s = Vec::new();
    for k in 0..500 {
        let x = k as f64 * V * DT;
        let mut q = sample(k, pt(x, R), vec2(0.0, 10.0));
        if (200..300).contains(&k) {
            // Pushed back by 5 N at a point 0.05 m above the axis: τ = moment of that point.
            let f = vec2(-5.0, 10.0);
            q.wrench = Plane::Xz.lift_wrench(&Wrench { force: f, torque_y: moment_y(vec2(0.0, -0.05), f) });
        }
        s.push(q);
    }
    s
}

/// 100 samples along the table, sample 50 with a NaN force and sample 51 an infinite pose.
pub fn with_non_finite_values() -> Vec<Sample> {
    (0..100)
        .map(|k| {
            let mut q = sample(k, pt(k as f64 * 1e-4, R), vec2(0.0, 10.0));
            if k == 50 {
                q.wrench.force.x = f64::NAN;
            }
            if k == 51 {
                q.pose.translation.z = f64::INFINITY;
            }
            q
        })
        .collect()
}

/// The right edge of the held block of [`held_block_wrapped_at_its_edge`], at rest \[m\].
pub const HELD_EDGE_X: f64 = 0.10;
/// The held block's height at rest \[m\].
pub const HELD_HEIGHT: f64 = 0.05;

/// A block held on its spring, pressed down by `d` while the roller rolls along its top (rest
/// height [`HELD_HEIGHT`]), wraps its right edge at [`HELD_EDGE_X`] — the push turns with the
/// force, so the block's offset is −d·n and its edge is at (X, H) − d·n — and rolls down its
/// right face, now pushed d to the left, the block swinging ±1.5 mm on its hold (decaying) with
/// the normal unturned.
pub fn held_block_wrapped_at_its_edge(d: f64) -> Vec<Sample> {
    let (x_edge, h) = (HELD_EDGE_X, HELD_HEIGHT);
    let mut s = Vec::new();
    let mut x = 0.0;
    while x < x_edge {
        s.push(sample(s.len(), pt(x, h - d + R), vec2(0.0, 10.0)));
        x += STEP;
    }
    let mut a = FRAC_PI_2;
    while a > 0.0 {
        let n = unit(a);
        s.push(sample(s.len(), pt(x_edge, h) + n * (R - d), n * 10.0));
        a -= STEP / R;
    }
    let mut z = h;
    let mut t = 0.0;
    while z > 0.0 {
        let swing = 0.0015 * (-t / 0.3f64).exp() * (2.0 * std::f64::consts::PI * 7.0 * t).cos();
        s.push(sample(s.len(), pt(x_edge - d + swing + R, z), vec2(10.0, 0.0)));
        z -= STEP;
        t += 0.004;
    }
    s
}

/// The roller runs down a wall x = 0.10 (normal +x) to z = 0.065, is wedged while the normal
/// turns up by `turn` (the axis still), rolls 6 mm down a slope at that angle, wraps its end (the
/// contact point still) back to +x, and runs down a wall offset by the slope's width.
pub fn wall_with_a_slope(turn: f64) -> Vec<Sample> {
    let mut s = Vec::new();
    let wedged = pt(0.10 + R, 0.065);
    let mut z = 0.10;
    while z > wedged.y {
        s.push(sample(s.len(), pt(wedged.x, z), vec2(10.0, 0.0)));
        z -= STEP;
    }
    for i in 0..=60 {
        let n = unit(turn * i as f64 / 60.0);
        s.push(sample(s.len(), wedged, n * 10.0));
    }
    let n = unit(turn);
    let down = vec2(n.y, -n.x);
    let mut axis = wedged;
    for _ in 0..(0.006 / STEP) as usize {
        axis += down * STEP;
        s.push(sample(s.len(), axis, n * 10.0));
    }
    let contact = axis - n * R;
    let mut a = turn;
    while a > 0.0 {
        a -= STEP / R;
        let n = unit(a.max(0.0));
        s.push(sample(s.len(), contact + n * R, n * 10.0));
    }
    let mut z = contact.y;
    while z > 0.0 {
        s.push(sample(s.len(), pt(contact.x + R, z), vec2(10.0, 0.0)));
        z -= STEP;
    }
    s
}
