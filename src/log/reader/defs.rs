//! The schemas and channels a file defines, kept by id, from its data section and its summary
//! alike: the first definition of an id stands, and a second one with other contents is damage
//! (counted in [`ReadReport::conflicts`]).

use super::{ReadReport, SchemaInfo};
use std::collections::BTreeMap;
use std::sync::Arc;

/// A channel record before its first message: its schema is looked up when that comes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct ChannelDef {
    /// Topic.
    pub(super) topic: String,
    /// Message encoding.
    pub(super) message_encoding: String,
    /// Its schema's id (0: none).
    pub(super) schema_id: u16,
}

/// The schemas and channels known so far, by id.
#[derive(Clone, Debug, Default)]
pub(super) struct Defs {
    /// Schemas by id.
    pub(super) schemas: BTreeMap<u16, Arc<SchemaInfo>>,
    /// Channels by id.
    pub(super) channels: BTreeMap<u16, ChannelDef>,
}

impl Defs {
    /// Keeps a schema; a second definition of its id with other contents is damage.
    pub(super) fn schema(&mut self, s: SchemaInfo, report: &mut ReadReport) {
        match self.schemas.get(&s.id) {
            None => {
                self.schemas.insert(s.id, Arc::new(s));
            }
            Some(old) if **old == s => {}
            Some(old) => {
                report.conflicts += 1;
                let msg = format!(
                    "schema {} is defined twice with different contents (`{}`, then `{}`): the first is used",
                    s.id, old.name, s.name
                );
                report.warn(msg);
            }
        }
    }

    /// Keeps a channel; a second definition of its id with other contents is damage.
    pub(super) fn channel(&mut self, id: u16, c: ChannelDef, report: &mut ReadReport) {
        match self.channels.get(&id) {
            None => {
                self.channels.insert(id, c);
            }
            Some(old) if *old == c => {}
            Some(old) => {
                report.conflicts += 1;
                let msg = format!(
                    "channel {id} is defined twice with different contents (`{}`, then `{}`): the first is used",
                    old.topic, c.topic
                );
                report.warn(msg);
            }
        }
    }
}
