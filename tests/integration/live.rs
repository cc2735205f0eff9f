//! `live` against the served simulator, in process: the live robot on one end of an in-process
//! bus, the simulator served on the other, one lockstep clock. The maps are judged against the
//! scene's truth as explore's are; faults are injected between the two.

use haptimap::control::{ControlParams, Method};
use haptimap::explore::{MapperSink, Quiet};
use haptimap::live::bus::{Bus, Kind, LocalBus, Msg, TopicInfo};
use haptimap::live::lockstep::Lockstep;
use haptimap::live::sim_robot::{ServeParams, SimRobot};
use haptimap::live::{run, CommandMode, LiveParams, LiveRobot, LiveStop, LiveTask, PoseSource};
use haptimap::map::{MapBuilder, MapParams, Source};
use haptimap::math::Vector3;
use haptimap::record::Sink;
use haptimap::robot::{Plane, Tool};
use haptimap::scene::{builtin, Scene};

/// A bus end that passes messages through `fault` on their way in.
struct Faulty<F> {
    inner: LocalBus,
    fault: F,
}

impl<F: FnMut(&str, &mut Msg) -> bool + Send> Bus for Faulty<F> {
    fn subscribe(&mut self, topic: &str, kind: Kind) -> haptimap::Result<()> {
        self.inner.subscribe(topic, kind)
    }
    fn advertise(&mut self, topic: &str, kind: Kind) -> haptimap::Result<()> {
        self.inner.advertise(topic, kind)
    }
    fn publish(&mut self, topic: &str, msg: &Msg) -> haptimap::Result<()> {
        self.inner.publish(topic, msg)
    }
    fn take(&mut self, out: &mut Vec<(String, Msg)>) -> haptimap::Result<()> {
        let mut got = Vec::new();
        self.inner.take(&mut got)?;
        for (t, mut m) in got {
            if (self.fault)(&t, &mut m) {
                out.push((t, m));
            }
        }
        Ok(())
    }
    fn graph(&self) -> Vec<TopicInfo> {
        self.inner.graph()
    }
}

/// What a lockstep run gives back.
struct Ran {
    result: haptimap::Result<haptimap::live::LiveRun>,
    map: haptimap::map::ContourMap,
    scene: Scene,
    refused: haptimap::live::robot::Refused,
}

/// Runs `method` live on `scene` against the served simulator `serve`, with `live` settings,
/// through `fault` on the live end.
fn lockstep<F>(scene: Scene, method: Method, serve: ServeParams, live: LiveParams, fault: F) -> Ran
where
    F: FnMut(&str, &mut Msg) -> bool + Send + 'static,
{
    lockstep_with(scene, method, serve, live, Tool::default(), fault)
}

/// [`lockstep`] with the tool the live end is told of (the served one is the default tool).
fn lockstep_with<F>(
    scene: Scene,
    method: Method,
    serve: ServeParams,
    live: LiveParams,
    told: Tool,
    fault: F,
) -> Ran
where
    F: FnMut(&str, &mut Msg) -> bool + Send + 'static,
{
    let tool = Tool::default();
    let hub = LocalBus::new();
    let sim = SimRobot::new(&scene, &tool, serve, Box::new(hub.endpoint())).unwrap();
    let clock = Lockstep::new(sim).unwrap();
    let bus = Faulty { inner: hub, fault };
    let mut robot = LiveRobot::new(Box::new(bus), Box::new(clock), live, told).unwrap();
    let control = ControlParams { method, ..ControlParams::default() };
    let mut task = LiveTask::new(control, scene.goal_x - scene.start_x);
    task.max_time = 200.0;
    let mut mapper = MapperSink(MapBuilder::new(&tool, Plane::Xz, MapParams::default()));
    let result = {
        let mut sinks: [&mut dyn Sink; 1] = [&mut mapper];
        run::run(&mut robot, &task, &mut sinks, &mut Quiet)
    };
    let map = mapper.0.finish(Source::new("live"));
    Ran { result, map, scene, refused: robot.refused }
}

