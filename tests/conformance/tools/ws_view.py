"""An independent client of the Foxglove WebSocket protocol (foxglove.websocket.v1, as
published: https://github.com/foxglove/ws-protocol), speaking it with Python's `websockets`:
connects to a haptimap view, reads serverInfo and the channel advertisements, subscribes to
every channel, decodes the binary message frames, and checks each JSON message against its
channel's advertised JSON Schema and, where the schema's name is a foxglove one, against the
official Foxglove JSON Schema of that name (tools/foxglove/, copied from foxglove-sdk's
schemas/jsonschema at ca8a1ced73b2737d03e2e3f282b57359a1a4cb72, not from haptimap).

    ws_view.py URL --mode read|late|stall|garbage|leave --report FILE [--seconds S]

- read: connect at once (retrying until the server is up), read until the server closes;
- late: connect after --delay seconds;
- stall: connect, subscribe, then read nothing for --seconds, then read what is left;
- garbage: connect, send text and binary garbage, disconnect;
- leave: connect, subscribe, read for --seconds, then disconnect in the middle of the run.

The report (JSON): the advertised channels, messages per topic, the invalid ones, the corners of
the last /map/full message (kind, x, z), the SHA-256 of the last /scan/cloud message and the
last `edges` entity of /scan/scene (as JSON text), whether serverInfo came first.
"""

import argparse
import asyncio
import glob
import hashlib
import json
import os
import struct
import time

import jsonschema
import websockets

SUBPROTOCOL = "foxglove.websocket.v1"

HERE = os.path.dirname(os.path.abspath(__file__))
OFFICIAL = {}
for f in glob.glob(os.path.join(HERE, "foxglove", "*.json")):
    with open(f) as fh:
        d = json.load(fh)
    OFFICIAL[d["title"]] = jsonschema.Draft7Validator(d)
assert {"foxglove.FrameTransform", "foxglove.PoseInFrame", "foxglove.SceneUpdate", "foxglove.Log",
        "foxglove.PointCloud"} <= set(OFFICIAL), OFFICIAL.keys()


async def connect(url, until):
    while True:
        try:
            return await websockets.connect(url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=2)
        except (OSError, websockets.exceptions.InvalidHandshake, asyncio.TimeoutError):
            if time.monotonic() > until:
                raise
            await asyncio.sleep(0.05)


def corners_of(update):
    for e in update.get("entities", []):
        if e.get("id") == "corners":
            kinds = [t["text"].split()[0] for t in e.get("texts", [])]
            at = [(c["pose"]["position"]["x"], c["pose"]["position"]["z"]) for c in e.get("cubes", []) + e.get("spheres", [])]
            return [[k, x, z] for k, (x, z) in zip(kinds, at)]
    return None


async def run(a):
    report = {"server_info_first": False, "channels": {}, "counts": {}, "invalid": [], "last_corners": None,
              "first_message_s": None, "closed": None, "official_checked": 0, "last_cloud_sha256": None,
              "last_edges": None, "arrow_labels": [], "last_log": None}
    ws = await connect(a.url, time.monotonic() + 15)
    if a.mode == "garbage":
        await ws.send("{ this is not json")
        await ws.send(b"\xff\x00garbage")
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": "x", "channelId": None}]}))
        await ws.close()
        report["closed"] = "by us"
        return report
    validators, subs = {}, {}
    start = time.monotonic()
    stalled = False
    try:
        while True:
            if a.mode == "stall" and subs and not stalled:
                stalled = True
                await asyncio.sleep(a.seconds)
            if a.mode == "leave" and subs and time.monotonic() - start > a.seconds:
                await ws.close()
                report["closed"] = "by us"
                return report
            msg = await asyncio.wait_for(ws.recv(), timeout=30)
            if isinstance(msg, str):
                m = json.loads(msg)
                if m.get("op") == "serverInfo" and not report["channels"]:
                    report["server_info_first"] = True
                if m.get("op") == "advertise":
                    new = []
                    for c in m["channels"]:
                        report["channels"][c["topic"]] = {"schemaName": c["schemaName"], "encoding": c["encoding"],
                                                         "schemaEncoding": c.get("schemaEncoding")}
                        if c["encoding"] == "json":
                            validators[c["id"]] = (c["topic"], jsonschema.Draft202012Validator(json.loads(c["schema"])),
                                                   OFFICIAL.get(c["schemaName"]) if c["schemaName"].startswith("foxglove.") else None)
                        sid = len(subs) + 1
                        subs[sid] = c["id"]
                        new.append({"id": sid, "channelId": c["id"]})
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
                continue
            # Binary: opcode 1 = message data: u32 subscription id, u64 log time, payload.
            if msg[0] != 1:
                continue
            sid, _t = struct.unpack_from("<IQ", msg, 1)
            payload = msg[13:]
            chan = subs.get(sid)
            if chan not in validators:
                continue
            topic, v, official = validators[chan]
            if report["first_message_s"] is None:
                report["first_message_s"] = time.monotonic() - start
            report["counts"][topic] = report["counts"].get(topic, 0) + 1
            data = json.loads(payload)
            errors = [e.message for e in v.iter_errors(data)]
            if official is not None:
                report["official_checked"] += 1
                errors += ["official: " + e.message for e in official.iter_errors(data)]
            if errors:
                report["invalid"].append({"topic": topic, "errors": errors[:3]})
            if topic == "/log":
                report["last_log"] = data.get("message")
            if topic == "/scan/cloud":
                report["last_cloud_sha256"] = hashlib.sha256(payload).hexdigest()
            if topic in ("/scan/scene", "/map/scene"):
                for e in data.get("entities", []):
                    if e.get("id") == "edges":
                        report["last_edges"] = json.dumps(e, sort_keys=True)
                    if e.get("id") == "roller" and len(report["arrow_labels"]) < 50:
                        report["arrow_labels"] += [t["text"] for t in e.get("texts", [])]
            if topic == "/map/full":
                c = corners_of(data)
                if c is not None:
                    report["last_corners"] = c
    except websockets.exceptions.ConnectionClosed:
        report["closed"] = "by the server"
    except asyncio.TimeoutError:
        report["closed"] = "timeout"
    return report


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("url")
    ap.add_argument("--mode", default="read", choices=["read", "late", "stall", "garbage", "leave"])
    ap.add_argument("--delay", type=float, default=0.0)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--report", required=True)
    a = ap.parse_args()
    if a.delay:
        time.sleep(a.delay)
    report = asyncio.run(run(a))
    with open(a.report, "w") as f:
        json.dump(report, f)


if __name__ == "__main__":
    main()
