//! The per-pass FIELD LOG format (joint motion, valve commands and optional extras
//! recorded at a fixed rate during field trials or simulated ones) and the TERRAIN profile
//! file written alongside it. `iterdig dataset extract` turns a field log into a
//! disturbance dataset with eq. (11) of Maeda & Rye (2012), `u_dist = u − F·y`.
//!
//! Field-log columns (units): `pass, time_s` (s), `q_boom, q_stick, q_bucket` (rad),
//! `qd_boom, qd_stick, qd_bucket` (rad/s), `u_boom, u_stick, u_bucket` (normalised valve
//! command), `tip_x, tip_z` (m), `soil_fx, soil_fz` (N). For reading, only
//! [`FIELD_LOG_REQUIRED`] must be present, in any order; the optional groups `qd_*`,
//! `tip_*`, `soil_*` are all-or-none; unknown extra columns are allowed and ignored (they
//! are not even parsed), so a real machine's log with more channels reads as is. Pass
//! and time rules, and the optional rate line `# sample_rate_hz = R` before the header
//! (100 Hz without it), are those of the dataset format. See `docs/formats.md`.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::atomic::write_atomic_with;
use crate::table::{
    check_times, parse_finite, parse_pass, rate_line, same_sample_period, sample_rate_of_period,
    CsvFile, PassClock,
};
use crate::{IoError, DEFAULT_SAMPLE_PERIOD_S};

/// All columns of a field log, in the order they are written.
pub const FIELD_LOG_COLUMNS: [&str; 15] = [
    "pass",
    "time_s",
    "q_boom",
    "q_stick",
    "q_bucket",
    "qd_boom",
    "qd_stick",
    "qd_bucket",
    "u_boom",
    "u_stick",
    "u_bucket",
    "tip_x",
    "tip_z",
    "soil_fx",
    "soil_fz",
];
/// Columns a field log must have (any order).
pub const FIELD_LOG_REQUIRED: [&str; 8] = [
    "pass", "time_s", "q_boom", "q_stick", "q_bucket", "u_boom", "u_stick", "u_bucket",
];
/// Header of a terrain-profile file.
pub const TERRAIN_HEADER: &str = "pass,x_m,z_m,state";

// Column indices into FIELD_LOG_COLUMNS: pass, time, then groups of three joints
// (q, qd, u) and of two axes (tip, soil force), each the first of its group.
const PASS: usize = 0;
const TIME: usize = PASS + 1;
const Q: usize = TIME + 1;
const QD: usize = Q + 3;
const U: usize = QD + 3;
const TIP: usize = U + 3;
const SOIL: usize = TIP + 2;
const _: () = assert!(SOIL + 2 == FIELD_LOG_COLUMNS.len());
/// Optional groups: (first column index, width).
const GROUPS: [(usize, usize); 3] = [(QD, 3), (TIP, 2), (SOIL, 2)];

/// One pass of a field log, sampled every `dt` from t = 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PassLog {
    /// Sample period, s: 1/R of the file's rate line, 0.01 without it (every pass of a
    /// file has the same).
    pub dt: f64,
    /// Sample times as recorded, s (`time[i] ≈ i·dt`).
    pub time: Vec<f64>,
    /// Joint angles `[boom, stick, bucket]`, rad.
    pub q: Vec<[f64; 3]>,
    /// Joint velocities, rad/s, if logged.
    pub qd: Option<Vec<[f64; 3]>>,
    /// Valve commands `[boom, stick, bucket]`, normalised.
    pub u: Vec<[f64; 3]>,
    /// Bucket-tip position `[x, z]`, m, if logged.
    pub tip: Option<Vec<[f64; 2]>>,
    /// Soil reaction force on the bucket `[fx, fz]`, N, if logged.
    pub soil_force: Option<Vec<[f64; 2]>>,
}