fn judge(r: &Ran, name: &str) {
    let run = r.result.as_ref().unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(run.abort_reason(), None, "{name}: {:?}", run.outcome);
    let truth = haptimap::eval::Truth::of_scene(&r.scene);
    let m = haptimap::eval::evaluate(&r.map, &truth.points, &truth.corners);
    eprintln!("{name}: {:?} {m:?} tracking {:.2} mm", run.outcome, run.max_tracking_error * 1e3);
    assert_eq!(m.corners_found, m.corners_true, "{name}: {m:?}");
    assert_eq!(m.corners_matched, m.corners_true, "{name}: {m:?}");
    assert_eq!(m.kind_correct, m.corners_true, "{name}: {m:?}");
    assert!(m.position_error_mm_max <= 1.0, "{name}: {m:?}");
    assert!(m.angle_error_deg_max <= 1.5, "{name}: {m:?}");
}

#[test]
fn live_maps_the_stool_with_method_1_against_the_served_simulator() {
    let r =
        lockstep(builtin::stool(), Method::M1, ServeParams::default(), LiveParams::default(), |_, _| true);
    judge(&r, "stool-m1");
}

#[test]
fn live_maps_the_triangle_with_method_2_and_the_box_with_method_3() {
    let r =
        lockstep(builtin::triangle(), Method::M2, ServeParams::default(), LiveParams::default(), |_, _| true);
    judge(&r, "triangle-m2");
    // The cardboard box gives under the 10 N: every map of it lies about 3.3 mm inside its
    // undeformed outline, explore's too (a bound of the material, not of the controller). The
    // live map is judged against explore's map of the same run: every corner within 1 mm and
    // 1.5°, the same kinds, no other corner.
    let r = lockstep(builtin::box_(), Method::M3, ServeParams::default(), LiveParams::default(), |_, _| true);
    let run = r.result.as_ref().expect("box-m3 runs");
    assert_eq!(run.abort_reason(), None, "box-m3: {:?}", run.outcome);
    let cfg = haptimap::config::RunConfig::new(builtin::box_(), Method::M3);
    let rec = haptimap::session::Recorder::new(&cfg, cfg.map_params(), None, None);
    let explored = rec.explore(&cfg, &mut [], &mut Quiet).unwrap();
    let (a, b) = (&r.map.discontinuities, &explored.map.discontinuities);
    assert_eq!(a.len(), b.len(), "box-m3: {a:?} against explore's {b:?}");
    for (l, e) in a.iter().zip(b) {
        let d = ((l.position[0] - e.position[0]).powi(2) + (l.position[1] - e.position[1]).powi(2)).sqrt();
        assert!(
            d <= 1e-3 && (l.turn_deg - e.turn_deg).abs() <= 1.5 && l.kind == e.kind,
            "{l:?} against {e:?}"
        );
    }
    assert!(
        explored.metrics.position_error_mm_max > 2.5,
        "the box's give is the bound: {:?}",
        explored.metrics
    );
}

/// The pose target for an arm with its own impedance, and a PoseStamped topic instead of TF.
#[test]
fn live_maps_the_stool_through_a_pose_target_and_a_pose_topic() {
    let serve = ServeParams {
        command: CommandMode::Pose,
        pose_topic: Some("/ft_sensor_pose".into()),
        ..ServeParams::default()
    };
    let live = LiveParams {
        command: CommandMode::Pose,
        pose: PoseSource::Topic("/ft_sensor_pose".into()),
        ..LiveParams::default()
    };
    let r = lockstep(builtin::stool(), Method::M1, serve, live, |_, _| true);
    judge(&r, "stool-m1-pose");
}

/// The range of arms behind a force controller: apparent mass 1 to 10 kg, residual damping 0 to
/// 50 N·s/m, at 250 Hz and 1 kHz, with the realistic sensor.
#[test]
fn live_is_robust_to_the_arm_behind_it() {
    for (mass, damping, hz) in
        [(1.0, 0.0, 250.0), (10.0, 50.0, 250.0), (1.0, 50.0, 1000.0), (10.0, 0.0, 1000.0)]
    {
        let serve = ServeParams {
            mass,
            residual_damping: damping,
            rate_hz: hz,
            noise: haptimap::sim::NoisePreset::Realistic,
            ..ServeParams::default()
        };
        let live = LiveParams { rate_hz: hz, ..LiveParams::default() };
        let r = lockstep(builtin::stool(), Method::M2, serve, live, |_, _| true);
        judge(&r, &format!("stool-m2 {mass} kg {damping} N·s/m {hz} Hz"));
    }
}

