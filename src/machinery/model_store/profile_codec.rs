//! The payload of a site profile (`POST /tvi` with a `site`, seconds of work): every field of
//! the profile but its site, which the caller gives back on reading (the key holds it, so the
//! site read with a profile is the site it was computed for).
//!
//! A profile names and describes itself in `&'static str`s written by the code; read back, each
//! distinct text is interned once (a handful of them, bounded: a file claiming more is refused).

use std::collections::HashSet;
use std::sync::Mutex;
use std::time::Duration;

use crate::domain::building::CouplingSource;
use crate::domain::ground::LineLength;
use crate::domain::profile::{
    ProfileBand, ProfileChange, Provenance, SiteModel, WeightingProfile, WeightingSet,
};
use crate::domain::reference::Quantity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::weighting::WmConvention;

use super::codec::{Reader, Writer};

/// Distinct texts interned at most: the code has about ten; garbage past this is refused.
const MAX_INTERNED: usize = 256;

/// `text` as a `&'static str`, the same one for equal texts; `None` once the bound is reached.
fn intern(text: String) -> Option<&'static str> {
    static TEXTS: Mutex<Option<HashSet<&'static str>>> = Mutex::new(None);
    let mut texts = TEXTS.lock().unwrap_or_else(|p| p.into_inner());
    let texts = texts.get_or_insert_with(HashSet::new);
    if let Some(&known) = texts.get(text.as_str()) {
        return Some(known);
    }
    if texts.len() >= MAX_INTERNED {
        return None;
    }
    let leaked: &'static str = Box::leak(text.into_boxed_str());
    texts.insert(leaked);
    Some(leaked)
}

fn write_str(out: &mut Writer, text: &str) {
    out.len(text.len());
    out.0.extend_from_slice(text.as_bytes());
}

fn read_string(input: &mut Reader) -> Option<String> {
    let len = input.len(1)?;
    let (text, rest) = input.0.split_at(len);
    input.0 = rest;
    String::from_utf8(text.to_vec()).ok()
}

fn write_option(out: &mut Writer, value: Option<f64>) {
    out.u8(u8::from(value.is_some()));
    out.f64(value.unwrap_or(0.0));
}

fn read_option(input: &mut Reader) -> Option<Option<f64>> {
    let (present, value) = (input.u8()?, input.f64()?);
    match present {
        0 => Some(None),
        1 => Some(Some(value)),
        _ => None,
    }
}

fn write_spectrum<Q: Quantity>(out: &mut Writer, spectrum: &BandSpectrum<Q>) {
    out.len(spectrum.len());
    for (band, level_db) in spectrum.iter() {
        out.band(band);
        out.f64(level_db);
    }
}

fn read_pairs(input: &mut Reader) -> Option<Vec<(crate::domain::bands::Band, f64)>> {
    let count = input.len(9)?;
    (0..count)
        .map(|_| Some((input.band()?, input.f64()?)))
        .collect()
}

fn read_spectrum<Q: Quantity>(input: &mut Reader) -> Option<BandSpectrum<Q>> {
    let levels = read_pairs(input)?;
    // Ascending, each band once: what `from_canonical` takes as given.
    levels
        .windows(2)
        .all(|w| w[0].0 < w[1].0)
        .then(|| BandSpectrum::from_canonical(levels))
}

fn write_pairs(out: &mut Writer, pairs: &[(crate::domain::bands::Band, f64)]) {
    out.len(pairs.len());
    for &(band, value) in pairs {
        out.band(band);
        out.f64(value);
    }
}

const COUPLING_SOURCES: [CouplingSource; 4] = [
    CouplingSource::Tabulated,
    CouplingSource::HeldFromLowestBand,
    CouplingSource::HeldFromHighestBand,
    CouplingSource::Given,
];

