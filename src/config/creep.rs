//! `material.creep`: the creep law and its parameters, generic over the laws of the core's
//! registry ([`mpscreep_core::material::creep::LAWS`]).
//!
//! Two layers, like every section of the scene: [`CreepRaw`] is exactly what the YAML holds
//! (one flat map, every key optional, unknown keys rejected; the accepted keys are `law`,
//! `alpha`, `hardening` and every key of every registered law), [`CreepSpec`] is the validated
//! law with every default filled in. [`CreepSpec`] serialises back to the same flat key layout,
//! so that the resolved scene re-parses to the same spec.
//!
//! Validation: `law` is looked up in the registry, `hardening` and `alpha` are checked here
//! (with the law's default hardening and whether it has a unit decomposition), and the law's
//! own keys by the law's `validate` (in its file under `mpscreep_core::material::creep`),
//! which rejects the keys of other laws and names every bad key; its errors become
//! [`SceneError`]s at `material.creep.KEY`.
//!
//! The laws, their keys, units, ranges and defaults are documented in their files and in
//! `docs/creep-laws.md` (units: stress MPa, time h, temperature °C, strains as fractions unless
//! a key says otherwise).
//!
//! `alpha` ($\alpha$, default 1, in $(0, 1000]$) multiplies every creep rate; it is our reading
//! of the paper's uncertainty factor (0.1 … 10, 1 = best estimate) as a factor on the time
//! scale: $\varepsilon_\alpha(\sigma, t) = \varepsilon_1(\sigma, \alpha t)$.

use std::fmt;
use std::sync::OnceLock;

use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, SerializeStruct, Serializer};
use serde::{Deserialize, Serialize};

use super::{range_text, show_number, Ctx};
use crate::error::SceneError;
use mpscreep_core::material::creep::params::{At, Kind, Param, ParamError, Params, Problem, Seg, Value};
pub use mpscreep_core::material::creep::LAW_NAMES;
use mpscreep_core::material::creep::{self as creep_core, CreepSpec, Hardening, LAWS};

/// The keys of `material.creep` that every law takes.
const COMMON_KEYS: [&str; 3] = ["law", "alpha", "hardening"];

/// Every law-specific key of the registry once, in the registry's order (the documented
/// order: the first law's keys, then the new keys of the next, …), with its declaration.
fn law_params() -> &'static [Param] {
    static PARAMS: OnceLock<Vec<Param>> = OnceLock::new();
    PARAMS.get_or_init(|| {
        let mut all: Vec<Param> = Vec::new();
        for law in LAWS {
            for p in law.params {
                if let Some(q) = all.iter().find(|q| q.key == p.key) {
                    assert_eq!(q.kind, p.kind, "key `{}` has two kinds in the creep law registry", p.key);
                } else {
                    all.push(*p);
                }
            }
        }
        all
    })
}

/// The accepted keys of `material.creep`: `law`, `alpha`, `hardening`, then [`law_params`].
fn creep_keys() -> &'static [&'static str] {
    static KEYS: OnceLock<&'static [&'static str]> = OnceLock::new();
    KEYS.get_or_init(|| {
        let keys: Vec<&'static str> = COMMON_KEYS.iter().copied().chain(law_params().iter().map(|p| p.key)).collect();
        Vec::leak(keys)
    })
}

/// The key lists made by [`map_keys`], by the address of their parameter list.
type KeyLists = std::sync::Mutex<Vec<(usize, &'static [&'static str])>>;

/// The keys of the maps of a [`Kind::Maps`] parameter, as a `'static` list (for serde).
fn map_keys(params: &'static [Param]) -> &'static [&'static str] {
    static LISTS: OnceLock<KeyLists> = OnceLock::new();
    let lists = LISTS.get_or_init(Default::default);
    let mut lists = lists.lock().unwrap_or_else(|e| e.into_inner());
    let id = params.as_ptr() as usize;
    if let Some((_, k)) = lists.iter().find(|(i, _)| *i == id) {
        return k;
    }
    let keys: &'static [&'static str] = Vec::leak(params.iter().map(|p| p.key).collect());
    lists.push((id, keys));
    keys
}

/// Raw `material.creep`: one flat map; which keys are allowed depends on `law` (and, for
/// `blackburn`, `form`).
#[derive(Debug, Default, Clone)]
pub struct CreepRaw {
    /// `law`: one of [`LAW_NAMES`] (required).
    pub law: Option<String>,
    /// `alpha`: rate factor $\alpha$ in $(0, 1000]$, default 1.
    pub alpha: Option<f64>,
    /// `hardening`: `units`, `time` or `strain`.
    pub hardening: Option<String>,
    /// The law-specific keys that hold a value, in the documented order.
    pub params: Params,
}

