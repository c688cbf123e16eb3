//! The loaded locations, as the pipeline sees them: each location's support
//! set and BVH-indexed mesh, its support pairs' verified geometry, and one
//! retrieval index over every location's photos.
//!
//! `Sites` is cheap to clone: each `Site` sits behind an `Arc`, its mesh's
//! BVH behind another, so a server can keep serving one snapshot while it
//! builds the next (a promoted photo copies only its own site's support set).

use std::collections::HashMap;
use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::engine::deadline::NoDeadline;
use crate::engine::features::{Features, MatchOptions, match_descriptors};
use crate::engine::geometry::Camera;
use crate::engine::geometry::geo::GeoFrame;
use crate::engine::mesh::RayCaster;
use crate::engine::retrieval::{PhotoId, RetrievalError, RetrievalIndex, WordId};
use crate::engine::sfm::{SfmView, VerifiedPair, VerifyOptions, ViewPair, verify_pair};
use crate::engine::support::{
    SupportOptions, SupportPair, SupportPhoto, SupportSet, global_index, support_photo_from_features,
};

/// One location, ready to localize on.
#[derive(Clone)]
pub struct Site {
    pub name: String,
    /// "m" for metric sites, "sfm" for arbitrary SfM units.
    pub units: String,
    pub support: SupportSet,
    /// Shared by every snapshot of the site (the BVH is the big part).
    pub caster: Arc<RayCaster>,
    /// Present when the location's frame is geo-referenced.
    pub geo: Option<GeoFrame>,
    /// The location's own retrieval index (its photo `i` is `PhotoId(i)`).
    pub index: RetrievalIndex,
    /// Geometric verification of the support pairs, keyed by `(a, b)`, `a < b`
    /// (views `a`, `b` of the pair in that order): computed once per load,
    /// never per query.
    pub verified: HashMap<(u32, u32), VerifiedPair>,
    /// The location's own scale of the stated accuracies (1 unless
    /// `gail eval --fit-accuracy` measured one) for photos of unknown
    /// intrinsics, and `accuracy_known_intrinsics` for photos whose
    /// intrinsics are given (their statements are of another spread).
    pub accuracy: super::AccuracyScale,
    pub accuracy_known_intrinsics: super::AccuracyScale,
}

impl Site {
    /// The unit of the site's frame, for results.
    pub fn units(&self) -> crate::engine::result::Units {
        crate::engine::result::Units::of(&self.units)
    }

    /// Horizontal distance in metres from `hint` to the site's mesh (its
    /// bounding sphere, so 0 inside it); `None` for a site that is not
    /// geo-referenced.
    pub fn distance_to_hint_m(&self, hint: &super::PositionHint) -> Option<f64> {
        let geo = self.geo.as_ref()?;
        let bounds = self.caster.mesh().bounds();
        let radius_m = 0.5 * bounds.diagonal() * geo.metres_per_unit;
        let centre = geo.ecef_of(&bounds.centre());
        let enu = crate::engine::geometry::geo::enu_from_ecef_point(&hint.geodetic(), &centre);
        Some((enu.x.hypot(enu.y) - radius_m).max(0.0))
    }

    /// The site's frame, for results: geo-referenced when it has a geo frame.
    pub fn frame(&self) -> crate::engine::result::Frame {
        if self.geo.is_some() {
            crate::engine::result::Frame::GeoReferenced
        } else {
            crate::engine::result::Frame::Local
        }
    }

    /// Assemble a site, verifying every support pair (essential matrix with
    /// the support intrinsics), in parallel. Deterministic: pair `(a, b)`
    /// draws from its own seeded stream.
    pub fn new(
        name: String,
        units: String,
        support: SupportSet,
        caster: RayCaster,
        geo: Option<GeoFrame>,
        index: RetrievalIndex,
        verify: &VerifyOptions,
    ) -> Self {
        let verified = verify_support_pairs(&support, verify);
        Self {
            name,
            units,
            support,
            caster: Arc::new(caster),
            geo,
            index,
            verified,
            accuracy: super::AccuracyScale::default(),
            accuracy_known_intrinsics: super::AccuracyScale::default(),
        }
    }

