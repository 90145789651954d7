//! Demand over time: an OD matrix per 5-minute slice turned into a seeded stream of trips.
//!
//! Each slice's trips are a Poisson process: the number of trips of an OD cell in slice `k` is Poisson
//! with mean `total · w_k / Σ w · m_od / Σ m` (the slice's share of the total trip count times the cell's
//! share of the matrix), their request times uniform over the slice's whole seconds. Then exactly
//! `round(share · N)` of the `N` trips, drawn uniformly without replacement, ride share; the others
//! drive as private background vehicles. Same cells, slices and seed: the same trips.

use crate::ids::NodeId;
use crate::units::Seconds;
use crate::{short_number, Error};
use rand::seq::index::sample;
use rand::Rng;
use rand_distr::{Distribution, Poisson};

/// One trip of the demand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Trip {
    /// Position in the stream (ordered by request time, then draw order).
    pub id: u32,
    /// Origin node.
    pub origin: NodeId,
    /// Destination node.
    pub destination: NodeId,
    /// Request (departure) time, seconds.
    pub time: Seconds,
    /// Whether the trip rides share (otherwise it drives as background traffic).
    pub shared: bool,
    /// Passengers (of a shared trip).
    pub pax: u32,
}

/// What a demand stream is drawn from.
#[derive(Clone, Debug, PartialEq)]
pub struct DemandSpec {
    /// OD cells `(origin, destination, weight)`; weights need not sum to 1.
    pub cells: Vec<(NodeId, NodeId, f64)>,
    /// Start of the first slice, seconds.
    pub start: Seconds,
    /// Slice length, seconds (the paper's 5 minutes: 300).
    pub slice_s: Seconds,
    /// Relative weight of each slice (equal weights spread the trips evenly).
    pub slices: Vec<f64>,
    /// Expected number of trips over all slices.
    pub trips: f64,
    /// Share of the trips that ride share, in `[0, 1]`.
    pub shared_share: f64,
    /// Passengers of each shared trip.
    pub pax: u32,
}

impl DemandSpec {
    /// Checks the fields, naming the first bad one.
    ///
    /// # Errors
    /// No cell or slice with positive weight, a negative or non-finite weight, a non-positive slice
    /// length, a negative or non-finite trip count, or a share outside `[0, 1]`.
    pub fn validate(&self) -> Result<(), Error> {
        let bad_weight = |w: f64| !(w.is_finite() && w >= 0.0);
        if let Some(i) = self.cells.iter().position(|c| bad_weight(c.2)) {
            return Err(Error::invalid(
                format!("demand.cells[{i}]"),
                format!("weight {} is not a finite non-negative number", self.cells[i].2),
            ));
        }
        if !self.cells.iter().any(|c| c.2 > 0.0) {
            return Err(Error::invalid("demand", "no OD cell has a positive weight"));
        }
        if let Some(k) = self.slices.iter().position(|&w| bad_weight(w)) {
            return Err(Error::invalid(
                format!("demand.slices[{k}]"),
                format!("weight {} is not a finite non-negative number", short_number(self.slices[k])),
            ));
        }
        if !self.slices.iter().any(|&w| w > 0.0) {
            return Err(Error::invalid("demand.slices", "no slice has a positive weight"));
        }
        if self.slice_s <= 0 {
            return Err(Error::invalid("demand.slice_s", format!("{} must be positive", self.slice_s)));
        }
        if !(self.trips.is_finite() && self.trips >= 0.0) {
            return Err(Error::invalid(
                "demand.trips",
                format!("{} is not a non-negative number", short_number(self.trips)),
            ));
        }
        if !(0.0..=1.0).contains(&self.shared_share) {
            return Err(Error::invalid(
                "demand.shared_share",
                format!("{} is not between 0 and 1", short_number(self.shared_share)),
            ));
        }
        Ok(())
    }
}

