//! The [`Bus`] over DDS, ROS 2's wire protocol: `ros2-client` on RustDDS, pure Rust, so that
//! haptimap talks to ROS 2 nodes (`ROS_DOMAIN_ID`, default 0) with no ROS installation.
//!
//! Topic `/x` is the DDS topic `rt/x` of type `package::msg::dds_::Name_`, as every ROS 2 RMW
//! names it. QoS as ROS 2's defaults: subscriptions best effort (they match reliable and
//! best-effort publishers), keep last 100; publications reliable, keep last 10; `/tf_static`
//! reliable and transient local both ways, so a late subscriber gets the static transforms.

use super::bus::{Bus, Kind, Msg, TopicInfo, TF_STATIC};
use super::msg::{PoseStamped, TfMessage, WrenchStamped};
use crate::error::{Error, Result};
use ros2_client::dds::rustdds::mio1;
use ros2_client::ros2::QosProfile;
use ros2_client::{
    qos::{Durability, History, WhenFull},
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, Subscription,
};
use std::collections::BTreeMap;

/// A subscription of one of the three types.
enum Sub {
    Wrench(Subscription<WrenchStamped>),
    Pose(Subscription<PoseStamped>),
    Tf(Subscription<TfMessage>),
}

/// A publisher of one of the three types.
enum Pub {
    Wrench(Publisher<WrenchStamped>),
    Pose(Publisher<PoseStamped>),
    Tf(Publisher<TfMessage>),
}

/// A ROS 2 node on a DDS domain.
pub struct DdsBus {
    context: Context,
    node: Node,
    subs: Vec<(String, Sub)>,
    pubs: BTreeMap<String, Pub>,
    /// Wakes [`Bus::wait`] when a subscription has data.
    poll: mio1::Poll,
    events: mio1::Events,
}

fn dds_error(what: &str, e: impl std::fmt::Debug) -> Error {
    Error::Live(format!("DDS: {what}: {e:?}"))
}

/// The domain of `ROS_DOMAIN_ID` (default 0).
///
/// # Errors
/// [`Error::Live`] for a value that is no domain (0 to 232).
pub fn domain_from_env() -> Result<u16> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(s) if s.trim().is_empty() => Ok(0),
        Ok(s) => s
            .trim()
            .parse::<u16>()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| Error::Live(format!("ROS_DOMAIN_ID=`{s}` is not a DDS domain (0 to 232)"))),
    }
}

fn type_name(kind: Kind) -> MessageTypeName {
    let (package, name) = match kind {
        Kind::Wrench => super::msg::types::WRENCH,
        Kind::Pose => super::msg::types::POSE,
        Kind::Tf => super::msg::types::TF,
    };
    MessageTypeName::new(package, name)
}

fn topic_name(topic: &str) -> Result<Name> {
    Name::parse(topic).map_err(|e| Error::Live(format!("`{topic}` is not a ROS 2 topic name: {e:?}")))
}

fn latched(topic: &str) -> bool {
    topic == TF_STATIC
}

fn sub_qos(topic: &str) -> QosProfile {
    let q = QosProfile::subscription_default().history(History::KeepLast { depth: 100 });
    if latched(topic) {
        q.reliability_reliable(WhenFull::DEFAULT).durability(Durability::TransientLocal)
    } else {
        q.reliability_best_effort()
    }
}

fn pub_qos(topic: &str) -> QosProfile {
    let q = QosProfile::publisher_default().reliability_reliable(WhenFull::DEFAULT);
    if latched(topic) {
        q.durability(Durability::TransientLocal).history(History::KeepLast { depth: 1 })
    } else {
        q.history(History::KeepLast { depth: 10 })
    }
}

impl DdsBus {
    /// A node `name` (in namespace `/haptimap`) on `domain`.
    ///
    /// # Errors
    /// [`Error::Live`] when DDS cannot start (no network interface, ports taken).
    pub fn new(domain: u16, name: &str) -> Result<Self> {
        let context = Context::with_options(ContextOptions::new().domain_id(domain))
            .map_err(|e| dds_error("cannot join the domain", e))?;
        let node_name = NodeName::new("/haptimap", name).map_err(|e| dds_error("node name", e))?;
        let node = context
            .new_node(node_name, NodeOptions::new().enable_rosout(false))
            .map_err(|e| dds_error("cannot make the node", e))?;
        let poll = mio1::Poll::new().map_err(|e| dds_error("cannot make a poll", e))?;
        Ok(DdsBus {
            context,
            node,
            subs: Vec::new(),
            pubs: BTreeMap::new(),
            poll,
            events: mio1::Events::with_capacity(64),
        })
    }

    fn topic(
        &mut self,
        topic: &str,
        kind: Kind,
        qos: &QosProfile,
    ) -> Result<ros2_client::dds::rustdds::Topic> {
        self.node
            .create_topic(&topic_name(topic)?, type_name(kind), qos)
            .map_err(|e| dds_error(&format!("topic `{topic}`"), e))
    }
}

