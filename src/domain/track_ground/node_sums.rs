//! The k_y sums of the rigid strip at one k_x, Σ_j R_j·w_ij for many rows i of weights over the
//! same nodes j, laid out for the vector unit: R split into its real and imaginary parts, each
//! row of weights contiguous, four rows at a time sharing the loads of R, four nodes per lane
//! group. Every sum is formed in the same order whatever the width of the vectors it is compiled
//! for (`vector_unit`), so the baseline and AVX2 builds agree to the bit.

use num_complex::Complex64;

/// Nodes summed side by side (one AVX2 register of doubles).
const LANES: usize = 4;
/// Rows summed together, sharing each load of R.
const ROWS: usize = 4;

/// `out[i] = Σ_j (re[j] + i·im[j])·rows[i·n + j]`, n = `re.len()`, for every row i of `rows`.
#[inline(always)]
pub(super) fn weighted_sums(re: &[f64], im: &[f64], rows: &[f64], out: &mut [Complex64]) {
    let n = re.len();
    debug_assert_eq!(im.len(), n);
    debug_assert_eq!(rows.len(), n * out.len());
    if n == 0 {
        out.fill(Complex64::ZERO);
        return;
    }
    let mut blocks = rows.chunks_exact(ROWS * n);
    let mut outs = out.chunks_exact_mut(ROWS);
    for (block, out) in (&mut blocks).zip(&mut outs) {
        let (w0, rest) = block.split_at(n);
        let (w1, rest) = rest.split_at(n);
        let (w2, w3) = rest.split_at(n);
        out.copy_from_slice(&four_rows(re, im, [w0, w1, w2, w3]));
    }
    for (row, out) in blocks
        .remainder()
        .chunks_exact(n)
        .zip(outs.into_remainder())
    {
        *out = one_row(re, im, row);
    }
}

#[inline(always)]
fn lanes(values: &[f64]) -> &[f64; LANES] {
    values.try_into().expect("a lane group")
}

/// Adds in a fixed order: the lanes pairwise, then the nodes past the last full lane group.
#[inline(always)]
fn total(lanes: [f64; LANES], tail: f64) -> f64 {
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// Four rows at once. Written out (accumulators as named arrays, fixed lane loops) because that
/// is the form the compiler keeps in vector registers; a loop over an array of rows spilled them.
#[inline(always)]
fn four_rows(re: &[f64], im: &[f64], w: [&[f64]; ROWS]) -> [Complex64; ROWS] {
    let n = re.len();
    let (im, w) = (&im[..n], [&w[0][..n], &w[1][..n], &w[2][..n], &w[3][..n]]);
    let (mut s0r, mut s0i, mut s1r, mut s1i) =
        ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let (mut s2r, mut s2i, mut s3r, mut s3i) =
        ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let body = n - n % LANES;
    let mut j = 0;
    while j < body {
        let (r, i) = (lanes(&re[j..j + LANES]), lanes(&im[j..j + LANES]));
        let (x0, x1) = (lanes(&w[0][j..j + LANES]), lanes(&w[1][j..j + LANES]));
        let (x2, x3) = (lanes(&w[2][j..j + LANES]), lanes(&w[3][j..j + LANES]));
        for l in 0..LANES {
            s0r[l] += r[l] * x0[l];
            s0i[l] += i[l] * x0[l];
            s1r[l] += r[l] * x1[l];
            s1i[l] += i[l] * x1[l];
            s2r[l] += r[l] * x2[l];
            s2i[l] += i[l] * x2[l];
            s3r[l] += r[l] * x3[l];
            s3i[l] += i[l] * x3[l];
        }
        j += LANES;
    }
    let sums = [(s0r, s0i), (s1r, s1i), (s2r, s2i), (s3r, s3i)];
    std::array::from_fn(|k| {
        let (mut tail_re, mut tail_im) = (0.0, 0.0);
        for j in body..n {
            tail_re += re[j] * w[k][j];
            tail_im += im[j] * w[k][j];
        }
        Complex64::new(total(sums[k].0, tail_re), total(sums[k].1, tail_im))
    })
}

#[inline(always)]
fn one_row(re: &[f64], im: &[f64], w: &[f64]) -> Complex64 {
    let n = re.len();
    let (im, w) = (&im[..n], &w[..n]);
    let (mut sr, mut si) = ([0.0; LANES], [0.0; LANES]);
    let body = n - n % LANES;
    let mut j = 0;
    while j < body {
        let (r, i, x) = (
            lanes(&re[j..j + LANES]),
            lanes(&im[j..j + LANES]),
            lanes(&w[j..j + LANES]),
        );
        for l in 0..LANES {
            sr[l] += r[l] * x[l];
            si[l] += i[l] * x[l];
        }
        j += LANES;
    }
    let (mut tail_re, mut tail_im) = (0.0, 0.0);
    for j in body..n {
        tail_re += re[j] * w[j];
        tail_im += im[j] * w[j];
    }
    Complex64::new(total(sr, tail_re), total(si, tail_im))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the plain complex sums, for row counts and node counts around the block sizes.
    #[test]
    fn the_sums_are_the_plain_weighted_sums() {
        for n in [1, 3, 4, 5, 8, 13] {
            for rows in [1, 3, 4, 5, 9] {
                let values: Vec<Complex64> = (0..n)
                    .map(|j| Complex64::new((j as f64 * 0.7).sin(), 1.0 / (1.0 + j as f64)))
                    .collect();
                let weights: Vec<f64> = (0..n * rows)
                    .map(|k| (k as f64 * 1.3).cos() + 0.1)
                    .collect();
                let re: Vec<f64> = values.iter().map(|v| v.re).collect();
                let im: Vec<f64> = values.iter().map(|v| v.im).collect();
                let mut out = vec![Complex64::new(9.0, 9.0); rows];
                weighted_sums(&re, &im, &weights, &mut out);
                for (i, got) in out.iter().enumerate() {
                    let expected: Complex64 = values
                        .iter()
                        .zip(&weights[i * n..(i + 1) * n])
                        .map(|(&v, &w)| v * w)
                        .sum();
                    assert!((got - expected).norm() < 1e-14, "n {n}, row {i} of {rows}");
                }
            }
        }
    }
}
