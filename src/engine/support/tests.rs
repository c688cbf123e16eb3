//! Support sets of a generated site (`engine::synth`, fixed seed).

use std::sync::OnceLock;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::engine::synth::{SynthOptions, SynthPhoto, SyntheticLocation, generate};

pub(crate) fn grey(photo: &SynthPhoto) -> GrayImage {
    let img = &photo.image;
    GrayImage::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        let p = img.get_pixel(x as u32, y as u32).0;
        (0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32) / 255.0
    })
}

pub(crate) struct Fixture {
    pub site: SyntheticLocation,
    pub caster: RayCaster,
    pub set: SupportSet,
}

pub(crate) fn options() -> SupportOptions {
    SupportOptions {
        min_pair_matches: 15,
        ..Default::default()
    }
}

/// 12 support photos of 480 × 360, all pairs.
pub(crate) fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let mut synth = SynthOptions {
            support: 12,
            queries: 2,
            negatives: 0,
            ..SynthOptions::tiny()
        };
        synth.site.triangles = 60_000;
        synth.views.width = 480;
        synth.views.height = 360;
        let site = generate(&synth, &mut ChaCha8Rng::seed_from_u64(11));
        let caster = RayCaster::new(&site.scene.mesh, &Default::default());
        let load = |i: usize| -> Result<SupportInput, ()> {
            let p = &site.support[i];
            Ok((format!("images/{}.png", p.name), p.camera, grey(p)))
        };
        let set = prepare_support(site.support.len(), &load, &caster, &options(), &|_, _, _| {}).unwrap();
        Fixture { site, caster, set }
    })
}

#[test]
fn features_are_lifted_onto_the_mesh_through_their_cameras() {
    let f = fixture();
    assert_eq!(f.set.photos.len(), 12);
    for (p, s) in f.set.photos.iter().zip(&f.site.support) {
        assert_eq!(p.camera, s.camera, "same size: camera unchanged");
        assert!(
            p.features.len() > 100,
            "{}: {} features",
            p.name,
            p.features.len()
        );
        assert_eq!(p.points_in_world.len(), p.features.len());
        let lifted = p.num_lifted();
        assert!(
            lifted * 10 >= p.features.len() * 8,
            "{lifted} of {} lifted",
            p.features.len()
        );
        // Each lifted point projects back onto its keypoint and is the first hit.
        for (k, x) in p.features.keypoints.iter().zip(&p.points_in_world) {
            let Some(x) = x else { continue };
            let px = p.camera.project(x).unwrap();
            assert!((px.x - k.x as f64).abs() < 1e-6 && (px.y - k.y as f64).abs() < 1e-6);
        }
    }
}

#[test]
fn pairs_hold_matches_of_the_same_surface_point() {
    let f = fixture();
    assert!(f.set.pairs.len() >= 5, "{} pairs", f.set.pairs.len());
    assert!(f.set.pairs.iter().filter(|p| p.matches.len() >= 40).count() >= 3);
    let diag = f.site.scene.mesh.bounds().diagonal();
    let mut close = 0;
    let mut total = 0;
    for pair in &f.set.pairs {
        assert!(pair.a < pair.b);
        assert!(pair.matches.len() >= options().min_pair_matches);
        // The procedural texture repeats itself: photos that do not overlap
        // still share 15–25 chance ratio-test matches. Judge the strong pairs.
        if pair.matches.len() < 40 {
            continue;
        }
        let (pa, pb) = (&f.set.photos[pair.a as usize], &f.set.photos[pair.b as usize]);
        for &(i, j) in &pair.matches {
            if let (Some(x), Some(y)) = (pa.points_in_world[i as usize], pb.points_in_world[j as usize]) {
                total += 1;
                close += ((x - y).norm() < 0.01 * diag) as usize;
            }
        }
    }
    // Ratio-test matches are not verified: most, not all, see the same point.
    assert!(close * 10 >= total * 7, "{close} of {total} matches agree in 3D");
    assert!(
        f.set
            .pairs
            .windows(2)
            .all(|w| (w[0].a, w[0].b) < (w[1].a, w[1].b))
    );
}