fn stamp_s(m: &Msg) -> f64 {
    let t = match m {
        Msg::Wrench(w) => w.header.stamp,
        Msg::Pose(p) => p.header.stamp,
        Msg::Tf(t) => t.transforms.first().map(|t| t.header.stamp).unwrap_or_default(),
    };
    t.ns() as f64 * 1e-9
}

/// The sensor stops mid-run: the arm is held, then the run aborts, and says why.
#[test]
fn a_sensor_that_stops_holds_then_aborts_the_run() {
    let r = lockstep(builtin::stool(), Method::M1, ServeParams::default(), LiveParams::default(), |_, m| {
        !(matches!(m, Msg::Wrench(_)) && stamp_s(m) > 12.0)
    });
    let run = r.result.expect("the run ends, with its outputs");
    match &run.stop {
        Some(LiveStop::Stale { stream: "wrench", seconds }) => {
            assert!((0.5..0.6).contains(seconds), "{seconds}")
        }
        s => panic!("{s:?}"),
    }
    assert!(run.abort_reason().unwrap().contains("no wrench message"), "{:?}", run.abort_reason());
    assert!(!r.map.discontinuities.is_empty(), "the part explored is mapped");
}

/// Bursts of NaN wrenches and poses: counted and skipped; the map is as good.
#[test]
fn nan_bursts_are_counted_and_skipped() {
    let mut k = 0u64;
    let r =
        lockstep(builtin::stool(), Method::M1, ServeParams::default(), LiveParams::default(), move |t, m| {
            k += 1;
            // Two of every 50 messages, in a burst (the static transforms, published once, spared).
            if k % 50 < 2 && t != "/tf_static" {
                match m {
                    Msg::Wrench(w) => w.wrench.force.z = f64::NAN,
                    Msg::Tf(t) => t.transforms.iter_mut().for_each(|t| t.transform.translation.x = f64::NAN),
                    Msg::Pose(p) => p.pose.position.x = f64::NAN,
                }
            }
            true
        });
    assert!(r.refused.non_finite > 100, "{:?}", r.refused);
    judge(&r, "stool-m1 with NaN bursts");
}

/// The arm's brakes hold it while the sensor goes on: its pose stands still while the commands
/// move on, and the run aborts.
#[test]
fn an_arm_that_stops_following_aborts_the_run() {
    let mut frozen: Option<Msg> = None;
    let r =
        lockstep(builtin::stool(), Method::M1, ServeParams::default(), LiveParams::default(), move |t, m| {
            if t == "/tf" && stamp_s(m) > 8.0 {
                let stamp = match m {
                    Msg::Tf(tf) => tf.transforms[0].header.stamp,
                    _ => unreachable!(),
                };
                let f = frozen.get_or_insert_with(|| m.clone());
                if let Msg::Tf(tf) = f {
                    tf.transforms[0].header.stamp = stamp;
                }
                *m = f.clone();
            }
            true
        });
    let run = r.result.expect("the run ends, with its outputs");
    assert!(
        matches!(run.stop, Some(LiveStop::NotFollowing { .. } | LiveStop::Tracking { .. })),
        "{:?}",
        run.stop
    );
    assert!(run.outcome.sim_time < 10.0, "stopped soon after the brakes: {}", run.outcome.sim_time);
}

/// A force over --abort-force: the run stops and retracts along the measured normal.
#[test]
fn a_force_over_the_limit_stops_the_run() {
    let live = LiveParams { abort_force: 11.5, ..LiveParams::default() };
    let r = lockstep(builtin::stool(), Method::M2, ServeParams::default(), live, |_, _| true);
    let run = r.result.expect("the run ends, with its outputs");
    match &run.stop {
        Some(LiveStop::OverForce { force, limit, normal }) => {
            assert!(*force > *limit && *limit == 11.5);
            assert!(normal.norm() > 0.99);
        }
        s => panic!("{s:?}"),
    }
}