impl PassLog {
    /// An empty pass at the default 100 Hz with the given optional channels (set
    /// [`PassLog::dt`] for another rate).
    pub fn new(with_qd: bool, with_tip: bool, with_soil_force: bool) -> Self {
        Self {
            dt: DEFAULT_SAMPLE_PERIOD_S,
            time: Vec::new(),
            q: Vec::new(),
            qd: with_qd.then(Vec::new),
            u: Vec::new(),
            tip: with_tip.then(Vec::new),
            soil_force: with_soil_force.then(Vec::new),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when the pass holds no sample.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

/// A field log: its passes in order (pass `k + 1` is `passes[k]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FieldLog {
    /// Passes, numbered from 1 in the file.
    pub passes: Vec<PassLog>,
}

/// One point of a terrain profile: the surface height `z_m` at `x_m` after pass `pass`
/// (pass 0 = the initial terrain), with a free-form soil-state label.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TerrainRow {
    /// Pass after which the profile was taken (0 = before the first pass).
    pub pass: u32,
    /// Horizontal position, m (strictly increasing within a pass).
    pub x_m: f64,
    /// Surface height, m.
    pub z_m: f64,
    /// Soil state at this point, a label without commas, quotes, line breaks or
    /// surrounding spaces; iterdig writes `undisturbed`, `loose`, `compacted` (the soil
    /// crate's `SoilState` in lowercase), other labels are accepted.
    pub state: String,
}

/// Reads and validates a field log (see the module doc for the columns).
///
/// Rejected, with file, line and reason: empty file, missing required column,
/// duplicated known column, incomplete optional group, header without data rows,
/// wrong field count, unparsable or non-finite number in a known column, and the
/// pass/time rules of the dataset format.
pub fn read_field_log(path: impl AsRef<Path>) -> Result<FieldLog, IoError> {
    parse_field_log(CsvFile::open(path.as_ref())?)
}

/// [`read_field_log`] from any byte source, with the same rules and size limit;
/// `path` names the source in messages.
pub fn read_field_log_from(
    source: impl std::io::Read + 'static,
    path: impl AsRef<Path>,
) -> Result<FieldLog, IoError> {
    parse_field_log(CsvFile::from_reader(Box::new(source), path.as_ref()))
}

fn parse_field_log(mut csv: CsvFile) -> Result<FieldLog, IoError> {
    let (rate, hline, header) = csv.rate_and_header(&FIELD_LOG_COLUMNS.join(","))?;
    let map = column_map(&header).map_err(|r| csv.err(hline, r))?;
    let header_text = header.join(",");
    let has = |g: usize| map[g].is_some();
    let (with_qd, with_tip, with_soil) = (has(QD), has(TIP), has(SOIL));

    let mut clock = PassClock::new(1, &rate);
    let mut log = FieldLog::default();
    let mut last_line = hline;
    while let Some(line) = csv.next_record()? {
        last_line = line;
        csv.expect_fields(line, header.len(), &header_text)?;
        let rec = &csv.rec;
        let field = |k: usize| &rec[map[k].expect("column present")];
        let num = |k: usize| parse_finite(field(k), FIELD_LOG_COLUMNS[k]);
        let parsed = (|| -> Result<_, String> {
            let pass = parse_pass(field(PASS))?;
            let time = num(TIME)?;
            let q = [num(Q)?, num(Q + 1)?, num(Q + 2)?];
            let u = [num(U)?, num(U + 1)?, num(U + 2)?];
            let qd = if with_qd {
                Some([num(QD)?, num(QD + 1)?, num(QD + 2)?])
            } else {
                None
            };
            let tip = if with_tip {
                Some([num(TIP)?, num(TIP + 1)?])
            } else {
                None
            };
            let soil = if with_soil {
                Some([num(SOIL)?, num(SOIL + 1)?])
            } else {
                None
            };
            let new_pass = clock.advance(pass, field(TIME), time)?;
            Ok((new_pass, time, q, u, qd, tip, soil))
        })();
        let (new_pass, time, q, u, qd, tip, soil) = parsed.map_err(|r| csv.err(line, r))?;
        if new_pass {
            let mut p = PassLog::new(with_qd, with_tip, with_soil);
            p.dt = 1.0 / rate.hz;
            log.passes.push(p);
        }
        let p = log.passes.last_mut().expect("a pass was opened");
        p.time.push(time);
        p.q.push(q);
        p.u.push(u);
        if let (Some(v), Some(x)) = (p.qd.as_mut(), qd) {
            v.push(x);
        }
        if let (Some(v), Some(x)) = (p.tip.as_mut(), tip) {
            v.push(x);
        }
        if let (Some(v), Some(x)) = (p.soil_force.as_mut(), soil) {
            v.push(x);
        }
    }
    if log.passes.is_empty() {
        return Err(csv.err(
            last_line + 1,
            "no data rows after the header (a field log needs at least one sample)",
        ));
    }
    Ok(log)
}

/// Maps each known column to its position in the header.
fn column_map(header: &[String]) -> Result<[Option<usize>; FIELD_LOG_COLUMNS.len()], String> {
    let mut map = [None; FIELD_LOG_COLUMNS.len()];
    for (i, name) in header.iter().enumerate() {
        if let Some(k) = FIELD_LOG_COLUMNS.iter().position(|c| c == name) {
            if let Some(first) = map[k] {
                return Err(format!(
                    "column `{name}` appears twice (columns {} and {})",
                    first + 1,
                    i + 1
                ));
            }
            map[k] = Some(i);
        }
    }
    let missing: Vec<&str> = FIELD_LOG_REQUIRED
        .iter()
        .copied()
        .filter(|c| !header.iter().any(|h| h == c))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "missing required column(s) `{}` (required, any order: `{}`)",
            missing.join("`, `"),
            FIELD_LOG_REQUIRED.join(",")
        ));
    }
    for (start, width) in GROUPS {
        let cols = &FIELD_LOG_COLUMNS[start..start + width];
        let present: Vec<&str> = (start..start + width)
            .filter(|&k| map[k].is_some())
            .map(|k| FIELD_LOG_COLUMNS[k])
            .collect();
        if !present.is_empty() && present.len() < width {
            let absent: Vec<&str> = cols
                .iter()
                .copied()
                .filter(|c| !present.contains(c))
                .collect();
            return Err(format!(
                "incomplete optional columns: `{}` present but `{}` missing (give all of `{}` or none)",
                present.join("`, `"),
                absent.join("`, `"),
                cols.join(",")
            ));
        }
    }
    Ok(map)
}