impl Bus for DdsBus {
    fn subscribe(&mut self, topic: &str, kind: Kind) -> Result<()> {
        let qos = sub_qos(topic);
        let t = self.topic(topic, kind, &qos)?;
        let err = |e| dds_error(&format!("cannot subscribe `{topic}`"), e);
        let mut sub = match kind {
            Kind::Wrench => Sub::Wrench(self.node.create_subscription(&t, Some(qos)).map_err(err)?),
            Kind::Pose => Sub::Pose(self.node.create_subscription(&t, Some(qos)).map_err(err)?),
            Kind::Tf => Sub::Tf(self.node.create_subscription(&t, Some(qos)).map_err(err)?),
        };
        let token = mio1::Token(self.subs.len());
        let registry = self.poll.registry();
        let r = match &mut sub {
            Sub::Wrench(s) => registry.register(s, token, mio1::Interest::READABLE),
            Sub::Pose(s) => registry.register(s, token, mio1::Interest::READABLE),
            Sub::Tf(s) => registry.register(s, token, mio1::Interest::READABLE),
        };
        r.map_err(|e| dds_error(&format!("cannot wait on `{topic}`"), e))?;
        self.subs.push((topic.to_string(), sub));
        Ok(())
    }

    fn advertise(&mut self, topic: &str, kind: Kind) -> Result<()> {
        let qos = pub_qos(topic);
        let t = self.topic(topic, kind, &qos)?;
        let err = |e| dds_error(&format!("cannot publish on `{topic}`"), e);
        let p = match kind {
            Kind::Wrench => Pub::Wrench(self.node.create_publisher(&t, Some(qos)).map_err(err)?),
            Kind::Pose => Pub::Pose(self.node.create_publisher(&t, Some(qos)).map_err(err)?),
            Kind::Tf => Pub::Tf(self.node.create_publisher(&t, Some(qos)).map_err(err)?),
        };
        self.pubs.insert(topic.to_string(), p);
        Ok(())
    }

    fn publish(&mut self, topic: &str, msg: &Msg) -> Result<()> {
        let what = || format!("publishing on `{topic}`");
        match (self.pubs.get(topic), msg) {
            (Some(Pub::Wrench(p)), Msg::Wrench(m)) => p.publish(m.clone()).map_err(|e| dds_error(&what(), e)),
            (Some(Pub::Pose(p)), Msg::Pose(m)) => p.publish(m.clone()).map_err(|e| dds_error(&what(), e)),
            (Some(Pub::Tf(p)), Msg::Tf(m)) => p.publish(m.clone()).map_err(|e| dds_error(&what(), e)),
            _ => Err(Error::Live(format!("topic `{topic}` is not advertised as {}", msg.kind().ros_name()))),
        }
    }

    fn take(&mut self, out: &mut Vec<(String, Msg)>) -> Result<()> {
        for (topic, sub) in &self.subs {
            // A message that does not decode is the sender's; it is skipped, as a subscriber
            // of any RMW skips it.
            for _ in 0..10_000 {
                let got = match sub {
                    Sub::Wrench(s) => s.take().map(|m| m.map(|(m, _)| Msg::Wrench(m))),
                    Sub::Pose(s) => s.take().map(|m| m.map(|(m, _)| Msg::Pose(m))),
                    Sub::Tf(s) => s.take().map(|m| m.map(|(m, _)| Msg::Tf(m))),
                };
                match got {
                    Ok(Some(m)) => out.push((topic.clone(), m)),
                    Ok(None) => break,
                    Err(_) => {}
                }
            }
        }
        Ok(())
    }

    fn wait(&mut self, timeout_ns: i64) -> Result<bool> {
        let timeout = std::time::Duration::from_nanos(timeout_ns.max(0) as u64);
        match self.poll.poll(&mut self.events, Some(timeout)) {
            Ok(()) => Ok(true),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Ok(true),
            Err(e) => Err(dds_error("waiting for messages", e)),
        }
    }

    fn graph(&self) -> Vec<TopicInfo> {
        let mut seen: BTreeMap<String, TopicInfo> = BTreeMap::new();
        for t in self.context.discovered_topics() {
            let dds = t.name.to_string();
            let Some(name) = dds.strip_prefix("rt") else { continue };
            // This node's own topics, and ROS 2's housekeeping, say nothing of the robot.
            let own = self.subs.iter().any(|(t, _)| t == name) || self.pubs.contains_key(name);
            if own || name == "/parameter_events" || name == "/rosout" {
                continue;
            }
            seen.entry(name.to_string()).or_insert(TopicInfo {
                name: name.to_string(),
                type_name: t.type_name.to_string(),
                publishers: 0,
            });
        }
        seen.into_values().collect()
    }
}