/// Draws the trips of `spec`, ordered by request time. `O(cells · slices + trips log trips)`.
///
/// # Errors
/// A spec that fails [`DemandSpec::validate`].
pub fn draw_trips(spec: &DemandSpec, rng: &mut impl Rng) -> Result<Vec<Trip>, Error> {
    spec.validate()?;
    let cell_total: f64 = spec.cells.iter().map(|c| c.2).sum();
    let slice_total: f64 = spec.slices.iter().sum();
    let mut drawn: Vec<(Seconds, NodeId, NodeId)> = Vec::new();
    for (k, &w_k) in spec.slices.iter().enumerate() {
        let slice_start = spec.start + k as Seconds * spec.slice_s;
        for &(o, d, w) in &spec.cells {
            let mean = spec.trips * (w_k / slice_total) * (w / cell_total);
            if mean <= 0.0 {
                continue;
            }
            let n = Poisson::new(mean).map(|p| p.sample(rng) as u64).unwrap_or(0);
            for _ in 0..n {
                drawn.push((slice_start + rng.gen_range(0..spec.slice_s), o, d));
            }
        }
    }
    // Stable: equal times keep their draw order.
    drawn.sort_by_key(|t| t.0);
    let n = drawn.len();
    let n_shared = ((spec.shared_share * n as f64).round() as usize).min(n);
    let mut shared = vec![false; n];
    for i in sample(rng, n, n_shared) {
        shared[i] = true;
    }
    Ok(drawn
        .into_iter()
        .zip(shared)
        .enumerate()
        .map(|(i, ((time, origin, destination), shared))| Trip {
            id: i as u32,
            origin,
            destination,
            time,
            shared,
            pax: spec.pax,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn spec(trips: f64, slices: Vec<f64>) -> DemandSpec {
        DemandSpec {
            pax: 1,
            cells: vec![(NodeId(0), NodeId(1), 1.0), (NodeId(1), NodeId(2), 9.0)],
            start: 27_900,
            slice_s: 300,
            slices,
            trips,
            shared_share: 0.25,
        }
    }

    fn draw(s: &DemandSpec, seed: u64) -> Vec<Trip> {
        draw_trips(s, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap()
    }

    #[test]
    fn counts_follow_the_poisson_means() {
        // 200 draws of 500 expected trips over slices weighted 1 : 3 and cells 1 : 9. The mean count has
        // a standard deviation of √500 / √200 ≈ 1.6; the shares of slice 2 and cell 2 have ≈ 0.001.
        let s = spec(500.0, vec![1.0, 3.0]);
        let (mut total, mut late, mut heavy) = (0usize, 0usize, 0usize);
        for seed in 0..200 {
            let trips = draw(&s, seed);
            total += trips.len();
            late += trips.iter().filter(|t| t.time >= 28_200).count();
            heavy += trips.iter().filter(|t| t.origin == NodeId(1)).count();
        }
        let mean = total as f64 / 200.0;
        assert!((mean - 500.0).abs() < 5.0, "mean count {mean}");
        assert!((late as f64 / total as f64 - 0.75).abs() < 0.005, "slice 2 share {}", late as f64 / total as f64);
        assert!((heavy as f64 / total as f64 - 0.9).abs() < 0.005, "cell 2 share {}", heavy as f64 / total as f64);
    }

    #[test]
    fn times_lie_in_their_slices_in_order_and_the_shared_share_is_exact() {
        let s = spec(1000.0, vec![1.0, 1.0, 1.0]);
        let trips = draw(&s, 7);
        assert!(trips.windows(2).all(|w| w[0].time <= w[1].time));
        assert!(trips.iter().all(|t| (27_900..28_800).contains(&t.time)));
        assert!(trips.iter().enumerate().all(|(i, t)| t.id as usize == i));
        let shared = trips.iter().filter(|t| t.shared).count();
        assert_eq!(shared, (0.25 * trips.len() as f64).round() as usize);
        assert_eq!(trips, draw(&s, 7), "same seed, same trips");
        assert_ne!(trips, draw(&s, 8));
    }

    #[test]
    fn bad_specs_name_their_field() {
        let mut s = spec(10.0, vec![1.0]);
        s.shared_share = 1.5;
        assert!(draw_trips(&s, &mut ChaCha8Rng::seed_from_u64(0)).unwrap_err().to_string().contains("shared_share"));
        let mut s = spec(10.0, vec![0.0]);
        assert!(s.validate().unwrap_err().to_string().contains("slices"));
        s.slices = vec![1.0];
        s.cells[1].2 = f64::NAN;
        assert!(s.validate().unwrap_err().to_string().contains("demand.cells[1]"));
        s.cells[1].2 = 1.0;
        s.trips = -1.0;
        assert!(s.validate().unwrap_err().to_string().contains("demand.trips"));
    }
}
