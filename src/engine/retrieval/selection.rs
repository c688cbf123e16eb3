//! From a query to the support photos the rest of the pipeline uses: the
//! paper's kNN classification with its pruning (ARCHITECTURE.md's bird's-eye view, data selection).
//!
//! 1. tf-idf scoring of every indexed photo; the best `shortlist` with a
//!    cosine of at least `min_bow_score` go on;
//! 2. re-ranking of the shortlist by a finer score (the caller's closure,
//!    typically ratio-test match counts: [`super::rerank`]); without one the
//!    cosine is the score;
//! 3. the `k` best are the query's nearest neighbours;
//! 4. those scoring below `min_score` are dropped (the similarity threshold);
//! 5. the rest vote for their location (one vote each; a tie goes to the
//!    higher total score); photos of other locations are dropped;
//! 6. fewer than `min_photos` left: a rejection, with its reason.

use rayon::prelude::*;

use super::rerank::{MatchRerankOptions, match_rerank};
use super::{Descriptor, LocationId, PhotoId, RetrievalIndex, WordId};
use crate::engine::features::{Match, MatchOptions, match_descriptors};
use crate::engine::options::{self as opt, Checked};

/// A re-ranker that may hand back the matches it computed.
type ScoreWithMatches<'a> = dyn Fn(PhotoId) -> (f64, Option<Vec<Match>>) + Sync + 'a;

/// Options of [`RetrievalIndex::select`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectionOptions {
    /// Photos taken from the tf-idf ranking to be re-ranked. Default 50.
    pub shortlist: usize,
    /// Nearest neighbours kept after re-ranking (the paper's k). Default 15.
    pub k: usize,
    /// Shortlisted photos need at least this tf-idf cosine. Default 0.0 (any shared word).
    pub min_bow_score: f32,
    /// Similarity threshold on the final score: ratio-test matches with the
    /// default re-ranker (default 12), or the cosine when there is no re-ranker.
    pub min_score: f64,
    /// Fewer photos of the winning location than this is a rejection. Default 3.
    pub min_photos: usize,
    /// Re-rank the shortlist on several threads (rayon). Default true.
    pub parallel_rerank: bool,
}

impl Default for SelectionOptions {
    fn default() -> Self {
        Self {
            shortlist: 50,
            k: 15,
            min_bow_score: 0.0,
            min_score: 12.0,
            min_photos: 3,
            parallel_rerank: true,
        }
    }
}

impl SelectionOptions {
    /// Refuses no neighbour (`k` 0 rejects every photo), a tf-idf bound
    /// outside the cosine's [0, 1], a NaN score threshold, and more photos
    /// needed of the winning location than the `k` nearest can hold.
    pub fn check(&self) -> Checked {
        opt::count_at_least("k", self.k, 1)?;
        opt::share("min_bow_score", self.min_bow_score.into())?;
        opt::finite("min_score", self.min_score)?;
        opt::ordered_counts("min_photos", self.min_photos, "k", self.k)
    }
}

/// A retrieved photo and its scores.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// The photo in the index.
    pub photo: PhotoId,
    /// The location it belongs to.
    pub location: LocationId,
    /// tf-idf cosine, in [0, 1].
    pub bow_score: f32,
    /// Re-ranking score (the cosine when there was no re-ranker).
    pub score: f64,
}

/// The photos of one location to localize the query against.
#[derive(Clone, Debug, PartialEq)]
pub struct Selected {
    /// The location that won the vote.
    pub location: LocationId,
    /// Its name, as the index knows it.
    pub location_name: String,
    /// Best first.
    pub photos: Vec<Candidate>,
}

/// Why retrieval found no usable location.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RejectionReason {
    /// No support photo is indexed.
    #[error("the retrieval index holds no support photo")]
    EmptyIndex,
    /// The shortlist is empty: no photo left in shares a word with the
    /// query at a tf-idf cosine of `min_bow_score` or more.
    #[error("no support photo shares a visual word with the photo")]
    NoSimilarPhoto,
    /// Fewer than `min_photos` of the k nearest, of the winning location,
    /// reach `min_score`.
    #[error(
        "only {have} support photo(s) {} reach the similarity threshold {threshold} among the {k} nearest; {need} needed",
        location.as_ref().map(|l| format!("of location {l:?}")).unwrap_or_default()
    )]
    TooFewSimilar {
        /// The winning location, if any photo passed the threshold.
        location: Option<String>,
        /// Its photos that passed.
        have: usize,
        /// `SelectionOptions::min_photos` (at least 1).
        need: usize,
        /// `SelectionOptions::min_score`.
        threshold: f64,
        /// `SelectionOptions::k`.
        k: usize,
    },
}

