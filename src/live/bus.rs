//! The publish/subscribe layer a live run and the served simulator talk through, and the clock
//! they keep time by.
//!
//! [`Bus`] is small on purpose: subscribe, advertise, publish, take what arrived. Its production
//! implementation speaks DDS, ROS 2's wire protocol ([`super::dds::DdsBus`]); [`LocalBus`]
//! delivers in process, so that the tests run a live run against the served simulator with no
//! network at all. [`Clock`] is the wall clock ([`WallClock`]) on a real robot; in process, a
//! lockstep clock steps the served simulator as time passes ([`super::lockstep`]).
//!
//! Topic QoS follows ROS 2's defaults: `/tf_static` is latched (transient local, reliable: a
//! subscriber that comes late gets the transforms published before), every other topic is
//! volatile; subscriptions are best effort, so they match both kinds of publisher.

use super::msg::{PoseStamped, TfMessage, WrenchStamped};
use crate::error::Result;
use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Mutex};

/// The latched topic: the static transforms.
pub const TF_STATIC: &str = "/tf_static";
/// The transforms that change.
pub const TF: &str = "/tf";

/// A message of one of the types a live run speaks.
#[derive(Clone, Debug, PartialEq)]
pub enum Msg {
    /// `geometry_msgs/msg/WrenchStamped`.
    Wrench(WrenchStamped),
    /// `geometry_msgs/msg/PoseStamped`.
    Pose(PoseStamped),
    /// `tf2_msgs/msg/TFMessage`.
    Tf(TfMessage),
}

/// The type of a topic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// `geometry_msgs/msg/WrenchStamped`.
    Wrench,
    /// `geometry_msgs/msg/PoseStamped`.
    Pose,
    /// `tf2_msgs/msg/TFMessage`.
    Tf,
}

impl Kind {
    /// The ROS 2 type name, `package/msg/Name`.
    pub fn ros_name(self) -> &'static str {
        match self {
            Kind::Wrench => "geometry_msgs/msg/WrenchStamped",
            Kind::Pose => "geometry_msgs/msg/PoseStamped",
            Kind::Tf => "tf2_msgs/msg/TFMessage",
        }
    }
}

impl Msg {
    /// The message's type.
    pub fn kind(&self) -> Kind {
        match self {
            Msg::Wrench(_) => Kind::Wrench,
            Msg::Pose(_) => Kind::Pose,
            Msg::Tf(_) => Kind::Tf,
        }
    }
}

/// A topic seen on the bus: its name, type and how many publishers it has.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopicInfo {
    /// The topic's ROS 2 name (`/ft_sensor_wrench`).
    pub name: String,
    /// Its type, as the graph names it.
    pub type_name: String,
    /// Publishers seen (0 when the graph does not say).
    pub publishers: usize,
}

/// Publish and subscribe.
pub trait Bus: Send {
    /// Takes the messages of `topic`, of type `kind`, from now on.
    ///
    /// # Errors
    /// The transport's error (a topic of another type, a DDS failure).
    fn subscribe(&mut self, topic: &str, kind: Kind) -> Result<()>;
    /// Makes `topic` ready to publish on.
    ///
    /// # Errors
    /// The transport's error.
    fn advertise(&mut self, topic: &str, kind: Kind) -> Result<()>;
    /// Publishes `msg` on `topic` (advertised before).
    ///
    /// # Errors
    /// The transport's error, or a topic not advertised with this type.
    fn publish(&mut self, topic: &str, msg: &Msg) -> Result<()>;
    /// Appends the messages that arrived since the last call to `out`, in arrival order.
    ///
    /// # Errors
    /// The transport's error.
    fn take(&mut self, out: &mut Vec<(String, Msg)>) -> Result<()>;
    /// The topics others publish, as far as this end has seen them.
    fn graph(&self) -> Vec<TopicInfo>;
    /// Blocks until a message of a subscribed topic may be waiting, or `timeout_ns` passed;
    /// false when this bus cannot block (the in-process bus: its messages come as its clock
    /// steps the other end).
    ///
    /// # Errors
    /// The transport's error.
    fn wait(&mut self, _timeout_ns: i64) -> Result<bool> {
        Ok(false)
    }
}

