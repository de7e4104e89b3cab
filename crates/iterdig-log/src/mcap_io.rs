//! MCAP export of a run and import of ROS 2 MCAP logs.
//!
//! **Export** ([`write_mcap`]): one MCAP per run, profile `ros2`, every message CDR
//! with a `ros2msg` schema ([`crate::ros2`]), uncompressed, with a summary and
//! indexes. The passes are laid end to end on the log-time axis from t = 0, one
//! second apart; every message's header stamp equals its log time. Topics
//! (docs/formats.md): `/joint_states` (angles, rates), `/iterdig/command`
//! (Float64MultiArray, valve commands), `/iterdig/reference` (JointState, the joint
//! reference, when given), `/iterdig/pass` (UInt32 at the first sample of each pass),
//! `/iterdig/tip` (PointStamped), `/iterdig/soil_force` (Vector3Stamped) and
//! `/iterdig/scene` (Foxglove SceneUpdate: the arm links every sample; at each pass
//! start the terrain profile and the reference tip path; at each pass end the tip
//! path and the terrain left) and `/tf` (TFMessage: `world` → `base_link` and
//! `base_link` → `boom`, `stick`, `bucket`, `bucket_tip` every sample; without the arm
//! geometry only `world` → `base_link`, at each pass start). The world frame `world`
//! has x forward, y to the left and z up: the arm's plane is y = 0. The base frame
//! `base_link` sits at (base x, 0, 0): a trench moves it from cut to cut. The tip, the
//! soil force, the arm and the paths are in `base_link` (as in the field log), the
//! terrain in `world`. A metadata record `iterdig` holds the controller, the pass
//! numbers and their start times, the sample rate, the base positions and the source.
//!
//! **Import** ([`read_mcap`]): the JointState topic gives the angles (by joint name)
//! and, when every message carries them, the rates; the command topic is a
//! Float64MultiArray (indices per joint) or a JointState whose `effort` holds the
//! commands; pass marks come from the pass topic when the file has it; iterdig's own
//! tip and soil-force topics are read when present. Every error names the topic and
//! the message's log time.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;

use iterdig_io::FieldLog;
use iterdig_model::kinematics::{forward_kinematics, ArmModel, Point2};
use iterdig_model::{Joint3, JointTrajectory, JOINT_NAMES};

use crate::assemble::{RawLog, Series};
use crate::map::{Channel, ImportMap, McapMap};
use crate::ros2::{self, JointState, LineEntity, Polyline};
use crate::LogError;

/// Topic names of the export.
pub mod topics {
    /// Joint angles and rates (sensor_msgs/msg/JointState).
    pub const JOINT_STATES: &str = "/joint_states";
    /// Valve commands (std_msgs/msg/Float64MultiArray).
    pub const COMMAND: &str = "/iterdig/command";
    /// Joint reference (sensor_msgs/msg/JointState).
    pub const REFERENCE: &str = "/iterdig/reference";
    /// Pass marks (std_msgs/msg/UInt32).
    pub const PASS: &str = "/iterdig/pass";
    /// Bucket tip (geometry_msgs/msg/PointStamped).
    pub const TIP: &str = "/iterdig/tip";
    /// Soil force on the bucket (geometry_msgs/msg/Vector3Stamped).
    pub const SOIL_FORCE: &str = "/iterdig/soil_force";
    /// Foxglove scene (foxglove_msgs/msg/SceneUpdate).
    pub const SCENE: &str = "/iterdig/scene";
    /// Frames of the base and the links (tf2_msgs/msg/TFMessage).
    pub const TF: &str = "/tf";
}

/// Gap between passes on the log-time axis, ns.
pub const PASS_GAP_NS: u64 = 1_000_000_000;
/// The world frame: x forward, y to the left, z up; the terrain is drawn in it.
pub const WORLD_FRAME: &str = "world";
/// The arm's base (boom pivot), at (base x, 0, 0) in the world: the tip, the soil
/// force, the arm and the paths are in it, as the field log has them.
pub const BASE_FRAME: &str = "base_link";
/// Link frames on `/tf`, children of [`BASE_FRAME`]: origin at the link's joint,
/// x along the link (the last one at the bucket tip, oriented as the bucket).
pub const LINK_FRAMES: [&str; 4] = ["boom", "stick", "bucket", "bucket_tip"];

