//! `--set key=value` settings of a matcher.

use crate::error::clip;
use crate::Error;
use serde::de::{self, DeserializeOwned, IntoDeserializer, Visitor};
use serde::Deserialize;
use std::cell::Cell;
use std::collections::BTreeMap;
use std::fmt;

/// The largest count a `--set` limit accepts (candidates, iterations, trips, caps): large enough to
/// mean "no limit in practice", small enough that no option can ask for unbounded work.
pub const MAX_COUNT: usize = 10_000_000;
/// The largest `exhaustive_max_passengers`: exhaustive PathCost over `2(K+1)` stops costs up to
/// `(2K+2)! / 2^(K+1)` orders per link (113,400 at K = 4; K = 6 took 21.6 s on a 2-vehicle batch).
pub const MAX_EXHAUSTIVE_PASSENGERS: usize = 4;
/// The largest `max_exact_stops` (exhaustive routing up to this many stops: 10 stops are 113,400
/// precedence-valid orders).
pub const MAX_EXACT_STOPS: usize = 10;
/// The largest number of Simonetto assignment rounds per update.
pub const MAX_ROUNDS: usize = 100;
/// The largest time limit or budget in seconds (one day).
pub const MAX_SECONDS: f64 = 86_400.0;
/// The largest column or arc cap of the exact solver.
pub const MAX_COLUMNS: usize = 10_000_000;

/// Key–value settings, parsed from `key=value` strings. Each matcher deserialises its options from
/// them ([`Settings::options`]), refusing unknown keys.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Settings {
    values: BTreeMap<String, String>,
}

impl Settings {
    /// Parses `key=value` items.
    ///
    /// # Errors
    /// An item without `=`, an empty key, or a key given twice.
    pub fn parse<S: AsRef<str>>(items: &[S]) -> Result<Self, Error> {
        let mut values = BTreeMap::new();
        for item in items {
            let item = item.as_ref();
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| Error::invalid("--set", format!("'{}' is not key=value", clip(item))))?;
            let k = k.trim();
            if k.is_empty() {
                return Err(Error::invalid("--set", format!("'{}' has an empty key", clip(item))));
            }
            if values.insert(k.to_string(), v.trim().to_string()).is_some() {
                return Err(Error::invalid("--set", format!("'{}' is given twice", clip(k))));
            }
        }
        Ok(Settings { values })
    }

    /// The value of `key`, if set.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.values.get(key).map(String::as_str)
    }
}

impl Settings {
    /// The settings as a matcher's options `T`: a struct of `Option` fields with
    /// `#[serde(deny_unknown_fields)]`, one per key, each value read from its text (enums by their serde
    /// names, numbers and limits through [`Number`], [`Limit`], [`Secs`], [`Switch`]).
    ///
    /// # Errors
    /// A key `T` does not have (`--set KEY: unknown setting (known: …)`), or a value it refuses
    /// (`--set KEY: 'v' is not one of …`, `… is out of range (allowed: …)`).
    pub fn options<T: DeserializeOwned>(&self) -> Result<T, Error> {
        let key = Cell::new(None);
        T::deserialize(OptionsDe { iter: self.values.iter(), value: None, key: &key }).map_err(|e| match key.get() {
            Some(k) => Error::invalid(format!("--set {}", clip(k)), e.0),
            None => Error::invalid("--set", e.0),
        })
    }
}

/// The error of [`Settings::options`], worded as `--set` reports it.
#[derive(Debug)]
pub struct OptionError(String);

impl fmt::Display for OptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OptionError {}

impl de::Error for OptionError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        OptionError(msg.to_string())
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        OptionError(format!("'{}' is not one of {}", clip(variant), expected.join(", ")))
    }

    fn unknown_field(_field: &str, expected: &'static [&'static str]) -> Self {
        OptionError(if expected.is_empty() {
            "this algorithm has no settings".to_string()
        } else {
            format!("unknown setting (known: {})", expected.join(", "))
        })
    }
}