/// The outcome of [`RetrievalIndex::select`], with what led to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// The k nearest photos after re-ranking, best first, before the threshold.
    pub neighbours: Vec<Candidate>,
    /// Votes per location among the photos that passed the threshold, most first.
    pub votes: Vec<(LocationId, usize)>,
    /// The photos of the winning location, or why there are none.
    pub decision: Result<Selected, RejectionReason>,
    /// With [`RetrievalIndex::select_matched`]: every query descriptor's
    /// ratio-test match into each selected photo (`Match::query` indexes the
    /// query's descriptors, `Match::train` the photo's), in the order of
    /// `decision`'s photos, so the pipeline never matches them twice. Empty
    /// otherwise and on a rejection.
    pub matches: Vec<(PhotoId, Vec<Match>)>,
}

impl Selection {
    /// The selected photos, `None` on a rejection.
    pub fn selected(&self) -> Option<&Selected> {
        self.decision.as_ref().ok()
    }
}

impl RetrievalIndex {
    /// Run data selection for a query given by its words.
    ///
    /// `rerank`, if given, scores a shortlisted photo against the query (the
    /// closure holds the query's descriptors); higher is more similar.
    /// `exclude` photos are ignored (e.g. the query itself in a leave-one-out
    /// evaluation).
    pub fn select_words(
        &self,
        words: &[WordId],
        exclude: &[PhotoId],
        options: &SelectionOptions,
        rerank: Option<&(dyn Fn(PhotoId) -> f64 + Sync)>,
    ) -> Selection {
        match rerank {
            Some(f) => {
                self.select_scored(words, exclude, options, Some(&|p| (f(p), None)))
                    .0
            }
            None => self.select_scored(words, exclude, options, None).0,
        }
    }

    /// The selection, and the re-ranker's matches of each neighbour (same order).
    fn select_scored(
        &self,
        words: &[WordId],
        exclude: &[PhotoId],
        options: &SelectionOptions,
        rerank: Option<&ScoreWithMatches>,
    ) -> (Selection, Vec<Option<Vec<Match>>>) {
        let reject = |reason| {
            (
                Selection {
                    neighbours: Vec::new(),
                    votes: Vec::new(),
                    decision: Err(reason),
                    matches: Vec::new(),
                },
                Vec::new(),
            )
        };
        if self.num_photos() == 0 {
            return reject(RejectionReason::EmptyIndex);
        }
        let shortlist: Vec<(PhotoId, f32)> = self
            .query_words(words, options.shortlist.max(options.k), exclude)
            .into_iter()
            .filter(|&(_, s)| s >= options.min_bow_score)
            .collect();
        if shortlist.is_empty() {
            return reject(RejectionReason::NoSimilarPhoto);
        }
        let scores: Vec<(f64, Option<Vec<Match>>)> = match rerank {
            Some(f) if options.parallel_rerank => shortlist.par_iter().map(|&(p, _)| f(p)).collect(),
            Some(f) => shortlist.iter().map(|&(p, _)| f(p)).collect(),
            None => shortlist.iter().map(|&(_, s)| (s as f64, None)).collect(),
        };
        let mut ranked: Vec<(Candidate, Option<Vec<Match>>)> = shortlist
            .iter()
            .zip(scores)
            .map(|(&(photo, bow_score), (score, m))| {
                (
                    Candidate {
                        photo,
                        location: self.photo(photo).expect("scored photos are indexed").location,
                        bow_score,
                        score,
                    },
                    m,
                )
            })
            .collect();
        ranked.sort_by(|(a, _), (b, _)| {
            b.score
                .total_cmp(&a.score)
                .then(b.bow_score.total_cmp(&a.bow_score))
                .then(a.photo.cmp(&b.photo))
        });
        ranked.truncate(options.k);
        let (neighbours, neighbour_matches): (Vec<Candidate>, Vec<Option<Vec<Match>>>) =
            ranked.into_iter().unzip();
        let similar: Vec<Candidate> = neighbours
            .iter()
            .copied()
            .filter(|c| c.score >= options.min_score)
            .collect();
        // Vote.
        let mut tally: Vec<(LocationId, usize, f64)> = Vec::new();
        for c in &similar {
            match tally.iter_mut().find(|t| t.0 == c.location) {
                Some(t) => {
                    t.1 += 1;
                    t.2 += c.score;
                }
                None => tally.push((c.location, 1, c.score)),
            }
        }
        tally.sort_by(|a, b| b.1.cmp(&a.1).then(b.2.total_cmp(&a.2)).then(a.0.cmp(&b.0)));
        let votes: Vec<(LocationId, usize)> = tally.iter().map(|t| (t.0, t.1)).collect();
        let winner = tally.first().map(|t| t.0);
        let photos: Vec<Candidate> = similar
            .into_iter()
            .filter(|c| Some(c.location) == winner)
            .collect();
        let decision = if photos.len() < options.min_photos.max(1) {
            Err(RejectionReason::TooFewSimilar {
                location: winner.and_then(|l| self.location_name(l)).map(str::to_owned),
                have: photos.len(),
                need: options.min_photos.max(1),
                threshold: options.min_score,
                k: options.k,
            })
        } else {
            let location = winner.expect("photos imply a winner");
            Ok(Selected {
                location,
                location_name: self.location_name(location).unwrap_or_default().to_owned(),
                photos,
            })
        };
        (
            Selection {
                neighbours,
                votes,
                decision,
                matches: Vec::new(),
            },
            neighbour_matches,
        )
    }