/// Time, for a loop that runs at a rate.
pub trait Clock: Send {
    /// Nanoseconds since some start of this clock.
    fn now_ns(&self) -> i64;
    /// Returns once [`Clock::now_ns`] has reached `t_ns`.
    ///
    /// # Errors
    /// Whatever the clock's world fails with (the lockstep clock: the served simulator's error).
    fn sleep_until(&mut self, t_ns: i64) -> Result<()>;
    /// The time to stamp messages with \[ns since the Unix epoch, or the clock's own start\]:
    /// ROS time on a real robot.
    fn ros_time_ns(&self) -> i64 {
        self.now_ns()
    }
}

/// The machine's monotonic clock.
#[derive(Debug)]
pub struct WallClock {
    start: std::time::Instant,
}

impl WallClock {
    /// A clock that reads 0 now.
    pub fn new() -> Self {
        WallClock { start: std::time::Instant::now() }
    }
}

impl Default for WallClock {
    fn default() -> Self {
        WallClock::new()
    }
}

impl Clock for WallClock {
    fn now_ns(&self) -> i64 {
        i64::try_from(self.start.elapsed().as_nanos()).unwrap_or(i64::MAX)
    }

    fn sleep_until(&mut self, t_ns: i64) -> Result<()> {
        // Sleep to within 0.2 ms of the deadline, then spin: a sleep alone overshoots by the
        // scheduler's slack (50 µs to 1 ms), a period's jitter at 1 kHz.
        const SPIN_NS: i64 = 200_000;
        loop {
            let left = t_ns - self.now_ns();
            if left <= 0 {
                return Ok(());
            }
            if left > SPIN_NS {
                std::thread::sleep(std::time::Duration::from_nanos((left - SPIN_NS) as u64));
            } else {
                std::hint::spin_loop();
            }
        }
    }

    fn ros_time_ns(&self) -> i64 {
        let since = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
        i64::try_from(since.as_nanos()).unwrap_or(i64::MAX)
    }
}

/// One endpoint's subscriptions and what arrived for it.
#[derive(Debug, Default)]
struct Endpoint {
    subs: BTreeMap<String, Kind>,
    queue: VecDeque<(String, Msg)>,
}

/// What every endpoint of a [`LocalBus`] shares.
#[derive(Debug, Default)]
struct Hub {
    endpoints: Vec<Endpoint>,
    /// Each topic's type and publishers (endpoint ids).
    topics: BTreeMap<String, (Kind, Vec<usize>)>,
    /// The last message of each latched topic, per publisher.
    latched: BTreeMap<(String, usize), Msg>,
}

/// The longest queue an endpoint keeps: a subscriber that stops taking loses the oldest, as a
/// DDS reader of depth-limited history does.
const QUEUE_DEPTH: usize = 4096;

/// An in-process bus: endpoints made by [`LocalBus::endpoint`] of one hub see each other's
/// messages, never their own.
#[derive(Debug, Clone)]
pub struct LocalBus {
    hub: Arc<Mutex<Hub>>,
    id: usize,
}

impl LocalBus {
    /// A new hub's first endpoint.
    pub fn new() -> Self {
        let hub = Arc::new(Mutex::new(Hub::default()));
        let id = Self::join(&hub);
        LocalBus { hub, id }
    }

    /// Another endpoint of the same hub.
    pub fn endpoint(&self) -> Self {
        LocalBus { hub: Arc::clone(&self.hub), id: Self::join(&self.hub) }
    }

    fn join(hub: &Arc<Mutex<Hub>>) -> usize {
        let mut h = hub.lock().expect("the hub's lock is never poisoned");
        h.endpoints.push(Endpoint::default());
        h.endpoints.len() - 1
    }

    fn hub(&self) -> std::sync::MutexGuard<'_, Hub> {
        self.hub.lock().expect("the hub's lock is never poisoned")
    }
}

impl Default for LocalBus {
    fn default() -> Self {
        LocalBus::new()
    }
}

fn type_clash(topic: &str, has: Kind, asked: Kind) -> crate::Error {
    crate::Error::Live(format!("topic `{topic}` is of type {}, not {}", has.ros_name(), asked.ros_name()))
}

impl Bus for LocalBus {
    fn subscribe(&mut self, topic: &str, kind: Kind) -> Result<()> {
        let id = self.id;
        let mut h = self.hub();
        if let Some((has, _)) = h.topics.get(topic) {
            if *has != kind {
                return Err(type_clash(topic, *has, kind));
            }
        }
        h.endpoints[id].subs.insert(topic.to_string(), kind);
        if topic == TF_STATIC {
            let held: Vec<Msg> = h
                .latched
                .iter()
                .filter(|((t, p), _)| t == topic && *p != id)
                .map(|(_, m)| m.clone())
                .collect();
            h.endpoints[id].queue.extend(held.into_iter().map(|m| (topic.to_string(), m)));
        }
        Ok(())
    }

