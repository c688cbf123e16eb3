//! Data selection: image retrieval over the support photos of every loaded
//! location (the paper's "classification" stage, ARCHITECTURE.md's bird's-eye view).
//!
//! - [`vocabulary`]: a hierarchical k-means vocabulary tree over SIFT
//!   descriptors (`[u8; 128]`), 10⁵–10⁶ words.
//! - [`inverted_file`]: tf-idf weighted, L2-normalised bag-of-words vectors
//!   scored against every indexed photo through the inverted lists.
//! - [`selection`]: shortlist → re-rank (e.g. ratio-test match counts, see
//!   [`rerank`]) → k nearest → similarity threshold → location vote → prune
//!   other locations → fewer than `min_photos` left is a rejection.
//! - [`synthetic`]: seeded descriptor sets that model sites, for tests and benches.
//!
//! [`RetrievalIndex`] ties them together; every photo is tagged with its
//! location. Photos can be added (a validated query) or removed without
//! rebuilding: the vocabulary stays, idf is exact at query time, and photo
//! norms are refreshed lazily (see [`inverted_file`]).

pub mod inverted_file;
pub mod rerank;
pub mod selection;
pub mod synthetic;
pub mod vocabulary;

use std::sync::Arc;

pub use inverted_file::{InvertedFile, InvertedFileOptions};
pub use rerank::{MatchRerankOptions, RatioTestOptions, RatioTestSet, match_rerank, ratio_test_matches};
pub use selection::{Candidate, RejectionReason, Selected, Selection, SelectionOptions};
pub use vocabulary::{Vocabulary, VocabularyOptions};

/// A SIFT descriptor, quantised to bytes as usual (512 × the unit vector, saturated).
pub type Descriptor = [u8; 128];

/// A visual word: a leaf of the vocabulary tree.
pub type WordId = u32;

/// A photo of the index (stable across adds and removes; never reused).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PhotoId(pub u32);

/// A location of the index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LocationId(pub u32);

/// What the index knows of a photo besides its words.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhotoInfo {
    pub location: LocationId,
    /// The caller's name for it (the image path inside its location).
    pub name: String,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RetrievalError {
    #[error("no descriptors to train a vocabulary on")]
    EmptyTrainingSet,
    #[error("bad retrieval options: {0}")]
    BadOptions(String),
    #[error("the index holds at most {max} photos")]
    TooManyPhotos { max: usize },
    #[error("word {word} is not in a vocabulary of {num_words} words")]
    WordOutOfRange { word: WordId, num_words: usize },
    #[error("location {0:?} is not in the index")]
    UnknownLocation(LocationId),
    #[error("the two indexes use different vocabularies")]
    VocabularyMismatch,
    #[error("inconsistent index data: {0}")]
    Corrupt(String),
}

/// Vocabulary + inverted file + per-photo tags, over several locations.
#[derive(Clone, Debug)]
pub struct RetrievalIndex {
    pub(crate) vocabulary: Arc<Vocabulary>,
    pub(crate) inverted: InvertedFile,
    /// Per slot (= `PhotoId.0`); `None` once removed.
    pub(crate) photos: Vec<Option<PhotoInfo>>,
    /// Location names by `LocationId.0`.
    pub(crate) locations: Vec<String>,
}

impl RetrievalIndex {
    /// An empty index over `vocabulary`.
    pub fn new(vocabulary: Arc<Vocabulary>, options: InvertedFileOptions) -> Self {
        let inverted = InvertedFile::new(vocabulary.num_words(), options);
        Self {
            vocabulary,
            inverted,
            photos: Vec::new(),
            locations: Vec::new(),
        }
    }

