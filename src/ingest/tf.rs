//! A transform buffer over a bag's `/tf` and `/tf_static`, as a real arm publishes them: the
//! pose of one frame in another at any time, through a chain of any length.
//!
//! Each transform is the pose of a child frame in its parent; a frame has one parent (ROS's
//! rule), so the frames form a forest. A *static* transform (from `/tf_static`) holds for the
//! whole bag, before the message that brought it as after; a *dynamic* one (from `/tf`) is
//! interpolated between the two transforms around the asked time (position linearly, rotation by
//! slerp), as tf2 does, and is not extrapolated: a time past a dynamic link's last transform is
//! not covered *yet* ([`TfBuffer::covers`]), one before its first, or inside a gap longer than
//! [`MAX_GAP_NS`], has no pose.
//!
//! ```
//! use haptimap::ingest::tf::TfBuffer;
//!
//! let mut tf = TfBuffer::default();
//! let id = [0.0, 0.0, 0.0, 1.0];
//! tf.insert(b"world", b"base", 0, [1.0, 0.0, 0.0], id, true);
//! tf.insert(b"base", b"tool0", 0, [0.0, 0.0, 0.5], id, false);
//! tf.insert(b"base", b"tool0", 10, [0.0, 0.0, 0.7], id, false);
//! tf.insert(b"tool0", b"sensor", 0, [0.0, 0.0, 0.1], id, true);
//! let chain = tf.chain("sensor", None).unwrap();
//! assert_eq!(chain.fixed(), "world");
//! let pose = tf.pose(&chain, 5).unwrap();
//! assert!((pose.translation.vector - nalgebra::Vector3::new(1.0, 0.0, 0.7)).norm() < 1e-12);
//! ```

use crate::math::{na, Isometry3, UnitQuaternion, Vector3};
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicU64, Ordering};

/// Dynamic transforms of one link farther apart than this are a gap: nothing is interpolated
/// across it \[ns\] (0.1 s).
pub const MAX_GAP_NS: i64 = 100_000_000;
/// The most frames a buffer keeps; transforms of further frames are dropped and counted.
pub const MAX_FRAMES: usize = 10_000;
/// The most dynamic transforms a buffer keeps, over all its links (13 MB): past it each insert
/// drops the oldest of its link.
pub const MAX_TRANSFORMS: usize = 200_000;

/// A frame's index in a buffer.
type FrameId = u32;

/// The last of the numbers that tell apart the states of buffers' links other than a dynamic
/// link's transforms (see [`TfBuffer::links_state`]): unique over all buffers.
static LINKS_STATE: AtomicU64 = AtomicU64::new(0);

/// One transform of a dynamic link.
#[derive(Clone, Copy, Debug)]
struct Stamped {
    stamp: i64,
    iso: Isometry3,
}

/// How a child frame hangs from its parent.
#[derive(Clone, Debug)]
enum Link {
    Static(Isometry3),
    Dynamic(VecDeque<Stamped>),
}

#[derive(Clone, Debug)]
struct Edge {
    parent: FrameId,
    link: Link,
}

/// What happened to the transforms a buffer refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TfCounts {
    /// Transforms inserted.
    pub inserted: u64,
    /// Dynamic transforms older than the last of their link (dropped).
    pub out_of_order: u64,
    /// Transforms of frames past [`MAX_FRAMES`] (dropped).
    pub too_many_frames: u64,
    /// Transforms that gave a frame a new parent (the new one replaced the old).
    pub reparented: u64,
    /// Transforms with a frame as its own parent, a non-finite number or a zero quaternion
    /// (dropped).
    pub invalid: u64,
    /// Dynamic transforms dropped for want of room ([`MAX_TRANSFORMS`]).
    pub dropped: u64,
}

/// Slots of the cache of frame names ([`TfBuffer::recent`]).
const RECENT: usize = 32;