/// What a run export contains besides the field log.
#[derive(Clone, Debug)]
pub struct ExportRun<'a> {
    /// The passes.
    pub log: &'a FieldLog,
    /// Joint reference of every pass (one pass, repeated), if known.
    pub reference: Option<&'a JointTrajectory>,
    /// Desired tip path of every pass, if known.
    pub reference_tip: Option<&'a [Point2]>,
    /// Terrain profiles (x, z): index 0 before pass 1, index k after pass k.
    pub terrain: Option<&'a [Vec<(f64, f64)>]>,
    /// Arm geometry, for the links in the scene and on `/tf` (none: no arm drawn).
    pub arm: Option<&'a ArmModel>,
    /// World x of the base during each pass (none: 0), m.
    pub base_x: Option<&'a [f64]>,
    /// Controller name (metadata).
    pub controller: &'a str,
    /// Further metadata (source file, soil, seed, ...).
    pub metadata: Vec<(String, String)>,
}

struct Channels {
    ids: BTreeMap<&'static str, u16>,
    seq: BTreeMap<u16, u32>,
}

fn mcap_err(path: &Path, e: mcap::McapError) -> LogError {
    LogError::Mcap {
        path: path.to_path_buf(),
        topic: None,
        time_s: None,
        reason: e.to_string(),
    }
}

fn xz(p: Point2) -> [f64; 3] {
    [p[0], 0.0, p[1]]
}

fn polyline(points: Vec<[f64; 3]>, color: [f64; 4], thickness: f64) -> Polyline {
    Polyline {
        points,
        color,
        thickness,
    }
}

fn entity(id: &str, frame: &str, pass: usize, lines: Vec<Polyline>) -> LineEntity {
    LineEntity {
        id: id.to_string(),
        frame_id: frame.to_string(),
        metadata: vec![("pass".to_string(), pass.to_string())],
        lines,
    }
}

/// The `/scene` update that draws `entities` at `t`; `None` when a pass has nothing
/// to draw then (no terrain, reference or tip path), so no empty update is written.
fn scene_update(t: u64, entities: &[LineEntity]) -> Option<Vec<u8>> {
    (!entities.is_empty()).then(|| ros2::encode_scene_update(t, entities))
}

impl<'a> ExportRun<'a> {
    /// A run with only the field log and the controller name.
    pub fn new(log: &'a FieldLog, controller: &'a str) -> Self {
        ExportRun {
            log,
            reference: None,
            reference_tip: None,
            terrain: None,
            arm: None,
            base_x: None,
            controller,
            metadata: Vec::new(),
        }
    }
}

/// The base in the world: (x, 0, 0), no rotation.
fn base_transform(x: Option<f64>) -> ros2::Transform {
    ros2::Transform {
        parent: WORLD_FRAME.to_string(),
        child: BASE_FRAME.to_string(),
        translation: [x.unwrap_or(0.0), 0.0, 0.0],
        rotation: [0.0, 0.0, 0.0, 1.0],
    }
}

/// The link frames of a pose ([`LINK_FRAMES`]). A link at absolute angle θ (from x
/// toward z, up) is the frame rotated by −θ about y: its x axis is (cos θ, 0, sin θ).
pub fn link_transforms(fk: &iterdig_model::kinematics::ArmPoses) -> Vec<ros2::Transform> {
    (0..4)
        .map(|i| {
            let theta = fk.theta[i.min(2)];
            let (s, c) = (-theta / 2.0).sin_cos();
            ros2::Transform {
                parent: BASE_FRAME.to_string(),
                child: LINK_FRAMES[i].to_string(),
                translation: xz(fk.points[i]),
                rotation: [0.0, s, 0.0, c],
            }
        })
        .collect()
}

/// Start time of each pass on the export's log-time axis, ns.
pub fn pass_starts_ns(log: &FieldLog) -> Vec<u64> {
    let mut t = 0u64;
    log.passes
        .iter()
        .map(|p| {
            let s = t;
            let last = p.time.last().copied().unwrap_or(0.0);
            t = s + (last * 1e9).round() as u64 + PASS_GAP_NS;
            s
        })
        .collect()
}

