//! Summary statistics of a sample: count, mean, median, 95th percentile, extremes; the mean with its
//! 95 % confidence interval (Student t).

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

/// A sample's mean with the half-width of its two-sided 95 % confidence interval, Student t with
/// `n − 1` degrees of freedom: `t(0.975, n − 1) · s / √n`, `s` the sample standard deviation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeanCi {
    /// Sample size (at least 1).
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// The interval's half-width; `None` for one value (no spread to estimate).
    pub half_width: Option<f64>,
}

impl MeanCi {
    /// The mean and interval of `values` (non-finite values skipped); `None` for an empty sample.
    /// O(n).
    ///
    /// ```
    /// use ridematch::study::stats::MeanCi;
    /// let m = MeanCi::of(&[1.0, 2.0, 3.0]).unwrap();
    /// // s = 1, t(0.975, 2) = 4.3027: half-width 4.3027 / √3
    /// assert!((m.mean - 2.0).abs() < 1e-12 && (m.half_width.unwrap() - 2.48414).abs() < 1e-4);
    /// assert_eq!(MeanCi::of(&[5.0]).unwrap().half_width, None);
    /// ```
    pub fn of(values: &[f64]) -> Option<Self> {
        let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return None;
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        let half_width = (n > 1).then(|| {
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            student_t_975(n - 1) * (var / n as f64).sqrt()
        });
        Some(MeanCi { n, mean, half_width })
    }

    /// The interval's half-width, 0 when there is none.
    pub fn hw(&self) -> f64 {
        self.half_width.unwrap_or(0.0)
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom (`df ≥ 1`; `df = 0` is read as 1):
/// tabulated to four decimals up to 30, beyond by the Cornish–Fisher expansion around the normal
/// quantile 1.959964 (error below 1e-4 there).
pub fn student_t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281, 2.2010, 2.1788, 2.1604,
        2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860, 2.0796, 2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518,
        2.0484, 2.0452, 2.0423,
    ];
    if df <= TABLE.len() {
        return TABLE[df.max(1) - 1];
    }
    let (z, v) = (1.959_964_f64, df as f64);
    z + (z.powi(3) + z) / (4.0 * v)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * v * v)
        + (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / (384.0 * v.powi(3))
}

#[cfg(test)]
mod tests {
    use super::{student_t_975, MeanCi, Summary};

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

    #[test]
    fn mean_ci_by_hand() {
        // 2, 4, 9: mean 5, s² = (9 + 1 + 16) / 2 = 13, half-width t(0.975, 2) · √(13 / 3) = 4.3027 · 2.08167.
        let m = MeanCi::of(&[2.0, 4.0, 9.0]).expect("three values");
        assert_eq!(m.n, 3);
        assert!((m.mean - 5.0).abs() < 1e-12);
        assert!((m.half_width.expect("n > 1") - 8.956_74).abs() < 1e-4);
        let one = MeanCi::of(&[7.5]).expect("one value");
        assert_eq!((one.n, one.half_width, one.hw()), (1, None, 0.0));
        assert!(MeanCi::of(&[]).is_none());
        assert!(MeanCi::of(&[f64::NAN]).is_none());
    }

    #[test]
    fn t_quantiles_match_the_tables() {
        // Standard t-table values (e.g. NIST/SEMATECH e-Handbook, Table 1.3.6.7.2).
        for (df, t) in [(1, 12.706), (4, 2.776), (30, 2.042), (40, 2.021), (60, 2.000), (120, 1.980), (100_000, 1.960)]
        {
            assert!((student_t_975(df) - t).abs() < 1.5e-3, "df {df}: {}", student_t_975(df));
        }
    }
}
