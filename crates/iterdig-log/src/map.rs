//! The import MAP (`iterdig log import FILE --map MAP.toml`): which columns or topics
//! hold time, passes, joint angles and valve commands, and how to convert them.
//!
//! Every converted value is `sign · (scale · raw + offset) · unit`, where `unit` is
//! π/180 for angles given in `deg` and 1 otherwise, so for example
//!
//! * an angle in degrees: `{ column = "boom_deg", unit = "deg" }`;
//! * encoder counts, 4096 per turn: `{ column = "enc1", scale = 0.001533980787885641 }`;
//! * a ±10 V command: `{ column = "boom_V", scale = 0.1 }`;
//! * a 4–20 mA command (12 mA = centred): `{ column = "boom_mA", scale = 0.125, offset = -1.5 }`;
//! * a joint whose positive direction is the opposite of iterdig's: `sign = -1`.
//!
//! Without a map a CSV is read with iterdig's own field-log names (`time_s`, `q_*`,
//! `u_*`, optional `pass`, `qd_*`, `tip_*`, `soil_*`) at any rate, and an MCAP with the
//! topics iterdig writes (docs/formats.md). Unknown keys are errors.

use std::path::Path;

use serde::Deserialize;

use crate::LogError;

/// Conversion of one channel.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// CSV column (ignored for MCAP).
    #[serde(default)]
    pub column: Option<String>,
    /// `rad` (default) or `deg` for angles; commands and other channels take no unit.
    #[serde(default)]
    pub unit: Option<String>,
    /// Multiplier of the raw value.
    #[serde(default = "one")]
    pub scale: f64,
    /// Added after scaling.
    #[serde(default)]
    pub offset: f64,
    /// +1 or −1.
    #[serde(default = "one")]
    pub sign: f64,
}

fn one() -> f64 {
    1.0
}

impl Channel {
    /// A plain column in SI units.
    pub fn column(name: &str) -> Self {
        Channel {
            column: Some(name.to_string()),
            unit: None,
            scale: 1.0,
            offset: 0.0,
            sign: 1.0,
        }
    }

    /// The identity conversion (MCAP defaults).
    pub fn identity() -> Self {
        Channel {
            column: None,
            ..Channel::column("")
        }
    }

    fn unit_factor(&self) -> f64 {
        match self.unit.as_deref() {
            Some("deg") => std::f64::consts::PI / 180.0,
            _ => 1.0,
        }
    }

    /// The converted value of a raw reading.
    pub fn convert(&self, raw: f64) -> f64 {
        self.sign * (self.scale * raw + self.offset) * self.unit_factor()
    }
}

/// One joint's channels.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointMap {
    /// Joint angle (result in rad).
    pub angle: Channel,
    /// Valve command (result normalised to [−1, 1]).
    pub command: Channel,
    /// Joint rate (result in rad/s), optional.
    #[serde(default)]
    pub rate: Option<Channel>,
}

/// The three joints.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joints {
    /// Boom.
    pub boom: JointMap,
    /// Stick.
    pub stick: JointMap,
    /// Bucket.
    pub bucket: JointMap,
}

impl Joints {
    /// In joint order.
    pub fn as_array(&self) -> [&JointMap; 3] {
        [&self.boom, &self.stick, &self.bucket]
    }
}

/// The time column of a CSV.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeColumn {
    /// Column name.
    pub column: String,
    /// `s` (default), `ms`, `us` or `ns`.
    #[serde(default = "seconds")]
    pub unit: String,
}

fn seconds() -> String {
    "s".to_string()
}

/// A pass-marker column: a new pass starts wherever its value changes.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassColumn {
    /// Column name.
    pub column: String,
}

/// Thresholds of the start-pose detection, degrees.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Detect {
    /// Leaving distance, deg.
    pub leave_deg: f64,
    /// Return distance, deg (< leave_deg).
    pub return_deg: f64,
}

/// Where an MCAP keeps the channels.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct McapMap {
    /// Topic of the `sensor_msgs/msg/JointState` angles.
    #[serde(default = "joint_states")]
    pub joint_states: String,
    /// Joint names in the JointState messages, boom/stick/bucket order.
    #[serde(default = "joint_names")]
    pub names: [String; 3],
    /// Topic of the commands: a `std_msgs/msg/Float64MultiArray`, or a JointState
    /// topic whose `effort` field holds them.
    #[serde(default = "command_topic")]
    pub command_topic: String,
    /// For a Float64MultiArray: the indices of boom, stick, bucket in `data`.
    #[serde(default = "indices")]
    pub command_indices: [usize; 3],
    /// Topic of `std_msgs/msg/UInt32` pass marks (used when present in the file).
    #[serde(default = "pass_topic")]
    pub pass_topic: String,
    /// Time base: `log` (message log time, default) or `header` (JointState and
    /// stamped messages' header stamps; Float64MultiArray has none and keeps its log time).
    #[serde(default = "log_time")]
    pub time: String,
}

