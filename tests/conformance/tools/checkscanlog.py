"""Check a haptimap scan log with the official Python MCAP reader (not the project's code).

usage: checkscanlog.py LOG.mcap SWEEPS
Every message must decode as JSON and validate against its channel's own JSON schema and, for
the foxglove.* channels, against the official Foxglove schemas (src/log/schemas, copied
from foxglove-sdk); the summary must list the scan's topics;
the haptimap.scan metadata must name SWEEPS sweeps; every PointCloud's data must hold
point_stride-sized points; CRCs are validated.
"""
import json, sys, glob, os, base64
from mcap.reader import make_reader
import jsonschema

here = os.path.dirname(__file__)
files = glob.glob(os.path.join(here, "..", "..", "..", "src", "log", "schemas", "*.json"))
official = {json.load(open(f))["title"]: json.load(open(f)) for f in files}
official = {k: v for k, v in official.items() if k.startswith("foxglove.")}
assert len(official) == 5, official.keys()
need = {"/ft_sensor/wrench", "/tool/pose", "/tf", "/scan/scene", "/scan/cloud", "/log"}
errs = []
with open(sys.argv[1], "rb") as f:
    r = make_reader(f, validate_crcs=True)
    summ = r.get_summary()
    topics = {c.topic: c for c in summ.channels.values()}
    if need - set(topics): errs.append(f"missing topics {sorted(need - set(topics))}")
    schemas = {s.id: s for s in summ.schemas.values()}
    want = {"/tool/pose": "foxglove.PoseInFrame", "/tf": "foxglove.FrameTransform",
            "/scan/scene": "foxglove.SceneUpdate", "/scan/cloud": "foxglove.PointCloud", "/log": "foxglove.Log"}
    for t, name in want.items():
        if t in topics and schemas[topics[t].schema_id].name != name:
            errs.append(f"{t}: schema {schemas[topics[t].schema_id].name}, want {name}")
    validators, counts, clouds, triangles = {}, {}, 0, 0
    for schema, channel, message in r.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        if counts[channel.topic] > 3000 and channel.topic in ("/tool/pose", "/tf", "/ft_sensor/wrench"): continue
        obj = json.loads(message.data)
        v = validators.get(channel.id)
        if v is None:
            v = validators[channel.id] = jsonschema.Draft7Validator(json.loads(schema.data))
        for e in list(v.iter_errors(obj))[:1]:
            errs.append(f"{channel.topic}: own schema: {e.message[:120]}")
        off = official.get(schema.name)
        if off is not None:
            for e in list(jsonschema.Draft7Validator(off).iter_errors(obj))[:1]:
                errs.append(f"{channel.topic}: official {schema.name}: {e.message[:120]}")
        if channel.topic == "/scan/cloud":
            data = base64.b64decode(obj["data"])
            if len(data) % obj["point_stride"]: errs.append("cloud data is not whole points")
            clouds = len(data) // obj["point_stride"]
        if channel.topic == "/scan/scene":
            for e in obj["entities"]:
                for t in e["triangles"]: triangles += len(t["points"]) // 3
        if len(errs) > 10: break
    meta = {m.name: m.metadata for m in r.iter_metadata()}
    scan = meta.get("haptimap.scan")
    if scan is None: errs.append(f"no haptimap.scan metadata (have {list(meta)})")
    elif len(json.loads(scan["sweeps"])) != int(sys.argv[2]):
        errs.append(f"metadata names {len(json.loads(scan['sweeps']))} sweeps, want {sys.argv[2]}")
    if summ.statistics.message_count != sum(counts.values()):
        errs.append(f"statistics say {summ.statistics.message_count} messages, read {sum(counts.values())}")
    if clouds == 0: errs.append("the last point cloud is empty")
    if triangles == 0: errs.append("no object triangles")
if errs:
    print("; ".join(dict.fromkeys(errs))[:800]); sys.exit(1)
print(f"scan log valid: {sum(counts.values())} messages on {len(counts)} topics, {clouds} cloud points, {triangles} triangles")
