//! Retrieval on synthetic sites: two indexed sites, a third never indexed.

use std::sync::{Arc, OnceLock};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::synthetic::{Site, SiteModel, prototypes};
use super::*;

pub(crate) struct Fixture {
    pub sites: Vec<Site>,
    /// Support photos per site: (centre, descriptors).
    pub support: Vec<Vec<(f64, Vec<Descriptor>)>>,
    pub index: RetrievalIndex,
}

pub(crate) const PHOTOS_PER_SITE: usize = 24;

fn model() -> SiteModel {
    SiteModel {
        points: 4_000,
        clutter: 150,
        spread: 25.0,
        ..Default::default()
    }
}

/// Sites 0 and 1 indexed (as locations "a" and "b"), site 2 not.
pub(crate) fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let protos = prototypes(8, &mut rng);
        let sites: Vec<Site> = (0..3)
            .map(|_| Site::generate(model(), &protos, &mut rng))
            .collect();
        let support: Vec<Vec<(f64, Vec<Descriptor>)>> = sites[..2]
            .iter()
            .map(|s| {
                (0..PHOTOS_PER_SITE)
                    .map(|i| {
                        let c = i as f64 / PHOTOS_PER_SITE as f64;
                        (c, s.photo(c, &mut rng).0)
                    })
                    .collect()
            })
            .collect();
        let training: Vec<Descriptor> = support
            .iter()
            .flatten()
            .flat_map(|(_, d)| d.iter().copied())
            .collect();
        let opts = VocabularyOptions {
            depth: 4,
            min_split: 4,
            ..Default::default()
        };
        let vocabulary = Arc::new(Vocabulary::train(&training, &opts, &mut rng).unwrap());
        let mut index = RetrievalIndex::new(vocabulary, InvertedFileOptions::default());
        let locs = [index.location("a"), index.location("b")];
        let words: Vec<Vec<Vec<WordId>>> = support
            .iter()
            .map(|s| s.iter().map(|(_, d)| index.words(d)).collect())
            .collect();
        let batch = words.iter().enumerate().flat_map(|(s, photos)| {
            photos
                .iter()
                .enumerate()
                .map(move |(i, w)| (locs[s], format!("{s}/{i:02}.jpg"), w.as_slice()))
        });
        index.add_photos_words(batch).unwrap();
        Fixture {
            sites,
            support,
            index,
        }
    })
}

/// Ratio-test re-ranker over the fixture's support photos.
pub(crate) fn reranker<'a>(
    f: &'a Fixture,
    index: &'a RetrievalIndex,
    extra: &'a [(PhotoId, Vec<Descriptor>)],
    query: &[Descriptor],
) -> impl Fn(PhotoId) -> f64 + Sync + 'a {
    let q = RatioTestSet::new(query);
    move |p: PhotoId| {
        let descriptors = match extra.iter().find(|(id, _)| *id == p) {
            Some((_, d)) => d,
            None => {
                let name = &index.photo(p).unwrap().name;
                let (s, i) = name.trim_end_matches(".jpg").split_once('/').unwrap();
                &f.support[s.parse::<usize>().unwrap()][i.parse::<usize>().unwrap()].1
            }
        };
        ratio_test_matches(&q, &RatioTestSet::new(descriptors), &RatioTestOptions::default()) as f64
    }
}

fn ring_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

#[test]
fn a_photo_of_one_site_retrieves_that_site_only() {
    let f = fixture();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (site, centre) in [(0usize, 0.31), (1, 0.77), (0, 0.02)] {
        let (query, _) = f.sites[site].photo(centre, &mut rng);
        let rerank = reranker(f, &f.index, &[], &query);
        let sel = f
            .index
            .select(&query, &[], &SelectionOptions::default(), Some(&rerank));
        let chosen = sel.selected().unwrap_or_else(|| panic!("{:?}", sel.decision));
        assert_eq!(chosen.location_name, ["a", "b"][site]);
        assert!(chosen.photos.len() >= 3, "{:?}", chosen.photos);
        // Above the threshold: photos of the query's site only, all overlapping its view.
        let neighbours_above: Vec<_> = sel.neighbours.iter().filter(|c| c.score >= 12.0).collect();
        assert!(neighbours_above.iter().all(|c| c.location == chosen.location));
        for c in &chosen.photos {
            let name = &f.index.photo(c.photo).unwrap().name;
            let i: usize = name[2..4].parse().unwrap();
            let photo_centre = i as f64 / PHOTOS_PER_SITE as f64;
            assert!(
                ring_distance(photo_centre, centre) < model().view,
                "{name} for {centre}"
            );
        }
        // The best tf-idf match is already an overlapping photo of the right site.
        let top = f.index.query(&query, 1, &[]);
        assert_eq!(f.index.photo(top[0].0).unwrap().location, chosen.location);
    }
}

