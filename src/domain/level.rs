//! Algebra of levels in dB (power quantities, 10·lg of a power ratio).
//!
//! Sums use the log-sum-exp form `max + 10·lg Σ 10^((L − max)/10)`: exact for every finite input
//! and never overflowing, whereas the textbook form overflows above about 3080 dB.

/// Energetic (incoherent) sum 10·lg Σ 10^(L/10). `None` for no levels.
pub fn energetic_sum(levels: impl IntoIterator<Item = f64> + Clone) -> Option<f64> {
    let max = levels.clone().into_iter().reduce(f64::max)?;
    let sum: f64 = levels
        .into_iter()
        // 10^(x/10) as exp(x·ln10/10): the same value to a few ulp, at a third of powf's cost.
        .map(|level| ((level - max) * (std::f64::consts::LN_10 / 10.0)).exp())
        .sum();
    Some(max + 10.0 * sum.log10())
}

/// Energetic mean 10·lg((1/n) Σ 10^(L/10)). `None` for no levels.
pub fn energetic_mean(levels: impl IntoIterator<Item = f64> + Clone) -> Option<f64> {
    let count = levels.clone().into_iter().count();
    energetic_sum(levels).map(|sum| sum - 10.0 * (count as f64).log10())
}

/// Arithmetic mean of levels in dB. `None` for no levels.
pub fn arithmetic_mean(levels: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (count, sum) = levels
        .into_iter()
        .fold((0usize, 0.0), |(n, s), level| (n + 1, s + level));
    (count > 0).then(|| sum / count as f64)
}

/// 10·lg 2: what doubling the power adds.
pub const DOUBLING_DB: f64 = 3.010_299_956_639_812;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn two_equal_levels_add_3_01_db() {
        assert!((energetic_sum([60.0, 60.0]).unwrap() - 63.0103).abs() < 1e-4);
        assert!((energetic_sum([60.0, 60.0]).unwrap() - 60.0 - DOUBLING_DB).abs() < 1e-12);
    }

    #[test]
    fn empty_input_has_no_sum_or_mean() {
        assert_eq!(energetic_sum(std::iter::empty()), None);
        assert_eq!(energetic_mean(std::iter::empty()), None);
        assert_eq!(arithmetic_mean(std::iter::empty()), None);
    }

    #[test]
    fn huge_levels_do_not_overflow() {
        let sum = energetic_sum([5000.0, 5000.0]).unwrap();
        assert!((sum - 5000.0 - DOUBLING_DB).abs() < 1e-9);
    }

    fn levels() -> impl Strategy<Value = Vec<f64>> {
        prop::collection::vec(-200.0f64..200.0, 1..30)
    }

    proptest! {
        #[test]
        fn sum_is_at_least_the_largest_and_at_most_largest_plus_10lg_n(ls in levels()) {
            let sum = energetic_sum(ls.iter().copied()).unwrap();
            let max = ls.iter().copied().fold(f64::MIN, f64::max);
            prop_assert!(sum >= max - 1e-9);
            prop_assert!(sum <= max + 10.0 * (ls.len() as f64).log10() + 1e-9);
        }

        #[test]
        fn sum_is_independent_of_order(mut ls in levels()) {
            let forward = energetic_sum(ls.iter().copied()).unwrap();
            ls.reverse();
            let backward = energetic_sum(ls.iter().copied()).unwrap();
            prop_assert!((forward - backward).abs() < 1e-9);
        }

        #[test]
        fn shifting_every_level_shifts_sum_and_means(ls in levels(), shift in -100.0f64..100.0) {
            let shifted: Vec<f64> = ls.iter().map(|l| l + shift).collect();
            let d_sum = energetic_sum(shifted.iter().copied()).unwrap() - energetic_sum(ls.iter().copied()).unwrap();
            let d_emean = energetic_mean(shifted.iter().copied()).unwrap() - energetic_mean(ls.iter().copied()).unwrap();
            let d_amean = arithmetic_mean(shifted.iter().copied()).unwrap() - arithmetic_mean(ls.iter().copied()).unwrap();
            prop_assert!((d_sum - shift).abs() < 1e-9);
            prop_assert!((d_emean - shift).abs() < 1e-9);
            prop_assert!((d_amean - shift).abs() < 1e-9);
        }

        #[test]
        fn sum_is_associative(a in levels(), b in levels()) {
            let whole = energetic_sum(a.iter().chain(b.iter()).copied()).unwrap();
            let parts = energetic_sum([energetic_sum(a.iter().copied()).unwrap(), energetic_sum(b.iter().copied()).unwrap()]).unwrap();
            prop_assert!((whole - parts).abs() < 1e-9);
        }

        // Jensen's inequality: the energetic mean is never below the arithmetic mean of the dB
        // values, and both lie between the extremes.
        #[test]
        fn energetic_mean_is_at_least_the_arithmetic_mean(ls in levels()) {
            let e = energetic_mean(ls.iter().copied()).unwrap();
            let a = arithmetic_mean(ls.iter().copied()).unwrap();
            let max = ls.iter().copied().fold(f64::MIN, f64::max);
            let min = ls.iter().copied().fold(f64::MAX, f64::min);
            prop_assert!(e >= a - 1e-9);
            prop_assert!(e <= max + 1e-9 && a >= min - 1e-9);
        }

        #[test]
        fn means_of_equal_levels_are_that_level(level in -200.0f64..200.0, n in 1usize..20) {
            let ls = vec![level; n];
            prop_assert!((energetic_mean(ls.iter().copied()).unwrap() - level).abs() < 1e-9);
            prop_assert!((arithmetic_mean(ls.iter().copied()).unwrap() - level).abs() < 1e-9);
        }
    }
}
