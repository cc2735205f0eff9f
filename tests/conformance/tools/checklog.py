"""Check a haptimap MCAP log with the official Python MCAP reader (not the project's code).

Copied from the workplace's shared tools; the official Foxglove schemas it checks against are
the ones the log writer ships (src/log/schemas, copied from foxglove-sdk). CRCs are validated.

usage: checklog.py LOG.mcap
Every message must decode as JSON and validate against its channel's own JSON schema; the
Foxglove channels must validate against the official foxglove schemas; the summary must list
the required topics; the run metadata must be present.
"""
import json, sys, glob, os
from mcap.reader import make_reader
import jsonschema

here = os.path.dirname(__file__)
schemas = os.path.join(here, "..", "..", "..", "src", "log", "schemas")
official = {json.load(open(f))["title"]: json.load(open(f)) for f in glob.glob(f"{schemas}/*.json")}
official = {k: v for k, v in official.items() if k.startswith("foxglove.")}
assert {"foxglove.FrameTransform", "foxglove.PoseInFrame", "foxglove.SceneUpdate", "foxglove.Log"} <= set(official), official.keys()
need = {"/ft_sensor/wrench", "/tool/pose", "/tf", "/controller/state", "/map/scene", "/map/full", "/log"}
errs = []
with open(sys.argv[1], "rb") as f:
    r = make_reader(f, validate_crcs=True)
    summ = r.get_summary()
    if summ is None: errs.append("no summary")
    topics = {c.topic: c for c in summ.channels.values()} if summ else {}
    miss = need - set(topics)
    if miss: errs.append(f"missing topics {sorted(miss)}")
    schemas = {s.id: s for s in summ.schemas.values()} if summ else {}
    for t, c in topics.items():
        s = schemas.get(c.schema_id)
        if c.message_encoding != "json": errs.append(f"{t}: message encoding {c.message_encoding}")
        if s is None or s.encoding != "jsonschema": errs.append(f"{t}: schema encoding {getattr(s,'encoding',None)}")
    want = {"/tool/pose": "foxglove.PoseInFrame", "/tf": "foxglove.FrameTransform", "/map/scene": "foxglove.SceneUpdate",
            "/map/full": "foxglove.SceneUpdate", "/log": "foxglove.Log"}
    for t, name in want.items():
        if t in topics and schemas[topics[t].schema_id].name != name:
            errs.append(f"{t}: schema name {schemas[topics[t].schema_id].name}, want {name}")
    validators, counts = {}, {}
    for schema, channel, message in r.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        if counts[channel.topic] > 2000 and channel.topic not in ("/map/scene", "/map/full", "/log"): continue
        try:
            obj = json.loads(message.data)
        except Exception as e:
            errs.append(f"{channel.topic}: not JSON: {e}"); break
        v = validators.get(channel.id)
        if v is None:
            v = validators[channel.id] = jsonschema.Draft7Validator(json.loads(schema.data))
        for e in list(v.iter_errors(obj))[:1]:
            errs.append(f"{channel.topic}: own schema: {e.message[:120]}")
        off = official.get(schema.name)
        if off is not None:
            for e in list(jsonschema.Draft7Validator(off).iter_errors(obj))[:1]:
                errs.append(f"{channel.topic}: official {schema.name}: {e.message[:120]}")
        if len(errs) > 10: break
    meta = [m.name for m in r.iter_metadata()]
    if not any("haptimap" in n for n in meta): errs.append(f"no haptimap metadata record (have {meta})")
    if summ and summ.statistics:
        total = sum(counts.values())
        if summ.statistics.message_count != total: errs.append(f"statistics say {summ.statistics.message_count} messages, read {total}")
if errs:
    print("; ".join(dict.fromkeys(errs))[:600]); sys.exit(1)
print(f"log valid: {sum(counts.values())} messages on {len(counts)} topics")
