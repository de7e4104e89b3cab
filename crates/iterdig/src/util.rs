//! Small helpers shared by the subcommands.

use crate::error::bad_input;
use iterdig_sim::MachineConfig;
use std::path::Path;

/// The machine configuration from `--config`, or the built-in PC05 one.
pub fn load_config(path: Option<&Path>) -> anyhow::Result<MachineConfig> {
    match path {
        None => Ok(MachineConfig::builtin()),
        Some(p) => MachineConfig::from_file(p).map_err(bad_input),
    }
}

/// Parses `a,b,c` into three finite numbers; `flag` names the option in errors.
pub fn parse_triple(flag: &str, s: &str) -> anyhow::Result<[f64; 3]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(bad_input(format!(
            "{flag} {s:?}: expected three comma-separated numbers (boom,stick,bucket), got {}",
            parts.len()
        )));
    }
    let mut out = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        let v: f64 = p.parse().map_err(|_| {
            bad_input(format!(
                "{flag} {s:?}: element {} = {p:?} is not a number",
                i + 1
            ))
        })?;
        if !v.is_finite() {
            return Err(bad_input(format!(
                "{flag} {s:?}: element {} = {p} is not finite",
                i + 1
            )));
        }
        out[i] = v;
    }
    Ok(out)
}

/// Prints a JSON value followed by a newline.
pub fn print_json(v: &serde_json::Value) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(v)?);
    Ok(())
}