/// The transforms seen so far.
#[derive(Clone, Debug, Default)]
pub struct TfBuffer {
    ids: HashMap<Box<[u8]>, FrameId>,
    names: Vec<String>,
    /// Each frame's name as the transforms spell it (the key of `ids`), by id.
    raw: Vec<Box<[u8]>>,
    /// The frames looked up last, by a cheap hash of their name ([`slot`]), checked against
    /// `raw`: a bag's transforms name the same few frames over and over, and this spares them
    /// the hash map's (collision-proof, slower) hashing; a name that collides here only misses.
    recent: [FrameId; RECENT],
    /// Each frame's link to its parent, by the child frame's id (`None`: a root, or not a child
    /// yet).
    edges: Vec<Option<Edge>>,
    /// Links in `edges`.
    n_links: usize,
    /// Changes (to a number no buffer has had) whenever a link is made, replaced, changes kind,
    /// or a static link changes: the static links at the top of a chain, multiplied once, stay
    /// valid while it stands ([`ChainTop`]).
    links_state: u64,
    /// Dynamic transforms kept, over all links.
    kept: usize,
    /// What was refused.
    pub counts: TfCounts,
}

/// The links from a fixed frame down to a target frame, found once and evaluated at any time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chain {
    /// The frames from the fixed one (first) to the target (last).
    frames: Vec<String>,
    /// The child frame of each link, from the fixed frame down.
    links: Vec<FrameId>,
}

/// The static links at the top of a chain (above its first dynamic one) multiplied as
/// [`TfBuffer::pose`] multiplies them — the identity times each in turn — for the state of the
/// buffer's links it was made in: the same numbers, made once while the links stand.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ChainTop {
    /// The buffer's [`TfBuffer::links_state`].
    state: u64,
    /// The links multiplied.
    links: usize,
    pose: Isometry3,
}

impl Chain {
    /// The fixed frame (the chain's top).
    pub fn fixed(&self) -> &str {
        self.frames.first().map(String::as_str).unwrap_or("")
    }

    /// The target frame (the chain's bottom).
    pub fn target(&self) -> &str {
        self.frames.last().map(String::as_str).unwrap_or("")
    }

    /// Its frames, fixed frame first, joined with `→`.
    pub fn describe(&self) -> String {
        self.frames.join(" → ")
    }
}

fn quat(q: [f64; 4]) -> UnitQuaternion {
    UnitQuaternion::from_quaternion(na::Quaternion::new(q[3], q[0], q[1], q[2]))
}

/// A pose from a translation and an (x, y, z, w) quaternion, normalised.
pub fn isometry(t: [f64; 3], q: [f64; 4]) -> Isometry3 {
    Isometry3::from_parts(Vector3::new(t[0], t[1], t[2]).into(), quat(q))
}

/// `a` and `b` interpolated at `u` in \[0, 1\]: translation linearly, rotation by slerp.
pub fn interpolate(a: &Isometry3, b: &Isometry3, u: f64) -> Isometry3 {
    let t = a.translation.vector.lerp(&b.translation.vector, u);
    let r = a.rotation.try_slerp(&b.rotation, u, 1e-12).unwrap_or(a.rotation);
    Isometry3::from_parts(t.into(), r)
}

/// A frame name's slot in [`TfBuffer::recent`]: its length and three of its bytes, mixed.
fn slot(name: &[u8]) -> usize {
    let n = name.len();
    let at = |k: usize| name.get(k).map_or(0, |&b| usize::from(b));
    (n ^ at(0).rotate_left(2) ^ at(n / 2).rotate_left(4) ^ at(n.wrapping_sub(1)).rotate_left(1)) % RECENT
}

impl TfBuffer {
    fn id(&mut self, name: &[u8]) -> Option<FrameId> {
        let slot = slot(name);
        let cached = self.recent[slot];
        if self.raw.get(cached as usize).is_some_and(|r| **r == *name) {
            return Some(cached);
        }
        let id = match self.ids.get(name) {
            Some(&id) => id,
            None => {
                if self.names.len() >= MAX_FRAMES {
                    return None;
                }
                let id = self.names.len() as FrameId;
                self.ids.insert(name.into(), id);
                self.raw.push(name.into());
                self.names.push(String::from_utf8_lossy(name).into_owned());
                self.edges.push(None);
                id
            }
        };
        self.recent[slot] = id;
        Some(id)
    }