    /// The verified matches between support photos `a` and `b` (either
    /// order), as a pair of views `(va, vb)` of a reconstruction.
    pub fn verified_pair(&self, a: u32, b: u32, va: usize, vb: usize) -> Option<VerifiedPair> {
        let swapped = a > b;
        let key = if swapped { (b, a) } else { (a, b) };
        let p = self.verified.get(&key)?;
        if !swapped {
            return Some(VerifiedPair {
                a: va,
                b: vb,
                ..p.clone()
            });
        }
        Some(VerifiedPair {
            a: va,
            b: vb,
            inliers: p.inliers.iter().map(|&(x, y)| (y, x)).collect(),
            b_from_a: p.b_from_a.map(|t| t.inverse()),
            median_triangulation_angle_deg: p.median_triangulation_angle_deg,
        })
    }
}

/// A support photo as a view of the SfM (its calibration known).
fn support_view(p: &SupportPhoto) -> SfmView<'_> {
    SfmView {
        keypoints: &p.features.keypoints,
        width: p.camera.intrinsics.width,
        height: p.camera.intrinsics.height,
        intrinsics: Some(p.camera.intrinsics),
        focal_prior: None,
    }
}

/// Verify one support pair: photo `a`'s keypoints matched to `b`'s.
/// Deterministic: pair `(a, b)` draws from its own seeded stream.
fn verify_support_pair(
    pa: &SupportPhoto,
    pb: &SupportPhoto,
    p: &SupportPair,
    options: &VerifyOptions,
) -> Option<VerifiedPair> {
    let pair = ViewPair {
        a: 0,
        b: 1,
        matches: p.matches.clone(),
    };
    let seed = ((p.a as u64) << 32) | p.b as u64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    verify_pair(
        &support_view(pa),
        &support_view(pb),
        &pair,
        options,
        &mut rng,
        &NoDeadline,
    )
}

/// Verify every kept support pair once.
pub fn verify_support_pairs(
    support: &SupportSet,
    options: &VerifyOptions,
) -> HashMap<(u32, u32), VerifiedPair> {
    let photo = |i: u32| &support.photos[i as usize];
    support
        .pairs
        .par_iter()
        .filter_map(|p| verify_support_pair(photo(p.a), photo(p.b), p, options).map(|v| ((p.a, p.b), v)))
        .collect()
}

/// A photo made ready to join a site's support set by [`Sites::prepare_photo`]
/// while the sites are only read (localizations go on meanwhile), then added
/// by [`Sites::add_photo`] (in a server, to the next snapshot).
#[derive(Clone, Debug)]
pub struct NewSupportPhoto {
    /// The site it was prepared for, by name.
    pub site: String,
    /// The site's photo count when it was prepared: the new photo's index.
    pub index: usize,
    /// Features at the working size, camera scaled to it, keypoints lifted.
    pub photo: SupportPhoto,
    /// Its kept pairs `(a, index)` with the site's photos.
    pub pairs: Vec<SupportPair>,
    verified: Vec<((u32, u32), VerifiedPair)>,
    /// Its words in the site's own vocabulary and in the global index's.
    own_words: Vec<WordId>,
    global_words: Vec<WordId>,
}

/// Why [`Sites::add_photo`] refused a prepared photo.
#[derive(Debug, thiserror::Error)]
pub enum AddPhotoError {
    #[error("location {0:?} is not loaded")]
    UnknownSite(String),
    /// The site changed (reloaded, or another photo added) since the photo was prepared.
    #[error("location {0:?} changed since the photo was prepared")]
    Stale(String),
    #[error("location {site:?} already has a photo named {name:?}")]
    Duplicate { site: String, name: String },
    #[error(transparent)]
    Index(#[from] RetrievalError),
}

/// Ratio-test matches of `a`'s descriptors to `b`'s, as keypoint pairs (one
/// thread: the pairs run in parallel).
fn match_photos(a: &Features, b: &Features, options: &MatchOptions) -> Vec<(u32, u32)> {
    let serial = MatchOptions {
        parallel: false,
        ..options.clone()
    };
    match_descriptors(&a.descriptors, &b.descriptors, &serial)
        .into_iter()
        .map(|m| (m.query, m.train))
        .collect()
}

/// Where a retrieval photo lives: `sites[site].support.photos[photo]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SupportRef {
    pub site: usize,
    pub photo: usize,
}