fn joint_states() -> String {
    "/joint_states".into()
}
fn joint_names() -> [String; 3] {
    ["boom".into(), "stick".into(), "bucket".into()]
}
fn command_topic() -> String {
    "/iterdig/command".into()
}
fn indices() -> [usize; 3] {
    [0, 1, 2]
}
fn pass_topic() -> String {
    "/iterdig/pass".into()
}
fn log_time() -> String {
    "log".into()
}

impl Default for McapMap {
    fn default() -> Self {
        McapMap {
            joint_states: joint_states(),
            names: joint_names(),
            command_topic: command_topic(),
            command_indices: indices(),
            pass_topic: pass_topic(),
            time: log_time(),
        }
    }
}

/// A whole map file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImportMap {
    /// Output rate, Hz; default the machine file's `path.sample_rate_hz`.
    pub rate_hz: Option<f64>,
    /// CSV time column.
    pub time: Option<TimeColumn>,
    /// CSV pass-marker column.
    pub pass: Option<PassColumn>,
    /// Start-pose detection thresholds.
    pub detect: Option<Detect>,
    /// Per-joint channels (CSV columns; for MCAP only their conversions).
    pub joints: Option<Joints>,
    /// MCAP topics.
    pub mcap: Option<McapMap>,
}

impl ImportMap {
    /// Reads and checks a map file.
    pub fn from_file(path: &Path) -> Result<Self, LogError> {
        let text = std::fs::read_to_string(path).map_err(|source| LogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and checks map text; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, LogError> {
        let line_of =
            |offset: usize| iterdig_model::toml_lines::line_of_offset(text, offset) as u64;
        let map: ImportMap = toml::from_str(text).map_err(|e| LogError::Line {
            path: path.to_path_buf(),
            line: e.span().map_or(0, |s| line_of(s.start)),
            column: None,
            reason: e.message().trim().to_string(),
        })?;
        let bad = |key: String, reason: String| LogError::Line {
            path: path.to_path_buf(),
            line: iterdig_model::toml_lines::line_of_key(text, &key).map_or(0, |l| l as u64),
            column: Some(key),
            reason,
        };
        if let Some(r) = map.rate_hz {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad("rate_hz".into(), format!("{r}: expected > 0 Hz")));
            }
        }
        if let Some(t) = &map.time {
            if !["s", "ms", "us", "ns"].contains(&t.unit.as_str()) {
                return Err(bad(
                    "time.unit".into(),
                    format!("time unit `{}`: expected s, ms, us or ns", t.unit),
                ));
            }
        }
        if let Some(d) = &map.detect {
            if !(d.return_deg > 0.0 && d.leave_deg > d.return_deg) {
                return Err(bad(
                    "detect.leave_deg".into(),
                    format!(
                        "detect: leave_deg = {}, return_deg = {}: expected leave_deg > return_deg > 0",
                        d.leave_deg, d.return_deg
                    ),
                ));
            }
        }
        if let Some(m) = &map.mcap {
            if !["log", "header"].contains(&m.time.as_str()) {
                return Err(bad(
                    "mcap.time".into(),
                    format!("`{}`: expected log or header", m.time),
                ));
            }
        }
        if let Some(j) = &map.joints {
            for (name, jm) in ["boom", "stick", "bucket"].iter().zip(j.as_array()) {
                let chans = [
                    ("angle", Some(&jm.angle)),
                    ("command", Some(&jm.command)),
                    ("rate", jm.rate.as_ref()),
                ];
                for (what, c) in chans {
                    let Some(c) = c else { continue };
                    let key = format!("joints.{name}.{what}");
                    if c.sign != 1.0 && c.sign != -1.0 {
                        return Err(bad(key, format!("sign = {}: expected 1 or -1", c.sign)));
                    }
                    if !(c.scale.is_finite() && c.scale != 0.0 && c.offset.is_finite()) {
                        return Err(bad(key, format!("scale = {}, offset = {}: expected a finite non-zero scale and a finite offset", c.scale, c.offset)));
                    }
                    match c.unit.as_deref() {
                        None | Some("rad") => {}
                        Some("deg") if what != "command" => {}
                        Some(u) => {
                            return Err(bad(
                                key,
                                format!(
                                "unit `{u}`: expected rad or deg (commands take scale/offset only)"
                            ),
                            ))
                        }
                    }
                }
            }
        }
        Ok(map)
    }

    /// Start-pose thresholds of this map, rad.
    pub fn start_pose_rule(&self) -> crate::StartPoseRule {
        match &self.detect {
            None => crate::StartPoseRule::default(),
            Some(d) => crate::StartPoseRule {
                leave_rad: d.leave_deg.to_radians(),
                return_rad: d.return_deg.to_radians(),
            },
        }
    }
}