#[test]
fn pair_in_either_order_and_leave_one_out() {
    let set = &fixture().set;
    let p = &set.pairs[0];
    let fwd = set.pair(p.a, p.b).unwrap();
    assert_eq!(fwd.matches, p.matches);
    let back = set.pair(p.b, p.a).unwrap();
    assert_eq!((back.a, back.b), (p.b, p.a));
    assert!(
        back.matches
            .iter()
            .zip(&p.matches)
            .all(|(x, y)| x.0 == y.1 && x.1 == y.0)
    );
    assert!(set.pair(p.a, p.a).is_none());
    let i = 2usize;
    let loo = set.without(i);
    assert_eq!(loo.photos.len(), set.photos.len() - 1);
    assert_eq!(
        loo.photos[i].name,
        set.photos[i + 1].name,
        "photo j > i becomes j − 1"
    );
    assert_eq!(loo.photos[i - 1].name, set.photos[i - 1].name);
    let kept = set
        .pairs
        .iter()
        .filter(|q| q.a != i as u32 && q.b != i as u32)
        .count();
    assert_eq!(loo.pairs.len(), kept);
    for q in &set.pairs {
        if q.a as usize == i || q.b as usize == i {
            continue;
        }
        let s = |j: u32| if j as usize > i { j - 1 } else { j };
        assert_eq!(loo.pair(s(q.a), s(q.b)).unwrap().matches, q.matches);
    }
    assert_eq!(set.without(99), *set);
}

#[test]
fn big_sets_match_retrieval_neighbours_only_with_the_same_matches() {
    let f = fixture();
    let opts = SupportOptions {
        all_pairs_up_to: 3,
        max_pair_candidates: 2,
        vocabulary: VocabularyOptions {
            depth: 3,
            min_split: 4,
            ..Default::default()
        },
        ..options()
    };
    let again = match_support(f.set.photos.clone(), None, &opts, &|_, _, _| {});
    assert!(!again.pairs.is_empty());
    // Each photo asked for 2 neighbours: at most 12 × 2 pairs of the 66.
    assert!(again.pairs.len() <= 24);
    for p in &again.pairs {
        assert_eq!(
            f.set.pair(p.a, p.b).unwrap().matches,
            p.matches,
            "{} {}",
            p.a,
            p.b
        );
    }
    // The best-matched pair of the full set is among the neighbours' pairs.
    let best = f.set.pairs.iter().max_by_key(|p| p.matches.len()).unwrap();
    assert!(again.pair(best.a, best.b).is_some());
}

#[test]
fn a_validated_query_is_added_with_its_pairs_and_a_resized_camera() {
    let f = fixture();
    let mut set = f.set.clone();
    let q = &f.site.queries[0];
    // The camera as calibrated on a twice larger original: scaled to the image.
    let big = q.camera.scaled(2.0);
    let image = grey(q);
    let i = add_support_photo(
        &mut set,
        ("queries/0.png".into(), big, image),
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11],
        &f.caster,
        &options(),
    );
    assert_eq!(i, 12);
    let added = &set.photos[i];
    assert!((added.camera.intrinsics.fx - q.camera.intrinsics.fx).abs() < 1e-9);
    assert_eq!(added.camera.intrinsics.width, q.camera.intrinsics.width);
    // Downscaled (its camera is of a larger image): the up-sampled octave.
    assert!(added.features.keypoints.iter().any(|k| k.octave == -1));
    assert!(
        !set.neighbours(i as u32).is_empty(),
        "the query overlaps some support photo"
    );
    assert!(set.pairs.windows(2).all(|w| (w[0].a, w[0].b) < (w[1].a, w[1].b)));
    // Old pairs untouched.
    for p in &f.set.pairs {
        assert_eq!(set.pair(p.a, p.b).unwrap().matches, p.matches);
    }
}

#[test]
fn only_downscaled_photos_get_the_up_sampled_octave() {
    let f = fixture();
    // The fixture's photos are at their cameras' size: native octaves only.
    for p in &f.set.photos {
        assert!(p.features.keypoints.iter().all(|k| k.octave >= 0), "{}", p.name);
    }
    let camera = f.site.support[0].camera;
    let width = camera.intrinsics.width as usize;
    let o = options();
    assert!(!o.sift_for(&camera, width).upsample_first_octave);
    assert!(o.sift_for(&camera, width / 2).upsample_first_octave);
    let off = SupportOptions {
        upsample_downscaled: false,
        ..options()
    };
    assert!(!off.sift_for(&camera, width / 2).upsample_first_octave);
    // An explicit request in `sift` holds whatever the size.
    let on = SupportOptions {
        sift: SiftOptions {
            upsample_first_octave: true,
            ..SiftOptions::default()
        },
        upsample_downscaled: false,
        ..options()
    };
    assert!(on.sift_for(&camera, width).upsample_first_octave);
}

#[test]
fn a_loader_error_stops_the_work() {
    let f = fixture();
    let load = |i: usize| -> Result<SupportInput, String> {
        if i == 1 {
            Err(format!("photo {i} unreadable"))
        } else {
            let p = &f.site.support[i];
            Ok((p.name.clone(), p.camera, grey(p)))
        }
    };
    let r = prepare_support(3, &load, &f.caster, &options(), &|_, _, _| {});
    assert_eq!(r.unwrap_err(), "photo 1 unreadable");
}

