//! From raw time-stamped streams to a field log at the machine's rate: validation,
//! pass splitting, alignment and resampling.
//!
//! * **Time order.** Each stream must be in non-decreasing time; a sample with the
//!   same time as its predecessor is dropped (counted), one going back is an error
//!   naming the stream and the time.
//! * **Passes.** With pass marks (a marker column or topic) pass k covers
//!   [mark_k, mark_{k+1}); samples before the first mark are dropped. Without marks the
//!   passes are found from the **returns to the start pose**: the start pose is the
//!   first angle sample; the arm has *left* once some joint is more than `leave_rad`
//!   from it, and a new pass begins at the first sample after that at which every
//!   joint is back within `return_rad`. So each pass starts at the start pose
//!   (usually at rest, as a pass of the paper does) and runs until the arm is back;
//!   a tail that never leaves the start pose again is dropped (counted).
//! * **Alignment.** Within a pass the output runs from t_lo = the latest first sample
//!   of the streams to t_hi = the earliest last sample: **no extrapolation**; samples
//!   outside [t_lo, t_hi] are dropped (counted).
//! * **Resampling** onto t_lo + i/rate (times in integer nanoseconds): joint angles,
//!   rates, tip positions and forces by **linear interpolation** between the two
//!   samples around the grid time (exact where a sample lies on the grid, exact for a
//!   signal linear in time); valve commands by **zero-order hold**, the latest command
//!   at or before the grid time, which is what the valve received from a controller
//!   that holds its output between updates.
//! * **Gaps** longer than 3 output periods inside a pass are reported (interpolated
//!   across, not filled with anything else).

use std::path::{Path, PathBuf};

use iterdig_io::{FieldLog, PassLog};

use crate::LogError;

/// A stream of samples with N values each, times in nanoseconds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series<const N: usize> {
    /// Column or topic name, for messages.
    pub name: String,
    /// Sample times, ns.
    pub t_ns: Vec<i64>,
    /// Values.
    pub v: Vec<[f64; N]>,
}

impl<const N: usize> Series<N> {
    /// An empty named stream.
    pub fn named(name: impl Into<String>) -> Self {
        Series {
            name: name.into(),
            t_ns: Vec::new(),
            v: Vec::new(),
        }
    }

    /// Appends a sample.
    pub fn push(&mut self, t_ns: i64, v: [f64; N]) {
        self.t_ns.push(t_ns);
        self.v.push(v);
    }
}

/// Everything an importer read, before resampling.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawLog {
    /// Joint angles [boom, stick, bucket], rad.
    pub angles: Series<3>,
    /// Joint rates, rad/s, if logged.
    pub rates: Option<Series<3>>,
    /// Valve commands, normalised.
    pub commands: Series<3>,
    /// Tip position [x, z], m, if logged.
    pub tip: Option<Series<2>>,
    /// Soil force [fx, fz], N, if logged.
    pub soil_force: Option<Series<2>>,
    /// Pass marks: (name, start times in ns), if the source has them.
    pub pass_marks: Option<(String, Vec<i64>)>,
}

/// Thresholds of the start-pose pass detection (module doc), rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartPoseRule {
    /// Distance (max over joints) beyond which the arm has left the start pose.
    pub leave_rad: f64,
    /// Distance within which it is back.
    pub return_rad: f64,
}

impl Default for StartPoseRule {
    fn default() -> Self {
        StartPoseRule {
            leave_rad: 3f64.to_radians(),
            return_rad: 1f64.to_radians(),
        }
    }
}

/// What an import kept and dropped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportReport {
    /// How the passes were found.
    pub split: String,
    /// Output rate, Hz.
    pub rate_hz: f64,
    /// Samples per pass written.
    pub pass_samples: Vec<usize>,
    /// Per stream: (name, samples read, samples inside the kept windows).
    pub streams: Vec<(String, usize, usize)>,
    /// Human-readable notes: dropped samples, passes, gaps.
    pub notes: Vec<String>,
}

