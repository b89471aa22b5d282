//! The stored payload of a ground identification: every number as its IEEE 754 bits, so that a
//! restarted service answers exactly what it answered before.

use crate::domain::bands::Band;
use crate::domain::ground::{HalfSpace, Layer, LayeredGround};
use crate::domain::ground_identification::{
    DistanceLevels, Estimate, Identification, Parameter, Part, PhaseVelocityFit, Quantity,
};

use super::Kind;
use super::codec::{Persist, Reader, Writer};

fn write_soil(out: &mut Writer, soil: &HalfSpace) {
    for value in [
        soil.s_wave_m_s(),
        soil.p_wave_m_s(),
        soil.density_kg_m3(),
        soil.damping_ratio(),
    ] {
        out.f64(value);
    }
}

fn read_soil(input: &mut Reader<'_>) -> Option<HalfSpace> {
    HalfSpace::new(input.f64()?, input.f64()?, input.f64()?, input.f64()?).ok()
}

fn write_levels(out: &mut Writer, sets: &[DistanceLevels]) {
    out.len(sets.len());
    for set in sets {
        out.f64(set.distance_m);
        out.len(set.levels_db.len());
        for &(band, level) in &set.levels_db {
            out.band(band);
            out.f64(level);
        }
    }
}

fn read_levels(input: &mut Reader<'_>) -> Option<Vec<DistanceLevels>> {
    let count = input.len(12)?;
    (0..count)
        .map(|_| {
            let distance_m = input.f64()?;
            let bands = input.len(9)?;
            let levels_db = (0..bands)
                .map(|_| Some((input.band()?, input.f64()?)))
                .collect::<Option<Vec<_>>>()?;
            Some(DistanceLevels {
                distance_m,
                levels_db,
            })
        })
        .collect()
}

const QUANTITIES: [Quantity; 5] = [
    Quantity::SWave,
    Quantity::PoissonRatio,
    Quantity::DampingRatio,
    Quantity::Thickness,
    Quantity::SWaveRatio,
];

fn write_estimate(out: &mut Writer, estimate: &Estimate) {
    let parameter = &estimate.parameter;
    let quantity = QUANTITIES
        .iter()
        .position(|q| *q == parameter.quantity)
        .expect("every quantity is listed");
    out.u8(quantity as u8);
    match parameter.part {
        Part::Layer(i) => {
            out.u8(0);
            out.len(i);
        }
        Part::HalfSpace => out.u8(1),
        Part::All => out.u8(2),
    }
    for value in [
        parameter.bounds.0,
        parameter.bounds.1,
        estimate.value,
        estimate.interval.0,
        estimate.interval.1,
    ] {
        out.f64(value);
    }
    out.u8(u8::from(estimate.identified));
    out.u8(match estimate.at_bound {
        None => 0,
        Some(false) => 1,
        Some(true) => 2,
    });
}

fn read_estimate(input: &mut Reader<'_>) -> Option<Estimate> {
    let quantity = *QUANTITIES.get(input.u8()? as usize)?;
    let part = match input.u8()? {
        0 => Part::Layer(input.u32()? as usize),
        1 => Part::HalfSpace,
        2 => Part::All,
        _ => return None,
    };
    let bounds = (input.f64()?, input.f64()?);
    let value = input.f64()?;
    let interval = (input.f64()?, input.f64()?);
    let identified = match input.u8()? {
        0 => false,
        1 => true,
        _ => return None,
    };
    let at_bound = match input.u8()? {
        0 => None,
        1 => Some(false),
        2 => Some(true),
        _ => return None,
    };
    Some(Estimate {
        parameter: Parameter {
            quantity,
            part,
            bounds,
        },
        value,
        interval,
        identified,
        at_bound,
    })
}

impl Persist for Identification {
    const KIND: Kind = Kind::GroundIdentification;

