//! The law-independent side of a creep law's parameters: the documented parameter list
//! ([`Param`]), the values read from the scene ([`Params`], filled by the application from the
//! flat `material.creep` map), the errors of a law's validation ([`ParamError`], naming the key
//! below `material.creep`) and the registry entry of a law ([`Law`]).
//!
//! The core reads no files: the application turns the YAML into [`Params`] (one [`Value`]
//! per present key, of the [`Kind`] the law declares) and a [`ParamError`] into its own error
//! with the file and the key path `material.creep.KEY`.

use std::sync::Arc;

use super::{CreepLaw, Hardening, LawSpec};

/// The kind of value a key holds in the scene file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A number.
    Number,
    /// A pair of numbers `[a, b]`.
    Pair,
    /// A list of numbers.
    Numbers,
    /// A word (a string).
    Word,
    /// A list of maps, each with the keys `params`; `name` is the name type errors give one map
    /// (`expected struct NAME`).
    Maps {
        /// The name of one map in type errors.
        name: &'static str,
        /// The keys of one map.
        params: &'static [Param],
    },
}

/// An interval of admissible numbers, either end open or closed, either end infinite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// `lo` itself excluded.
    pub open_lo: bool,
    /// `hi` itself excluded.
    pub open_hi: bool,
}

impl Range {
    /// $(0, \infty)$.
    pub const POSITIVE: Range = Range { lo: 0.0, hi: f64::INFINITY, open_lo: true, open_hi: true };
    /// $[0, \infty)$.
    pub const NON_NEGATIVE: Range = Range { lo: 0.0, hi: f64::INFINITY, open_lo: false, open_hi: true };
    /// Any finite number.
    pub const FINITE: Range = Range { lo: f64::NEG_INFINITY, hi: f64::INFINITY, open_lo: true, open_hi: true };

    /// True if `x` is finite and inside.
    pub fn contains(&self, x: f64) -> bool {
        let ok_lo = if self.open_lo { x > self.lo } else { x >= self.lo };
        let ok_hi = if self.open_hi { x < self.hi } else { x <= self.hi };
        x.is_finite() && ok_lo && ok_hi
    }
}

/// One documented key of a law: what the scene file may hold under `material.creep.KEY`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// The key.
    pub key: &'static str,
    /// The kind of value.
    pub kind: Kind,
    /// The unit, as the error messages write it (empty for none).
    pub unit: &'static str,
    /// The admissible numbers (for [`Kind::Number`]; `None` when the range is checked by the
    /// law's code, e.g. because it depends on another key).
    pub range: Option<Range>,
    /// The default; `None`: required.
    pub default: Option<f64>,
    /// What the key means.
    pub doc: &'static str,
}

/// A value of the scene file, of one of the [`Kind`]s.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// [`Kind::Number`].
    Number(f64),
    /// [`Kind::Pair`].
    Pair([f64; 2]),
    /// [`Kind::Numbers`].
    Numbers(Vec<f64>),
    /// [`Kind::Word`].
    Word(String),
    /// [`Kind::Maps`].
    Maps(Vec<Params>),
}

/// One step of a key path below `material.creep`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// A key of a map (`.KEY`).
    Key(String),
    /// An element of a list (`[i]`).
    Index(usize),
}

/// What is wrong with a value.
#[derive(Debug, Clone, PartialEq)]
pub enum Problem {
    /// A required value is missing: `missing: expected {0}`.
    Missing(String),
    /// A number is missing (`got: None`) or outside `range` (`unit` as in [`Param::unit`]); the
    /// application words it as it words every other number of the scene.
    Number {
        /// The admissible numbers.
        range: Range,
        /// The unit.
        unit: String,
        /// The number given, `None` if missing.
        got: Option<f64>,
    },
    /// Any other message, complete.
    Message(String),
}

/// An error of a law's validation at a key path below `material.creep` (empty: the section
/// itself).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The key path below `material.creep`.
    pub path: Vec<Seg>,
    /// What is wrong.
    pub problem: Problem,
}

/// A key path below `material.creep`, for errors (the core's counterpart of the
/// application's validation context).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct At(pub Vec<Seg>);

impl At {
    /// The path of a sub-key.
    pub fn key(&self, key: &str) -> At {
        let mut p = self.0.clone();
        p.push(Seg::Key(key.to_string()));
        At(p)
    }

    /// The path of a list element.
    pub fn index(&self, i: usize) -> At {
        let mut p = self.0.clone();
        p.push(Seg::Index(i));
        At(p)
    }

    /// An error with a complete message at this path.
    pub fn err(&self, message: impl Into<String>) -> ParamError {
        ParamError { path: self.0.clone(), problem: Problem::Message(message.into()) }
    }

    /// An error with a complete message at a sub-key.
    pub fn err_at(&self, key: &str, message: impl Into<String>) -> ParamError {
        self.key(key).err(message)
    }
}

/// The law-specific values of one map of the scene (`material.creep` without `law`, `alpha`,
/// `hardening`, or one element of a [`Kind::Maps`] list): the present keys in the documented
/// order, and the map's own path (for errors).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params {
    at: At,
    values: Vec<(&'static str, Value)>,
}

impl Params {
    /// An empty map at `at`.
    pub fn new(at: At) -> Params {
        Params { at, values: Vec::new() }
    }

    /// Adds a present key (in the documented order).
    pub fn insert(&mut self, key: &'static str, value: Value) {
        self.values.push((key, value));
    }