impl std::fmt::Display for ImportReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let total: usize = self.pass_samples.iter().sum();
        writeln!(
            f,
            "{} passes, {} samples at {} Hz; passes split by {}",
            self.pass_samples.len(),
            total,
            self.rate_hz,
            self.split
        )?;
        for (name, read, used) in &self.streams {
            writeln!(
                f,
                "  {name}: {read} samples read, {used} inside the passes, {} dropped",
                read - used
            )?;
        }
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        Ok(())
    }
}

fn secs(t_ns: i64) -> f64 {
    t_ns as f64 * 1e-9
}

/// Drops repeated times, rejects times going back; returns the cleaned stream and
/// the number dropped.
fn clean<const N: usize>(path: &Path, s: &Series<N>) -> Result<(Series<N>, usize), LogError> {
    let mut out = Series::named(s.name.clone());
    let mut dropped = 0;
    for (k, (&t, v)) in s.t_ns.iter().zip(&s.v).enumerate() {
        if let Some(&prev) = out.t_ns.last() {
            if t == prev {
                dropped += 1;
                continue;
            }
            if t < prev {
                return Err(LogError::Stream {
                    path: path.to_path_buf(),
                    stream: s.name.clone(),
                    time_s: secs(t),
                    reason: format!(
                        "sample {} goes back in time (previous sample at {:.6} s); a log must be in time order",
                        k + 1,
                        secs(prev)
                    ),
                });
            }
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(LogError::Stream {
                path: path.to_path_buf(),
                stream: s.name.clone(),
                time_s: secs(t),
                reason: format!("sample {} holds a non-finite value {v:?}", k + 1),
            });
        }
        out.push(t, *v);
    }
    Ok((out, dropped))
}

/// Pass start times from the returns to the start pose (module doc).
fn start_pose_passes(angles: &Series<3>, rule: &StartPoseRule) -> (Vec<i64>, Option<i64>) {
    let Some(q0) = angles.v.first() else {
        return (Vec::new(), None);
    };
    let dist = |q: &[f64; 3]| (0..3).map(|j| (q[j] - q0[j]).abs()).fold(0.0, f64::max);
    let mut starts = vec![angles.t_ns[0]];
    let mut away = false;
    for (t, q) in angles.t_ns.iter().zip(&angles.v) {
        let d = dist(q);
        if !away && d > rule.leave_rad {
            away = true;
        } else if away && d <= rule.return_rad {
            away = false;
            starts.push(*t);
        }
    }
    // A last "pass" that never leaves the start pose is a tail at rest: drop it.
    let tail = if !away && starts.len() > 1 {
        let last = *starts.last().expect("non-empty");
        let moved = angles
            .t_ns
            .iter()
            .zip(&angles.v)
            .any(|(t, q)| *t >= last && dist(q) > rule.leave_rad);
        (!moved).then(|| starts.pop().expect("non-empty"))
    } else {
        None
    };
    (starts, tail)
}

/// Index range of the samples with a ≤ t < b.
fn window(t: &[i64], a: i64, b: i64) -> std::ops::Range<usize> {
    t.partition_point(|&x| x < a)..t.partition_point(|&x| x < b)
}

/// How a stream is read between its samples.
#[derive(Clone, Copy, PartialEq)]
enum Between {
    /// Linear interpolation (angles, rates, tip, force).
    Linear,
    /// Zero-order hold: the latest sample at or before the time (commands).
    Hold,
}

/// A (cleaned, increasing) stream at increasing grid times, read `between` samples.
fn resample<const N: usize>(
    s: &Series<N>,
    r: std::ops::Range<usize>,
    grid: &[i64],
    between: Between,
) -> Vec<[f64; N]> {
    let (t, v) = (&s.t_ns[r.clone()], &s.v[r]);
    let mut k = 0;
    grid.iter()
        .map(|&g| {
            while k + 1 < t.len() && t[k + 1] <= g {
                k += 1;
            }
            if between == Between::Hold || t[k] == g || k + 1 == t.len() {
                v[k]
            } else {
                let w = (g - t[k]) as f64 / (t[k + 1] - t[k]) as f64;
                std::array::from_fn(|j| v[k][j] + (v[k + 1][j] - v[k][j]) * w)
            }
        })
        .collect()
}

fn largest_gap(t: &[i64]) -> i64 {
    t.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0)
}

