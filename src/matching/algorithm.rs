//! The built-in matchers by name: the one list that the CLI's `--algo`, a scenario's `matcher.algo`,
//! [`super::by_name`] and the simulator share.

use super::{alonso_mora, exact, gmomatch, simonetto, Matcher, Settings, StatusQuo};
use crate::Error;
use std::fmt;
use std::str::FromStr;

/// A built-in matching algorithm.
///
/// ```
/// use ridematch::matching::Algorithm;
///
/// let a: Algorithm = "alonso-mora".parse().unwrap();
/// assert_eq!(a, Algorithm::AlonsoMora);
/// assert_eq!(a.to_string(), "alonso-mora");
/// assert!("gmo".parse::<Algorithm>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Algorithm {
    /// GMOMatch (Meshkani & Farooq).
    Gmomatch,
    /// Simonetto et al.'s linear-assignment baseline.
    Simonetto,
    /// Alonso-Mora et al.'s RTV baseline.
    AlonsoMora,
    /// The exact batch optimum.
    Exact,
    /// Every vehicle keeps its plan; no pool request is served.
    StatusQuo,
}

impl Algorithm {
    /// Every algorithm, in the order the CLI lists them.
    pub const ALL: [Algorithm; 5] =
        [Algorithm::Gmomatch, Algorithm::Simonetto, Algorithm::AlonsoMora, Algorithm::Exact, Algorithm::StatusQuo];

    /// The name as `--algo` and `matcher.algo` spell it (the same as [`Matcher::name`]).
    pub const fn name(self) -> &'static str {
        match self {
            Algorithm::Gmomatch => "gmomatch",
            Algorithm::Simonetto => "simonetto",
            Algorithm::AlonsoMora => "alonso-mora",
            Algorithm::Exact => "exact",
            Algorithm::StatusQuo => "status-quo",
        }
    }

    /// A one-line description (the CLI's help).
    pub const fn describe(self) -> &'static str {
        match self {
            Algorithm::Gmomatch => "GMOMatch (Meshkani & Farooq)",
            Algorithm::Simonetto => "Simonetto et al.'s linear-assignment baseline",
            Algorithm::AlonsoMora => {
                "Alonso-Mora et al.'s RTV baseline (reassigns assigned, not yet picked-up requests)"
            }
            Algorithm::Exact => "The exact batch optimum",
            Algorithm::StatusQuo => "Every vehicle keeps its plan; serves no pool request",
        }
    }

    /// The names of every algorithm, comma-separated (for messages).
    pub fn names() -> String {
        Algorithm::ALL.map(Algorithm::name).join(", ")
    }

    /// The matcher, configured by `settings` (`--set key=value`).
    ///
    /// # Errors
    /// A setting the matcher does not know or a value it refuses.
    pub fn matcher(self, settings: &Settings) -> Result<Box<dyn Matcher>, Error> {
        Ok(match self {
            Algorithm::Gmomatch => Box::new(gmomatch::GmoMatch::new(gmomatch::GmoConfig::from_settings(settings)?)),
            Algorithm::Exact => Box::new(exact::Exact { config: exact::ExactConfig::from_settings(settings)? }),
            Algorithm::Simonetto => {
                Box::new(simonetto::Simonetto::new(simonetto::SimonettoConfig::from_settings(settings)?))
            }
            Algorithm::AlonsoMora => {
                Box::new(alonso_mora::AlonsoMora::new(alonso_mora::AlonsoMoraConfig::from_settings(settings)?))
            }
            Algorithm::StatusQuo => {
                /// The status quo has no option.
                #[derive(serde::Deserialize)]
                #[serde(deny_unknown_fields)]
                struct NoOptions {}
                settings.options::<NoOptions>()?;
                Box::new(StatusQuo)
            }
        })
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Algorithm {
    type Err = Error;

    /// # Errors
    /// A name that is none of [`Algorithm::ALL`]'s, as `--algo` reports it.
    fn from_str(s: &str) -> Result<Self, Error> {
        Algorithm::ALL.into_iter().find(|a| a.name() == s).ok_or_else(|| {
            Error::invalid("--algo", format!("unknown algorithm '{}' ({})", crate::error::clip(s), Algorithm::names()))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back_and_matches_its_matcher() {
        for a in Algorithm::ALL {
            assert_eq!(a.name().parse::<Algorithm>().unwrap(), a);
            assert_eq!(a.to_string(), a.name());
            assert_eq!(a.matcher(&Settings::default()).unwrap().name(), a.name());
        }
        let e = "Gmomatch".parse::<Algorithm>().unwrap_err().to_string();
        assert!(e.contains("--algo") && e.contains("'Gmomatch'") && e.contains(&Algorithm::names()), "{e}");
    }
}