/// A wrench of the other sign: the first touch pulls the tool down, and the run stops before
/// it presses.
#[test]
fn a_wrench_of_the_other_sign_stops_the_run_at_the_first_touch() {
    let r = lockstep(builtin::stool(), Method::M1, ServeParams::default(), LiveParams::default(), |_, m| {
        if let Msg::Wrench(w) = m {
            w.wrench.force.x = -w.wrench.force.x;
            w.wrench.force.y = -w.wrench.force.y;
            w.wrench.force.z = -w.wrench.force.z;
            w.wrench.torque.x = -w.wrench.torque.x;
            w.wrench.torque.y = -w.wrench.torque.y;
            w.wrench.torque.z = -w.wrench.torque.z;
        }
        true
    });
    let e = r.result.expect_err("refused").to_string();
    assert!(e.contains("first touch pulls the tool down"), "{e}");
}

/// A lever arm the torques contradict: the run stops in its first contact.
#[test]
fn a_tool_the_torques_contradict_stops_the_run() {
    // The roller told 30 mm ahead of where it is: under the pressing force that is a torque of
    // 0.3 N·m the axis does not explain. (An error along the force shows only once it turns.)
    let told = Tool { axis_offset: Vector3::new(0.03, 0.0, -0.10), ..Tool::default() };
    let r = lockstep_with(
        builtin::stool(),
        Method::M1,
        ServeParams::default(),
        LiveParams::default(),
        told,
        |_, _| true,
    );
    let run = r.result.expect("the run ends, with its outputs");
    match &run.stop {
        Some(LiveStop::Tool(why)) => assert!(why.contains("--roller-offset"), "{why}"),
        s => panic!("{s:?}"),
    }
    assert!(run.outcome.sim_time < 2.0, "{}", run.outcome.sim_time);
}

/// Nobody publishing: after the wait, the error names what is missing and what the graph has.
#[test]
fn no_streams_is_an_error_that_names_what_is_missing() {
    let hub = LocalBus::new();
    let mut other = hub.endpoint();
    other.advertise("/joint_states_wrench", Kind::Wrench).unwrap();
    let sim =
        SimRobot::new(&builtin::stool(), &Tool::default(), ServeParams::default(), Box::new(hub.endpoint()))
            .unwrap();
    let clock = Lockstep::new(sim).unwrap();
    let live = LiveParams {
        topics: haptimap::live::Topics { wrench: "/wrench".into(), ..Default::default() },
        ..LiveParams::default()
    };
    let mut robot = LiveRobot::new(Box::new(hub), Box::new(clock), live, Tool::default()).unwrap();
    let task = LiveTask::new(ControlParams::default(), 0.3);
    let e = run::run(&mut robot, &task, &mut [], &mut Quiet).err().unwrap().to_string();
    assert!(e.contains("no wrenches on `/wrench`"), "{e}");
    assert!(e.contains("/ft_sensor_wrench [geometry_msgs/msg/WrenchStamped"), "{e}");
    assert!(e.contains("/joint_states_wrench"), "{e}");
}

/// Messages out of order are counted and skipped.
#[test]
fn out_of_order_messages_are_counted_and_skipped() {
    let mut held: Option<Msg> = None;
    let mut k = 0u64;
    let r =
        lockstep(builtin::stool(), Method::M1, ServeParams::default(), LiveParams::default(), move |_, m| {
            if matches!(m, Msg::Wrench(_)) {
                k += 1;
                // Every 100th wrench is replaced by the 100th before it.
                if k.is_multiple_of(100) {
                    if let Some(h) = held.replace(m.clone()) {
                        *m = h;
                    }
                }
            }
            true
        });
    assert!(r.refused.out_of_order > 20, "{:?}", r.refused);
    judge(&r, "stool-m1 with stale messages among the fresh");
}