/// Every loaded location and one retrieval index over their support photos.
#[derive(Clone, Default)]
pub struct Sites {
    /// `None` while no location is loaded.
    pub index: Option<RetrievalIndex>,
    pub sites: Vec<Arc<Site>>,
    by_photo: HashMap<PhotoId, SupportRef>,
    ids: Vec<Vec<PhotoId>>,
}

impl Sites {
    pub fn empty() -> Self {
        Self::default()
    }

    /// One index over `sites` (the vocabulary of the largest; see
    /// [`global_index`]).
    pub fn new(sites: Vec<Site>) -> Result<Self, RetrievalError> {
        let mut s = Self {
            sites: sites.into_iter().map(Arc::new).collect(),
            ..Self::default()
        };
        s.reindex()?;
        Ok(s)
    }

    fn reindex(&mut self) -> Result<(), RetrievalError> {
        self.by_photo.clear();
        self.ids.clear();
        if self.sites.is_empty() {
            self.index = None;
            return Ok(());
        }
        let parts: Vec<_> = self
            .sites
            .iter()
            .map(|s| (s.name.as_str(), &s.support, &s.index))
            .collect();
        let (index, ids) = global_index(&parts)?;
        for (s, site_ids) in ids.iter().enumerate() {
            for (j, id) in site_ids.iter().enumerate() {
                self.by_photo.insert(*id, SupportRef { site: s, photo: j });
            }
        }
        self.ids = ids;
        self.index = Some(index);
        Ok(())
    }

    /// Add `site`, replacing one of the same name.
    pub fn insert(&mut self, site: Site) -> Result<(), RetrievalError> {
        match self.find(&site.name) {
            Some(i) => self.sites[i] = Arc::new(site),
            None => self.sites.push(Arc::new(site)),
        }
        self.reindex()
    }

    /// Remove the site called `name`; false if there is none.
    pub fn remove(&mut self, name: &str) -> bool {
        let Some(i) = self.find(name) else {
            return false;
        };
        self.sites.remove(i);
        // Re-indexing what was indexed before cannot fail for a reason it
        // did not fail for then; if it does, no index is safer than a stale one.
        if self.reindex().is_err() {
            self.index = None;
            self.by_photo.clear();
        }
        true
    }

    pub fn support_of(&self, id: PhotoId) -> Option<SupportRef> {
        self.by_photo.get(&id).copied()
    }

    /// The index id of `sites[site].support.photos[photo]`.
    pub fn photo_id(&self, support: SupportRef) -> Option<PhotoId> {
        self.ids.get(support.site)?.get(support.photo).copied()
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.sites.iter().position(|s| s.name == name)
    }

