//! MCAP records parsed from their bytes with every length checked against the bytes there: a
//! string, a byte array or a map that claims more than its record holds is an error, never an
//! allocation. (The `mcap` crate's parser allocates what a length field says first; a 4 MiB
//! metadata record claiming a 4 GiB string made it reserve 4 GiB.)
//!
//! Only the records and fields the reader needs are parsed: header, schema, channel, message,
//! chunk, metadata, and of the summary the chunk indexes' offsets, lengths and message-index
//! extent, and the statistics' count. [`split`] frames a buffer of records (a chunk's, a
//! summary's).

use std::collections::BTreeMap;

/// MCAP opcodes.
pub mod op {
    /// Header.
    pub const HEADER: u8 = 0x01;
    /// Footer.
    pub const FOOTER: u8 = 0x02;
    /// Schema.
    pub const SCHEMA: u8 = 0x03;
    /// Channel.
    pub const CHANNEL: u8 = 0x04;
    /// Message.
    pub const MESSAGE: u8 = 0x05;
    /// Chunk.
    pub const CHUNK: u8 = 0x06;
    /// Message index.
    pub const MESSAGE_INDEX: u8 = 0x07;
    /// Chunk index.
    pub const CHUNK_INDEX: u8 = 0x08;
    /// Statistics.
    pub const STATISTICS: u8 = 0x0B;
    /// Metadata.
    pub const METADATA: u8 = 0x0C;
    /// Data end: the last opcode the format defines.
    pub const DATA_END: u8 = 0x0F;
}

/// A record, as far as the reader needs it.
#[derive(Debug, PartialEq)]
pub enum Rec<'a> {
    /// The file's header.
    Header {
        /// Profile, e.g. `ros2`.
        profile: String,
        /// The writing library.
        library: String,
    },
    /// A schema.
    Schema {
        /// Id (0: none).
        id: u16,
        /// Name.
        name: String,
        /// Encoding.
        encoding: String,
        /// The schema's bytes.
        data: &'a [u8],
    },
    /// A channel.
    Channel {
        /// Id.
        id: u16,
        /// Its schema's id.
        schema_id: u16,
        /// Topic.
        topic: String,
        /// Message encoding.
        message_encoding: String,
    },
    /// A message.
    Message {
        /// Its channel.
        channel_id: u16,
        /// Log time \[ns\].
        log_time: u64,
        /// Publish time \[ns\].
        publish_time: u64,
        /// The encoded message.
        data: &'a [u8],
    },
    /// A chunk.
    Chunk {
        /// Declared size of its records, uncompressed.
        uncompressed_size: u64,
        /// CRC of its records, uncompressed (0: none).
        uncompressed_crc: u32,
        /// Compression (`""`, `zstd`, `lz4`).
        compression: String,
        /// Its compressed records.
        records: &'a [u8],
    },
    /// A metadata record.
    Metadata {
        /// Name.
        name: String,
        /// Key–value pairs.
        values: BTreeMap<String, String>,
    },
    /// A chunk index: where its chunk is, and how long the message indexes after it are.
    ChunkIndex {
        /// Offset of the chunk record in the file.
        chunk_start_offset: u64,
        /// Length of the chunk record, opcode and length field included \[bytes\].
        chunk_length: u64,
        /// The channels that have a message index after the chunk.
        message_index_channels: u64,
        /// Length of the message index records after the chunk, their opcodes and length
        /// fields included \[bytes\].
        message_index_length: u64,
    },
    /// The summary's statistics.
    Statistics {
        /// Messages in the file.
        message_count: u64,
    },
    /// Any other record (not needed).
    Other,
}