    /// The link of a child frame to its parent.
    fn edge(&self, child: FrameId) -> Option<&Edge> {
        self.edges.get(child as usize).and_then(Option::as_ref)
    }

    /// The links, as (child, edge).
    fn all_edges(&self) -> impl Iterator<Item = (FrameId, &Edge)> {
        self.edges.iter().enumerate().filter_map(|(c, e)| e.as_ref().map(|e| (c as FrameId, e)))
    }

    /// Whether the buffer knows a frame (as a parent or a child).
    pub fn has_frame(&self, name: &str) -> bool {
        self.ids.contains_key(name.as_bytes())
    }

    /// Whether any transform was inserted.
    pub fn is_empty(&self) -> bool {
        self.n_links == 0
    }

    /// Adds the pose of `child` in `parent` at `stamp` \[ns\] (translation \[m\], quaternion
    /// (x, y, z, w)); `is_static` for a transform of `/tf_static`. Invalid ones are counted and
    /// dropped.
    pub fn insert(
        &mut self,
        parent: &[u8],
        child: &[u8],
        stamp: i64,
        translation: [f64; 3],
        rotation: [f64; 4],
        is_static: bool,
    ) {
        let q2: f64 = rotation.iter().map(|x| x * x).sum();
        if parent == child
            || !translation.iter().chain(&rotation).all(|x| x.is_finite())
            || !(1e-6..=1e6).contains(&q2)
            || translation.iter().any(|x| x.abs() > super::message::MAX_POSITION)
        {
            self.counts.invalid += 1;
            return;
        }
        let (Some(p), Some(c)) = (self.id(parent), self.id(child)) else {
            self.counts.too_many_frames += 1;
            return;
        };
        let iso = isometry(translation, rotation);
        self.counts.inserted += 1;
        let changed = match self.edges[c as usize].as_mut() {
            Some(e) if e.parent == p => match (&mut e.link, is_static) {
                (Link::Static(s), true) => {
                    *s = iso;
                    true
                }
                (Link::Dynamic(d), false) => {
                    match d.back() {
                        Some(last) if stamp < last.stamp => self.counts.out_of_order += 1,
                        Some(last) if stamp == last.stamp => {
                            if let Some(l) = d.back_mut() {
                                l.iso = iso;
                            }
                        }
                        _ => {
                            if self.kept >= MAX_TRANSFORMS {
                                if d.len() < 2 {
                                    self.counts.dropped += 1;
                                    return;
                                }
                                d.pop_front();
                                self.kept -= 1;
                            }
                            d.push_back(Stamped { stamp, iso });
                            self.kept += 1;
                        }
                    }
                    false
                }
                // A link that changes kind: the newer kind stands.
                (link, _) => {
                    self.kept = self.kept + usize::from(!is_static) - link_len(link);
                    *link = new_link(stamp, iso, is_static);
                    true
                }
            },
            Some(e) => {
                self.counts.reparented += 1;
                self.kept = self.kept + usize::from(!is_static) - link_len(&e.link);
                *e = Edge { parent: p, link: new_link(stamp, iso, is_static) };
                true
            }
            None => {
                self.kept += usize::from(!is_static);
                self.n_links += 1;
                self.edges[c as usize] = Some(Edge { parent: p, link: new_link(stamp, iso, is_static) });
                true
            }
        };
        if changed {
            self.links_changed();
        }
    }