/// Checks that a field log can be written; returns which optional groups it has and
/// the sample rate, Hz.
fn validate_log(log: &FieldLog) -> Result<([bool; 3], f64), String> {
    let first = log.passes.first().ok_or("field log has no pass")?;
    let groups = [
        first.qd.is_some(),
        first.tip.is_some(),
        first.soil_force.is_some(),
    ];
    for (k, p) in log.passes.iter().enumerate() {
        let pass = k + 1;
        if !same_sample_period(p.dt, first.dt) {
            return Err(format!(
                "pass {pass}: dt = {} s but pass 1 has dt = {} s; all passes of a log share one rate",
                p.dt, first.dt
            ));
        }
        let rate = sample_rate_of_period(p.dt).map_err(|r| format!("pass {pass}: {r}"))?;
        let n = p.time.len();
        if n == 0 {
            return Err(format!("pass {pass} has no sample"));
        }
        let here = [p.qd.is_some(), p.tip.is_some(), p.soil_force.is_some()];
        if here != groups {
            return Err(format!(
                "pass {pass} has optional channels (qd, tip, soil_force) = {here:?} but pass 1 has {groups:?}; all passes must log the same columns"
            ));
        }
        let lens = [
            ("q", p.q.len()),
            ("u", p.u.len()),
            ("qd", p.qd.as_ref().map_or(n, Vec::len)),
            ("tip", p.tip.as_ref().map_or(n, Vec::len)),
            ("soil_force", p.soil_force.as_ref().map_or(n, Vec::len)),
        ];
        for (name, len) in lens {
            if len != n {
                return Err(format!(
                    "pass {pass}: {name} has {len} samples but time has {n}"
                ));
            }
        }
        check_times(&p.time, rate).map_err(|r| format!("pass {pass}: {r}"))?;
        let finite3 = |v: &[[f64; 3]]| v.iter().flatten().all(|x| x.is_finite());
        let finite2 = |v: &[[f64; 2]]| v.iter().flatten().all(|x| x.is_finite());
        let all_finite = finite3(&p.q)
            && finite3(&p.u)
            && p.qd.as_deref().into_iter().all(finite3)
            && p.tip.as_deref().into_iter().all(finite2)
            && p.soil_force.as_deref().into_iter().all(finite2);
        if !all_finite {
            return Err(format!("pass {pass} holds a non-finite value"));
        }
    }
    let rate = sample_rate_of_period(first.dt)?;
    Ok((groups, rate))
}

