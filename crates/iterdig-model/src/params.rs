//! Immutable parameters of the excavator arm and its hydraulics.
//!
//! These structs mirror the tables of a machine TOML file (`configs/pc05.toml`):
//! every field is SI unless its key says otherwise (`*_deg` keys are degrees and
//! are converted once, here). Each struct has a `validate` method that reports every
//! non-physical value with its key, value and expected range, so the CLI can print a
//! message a user can act on.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A rejected parameter: dotted key (as in the TOML file), the value, the expectation.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamIssue {
    /// Dotted key, e.g. `links.boom.mass`.
    pub key: String,
    /// The offending value as written.
    pub value: String,
    /// Human-readable expected range, e.g. `> 0 kg`.
    pub expected: String,
}

impl std::fmt::Display for ParamIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "key `{}` = {} is out of range: expected {}",
            self.key, self.value, self.expected
        )
    }
}

/// Collects parameter issues while validating nested structs.
#[derive(Default, Debug)]
pub struct Checker {
    /// Every issue found so far.
    pub issues: Vec<ParamIssue>,
}

impl Checker {
    /// Requires `lo < v < hi` (use infinities for one-sided ranges) and finiteness.
    pub fn open(&mut self, key: &str, v: f64, lo: f64, hi: f64, unit: &str) {
        if !(v.is_finite() && v > lo && v < hi) {
            self.push(key, v, &range_text("(", lo, hi, ")", unit));
        }
    }

    /// Requires `lo <= v <= hi` and finiteness.
    pub fn closed(&mut self, key: &str, v: f64, lo: f64, hi: f64, unit: &str) {
        if !(v.is_finite() && v >= lo && v <= hi) {
            self.push(key, v, &range_text("[", lo, hi, "]", unit));
        }
    }

    /// Records an issue with a free-form expectation.
    pub fn push(&mut self, key: &str, v: impl std::fmt::Display, expected: &str) {
        self.issues.push(ParamIssue {
            key: key.to_string(),
            value: v.to_string(),
            expected: expected.to_string(),
        });
    }
}

fn range_text(open: &str, lo: f64, hi: f64, close: &str, unit: &str) -> String {
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    match (lo.is_finite(), hi.is_finite()) {
        (true, false) if open == "(" => format!("> {lo}{unit}"),
        (true, false) => format!(">= {lo}{unit}"),
        (false, true) if close == ")" => format!("< {hi}{unit}"),
        (false, true) => format!("<= {hi}{unit}"),
        _ => format!("in {open}{lo}, {hi}{close}{unit}"),
    }
}

/// One rigid link of the planar arm, in its own frame (x from its joint to the next
/// joint, or to the bucket tip for the bucket; z completing a right-handed planar frame).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LinkParams {
    /// Joint-to-joint (or joint-to-tip) length, m.
    pub length: f64,
    /// Mass including the share of cylinders and pins carried by the link, kg.
    pub mass: f64,
    /// Centre of mass [x, z] in the link frame, m.
    #[cfg_attr(feature = "serde", serde(deserialize_with = "exact_array"))]
    pub com: [f64; 2],
    /// Moment of inertia about the centre of mass, about the axis normal to the plane, kg·m².
    pub inertia_com: f64,
    /// Lower joint limit, degrees (converted to rad by [`LinkParams::q_min`]).
    pub q_min_deg: f64,
    /// Upper joint limit, degrees.
    pub q_max_deg: f64,
}

impl LinkParams {
    /// Lower joint limit, rad.
    pub fn q_min(&self) -> f64 {
        self.q_min_deg.to_radians()
    }
    /// Upper joint limit, rad.
    pub fn q_max(&self) -> f64 {
        self.q_max_deg.to_radians()
    }