    fn advertise(&mut self, topic: &str, kind: Kind) -> Result<()> {
        let id = self.id;
        let mut h = self.hub();
        let entry = h.topics.entry(topic.to_string()).or_insert((kind, Vec::new()));
        if entry.0 != kind {
            return Err(type_clash(topic, entry.0, kind));
        }
        if !entry.1.contains(&id) {
            entry.1.push(id);
        }
        Ok(())
    }

    fn publish(&mut self, topic: &str, msg: &Msg) -> Result<()> {
        let id = self.id;
        let mut h = self.hub();
        match h.topics.get(topic) {
            Some((kind, pubs)) if *kind == msg.kind() && pubs.contains(&id) => {}
            _ => {
                return Err(crate::Error::Live(format!(
                    "topic `{topic}` is not advertised as {} by this endpoint",
                    msg.kind().ros_name()
                )))
            }
        }
        if topic == TF_STATIC {
            h.latched.insert((topic.to_string(), id), msg.clone());
        }
        for (k, e) in h.endpoints.iter_mut().enumerate() {
            if k != id && e.subs.contains_key(topic) {
                if e.queue.len() >= QUEUE_DEPTH {
                    e.queue.pop_front();
                }
                e.queue.push_back((topic.to_string(), msg.clone()));
            }
        }
        Ok(())
    }

    fn take(&mut self, out: &mut Vec<(String, Msg)>) -> Result<()> {
        let id = self.id;
        out.extend(self.hub().endpoints[id].queue.drain(..));
        Ok(())
    }

    fn graph(&self) -> Vec<TopicInfo> {
        let id = self.id;
        self.hub()
            .topics
            .iter()
            .filter(|(_, (_, pubs))| pubs.iter().any(|p| *p != id))
            .map(|(name, (kind, pubs))| TopicInfo {
                name: name.clone(),
                type_name: kind.ros_name().to_string(),
                publishers: pubs.iter().filter(|p| **p != id).count(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::live::msg::{Header, TransformStamped};

    fn wrench(t: i32) -> Msg {
        Msg::Wrench(WrenchStamped {
            header: Header { stamp: crate::live::msg::Time { sec: t, nanosec: 0 }, frame_id: "s".into() },
            ..Default::default()
        })
    }

    #[test]
    fn endpoints_see_each_others_messages_in_order_and_never_their_own() {
        let mut a = LocalBus::new();
        let mut b = a.endpoint();
        b.subscribe("/w", Kind::Wrench).unwrap();
        a.subscribe("/w", Kind::Wrench).unwrap();
        a.advertise("/w", Kind::Wrench).unwrap();
        a.publish("/w", &wrench(1)).unwrap();
        a.publish("/w", &wrench(2)).unwrap();
        let (mut got_a, mut got_b) = (Vec::new(), Vec::new());
        a.take(&mut got_a).unwrap();
        b.take(&mut got_b).unwrap();
        assert!(got_a.is_empty());
        assert_eq!(got_b, vec![("/w".to_string(), wrench(1)), ("/w".to_string(), wrench(2))]);
        b.take(&mut got_b).unwrap();
        assert_eq!(got_b.len(), 2, "taken messages are gone");
        assert_eq!(b.graph()[0].publishers, 1);
        assert!(a.graph().is_empty(), "an endpoint's own topics are not others'");
    }

    #[test]
    fn a_topic_has_one_type_and_publishing_needs_advertising() {
        let mut a = LocalBus::new();
        let mut b = a.endpoint();
        a.advertise("/w", Kind::Wrench).unwrap();
        let e = b.subscribe("/w", Kind::Pose).unwrap_err().to_string();
        assert!(e.contains("geometry_msgs/msg/WrenchStamped"), "{e}");
        assert!(b.publish("/w", &wrench(1)).is_err());
    }

    #[test]
    fn a_late_subscriber_gets_the_static_transforms() {
        let mut a = LocalBus::new();
        a.advertise(TF_STATIC, Kind::Tf).unwrap();
        let tf = Msg::Tf(TfMessage { transforms: vec![TransformStamped::default()] });
        a.publish(TF_STATIC, &tf).unwrap();
        let mut b = a.endpoint();
        b.subscribe(TF_STATIC, Kind::Tf).unwrap();
        let mut got = Vec::new();
        b.take(&mut got).unwrap();
        assert_eq!(got, vec![(TF_STATIC.to_string(), tf)]);
    }
}