/// The MCAP bytes of a run (module doc).
pub fn mcap_bytes(run: &ExportRun, path: &Path) -> Result<Vec<u8>, LogError> {
    let e = |x| mcap_err(path, x);
    let opts = mcap::WriteOptions::new()
        .compression(None)
        .profile("ros2")
        .library(format!("iterdig {}", env!("CARGO_PKG_VERSION")));
    let mut w = opts.create(Cursor::new(Vec::new())).map_err(e)?;
    let log = run.log;
    let first = log.passes.first();
    let has = |f: fn(&iterdig_io::PassLog) -> bool| first.is_some_and(f);
    let mut list: Vec<(&'static str, (&'static str, String))> = vec![
        (topics::JOINT_STATES, ros2::joint_state_schema()),
        (topics::COMMAND, ros2::float64_multi_array_schema()),
        (topics::PASS, ros2::uint32_schema()),
    ];
    if run.reference.is_some() {
        list.push((topics::REFERENCE, ros2::joint_state_schema()));
    }
    if has(|p| p.tip.is_some()) {
        list.push((topics::TIP, ros2::point_stamped_schema()));
    }
    if has(|p| p.soil_force.is_some()) {
        list.push((topics::SOIL_FORCE, ros2::vector3_stamped_schema()));
    }
    list.push((topics::SCENE, ros2::scene_update_schema()));
    list.push((topics::TF, ros2::tf_message_schema()));
    let mut ch = Channels {
        ids: BTreeMap::new(),
        seq: BTreeMap::new(),
    };
    let mut schema_ids: BTreeMap<&'static str, u16> = BTreeMap::new();
    for (topic, (name, text)) in &list {
        let sid = match schema_ids.get(name) {
            Some(&id) => id,
            None => {
                let id = w.add_schema(name, "ros2msg", text.as_bytes()).map_err(e)?;
                schema_ids.insert(name, id);
                id
            }
        };
        let cid = w
            .add_channel(sid, topic, "cdr", &BTreeMap::new())
            .map_err(e)?;
        ch.ids.insert(topic, cid);
    }
    let mut put = |w: &mut mcap::Writer<Cursor<Vec<u8>>>, topic: &str, t: u64, data: &[u8]| {
        let id = ch.ids[topic];
        let seq = ch.seq.entry(id).or_insert(0);
        *seq += 1;
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: id,
                sequence: *seq,
                log_time: t,
                publish_time: t,
            },
            data,
        )
    };
    let names: Vec<String> = JOINT_NAMES.iter().map(|s| s.to_string()).collect();
    let starts = pass_starts_ns(log);
    let grey = [0.55, 0.45, 0.35, 1.0];
    let terrain_line = |k: usize| -> Option<Polyline> {
        let prof = run.terrain?.get(k)?;
        Some(polyline(
            prof.iter().map(|&(x, z)| [x, 0.0, z]).collect(),
            grey,
            0.01,
        ))
    };
    for (k, p) in log.passes.iter().enumerate() {
        let pass = k + 1;
        let t0 = starts[k];
        let base = base_transform(run.base_x.and_then(|b| b.get(k)).copied());
        put(&mut w, topics::PASS, t0, &ros2::encode_uint32(pass as u32)).map_err(e)?;
        if run.arm.is_none() {
            put(
                &mut w,
                topics::TF,
                t0,
                &ros2::encode_tf_message(t0, std::slice::from_ref(&base)),
            )
            .map_err(e)?;
        }
        let mut start_entities = Vec::new();
        if let Some(l) = terrain_line(k) {
            start_entities.push(entity("terrain", WORLD_FRAME, pass, vec![l]));
        }
        if let Some(tips) = run.reference_tip {
            start_entities.push(entity(
                "reference_path",
                BASE_FRAME,
                pass,
                vec![polyline(
                    tips.iter().map(|&t| xz(t)).collect(),
                    [0.2, 0.4, 1.0, 1.0],
                    0.005,
                )],
            ));
        }
        if let Some(scene) = scene_update(t0, &start_entities) {
            put(&mut w, topics::SCENE, t0, &scene).map_err(e)?;
        }
        let mut tip_path: Vec<[f64; 3]> = Vec::with_capacity(p.len());
        for i in 0..p.len() {
            let t = t0 + (p.time[i] * 1e9).round() as u64;
            let js = JointState {
                stamp_ns: t,
                frame_id: String::new(),
                name: names.clone(),
                position: p.q[i].to_vec(),
                velocity: p.qd.as_ref().map_or(Vec::new(), |v| v[i].to_vec()),
                effort: Vec::new(),
            };
            put(&mut w, topics::JOINT_STATES, t, &js.encode()).map_err(e)?;
            put(
                &mut w,
                topics::COMMAND,
                t,
                &ros2::encode_float64_multi_array("boom,stick,bucket", &p.u[i]),
            )
            .map_err(e)?;
            if let Some(r) = run.reference {
                if i < r.len() {
                    let js = JointState {
                        stamp_ns: t,
                        frame_id: String::new(),
                        name: names.clone(),
                        position: r.q[i].iter().copied().collect(),
                        velocity: r.qd[i].iter().copied().collect(),
                        effort: Vec::new(),
                    };
                    put(&mut w, topics::REFERENCE, t, &js.encode()).map_err(e)?;
                }
            }
            // The tip (a point) and the soil force (a vector) in the arm's plane y = 0.
            for (topic, channel) in [(topics::TIP, &p.tip), (topics::SOIL_FORCE, &p.soil_force)] {
                if let Some(xz) = channel {
                    let [x, z] = xz[i];
                    put(
                        &mut w,
                        topic,
                        t,
                        &ros2::encode_stamped_xyz(t, BASE_FRAME, [x, 0.0, z]),
                    )
                    .map_err(e)?;
                }
            }
            if let Some(arm) = run.arm {
                let q = Joint3::from(p.q[i]);
                let fk = forward_kinematics(arm, &q);
                let links: Vec<[f64; 3]> = fk.points.iter().map(|&pt| xz(pt)).collect();
                tip_path.push(xz(fk.tip()));
                let mut tf = vec![base.clone()];
                tf.extend(link_transforms(&fk));
                put(&mut w, topics::TF, t, &ros2::encode_tf_message(t, &tf)).map_err(e)?;
                let arm_e = entity(
                    "arm",
                    BASE_FRAME,
                    pass,
                    vec![polyline(links, [1.0, 0.65, 0.0, 1.0], 0.04)],
                );
                put(
                    &mut w,
                    topics::SCENE,
                    t,
                    &ros2::encode_scene_update(t, &[arm_e]),
                )
                .map_err(e)?;
            } else if let Some(tip) = &p.tip {
                tip_path.push([tip[i][0], 0.0, tip[i][1]]);
            }
        }
        let t_end = t0 + (p.time.last().copied().unwrap_or(0.0) * 1e9).round() as u64;
        let mut end_entities = Vec::new();
        if !tip_path.is_empty() {
            end_entities.push(entity(
                "tip_path",
                BASE_FRAME,
                pass,
                vec![polyline(tip_path, [0.9, 0.1, 0.1, 1.0], 0.005)],
            ));
        }
        if let Some(l) = terrain_line(k + 1) {
            end_entities.push(entity("terrain", WORLD_FRAME, pass, vec![l]));
        }
        if let Some(scene) = scene_update(t_end, &end_entities) {
            put(&mut w, topics::SCENE, t_end, &scene).map_err(e)?;
        }
    }
    let mut meta: BTreeMap<String, String> = BTreeMap::new();
    meta.insert("controller".into(), run.controller.to_string());
    meta.insert(
        "passes".into(),
        (1..=log.passes.len())
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(","),
    );
    meta.insert(
        "pass_start_ns".into(),
        starts
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(","),
    );
    if let Some(p) = first {
        meta.insert("sample_rate_hz".into(), (1.0 / p.dt).to_string());
    }
    if let Some(b) = run.base_x {
        meta.insert(
            "base_x_m".into(),
            b.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(","),
        );
    }
    for (k, v) in &run.metadata {
        meta.insert(k.clone(), v.clone());
    }
    w.write_metadata(&mcap::records::Metadata {
        name: "iterdig".into(),
        metadata: meta,
    })
    .map_err(e)?;
    w.finish().map_err(e)?;
    Ok(w.into_inner().into_inner())
}