    fn validate(&self, prefix: &str, c: &mut Checker) {
        c.open(&format!("{prefix}.length"), self.length, 0.0, 20.0, "m");
        c.open(&format!("{prefix}.mass"), self.mass, 0.0, 1e5, "kg");
        c.open(&format!("{prefix}.com[0]"), self.com[0], -20.0, 20.0, "m");
        c.open(&format!("{prefix}.com[1]"), self.com[1], -20.0, 20.0, "m");
        c.open(
            &format!("{prefix}.inertia_com"),
            self.inertia_com,
            0.0,
            1e6,
            "kg·m²",
        );
        c.closed(
            &format!("{prefix}.q_min_deg"),
            self.q_min_deg,
            -360.0,
            360.0,
            "deg",
        );
        c.closed(
            &format!("{prefix}.q_max_deg"),
            self.q_max_deg,
            -360.0,
            360.0,
            "deg",
        );
        if self.q_min_deg.is_finite()
            && self.q_max_deg.is_finite()
            && self.q_min_deg >= self.q_max_deg
        {
            c.push(
                &format!("{prefix}.q_max_deg"),
                self.q_max_deg,
                &format!("> q_min_deg = {} (limits inverted)", self.q_min_deg),
            );
        }
    }
}

/// The three links, boom → stick → bucket.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Links {
    /// Boom: joint q1 relative to the base (base x axis horizontal).
    pub boom: LinkParams,
    /// Stick (dipper arm): joint q2 relative to the boom.
    pub stick: LinkParams,
    /// Bucket: joint q3 relative to the stick; its x axis points to the bucket tip.
    pub bucket: LinkParams,
}

impl Links {
    /// Links in joint order.
    pub fn as_array(&self) -> [&LinkParams; 3] {
        [&self.boom, &self.stick, &self.bucket]
    }
}

/// Rigid-body arm: links and gravity.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ArmParams {
    /// Gravitational acceleration, m/s², acting along −z.
    pub gravity: f64,
    /// Link parameters.
    pub links: Links,
}

impl ArmParams {
    /// Appends every non-physical value to `c`.
    pub fn validate(&self, c: &mut Checker) {
        c.open("arm.gravity", self.gravity, 0.0, 100.0, "m/s²");
        for (name, l) in ["boom", "stick", "bucket"]
            .iter()
            .zip(self.links.as_array())
        {
            l.validate(&format!("arm.links.{name}"), c);
        }
    }
}

/// Mounting and size of one double-acting cylinder, and its friction.
///
/// The cylinder spans a pin triangle: one pin at distance `a` from the joint on the
/// parent link, the other at distance `b` on the child link; the angle between the
/// two pin rays at the joint is ψ(q) = ψ0 + direction·ratio·q. Its length is
/// l(q) = √(a² + b² − 2ab·cos ψ) and its moment arm dl/dq = direction·ratio·a·b·sin ψ / l.
/// `ratio` = 1 is a direct pin triangle (boom, stick); the bucket's four-bar linkage
/// is replaced by an equivalent lever with transmission ratio < 1 (documented in
/// `docs/model.md`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CylinderParams {
    /// Piston (bore) diameter, m.
    pub bore: f64,
    /// Rod diameter, m (< bore).
    pub rod: f64,
    /// Pin distance on the parent link from the joint, m.
    pub pin_a: f64,
    /// Pin distance on the child link from the joint, m.
    pub pin_b: f64,
    /// Triangle angle at q = 0, degrees.
    pub psi0_deg: f64,
    /// +1 when extending the cylinder increases q, −1 when it decreases q.
    pub direction: f64,
    /// Linkage transmission ratio dψ/dq (1 for a direct pin triangle).
    pub ratio: f64,
    /// Dead volume per chamber (end clearance and hose), m³.
    pub dead_volume: f64,
    /// Viscous friction coefficient, N·s/m.
    pub viscous: f64,
    /// Coulomb friction force, N.
    pub coulomb: f64,
    /// Velocity scale of the smoothed Coulomb friction, m/s.
    pub coulomb_velocity: f64,
    /// Valve flow gain K in Q = K·x·√Δp, m³/(s·√Pa), at full spool opening x = 1.
    pub valve_gain: f64,
    /// Spool dead band (overlap) d, normalised spool travel: the orifices open only
    /// for |x| > d, with opening |x| − d. Optional in the file, default 0 (critically
    /// centred valve); `iterdig identify` fits it.
    #[cfg_attr(feature = "serde", serde(default))]
    pub dead_band: f64,
}