/// A cursor over a record's bytes.
struct P<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> P<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.b.len()).ok_or_else(|| {
            format!("{what}: {n} bytes claimed at byte {} of a {}-byte record", self.at, self.b.len())
        })?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u16(&mut self, what: &str) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.take(2, what)?.try_into().expect("2 bytes")))
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().expect("4 bytes")))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    fn bytes(&mut self, what: &str) -> Result<&'a [u8], String> {
        let n = self.u32(what)? as usize;
        self.take(n, what)
    }
    fn string(&mut self, what: &str) -> Result<String, String> {
        let b = self.bytes(what)?;
        String::from_utf8(b.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
    }
    fn string_map(&mut self, what: &str) -> Result<BTreeMap<String, String>, String> {
        let n = self.u32(what)? as usize;
        let mut inner = P { b: self.take(n, what)?, at: 0 };
        let mut m = BTreeMap::new();
        while inner.at < inner.b.len() {
            let k = inner.string(what)?;
            let v = inner.string(what)?;
            m.insert(k, v);
        }
        Ok(m)
    }
    fn rest(&mut self) -> &'a [u8] {
        let s = &self.b[self.at..];
        self.at = self.b.len();
        s
    }
}

/// Parses the body of a record of `opcode`.
///
/// # Errors
/// What does not fit: the field and the sizes.
pub fn parse(opcode: u8, body: &[u8]) -> Result<Rec<'_>, String> {
    let mut p = P { b: body, at: 0 };
    Ok(match opcode {
        op::HEADER => {
            Rec::Header { profile: p.string("header profile")?, library: p.string("header library")? }
        }
        op::SCHEMA => Rec::Schema {
            id: p.u16("schema id")?,
            name: p.string("schema name")?,
            encoding: p.string("schema encoding")?,
            data: p.bytes("schema data")?,
        },
        op::CHANNEL => {
            let id = p.u16("channel id")?;
            let schema_id = p.u16("channel schema id")?;
            let topic = p.string("channel topic")?;
            let message_encoding = p.string("channel message encoding")?;
            p.string_map("channel metadata")?;
            Rec::Channel { id, schema_id, topic, message_encoding }
        }
        op::MESSAGE => {
            let channel_id = p.u16("message channel id")?;
            p.u32("message sequence")?;
            Rec::Message {
                channel_id,
                log_time: p.u64("message log time")?,
                publish_time: p.u64("message publish time")?,
                data: p.rest(),
            }
        }
        op::CHUNK => {
            p.u64("chunk start time")?;
            p.u64("chunk end time")?;
            let uncompressed_size = p.u64("chunk uncompressed size")?;
            let uncompressed_crc = p.u32("chunk CRC")?;
            let compression = p.string("chunk compression")?;
            let n = p.u64("chunk records length")?;
            let records = p.take(usize::try_from(n).unwrap_or(usize::MAX), "chunk records")?;
            Rec::Chunk { uncompressed_size, uncompressed_crc, compression, records }
        }
        op::METADATA => Rec::Metadata { name: p.string("metadata name")?, values: p.string_map("metadata")? },
        op::CHUNK_INDEX => {
            p.u64("chunk index start time")?;
            p.u64("chunk index end time")?;
            let chunk_start_offset = p.u64("chunk index offset")?;
            let chunk_length = p.u64("chunk index length")?;
            // A map of channel id (u16) to offset (u64): 10 bytes an entry.
            let offsets = p.bytes("chunk index message index offsets")?;
            if offsets.len() % 10 != 0 {
                return Err(format!(
                    "chunk index message index offsets: {} bytes, not 10 an entry",
                    offsets.len()
                ));
            }
            Rec::ChunkIndex {
                chunk_start_offset,
                chunk_length,
                message_index_channels: offsets.len() as u64 / 10,
                message_index_length: p.u64("chunk index message index length")?,
            }
        }
        op::STATISTICS => Rec::Statistics { message_count: p.u64("statistics message count")? },
        _ => Rec::Other,
    })
}

/// Whether `opcode` is one the format defines (0x01–0x0F); the others are private or newer
/// records, skipped.
pub fn is_known(opcode: u8) -> bool {
    (op::HEADER..=op::DATA_END).contains(&opcode)
}

