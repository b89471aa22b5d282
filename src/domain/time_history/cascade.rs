//! The inner loops of the filter bank: band-pass sections run over a level's signal.
//!
//! Bands on the same decimation level read the same input, so they run together, `LANES` at a
//! time: their sections are independent chains, which the processor overlaps (and the compiler
//! packs into vector registers) where one band's chain alone waits on each multiply-add.

use super::butterworth::{BUTTERWORTH_ORDER, BandpassSection};

type Sections = [BandpassSection; BUTTERWORTH_ORDER];

/// Bands run together in one pass over their input.
const LANES: usize = 2;

/// `input` through the sections in series, sample by sample, in the transposed direct form II
/// of g·(1 − z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²): y = g·x + s1, s1 ← s2 − a1·y, s2 ← −g·x − a2·y.
pub fn run_sections(sections: &Sections, input: &[f64]) -> Vec<f64> {
    let mut output = vec![0.0; input.len()];
    Lanes::<1>::new(&[sections]).run(input, [&mut output[..]]);
    output
}

/// Each band's sections over the same `input`; outputs in the order of `bands`.
pub fn run_bands(bands: &[&Sections], input: &[f64]) -> Vec<Vec<f64>> {
    let mut outputs: Vec<Vec<f64>> = bands.iter().map(|_| vec![0.0; input.len()]).collect();
    let mut chains = Chains::new(bands);
    let mut slices: Vec<&mut [f64]> = outputs.iter_mut().map(|o| &mut o[..]).collect();
    chains.run(input, &mut slices);
    outputs
}

/// The bands of one level with their section states: run block after block, they give the
/// same samples as one run over the whole signal.
#[derive(Clone, Debug)]
pub struct Chains {
    pairs: Vec<Lanes<LANES>>,
    single: Option<Lanes<1>>,
}

impl Chains {
    /// The bands at rest.
    pub fn new(bands: &[&Sections]) -> Self {
        let mut pairs = Vec::new();
        let mut single = None;
        for chunk in bands.chunks(LANES) {
            if let [a, b] = chunk {
                pairs.push(Lanes::new(&[*a, *b]));
            } else {
                single = Some(Lanes::new(&[chunk[0]]));
            }
        }
        Self { pairs, single }
    }

    /// `input` through every band, into `outputs` (one per band, each as long as `input`).
    pub fn run(&mut self, input: &[f64], outputs: &mut [&mut [f64]]) {
        let mut outs = outputs.chunks_mut(LANES);
        for pair in &mut self.pairs {
            let [a, b] = outs.next().expect("one output per band") else {
                unreachable!()
            };
            pair.run(input, [a, b]);
        }
        if let Some(single) = &mut self.single {
            let [a] = outs.next().expect("one output per band") else {
                unreachable!()
            };
            single.run(input, [a]);
        }
    }
}

/// `L` bands' coefficients and section states, lane by lane.
#[derive(Clone, Debug)]
struct Lanes<const L: usize> {
    gain: [[f64; L]; BUTTERWORTH_ORDER],
    a1: [[f64; L]; BUTTERWORTH_ORDER],
    a2: [[f64; L]; BUTTERWORTH_ORDER],
    s1: [[f64; L]; BUTTERWORTH_ORDER],
    s2: [[f64; L]; BUTTERWORTH_ORDER],
}

impl<const L: usize> Lanes<L> {
    fn new(bands: &[&Sections; L]) -> Self {
        let mut lanes = Self {
            gain: [[0.0; L]; BUTTERWORTH_ORDER],
            a1: [[0.0; L]; BUTTERWORTH_ORDER],
            a2: [[0.0; L]; BUTTERWORTH_ORDER],
            s1: [[0.0; L]; BUTTERWORTH_ORDER],
            s2: [[0.0; L]; BUTTERWORTH_ORDER],
        };
        for (lane, sections) in bands.iter().enumerate() {
            for (s, section) in sections.iter().enumerate() {
                lanes.gain[s][lane] = section.gain;
                lanes.a1[s][lane] = section.a1;
                lanes.a2[s][lane] = section.a2;
            }
        }
        lanes
    }

    fn run(&mut self, input: &[f64], outputs: [&mut [f64]; L]) {
        let (gain, a1, a2) = (self.gain, self.a1, self.a2);
        // The states in locals, so that the compiler keeps them in registers over the loop.
        let (mut s1, mut s2) = (self.s1, self.s2);
        for (n, &x) in input.iter().enumerate() {
            let mut value = [x; L];
            for s in 0..BUTTERWORTH_ORDER {
                for lane in 0..L {
                    let gx = gain[s][lane] * value[lane];
                    let y = gx + s1[s][lane];
                    s1[s][lane] = s2[s][lane] - a1[s][lane] * y;
                    s2[s][lane] = -gx - a2[s][lane] * y;
                    value[lane] = y;
                }
            }
            for lane in 0..L {
                outputs[lane][n] = value[lane];
            }
        }
        (self.s1, self.s2) = (s1, s2);
    }
}