    /// Prepare a validated photo (the paper's self-training) to join site
    /// `site` without touching it: its `features` (extracted at `size`, the
    /// working resolution) lifted onto the mesh through `camera` (of the
    /// original image: scaled here), matched with the site's photos (all of
    /// them for small sets, else its nearest by the site's own index, as
    /// [`crate::engine::support::add_support_features`] chooses), those pairs
    /// verified, its words computed. `None` if there is no site `site`.
    #[allow(clippy::too_many_arguments)] // the photo's parts, then the options
    pub fn prepare_photo(
        &self,
        site: usize,
        name: String,
        camera: &Camera,
        size: (usize, usize),
        features: Features,
        support: &SupportOptions,
        verify: &VerifyOptions,
    ) -> Option<NewSupportPhoto> {
        let s = self.sites.get(site)?;
        let new = s.support.photos.len();
        let photo = support_photo_from_features(name, camera, size.0, size.1, features, &s.caster);
        let others: Vec<u32> = if new <= support.all_pairs_up_to {
            (0..new as u32).collect()
        } else {
            // The site's own index names its photo `i` as `PhotoId(i)`.
            let mut v: Vec<u32> = s
                .index
                .query(&photo.features.descriptors, support.max_pair_candidates, &[])
                .into_iter()
                .map(|(id, _)| id.0)
                .filter(|&j| (j as usize) < new)
                .collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        let min_matches = support.min_pair_matches.max(1);
        let pairs: Vec<SupportPair> = others
            .par_iter()
            .filter_map(|&a| {
                let matches = match_photos(
                    &s.support.photos[a as usize].features,
                    &photo.features,
                    &support.matching,
                );
                (matches.len() >= min_matches).then_some(SupportPair {
                    a,
                    b: new as u32,
                    matches,
                })
            })
            .collect();
        let verified = pairs
            .par_iter()
            .filter_map(|p| {
                verify_support_pair(&s.support.photos[p.a as usize], &photo, p, verify)
                    .map(|v| ((p.a, p.b), v))
            })
            .collect();
        let own_words = s.index.words(&photo.features.descriptors);
        let global_words = match &self.index {
            Some(g) if g.vocabulary().fingerprint() == s.index.vocabulary().fingerprint() => {
                own_words.clone()
            }
            Some(g) => g.words(&photo.features.descriptors),
            None => Vec::new(),
        };
        Some(NewSupportPhoto {
            site: s.name.clone(),
            index: new,
            photo,
            pairs,
            verified,
            own_words,
            global_words,
        })
    }

    /// Add a photo made ready by [`Sites::prepare_photo`]: into its site's
    /// support set, pairs and verified pairs, its own index and the global
    /// one. Refused, with nothing changed, when the site is gone or changed
    /// since, or already has a photo of that name. Returns where it went.
    pub fn add_photo(&mut self, new: NewSupportPhoto) -> Result<SupportRef, AddPhotoError> {
        let site = self
            .find(&new.site)
            .ok_or_else(|| AddPhotoError::UnknownSite(new.site.clone()))?;
        let s = &self.sites[site];
        if s.support.find(&new.photo.name).is_some() {
            return Err(AddPhotoError::Duplicate {
                site: new.site.clone(),
                name: new.photo.name.clone(),
            });
        }
        // The own index must stay "photo i is PhotoId(i)": no removed slots.
        if s.support.photos.len() != new.index || s.index.inverted_file().num_slots() != new.index {
            return Err(AddPhotoError::Stale(new.site.clone()));
        }
        let Some(own_location) = s.index.find_location(&s.name) else {
            return Err(AddPhotoError::Stale(new.site.clone()));
        };
        let global_location = match &self.index {
            Some(g) => Some(
                g.find_location(&s.name)
                    .ok_or_else(|| AddPhotoError::Stale(new.site.clone()))?,
            ),
            None => None,
        };
        let name = new.photo.name.clone();
        // Copied first if a snapshot still shares it.
        let s = Arc::make_mut(&mut self.sites[site]);
        let own_id = s.index.add_photo_words(own_location, &name, &new.own_words)?;
        let global_id = match (self.index.as_mut(), global_location) {
            (Some(g), Some(l)) => match g.add_photo_words(l, &name, &new.global_words) {
                Ok(id) => Some(id),
                Err(e) => {
                    s.index.remove_photo(own_id);
                    return Err(e.into());
                }
            },
            _ => None,
        };
        s.support.photos.push(new.photo);
        s.support.pairs.extend(new.pairs);
        s.support.pairs.sort_by_key(|p| (p.a, p.b));
        s.verified.extend(new.verified);
        let r = SupportRef {
            site,
            photo: new.index,
        };
        if let Some(id) = global_id {
            self.by_photo.insert(id, r);
            if let Some(ids) = self.ids.get_mut(site) {
                ids.push(id);
            }
        }
        Ok(r)
    }

    /// Index ids of every photo of the sites `drop` says to leave out.
    pub fn photos_of_sites(&self, drop: impl Fn(usize) -> bool) -> Vec<PhotoId> {
        self.ids
            .iter()
            .enumerate()
            .filter(|(s, _)| drop(*s))
            .flat_map(|(_, ids)| ids.iter().copied())
            .collect()
    }

    /// Index ids of every photo not in site `keep` (to restrict a search to one location).
    pub fn photos_outside(&self, keep: usize) -> Vec<PhotoId> {
        self.ids
            .iter()
            .enumerate()
            .filter(|(s, _)| *s != keep)
            .flat_map(|(_, ids)| ids.iter().copied())
            .collect()
    }
}

#[cfg(test)]
mod tests;