/// Writes a field log atomically: the required columns plus the optional groups the
/// passes carry, in the order of [`FIELD_LOG_COLUMNS`]; floats in shortest round-trip
/// form (rewrite is byte-identical); a rate other than 100 Hz is stated by a first line
/// `# sample_rate_hz = R`. Fails without touching `path` if the passes do not share one
/// usable sample period, or a pass is empty, has inconsistent lengths, times off the grid, a non-finite value, or
/// optional channels that differ from pass 1's.
pub fn write_field_log(path: impl AsRef<Path>, log: &FieldLog) -> Result<(), IoError> {
    let path = path.as_ref();
    let ([with_qd, with_tip, with_soil], rate) =
        validate_log(log).map_err(|r| IoError::invalid(path, r))?;
    let included = |k: usize| match k {
        QD..U => with_qd,
        TIP..SOIL => with_tip,
        SOIL.. => with_soil,
        _ => true,
    };
    let header: Vec<&str> = (0..FIELD_LOG_COLUMNS.len())
        .filter(|&k| included(k))
        .map(|k| FIELD_LOG_COLUMNS[k])
        .collect();
    write_atomic_with(path, |w: &mut dyn Write| {
        if let Some(r) = rate_line(rate) {
            writeln!(w, "{r}")?;
        }
        writeln!(w, "{}", header.join(","))?;
        let mut line = String::with_capacity(256);
        for (k, p) in log.passes.iter().enumerate() {
            for i in 0..p.len() {
                line.clear();
                let _ = write!(line, "{},{}", k + 1, p.time[i]);
                for x in p.q[i] {
                    let _ = write!(line, ",{x}");
                }
                if let Some(qd) = &p.qd {
                    for x in qd[i] {
                        let _ = write!(line, ",{x}");
                    }
                }
                for x in p.u[i] {
                    let _ = write!(line, ",{x}");
                }
                if let Some(tip) = &p.tip {
                    for x in tip[i] {
                        let _ = write!(line, ",{x}");
                    }
                }
                if let Some(f) = &p.soil_force {
                    for x in f[i] {
                        let _ = write!(line, ",{x}");
                    }
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
        }
        Ok(())
    })
}

/// Reads and validates a terrain-profile file `pass,x_m,z_m,state`: passes from 0,
/// consecutive and non-decreasing; `x_m` strictly increasing within a pass; finite
/// numbers; non-empty state. Errors carry file, line and reason.
pub fn read_terrain(path: impl AsRef<Path>) -> Result<Vec<TerrainRow>, IoError> {
    parse_terrain(CsvFile::open(path.as_ref())?)
}

/// [`read_terrain`] from any byte source; `path` names the source in messages.
pub fn read_terrain_from(
    source: impl std::io::Read + 'static,
    path: impl AsRef<Path>,
) -> Result<Vec<TerrainRow>, IoError> {
    parse_terrain(CsvFile::from_reader(Box::new(source), path.as_ref()))
}

fn parse_terrain(mut csv: CsvFile) -> Result<Vec<TerrainRow>, IoError> {
    let (hline, header) = csv.header(TERRAIN_HEADER)?;
    if header.join(",") != TERRAIN_HEADER {
        return Err(csv.err(
            hline,
            format!(
                "header `{}` but expected exactly `{TERRAIN_HEADER}`",
                header.join(",")
            ),
        ));
    }
    let mut rows: Vec<TerrainRow> = Vec::new();
    let mut last_line = hline;
    while let Some(line) = csv.next_record()? {
        last_line = line;
        csv.expect_fields(line, 4, TERRAIN_HEADER)?;
        let rec = &csv.rec;
        let row = (|| -> Result<TerrainRow, String> {
            let pass = parse_pass(&rec[0])?;
            let pass = u32::try_from(pass).map_err(|_| format!("pass = {pass} is too large"))?;
            let row = TerrainRow {
                pass,
                x_m: parse_finite(&rec[1], "x_m")?,
                z_m: parse_finite(&rec[2], "z_m")?,
                state: rec[3].to_string(),
            };
            check_terrain_step(rows.last(), &row)?;
            Ok(row)
        })()
        .map_err(|r| csv.err(line, r))?;
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(csv.err(
            last_line + 1,
            "no data rows after the header (a terrain file needs at least the initial profile, pass 0)",
        ));
    }
    Ok(rows)
}

/// The sequencing and content rules of terrain rows, given the previous row.
fn check_terrain_step(prev: Option<&TerrainRow>, row: &TerrainRow) -> Result<(), String> {
    let s = &row.state;
    if s.is_empty() {
        return Err("state is empty".into());
    }
    if s.trim() != s || s.contains([',', '"', '\n', '\r']) {
        return Err(format!(
            "state `{s}` must not contain commas, quotes, line breaks or surrounding spaces"
        ));
    }
    match prev {
        None if row.pass != 0 => Err(format!(
            "pass = {} but the first profile must be pass 0 (the initial terrain)",
            row.pass
        )),
        None => Ok(()),
        Some(p) if row.pass == p.pass => {
            if row.x_m > p.x_m {
                Ok(())
            } else {
                Err(format!(
                    "x_m = {} is not greater than the previous x_m {} (pass {}): points must be sorted by increasing x",
                    row.x_m, p.x_m, row.pass
                ))
            }
        }
        Some(p) if row.pass == p.pass + 1 => Ok(()),
        Some(p) if row.pass < p.pass => Err(format!(
            "pass = {} after pass {}: pass numbers must not go backwards",
            row.pass, p.pass
        )),
        Some(p) => Err(format!(
            "pass = {} after pass {}: passes must be consecutive (pass {} is missing)",
            row.pass,
            p.pass,
            p.pass + 1
        )),
    }
}

/// Writes a terrain-profile file atomically (shortest round-trip floats). Fails
/// without touching `path` if the rows break the rules of [`read_terrain`].
pub fn write_terrain(path: impl AsRef<Path>, rows: &[TerrainRow]) -> Result<(), IoError> {
    let path = path.as_ref();
    if rows.is_empty() {
        return Err(IoError::invalid(path, "no terrain row to write"));
    }
    for (i, row) in rows.iter().enumerate() {
        if !row.x_m.is_finite() || !row.z_m.is_finite() {
            return Err(IoError::invalid(
                path,
                format!(
                    "row {i}: x_m = {}, z_m = {} must be finite",
                    row.x_m, row.z_m
                ),
            ));
        }
        let prev = i.checked_sub(1).map(|j| &rows[j]);
        check_terrain_step(prev, row)
            .map_err(|r| IoError::invalid(path, format!("row {i}: {r}")))?;
    }
    write_atomic_with(path, |w: &mut dyn Write| {
        writeln!(w, "{TERRAIN_HEADER}")?;
        for r in rows {
            writeln!(w, "{},{},{},{}", r.pass, r.x_m, r.z_m, r.state)?;
        }
        Ok(())
    })
}
