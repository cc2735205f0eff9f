"""Re-write a ROS 2 bag's messages with MCAP writers other than haptimap's, in every layout they
offer, for tests/conformance/writers.rs (independent writers, not the project's code).

usage: rewrite_bag.py BAG.mcap OUT_DIR VARIANT...
Reads BAG.mcap with the official Python reader (CRCs checked) and writes each VARIANT into
OUT_DIR: `NAME.mcap` for the official `mcap` writer (chunked or not, zstd/lz4/none, summary
repetition on and off, no indexes, no statistics, no summary at all, CRCs off, a data-section
CRC, an attachment and a metadata record, records of unknown opcode in the data section and in
the summary) and for `mcap-ros2-support` (messages decoded and encoded again); `NAME/` for
`rosbags` bag folders in MCAP storage (messages deserialised and serialised again; no
compression, zstd chunks, zstd messages, the file compressed whole). Each official-writer file
is read back with the official reader, which must find every message.
Prints a JSON manifest: per variant, what the file's end holds for the official reader
(`counts`: a summary with statistics, `no statistics`, `none`; `stream`: a file compressed
whole, read as a stream), its channels ({topic: [schema name, messages]}) and its records of
unknown opcode.
"""
import json, os, struct, sys, zlib
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, IndexType, Writer

src, out, wanted = sys.argv[1], sys.argv[2], set(sys.argv[3:])
schemas, channels, msgs = {}, {}, []
for r in StreamReader(src, validate_crcs=True).records:
    if isinstance(r, Schema):
        schemas[r.id] = r
    elif isinstance(r, Channel):
        channels[r.id] = r
    elif isinstance(r, Message):
        msgs.append(r)
counts = {}
for m in msgs:
    counts[channels[m.channel_id].topic] = counts.get(channels[m.channel_id].topic, 0) + 1
expected = {c.topic: [schemas[c.schema_id].name, counts[c.topic]] for c in channels.values()}
manifest = {}

def summary_of(path):
    """What the official reader finds at the end of the file: none, or whether it has statistics."""
    with open(path, "rb") as f:
        s = make_reader(f).get_summary()
    if s is None:
        return "none"
    return "counts" if s.statistics is not None else "no statistics"

def check(path):
    """The official reader reads the file back, CRCs checked: every message, in order."""
    got = [r for r in StreamReader(path, validate_crcs=True).records if isinstance(r, Message)]
    assert [(m.log_time, m.data) for m in got] == [(m.log_time, m.data) for m in msgs], path

def official(name, unknown=(), summary_unknown=None, attach=False, **kw):
    """The official writer, schemas and channels registered at their first message."""
    if name not in wanted:
        return
    path = os.path.join(out, name + ".mcap")
    with open(path, "wb") as f:
        w = Writer(f, **kw)
        w.start(profile="ros2")
        if attach:
            w.add_attachment(0, 0, "calibration.txt", "text/plain", b"roller 0.02 m\n" * 1000)
        sid, cid = {}, {}
        for k, m in enumerate(msgs):
            c = channels[m.channel_id]
            if c.id not in cid:
                s = schemas[c.schema_id]
                if s.id not in sid:
                    sid[s.id] = w.register_schema(s.name, s.encoding, s.data)
                cid[c.id] = w.register_channel(c.topic, c.message_encoding, sid[s.id], c.metadata)
            w.add_message(cid[c.id], m.log_time, m.data, m.publish_time, m.sequence)
            for at, opcode, body in unknown:
                if at == k:
                    # Between records of the data section: the writer does not chunk, flushes each
                    # record and takes its offsets from the stream, so they stay right.
                    f.write(struct.pack("<BQ", opcode, len(body)) + body)
        if attach:
            w.add_metadata("operator", {"site": "lab 3", "note": "written by the official writer"})
        w.finish()
    if summary_unknown is not None:
        # A private record at the end of the summary; the footer's summary CRC made again.
        b = open(path, "rb").read()
        footer = len(b) - 8 - 29
        opcode, _, start, offsets, crc = struct.unpack("<BQQQI", b[footer:footer + 29])
        assert crc != 0 and start != 0
        rec = struct.pack("<BQ", summary_unknown, 5) + b"quiet"
        fields = struct.pack("<BQQQ", opcode, 20, start, offsets)
        crc = zlib.crc32(fields, zlib.crc32(b[start:footer] + rec))
        open(path, "wb").write(b[:footer] + rec + fields + struct.pack("<I", crc) + b[-8:])
    check(path)
    manifest[name] = {"summary": summary_of(path), "channels": expected,
                      "unknown": len(unknown) + (summary_unknown is not None)}

