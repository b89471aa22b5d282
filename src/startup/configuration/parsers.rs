//! The value parsers of the command line's numbers: each refuses what is out of its range with
//! a message naming the range.

pub(super) fn parse_ttl_hours(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(hours) if hours.is_finite() && hours > 0.0 && hours <= 24.0 * 366.0 => Ok(hours),
        _ => Err(format!("{text} is not a number of hours in (0, 8784]")),
    }
}

pub(super) fn parse_positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(seconds) if seconds.is_finite() && seconds > 0.0 && seconds <= 86_400.0 => Ok(seconds),
        _ => Err(format!("{text} is not a number of seconds in (0, 86400]")),
    }
}

fn parse_count(text: &str, range: std::ops::RangeInclusive<usize>) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if range.contains(&n) => Ok(n),
        _ => Err(format!(
            "{text} is not a whole number from {} to {}",
            range.start(),
            range.end()
        )),
    }
}

pub(super) fn parse_worker_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=4096)
}

pub(super) fn parse_job_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=10_000)
}

pub(super) fn parse_level_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=1000)
}

pub(super) fn parse_upload_mib(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=1_048_576)
}

pub(super) fn parse_store_mib(text: &str) -> Result<u64, String> {
    parse_count(text, 1..=16 * 1_048_576).map(|mib| mib as u64)
}

pub(super) fn parse_connection_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=1_000_000)
}

pub(super) fn parse_queue_capacity(text: &str) -> Result<usize, String> {
    parse_count(text, 0..=1_000_000)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The message of every value in `refused`, each of which must be refused.
    fn refused<T: std::fmt::Debug>(parse: fn(&str) -> Result<T, String>, refused: &[&str]) {
        for text in refused {
            let message = parse(text).expect_err(text);
            assert!(
                message.starts_with(&format!("{text} is not a ")),
                "{message}"
            );
        }
    }

    #[test]
    fn seconds_are_positive_and_at_most_a_day() {
        // (0, 86400]: a zero or negative timeout would fire at once, and none is longer than a
        // day; not-a-number and infinity are no durations.
        assert_eq!(parse_positive_seconds("0.001"), Ok(0.001));
        assert_eq!(parse_positive_seconds("86400"), Ok(86_400.0));
        assert_eq!(
            parse_positive_seconds("0"),
            Err("0 is not a number of seconds in (0, 86400]".to_string())
        );
        refused(
            parse_positive_seconds,
            &["-1", "86400.5", "NaN", "inf", "ten", ""],
        );
    }

    #[test]
    fn a_cache_ttl_is_positive_and_at_most_a_leap_year_of_hours() {
        // (0, 8784]: 366 days of 24 hours.
        assert_eq!(parse_ttl_hours("0.5"), Ok(0.5));
        assert_eq!(parse_ttl_hours("8784"), Ok(8784.0));
        assert_eq!(
            parse_ttl_hours("8785"),
            Err("8785 is not a number of hours in (0, 8784]".to_string())
        );
        refused(parse_ttl_hours, &["0", "-3", "NaN", "infinity", "a week"]);
    }

    #[test]
    fn each_count_takes_whole_numbers_within_its_bounds_and_says_them() {
        // Each parser's range, inclusive at both ends; the message names both bounds.
        type Count = fn(&str) -> Result<usize, String>;
        let cases: [(Count, usize, usize); 6] = [
            (parse_worker_count, 1, 4096),
            (parse_job_count, 1, 10_000),
            (parse_level_count, 1, 1000),
            (parse_upload_mib, 1, 1_048_576),
            (parse_connection_count, 1, 1_000_000),
            (parse_queue_capacity, 0, 1_000_000),
        ];
        for (parse, low, high) in cases {
            assert_eq!(parse(&low.to_string()), Ok(low));
            assert_eq!(parse(&high.to_string()), Ok(high));
            let above = (high + 1).to_string();
            assert_eq!(
                parse(&above),
                Err(format!(
                    "{above} is not a whole number from {low} to {high}"
                ))
            );
            if low > 0 {
                let below = (low - 1).to_string();
                assert_eq!(
                    parse(&below),
                    Err(format!(
                        "{below} is not a whole number from {low} to {high}"
                    ))
                );
            }
            refused(parse, &["-1", "1.5", "2e3", "many", ""]);
        }
        // The persistent cache's bound, up to 16 TiB in MiB, as a u64.
        assert_eq!(parse_store_mib("16777216"), Ok(16 * 1_048_576));
        assert_eq!(
            parse_store_mib("0"),
            Err("0 is not a whole number from 1 to 16777216".to_string())
        );
        refused(parse_store_mib, &["16777217", "-5", "big"]);
    }
}