    /// The path of this map.
    pub fn at(&self) -> &At {
        &self.at
    }

    /// The present keys, in the documented order.
    pub fn keys(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.values.iter().map(|(k, _)| *k)
    }

    /// The value at `key`, if present.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.values.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }

    fn missing(&self, key: &str, what: &str) -> ParamError {
        ParamError { path: self.at.key(key).0, problem: Problem::Missing(what.to_string()) }
    }

    /// A finite number in `range` at `key`, or `default` when absent.
    pub fn number(&self, key: &str, default: Option<f64>, range: Range, unit: &str) -> Result<f64, ParamError> {
        let bad = |got| ParamError { path: self.at.key(key).0, problem: Problem::Number { range, unit: unit.to_string(), got } };
        let x = match (self.get(key), default) {
            (Some(Value::Number(x)), _) => *x,
            (None, Some(d)) => return Ok(d),
            _ => return Err(bad(None)),
        };
        if !range.contains(x) {
            return Err(bad(Some(x)));
        }
        Ok(x)
    }

    /// A finite number > 0 at `key`.
    pub fn positive(&self, key: &str, default: Option<f64>, unit: &str) -> Result<f64, ParamError> {
        self.number(key, default, Range::POSITIVE, unit)
    }

    /// A finite number of any sign at `key`.
    pub fn finite(&self, key: &str, default: Option<f64>, unit: &str) -> Result<f64, ParamError> {
        self.number(key, default, Range::FINITE, unit)
    }

    /// The number of a documented parameter: its key, range (required), default and unit.
    pub fn param(&self, p: &Param) -> Result<f64, ParamError> {
        self.number(p.key, p.default, p.range.unwrap_or(Range::FINITE), p.unit)
    }

    /// A required pair of finite numbers at `key`.
    pub fn pair(&self, key: &str, unit: &str) -> Result<[f64; 2], ParamError> {
        match self.get(key) {
            Some(Value::Pair(x)) => {
                if !x[0].is_finite() || !x[1].is_finite() {
                    return Err(self.at.err_at(key, format!("expected finite numbers ({unit}), got {x:?}")));
                }
                Ok(*x)
            }
            _ => Err(self.missing(key, &format!("a pair [x, y] ({unit})"))),
        }
    }

    /// A required word at `key`; `what` says what is expected.
    pub fn word(&self, key: &str, what: &str) -> Result<&str, ParamError> {
        match self.get(key) {
            Some(Value::Word(w)) => Ok(w),
            _ => Err(self.missing(key, what)),
        }
    }

    /// A required list of numbers at `key`.
    pub fn numbers(&self, key: &str, what: &str) -> Result<&[f64], ParamError> {
        match self.get(key) {
            Some(Value::Numbers(v)) => Ok(v),
            _ => Err(self.missing(key, what)),
        }
    }

    /// A required list of maps at `key`.
    pub fn maps(&self, key: &str, what: &str) -> Result<&[Params], ParamError> {
        match self.get(key) {
            Some(Value::Maps(v)) => Ok(v),
            _ => Err(self.missing(key, what)),
        }
    }

    /// Rejects the first present key (in the documented order) that is not in `allowed`:
    /// ``not a key of {what}: its keys are `law`, `alpha`, `hardening`, …``.
    pub fn only_keys(&self, allowed: &[&str], what: &str) -> Result<(), ParamError> {
        for k in self.keys() {
            if !allowed.contains(&k) {
                let list = if allowed.is_empty() {
                    "it takes only `law`, `alpha` and `hardening`".to_string()
                } else {
                    format!(
                        "its keys are `law`, `alpha`, `hardening`, {}",
                        allowed.iter().map(|a| format!("`{a}`")).collect::<Vec<_>>().join(", ")
                    )
                };
                return Err(self.at.err_at(k, format!("not a key of {what}: {list}")));
            }
        }
        Ok(())
    }
}

/// The keys of a parameter list.
pub const fn keys<const N: usize>(params: &[Param; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = params[i].key;
        i += 1;
    }
    out
}

/// The registry entry of a creep law (one per law file, listed in [`super::LAWS`]).
#[derive(Debug, Clone, Copy)]
pub struct Law {
    /// The value of the key `law`.
    pub name: &'static str,
    /// One line on the law (for listings).
    pub summary: &'static str,
    /// Every key the law may take besides `law`, `alpha`, `hardening`, in the documented order.
    pub params: &'static [Param],
    /// The hardening rule when `hardening` is absent.
    pub default_hardening: Hardening,
    /// False if the law has no unit decomposition (then `hardening: units` is rejected).
    pub has_units: bool,
    /// Validates the law's keys at the scene temperature (°C): the law's [`LawSpec`].
    pub validate: fn(&Params, f64) -> Result<LawSpec, ParamError>,
    /// Builds the law of its spec at a temperature (°C) with the rate factor $\alpha$.
    pub build: BuildFn,
}

/// [`Law::build`]: the law of a spec at a temperature (°C) with the rate factor $\alpha$.
pub type BuildFn = fn(&LawSpec, f64, f64) -> Result<Arc<dyn CreepLaw>, String>;

/// The message of [`Law::build`] given the spec of another law.
pub fn wrong_law(law: &str, spec: &LawSpec) -> String {
    format!("{law}: cannot build from the spec of law `{}`", spec.name())
}

/// Byte equality of two strings, in a constant context.
pub const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}