/// While a stream is stale the commanded wrench ramps to zero within 0.1 s: the targets the arm
/// is sent, read on a third end of the bus.
#[test]
fn a_stale_stream_ramps_the_target_wrench_to_zero_within_a_tenth_of_a_second() {
    let hub = LocalBus::new();
    let sim =
        SimRobot::new(&builtin::stool(), &Tool::default(), ServeParams::default(), Box::new(hub.endpoint()))
            .unwrap();
    let mut spy = hub.endpoint();
    spy.subscribe("/target_wrench", Kind::Wrench).unwrap();
    let clock = Lockstep::new(sim).unwrap();
    let quiet_from = 12.0;
    let bus = Faulty {
        inner: hub,
        fault: move |_: &str, m: &mut Msg| !(matches!(m, Msg::Wrench(_)) && stamp_s(m) > quiet_from),
    };
    let mut robot =
        LiveRobot::new(Box::new(bus), Box::new(clock), LiveParams::default(), Tool::default()).unwrap();
    let task = LiveTask::new(ControlParams::default(), 0.4);
    let run = run::run(&mut robot, &task, &mut [], &mut Quiet).unwrap();
    assert!(matches!(run.stop, Some(LiveStop::Stale { .. })), "{:?}", run.stop);
    let mut got = Vec::new();
    spy.take(&mut got).unwrap();
    let targets: Vec<(f64, f64)> = got
        .iter()
        .map(|(_, m)| match m {
            Msg::Wrench(w) => (stamp_s(m), w.wrench.wrench6().unwrap().force.norm()),
            _ => unreachable!(),
        })
        .collect();
    let before: Vec<f64> =
        targets.iter().filter(|(t, _)| (quiet_from - 1.0..quiet_from).contains(t)).map(|x| x.1).collect();
    assert!(before.len() > 200 && before.iter().all(|f| *f > 5.0), "pressing before: {before:?}");
    // Stale past 3 periods (12 ms), ramped over 0.1 s: zero from 12.12 s on, until the abort.
    let held: Vec<f64> = targets
        .iter()
        .filter(|(t, _)| (quiet_from + 0.125..quiet_from + 0.5).contains(t))
        .map(|x| x.1)
        .collect();
    assert!(held.len() > 80 && held.iter().all(|f| *f == 0.0), "held: {held:?}");
    let ramp: Vec<f64> = targets
        .iter()
        .filter(|(t, _)| (quiet_from + 0.02..quiet_from + 0.1).contains(t))
        .map(|x| x.1)
        .collect();
    assert!(ramp.windows(2).all(|w| w[1] <= w[0] + 0.5), "ramping down: {ramp:?}");
}

/// A sensor mounted turned (yawed by 60°, then upside down), as real arms mount them: the wrench
/// in its own frame, the TF tree saying how it is turned, the tool's offset given in that frame.
/// The map is as good.
#[test]
fn a_turned_sensor_maps_as_a_straight_one() {
    use haptimap::math::na::{UnitQuaternion, Vector3 as V};
    let turn = UnitQuaternion::from_axis_angle(&V::x_axis(), std::f64::consts::PI)
        * UnitQuaternion::from_axis_angle(&V::z_axis(), 60f64.to_radians());
    let inv = turn.inverse();
    let fault = move |t: &str, m: &mut Msg| {
        match m {
            Msg::Wrench(w) => {
                // The served sensor's axes are the world's; this one's are turned.
                let f = inv * V::new(w.wrench.force.x, w.wrench.force.y, w.wrench.force.z);
                let tq = inv * V::new(w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z);
                (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z) = (f.x, f.y, f.z);
                (w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z) = (tq.x, tq.y, tq.z);
            }
            Msg::Tf(tf) if t == "/tf_static" => {
                for s in &mut tf.transforms {
                    if s.child_frame_id == "ft_sensor" {
                        let c = turn.coords;
                        s.transform.rotation = haptimap::live::msg::Quat { x: c.x, y: c.y, z: c.z, w: c.w };
                    }
                }
            }
            _ => {}
        }
        true
    };
    let told = Tool { axis_offset: inv * Vector3::new(0.0, 0.0, -0.10), ..Tool::default() };
    let r = lockstep_with(
        builtin::stool(),
        Method::M1,
        ServeParams::default(),
        LiveParams::default(),
        told,
        fault,
    );
    judge(&r, "stool-m1 with a turned sensor");
}