    fn encode(&self) -> Vec<u8> {
        let mut out = Writer::default();
        out.len(self.ground.layers().len());
        for layer in self.ground.layers() {
            out.f64(layer.thickness_m);
            write_soil(&mut out, &layer.soil);
        }
        write_soil(&mut out, self.ground.halfspace());
        out.len(self.estimates.len());
        for estimate in &self.estimates {
            write_estimate(&mut out, estimate);
        }
        write_levels(&mut out, &self.fitted);
        write_levels(&mut out, &self.residuals);
        write_levels(&mut out, &self.predicted);
        out.f64(self.rms_misfit_db);
        out.len(self.dispersion.len());
        for fit in &self.dispersion {
            out.f64(fit.frequency_hz);
            out.f64(fit.measured_m_s);
            // NaN stands for no trapped mode: a fitted phase velocity is always finite.
            out.f64(fit.fitted_m_s.unwrap_or(f64::NAN));
        }
        out.len(self.evaluations);
        out.f64(self.residual_scale);
        out.len(self.unreached_bands.len());
        for &band in &self.unreached_bands {
            out.band(band);
        }
        out.f64(self.computation_seconds);
        out.0
    }

    fn decode(bytes: &[u8]) -> Option<Self> {
        let mut input = Reader(bytes);
        let layers = input.len(40)?;
        let layers = (0..layers)
            .map(|_| {
                let thickness_m = input.f64()?;
                Some(Layer {
                    thickness_m,
                    soil: read_soil(&mut input)?,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let ground = LayeredGround::new(layers, read_soil(&mut input)?).ok()?;
        let estimates = input.len(44)?;
        let estimates = (0..estimates)
            .map(|_| read_estimate(&mut input))
            .collect::<Option<Vec<_>>>()?;
        let fitted = read_levels(&mut input)?;
        let residuals = read_levels(&mut input)?;
        let predicted = read_levels(&mut input)?;
        let rms_misfit_db = input.f64()?;
        let fits = input.len(24)?;
        let dispersion = (0..fits)
            .map(|_| {
                let (frequency_hz, measured_m_s) = (input.f64()?, input.f64()?);
                let fitted = input.f64()?;
                Some(PhaseVelocityFit {
                    frequency_hz,
                    measured_m_s,
                    fitted_m_s: (!fitted.is_nan()).then_some(fitted),
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let evaluations = input.u32()? as usize;
        let residual_scale = input.f64()?;
        let unreached = input.len(1)?;
        let unreached_bands = (0..unreached)
            .map(|_| input.band())
            .collect::<Option<Vec<Band>>>()?;
        let computation_seconds = input.f64()?;
        input.done().then_some(Identification {
            ground,
            estimates,
            fitted,
            residuals,
            rms_misfit_db,
            dispersion,
            predicted,
            evaluations,
            residual_scale,
            unreached_bands,
            computation_seconds,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::ground_identification::Bounds;

    fn identification() -> Identification {
        let soil = HalfSpace::new(150.0, 300.0, 1800.0, 0.04).unwrap();
        let band = |hz| Band::from_frequency(hz).unwrap();
        let levels = |d: f64| DistanceLevels {
            distance_m: d,
            levels_db: vec![(band(10.0), -130.123_456_789), (band(12.5), -131.0 / 3.0)],
        };
        let bounds = Bounds::default();
        Identification {
            ground: LayeredGround::new(
                vec![Layer {
                    thickness_m: 2.5,
                    soil,
                }],
                HalfSpace::medium_soil(),
            )
            .unwrap(),
            estimates: vec![Estimate {
                parameter: Parameter {
                    quantity: Quantity::Thickness,
                    part: Part::Layer(0),
                    bounds: bounds.thickness_m,
                },
                value: 2.5,
                interval: (2.1, 3.3),
                identified: true,
                at_bound: Some(true),
            }],
            fitted: vec![levels(8.0), levels(16.0)],
            residuals: vec![levels(8.0)],
            rms_misfit_db: 0.1 / 3.0,
            dispersion: vec![
                PhaseVelocityFit {
                    frequency_hz: 5.0,
                    measured_m_s: 260.0,
                    fitted_m_s: None,
                },
                PhaseVelocityFit {
                    frequency_hz: 40.0,
                    measured_m_s: 112.0,
                    fitted_m_s: Some(112.0 / 3.0),
                },
            ],
            predicted: vec![levels(24.0)],
            evaluations: 117,
            residual_scale: 0.7,
            unreached_bands: vec![band(10.0)],
            computation_seconds: 1.25,
        }
    }

    #[test]
    fn an_identification_reads_back_bit_for_bit_and_garbage_is_refused() {
        let value = identification();
        let bytes = value.encode();
        assert_eq!(Identification::decode(&bytes), Some(value));
        assert_eq!(Identification::decode(&bytes[..bytes.len() - 1]), None);
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(Identification::decode(&longer), None);
        assert_eq!(Identification::decode(&[0xff; 64]), None);
    }
}
