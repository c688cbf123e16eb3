//! The per-location support data the pipeline consumes: every support photo's
//! SIFT features at the working resolution, each feature lifted onto the mesh
//! through the photo's calibration `S_i`, and ratio-test matches between
//! support photos that overlap.
//!
//! Built once per location (`gail index`, cached by `io::support_cache`), then
//! read by every query: the calibration stage needs the lifted points of the
//! selected photos' matched features, the SfM stage the support–support
//! matches. Pure computation: images come in decoded, through a loader closure
//! called at most [`SupportOptions::batch`] photos at a time, so a big location
//! is never all in memory as pixels.
//!
//! Which pairs are matched: every pair for sets of at most
//! [`SupportOptions::all_pairs_up_to`] photos; for bigger sets each photo's
//! [`SupportOptions::max_pair_candidates`] nearest neighbours by tf-idf
//! retrieval (a vocabulary trained on the set's own descriptors, or the
//! caller's index through [`match_support`]). A pair is kept when it has at
//! least [`SupportOptions::min_pair_matches`] matches. The matches are the
//! ratio test's, not verified geometrically (the pipeline filters them).

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{Point2, Point3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::engine::features::{
    Features, GrayImage, Keypoint, MatchOptions, SiftOptions, SiftScratch, extract_sift_with,
    match_descriptors,
};
use crate::engine::geometry::Camera;
use crate::engine::mesh::RayCaster;
use crate::engine::options::{self as opt, Checked};
use crate::engine::retrieval::{
    InvertedFileOptions, LocationId, PhotoId, RetrievalError, RetrievalIndex, Vocabulary, VocabularyOptions,
};

/// One support photo, ready for localization.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportPhoto {
    /// Image path relative to the location folder.
    pub name: String,
    /// `S_i` at the working resolution of `features`.
    pub camera: Camera,
    /// Our SIFT at the working resolution, by decreasing response.
    pub features: Features,
    /// Each keypoint's ray through `camera` cast onto the mesh (closest hit);
    /// `None` where the ray misses it.
    pub points_in_world: Vec<Option<Point3<f64>>>,
}

impl SupportPhoto {
    /// Keypoints whose ray met the mesh.
    pub fn num_lifted(&self) -> usize {
        self.points_in_world.iter().filter(|p| p.is_some()).count()
    }
}

/// Ratio-test matches from photo `a`'s keypoints to photo `b`'s (`a < b`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SupportPair {
    /// Index of the first photo in `SupportSet::photos`.
    pub a: u32,
    /// Index of the second photo (above `a`).
    pub b: u32,
    /// `(keypoint of a, keypoint of b)`, by increasing keypoint of `a`.
    pub matches: Vec<(u32, u32)>,
}

/// A location's support photos and the matches between them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SupportSet {
    /// The support photos: camera, features and their mesh lifts.
    pub photos: Vec<SupportPhoto>,
    /// Sorted by `(a, b)`, each pair once, `a < b`.
    pub pairs: Vec<SupportPair>,
}