    /// The chain from `fixed` (default: the root of `target`'s tree) down to `target`.
    ///
    /// # Errors
    /// A sentence that names what is missing: `target` is not in the tree (and the frames that
    /// are), or the chain from it ends at a frame with no parent before it reaches `fixed`, or
    /// runs in a loop.
    pub fn chain(&self, target: &str, fixed: Option<&str>) -> Result<Chain, String> {
        let Some(&start) = self.ids.get(target.as_bytes()) else {
            return Err(format!(
                "the sensor frame `{target}` is not in the TF tree{}; {}",
                self.near(target),
                self.describe()
            ));
        };
        let mut links = Vec::new();
        let mut frames = vec![start];
        let mut at = start;
        loop {
            if fixed.is_some_and(|f| self.names[at as usize] == f) {
                break;
            }
            match self.edge(at) {
                Some(e) => {
                    links.push(at);
                    at = e.parent;
                    if frames.contains(&at) {
                        return Err(format!(
                            "the TF tree has a loop through `{}`; {}",
                            self.names[at as usize],
                            self.describe()
                        ));
                    }
                    frames.push(at);
                }
                None => {
                    if let Some(f) = fixed {
                        let path: Vec<&str> =
                            frames.iter().map(|&i| self.names[i as usize].as_str()).collect();
                        let absent = !self.ids.contains_key(f.as_bytes());
                        let near = if absent { self.near(f) } else { String::new() };
                        return Err(format!(
                            "no link from the fixed frame `{f}`{near} down to the sensor frame `{target}`: the chain up from `{target}` ({}) stops at `{}`, which has no parent; {}",
                            path.join(" ← "),
                            self.names[at as usize],
                            self.describe()
                        ));
                    }
                    break;
                }
            }
        }
        links.reverse();
        frames.reverse();
        Ok(Chain { frames: frames.iter().map(|&i| self.names[i as usize].clone()).collect(), links })
    }

    /// `(did you mean `x`?)` for the frame of the tree nearest to `name`, or nothing.
    fn near(&self, name: &str) -> String {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        crate::input::fields::did_you_mean(name, &names)
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default()
    }

    /// Whether every dynamic link of `chain` has a transform at or after `t` (then the pose at
    /// `t` is as known as it will ever be).
    pub fn covers(&self, chain: &Chain, t: i64) -> bool {
        chain.links.iter().all(|c| match self.edge(*c).map(|e| &e.link) {
            Some(Link::Dynamic(d)) => d.back().is_some_and(|l| l.stamp >= t),
            Some(Link::Static(_)) => true,
            None => false,
        })
    }

    /// The latest time every dynamic link of `chain` reaches (`i64::MAX` when all are static).
    pub fn reach(&self, chain: &Chain) -> Option<i64> {
        chain.links.iter().try_fold(i64::MAX, |t, c| match self.edge(*c).map(|e| &e.link) {
            Some(Link::Dynamic(d)) => d.back().map(|l| t.min(l.stamp)),
            Some(Link::Static(_)) => Some(t),
            None => None,
        })
    }

    /// The pose of the chain's target in its fixed frame at `t` \[ns\]: `None` when a dynamic link
    /// has no transform around `t` (before its first, after its last, or across a gap).
    pub fn pose(&self, chain: &Chain, t: i64) -> Option<Isometry3> {
        self.pose_from(chain, &self.chain_top(chain), t)
    }

    /// [`TfBuffer::pose`] from the chain's top made before: `top` must be `chain`'s, and
    /// current ([`TfBuffer::is_current`]).
    pub(crate) fn pose_from(&self, chain: &Chain, top: &ChainTop, t: i64) -> Option<Isometry3> {
        let mut pose = top.pose;
        for c in chain.links.get(top.links..).unwrap_or_default() {
            let link = match &self.edge(*c)?.link {
                Link::Static(s) => *s,
                Link::Dynamic(d) => at_time(d, t)?,
            };
            pose *= link;
        }
        Some(pose)
    }

    /// The product of the chain's static links above its first dynamic (or missing) one.
    pub(crate) fn chain_top(&self, chain: &Chain) -> ChainTop {
        let mut pose = Isometry3::identity();
        let mut links = 0;
        for c in &chain.links {
            match self.edge(*c).map(|e| &e.link) {
                Some(Link::Static(s)) => pose *= *s,
                _ => break,
            }
            links += 1;
        }
        ChainTop { state: self.links_state, links, pose }
    }

    /// Whether a chain's top was made from the links as they stand.
    pub(crate) fn is_current(&self, top: &ChainTop) -> bool {
        top.state == self.links_state
    }

    /// A link was made, replaced or changed kind, or a static link changed.
    fn links_changed(&mut self) {
        self.links_state = LINKS_STATE.fetch_add(1, Ordering::Relaxed) + 1;
    }

