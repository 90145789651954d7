//! `--set key=value` settings of a matcher.

use crate::Error;
use std::collections::BTreeMap;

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
            let (k, v) =
                item.split_once('=').ok_or_else(|| Error::invalid("--set", format!("'{item}' is not key=value")))?;
            let k = k.trim();
            if k.is_empty() {
                return Err(Error::invalid("--set", format!("'{item}' has an empty key")));
            }
            if values.insert(k.to_string(), v.trim().to_string()).is_some() {
                return Err(Error::invalid("--set", format!("'{k}' is given twice")));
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
                Error::invalid(format!("--set {key}"), format!("'{v}' is not one of {}", choices.join(", ")))
            }),
        }
    }

    /// The value of `key` parsed as `T`, or `default`.
    pub fn number<T: std::str::FromStr>(&self, key: &str, default: T) -> Result<T, Error> {
        match self.get(key) {
            None => Ok(default),
            Some(v) => {
                v.parse().map_err(|_| Error::invalid(format!("--set {key}"), format!("'{v}' is not a valid number")))
            }
        }
    }

    /// The value of `key` as a positive limit (`unlimited` is `None`), or `default`.
    pub fn limit(&self, key: &str, default: Option<usize>) -> Result<Option<usize>, Error> {
        match self.get(key) {
            None => Ok(default),
            Some("unlimited") => Ok(None),
            Some(_) => match self.number(key, 0usize)? {
                0 => Err(Error::invalid(format!("--set {key}"), "must be at least 1 (or unlimited)")),
                k => Ok(Some(k)),
            },
        }
    }

    /// The value of `key` as a positive number of seconds (`unlimited` is `None`), or `default`.
    pub fn seconds(&self, key: &str, default: Option<f64>) -> Result<Option<f64>, Error> {
        match self.get(key) {
            None => Ok(default),
            Some("unlimited") => Ok(None),
            Some(_) => {
                let t: f64 = self.number(key, 0.0)?;
                if !(t.is_finite() && t > 0.0) {
                    return Err(Error::invalid(format!("--set {key}"), "must be a positive number of seconds"));
                }
                Ok(Some(t))
            }
        }
    }

    /// Fails on any key not in `known`.
    pub fn reject_unknown(&self, known: &[&str]) -> Result<(), Error> {
        match self.values.keys().find(|k| !known.contains(&k.as_str())) {
            None => Ok(()),
            Some(k) => Err(Error::invalid(
                format!("--set {k}"),
                if known.is_empty() {
                    "this algorithm has no settings".to_string()
                } else {
                    format!("unknown setting (known: {})", known.join(", "))
                },
            )),
        }
    }
}
