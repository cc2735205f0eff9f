"""A robot served over DDS by an independent DDS implementation (Eclipse Cyclone DDS's Python
binding) and an independent physics: a point mass carrying a roller (radius 0.02 m, 0.10 m below
the sensor) over a table with one box on it, behind a force controller that applies the target
wrench it reads. It publishes the wrench (geometry_msgs/msg/WrenchStamped on rt/ft_sensor_wrench,
frame ft_sensor) and the TF tree (world -> base_link static, base_link -> tool0 on /tf, tool0 ->
ft_sensor static), all with ROS 2's type names, and reads rt/target_wrench.

    ros2_peer.py --rate HZ --seconds S --fault none|sensor-stop|nan|brakes --report FILE

The report (JSON): the box, its true corners, what was received (counts, the frame and type of
the targets, the largest target force) and what was injected.
"""

import argparse
import json
import math
import time
from dataclasses import dataclass, field

from cyclonedds.domain import DomainParticipant
from cyclonedds.core import Qos, Policy
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, uint32, sequence
from cyclonedds.util import duration


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
    force: Vector3 = field(default_factory=Vector3)
    torque: Vector3 = field(default_factory=Vector3)


@dataclass
class WrenchStamped(IdlStruct, typename="geometry_msgs::msg::dds_::WrenchStamped_"):
    header: Header = field(default_factory=Header)
    wrench: Wrench = field(default_factory=Wrench)


