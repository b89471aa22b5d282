//! The model's innermost sums compiled a second time for the wider vector unit of the machine
//! they run on (AVX2 on x86-64, chosen at run time), the baseline build being for the oldest
//! x86-64. Only the width of the vectors changes, never an operation (no fused multiply–add, no
//! reordered sums), so both builds give the same numbers to the bit
//! (`the_wider_vector_unit_gives_the_same_numbers_to_the_bit`).

/// Whether the processor has AVX2 (and the wider unit is not turned off for a test). Callers
/// pair an `#[inline(always)]` body with a `#[target_feature(enable = "avx2")]` twin that only
/// calls it, and call the twin where this holds: the body, and what it calls inline, is then
/// compiled for the unit it runs on.
#[inline(always)]
pub(super) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && !portable_only()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the wider unit is turned off, for the test that compares both builds.
#[cfg(test)]
fn portable_only() -> bool {
    PORTABLE_ONLY.with(|cell| cell.get())
}

#[cfg(not(test))]
#[inline(always)]
fn portable_only() -> bool {
    false
}

#[cfg(test)]
thread_local! {
    static PORTABLE_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

#[cfg(test)]
mod tests {
    use super::PORTABLE_ONLY;
    use crate::domain::ground::{HalfSpace, LayeredGround};
    use crate::domain::track::{BallastedTrack, Track};
    use crate::domain::track_ground::{Discretisation, Site, StripCoupling};

    #[test]
    fn the_wider_vector_unit_gives_the_same_numbers_to_the_bit() {
        let site = Site {
            track: Track::Ballasted(BallastedTrack::table2()),
            ground: LayeredGround::homogeneous(HalfSpace::medium_soil()),
            coupling: StripCoupling::RigidStrip,
        };
        let disc = Discretisation::default();
        let respond = |portable: bool, f: f64| {
            PORTABLE_ONLY.with(|cell| cell.set(portable));
            let response = site.respond(f, &[8.0, 32.0], &disc);
            PORTABLE_ONLY.with(|cell| cell.set(false));
            response
        };
        for f in [3.15, 63.0, 250.0] {
            assert_eq!(respond(true, f), respond(false, f), "{f} Hz");
        }
    }
}