fn write_band(out: &mut Writer, band: &ProfileBand) {
    out.band(band.band);
    for value in [
        band.line_transfer_mobility_db,
        band.floor_coupling_db,
        band.room_radiation_db,
        band.wm_db,
        band.a_weighting_db,
    ] {
        out.f64(value);
    }
    let source = COUPLING_SOURCES
        .iter()
        .position(|s| *s == band.floor_coupling_source);
    out.u8(source.expect("every coupling source is listed") as u8);
    write_option(out, band.vibration_weighting_db);
    write_option(out, band.noise_weighting_db);
}

fn read_band(input: &mut Reader) -> Option<ProfileBand> {
    let band = input.band()?;
    let mut values = [0.0; 5];
    for value in &mut values {
        *value = input.f64()?;
    }
    let [
        line_transfer_mobility_db,
        floor_coupling_db,
        room_radiation_db,
        wm_db,
        a_weighting_db,
    ] = values;
    Some(ProfileBand {
        band,
        line_transfer_mobility_db,
        floor_coupling_db,
        floor_coupling_source: *COUPLING_SOURCES.get(input.u8()? as usize)?,
        room_radiation_db,
        wm_db,
        a_weighting_db,
        vibration_weighting_db: read_option(input)?,
        noise_weighting_db: read_option(input)?,
    })
}

/// The bytes of `profile`, its site left out.
pub(crate) fn encode_profile(profile: &WeightingProfile) -> Vec<u8> {
    let mut out = Writer::default();
    for text in [profile.id, profile.description, profile.limitations] {
        write_str(&mut out, text);
    }
    out.u32(profile.version);
    out.f64(profile.distance_m);
    match profile.line_length {
        LineLength::Infinite => out.u8(0),
        LineLength::Finite(metres) => {
            out.u8(1);
            out.f64(metres);
        }
    }
    out.len(profile.bands.len());
    profile
        .bands
        .iter()
        .for_each(|band| write_band(&mut out, band));
    out.len(profile.provenance.len());
    for provenance in &profile.provenance {
        write_str(&mut out, provenance.component);
        write_str(&mut out, provenance.unit);
        write_str(&mut out, &provenance.source);
    }
    write_spectrum(&mut out, &profile.weighting.vibration);
    write_spectrum(&mut out, &profile.weighting.noise);
    out.u8(u8::from(profile.site.is_some()));
    let convention = WmConvention::ALL
        .iter()
        .position(|c| *c == profile.wm_convention);
    out.u8(convention.expect("every convention is listed") as u8);
    out.u8(u8::from(profile.change_from_previous.is_some()));
    if let Some(change) = &profile.change_from_previous {
        out.u32(change.from_version);
        write_pairs(&mut out, &change.line_transfer_mobility_db);
        write_pairs(&mut out, &change.wm_db);
    }
    out.0
        .extend_from_slice(&profile.computation_time.as_secs().to_le_bytes());
    out.u32(profile.computation_time.subsec_nanos());
    out.0
}

fn read_line_length(input: &mut Reader) -> Option<LineLength> {
    match input.u8()? {
        0 => Some(LineLength::Infinite),
        1 => Some(LineLength::Finite(input.f64()?)),
        _ => None,
    }
}

fn read_provenance(input: &mut Reader) -> Option<Vec<Provenance>> {
    let count = input.len(12)?;
    (0..count)
        .map(|_| {
            Some(Provenance {
                component: intern(read_string(input)?)?,
                unit: intern(read_string(input)?)?,
                source: read_string(input)?,
            })
        })
        .collect()
}

fn read_change(input: &mut Reader) -> Option<Option<ProfileChange>> {
    match input.u8()? {
        0 => Some(None),
        1 => Some(Some(ProfileChange {
            from_version: input.u32()?,
            line_transfer_mobility_db: read_pairs(input)?,
            wm_db: read_pairs(input)?,
        })),
        _ => None,
    }
}