impl CylinderParams {
    /// Cap-side piston area, m².
    pub fn area_cap(&self) -> f64 {
        std::f64::consts::PI * 0.25 * self.bore * self.bore
    }
    /// Rod-side annulus area, m².
    pub fn area_rod(&self) -> f64 {
        std::f64::consts::PI * 0.25 * (self.bore * self.bore - self.rod * self.rod)
    }

    fn validate(&self, prefix: &str, c: &mut Checker) {
        c.open(&format!("{prefix}.bore"), self.bore, 0.0, 1.0, "m");
        c.open(&format!("{prefix}.rod"), self.rod, 0.0, 1.0, "m");
        if self.rod.is_finite() && self.bore.is_finite() && self.rod >= self.bore {
            c.push(
                &format!("{prefix}.rod"),
                self.rod,
                &format!("< bore = {} m", self.bore),
            );
        }
        c.open(&format!("{prefix}.pin_a"), self.pin_a, 0.0, 10.0, "m");
        c.open(&format!("{prefix}.pin_b"), self.pin_b, 0.0, 10.0, "m");
        c.open(
            &format!("{prefix}.psi0_deg"),
            self.psi0_deg,
            0.0,
            180.0,
            "deg",
        );
        if self.direction != 1.0 && self.direction != -1.0 {
            c.push(&format!("{prefix}.direction"), self.direction, "+1 or -1");
        }
        c.open(&format!("{prefix}.ratio"), self.ratio, 0.0, 5.0, "");
        c.open(
            &format!("{prefix}.dead_volume"),
            self.dead_volume,
            0.0,
            0.1,
            "m³",
        );
        c.closed(
            &format!("{prefix}.viscous"),
            self.viscous,
            0.0,
            1e7,
            "N·s/m",
        );
        c.closed(&format!("{prefix}.coulomb"), self.coulomb, 0.0, 1e6, "N");
        c.open(
            &format!("{prefix}.coulomb_velocity"),
            self.coulomb_velocity,
            0.0,
            1.0,
            "m/s",
        );
        c.open(
            &format!("{prefix}.valve_gain"),
            self.valve_gain,
            0.0,
            1e-3,
            "m³/(s·√Pa)",
        );
        c.closed(&format!("{prefix}.dead_band"), self.dead_band, 0.0, 0.5, "");
    }
}

/// The three cylinders.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Cylinders {
    /// Boom cylinder.
    pub boom: CylinderParams,
    /// Stick cylinder.
    pub stick: CylinderParams,
    /// Bucket cylinder (through the equivalent linkage).
    pub bucket: CylinderParams,
}

impl Cylinders {
    /// Cylinders in joint order.
    pub fn as_array(&self) -> [&CylinderParams; 3] {
        [&self.boom, &self.stick, &self.bucket]
    }
}

/// Supply, fluid, servo-valves and end-of-stroke stops shared by all cylinders.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Deserialize, Serialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct HydraulicParams {
    /// Accumulator (supply) pressure, Pa.
    pub supply_pressure: f64,
    /// Tank (return) pressure, Pa.
    pub tank_pressure: f64,
    /// Effective bulk modulus of oil with entrained air and hose compliance, Pa.
    pub bulk_modulus: f64,
    /// Pressure drop below which orifice flow is blended to laminar, Pa.
    pub laminar_pressure: f64,
    /// Time constant of the spool-position loop inside the servo-valve, s.
    pub valve_time_constant: f64,
    /// End-of-stroke stop stiffness, N/m.
    pub stop_stiffness: f64,
    /// End-of-stroke stop damping, N·s/m.
    pub stop_damping: f64,
    /// Margin of cylinder stroke beyond the joint limits before the stop engages, m.
    pub stop_margin: f64,
    /// Cylinders, per joint.
    pub cylinders: Cylinders,
}