impl SupportSet {
    /// The matches between photos `a` and `b`, in either order: asked as
    /// `(b, a)` with `b > a`, the pair is returned with `a`/`b` and each
    /// match swapped (so `matches` always go from the first argument's
    /// keypoints to the second's). `None` if the pair was not kept.
    pub fn pair(&self, a: u32, b: u32) -> Option<std::borrow::Cow<'_, SupportPair>> {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let i = self.pairs.binary_search_by_key(&(lo, hi), |p| (p.a, p.b)).ok()?;
        let p = &self.pairs[i];
        if a < b {
            Some(std::borrow::Cow::Borrowed(p))
        } else {
            Some(std::borrow::Cow::Owned(SupportPair {
                a,
                b,
                matches: p.matches.iter().map(|&(x, y)| (y, x)).collect(),
            }))
        }
    }

    /// The kept pairs that involve photo `i`, as `(other photo, match count)`.
    pub fn neighbours(&self, i: u32) -> Vec<(u32, usize)> {
        self.pairs
            .iter()
            .filter_map(|p| {
                if p.a == i {
                    Some((p.b, p.matches.len()))
                } else if p.b == i {
                    Some((p.a, p.matches.len()))
                } else {
                    None
                }
            })
            .collect()
    }

    /// The index of the photo called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.photos.iter().position(|p| p.name == name)
    }

    /// Leave-one-out evaluation: the set without photo `i` and its pairs.
    /// Indices shift: photo `j > i` becomes `j − 1` (photos `j < i` keep
    /// theirs), in `photos` and in every pair. Out of range: an unchanged copy.
    pub fn without(&self, i: usize) -> SupportSet {
        if i >= self.photos.len() {
            return self.clone();
        }
        let i = i as u32;
        let shift = |j: u32| if j > i { j - 1 } else { j };
        let mut photos = self.photos.clone();
        photos.remove(i as usize);
        let pairs = self
            .pairs
            .iter()
            .filter(|p| p.a != i && p.b != i)
            .map(|p| SupportPair {
                a: shift(p.a),
                b: shift(p.b),
                matches: p.matches.clone(),
            })
            .collect();
        SupportSet { photos, pairs }
    }

    /// Bytes held (approximately: the vectors' contents).
    pub fn memory_bytes(&self) -> usize {
        let photos: usize = self
            .photos
            .iter()
            .map(|p| {
                p.name.len()
                    + p.features.keypoints.len() * std::mem::size_of::<Keypoint>()
                    + p.features.descriptors.len() * 128
                    + p.points_in_world.len() * std::mem::size_of::<Option<Point3<f64>>>()
            })
            .sum();
        photos + self.pairs.iter().map(|p| 8 + p.matches.len() * 8).sum::<usize>()
    }
}

/// Options of [`prepare_support`] and [`add_support_photo`].
#[derive(Clone, Debug, PartialEq)]
pub struct SupportOptions {
    /// SIFT on every support photo. Default [`SiftOptions::default`].
    pub sift: SiftOptions,
    /// Extract a photo that was downscaled to the working size (its camera
    /// is of a larger image) with SIFT's up-sampled first octave, whatever
    /// `sift` says. Default true. Downscaling shrinks the lens's blur by the
    /// same factor, so such an image is sharp at its working pixel and the
    /// up-sampled octave finds real detail there; a photo kept at its own
    /// size (fountain's 640×480 RGB-D frames) is left to `sift`. Measured
    /// with `gail eval` (leave-one-out, seeds 1–4; the query's own SIFT is
    /// unchanged): sceaux (2832 px photos at 1600) with known intrinsics
    /// 0.0025 → 0.0022 pooled median position error and 0.023° → 0.017°
    /// median rotation. The gain is the up-sampled octave's own features
    /// (6 in 10 of a sceaux photo's 8,000), matched by the query's finest:
    /// dropping them again gave 0.0027. Up-sampling fountain's frames as
    /// well turned two borderline photos at seed 1 into wrongly accepted
    /// ones (5.3 % and 5.8 % of their distance). The cost: at indexing,
    /// 1.7× the support set's memory on sceaux and 2.4× the time; per
    /// query, about 1.1× (the full matching against more support features).
    pub upsample_downscaled: bool,
    /// Support–support matching (ratio 0.8, not mutual). Default [`MatchOptions::default`].
    pub matching: MatchOptions,
    /// Sets of at most this many photos match every pair (n(n−1)/2). Default 40.
    pub all_pairs_up_to: usize,
    /// Bigger sets match each photo with this many nearest neighbours by
    /// tf-idf retrieval (a pair is matched once). Default 20.
    pub max_pair_candidates: usize,
    /// Keep a pair with at least this many matches: fewer are mostly chance
    /// ratio-test passes between photos that do not overlap. Default 20.
    pub min_pair_matches: usize,
    /// Photos decoded and extracted at a time (the memory bound: this many
    /// images and SIFT scratch buffers at once). Default 4.
    pub batch: usize,
    /// The vocabulary [`prepare_support`] trains to find neighbours in big
    /// sets. Default: [`VocabularyOptions::default`] on at most 500,000 descriptors.
    pub vocabulary: VocabularyOptions,
    /// Seed of that training. Default 1.
    pub seed: u64,
}