    /// Rebuild from stored parts (the io layer), checking consistency.
    pub fn from_parts(
        vocabulary: Arc<Vocabulary>,
        inverted: InvertedFile,
        photos: Vec<Option<PhotoInfo>>,
        locations: Vec<String>,
    ) -> Result<Self, RetrievalError> {
        if inverted.num_words() != vocabulary.num_words() {
            return Err(RetrievalError::Corrupt(format!(
                "inverted file has {} words, vocabulary {}",
                inverted.num_words(),
                vocabulary.num_words()
            )));
        }
        inverted.validate().map_err(RetrievalError::Corrupt)?;
        if photos.len() != inverted.num_slots() {
            return Err(RetrievalError::Corrupt(
                "photo tags and slots differ in number".into(),
            ));
        }
        for (i, p) in photos.iter().enumerate() {
            if p.is_some() != inverted.is_alive(i as u32) {
                return Err(RetrievalError::Corrupt(format!(
                    "photo {i}: tag and slot disagree"
                )));
            }
            if let Some(p) = p
                && p.location.0 as usize >= locations.len()
            {
                return Err(RetrievalError::Corrupt(format!("photo {i}: unknown location")));
            }
        }
        Ok(Self {
            vocabulary,
            inverted,
            photos,
            locations,
        })
    }

    pub fn vocabulary(&self) -> &Arc<Vocabulary> {
        &self.vocabulary
    }

    pub fn inverted_file(&self) -> &InvertedFile {
        &self.inverted
    }

    /// The id of location `name`, added if new.
    pub fn location(&mut self, name: &str) -> LocationId {
        if let Some(i) = self.locations.iter().position(|l| l == name) {
            return LocationId(i as u32);
        }
        self.locations.push(name.to_owned());
        LocationId(self.locations.len() as u32 - 1)
    }

    pub fn find_location(&self, name: &str) -> Option<LocationId> {
        self.locations
            .iter()
            .position(|l| l == name)
            .map(|i| LocationId(i as u32))
    }

    pub fn location_name(&self, id: LocationId) -> Option<&str> {
        self.locations.get(id.0 as usize).map(String::as_str)
    }

    pub fn locations(&self) -> &[String] {
        &self.locations
    }

    /// Photos indexed now.
    pub fn num_photos(&self) -> usize {
        self.inverted.num_photos()
    }

    pub fn photo(&self, id: PhotoId) -> Option<&PhotoInfo> {
        self.photos.get(id.0 as usize).and_then(Option::as_ref)
    }