/// Splits a buffer of records into (opcode, body), stopping at the first incomplete one.
pub fn split(buf: &[u8]) -> impl Iterator<Item = (u8, &[u8])> {
    let mut at = 0usize;
    std::iter::from_fn(move || {
        let head = buf.get(at..at + 9)?;
        let len = u64::from_le_bytes(head[1..9].try_into().ok()?);
        let end = (at as u64 + 9).checked_add(len)?;
        let body = buf.get(at + 9..usize::try_from(end).ok()?)?;
        let opcode = head[0];
        at = end as usize;
        Some((opcode, body))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_mcap_crate_on_good_records_and_refuses_lying_lengths() {
        // A metadata record: name "m", {"k": "v"}.
        let mut b = Vec::new();
        b.extend_from_slice(&1u32.to_le_bytes());
        b.push(b'm');
        let mut map = Vec::new();
        for s in ["k", "v"] {
            map.extend_from_slice(&(s.len() as u32).to_le_bytes());
            map.extend_from_slice(s.as_bytes());
        }
        b.extend_from_slice(&(map.len() as u32).to_le_bytes());
        b.extend_from_slice(&map);
        let ours = parse(op::METADATA, &b).unwrap();
        let Ok(mcap::records::Record::Metadata(theirs)) = mcap::parse_record(op::METADATA, &b) else {
            panic!()
        };
        assert_eq!(ours, Rec::Metadata { name: theirs.name, values: theirs.metadata });
        // The name claiming 4 GiB: an error naming the field, nothing reserved.
        let mut lie = b.clone();
        lie[..4].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = parse(op::METADATA, &lie).unwrap_err();
        assert!(e.contains("metadata name") && e.contains("4294967295 bytes"), "{e}");
        // A map claiming more than is there.
        let mut lie = b.clone();
        lie[5..9].copy_from_slice(&1000u32.to_le_bytes());
        assert!(parse(op::METADATA, &lie).is_err());
    }

    #[test]
    fn chunk_indexes_agree_with_the_mcap_crate() {
        let mut buf = std::io::Cursor::new(Vec::new());
        {
            let mut w = mcap::WriteOptions::new().chunk_size(Some(300)).create(&mut buf).unwrap();
            let s = w.add_schema("t", "jsonschema", b"{}").unwrap();
            let a = w.add_channel(s, "/a", "json", &BTreeMap::new()).unwrap();
            let b = w.add_channel(s, "/b", "json", &BTreeMap::new()).unwrap();
            for k in 0..40u32 {
                let h = mcap::records::MessageHeader {
                    channel_id: if k % 4 == 0 { b } else { a },
                    sequence: k,
                    log_time: k.into(),
                    publish_time: k.into(),
                };
                w.write_to_known_channel(&h, b"{\"x\": 12345678}").unwrap();
            }
            w.finish().unwrap();
        }
        let b = buf.into_inner();
        let theirs = mcap::Summary::read(&b).unwrap().unwrap().chunk_indexes;
        let footer = b.len() - 8 - 29;
        let start = u64::from_le_bytes(b[footer + 9..footer + 17].try_into().unwrap()) as usize;
        let ours: Vec<Rec<'_>> = split(&b[start..footer])
            .filter(|(opcode, _)| *opcode == op::CHUNK_INDEX)
            .map(|(opcode, body)| parse(opcode, body).unwrap())
            .collect();
        assert!(theirs.len() > 3, "{} chunks", theirs.len());
        let want: Vec<Rec<'_>> = theirs
            .iter()
            .map(|c| Rec::ChunkIndex {
                chunk_start_offset: c.chunk_start_offset,
                chunk_length: c.chunk_length,
                message_index_channels: c.message_index_offsets.len() as u64,
                message_index_length: c.message_index_length,
            })
            .collect();
        assert_eq!(ours, want);
    }
}
