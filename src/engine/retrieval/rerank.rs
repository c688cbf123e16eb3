//! The finer similarity for re-ranking a shortlist: the number of query
//! descriptors whose nearest neighbour in the candidate photo passes Lowe's
//! ratio test (the paper's kNN classifier counts SIFT matches the same way).
//!
//! Two matchers:
//! - [`match_rerank`]: the project's exact u8 matcher
//!   ([`crate::engine::features::match_descriptors`], AVX-512 VNNI / AVX2) on
//!   the strongest features only, what [`super::RetrievalIndex::select_matched`]
//!   uses: the re-ranking budget is ~150 ms per query for a shortlist of 50
//!   on 2 cores (see [`MatchRerankOptions`]);
//! - [`ratio_test_matches`]: a self-contained f32 GEMM matcher (nalgebra), the
//!   older re-ranker kept for callers of [`super::RetrievalIndex::select`]
//!   with a closure; any `Fn(PhotoId) -> f64` can replace it.

use nalgebra::DMatrix;

use super::Descriptor;
use crate::engine::features::{Match, MatchOptions, match_descriptors};
use crate::engine::options::{self as opt, Checked};

/// Options of re-ranking by exact matching ([`match_rerank`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MatchRerankOptions {
    /// Re-rank with the query's strongest this many descriptors (the first
    /// ones: SIFT orders them by response); 0 = all. Default 1,000.
    pub query_features: usize,
    /// … against each photo's strongest this many; 0 = all. Default 2,000.
    /// Measured (`bench/retrieval`, our SIFT on the sceaux photos at 1600 px,
    /// ~4,700 features a photo, one core, VNNI): 1,000 × 2,000 costs 1.2 ms a
    /// candidate, 1,000 × all 3.1 ms, all × all 13 ms; re-ranking a
    /// shortlist of 50 with the defaults took a median 120 ms wall-clock on
    /// 2 busy cores, with the shortlist recall unchanged (1.000).
    pub support_features: usize,
    /// The matcher's options (ratio 0.8), for re-ranking and for the full
    /// matching of the selected photos. Default [`MatchOptions::default`].
    pub matching: MatchOptions,
}

impl Default for MatchRerankOptions {
    fn default() -> Self {
        Self {
            query_features: 1_000,
            support_features: 2_000,
            matching: MatchOptions::default(),
        }
    }
}

impl MatchRerankOptions {
    /// Checks the matcher's options.
    pub fn check(&self) -> Checked {
        opt::nested("matching", self.matching.check())
    }
}

fn strongest(d: &[Descriptor], n: usize) -> &[Descriptor] {
    if n == 0 { d } else { &d[..n.min(d.len())] }
}

/// The re-ranking score of a photo: ratio-test matches of the query's
/// strongest descriptors into the photo's strongest; with the matches
/// themselves when both subsets were the whole sets (they are then the full
/// matches the pipeline needs).
pub fn match_rerank(
    query: &[Descriptor],
    support: &[Descriptor],
    options: &MatchRerankOptions,
) -> (usize, Option<Vec<Match>>) {
    let q = strongest(query, options.query_features);
    let t = strongest(support, options.support_features);
    let serial = MatchOptions {
        parallel: false,
        ..options.matching.clone()
    };
    let m = match_descriptors(q, t, &serial);
    let n = m.len();
    let whole = q.len() == query.len() && t.len() == support.len();
    (n, whole.then_some(m))
}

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

impl RatioTestOptions {
    /// Refuses a ratio that is not a positive number and an empty block.
    pub fn check(&self) -> Checked {
        opt::positive("ratio", self.ratio.into())?;
        opt::count_at_least("block", self.block, 1)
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
    /// The descriptors as f32 rows, with their squared norms.
    pub fn new(descriptors: &[Descriptor]) -> Self {
        let rows = DMatrix::from_fn(descriptors.len(), 128, |i, j| descriptors[i][j] as f32);
        let norms_sq = descriptors
            .iter()
            .map(|d| d.iter().map(|&v| (v as f32) * (v as f32)).sum())
            .collect();
        Self { rows, norms_sq }
    }

    /// Number of descriptors.
    pub fn len(&self) -> usize {
        self.norms_sq.len()
    }

    /// No descriptor.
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
