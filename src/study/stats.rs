//! Summary statistics of a sample: count, mean, median, 95th percentile, extremes.

use serde::Serialize;

/// The statistics of a sample (`None` for an empty one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: Option<f64>,
    /// Median (the mean of the two middle values for an even size).
    pub median: Option<f64>,
    /// 95th percentile, nearest rank.
    pub p95: Option<f64>,
    /// Smallest value.
    pub min: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
}

impl Summary {
    /// The statistics of `values` (non-finite values are a caller bug and are skipped).
    pub fn of(values: impl Iterator<Item = f64>) -> Self {
        let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Summary::default();
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
        Summary {
            n,
            mean: Some(v.iter().sum::<f64>() / n as f64),
            median: Some(median),
            p95: Some(v[rank - 1]),
            min: Some(v[0]),
            max: Some(v[n - 1]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Summary;

    #[test]
    fn known_values() {
        let s = Summary::of((1..=20).map(f64::from));
        assert_eq!(
            (s.n, s.mean, s.median, s.p95, s.min, s.max),
            (20, Some(10.5), Some(10.5), Some(19.0), Some(1.0), Some(20.0))
        );
        let odd = Summary::of([3.0, 1.0, 2.0].into_iter());
        assert_eq!((odd.median, odd.p95), (Some(2.0), Some(3.0)));
        assert_eq!(Summary::of(std::iter::empty()), Summary::default());
    }
}
