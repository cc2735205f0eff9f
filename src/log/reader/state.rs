//! What the reader knows as it goes — the definitions, the channels announced, the summary's
//! second witness, where the data section ends — and the handing on of the records that carry
//! data: a channel announced before its first message, messages, metadata.

use super::defs::{ChannelDef, Defs};
use super::summary::Summary;
use super::witness::ChunkIndex;
use super::{ChannelInfo, Event, ReadOptions, ReadReport, SchemaInfo};
use crate::log::records::Rec;
use std::collections::btree_map::Entry;
use std::collections::BTreeMap;
use std::sync::Arc;

/// The reader's state over one file.
pub(super) struct State {
    /// The schemas and channels defined so far (the summary's first, when it has them).
    pub(super) defs: Defs,
    /// The channels handed on, by id.
    pub(super) announced: BTreeMap<u16, Arc<ChannelInfo>>,
    /// After a skipped chunk, its message indexes tell how many messages were lost.
    pub(super) skipping_indexes: bool,
    /// How to read.
    pub(super) opts: ReadOptions,
    /// The size of the input, when known.
    pub(super) size: Option<u64>,
    /// Whether the input has an intact summary (then it is not cut: a record running past its
    /// end is broken framing).
    pub(super) has_summary: bool,
    /// Where the footer starts, when the input ends in one (and the magic).
    pub(super) footer_at: Option<u64>,
    /// Whether the data section has ended (its Data End record was read): what follows is the
    /// summary, read from the end or not at all, never as data.
    pub(super) data_ended: bool,
    /// The intact summary's records of unknown opcode (counted when it is not read through).
    pub(super) summary_unknown_records: u64,
    /// The intact summary's chunk indexes (empty without one).
    pub(super) index: ChunkIndex,
    /// The zstd context, made at the first zstd chunk and used for every one after it.
    pub(super) zstd: Option<zstd::bulk::Decompressor<'static>>,
}

impl State {
    /// The state at the start of an input of `size` bytes (none: a stream).
    pub(super) fn new(opts: &ReadOptions, size: Option<u64>) -> State {
        State {
            defs: Defs::default(),
            announced: BTreeMap::new(),
            skipping_indexes: false,
            opts: *opts,
            size,
            has_summary: false,
            footer_at: None,
            data_ended: false,
            summary_unknown_records: 0,
            index: ChunkIndex::default(),
            zstd: None,
        }
    }

    /// Takes what the file's intact summary gives.
    pub(super) fn take_summary(&mut self, s: Summary, report: &mut ReadReport) {
        report.has_summary = true;
        report.summary_messages = s.message_count;
        self.has_summary = true;
        self.defs = s.defs;
        self.index = s.index;
        self.summary_unknown_records = s.unknown_records;
    }
}

/// Hands on a record outside or inside a chunk: keeps schemas and channels, hands messages
/// (after their channel) and metadata to `on_event`.
pub(super) fn handle_plain(
    rec: Rec<'_>,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) {
    match rec {
        Rec::Schema { id, name, encoding, data } if id != 0 => {
            st.defs.schema(SchemaInfo { id, name, encoding, data: data.to_vec() }, report)
        }
        Rec::Channel { id, schema_id, topic, message_encoding } => {
            st.defs.channel(id, ChannelDef { topic, message_encoding, schema_id }, report)
        }
        Rec::Message { channel_id: id, log_time, publish_time, data } => {
            let channel = match st.announced.entry(id) {
                Entry::Occupied(e) => e.into_mut(),
                Entry::Vacant(e) => {
                    let Some(def) = st.defs.channels.get(&id) else {
                        report.unknown_channel += 1;
                        if report.unknown_channel == 1 {
                            report.warn(format!("messages on channel {id} which was never declared"));
                        }
                        return;
                    };
                    let info = Arc::new(ChannelInfo {
                        id,
                        topic: def.topic.clone(),
                        message_encoding: def.message_encoding.clone(),
                        schema: st.defs.schemas.get(&def.schema_id).cloned(),
                    });
                    let channel = e.insert(info);
                    on_event(Event::Channel(channel));
                    channel
                }
            };
            report.messages += 1;
            *report.per_channel.entry(id).or_default() += 1;
            on_event(Event::Message { channel, log_time, publish_time, data });
        }
        Rec::Metadata { name, values } => on_event(Event::Metadata { name: &name, values: &values }),
        _ => {}
    }
}
