//! Controller settings files: the `[ilc]`, `[dlc]` and `[vso.*]` tables of
//! `configs/controllers.toml`, parsed (serde, unknown keys refused) and validated here,
//! so that a program that drives a real arm with this crate reads the same file the
//! benchmark does. (The feedback C is the `[feedback]` table of the machine file,
//! [`FeedbackSettings`](crate::FeedbackSettings), because its bound is a property of the
//! machine; it is validated by the same rules, [`FeedbackSettings::validate`](crate::FeedbackSettings::validate).)
//!
//! A file may give only some tables or keys: every key it leaves out keeps the shipped
//! value ([`SHIPPED_CONTROLLERS_TOML`]), never a code default, and [`SettingsFile`]
//! lists those keys so that a front end can say so. Errors name the file, the line,
//! the full dotted key (`vso.stick.w`), the value and the admissible range. Cutoffs are
//! checked against the Nyquist frequency of the sample period the controllers run at
//! (the machine's `1 / path.sample_rate_hz`), which is why parsing takes it.

use crate::{ControlError, DlcSettings, IlcSettings, VsoSettings};
#[cfg(feature = "serde")]
use iterdig_model::text::escape_control;
#[cfg(feature = "serde")]
use iterdig_model::toml_lines::{line_of_key, with_source_line};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};
#[cfg(feature = "serde")]
use std::path::Path;

/// The controller settings shipped with iterdig (`configs/controllers.toml`: tuned on
/// cut A, then frozen).
#[cfg(feature = "serde")]
pub const SHIPPED_CONTROLLERS_TOML: &str = include_str!("../../../configs/controllers.toml");
/// Name of the shipped settings in messages.
#[cfg(feature = "serde")]
pub const SHIPPED_CONTROLLERS_NAME: &str = "configs/controllers.toml (built in)";

/// Settings of the learning controllers and the VSO (`configs/controllers.toml`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ControllerSettings {
    /// PD-type ILC.
    pub ilc: IlcSettings,
    /// DLC.
    pub dlc: DlcSettings,
    /// VSO benchmark.
    pub vso: VsoSettings,
}

/// A settings file as read: the settings, and the dotted keys (or whole tables) it
/// left out, which keep the shipped values.
#[cfg(feature = "serde")]
#[derive(Clone, Debug, PartialEq)]
pub struct SettingsFile {
    /// The settings, validated.
    pub settings: ControllerSettings,
    /// Keys or tables taken from [`SHIPPED_CONTROLLERS_TOML`] because the file leaves
    /// them out (`dlc`, `ilc.q_filter_hz`, …), sorted; empty for a complete file.
    pub from_shipped: Vec<String>,
}

impl ControllerSettings {
    /// The shipped settings ([`SHIPPED_CONTROLLERS_TOML`]). They are valid at every
    /// sample rate a machine file accepts (10–10 000 Hz; tested); a caller running at
    /// another rate checks them with [`ControllerSettings::validate`].
    #[cfg(feature = "serde")]
    pub fn builtin() -> Self {
        toml::from_str(SHIPPED_CONTROLLERS_TOML).expect("the shipped controller settings parse")
    }

    /// Every value in its range for controllers run every `dt` seconds. The error
    /// names the full key, the value and the range (no file or line: see
    /// [`parse_settings`] for those).
    pub fn validate(&self, dt: f64) -> Result<(), ControlError> {
        self.ilc.validate(dt)?;
        self.dlc.validate(dt)?;
        self.vso.validate()
    }

    /// [`parse_settings`] without the list of keys taken from the shipped file.
    #[cfg(feature = "serde")]
    pub fn from_toml_str(text: &str, file: &str, dt: f64) -> Result<Self, ControlError> {
        parse_settings(text, file, dt).map(|f| f.settings)
    }
}

/// Reads a settings file ([`parse_settings`]); `dt` is the controllers' sample period, s.
#[cfg(feature = "serde")]
pub fn read_settings_file(path: &Path, dt: f64) -> Result<SettingsFile, ControlError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ControlError::SettingsFile {
        file: escape_control(&name).into_owned(),
        line: 0,
        message: format!("cannot read: {e}"),
    })?;
    parse_settings(&text, &name, dt)
}

/// Parses and validates settings TOML for controllers run every `dt` seconds; `file`
/// names the text in messages. Keys and tables the text leaves out keep the shipped
/// values ([`SettingsFile::from_shipped`] lists them); unknown keys, wrong types and
/// values out of range are errors naming file, line, key, value and range.
#[cfg(feature = "serde")]
pub fn parse_settings(text: &str, file: &str, dt: f64) -> Result<SettingsFile, ControlError> {
    let err = |line: usize, message: String| ControlError::SettingsFile {
        file: escape_control(file).into_owned(),
        line,
        message: escape_control(&message).into_owned(),
    };
    let located = |e: &toml::de::Error| {
        let issue = iterdig_model::params::TomlIssue::of(text, e);
        err(
            issue.line,
            with_source_line(&issue.to_string(), text, issue.line),
        )
    };
    // A complete file is read as is, so that every error keeps its line; a partial one
    // is laid over the shipped settings key by key.
    let (settings, from_shipped) = match toml::from_str::<ControllerSettings>(text) {
        Ok(s) => (s, Vec::new()),
        Err(e) if e.message().starts_with("missing field") => {
            let user: toml::Table = text.parse().map_err(|e| located(&e))?;
            let mut merged: toml::Table = SHIPPED_CONTROLLERS_TOML
                .parse()
                .expect("the shipped settings parse");
            let mut left_out = Vec::new();
            missing_keys(&merged, &user, "", &mut left_out);
            overlay(&mut merged, user);
            let s = toml::Value::Table(merged)
                .try_into()
                .map_err(|e: toml::de::Error| {
                    err(
                        0,
                        format!(
                            "{} (after filling the keys it leaves out from {SHIPPED_CONTROLLERS_NAME})",
                            e.message().trim()
                        ),
                    )
                })?;
            (s, left_out)
        }
        Err(e) => return Err(located(&e)),
    };
    settings.validate(dt).map_err(|e| {
        let line = match &e {
            ControlError::InvalidSetting { key, .. } => line_of_key(text, key).unwrap_or(0),
            _ => 0,
        };
        err(line, e.to_string())
    })?;
    Ok(SettingsFile {
        settings,
        from_shipped,
    })
}

/// Puts every key of `top` into `base`, recursing into tables both have.
#[cfg(feature = "serde")]
fn overlay(base: &mut toml::Table, top: toml::Table) {
    for (k, v) in top {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => overlay(b, t),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The dotted keys of `shipped` that `user` leaves out: a whole table when the user has
/// none of it, else its missing keys.
#[cfg(feature = "serde")]
fn missing_keys(shipped: &toml::Table, user: &toml::Table, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in shipped {
        let dotted = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match (v, user.get(k)) {
            (_, None) => out.push(dotted),
            (toml::Value::Table(s), Some(toml::Value::Table(u))) => {
                missing_keys(s, u, &dotted, out)
            }
            _ => {}
        }
    }
}