/// Writes the MCAP of a run atomically (nothing is left at `path` on failure).
pub fn write_mcap(path: &Path, run: &ExportRun) -> Result<(), LogError> {
    let bytes = mcap_bytes(run, path)?;
    iterdig_io::write_atomic(path, &bytes)?;
    Ok(())
}

/// The metadata records of an MCAP file, by name.
pub fn read_metadata(path: &Path) -> Result<BTreeMap<String, BTreeMap<String, String>>, LogError> {
    let bytes = std::fs::read(path).map_err(|source| LogError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut out = BTreeMap::new();
    let reader = mcap::read::LinearReader::new(&bytes).map_err(|e| mcap_err(path, e))?;
    for rec in reader {
        if let mcap::records::Record::Metadata(m) = rec.map_err(|e| mcap_err(path, e))? {
            out.insert(m.name.clone(), m.metadata.clone());
        }
    }
    Ok(out)
}

/// Reads a ROS 2 MCAP log into raw streams (module doc; `map` may override topics,
/// names, time base and per-joint conversions).
pub fn read_mcap(path: &Path, map: Option<&ImportMap>) -> Result<RawLog, LogError> {
    let bytes = std::fs::read(path).map_err(|source| LogError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let default = McapMap::default();
    let m = map.and_then(|m| m.mcap.as_ref()).unwrap_or(&default);
    let identity = Channel::identity();
    let conv: [(&Channel, &Channel, Option<&Channel>); 3] =
        std::array::from_fn(|j| match map.and_then(|m| m.joints.as_ref()) {
            Some(js) => {
                let jm = js.as_array()[j];
                (&jm.angle, &jm.command, jm.rate.as_ref())
            }
            None => (&identity, &identity, None),
        });
    let use_header = m.time == "header";
    let err = |topic: &str, t_ns: Option<u64>, reason: String| LogError::Mcap {
        path: path.to_path_buf(),
        topic: Some(topic.to_string()),
        time_s: t_ns.map(|t| t as f64 * 1e-9),
        reason,
    };
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| mcap_err(path, e))?;
    let mut raw = RawLog {
        angles: Series::named(format!("topic {}", m.joint_states)),
        commands: Series::named(format!("topic {}", m.command_topic)),
        ..RawLog::default()
    };
    let mut rates = Series::named(format!("topic {} (velocity)", m.joint_states));
    let mut rates_complete = true;
    let mut tip = Series::named(format!("topic {}", topics::TIP));
    let mut soil = Series::named(format!("topic {}", topics::SOIL_FORCE));
    let mut marks: Vec<i64> = Vec::new();
    let mut seen: BTreeMap<String, String> = BTreeMap::new();
    let mut name_idx: Option<[usize; 3]> = None;
    let mut effort_idx: Option<[usize; 3]> = None;
    let find_names = |names: &[String], topic: &str, t: u64| -> Result<[usize; 3], LogError> {
        let mut idx = [0; 3];
        for j in 0..3 {
            idx[j] = names.iter().position(|n| n == &m.names[j]).ok_or_else(|| {
                err(
                    topic,
                    Some(t),
                    format!(
                        "joint `{}` ({}) not among the names {names:?} (set [mcap] names in the map)",
                        m.names[j], JOINT_NAMES[j]
                    ),
                )
            })?;
        }
        Ok(idx)
    };
    for msg in stream {
        let msg = msg.map_err(|e| mcap_err(path, e))?;
        let topic = msg.channel.topic.as_str();
        let schema = msg.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        seen.entry(topic.to_string())
            .or_insert_with(|| schema.to_string());
        let is_mapped = topic == m.joint_states
            || topic == m.command_topic
            || topic == m.pass_topic
            || topic == topics::TIP
            || topic == topics::SOIL_FORCE;
        if !is_mapped {
            continue;
        }
        let lt = msg.log_time;
        if msg.channel.message_encoding != "cdr" {
            return Err(err(
                topic,
                Some(lt),
                format!(
                    "message encoding `{}`, expected cdr (ROS 2)",
                    msg.channel.message_encoding
                ),
            ));
        }
        let cdr = |e: crate::cdr::CdrError| err(topic, Some(lt), format!("{schema}: {e}"));
        let t_of = |stamp: u64| -> i64 { (if use_header { stamp } else { lt }) as i64 };
        if topic == m.joint_states {
            if schema != "sensor_msgs/msg/JointState" {
                return Err(err(
                    topic,
                    Some(lt),
                    format!("schema `{schema}`, expected sensor_msgs/msg/JointState"),
                ));
            }
            let js = JointState::decode(&msg.data).map_err(cdr)?;
            let idx = match name_idx {
                Some(i)
                    if js.name.get(i[0]) == Some(&m.names[0])
                        && js.name.get(i[1]) == Some(&m.names[1])
                        && js.name.get(i[2]) == Some(&m.names[2]) =>
                {
                    i
                }
                _ => {
                    let i = find_names(&js.name, topic, lt)?;
                    name_idx = Some(i);
                    i
                }
            };
            if js.position.len() != js.name.len() {
                return Err(err(
                    topic,
                    Some(lt),
                    format!(
                        "{} positions for {} names",
                        js.position.len(),
                        js.name.len()
                    ),
                ));
            }
            let t = t_of(js.stamp_ns);
            raw.angles.push(
                t,
                std::array::from_fn(|j| conv[j].0.convert(js.position[idx[j]])),
            );
            if js.velocity.len() == js.name.len() {
                rates.push(
                    t,
                    std::array::from_fn(|j| match conv[j].2 {
                        Some(c) => c.convert(js.velocity[idx[j]]),
                        None => conv[j].0.sign * conv[j].0.scale * js.velocity[idx[j]],
                    }),
                );
            } else {
                rates_complete = false;
            }
            if topic == m.command_topic {
                if js.effort.len() != js.name.len() {
                    return Err(err(topic, Some(lt), format!("{} efforts for {} names: the command topic is this JointState, so its effort field must hold the commands", js.effort.len(), js.name.len())));
                }
                effort_idx = Some(idx);
                raw.commands.push(
                    t,
                    std::array::from_fn(|j| conv[j].1.convert(js.effort[idx[j]])),
                );
            }
        } else if topic == m.command_topic {
            let t = lt as i64;
            match schema {
                "std_msgs/msg/Float64MultiArray" => {
                    let d = ros2::decode_float64_multi_array(&msg.data).map_err(cdr)?;
                    let mut u = [0.0; 3];
                    for j in 0..3 {
                        let k = m.command_indices[j];
                        u[j] = conv[j].1.convert(*d.get(k).ok_or_else(|| {
                            err(topic, Some(lt), format!("data has {} values, no index {k} for the {} command", d.len(), JOINT_NAMES[j]))
                        })?);
                    }
                    raw.commands.push(t, u);
                }
                "sensor_msgs/msg/JointState" => {
                    let js = JointState::decode(&msg.data).map_err(cdr)?;
                    let idx = match effort_idx {
                        Some(i) => i,
                        None => {
                            let i = find_names(&js.name, topic, lt)?;
                            effort_idx = Some(i);
                            i
                        }
                    };
                    if js.effort.len() != js.name.len() {
                        return Err(err(topic, Some(lt), format!("{} efforts for {} names", js.effort.len(), js.name.len())));
                    }
                    raw.commands.push(t_of(js.stamp_ns), std::array::from_fn(|j| conv[j].1.convert(js.effort[idx[j]])));
                }
                other => {
                    return Err(err(topic, Some(lt), format!("schema `{other}`, expected std_msgs/msg/Float64MultiArray or sensor_msgs/msg/JointState (effort)")))
                }
            }
        } else if topic == m.pass_topic {
            if schema != "std_msgs/msg/UInt32" {
                return Err(err(
                    topic,
                    Some(lt),
                    format!("schema `{schema}`, expected std_msgs/msg/UInt32"),
                ));
            }
            ros2::decode_uint32(&msg.data).map_err(cdr)?;
            marks.push(lt as i64);
        } else {
            let (stamp, v) = ros2::decode_stamped_xyz(&msg.data).map_err(cdr)?;
            let s = if topic == topics::TIP {
                &mut tip
            } else {
                &mut soil
            };
            s.push(t_of(stamp), [v[0], v[2]]);
        }
    }
    let listing = || {
        seen.iter()
            .map(|(t, s)| format!("{t} ({s})"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // The two required topics, in this order: one without messages is named, with
    // what the file has instead.
    let required = [
        (&raw.angles, &m.joint_states, "JointState"),
        (&raw.commands, &m.command_topic, "command"),
    ];
    for (series, topic, what) in required {
        if series.t_ns.is_empty() {
            return Err(err(
                topic,
                None,
                format!(
                    "no {what} message on this topic; the file has: {}",
                    listing()
                ),
            ));
        }
    }
    if rates_complete && !rates.t_ns.is_empty() {
        raw.rates = Some(rates);
    }
    if !tip.t_ns.is_empty() {
        raw.tip = Some(tip);
    }
    if !soil.t_ns.is_empty() {
        raw.soil_force = Some(soil);
    }
    if !marks.is_empty() {
        raw.pass_marks = Some((format!("topic {}", m.pass_topic), marks));
    }
    Ok(raw)
}