    /// Live photos with their tags, by id.
    pub fn photos(&self) -> impl Iterator<Item = (PhotoId, &PhotoInfo)> {
        self.photos
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.as_ref().map(|p| (PhotoId(i as u32), p)))
    }

    /// The photo of `location` named `name`, if indexed.
    pub fn find_photo(&self, location: LocationId, name: &str) -> Option<PhotoId> {
        self.photos()
            .find(|(_, p)| p.location == location && p.name == name)
            .map(|(id, _)| id)
    }

    /// Quantise descriptors with the index's vocabulary.
    pub fn words(&self, descriptors: &[Descriptor]) -> Vec<WordId> {
        self.vocabulary.quantize_all(descriptors)
    }

    /// Index one photo (e.g. a validated query): quantise and add. O(its words),
    /// no rebuild; see [`inverted_file`] for when norms are refreshed.
    pub fn add_photo(
        &mut self,
        location: LocationId,
        name: &str,
        descriptors: &[Descriptor],
    ) -> Result<PhotoId, RetrievalError> {
        let words = self.words(descriptors);
        self.add_photo_words(location, name, &words)
    }

    /// Index one photo from its words.
    pub fn add_photo_words(
        &mut self,
        location: LocationId,
        name: &str,
        words: &[WordId],
    ) -> Result<PhotoId, RetrievalError> {
        self.check_location(location)?;
        let slot = self.inverted.add(words)?;
        self.tag(slot, location, name);
        Ok(PhotoId(slot))
    }

    /// Index many photos (`(location, name, words)`), recomputing norms once.
    pub fn add_photos_words<'a>(
        &mut self,
        photos: impl IntoIterator<Item = (LocationId, String, &'a [WordId])>,
    ) -> Result<Vec<PhotoId>, RetrievalError> {
        let photos: Vec<_> = photos.into_iter().collect();
        for (l, _, _) in &photos {
            self.check_location(*l)?;
        }
        let slots = self.inverted.add_many(photos.iter().map(|(_, _, w)| *w))?;
        for (slot, (l, name, _)) in slots.iter().zip(photos) {
            self.tag(*slot, l, &name);
        }
        Ok(slots.into_iter().map(PhotoId).collect())
    }

    fn check_location(&self, location: LocationId) -> Result<(), RetrievalError> {
        if location.0 as usize >= self.locations.len() {
            return Err(RetrievalError::UnknownLocation(location));
        }
        Ok(())
    }

    fn tag(&mut self, slot: u32, location: LocationId, name: &str) {
        debug_assert_eq!(slot as usize, self.photos.len());
        self.photos.push(Some(PhotoInfo {
            location,
            name: name.to_owned(),
        }));
    }

    /// Remove a photo (one pass over the postings). False if it was not indexed.
    pub fn remove_photo(&mut self, id: PhotoId) -> bool {
        if self.inverted.remove(id.0) {
            self.photos[id.0 as usize] = None;
            true
        } else {
            false
        }
    }

    /// Recompute all photo norms now (otherwise done lazily).
    pub fn renormalize(&mut self) {
        self.inverted.renormalize();
    }

    /// The `top` photos most similar to the query's words by tf-idf cosine,
    /// best first, skipping `exclude`.
    pub fn query_words(&self, words: &[WordId], top: usize, exclude: &[PhotoId]) -> Vec<(PhotoId, f32)> {
        let skip = |slot: u32| exclude.iter().any(|e| e.0 == slot);
        self.inverted
            .score(words, top, &skip)
            .into_iter()
            .map(|(s, score)| (PhotoId(s), score))
            .collect()
    }

    /// [`Self::query_words`] from descriptors.
    pub fn query(&self, descriptors: &[Descriptor], top: usize, exclude: &[PhotoId]) -> Vec<(PhotoId, f32)> {
        self.query_words(&self.words(descriptors), top, exclude)
    }

    /// Bytes held by the inverted file and the photo tags (not the vocabulary,
    /// which is shared and fixed: see [`Vocabulary::memory_bytes`]).
    pub fn memory_bytes(&self) -> usize {
        self.inverted.memory_bytes()
            + self.photos.capacity() * std::mem::size_of::<Option<PhotoInfo>>()
            + self
                .photos
                .iter()
                .flatten()
                .map(|p| p.name.capacity())
                .sum::<usize>()
    }

    /// Release spare capacity (after a bulk build), for memory figures.
    pub fn shrink_to_fit(&mut self) {
        self.inverted.shrink_to_fit();
        self.photos.shrink_to_fit();
    }

    /// Move every photo of `other` (same vocabulary) into this index, keeping
    /// location names; returns the new ids in `other`'s id order (None for removed).
    pub fn absorb(&mut self, other: &RetrievalIndex) -> Result<Vec<Option<PhotoId>>, RetrievalError> {
        if self.vocabulary.fingerprint() != other.vocabulary.fingerprint() {
            return Err(RetrievalError::VocabularyMismatch);
        }
        // Rebuild each photo's words from the other's inverted lists.
        let mut words: Vec<Vec<WordId>> = vec![Vec::new(); other.photos.len()];
        for (w, list) in other.inverted.lists.iter().enumerate() {
            for &p in list {
                let (slot, tf) = (p & ((1 << 24) - 1), p >> 24);
                words[slot as usize].extend(std::iter::repeat_n(w as WordId, tf as usize));
            }
        }
        let mut batch = Vec::new();
        let mut order = Vec::new();
        for (i, p) in other.photos.iter().enumerate() {
            if let Some(p) = p {
                let loc = self.location(&other.locations[p.location.0 as usize]);
                batch.push((loc, p.name.clone(), i));
                order.push(i);
            }
        }
        let ids = self.add_photos_words(
            batch
                .iter()
                .map(|(l, n, i)| (*l, n.clone(), words[*i].as_slice())),
        )?;
        let mut out = vec![None; other.photos.len()];
        for (i, id) in order.into_iter().zip(ids) {
            out[i] = Some(id);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