impl Default for SupportOptions {
    fn default() -> Self {
        Self {
            sift: SiftOptions::default(),
            upsample_downscaled: true,
            matching: MatchOptions::default(),
            all_pairs_up_to: 40,
            max_pair_candidates: 20,
            min_pair_matches: 20,
            batch: 4,
            vocabulary: VocabularyOptions {
                max_training_descriptors: 500_000,
                ..Default::default()
            },
            seed: 1,
        }
    }
}

impl SupportOptions {
    /// Checks the SIFT, the matcher and the vocabulary.
    pub fn check(&self) -> Checked {
        opt::nested("sift", self.sift.check())?;
        opt::nested("matching", self.matching.check())?;
        opt::nested("vocabulary", self.vocabulary.check())
    }
}

impl SupportOptions {
    /// The SIFT options for a support photo whose `camera` is of the
    /// original image and whose working image is `width` pixels wide.
    pub fn sift_for(&self, camera: &Camera, width: usize) -> SiftOptions {
        let downscaled = camera.intrinsics.width as usize > width;
        SiftOptions {
            upsample_first_octave: self.sift.upsample_first_octave
                || (self.upsample_downscaled && downscaled),
            ..self.sift.clone()
        }
    }
}

/// What a progress report counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SupportStage {
    /// Photos decoded, extracted and lifted.
    Features,
    /// Training the neighbour vocabulary (big sets; reported at 0 and 1 of 1).
    Vocabulary,
    /// Photo pairs matched.
    Pairs,
}

/// A progress callback: `(stage, done, total)`; called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(SupportStage, usize, usize) + Sync);

/// A photo to add: `(name, camera of the image as given, grey image)`. The
/// camera may be of the original image: it is scaled to the image's size.
pub type SupportInput = (String, Camera, GrayImage);

/// `camera` scaled to an image of `width × height` (the working resolution),
/// when it was calibrated at another size (`io::image` downscales photos).
pub fn camera_at_size(camera: &Camera, width: usize, height: usize) -> Camera {
    let k = &camera.intrinsics;
    if (k.width as usize == width && k.height as usize == height) || k.width == 0 {
        return *camera;
    }
    let mut c = camera.scaled(width as f64 / k.width as f64);
    // Rounding of the scaled size: the image's own size is the truth.
    c.intrinsics.width = width as u32;
    c.intrinsics.height = height as u32;
    c
}

/// Each keypoint's ray through `camera` cast onto the mesh.
pub fn lift_keypoints(
    caster: &RayCaster,
    camera: &Camera,
    keypoints: &[Keypoint],
) -> Vec<Option<Point3<f64>>> {
    keypoints
        .iter()
        .map(|k| {
            camera
                .ray_in_world(&Point2::new(k.x as f64, k.y as f64))
                .and_then(|ray| caster.closest_hit(&ray, f64::INFINITY))
                .map(|hit| hit.point_in_world)
        })
        .collect()
}

/// A support photo from an already extracted image: camera scaled to it,
/// features lifted.
pub fn support_photo_from_features(
    name: String,
    camera: &Camera,
    width: usize,
    height: usize,
    features: Features,
    caster: &RayCaster,
) -> SupportPhoto {
    let camera = camera_at_size(camera, width, height);
    let points_in_world = lift_keypoints(caster, &camera, &features.keypoints);
    SupportPhoto {
        name,
        camera,
        features,
        points_in_world,
    }
}

fn extract_one(
    scratch: &mut SiftScratch,
    (name, camera, image): SupportInput,
    caster: &RayCaster,
    options: &SupportOptions,
) -> SupportPhoto {
    let features = extract_sift_with(scratch, &image, &options.sift_for(&camera, image.width()));
    let (w, h) = (image.width(), image.height());
    drop(image);
    support_photo_from_features(name, &camera, w, h, features, caster)
}

