//! `--set key=value` settings of a matcher.

use crate::error::clip;
use crate::Error;
use std::collections::BTreeMap;
use std::fmt;
use std::ops::RangeInclusive;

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

/// Key–value settings, parsed from `key=value` strings. Each matcher reads the keys it knows and
/// rejects the rest.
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

    /// The value of `key` as one of `choices`, or `default`.
    pub fn choice<'a>(&self, key: &str, choices: &[&'a str], default: &'a str) -> Result<&'a str, Error> {
        match self.get(key) {
            None => Ok(default),
            Some(v) => choices.iter().find(|c| **c == v).copied().ok_or_else(|| {
                Error::invalid(format!("--set {key}"), format!("'{}' is not one of {}", clip(v), choices.join(", ")))
            }),
        }
    }

    /// The value of `key` parsed as `T` and within `range`, or `default`. Every numeric setting has a
    /// documented range, checked here, so that no option can ask for unbounded work.
    ///
    /// # Errors
    /// A value that does not parse or lies outside `range`.
    pub fn number<T>(&self, key: &str, default: T, range: RangeInclusive<T>) -> Result<T, Error>
    where
        T: std::str::FromStr + PartialOrd + fmt::Display + Copy,
    {
        match self.get(key) {
            None => Ok(default),
            Some(v) => {
                let x: T = v.parse().map_err(|_| {
                    Error::invalid(format!("--set {key}"), format!("'{}' is not a valid number", clip(v)))
                })?;
                if range.contains(&x) {
                    Ok(x)
                } else {
                    Err(Error::invalid(
                        format!("--set {key}"),
                        format!("'{}' is out of range (allowed: {} to {})", clip(v), range.start(), range.end()),
                    ))
                }
            }
        }
    }

    /// The value of `key` as a limit from 1 to `max` (`unlimited` is `None`), or `default`.
    ///
    /// # Errors
    /// A value that does not parse, is 0, or exceeds `max`.
    pub fn limit(&self, key: &str, default: Option<usize>, max: usize) -> Result<Option<usize>, Error> {
        match self.get(key) {
            None => Ok(default),
            Some("unlimited") => Ok(None),
            Some(_) => self.number(key, 1usize, 1..=max).map(Some).map_err(|_| {
                Error::invalid(format!("--set {key}"), format!("must be a whole number from 1 to {max}, or unlimited"))
            }),
        }
    }

    /// The value of `key` as a positive number of seconds up to `max` (`unlimited` is `None`), or
    /// `default`.
    ///
    /// # Errors
    /// A value that does not parse, is not positive, or exceeds `max`.
    pub fn seconds(&self, key: &str, default: Option<f64>, max: f64) -> Result<Option<f64>, Error> {
        match self.get(key) {
            None => Ok(default),
            Some("unlimited") => Ok(None),
            Some(v) => match v.parse::<f64>() {
                Ok(t) if t.is_finite() && t > 0.0 && t <= max => Ok(Some(t)),
                _ => Err(Error::invalid(
                    format!("--set {key}"),
                    format!("'{}' must be a positive number of seconds up to {max}, or unlimited", clip(v)),
                )),
            },
        }
    }

    /// Fails on any key not in `known`.
    pub fn reject_unknown(&self, known: &[&str]) -> Result<(), Error> {
        match self.values.keys().find(|k| !known.contains(&k.as_str())) {
            None => Ok(()),
            Some(k) => Err(Error::invalid(
                format!("--set {}", clip(k)),
                if known.is_empty() {
                    "this algorithm has no settings".to_string()
                } else {
                    format!("unknown setting (known: {})", known.join(", "))
                },
            )),
        }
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
        let s = set(&["exhaustive_max_passengers=8"]);
        let e = s.number("exhaustive_max_passengers", 2usize, 0..=MAX_EXHAUSTIVE_PASSENGERS).unwrap_err();
        assert!(e.to_string().contains("out of range (allowed: 0 to 4)"), "{e}");
        assert_eq!(set(&["k=4"]).number("k", 2usize, 0..=4).unwrap(), 4);
        assert_eq!(set(&[]).number("k", 2usize, 0..=4).unwrap(), 2);
        assert!(set(&["k=-1"]).number("k", 2usize, 0..=4).is_err());
    }

    #[test]
    fn limits_and_seconds_have_bounds() {
        assert_eq!(set(&["k=unlimited"]).limit("k", Some(3), 10).unwrap(), None);
        assert_eq!(set(&["k=10"]).limit("k", None, 10).unwrap(), Some(10));
        for bad in ["k=0", "k=11", "k=x"] {
            assert!(set(&[bad]).limit("k", None, 10).is_err(), "{bad}");
        }
        assert_eq!(set(&["t=1.5"]).seconds("t", None, 60.0).unwrap(), Some(1.5));
        for bad in ["t=0", "t=-1", "t=61", "t=NaN", "t=inf"] {
            assert!(set(&[bad]).seconds("t", None, 60.0).is_err(), "{bad}");
        }
    }
}