    /// The pose at `t` when the chain's last dynamic link ended before it, by at most `reach`
    /// \[ns\]: each dynamic link held at its last transform.
    pub fn pose_held(&self, chain: &Chain, t: i64, reach: i64) -> Option<Isometry3> {
        let mut pose = Isometry3::identity();
        for c in &chain.links {
            let link = match &self.edge(*c)?.link {
                Link::Static(s) => *s,
                Link::Dynamic(d) => match at_time(d, t) {
                    Some(p) => p,
                    None => {
                        let last = d.back()?;
                        if t < last.stamp || t.checked_sub(last.stamp)? > reach {
                            return None;
                        }
                        last.iso
                    }
                },
            };
            pose *= link;
        }
        Some(pose)
    }

    /// Drops the dynamic transforms no time at or after `t` needs (all but the last one at or
    /// before it), on every link.
    pub fn forget_before(&mut self, t: i64) {
        for e in self.edges.iter_mut().flatten() {
            if let Link::Dynamic(d) = &mut e.link {
                while d.len() >= 2 && d[1].stamp <= t {
                    d.pop_front();
                    self.kept -= 1;
                }
            }
        }
    }

    /// Every link, as `parent → child (static|dynamic)`, sorted, for messages.
    pub fn links(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .all_edges()
            .map(|(c, e)| {
                let kind = match e.link {
                    Link::Static(_) => "static",
                    Link::Dynamic(_) => "dynamic",
                };
                format!("{} → {} ({kind})", self.names[e.parent as usize], self.names[c as usize])
            })
            .collect();
        v.sort();
        v
    }