@dataclass
class Transform(IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@dataclass
class TransformStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


@dataclass
class TFMessage(IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
    transforms: sequence[TransformStamped] = field(default_factory=list)


# The world: a table at z = 0 and a box from x = X0 to X1, H high.
X0, X1, H = 0.10, 0.25, 0.05
RADIUS, LEVER = 0.02, 0.10
MASS, RESIDUAL_DAMPING = 2.5, 10.0
K_SURFACE, C_SURFACE = 1.0e5, 300.0
OUTLINE = [(-1.0, 0.0), (X0, 0.0), (X0, H), (X1, H), (X1, 0.0), (2.0, 0.0)]


def closest_on_outline(px, pz):
    """The closest point of the table-and-box outline to (px, pz), and whether (px, pz) is above it."""
    best = None
    for (ax, az), (bx, bz) in zip(OUTLINE, OUTLINE[1:]):
        dx, dz = bx - ax, bz - az
        u = max(0.0, min(1.0, ((px - ax) * dx + (pz - az) * dz) / (dx * dx + dz * dz)))
        cx, cz = ax + u * dx, az + u * dz
        d = math.hypot(px - cx, pz - cz)
        if best is None or d < best[0]:
            best = (d, cx, cz)
    inside = (pz < 0.0) or (X0 < px < X1 and pz < H)
    return best, not inside


def contact_force(cx, cz, vx, vz):
    """The force of the surface on the roller whose axis is at (cx, cz), and the contact point."""
    (d, qx, qz), above = closest_on_outline(cx, cz)
    signed = d if above else -d
    depth = RADIUS - signed
    if depth <= 0.0:
        return 0.0, 0.0, None
    nx, nz = ((cx - qx) / d, (cz - qz) / d) if d > 1e-12 else (0.0, 1.0)
    if not above:
        nx, nz = -nx, -nz
    vn = vx * nx + vz * nz
    f = K_SURFACE * depth - C_SURFACE * vn
    f = max(f, 0.0)
    return f * nx, f * nz, (cx - nx * RADIUS, cz - nz * RADIUS)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rate", type=float, default=250.0)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--fault", default="none", choices=["none", "sensor-stop", "nan", "brakes"])
    ap.add_argument("--fault-at", type=float, default=8.0)
    ap.add_argument("--report", required=True)
    a = ap.parse_args()

    dp = DomainParticipant(0)
    sensor_qos = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.History.KeepLast(10))
    latched = Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(1),
    )
    reader_qos = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(100))
    w_wrench = DataWriter(dp, Topic(dp, "rt/ft_sensor_wrench", WrenchStamped), qos=sensor_qos)
    w_tf = DataWriter(dp, Topic(dp, "rt/tf", TFMessage), qos=sensor_qos)
    w_static = DataWriter(dp, Topic(dp, "rt/tf_static", TFMessage), qos=latched)
    r_target = DataReader(dp, Topic(dp, "rt/target_wrench", WrenchStamped), qos=reader_qos)

    def stamp(t):
        return Time(sec=int(t), nanosec=int((t - int(t)) * 1e9))

    w_static.write(TFMessage(transforms=[
        TransformStamped(header=Header(frame_id="world"), child_frame_id="base_link"),
        TransformStamped(header=Header(frame_id="tool0"), child_frame_id="ft_sensor"),
    ]))

    # The sensor origin starts 30 mm above the table's contact height, left of the box.
    sx, sz, vx, vz = 0.0, RADIUS + LEVER + 0.03, 0.0, 0.0
    target = (0.0, 0.0, 0.0)
    report = {"box": [X0, X1, H], "radius": RADIUS, "lever": LEVER, "fault": a.fault,
              "targets": 0, "target_frames": [], "max_target_force": 0.0, "non_finite_targets": 0,
              "target_y_or_torque_max": 0.0, "published_wrenches": 0,
              "corners": [["concave", X0, 0.0, 90.0], ["convex", X0, H, 90.0],
                          ["convex", X1, H, 90.0], ["concave", X1, 0.0, 90.0]]}
    period = 1.0 / a.rate
    substeps = max(1, int(round(4000.0 / a.rate)))
    h = period / substeps
    start = time.monotonic()
    next_t = start
    braked = None
    while True:
        now = time.monotonic()
        t = now - start
        if t > a.seconds:
            break
        for s in r_target.take(N=100):
            if not isinstance(s, WrenchStamped):
                continue
            f = s.wrench.force
            vals = [f.x, f.y, f.z, s.wrench.torque.x, s.wrench.torque.y, s.wrench.torque.z]
            report["targets"] += 1
            if s.header.frame_id not in report["target_frames"]:
                report["target_frames"].append(s.header.frame_id)
            if not all(math.isfinite(v) for v in vals):
                report["non_finite_targets"] += 1
                continue
            target = (f.x, f.z, f.y)
            report["max_target_force"] = max(report["max_target_force"], math.hypot(f.x, f.z))
        fx = fz = 0.0
        point = None
        for _ in range(substeps):
            cx, cz = sx, sz - LEVER
            fx, fz, point = contact_force(cx, cz, vx, vz)
            if a.fault == "brakes" and t > a.fault_at:
                braked = braked or (sx, sz)
                sx, sz, vx, vz = braked[0], braked[1], 0.0, 0.0
                continue
            ax = (target[0] + fx - RESIDUAL_DAMPING * vx) / MASS
            az = (target[1] + fz - RESIDUAL_DAMPING * vz) / MASS
            vx += ax * h
            vz += az * h
            sx += vx * h
            sz += vz * h
        wall = time.time()
        w_tf.write(TFMessage(transforms=[TransformStamped(
            header=Header(stamp=stamp(wall), frame_id="base_link"), child_frame_id="tool0",
            transform=Transform(translation=Vector3(x=sx, y=0.0, z=sz)))]))
        # The wrench of the surface on the tool at the sensor origin, in the sensor frame (the
        # world's orientation): the force and its moment about the origin.
        tau_y = 0.0
        if point is not None:
            rx, rz = point[0] - sx, point[1] - sz
            tau_y = rz * fx - rx * fz
        w = WrenchStamped(header=Header(stamp=stamp(wall), frame_id="ft_sensor"),
                          wrench=Wrench(force=Vector3(x=fx, y=0.0, z=fz), torque=Vector3(x=0.0, y=tau_y, z=0.0)))
        silent = a.fault == "sensor-stop" and t > a.fault_at
        if a.fault == "nan" and a.fault_at < t < a.fault_at + 0.05:
            w.wrench.force.z = float("nan")
            report["nan_sent"] = report.get("nan_sent", 0) + 1
        if not silent:
            w_wrench.write(w)
            report["published_wrenches"] += 1
        next_t += period
        delay = next_t - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        else:
            next_t = time.monotonic()
    with open(a.report, "w") as f:
        json.dump(report, f)


if __name__ == "__main__":
    main()