/// Two generated sites in one index (one vocabulary trained on both, as a
/// deployment with several locations builds it): a query photo of the first
/// retrieves photos of the first and none of the second, and the matches the
/// selection hands back are the full matches.
#[test]
fn a_rendered_query_retrieves_its_own_site_only_with_its_matches() {
    use crate::engine::features::match_descriptors;
    use crate::engine::retrieval::{MatchRerankOptions, SelectionOptions};
    let f = fixture();
    let mut synth = SynthOptions {
        support: 8,
        queries: 0,
        negatives: 0,
        ..SynthOptions::tiny()
    };
    synth.site.triangles = 60_000;
    synth.views.width = 480;
    synth.views.height = 360;
    let other = generate(&synth, &mut ChaCha8Rng::seed_from_u64(12));
    let other_caster = RayCaster::new(&other.scene.mesh, &Default::default());
    let load = |i: usize| -> Result<SupportInput, ()> {
        let p = &other.support[i];
        Ok((p.name.clone(), p.camera, grey(p)))
    };
    let other_set = prepare_support(8, &load, &other_caster, &options(), &|_, _, _| {}).unwrap();
    let both: Vec<SupportPhoto> = f.set.photos.iter().chain(&other_set.photos).cloned().collect();
    let vocabulary = train_vocabulary(
        &both,
        &VocabularyOptions {
            depth: 4,
            min_split: 4,
            ..Default::default()
        },
        3,
    )
    .unwrap();
    let mut index = RetrievalIndex::new(Arc::new(vocabulary), InvertedFileOptions::default());
    let (a, b) = (index.location("first"), index.location("second"));
    let ids_a = add_to_index(&mut index, a, &f.set.photos).unwrap();
    let ids_b = add_to_index(&mut index, b, &other_set.photos).unwrap();
    let descriptors = |p: PhotoId| -> Option<&[[u8; 128]]> {
        if let Some(i) = ids_a.iter().position(|&x| x == p) {
            return Some(&f.set.photos[i].features.descriptors);
        }
        let i = ids_b.iter().position(|&x| x == p)?;
        Some(&other_set.photos[i].features.descriptors)
    };
    let opts = SelectionOptions {
        k: 6,
        // Chance matches between the two sites' look-alike textures reach ~25.
        // The synthetic queries overlap one support photo strongly.
        min_score: 40.0,
        min_photos: 1,
        ..Default::default()
    };
    for q in &f.site.queries {
        let query = extract_sift_with(&mut SiftScratch::new(), &grey(q), &options().sift);
        let sel = index.select_matched(
            &query.descriptors,
            &[],
            &opts,
            &MatchRerankOptions::default(),
            &descriptors,
        );
        let chosen = sel
            .selected()
            .unwrap_or_else(|| panic!("query {}: {:?}", q.name, sel));
        assert_eq!(chosen.location_name, "first");
        assert!(
            sel.neighbours
                .iter()
                .filter(|c| c.score >= opts.min_score)
                .all(|c| c.location == a),
            "{:?}",
            sel.neighbours
        );
        assert_eq!(sel.matches.len(), chosen.photos.len());
        for ((p, m), c) in sel.matches.iter().zip(&chosen.photos) {
            assert_eq!(*p, c.photo);
            let full = match_descriptors(&query.descriptors, descriptors(*p).unwrap(), &options().matching);
            assert_eq!(*m, full);
        }
        // Re-ranking on everything reuses its matches: the same answer.
        let all = MatchRerankOptions {
            query_features: 0,
            support_features: 0,
            ..Default::default()
        };
        let sel_all = index.select_matched(&query.descriptors, &[], &opts, &all, &descriptors);
        assert_eq!(sel_all.selected().unwrap().location_name, "first");
        for (p, m) in &sel_all.matches {
            let full = match_descriptors(&query.descriptors, descriptors(*p).unwrap(), &options().matching);
            assert_eq!(*m, full);
        }
    }
    // A photo of the second site (the support photo of its best-matched
    // pair, excluded from the index) goes there.
    let j = other_set.pairs.iter().max_by_key(|p| p.matches.len()).unwrap().a as usize;
    let sel = index.select_matched(
        &other_set.photos[j].features.descriptors,
        &[ids_b[j]],
        &opts,
        &MatchRerankOptions::default(),
        &descriptors,
    );
    assert_eq!(
        sel.selected().unwrap_or_else(|| panic!("{sel:?}")).location_name,
        "second"
    );
}