/// A key of a map with a known list of keys (serde's field identifier).
struct KeySeed(&'static [&'static str]);

impl<'de> DeserializeSeed<'de> for KeySeed {
    type Value = &'static str;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
        d.deserialize_identifier(self)
    }
}

impl<'de> Visitor<'de> for KeySeed {
    type Value = &'static str;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("field identifier")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<&'static str, E> {
        self.0.iter().find(|k| **k == v).copied().ok_or_else(|| E::unknown_field(v, self.0))
    }
    fn visit_bytes<E: de::Error>(self, v: &[u8]) -> Result<&'static str, E> {
        match std::str::from_utf8(v) {
            Ok(s) => self.visit_str(s),
            Err(_) => Err(E::invalid_value(de::Unexpected::Bytes(v), &self)),
        }
    }
}

/// The value of one key, of its declared kind (`None` for a null value).
struct ValueSeed {
    kind: Kind,
    at: At,
}

impl<'de> DeserializeSeed<'de> for ValueSeed {
    type Value = Option<Value>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Option<Value>, D::Error> {
        Ok(match self.kind {
            Kind::Number => Option::<f64>::deserialize(d)?.map(Value::Number),
            Kind::Pair => Option::<[f64; 2]>::deserialize(d)?.map(Value::Pair),
            Kind::Numbers => Option::<Vec<f64>>::deserialize(d)?.map(Value::Numbers),
            Kind::Word => Option::<String>::deserialize(d)?.map(Value::Word),
            Kind::Maps { name, params } => d.deserialize_option(MapsSeed { name, params, at: self.at })?.map(Value::Maps),
        })
    }
}

/// An optional list of maps ([`Kind::Maps`]).
struct MapsSeed {
    name: &'static str,
    params: &'static [Param],
    at: At,
}

impl<'de> Visitor<'de> for MapsSeed {
    type Value = Option<Vec<Params>>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("option")
    }
    fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(None)
    }
    fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(None)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(MapList(self)).map(Some)
    }
}

struct MapList(MapsSeed);

impl<'de> Visitor<'de> for MapList {
    type Value = Vec<Params>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a sequence")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<Params>, A::Error> {
        let mut out = Vec::new();
        while let Some(p) = seq.next_element_seed(MapSeed { name: self.0.name, params: self.0.params, at: self.0.at.index(out.len()) })? {
            out.push(p);
        }
        Ok(out)
    }
}

/// One map of a [`Kind::Maps`] list: its keys, unknown keys rejected.
struct MapSeed {
    name: &'static str,
    params: &'static [Param],
    at: At,
}

impl<'de> DeserializeSeed<'de> for MapSeed {
    type Value = Params;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Params, D::Error> {
        let keys = map_keys(self.params);
        d.deserialize_struct(self.name, keys, self)
    }
}

impl<'de> Visitor<'de> for MapSeed {
    type Value = Params;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "struct {}", self.name)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Params, A::Error> {
        read_map(map, map_keys(self.params), self.params, &self.at, |_, _| Ok(()))
    }
}

/// Reads a map whose accepted keys are `keys`: the values of `params` (kept in the order of
/// `params`), the others handed to `other`; unknown and duplicate keys are rejected.
fn read_map<'de, A: MapAccess<'de>>(
    mut map: A,
    keys: &'static [&'static str],
    params: &'static [Param],
    at: &At,
    mut other: impl FnMut(&mut A, &'static str) -> Result<(), A::Error>,
) -> Result<Params, A::Error> {
    let mut found: Vec<Option<Value>> = vec![None; params.len()];
    let mut seen: Vec<&'static str> = Vec::new();
    while let Some(key) = map.next_key_seed(KeySeed(keys))? {
        if seen.contains(&key) {
            return Err(de::Error::duplicate_field(key));
        }
        seen.push(key);
        match params.iter().position(|p| p.key == key) {
            Some(i) => found[i] = map.next_value_seed(ValueSeed { kind: params[i].kind, at: at.key(key) })?,
            None => other(&mut map, key)?,
        }
    }
    let mut values = Params::new(at.clone());
    for (p, v) in params.iter().zip(found) {
        if let Some(v) = v {
            values.insert(p.key, v);
        }
    }
    Ok(values)
}

impl<'de> Deserialize<'de> for CreepRaw {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<CreepRaw, D::Error> {
        d.deserialize_struct("CreepRaw", creep_keys(), CreepVisitor)
    }
}

struct CreepVisitor;