    /// [`Self::select_words`] from descriptors.
    pub fn select(
        &self,
        descriptors: &[super::Descriptor],
        exclude: &[PhotoId],
        options: &SelectionOptions,
        rerank: Option<&(dyn Fn(PhotoId) -> f64 + Sync)>,
    ) -> Selection {
        self.select_words(&self.words(descriptors), exclude, options, rerank)
    }

    /// Data selection re-ranked by the project's exact matcher
    /// ([`match_descriptors`]), handing back the matches of the selected photos.
    ///
    /// `query` holds the query's descriptors by decreasing response (as
    /// `extract_sift` returns them); `support(p)` a shortlisted photo's
    /// descriptors, likewise ordered (`None`: the photo scores 0). Each of the
    /// `options.shortlist` photos is scored by the ratio-test matches of the
    /// query's strongest `rerank.query_features` descriptors against the
    /// photo's strongest `rerank.support_features` (see
    /// [`MatchRerankOptions`] for the measured cost); `options.min_score`
    /// applies to that count. The selected photos are then matched with every
    /// query descriptor against all of theirs (in parallel), unless the
    /// re-ranking already used everything, in which case its matches are
    /// reused. The result's `matches` hold them.
    pub fn select_matched<'a>(
        &self,
        query: &[Descriptor],
        exclude: &[PhotoId],
        options: &SelectionOptions,
        rerank: &MatchRerankOptions,
        support: &(dyn Fn(PhotoId) -> Option<&'a [Descriptor]> + Sync),
    ) -> Selection {
        let words = self.words(query);
        let score = |p: PhotoId| -> (f64, Option<Vec<Match>>) {
            let Some(train) = support(p) else {
                return (0.0, None);
            };
            let (count, full) = match_rerank(query, train, rerank);
            (count as f64, full)
        };
        let (mut selection, neighbour_matches) = self.select_scored(&words, exclude, options, Some(&score));
        let Ok(selected) = &selection.decision else {
            return selection;
        };
        let full_options = MatchOptions {
            parallel: false,
            ..rerank.matching.clone()
        };
        let wanted: Vec<(PhotoId, Option<Vec<Match>>)> = selected
            .photos
            .iter()
            .map(|c| {
                let i = selection
                    .neighbours
                    .iter()
                    .position(|n| n.photo == c.photo)
                    .expect("selected photos are neighbours");
                (c.photo, neighbour_matches[i].clone())
            })
            .collect();
        selection.matches = wanted
            .into_par_iter()
            .map(|(p, reused)| {
                let m = reused.unwrap_or_else(|| {
                    support(p)
                        .map(|train| match_descriptors(query, train, &full_options))
                        .unwrap_or_default()
                });
                (p, m)
            })
            .collect();
        selection
    }
}