/// Features and lifting of `count` photos, `load(i)` giving photo `i`; at most
/// `options.batch` images are in memory at once, extracted in parallel. The
/// first error of `load` (in photo order) stops the work and is returned.
pub fn extract_support<E: Send>(
    count: usize,
    load: &(dyn Fn(usize) -> Result<SupportInput, E> + Sync),
    caster: &RayCaster,
    options: &SupportOptions,
    progress: Progress,
) -> Result<Vec<SupportPhoto>, E> {
    let done = AtomicUsize::new(0);
    progress(SupportStage::Features, 0, count);
    let mut photos = Vec::with_capacity(count);
    let batch = options.batch.max(1);
    let mut start = 0;
    while start < count {
        let end = (start + batch).min(count);
        let chunk: Vec<Result<SupportPhoto, E>> = (start..end)
            .into_par_iter()
            .map_init(SiftScratch::new, |scratch, i| {
                let photo = load(i).map(|input| extract_one(scratch, input, caster, options));
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(SupportStage::Features, d, count);
                photo
            })
            .collect();
        for p in chunk {
            photos.push(p?);
        }
        start = end;
    }
    Ok(photos)
}

/// The photo pairs to match: `(a, b)` with `a < b`, sorted, each once.
/// `neighbours(i)` names photo `i`'s candidates (`None`: every pair).
pub fn candidate_pairs(
    count: usize,
    neighbours: Option<&(dyn Fn(usize) -> Vec<usize> + Sync)>,
) -> Vec<(u32, u32)> {
    let mut pairs: Vec<(u32, u32)> = match neighbours {
        None => (0..count as u32)
            .flat_map(|a| (a + 1..count as u32).map(move |b| (a, b)))
            .collect(),
        Some(f) => (0..count)
            .into_par_iter()
            .flat_map_iter(|i| {
                f(i).into_iter()
                    .filter(move |&j| j != i && j < count)
                    .map(move |j| (i.min(j) as u32, i.max(j) as u32))
            })
            .collect(),
    };
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

/// Ratio-test matches from `a`'s descriptors to `b`'s, as keypoint pairs.
fn match_pair(a: &SupportPhoto, b: &SupportPhoto, options: &MatchOptions) -> Vec<(u32, u32)> {
    let serial = MatchOptions {
        parallel: false,
        ..options.clone()
    };
    match_descriptors(&a.features.descriptors, &b.features.descriptors, &serial)
        .into_iter()
        .map(|m| (m.query, m.train))
        .collect()
}

/// Match the given pairs of `photos` (in parallel, one pair per task) and
/// keep those with at least `options.min_pair_matches` matches.
pub fn match_pairs(
    photos: &[SupportPhoto],
    pairs: &[(u32, u32)],
    options: &SupportOptions,
    progress: Progress,
) -> Vec<SupportPair> {
    let done = AtomicUsize::new(0);
    progress(SupportStage::Pairs, 0, pairs.len());
    let kept: Vec<Option<SupportPair>> = pairs
        .par_iter()
        .map(|&(a, b)| {
            let matches = match_pair(&photos[a as usize], &photos[b as usize], &options.matching);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(SupportStage::Pairs, d, pairs.len());
            (matches.len() >= options.min_pair_matches.max(1)).then_some(SupportPair { a, b, matches })
        })
        .collect();
    kept.into_iter().flatten().collect()
}

/// A retrieval index of one location's support photos, photo `i` as
/// `PhotoId(i)` (the index is fresh, so slots follow the photo order).
pub fn support_index(
    vocabulary: Arc<Vocabulary>,
    location: &str,
    photos: &[SupportPhoto],
) -> Result<RetrievalIndex, RetrievalError> {
    let mut index = RetrievalIndex::new(vocabulary, InvertedFileOptions::default());
    let loc = index.location(location);
    add_to_index(&mut index, loc, photos)?;
    Ok(index)
}

/// Quantise `photos` with `index`'s vocabulary and add them under `location`
/// (several locations into one index: see ARCHITECTURE.md, "one index over
/// several locations"). Returns their ids, in photo order.
pub fn add_to_index(
    index: &mut RetrievalIndex,
    location: LocationId,
    photos: &[SupportPhoto],
) -> Result<Vec<PhotoId>, RetrievalError> {
    let words: Vec<Vec<u32>> = photos
        .par_iter()
        .map(|p| index.words(&p.features.descriptors))
        .collect();
    index.add_photos_words(
        photos
            .iter()
            .zip(&words)
            .map(|(p, w)| (location, p.name.clone(), w.as_slice())),
    )
}

/// One index over several locations (ARCHITECTURE.md, "one index over
/// several locations"): each `(name, set, its own index)` goes in under its
/// name; the vocabulary is that of the location with the most descriptors,
/// indexes that share it are absorbed as they are, the others' photos are
/// re-quantised. Returns the index and, per location, its photos' ids (photo
/// `i` of the set = `ids[i]`).
pub fn global_index(
    locations: &[(&str, &SupportSet, &RetrievalIndex)],
) -> Result<(RetrievalIndex, Vec<Vec<PhotoId>>), RetrievalError> {
    let largest = locations
        .iter()
        .max_by_key(|(_, set, _)| set.photos.iter().map(|p| p.features.len()).sum::<usize>())
        .ok_or(RetrievalError::EmptyTrainingSet)?;
    let vocabulary = largest.2.vocabulary().clone();
    let mut index = RetrievalIndex::new(vocabulary.clone(), InvertedFileOptions::default());
    let mut ids = Vec::with_capacity(locations.len());
    for (name, set, own) in locations {
        let loc = index.location(name);
        let shares = own.vocabulary().fingerprint() == vocabulary.fingerprint()
            && own.locations() == [name.to_string()]
            && own.num_photos() == set.photos.len()
            && set
                .photos
                .iter()
                .enumerate()
                .all(|(i, p)| own.photo(PhotoId(i as u32)).is_some_and(|x| x.name == p.name));
        if shares {
            let map = index.absorb(own)?;
            ids.push(
                (0..set.photos.len())
                    .map(|i| map[i].expect("every photo of a fresh index is live"))
                    .collect(),
            );
        } else {
            ids.push(add_to_index(&mut index, loc, &set.photos)?);
        }
    }
    Ok((index, ids))
}

/// Train a vocabulary on (a sample of) the photos' descriptors.
pub fn train_vocabulary(
    photos: &[SupportPhoto],
    options: &VocabularyOptions,
    seed: u64,
) -> Result<Vocabulary, RetrievalError> {
    // Every photo contributes the same share, strongest features first, so one
    // feature-rich photo does not shape the vocabulary alone.
    let total: usize = photos.iter().map(|p| p.features.len()).sum();
    let keep = options.max_training_descriptors.max(1);
    let training: Vec<[u8; 128]> = if total <= keep {
        photos
            .iter()
            .flat_map(|p| p.features.descriptors.iter().copied())
            .collect()
    } else {
        let per = (keep / photos.len().max(1)).max(1);
        photos
            .iter()
            .flat_map(|p| p.features.descriptors.iter().take(per).copied())
            .collect()
    };
    Vocabulary::train(&training, options, &mut ChaCha8Rng::seed_from_u64(seed))
}

/// Each photo's `count` nearest other photos in `index` (photo `i` = `ids[i]`).
pub fn index_neighbours(
    index: &RetrievalIndex,
    ids: &[PhotoId],
    photos: &[SupportPhoto],
    count: usize,
) -> impl Fn(usize) -> Vec<usize> + Sync {
    let slot_to_photo: std::collections::HashMap<PhotoId, usize> =
        ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    move |i: usize| {
        index
            .query(&photos[i].features.descriptors, count, &[ids[i]])
            .into_iter()
            .filter_map(|(id, _)| slot_to_photo.get(&id).copied())
            .collect()
    }
}

/// Everything for one location: features of each photo + lifting onto the
/// mesh + support–support matches (all pairs for small sets; for big ones the
/// neighbours by a vocabulary trained here on the set's descriptors).
/// `load(i)` gives photo `i` of `count`; see [`extract_support`].
pub fn prepare_support<E: Send>(
    count: usize,
    load: &(dyn Fn(usize) -> Result<SupportInput, E> + Sync),
    caster: &RayCaster,
    options: &SupportOptions,
    progress: Progress,
) -> Result<SupportSet, E> {
    let photos = extract_support(count, load, caster, options, progress)?;
    Ok(match_support(photos, None, options, progress))
}

/// Pairs of already extracted photos. `index`, when given, holds the photos
/// (photo `i` = `ids[i]`) and supplies the neighbours of big sets; without it
/// a vocabulary is trained on the set (if the set is big).
pub fn match_support(
    photos: Vec<SupportPhoto>,
    index: Option<(&RetrievalIndex, &[PhotoId])>,
    options: &SupportOptions,
    progress: Progress,
) -> SupportSet {
    let n = photos.len();
    let pairs = if n <= options.all_pairs_up_to {
        candidate_pairs(n, None)
    } else {
        let own;
        let (index, ids): (&RetrievalIndex, Vec<PhotoId>) = match index {
            Some((index, ids)) => (index, ids.to_vec()),
            None => {
                progress(SupportStage::Vocabulary, 0, 1);
                // Training fails only on empty data or bad options: then every pair.
                let trained = train_vocabulary(&photos, &options.vocabulary, options.seed)
                    .and_then(|v| support_index(Arc::new(v), "support", &photos));
                progress(SupportStage::Vocabulary, 1, 1);
                match trained {
                    Ok(i) => {
                        own = i;
                        (&own, (0..n as u32).map(PhotoId).collect())
                    }
                    Err(_) => {
                        let pairs = candidate_pairs(n, None);
                        let pairs = match_pairs(&photos, &pairs, options, progress);
                        return SupportSet { photos, pairs };
                    }
                }
            }
        };
        let f = index_neighbours(index, &ids, &photos, options.max_pair_candidates);
        candidate_pairs(n, Some(&f))
    };
    let pairs = match_pairs(&photos, &pairs, options, progress);
    SupportSet { photos, pairs }
}

/// Add a validated query to the set without a rebuild: its features (already
/// extracted by the pipeline, at the image's `width × height`) are lifted
/// through `camera` and matched with `neighbours` (photo indices, e.g. the
/// photos it was localized against; every photo if the set is small, see
/// [`SupportOptions::all_pairs_up_to`]). Returns its index (the last).
// The arguments are the photo's parts and the set's context; a struct for
// them would only be built to be taken apart here.
#[allow(clippy::too_many_arguments)]
pub fn add_support_features(
    set: &mut SupportSet,
    name: String,
    camera: &Camera,
    (width, height): (usize, usize),
    features: Features,
    neighbours: &[usize],
    caster: &RayCaster,
    options: &SupportOptions,
) -> usize {
    let photo = support_photo_from_features(name, camera, width, height, features, caster);
    let new = set.photos.len();
    set.photos.push(photo);
    let others: Vec<u32> = if new <= options.all_pairs_up_to {
        (0..new as u32).collect()
    } else {
        let mut v: Vec<u32> = neighbours
            .iter()
            .filter(|&&j| j < new)
            .map(|&j| j as u32)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let pairs: Vec<(u32, u32)> = others.into_iter().map(|a| (a, new as u32)).collect();
    let kept = match_pairs(&set.photos, &pairs, options, &|_, _, _| {});
    // The new photo has the largest index: its pairs sort after any pair
    // (a, b) with a smaller a … but not after (a, b) with the same a. Re-sort.
    set.pairs.extend(kept);
    set.pairs.sort_by_key(|p| (p.a, p.b));
    new
}

/// [`add_support_features`] from the image: SIFT first.
pub fn add_support_photo(
    set: &mut SupportSet,
    (name, camera, image): SupportInput,
    neighbours: &[usize],
    caster: &RayCaster,
    options: &SupportOptions,
) -> usize {
    let features = extract_sift_with(
        &mut SiftScratch::new(),
        &image,
        &options.sift_for(&camera, image.width()),
    );
    let size = (image.width(), image.height());
    add_support_features(set, name, &camera, size, features, neighbours, caster, options)
}

#[cfg(test)]
mod tests;