impl<'de> Visitor<'de> for CreepVisitor {
    type Value = CreepRaw;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("struct CreepRaw")
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<CreepRaw, A::Error> {
        let mut raw = CreepRaw::default();
        let params = read_map(map, creep_keys(), law_params(), &At::default(), |map, key| {
            match key {
                "law" => raw.law = map.next_value()?,
                "alpha" => raw.alpha = map.next_value()?,
                _ => raw.hardening = map.next_value()?,
            }
            Ok(())
        })?;
        raw.params = params;
        Ok(raw)
    }
}

/// A value of [`Params`] as the raw struct would write it (`None`: null).
struct SerValue<'a>(Option<&'a Value>, Kind);

impl Serialize for SerValue<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match (self.0, self.1) {
            (None, _) => s.serialize_none(),
            (Some(Value::Number(x)), _) => s.serialize_some(x),
            (Some(Value::Pair(x)), _) => s.serialize_some(x),
            (Some(Value::Numbers(x)), _) => s.serialize_some(x),
            (Some(Value::Word(x)), _) => s.serialize_some(x),
            (Some(Value::Maps(maps)), Kind::Maps { params, .. }) => s.serialize_some(&SerMaps(maps, params)),
            (Some(Value::Maps(_)), _) => s.serialize_none(),
        }
    }
}

struct SerMaps<'a>(&'a [Params], &'static [Param]);

impl Serialize for SerMaps<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|p| SerMap(p, self.1)))
    }
}

struct SerMap<'a>(&'a Params, &'static [Param]);

impl Serialize for SerMap<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.1.len()))?;
        for p in self.1 {
            m.serialize_entry(p.key, &SerValue(self.0.get(p.key), p.kind))?;
        }
        m.end()
    }
}

impl Serialize for CreepRaw {
    /// Every accepted key, null when absent (the layout of a derived raw struct).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let params = law_params();
        let mut st = s.serialize_struct("CreepRaw", COMMON_KEYS.len() + params.len())?;
        st.serialize_field("law", &self.law)?;
        st.serialize_field("alpha", &self.alpha)?;
        st.serialize_field("hardening", &self.hardening)?;
        for p in params {
            st.serialize_field(p.key, &SerValue(self.params.get(p.key), p.kind))?;
        }
        st.end()
    }
}

/// A law's validation error as a scene error at `material.creep.KEY`, worded like every
/// other error of the scene.
fn scene_error(ctx: &Ctx, e: ParamError) -> SceneError {
    let mut at = ctx.clone();
    for seg in &e.path {
        at = match seg {
            Seg::Key(k) => at.key(k),
            Seg::Index(i) => at.index(*i),
        };
    }
    match e.problem {
        Problem::Missing(what) => at.err(format!("missing: expected {what}")),
        Problem::Number { range, unit, got } => {
            let range = range_text(range.lo, range.hi, range.open_lo, range.open_hi, &unit);
            match got {
                None => at.err(format!("missing: expected a number {range}")),
                Some(x) => at.err(format!("expected a number {range}, got {}", show_number(x))),
            }
        }
        Problem::Message(m) => at.err(m),
    }
}

/// Validates `material.creep` at the scene temperature `temperature_c` (°C, the already
/// validated `material.temperature`). Every error names its key (`material.creep.A`,
/// `material.creep.tables[1].r2[3]`) and the expected range and unit.
pub fn validate(ctx: &Ctx, raw: &CreepRaw, temperature_c: f64) -> Result<CreepSpec, SceneError> {
    let accepted = LAW_NAMES.iter().map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", ");
    let law_name = ctx.required("law", &raw.law, &format!("a creep law, one of {accepted}"))?;
    let Some(law) = creep_core::law(&law_name) else {
        return Err(ctx.err_at("law", format!("expected one of {accepted}, got {law_name:?}")));
    };
    let hardening = match raw.hardening.as_deref() {
        None => law.default_hardening,
        Some("units") if !law.has_units => {
            let default = |h: Hardening| if law.default_hardening == h { " (the default)" } else { "" };
            return Err(ctx.err_at(
                "hardening",
                format!(
                    "`units` is not available with law `{}` (it has no unit decomposition): expected `time`{} or `strain`{}",
                    law.name,
                    default(Hardening::Time),
                    default(Hardening::Strain)
                ),
            ));
        }
        Some("units") => Hardening::Units,
        Some("time") => Hardening::Time,
        Some("strain") => Hardening::Strain,
        Some(o) => return Err(ctx.err_at("hardening", format!("expected `units`, `time` or `strain`, got {o:?}"))),
    };
    let alpha = ctx.number("alpha", raw.alpha, Some(1.0), 0.0, 1000.0, true, false, "rate factor, 1 = best estimate")?;
    let spec = (law.validate)(&raw.params, temperature_c).map_err(|e| scene_error(ctx, e))?;
    Ok(CreepSpec { law: spec, alpha, hardening })
}