#[test]
fn a_photo_of_an_unindexed_site_is_rejected() {
    let f = fixture();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (query, _) = f.sites[2].photo(0.5, &mut rng);
    let rerank = reranker(f, &f.index, &[], &query);
    let sel = f
        .index
        .select(&query, &[], &SelectionOptions::default(), Some(&rerank));
    match &sel.decision {
        Err(RejectionReason::TooFewSimilar { have, need: 3, .. }) => assert!(*have < 3),
        other => panic!("{other:?} (neighbours {:?})", sel.neighbours),
    }
    let reason = sel.decision.unwrap_err().to_string();
    assert!(reason.contains("3 needed"), "{reason}");
}

/// An index whose scores are set by hand through the re-ranker: a flat
/// vocabulary of 32 words; photos 0..6 of "a", 6..10 of "b" share word 0 with
/// the query, two photos of "c" share nothing (so that word 0 has an idf > 0).
fn hand_index() -> (RetrievalIndex, Vec<PhotoId>) {
    let n = 32u8;
    let centres: Vec<Descriptor> = (0..=n).map(|i| [i; 128]).collect();
    let mut child_start = vec![1u32];
    child_start.extend(0..n as u32);
    let mut child_count = vec![n];
    child_count.extend(std::iter::repeat_n(0, n as usize));
    let vocabulary = Vocabulary::from_parts(n as u32, 1, centres, child_start, child_count).unwrap();
    assert_eq!(vocabulary.num_words(), 32);
    let mut index = RetrievalIndex::new(Arc::new(vocabulary), InvertedFileOptions::default());
    let (a, b, c) = (index.location("a"), index.location("b"), index.location("c"));
    let mut ids = Vec::new();
    for i in 0..10u32 {
        let loc = if i < 6 { a } else { b };
        ids.push(
            index
                .add_photo_words(loc, &format!("{i}"), &[0, 1 + i % 8])
                .unwrap(),
        );
    }
    index.add_photo_words(c, "c0", &[20, 21]).unwrap();
    index.add_photo_words(c, "c1", &[22]).unwrap();
    (index, ids)
}

#[test]
fn location_vote_prunes_other_locations() {
    let (index, ids) = hand_index();
    // Scores: photos 0..6 of "a" get 30, 20, 10, 5, 5, 5; photos of "b" 40, 35, 25, 1.
    let table = [30.0, 20.0, 10.0, 5.0, 5.0, 5.0, 40.0, 35.0, 25.0, 1.0];
    let score = |p: PhotoId| table[ids.iter().position(|&i| i == p).unwrap()];
    let opts = SelectionOptions {
        min_score: 4.0,
        ..Default::default()
    };
    let sel = index.select_words(&[0], &[], &opts, Some(&score));
    assert_eq!(sel.neighbours.len(), 10);
    assert_eq!(sel.neighbours[0].photo, ids[6], "best first");
    // "a" has 6 photos above 4, "b" 3: "a" wins although "b" has the best photo.
    assert_eq!(sel.votes, vec![(LocationId(0), 6), (LocationId(1), 3)]);
    let chosen = sel.selected().unwrap();
    assert_eq!(chosen.location_name, "a");
    assert_eq!(
        chosen.photos.iter().map(|c| c.photo).collect::<Vec<_>>(),
        ids[..6].to_vec()
    );
    // A tighter threshold: "a" keeps 3 (30, 20, 10), "b" 3 (40, 35, 25): the tie goes to the higher total.
    let sel = index.select_words(
        &[0],
        &[],
        &SelectionOptions {
            min_score: 10.0,
            ..opts
        },
        Some(&score),
    );
    assert_eq!(sel.selected().unwrap().location_name, "b");
    // k = 3 keeps the three best (40 and 35 of "b", 30 of "a"): "b" wins the vote with 2 < 3 photos.
    let sel = index.select_words(&[0], &[], &SelectionOptions { k: 3, ..opts }, Some(&score));
    assert_eq!(sel.neighbours.len(), 3);
    assert_eq!(sel.votes, vec![(LocationId(1), 2), (LocationId(0), 1)]);
    assert!(
        matches!(&sel.decision, Err(RejectionReason::TooFewSimilar { location: Some(l), have: 2, need: 3, .. }) if l == "b"),
        "{sel:?}"
    );
    // Excluding a photo removes it from the candidates.
    let sel = index.select_words(&[0], &[ids[6]], &opts, Some(&score));
    assert!(sel.neighbours.iter().all(|c| c.photo != ids[6]));
}

