//! Adding a validated photo to a loaded site (a generated one, fixed seeds).

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::engine::features::{GrayImage, SiftScratch, extract_sift_with};
use crate::engine::retrieval::VocabularyOptions;
use crate::engine::support::{SupportInput, prepare_support, support_index, train_vocabulary};
use crate::engine::synth::{SynthOptions, SynthPhoto, SyntheticLocation, generate};

fn grey(photo: &SynthPhoto) -> GrayImage {
    let img = &photo.image;
    GrayImage::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        let p = img.get_pixel(x as u32, y as u32).0;
        (0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32) / 255.0
    })
}

fn options() -> SupportOptions {
    SupportOptions {
        min_pair_matches: 15,
        ..Default::default()
    }
}

/// A site of the first `keep` support photos of a small generated location
/// (8 photos of 320 × 240), the others held out.
fn site_of(synth: &SyntheticLocation, keep: usize) -> Site {
    let caster = RayCaster::new(&synth.scene.mesh, &Default::default());
    let load = |i: usize| -> Result<SupportInput, ()> {
        let p = &synth.support[i];
        Ok((format!("images/{}.png", p.name), p.camera, grey(p)))
    };
    let support = prepare_support(keep, &load, &caster, &options(), &|_, _, _| {}).unwrap();
    let vocabulary = train_vocabulary(
        &support.photos,
        &VocabularyOptions {
            branching: 8,
            depth: 3,
            ..Default::default()
        },
        1,
    )
    .unwrap();
    let index = support_index(Arc::new(vocabulary), "plaza", &support.photos).unwrap();
    Site::new(
        "plaza".into(),
        "m".into(),
        support,
        caster,
        None,
        index,
        &VerifyOptions::default(),
    )
}

fn synth() -> SyntheticLocation {
    let mut options = SynthOptions {
        support: 8,
        queries: 0,
        negatives: 0,
        ..SynthOptions::tiny()
    };
    options.views.width = 320;
    options.views.height = 240;
    generate(&options, &mut ChaCha8Rng::seed_from_u64(3))
}

fn prepare(sites: &Sites, synth: &SyntheticLocation, i: usize) -> NewSupportPhoto {
    let p = &synth.support[i];
    let image = grey(p);
    let features = extract_sift_with(&mut SiftScratch::new(), &image, &options().sift);
    let size = (image.width(), image.height());
    let name = format!("images/validated/{}.png", p.name);
    sites
        .prepare_photo(
            0,
            name,
            &p.camera,
            size,
            features,
            &options(),
            &VerifyOptions::default(),
        )
        .unwrap()
}

#[test]
fn a_prepared_photo_joins_the_site_and_both_indexes() {
    let synth = synth();
    let mut sites = Sites::new(vec![site_of(&synth, 6)]).unwrap();
    let verified_before = sites.sites[0].verified.len();
    let new = prepare(&sites, &synth, 6);
    // Preparing changed nothing.
    assert_eq!(sites.sites[0].support.photos.len(), 6);
    assert_eq!(sites.index.as_ref().unwrap().num_photos(), 6);
    assert_eq!(new.index, 6);
    assert!(
        !new.pairs.is_empty(),
        "the held-out photo overlaps its neighbours"
    );
    assert!(new.pairs.iter().all(|p| p.b == 6 && p.a < 6));

    let descriptors = new.photo.features.descriptors.clone();
    let name = new.photo.name.clone();
    let r = sites.add_photo(new).unwrap();
    assert_eq!(r, SupportRef { site: 0, photo: 6 });
    let site = &sites.sites[0];
    assert_eq!(site.support.photos.len(), 7);
    assert_eq!(site.support.photos[6].name, name);
    assert_eq!(
        site.support.photos[6].camera, synth.support[6].camera,
        "same size"
    );
    assert!(site.support.photos[6].num_lifted() > 0);
    assert!(
        site.support
            .pairs
            .windows(2)
            .all(|w| (w[0].a, w[0].b) < (w[1].a, w[1].b))
    );
    assert!(!site.support.neighbours(6).is_empty());
    // Its pairs with the site were verified, as those of a load are.
    assert!(site.verified.len() > verified_before);
    assert!(site.verified.keys().any(|&(_, b)| b == 6));
    // The own index: photo i is PhotoId(i); the global index finds it first
    // for its own descriptors, and maps it back to the site.
    assert_eq!(site.index.photo(PhotoId(6)).unwrap().name, name);
    let global = sites.index.as_ref().unwrap();
    let top = global.query(&descriptors, 1, &[]);
    assert_eq!(sites.support_of(top[0].0), Some(r));
    assert_eq!(sites.photo_id(r), Some(top[0].0));
    // A verified pair of the new photo reads back either way round.
    let &(a, b) = site.verified.keys().find(|k| k.1 == 6).unwrap();
    assert!(site.verified_pair(b, a, 0, 1).is_some());
}

#[test]
fn a_stale_or_duplicate_photo_is_refused_and_changes_nothing() {
    let synth = synth();
    let mut sites = Sites::new(vec![site_of(&synth, 5)]).unwrap();
    let first = prepare(&sites, &synth, 5);
    let second = prepare(&sites, &synth, 6);
    let again = first.clone();
    sites.add_photo(first).unwrap();
    // Prepared against 5 photos; the site has 6 now.
    assert!(matches!(sites.add_photo(second), Err(AddPhotoError::Stale(_))));
    assert!(matches!(
        sites.add_photo(again),
        Err(AddPhotoError::Duplicate { .. })
    ));
    assert_eq!(sites.sites[0].support.photos.len(), 6);
    assert_eq!(sites.sites[0].index.num_photos(), 6);
    assert_eq!(sites.index.as_ref().unwrap().num_photos(), 6);
    // Prepared again against the site as it is now, it goes in.
    let second = prepare(&sites, &synth, 6);
    assert_eq!(sites.add_photo(second).unwrap().photo, 6);
    // A removed site takes nothing.
    let orphan = prepare(&sites, &synth, 7);
    assert!(sites.remove("plaza"));
    assert!(matches!(
        sites.add_photo(orphan),
        Err(AddPhotoError::UnknownSite(_))
    ));
}