impl HydraulicParams {
    /// Appends every non-physical value to `c`.
    pub fn validate(&self, c: &mut Checker) {
        c.open(
            "hydraulics.supply_pressure",
            self.supply_pressure,
            0.0,
            1e9,
            "Pa",
        );
        c.closed(
            "hydraulics.tank_pressure",
            self.tank_pressure,
            0.0,
            if self.supply_pressure.is_finite() {
                self.supply_pressure * 0.5
            } else {
                f64::INFINITY
            },
            "Pa (at most half the supply pressure)",
        );
        c.open(
            "hydraulics.bulk_modulus",
            self.bulk_modulus,
            1e6,
            1e10,
            "Pa",
        );
        c.open(
            "hydraulics.laminar_pressure",
            self.laminar_pressure,
            0.0,
            1e7,
            "Pa",
        );
        c.open(
            "hydraulics.valve_time_constant",
            self.valve_time_constant,
            0.0,
            1.0,
            "s",
        );
        c.closed(
            "hydraulics.stop_stiffness",
            self.stop_stiffness,
            0.0,
            1e9,
            "N/m",
        );
        c.closed(
            "hydraulics.stop_damping",
            self.stop_damping,
            0.0,
            1e8,
            "N·s/m",
        );
        c.closed("hydraulics.stop_margin", self.stop_margin, 0.0, 1.0, "m");
        for (name, cyl) in ["boom", "stick", "bucket"]
            .iter()
            .zip(self.cylinders.as_array())
        {
            cyl.validate(&format!("hydraulics.cylinders.{name}"), c);
        }
    }
}

/// Deserializes a fixed-size array of numbers, requiring **exactly** `N` elements.
///
/// Serde's own `[f64; N]` stops after `N` elements and the TOML deserializer ignores the
/// rest, so `kp = [2.0, 4.0, 4.0, nan, "x"]` was silently truncated to three gains.
/// Every array of a machine, settings or soil file uses this instead
/// (`#[serde(deserialize_with = "iterdig_model::params::exact_array")]`); a wrong
/// length is reported as `expected exactly N numbers, found M` with the array's line.
#[cfg(feature = "serde")]
pub fn exact_array<'de, D, const N: usize>(d: D) -> Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    use serde::de::{Error, SeqAccess, Visitor};
    struct Exact<const N: usize>;
    impl<'de, const N: usize> Visitor<'de> for Exact<N> {
        type Value = [f64; N];
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "an array of exactly {N} numbers")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
            // Count every element first, whatever its type, so that a wrong length is
            // reported as such even when the extra elements are not numbers.
            let mut out = [0.0; N];
            let mut n = 0usize;
            let mut first_bad: Option<(usize, &'static str)> = None;
            while let Some(Element(v)) = seq.next_element::<Element>()? {
                match v {
                    Ok(x) if n < N => out[n] = x,
                    Ok(_) => {}
                    Err(kind) => {
                        first_bad.get_or_insert((n, kind));
                    }
                }
                n += 1;
            }
            if n != N {
                return Err(A::Error::custom(format_args!(
                    "expected exactly {N} numbers, found {n} elements"
                )));
            }
            match first_bad {
                Some((i, kind)) => Err(A::Error::custom(format_args!(
                    "element [{i}] is {kind}, expected a number"
                ))),
                None => Ok(out),
            }
        }
    }
    d.deserialize_seq(Exact::<N>)
}