/// The settings as a map from key to text.
struct OptionsDe<'a, 'k> {
    iter: std::collections::btree_map::Iter<'a, String, String>,
    value: Option<&'a str>,
    key: &'k Cell<Option<&'a str>>,
}

impl<'de> de::Deserializer<'de> for OptionsDe<'_, '_> {
    type Error = OptionError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, OptionError> {
        visitor.visit_map(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option unit
        unit_struct newtype_struct seq tuple tuple_struct map struct enum identifier ignored_any
    }
}

impl<'de> de::MapAccess<'de> for OptionsDe<'_, '_> {
    type Error = OptionError;

    fn next_key_seed<K: de::DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, OptionError> {
        let Some((k, v)) = self.iter.next() else { return Ok(None) };
        self.key.set(Some(k));
        self.value = Some(v);
        seed.deserialize(k.as_str().into_deserializer()).map(Some)
    }

    fn next_value_seed<V: de::DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, OptionError> {
        seed.deserialize(TextDe(self.value.take().unwrap_or_default()))
    }
}

/// One setting's text: a string, an enum's variant name, `Some` of itself, `true` or `false`.
struct TextDe<'a>(&'a str);

impl<'de> de::Deserializer<'de> for TextDe<'_> {
    type Error = OptionError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, OptionError> {
        visitor.visit_str(self.0)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, OptionError> {
        visitor.visit_some(self)
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, OptionError> {
        match self.0 {
            "false" => visitor.visit_bool(false),
            "true" => visitor.visit_bool(true),
            v => Err(OptionError(format!("'{}' is not one of false, true", clip(v)))),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, OptionError> {
        visitor.visit_enum(self.0.into_deserializer())
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, OptionError> {
        visitor.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf unit unit_struct seq
        tuple tuple_struct map struct identifier ignored_any
    }
}

/// Reads a setting's text with `parse` (a `String`'s visitor).
fn text<'de, D: de::Deserializer<'de>, T>(d: D, parse: impl FnOnce(&str) -> Result<T, String>) -> Result<T, D::Error> {
    let v = String::deserialize(d)?;
    parse(&v).map_err(de::Error::custom)
}

/// A whole number in `LO..=HI` (`'v' is not a valid number`, `'v' is out of range (allowed: LO to HI)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Number<const LO: u64, const HI: u64>(pub u64);

impl<const LO: u64, const HI: u64> Number<LO, HI> {
    /// The value as a `usize` (every range of the settings fits).
    pub fn get(self) -> usize {
        usize::try_from(self.0).unwrap_or(usize::MAX)
    }

    fn parse(v: &str) -> Result<Self, String> {
        let x: u64 = v.parse().map_err(|_| {
            // A negative whole number is out of range rather than no number.
            if v.strip_prefix('-').is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit())) {
                format!("'{}' is out of range (allowed: {LO} to {HI})", clip(v))
            } else {
                format!("'{}' is not a valid number", clip(v))
            }
        })?;
        if (LO..=HI).contains(&x) {
            Ok(Number(x))
        } else {
            Err(format!("'{}' is out of range (allowed: {LO} to {HI})", clip(v)))
        }
    }
}

impl<'de, const LO: u64, const HI: u64> Deserialize<'de> for Number<LO, HI> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        text(d, Self::parse)
    }
}

/// A limit from 1 to `MAX`, or `unlimited` (`None`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limit<const MAX: u64>(pub Option<usize>);

impl<'de, const MAX: u64> Deserialize<'de> for Limit<MAX> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        text(d, |v| match v {
            "unlimited" => Ok(Limit(None)),
            v => Number::<1, MAX>::parse(v)
                .map(|n| Limit(Some(n.get())))
                .map_err(|_| format!("must be a whole number from 1 to {MAX}, or unlimited")),
        })
    }
}

/// A positive number of seconds up to [`MAX_SECONDS`], or `unlimited` (`None`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Secs(pub Option<f64>);

