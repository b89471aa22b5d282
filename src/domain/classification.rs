//! Classification and ranking of vehicles by their TVIs (method §7).

/// Class of a vehicle for one indicator, relative to the reference vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    Reference,
    /// ΔTVI ≤ −t.
    Lower,
    /// |ΔTVI| < t.
    Comparable,
    /// ΔTVI ≥ +t.
    Higher,
}

/// A classification threshold t in dB: finite and positive.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct Threshold(f64);

impl Threshold {
    /// Default for TVI_1: the range within which the paper finds ΔTVI_1 stable (method §7).
    pub const VIBRATION_DEFAULT: Threshold = Threshold(1.0);
    /// Default for TVI_2 (method §7).
    pub const NOISE_DEFAULT: Threshold = Threshold(1.5);

    pub fn new(db: f64) -> Option<Threshold> {
        (db.is_finite() && db > 0.0).then_some(Threshold(db))
    }

    pub fn db(self) -> f64 {
        self.0
    }
}

/// Class of a non-reference vehicle from its ΔTVI. A ΔTVI within [`TIE_TOLERANCE_DB`] of the
/// threshold counts as reaching it: rounding must not flip a class.
pub fn classify(delta_db: f64, threshold: Threshold) -> Class {
    if delta_db <= -threshold.0 + TIE_TOLERANCE_DB {
        Class::Lower
    } else if delta_db >= threshold.0 - TIE_TOLERANCE_DB {
        Class::Higher
    } else {
        Class::Comparable
    }
}

/// Two TVIs this close are the same value: differences below this are rounding of computations
/// that would be equal in exact arithmetic.
pub const TIE_TOLERANCE_DB: f64 = 1e-9;

/// Competition ranks by ascending value (rank 1 = quietest; ties share a rank: 1, 2, 2, 4), and
/// the indices in rank order (ties in input order).
pub fn rank_ascending(values: &[f64]) -> (Vec<usize>, Vec<usize>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
    let mut ranks = vec![0; values.len()];
    for (position, &index) in order.iter().enumerate() {
        ranks[index] = if position > 0
            && (values[index] - values[order[position - 1]]).abs() <= TIE_TOLERANCE_DB
        {
            ranks[order[position - 1]]
        } else {
            position + 1
        };
    }
    (ranks, order)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_follow_the_thresholds_inclusively() {
        let t = Threshold::VIBRATION_DEFAULT;
        assert_eq!(classify(-1.0, t), Class::Lower);
        assert_eq!(classify(-0.99, t), Class::Comparable);
        assert_eq!(classify(0.0, t), Class::Comparable);
        assert_eq!(classify(1.0, t), Class::Higher);
        assert_eq!(classify(9.3, t), Class::Higher);
        // 58.6 dB − 57.6 dB in floating point.
        assert_eq!(classify(0.999_999_999_999_985_8, t), Class::Higher);
        assert_eq!(classify(-0.999_999_999_999_985_8, t), Class::Lower);
    }

    #[test]
    fn thresholds_must_be_positive_and_finite() {
        assert!(Threshold::new(0.0).is_none());
        assert!(Threshold::new(-1.0).is_none());
        assert!(Threshold::new(f64::INFINITY).is_none());
        assert_eq!(Threshold::new(2.0).map(Threshold::db), Some(2.0));
    }

    #[test]
    fn ties_share_a_rank_and_the_next_rank_is_skipped() {
        let (ranks, order) = rank_ascending(&[50.0, 48.0, 50.0, 60.0]);
        assert_eq!(ranks, vec![2, 1, 2, 4]);
        assert_eq!(order, vec![1, 0, 2, 3]);
    }

    #[test]
    fn near_equal_values_within_rounding_tie() {
        let (ranks, _) = rank_ascending(&[51.6, 51.6 + 1e-12, 40.0]);
        assert_eq!(ranks, vec![2, 2, 1]);
    }

    #[test]
    fn ranks_of_distinct_values_are_a_permutation() {
        let values = [3.0, 1.0, 2.0, 5.0, 4.0];
        let (ranks, order) = rank_ascending(&values);
        assert_eq!(ranks, vec![3, 1, 2, 5, 4]);
        for pair in order.windows(2) {
            assert!(values[pair[0]] < values[pair[1]]);
        }
    }
}