/// One array element of any TOML type: the number, or what it is instead.
#[cfg(feature = "serde")]
struct Element(Result<f64, &'static str>);

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for Element {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{IgnoredAny, MapAccess, SeqAccess, Visitor};
        struct Any;
        impl<'de> Visitor<'de> for Any {
            type Value = Element;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("any value")
            }
            fn visit_f64<E>(self, v: f64) -> Result<Element, E> {
                Ok(Element(Ok(v)))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Element, E> {
                Ok(Element(Ok(v as f64)))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Element, E> {
                Ok(Element(Ok(v as f64)))
            }
            fn visit_bool<E>(self, _: bool) -> Result<Element, E> {
                Ok(Element(Err("a boolean")))
            }
            fn visit_str<E>(self, _: &str) -> Result<Element, E> {
                Ok(Element(Err("a string")))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Element, A::Error> {
                while seq.next_element::<IgnoredAny>()?.is_some() {}
                Ok(Element(Err("an array")))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Element, A::Error> {
                while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
                Ok(Element(Err("a table or date")))
            }
        }
        d.deserialize_any(Any)
    }
}

/// A TOML document that could not be deserialized: the 1-based line (0 when unknown),
/// the full dotted key concerned when it can be located (`vso.stick.w`,
/// `feedback.kp`), and the parser's message.
#[derive(Clone, Debug, PartialEq)]
pub struct TomlIssue {
    /// 1-based line of the offending item, 0 when unknown.
    pub line: usize,
    /// Full dotted key of the offending value (or unknown key), if located.
    pub key: Option<String>,
    /// The parser's message.
    pub message: String,
}

impl std::fmt::Display for TomlIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.key {
            Some(k) if !self.message.contains(&format!("`{k}`")) => {
                write!(f, "key `{k}`: {}", self.message)
            }
            _ => f.write_str(&self.message),
        }
    }
}

#[cfg(feature = "serde")]
impl TomlIssue {
    /// Locates a deserialization error of `text`: its line and its full dotted key.
    pub fn of(text: &str, err: &toml::de::Error) -> Self {
        let span = err.span();
        let line = span
            .as_ref()
            .map_or(0, |s| crate::toml_lines::line_of_offset(text, s.start));
        let key = span.and_then(|s| toml_key_at(text, s));
        TomlIssue {
            line,
            key,
            message: err.message().trim().to_string(),
        }
    }
}

/// The full dotted key (`vso.stick.w`, `arm.links.boom.com[2]`) of the innermost key or
/// value of `text` whose span covers `span`; `None` if the text does not parse or no
/// key covers it. Works for table headers, dotted keys and inline tables alike, since it
/// walks the parsed document rather than the lines.
#[cfg(feature = "serde")]
pub fn toml_key_at(text: &str, span: std::ops::Range<usize>) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    fn walk(
        table: &DeTable<'_>,
        prefix: &str,
        span: &std::ops::Range<usize>,
        best: &mut Option<(usize, String)>,
    ) {
        for (k, v) in table {
            let key = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            consider(&k.span(), &key, span, best);
            visit(v.get_ref(), &v.span(), &key, span, best);
        }
    }
    fn visit(
        v: &DeValue<'_>,
        vspan: &std::ops::Range<usize>,
        key: &str,
        span: &std::ops::Range<usize>,
        best: &mut Option<(usize, String)>,
    ) {
        consider(vspan, key, span, best);
        match v {
            DeValue::Table(t) => walk(t, key, span, best),
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    visit(e.get_ref(), &e.span(), &format!("{key}[{i}]"), span, best);
                }
            }
            _ => {}
        }
    }
    fn consider(
        s: &std::ops::Range<usize>,
        key: &str,
        span: &std::ops::Range<usize>,
        best: &mut Option<(usize, String)>,
    ) {
        let covers = s.start <= span.start && span.end <= s.end && s.start < s.end;
        let shorter = match best {
            Some((len, _)) => s.end - s.start < *len,
            None => true,
        };
        if covers && shorter {
            *best = Some((s.end - s.start, key.to_string()));
        }
    }
    let doc = DeTable::parse(text).ok()?;
    let mut best = None;
    walk(doc.get_ref(), "", &span, &mut best);
    best.map(|(_, k)| k)
}