/// Resamples, aligns and splits `raw` into a field log at `rate_hz` (module doc).
/// `path` names the source in errors.
pub fn assemble(
    path: &Path,
    raw: &RawLog,
    rate_hz: f64,
    rule: &StartPoseRule,
) -> Result<(FieldLog, ImportReport), LogError> {
    let stream_err = |stream: &str, t: i64, reason: String| LogError::Stream {
        path: PathBuf::from(path),
        stream: stream.to_string(),
        time_s: secs(t),
        reason,
    };
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(stream_err(
            "rate",
            0,
            format!("output rate {rate_hz} Hz is not > 0"),
        ));
    }
    let mut report = ImportReport {
        rate_hz,
        ..ImportReport::default()
    };
    let (angles, d_a) = clean(path, &raw.angles)?;
    let (commands, d_c) = clean(path, &raw.commands)?;
    let opt3 = |s: &Option<Series<3>>| -> Result<Option<Series<3>>, LogError> {
        Ok(s.as_ref().map(|s| clean(path, s)).transpose()?.map(|c| c.0))
    };
    let opt2 = |s: &Option<Series<2>>| -> Result<Option<Series<2>>, LogError> {
        Ok(s.as_ref().map(|s| clean(path, s)).transpose()?.map(|c| c.0))
    };
    let rates = opt3(&raw.rates)?;
    let tip = opt2(&raw.tip)?;
    let soil = opt2(&raw.soil_force)?;
    for (name, n) in [(&angles.name, d_a), (&commands.name, d_c)] {
        if n > 0 {
            report
                .notes
                .push(format!("{name}: {n} samples with a repeated time dropped"));
        }
    }
    for (name, s) in [
        (&angles.name, angles.t_ns.len()),
        (&commands.name, commands.t_ns.len()),
    ] {
        if s == 0 {
            return Err(stream_err(name, 0, "no sample".to_string()));
        }
    }

    // Pass windows [start_k, start_{k+1}) (the last one up to a dropped tail).
    let mut tail_at = i64::MAX;
    let starts: Vec<i64> = match &raw.pass_marks {
        Some((name, marks)) if !marks.is_empty() => {
            if let Some(w) = marks.windows(2).find(|w| w[1] <= w[0]) {
                return Err(stream_err(
                    name,
                    w[1],
                    format!(
                        "pass mark not after the previous one at {:.6} s",
                        secs(w[0])
                    ),
                ));
            }
            report.split = format!("the pass marks of `{name}` ({} marks)", marks.len());
            marks.clone()
        }
        _ => {
            let (s, tail) = start_pose_passes(&angles, rule);
            report.split = format!(
                "returns to the start pose (left beyond {:.2}°, back within {:.2}°)",
                rule.leave_rad.to_degrees(),
                rule.return_rad.to_degrees()
            );
            if let Some(t) = tail {
                tail_at = t;
                report.notes.push(format!(
                    "rest at the start pose after {:.3} s dropped (no further pass)",
                    secs(t)
                ));
            }
            s
        }
    };
    let end_of = |k: usize| -> i64 { starts.get(k + 1).copied().unwrap_or(tail_at) };

    let mut used_a = 0;
    let mut used_c = 0;
    let mut log = FieldLog::default();
    let period_ns = 1e9 / rate_hz;
    for (k, &a) in starts.iter().enumerate() {
        let b = end_of(k);
        let ra = window(&angles.t_ns, a, b);
        let rc = window(&commands.t_ns, a, b);
        let mut ranges: Vec<(&str, &[i64])> = vec![
            (&angles.name, &angles.t_ns[ra.clone()]),
            (&commands.name, &commands.t_ns[rc.clone()]),
        ];
        let ro3 = |s: &Option<Series<3>>| s.as_ref().map(|s| window(&s.t_ns, a, b));
        let ro2 = |s: &Option<Series<2>>| s.as_ref().map(|s| window(&s.t_ns, a, b));
        let (rr, rt, rs) = (ro3(&rates), ro2(&tip), ro2(&soil));
        if let (Some(s), Some(r)) = (&rates, &rr) {
            ranges.push((&s.name, &s.t_ns[r.clone()]));
        }
        if let (Some(s), Some(r)) = (&tip, &rt) {
            ranges.push((&s.name, &s.t_ns[r.clone()]));
        }
        if let (Some(s), Some(r)) = (&soil, &rs) {
            ranges.push((&s.name, &s.t_ns[r.clone()]));
        }
        if let Some((name, _)) = ranges.iter().find(|(_, t)| t.is_empty()) {
            report.notes.push(format!(
                "pass window from {:.3} s dropped: no `{name}` sample in it",
                secs(a)
            ));
            continue;
        }
        let t_lo = ranges.iter().map(|(_, t)| t[0]).max().expect("non-empty");
        let t_hi = ranges
            .iter()
            .map(|(_, t)| *t.last().expect("non-empty"))
            .min()
            .expect("non-empty");
        if t_hi < t_lo {
            report.notes.push(format!(
                "pass window from {:.3} s dropped: its streams do not overlap in time",
                secs(a)
            ));
            continue;
        }
        let n = ((t_hi - t_lo) as f64 / period_ns + 1e-9).floor() as usize + 1;
        let grid: Vec<i64> = (0..n)
            .map(|i| t_lo + (i as f64 * period_ns).round() as i64)
            .collect();
        if n < 2 {
            report.notes.push(format!(
                "pass window from {:.3} s dropped: shorter than two output samples",
                secs(a)
            ));
            continue;
        }
        let t_end = *grid.last().expect("n >= 2");
        for (name, t) in &ranges {
            let inside: Vec<i64> = t
                .iter()
                .copied()
                .filter(|&x| x >= t_lo && x <= t_end)
                .collect();
            let gap = largest_gap(&inside);
            if gap as f64 > 3.0 * period_ns {
                report.notes.push(format!(
                    "pass {}: `{name}` has a gap of {:.3} s (interpolated across)",
                    log.passes.len() + 1,
                    secs(gap)
                ));
            }
        }
        // The samples the resampling reads: from the last one at or before t_lo to
        // the first one at or after t_end (both exist: t_lo and t_end lie inside
        // every stream's span).
        let sub = |t: &[i64], r: &std::ops::Range<usize>| {
            let w = &t[r.clone()];
            let lo = w.partition_point(|&x| x <= t_lo) - 1;
            let hi = (w.partition_point(|&x| x < t_end) + 1).min(w.len());
            r.start + lo..r.start + hi
        };
        let inside = |t: &[i64], r: &std::ops::Range<usize>| {
            t[r.clone()]
                .iter()
                .filter(|&&x| x >= t_lo && x <= t_end)
                .count()
        };
        used_a += inside(&angles.t_ns, &ra);
        used_c += inside(&commands.t_ns, &rc);
        let mut p = PassLog::new(rates.is_some(), tip.is_some(), soil.is_some());
        p.dt = 1.0 / rate_hz;
        p.time = (0..n).map(|i| i as f64 / rate_hz).collect();
        p.q = resample(&angles, sub(&angles.t_ns, &ra), &grid, Between::Linear);
        p.u = resample(&commands, sub(&commands.t_ns, &rc), &grid, Between::Hold);
        if let (Some(s), Some(r)) = (&rates, &rr) {
            p.qd = Some(resample(s, sub(&s.t_ns, r), &grid, Between::Linear));
        }
        if let (Some(s), Some(r)) = (&tip, &rt) {
            p.tip = Some(resample(s, sub(&s.t_ns, r), &grid, Between::Linear));
        }
        if let (Some(s), Some(r)) = (&soil, &rs) {
            p.soil_force = Some(resample(s, sub(&s.t_ns, r), &grid, Between::Linear));
        }
        report.pass_samples.push(n);
        log.passes.push(p);
    }
    if log.passes.is_empty() {
        return Err(stream_err(
            &angles.name,
            angles.t_ns[0],
            "no pass left after alignment (the angle and command streams do not overlap in any pass window)".to_string(),
        ));
    }
    report
        .streams
        .push((angles.name.clone(), raw.angles.t_ns.len(), used_a));
    report
        .streams
        .push((commands.name.clone(), raw.commands.t_ns.len(), used_c));
    Ok((log, report))
}
