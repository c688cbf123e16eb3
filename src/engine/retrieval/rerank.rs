//! The finer similarity for re-ranking a shortlist: the number of query
//! descriptors whose nearest neighbour in the candidate photo passes Lowe's
//! ratio test (the paper's kNN classifier counts SIFT matches the same way).
//!
//! This is a self-contained exact brute-force matcher (squared L2 through a
//! matrix product: ‖q‖² + ‖c‖² − 2 q·c, f32 GEMM by nalgebra/matrixmultiply),
//! used as the default re-ranker until the project's matcher is wired in; any
//! `Fn(PhotoId) -> f64` can replace it in [`super::selection`].

use nalgebra::DMatrix;

use super::Descriptor;

/// Options of [`ratio_test_matches`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RatioTestOptions {
    /// Accept a nearest neighbour if its distance is below `ratio` × the second's. Default 0.8 (Lowe).
    pub ratio: f32,
    /// Query rows per matrix product (bounds memory: `block × candidates × 4` bytes). Default 512.
    pub block: usize,
}

impl Default for RatioTestOptions {
    fn default() -> Self {
        Self {
            ratio: 0.8,
            block: 512,
        }
    }
}

/// Descriptors prepared for matching: as rows (a query) and squared norms.
#[derive(Clone, Debug)]
pub struct RatioTestSet {
    /// `n × 128`, one descriptor per row.
    rows: DMatrix<f32>,
    norms_sq: Vec<f32>,
}

impl RatioTestSet {
    pub fn new(descriptors: &[Descriptor]) -> Self {
        let rows = DMatrix::from_fn(descriptors.len(), 128, |i, j| descriptors[i][j] as f32);
        let norms_sq = descriptors
            .iter()
            .map(|d| d.iter().map(|&v| (v as f32) * (v as f32)).sum())
            .collect();
        Self { rows, norms_sq }
    }

    pub fn len(&self) -> usize {
        self.norms_sq.len()
    }

    pub fn is_empty(&self) -> bool {
        self.norms_sq.is_empty()
    }

    /// The same descriptors as columns (`128 × n`), the layout of a candidate.
    fn columns(&self) -> DMatrix<f32> {
        self.rows.transpose()
    }
}

/// Number of `query` descriptors whose nearest neighbour among `candidate`
/// passes the ratio test. Zero if the candidate has fewer than 2 descriptors.
pub fn ratio_test_matches(
    query: &RatioTestSet,
    candidate: &RatioTestSet,
    options: &RatioTestOptions,
) -> usize {
    let m = candidate.len();
    if m < 2 || query.is_empty() {
        return 0;
    }
    let cols = candidate.columns();
    let ratio_sq = options.ratio * options.ratio;
    let block = options.block.max(1);
    let mut count = 0;
    let mut start = 0;
    while start < query.len() {
        let b = block.min(query.len() - start);
        let dots = query.rows.rows(start, b) * &cols; // b × m
        for i in 0..b {
            let qn = query.norms_sq[start + i];
            let (mut d1, mut d2) = (f32::INFINITY, f32::INFINITY);
            for j in 0..m {
                let d = (qn + candidate.norms_sq[j] - 2.0 * dots[(i, j)]).max(0.0);
                if d < d1 {
                    d2 = d1;
                    d1 = d;
                } else if d < d2 {
                    d2 = d;
                }
            }
            if d1 < ratio_sq * d2 {
                count += 1;
            }
        }
        start += b;
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::retrieval::vocabulary::distance_sq;
    use rand::{Rng, SeedableRng};

    #[test]
    fn agrees_with_a_scalar_ratio_test() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let rand_desc =
            |rng: &mut rand_chacha::ChaCha8Rng| -> Descriptor { std::array::from_fn(|_| rng.random()) };
        let cand: Vec<Descriptor> = (0..300).map(|_| rand_desc(&mut rng)).collect();
        // Half the queries are noisy copies of candidates, half random.
        let query: Vec<Descriptor> = (0..200)
            .map(|i| {
                if i % 2 == 0 {
                    let c = cand[i];
                    std::array::from_fn(|j| c[j].saturating_add(rng.random_range(0..20)))
                } else {
                    rand_desc(&mut rng)
                }
            })
            .collect();
        let opts = RatioTestOptions {
            ratio: 0.8,
            block: 64,
        };
        let fast = ratio_test_matches(&RatioTestSet::new(&query), &RatioTestSet::new(&cand), &opts);
        let slow = query
            .iter()
            .filter(|q| {
                let mut d: Vec<u32> = cand.iter().map(|c| distance_sq(q, c)).collect();
                d.sort_unstable();
                (d[0] as f32) < 0.64 * d[1] as f32
            })
            .count();
        assert_eq!(fast, slow);
        assert!((95..=105).contains(&fast), "{fast}");
        assert_eq!(
            ratio_test_matches(&RatioTestSet::new(&query), &RatioTestSet::new(&cand[..1]), &opts),
            0
        );
    }
}
