//! The exact Euclidean distance transform of a grid ([`squared_edt`]): how far every cell is from
//! the nearest cell of a set. Scoring measures mapped obstacles against the truth with it
//! (`metrics`).
//!
//! The space-fill planner does not use it to inflate obstacles by the robot's radius, though it
//! gives the same cells: on the 8-robot 1000² stress scenario one transform per plan cost 16 %
//! more instructions (callgrind: 30.6 G against 26.4 G) than stamping each obstacle cell's disc
//! one span per row, even when used only where stamping would write sixteen times the grid.

/// Squared distance, in cells, from every cell of a `width × height` row-major grid to the nearest
/// cell where `sites` is true, or `u64::MAX` where there is no site at all. Exact: the separable
/// algorithm of Felzenszwalb & Huttenlocher (2012), a 1-D lower envelope of parabolas along every
/// column, then along every row of the result.
pub fn squared_edt(sites: &[bool], width: usize, height: usize) -> Vec<u64> {
    let mut d2 = vec![u64::MAX; sites.len()];
    let longest = width.max(height);
    let mut f = vec![u64::MAX; longest];
    let mut out = vec![0u64; longest];
    let mut scratch = Envelope::new(longest);
    // Columns: f is 0 at a site, absent elsewhere.
    for x in 0..width {
        for y in 0..height {
            f[y] = if sites[y * width + x] { 0 } else { u64::MAX };
        }
        scratch.transform(&f[..height], &mut out[..height]);
        for y in 0..height {
            d2[y * width + x] = out[y];
        }
    }
    // Rows: f is the column distance just computed.
    for row in d2.chunks_exact_mut(width) {
        f[..width].copy_from_slice(row);
        scratch.transform(&f[..width], row);
    }
    d2
}

/// Scratch for the 1-D transform: the parabolas of the lower envelope and their boundaries.
struct Envelope {
    v: Vec<usize>,
    z: Vec<f64>,
}

impl Envelope {
    fn new(n: usize) -> Self {
        Envelope {
            v: vec![0; n],
            z: vec![0.0; n + 1],
        }
    }

    /// `out[q] = min_p (q − p)² + f[p]` over the p where `f[p] != u64::MAX`; `u64::MAX` everywhere
    /// when there is no such p.
    fn transform(&mut self, f: &[u64], out: &mut [u64]) {
        let n = f.len();
        let Some(first) = f.iter().position(|&x| x != u64::MAX) else {
            out.fill(u64::MAX);
            return;
        };
        // Values are at most 2 · 16384², far inside f64's exact integers.
        let (v, z) = (&mut self.v, &mut self.z);
        let mut k = 0;
        v[0] = first;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in first + 1..n {
            if f[q] == u64::MAX {
                continue;
            }
            let fq = f[q] as f64 + (q * q) as f64;
            // Where the parabola rooted at q overtakes the rightmost one of the envelope; pop
            // parabolas it hides completely. z[0] = −∞ stops the loop at the first parabola.
            let s = loop {
                let p = v[k];
                let s = (fq - (f[p] as f64 + (p * p) as f64)) / (2.0 * (q - p) as f64);
                if s <= z[k] {
                    k -= 1;
                } else {
                    break s;
                }
            };
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
        }
        k = 0;
        for (q, o) in out.iter_mut().enumerate() {
            while z[k + 1] < q as f64 {
                k += 1;
            }
            let p = v[k];
            let dq = q.abs_diff(p) as u64;
            *o = dq * dq + f[p];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force: squared distance to the nearest site, trying every site.
    fn brute_edt(sites: &[bool], width: usize) -> Vec<u64> {
        let pts: Vec<(i64, i64)> = (0..sites.len())
            .filter(|&i| sites[i])
            .map(|i| ((i % width) as i64, (i / width) as i64))
            .collect();
        (0..sites.len())
            .map(|i| {
                let (x, y) = ((i % width) as i64, (i / width) as i64);
                pts.iter()
                    .map(|&(px, py)| ((x - px).pow(2) + (y - py).pow(2)) as u64)
                    .min()
                    .unwrap_or(u64::MAX)
            })
            .collect()
    }

    proptest! {
        #[test]
        fn edt_matches_brute_force(
            (w, h, sites) in (1usize..24, 1usize..24).prop_flat_map(|(w, h)| {
                // Sparse and dense site patterns both.
                (Just(w), Just(h), proptest::collection::vec(proptest::bool::weighted(0.08), w * h))
            }),
            dense in any::<bool>(),
        ) {
            let sites: Vec<bool> = if dense {
                sites.iter().enumerate().map(|(i, &s)| s || i % 3 == 0).collect()
            } else {
                sites
            };
            prop_assert_eq!(squared_edt(&sites, w, h), brute_edt(&sites, w));
        }
    }
}