impl<'de> Deserialize<'de> for Secs {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        text(d, |v| match (v, v.parse::<f64>()) {
            ("unlimited", _) => Ok(Secs(None)),
            (_, Ok(t)) if t.is_finite() && t > 0.0 && t <= MAX_SECONDS => Ok(Secs(Some(t))),
            _ => Err(format!("'{}' must be a positive number of seconds up to {MAX_SECONDS}, or unlimited", clip(v))),
        })
    }
}

/// `on` or `off`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Switch {
    /// On.
    On,
    /// Off.
    Off,
}

impl Switch {
    /// Whether it is on.
    pub fn on(self) -> bool {
        self == Switch::On
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(items: &[&str]) -> Settings {
        Settings::parse(items).unwrap()
    }

    #[test]
    fn numbers_outside_their_range_are_refused() {
        // Issue 13, defect 3: `exhaustive_max_passengers=8` ran past 30 s on a 2-vehicle batch.
        let e =
            crate::matching::gmomatch::GmoConfig::from_settings(&set(&["exhaustive_max_passengers=8"])).unwrap_err();
        assert!(e.to_string().contains("out of range (allowed: 0 to 4)"), "{e}");
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Opts {
        n: Option<Number<0, 4>>,
        l: Option<Limit<10>>,
        t: Option<Secs>,
        s: Option<Switch>,
        b: Option<bool>,
    }

    fn opts(items: &[&str]) -> Result<Opts, String> {
        set(items).options::<Opts>().map_err(|e| e.to_string())
    }

    #[test]
    fn options_are_read_by_serde_with_the_set_wording() {
        let o = opts(&["n=4", "l=unlimited", "t=1.5", "s=off", "b=true"]).unwrap();
        assert_eq!(
            (o.n.map(Number::get), o.l, o.s.map(Switch::on), o.b),
            (Some(4), Some(Limit(None)), Some(false), Some(true))
        );
        assert!(o.t.and_then(|t| t.0).is_some_and(|t| (t - 1.5).abs() < 1e-12));
        assert!(opts(&[]).unwrap().n.is_none());
        for (item, msg) in [
            ("n=5", "--set n: '5' is out of range (allowed: 0 to 4)"),
            ("n=-1", "--set n: '-1' is out of range (allowed: 0 to 4)"),
            ("n=x", "--set n: 'x' is not a valid number"),
            ("l=0", "--set l: must be a whole number from 1 to 10, or unlimited"),
            ("t=0", "--set t: '0' must be a positive number of seconds up to 86400, or unlimited"),
            ("s=yes", "--set s: 'yes' is not one of on, off"),
            ("b=1", "--set b: '1' is not one of false, true"),
            ("bogus=1", "--set bogus: unknown setting (known: n, l, t, s, b)"),
        ] {
            assert_eq!(opts(&[item]).unwrap_err(), msg, "{item}");
        }
    }

    #[test]
    fn limits_and_seconds_have_bounds() {
        assert_eq!(opts(&["l=unlimited"]).unwrap().l, Some(Limit(None)));
        assert_eq!(opts(&["l=10"]).unwrap().l, Some(Limit(Some(10))));
        for bad in ["l=0", "l=11", "l=x", "l=-1"] {
            assert!(opts(&[bad]).is_err(), "{bad}");
        }
        for bad in ["t=0", "t=-1", "t=86401", "t=NaN", "t=inf"] {
            assert!(opts(&[bad]).is_err(), "{bad}");
        }
    }

    #[test]
    fn no_options_means_none_accepted() {
        #[derive(Debug, Deserialize)]
        #[serde(deny_unknown_fields)]
        struct None_ {}
        assert!(set(&[]).options::<None_>().is_ok());
        assert_eq!(
            set(&["k=1"]).options::<None_>().unwrap_err().to_string(),
            "--set k: this algorithm has no settings"
        );
    }
}