    /// The roots of the forest (frames with children and no parent), sorted.
    pub fn roots(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self
            .all_edges()
            .map(|(_, e)| e.parent)
            .filter(|p| self.edge(*p).is_none())
            .map(|p| self.names[p as usize].as_str())
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// What the tree holds, in one clause for messages (at most 40 links named).
    pub fn describe(&self) -> String {
        if self.is_empty() {
            return "the TF topics hold no transforms".into();
        }
        let links = self.links();
        let more = links.len().saturating_sub(40);
        let mut s =
            format!("the TF tree has {}", links.iter().take(40).cloned().collect::<Vec<_>>().join(", "));
        if more > 0 {
            s.push_str(&format!(" and {more} more links"));
        }
        s
    }
}

fn link_len(l: &Link) -> usize {
    match l {
        Link::Static(_) => 0,
        Link::Dynamic(d) => d.len(),
    }
}

fn new_link(stamp: i64, iso: Isometry3, is_static: bool) -> Link {
    if is_static {
        Link::Static(iso)
    } else {
        Link::Dynamic(VecDeque::from([Stamped { stamp, iso }]))
    }
}

/// A dynamic link at `t`: exact, or interpolated between the transforms around it.
fn at_time(d: &VecDeque<Stamped>, t: i64) -> Option<Isometry3> {
    // The stamps increase strictly: the last transform, when it is at t, is the first at or
    // after it (the usual case: a wrench stamped as the arm's last transform).
    if let Some(last) = d.back().filter(|l| l.stamp == t) {
        return Some(last.iso);
    }
    // The first transform at or after t (the deque is sorted by stamp).
    let k = d.partition_point(|s| s.stamp < t);
    let b = d.get(k)?;
    if b.stamp == t {
        return Some(b.iso);
    }
    let a = d.get(k.checked_sub(1)?)?;
    let span = b.stamp.checked_sub(a.stamp)?;
    if span > MAX_GAP_NS {
        return None;
    }
    let u = (t - a.stamp) as f64 / span as f64;
    Some(interpolate(&a.iso, &b.iso, u))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    const ID: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

    fn q_about(axis: Vector3, angle: f64) -> [f64; 4] {
        let q = UnitQuaternion::from_axis_angle(&na::Unit::new_normalize(axis), angle);
        let c = q.quaternion().coords;
        [c.x, c.y, c.z, c.w]
    }

    #[test]
    fn a_chain_of_static_and_dynamic_links_composes_top_down() {
        let mut tf = TfBuffer::default();
        // world → base: 1 m along x, turned 90° about z.
        tf.insert(b"world", b"base", 0, [1.0, 0.0, 0.0], q_about(Vector3::z(), FRAC_PI_2), true);
        // base → tool0: moves along base x from 0 to 0.2 m over 10 ns.
        tf.insert(b"base", b"tool0", 0, [0.0, 0.0, 0.5], ID, false);
        tf.insert(b"base", b"tool0", 10, [0.2, 0.0, 0.5], ID, false);
        // tool0 → sensor: 0.1 m along tool0 z, turned 180° about x (z down).
        tf.insert(b"tool0", b"sensor", 0, [0.0, 0.0, 0.1], q_about(Vector3::x(), std::f64::consts::PI), true);
        let chain = tf.chain("sensor", None).unwrap();
        assert_eq!(chain.describe(), "world → base → tool0 → sensor");
        let p = tf.pose(&chain, 5).unwrap();
        // base x is world y: tool0 at (1, 0.1, 0.5), the sensor 0.1 above it.
        assert!((p.translation.vector - Vector3::new(1.0, 0.1, 0.6)).norm() < 1e-12, "{p}");
        // The sensor's z axis points down in the world, its x along world y.
        assert!((p.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
        assert!((p.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
        assert!(tf.covers(&chain, 10) && !tf.covers(&chain, 11));
        assert!(tf.pose(&chain, 11).is_none() && tf.pose(&chain, -1).is_none());
        // Held at the last transform within the reach.
        assert!(tf.pose_held(&chain, 12, 5).is_some() && tf.pose_held(&chain, 16, 5).is_none());
    }

    #[test]
    fn rotation_is_slerped() {
        let mut tf = TfBuffer::default();
        tf.insert(b"w", b"s", 0, [0.0; 3], ID, false);
        tf.insert(b"w", b"s", 100, [0.0; 3], q_about(Vector3::z(), FRAC_PI_2), false);
        let chain = tf.chain("s", None).unwrap();
        let p = tf.pose(&chain, 50).unwrap();
        assert!((p.rotation.angle() - FRAC_PI_2 / 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_fixed_frame_that_the_chain_does_not_reach_is_named() {
        let mut tf = TfBuffer::default();
        tf.insert(b"base", b"tool0", 0, [0.0; 3], ID, false);
        tf.insert(b"tool0", b"sensor", 0, [0.0; 3], ID, true);
        let e = tf.chain("sensor", Some("world")).unwrap_err();
        assert!(e.contains("`world`") && e.contains("stops at `base`"), "{e}");
        assert!(e.contains("base → tool0 (dynamic)") && e.contains("tool0 → sensor (static)"), "{e}");
        let e = tf.chain("ft_sensor", None).unwrap_err();
        assert!(e.contains("`ft_sensor` is not in the TF tree"), "{e}");
        // A name near one of the tree's is said.
        let e = tf.chain("sensr", None).unwrap_err();
        assert!(e.contains("`sensr` is not in the TF tree (did you mean `sensor`?)"), "{e}");
        let e = tf.chain("sensor", Some("bse")).unwrap_err();
        assert!(e.contains("`bse` (did you mean `base`?)"), "{e}");
        // A fixed frame inside the chain ends it there.
        assert_eq!(tf.chain("sensor", Some("tool0")).unwrap().describe(), "tool0 → sensor");
    }

    #[test]
    fn gaps_and_disorder() {
        let mut tf = TfBuffer::default();
        tf.insert(b"w", b"s", 0, [0.0; 3], ID, false);
        tf.insert(b"w", b"s", 2 * MAX_GAP_NS, [1.0, 0.0, 0.0], ID, false);
        tf.insert(b"w", b"s", MAX_GAP_NS, [1.0, 0.0, 0.0], ID, false);
        assert_eq!(tf.counts.out_of_order, 1);
        let chain = tf.chain("s", None).unwrap();
        assert!(tf.pose(&chain, MAX_GAP_NS).is_none(), "a gap interpolates nothing");
        tf.insert(b"w", b"w", 0, [0.0; 3], ID, false);
        tf.insert(b"w", b"x", 0, [f64::NAN, 0.0, 0.0], ID, false);
        tf.insert(b"w", b"x", 0, [0.0; 3], [0.0; 4], false);
        assert_eq!(tf.counts.invalid, 3);
        // A loop is found, not followed for ever.
        tf.insert(b"s", b"w", 0, [0.0; 3], ID, true);
        assert!(tf.chain("s", None).unwrap_err().contains("loop"));
    }

    #[test]
    fn forgetting_keeps_what_later_times_need() {
        let mut tf = TfBuffer::default();
        for k in 0..10 {
            tf.insert(b"w", b"s", k * 10, [k as f64, 0.0, 0.0], ID, false);
        }
        tf.forget_before(45);
        let chain = tf.chain("s", None).unwrap();
        assert!(tf.pose(&chain, 39).is_none());
        assert!((tf.pose(&chain, 45).unwrap().translation.x - 4.5).abs() < 1e-12);
    }

    /// The chain's static top, multiplied once, gives the very numbers of the pose made link by
    /// link; it is made anew when a link changes, and a name that collides in the frame cache
    /// finds its own frame.
    #[test]
    fn the_static_top_of_a_chain_is_the_same_numbers_and_follows_changes() {
        let mut tf = TfBuffer::default();
        let yaw = q_about(Vector3::z(), 0.3);
        tf.insert(b"world", b"base", 0, [0.3, -0.2, 0.05], yaw, true);
        tf.insert(b"base", b"tool0", 0, [0.1, 0.2, 0.3], q_about(Vector3::new(1.0, 2.0, 3.0), 0.7), false);
        tf.insert(b"base", b"tool0", 10, [0.2, 0.1, 0.4], q_about(Vector3::new(-1.0, 2.0, 0.5), 1.1), false);
        tf.insert(b"tool0", b"sensor", 0, [0.0, 0.0, 0.045], q_about(Vector3::z(), FRAC_PI_2), true);
        let chain = tf.chain("sensor", None).unwrap();
        // The pose link by link, as before the top was kept.
        let by_links = |tf: &TfBuffer, t: i64| {
            let mut pose = Isometry3::identity();
            for c in &chain.links {
                pose *= match &tf.edge(*c).unwrap().link {
                    Link::Static(s) => *s,
                    Link::Dynamic(d) => at_time(d, t).unwrap(),
                };
            }
            pose
        };
        let top = tf.chain_top(&chain);
        assert_eq!(top.links, 1);
        for t in [0, 3, 7, 10] {
            assert_eq!(tf.pose_from(&chain, &top, t), Some(by_links(&tf, t)));
            assert_eq!(tf.pose(&chain, t), Some(by_links(&tf, t)));
        }
        // A dynamic transform leaves it current; a static one does not.
        tf.insert(b"base", b"tool0", 20, [0.3, 0.1, 0.4], ID, false);
        assert!(tf.is_current(&top));
        tf.insert(b"world", b"base", 0, [0.5, -0.2, 0.05], yaw, true);
        assert!(!tf.is_current(&top));
        let top = tf.chain_top(&chain);
        assert_eq!(tf.pose_from(&chain, &top, 15), Some(by_links(&tf, 15)));
        assert_eq!(tf.pose(&chain, 15), Some(by_links(&tf, 15)));
        // Another buffer's state is never this one's.
        let other = tf.clone();
        let mut other2 = other.clone();
        other2.insert(b"tool0", b"sensor", 0, [0.0, 0.0, 0.05], ID, true);
        assert!(other.is_current(&top) && !other2.is_current(&top));
        // Names that share a cache slot each find their own frame.
        let names: Vec<Vec<u8>> = (0..200).map(|k| format!("f{k}").into_bytes()).collect();
        let mut tf = TfBuffer::default();
        for (k, n) in names.iter().enumerate() {
            tf.insert(b"root", n, 0, [k as f64, 0.0, 0.0], ID, true);
        }
        for (k, n) in names.iter().enumerate().rev() {
            tf.insert(b"root", n, 0, [k as f64 + 0.5, 0.0, 0.0], ID, true);
        }
        for (k, n) in names.iter().enumerate() {
            let chain = tf.chain(std::str::from_utf8(n).unwrap(), None).unwrap();
            assert_eq!(tf.pose(&chain, 0).unwrap().translation.x, k as f64 + 0.5);
        }
        assert_eq!((tf.names.len(), tf.counts.reparented), (201, 0));
    }
}
