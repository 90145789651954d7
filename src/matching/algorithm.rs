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

    fn set(items: &[&str]) -> Settings {
        Settings::parse(items).unwrap()
    }

    #[test]
    fn options_by_serde_keep_the_defaults_presets_and_values() {
        use super::super::alonso_mora::AlonsoMoraConfig;
        use super::super::exact::ExactConfig;
        use super::super::gmomatch::{GmoConfig, MergeWeight};
        use super::super::simonetto::{paper_config, SimonettoConfig};
        let none = Settings::default();
        assert_eq!(GmoConfig::from_settings(&none).unwrap(), GmoConfig::default());
        assert_eq!(SimonettoConfig::from_settings(&none).unwrap(), SimonettoConfig::default());
        assert_eq!(AlonsoMoraConfig::from_settings(&none).unwrap(), AlonsoMoraConfig::default());
        assert_eq!(ExactConfig::from_settings(&none).unwrap(), ExactConfig::default());
        assert_eq!(SimonettoConfig::from_settings(&set(&["preset=paper"])).unwrap(), paper_config());
        let am = |items: &[&str]| AlonsoMoraConfig::from_settings(&set(items)).unwrap();
        assert_eq!(am(&["preset=exact"]), AlonsoMoraConfig::exact_equivalent());
        assert_eq!(am(&["preset=deterministic"]), AlonsoMoraConfig::deterministic());
        let c = am(&["preset=exact", "max_trip_size=capacity", "c_ko=5", "ilp_time_limit_s=30"]);
        assert!(c.trip_size_by_capacity && c.max_trip_size.is_none() && c.c_ko == Some(5));
        assert_eq!(c.ilp_time_limit_s.map(|t| (t - 30.0).abs() < 1e-12), Some(true));
        let c = am(&["max_trip_size=3", "c_ko=auto", "rebalancing=off", "ilp_fixing=on"]);
        assert!(!c.trip_size_by_capacity && c.max_trip_size == Some(3) && c.c_ko.is_none() && !c.rebalancing);
        let g = GmoConfig::from_settings(&set(&["merge_weight=savings", "step2=off", "max_candidates=7"])).unwrap();
        assert_eq!((g.merge_weight, g.step2, g.max_candidates), (MergeWeight::Savings, false, Some(7)));
        let e =
            ExactConfig::from_settings(&set(&["max_route_nodes=unlimited", "committed_reassignable=true"])).unwrap();
        assert!(e.max_route_nodes.is_none() && e.committed_reassignable);
    }

    #[test]
    fn unknown_or_bad_options_are_refused_naming_the_key() {
        for (a, item, msg) in [
            (
                Algorithm::Gmomatch,
                "merge_wieght=savings",
                "--set merge_wieght: unknown setting (known: cost, merge_weight",
            ),
            (Algorithm::Simonetto, "rounds=0", "--set rounds: '0' is out of range (allowed: 1 to 100)"),
            (Algorithm::AlonsoMora, "c_ko=0", "--set c_ko: '0' is out of range (allowed: 1 to 1000000)"),
            (Algorithm::AlonsoMora, "max_trip_size=big", "--set max_trip_size: must be a whole number from 1 to"),
            (Algorithm::AlonsoMora, "cost=total", "--set cost: 'total' is not delay, drive or duration"),
            (Algorithm::Exact, "formulation=lp", "--set formulation: 'lp' is not one of set-packing, arc"),
            (Algorithm::Exact, "time_limit_s=0", "--set time_limit_s: '0' must be a positive number of seconds"),
            (Algorithm::StatusQuo, "k=1", "--set k: this algorithm has no settings"),
        ] {
            let e = a.matcher(&set(&[item])).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(e.starts_with(msg), "{a} {item}: {e}");
        }
        let e = Algorithm::Simonetto
            .matcher(&set(&["max_exact_stops=4", "exhaustive_max_passengers=2"]))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("not both"), "{e}");
    }
}