/// The profile of `bytes`, with `site` for its site when it had one; `None` for any bytes
/// [`encode_profile`] did not write.
pub(crate) fn decode_profile(bytes: &[u8], site: &SiteModel) -> Option<WeightingProfile> {
    let mut input = Reader(bytes);
    let (id, description, limitations) = (
        intern(read_string(&mut input)?)?,
        intern(read_string(&mut input)?)?,
        intern(read_string(&mut input)?)?,
    );
    let (version, distance_m) = (input.u32()?, input.f64()?);
    let line_length = read_line_length(&mut input)?;
    let band_count = input.len(60)?;
    let bands = (0..band_count)
        .map(|_| read_band(&mut input))
        .collect::<Option<Vec<_>>>()?;
    let provenance = read_provenance(&mut input)?;
    let weighting = WeightingSet {
        vibration: read_spectrum(&mut input)?,
        noise: read_spectrum(&mut input)?,
    };
    let had_site = match input.u8()? {
        0 => false,
        1 => true,
        _ => return None,
    };
    let wm_convention = *WmConvention::ALL.get(input.u8()? as usize)?;
    let change_from_previous = read_change(&mut input)?;
    let seconds = u64::from_le_bytes(input.0.get(..8)?.try_into().ok()?);
    input.0 = &input.0[8..];
    let nanos = input.u32()?;
    if !input.done() || nanos >= 1_000_000_000 {
        return None;
    }
    Some(WeightingProfile {
        id,
        version,
        description,
        limitations,
        distance_m,
        line_length,
        bands,
        provenance,
        weighting,
        site: had_site.then(|| site.clone()),
        wm_convention,
        change_from_previous,
        computation_time: Duration::new(seconds, nanos),
        // Only the built-in profiles are tabulated, and they are never stored.
        tabulated: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::building::BuildingTerms;
    use crate::domain::profile::{ProfileIdentity, assemble, nominal_site, profile_bands};

    /// A site profile assembled from a made-up TM_L (no model run), with a change record.
    fn profile() -> WeightingProfile {
        let tm_l = BandSpectrum::from_canonical(
            profile_bands()
                .into_iter()
                .map(|b| (b, -70.0 - b.centre_hz().sqrt() / 3.0)),
        );
        let identity = ProfileIdentity {
            id: "site",
            version: 3,
            description: "a site profile of a test",
            limitations: "made-up TM_L",
            distance_m: 16.0,
            line_length: LineLength::Finite(120.5),
            site: Some(nominal_site()),
            wm_convention: WmConvention::VelocityForm,
        };
        let started = std::time::Instant::now();
        let mut profile = assemble(
            identity,
            &tm_l,
            "a test".into(),
            &BuildingTerms::NominalGroundFloor,
            started,
        )
        .unwrap();
        let band = profile_bands()[3];
        profile.change_from_previous = Some(ProfileChange {
            from_version: 2,
            line_transfer_mobility_db: vec![(band, 0.1 / 3.0)],
            wm_db: vec![(band, -1.0 / 7.0)],
        });
        profile
    }

    #[test]
    fn a_site_profile_round_trips_with_the_site_given_back() {
        let profile = profile();
        let bytes = encode_profile(&profile);
        let back = decode_profile(&bytes, &nominal_site()).unwrap();
        // Debug prints every field, floats in their shortest exact form.
        assert_eq!(format!("{back:?}"), format!("{profile:?}"));
        assert_eq!(encode_profile(&back), bytes);
        // Interned: the same text is the same `&'static str`.
        let again = decode_profile(&bytes, &nominal_site()).unwrap();
        assert!(std::ptr::eq(again.description, back.description));
    }

    #[test]
    fn a_cut_or_padded_profile_does_not_decode() {
        let bytes = encode_profile(&profile());
        for len in [0, 1, 7, 40, bytes.len() / 2, bytes.len() - 1] {
            assert!(
                decode_profile(&bytes[..len], &nominal_site()).is_none(),
                "{len}"
            );
        }
        let mut longer = bytes;
        longer.push(0);
        assert!(decode_profile(&longer, &nominal_site()).is_none());
    }
}