def all_off(**kw):
    return dict(repeat_channels=False, repeat_schemas=False, use_statistics=False,
                index_types=IndexType.NONE, use_summary_offsets=False, **kw)

official("chunked_zstd")
official("chunked_lz4", compression=CompressionType.LZ4)
official("chunked_none", compression=CompressionType.NONE)
official("chunked_small_chunks", chunk_size=4096, compression=CompressionType.LZ4)
official("chunked_channels_not_schemas", repeat_schemas=False)
official("chunked_neither_repeated", repeat_schemas=False, repeat_channels=False)
official("chunked_no_indexes", index_types=IndexType.NONE, repeat_schemas=False)
official("chunked_no_statistics", use_statistics=False, repeat_schemas=False)
official("chunked_no_crcs", enable_crcs=False, chunk_size=65536)
official("chunked_data_crc", enable_data_crcs=True)
official("chunked_attachment_metadata", attach=True, compression=CompressionType.LZ4)
official("chunked_no_summary", **all_off())
official("unchunked", use_chunking=False)
official("unchunked_channels_not_schemas", use_chunking=False, repeat_schemas=False)
official("unchunked_no_summary_offsets", use_chunking=False, use_summary_offsets=False, repeat_channels=False)
official("unchunked_attachment_metadata", use_chunking=False, attach=True, index_types=IndexType.NONE)
official("unchunked_no_summary", use_chunking=False, **all_off())
n = len(msgs)
official("unknown_opcodes", use_chunking=False, repeat_schemas=False, summary_unknown=0x81,
         unknown=[(0, 0x80, b"private"), (n // 2, 0xFF, b""), (n - 1, 0x42, bytes(300))])

# mcap-ros2-support: its own CDR encoder (each message decoded and encoded again) and layout.
import mcap_ros2.writer
from mcap_ros2.decoder import DecoderFactory
for name, kw in [("mcap_ros2_zstd", {}),
                 ("mcap_ros2_none_small_chunks", dict(compression=CompressionType.NONE, chunk_size=8192))]:
    if name not in wanted:
        continue
    path = os.path.join(out, name + ".mcap")
    with open(path, "wb") as f:
        w = mcap_ros2.writer.Writer(f, **kw)
        reg, decoders = {}, {}
        for m in msgs:
            c = channels[m.channel_id]
            s = schemas[c.schema_id]
            if s.id not in reg:
                reg[s.id] = w.register_msgdef(s.name, s.data.decode())
                decoders[s.id] = DecoderFactory().decoder_for(c.message_encoding, s)
            w.write_message(c.topic, reg[s.id], decoders[s.id](m.data), m.log_time, m.publish_time)
        w.finish()
    manifest[name] = {"summary": summary_of(path), "channels": expected, "unknown": 0}

# rosbags: rosbag2 bag folders in MCAP storage, its own CDR (deserialised and serialised again).
from rosbags.rosbag2 import StoragePlugin, Writer as BagWriter
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import Stores, get_typestore
ts = get_typestore(Stores.ROS2_HUMBLE)
for name, version, mode in [("rosbags_v8", 8, None), ("rosbags_v9_storage_zstd", 9, CompressionMode.STORAGE),
                            ("rosbags_v9_message_zstd", 9, CompressionMode.MESSAGE),
                            ("rosbags_v9_file_zstd", 9, CompressionMode.FILE)]:
    if name not in wanted:
        continue
    b = BagWriter(os.path.join(out, name), version=version, storage_plugin=StoragePlugin.MCAP)
    if mode is not None:
        b.set_compression(mode, CompressionFormat.ZSTD)
    b.open()
    conns = {}
    for m in msgs:
        c = channels[m.channel_id]
        t = schemas[c.schema_id].name
        if c.id not in conns:
            conns[c.id] = b.add_connection(c.topic, t, typestore=ts)
        b.write(conns[c.id], m.log_time, ts.serialize_cdr(ts.deserialize_cdr(m.data, t), t))
    b.close()
    manifest[name] = {"summary": "stream" if mode == CompressionMode.FILE else "counts",
                      "channels": expected, "unknown": 0}
missing = wanted - set(manifest)
assert not missing, f"no such variant: {missing}"
print(json.dumps(manifest))