#[test]
fn fewer_than_three_similar_photos_is_a_rejection() {
    let (index, ids) = hand_index();
    let table = [30.0, 20.0, 3.0, 3.0, 3.0, 3.0, 15.0, 3.0, 3.0, 3.0];
    let score = |p: PhotoId| table[ids.iter().position(|&i| i == p).unwrap()];
    let sel = index.select_words(&[0], &[], &SelectionOptions::default(), Some(&score));
    assert_eq!(
        sel.decision,
        Err(RejectionReason::TooFewSimilar {
            location: Some("a".into()),
            have: 2,
            need: 3,
            threshold: 12.0,
            k: 15
        })
    );
    // With min_photos = 2 the same query is accepted.
    let sel = index.select_words(
        &[0],
        &[],
        &SelectionOptions {
            min_photos: 2,
            ..Default::default()
        },
        Some(&score),
    );
    assert_eq!(sel.selected().unwrap().photos.len(), 2);
    // Empty index; no shared word.
    let empty = RetrievalIndex::new(index.vocabulary().clone(), InvertedFileOptions::default());
    assert_eq!(
        empty
            .select_words(&[0], &[], &SelectionOptions::default(), None)
            .decision,
        Err(RejectionReason::EmptyIndex)
    );
    assert_eq!(
        index
            .select_words(&[63], &[], &SelectionOptions::default(), None)
            .decision
            .map(|_| ()),
        Err(RejectionReason::NoSimilarPhoto)
    );
}

#[test]
fn an_added_photo_becomes_retrievable_and_a_removed_one_does_not() {
    let f = fixture();
    let mut index = f.index.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // A validated query of site "b" at a place between two support photos.
    let centre = 5.5 / PHOTOS_PER_SITE as f64;
    let (added, _) = f.sites[1].photo(centre, &mut rng);
    let b = index.find_location("b").unwrap();
    let id = index.add_photo(b, "queries/validated.jpg", &added).unwrap();
    assert_eq!(index.num_photos(), 2 * PHOTOS_PER_SITE + 1);
    // A new photo from the same place finds it first.
    let (query, _) = f.sites[1].photo(centre, &mut rng);
    let top = index.query(&query, 3, &[]);
    assert_eq!(top[0].0, id, "{top:?}");
    let extra = vec![(id, added)];
    {
        let rerank = reranker(f, &index, &extra, &query);
        let sel = index.select(&query, &[], &SelectionOptions::default(), Some(&rerank));
        assert_eq!(sel.selected().unwrap().photos[0].photo, id);
    }
    // The original index is untouched; removing the photo makes it unretrievable.
    assert!(f.index.query(&query, 50, &[]).iter().all(|(p, _)| p.0 < id.0));
    assert!(index.remove_photo(id));
    assert!(index.query(&query, 50, &[]).iter().all(|(p, _)| *p != id));
    assert!(index.photo(id).is_none());
    // Renormalising does not change which photo comes first.
    let before = index.query(&query, 1, &[]);
    index.renormalize();
    assert_eq!(index.query(&query, 1, &[])[0].0, before[0].0);
}

#[test]
fn absorbing_an_index_keeps_its_answers() {
    let f = fixture();
    let mut merged = RetrievalIndex::new(f.index.vocabulary().clone(), InvertedFileOptions::default());
    merged.location("other");
    let map = merged.absorb(&f.index).unwrap();
    assert!(map.iter().all(Option::is_some));
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let (query, _) = f.sites[0].photo(0.4, &mut rng);
    let a: Vec<_> = f
        .index
        .query(&query, 5, &[])
        .into_iter()
        .map(|(p, _)| map[p.0 as usize].unwrap())
        .collect();
    let b: Vec<_> = merged.query(&query, 5, &[]).into_iter().map(|(p, _)| p).collect();
    assert_eq!(a, b);
    assert_eq!(
        merged.photo(b[0]).unwrap().location,
        merged.find_location("a").unwrap()
    );
}
