//! The support cache on a generated location written to disk.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::engine::synth::{SynthOptions, generate};
use crate::io::synth::write_synthetic_location;

fn location(root: &Path) -> Location {
    let options = SynthOptions {
        support: 5,
        queries: 1,
        negatives: 0,
        ..SynthOptions::tiny()
    };
    let site = generate(&options, &mut ChaCha8Rng::seed_from_u64(5));
    let dir = write_synthetic_location(&site, "tiny", &root.join("site"), false).unwrap();
    Location::open(&dir).unwrap()
}

fn options() -> IndexOptions {
    IndexOptions {
        vocabulary: VocabularyOptions {
            depth: 3,
            min_split: 4,
            ..Default::default()
        },
        support: SupportOptions {
            min_pair_matches: 5,
            ..Default::default()
        },
        ..Default::default()
    }
}

fn quiet(_: crate::engine::support::SupportStage, _: usize, _: usize) {}

#[test]
fn built_once_then_loaded_and_rebuilt_when_stale() {
    let root = tempfile::tempdir().unwrap();
    let loc = location(root.path());
    let caster = RayCaster::new(&loc.mesh, &Default::default());
    let opts = options();
    let (set, index, report) = load_or_build_support(&loc.dir, &loc, &caster, &opts, false, &quiet).unwrap();
    assert!(report.extracted && report.indexed && !report.loaded, "{report:?}");
    assert_eq!(set.photos.len(), 5);
    assert!(report.features > 100 && report.lifted > 0, "{report:?}");
    assert!(support_path(&loc.dir).is_file() && index_path(&loc.dir).is_file());
    for (i, p) in set.photos.iter().enumerate() {
        assert_eq!(index.photo(PhotoId(i as u32)).unwrap().name, p.name);
    }

    // Fresh: read back, identical.
    let (again, index2, report) =
        load_or_build_support(&loc.dir, &loc, &caster, &opts, false, &quiet).unwrap();
    assert!(report.loaded && !report.extracted, "{report:?}");
    assert_eq!(again, set);
    let q = &set.photos[2].features.descriptors;
    assert_eq!(index2.query(q, 5, &[]), index.query(q, 5, &[]));

    // Other vocabulary options: the index only is rebuilt.
    let mut other = opts.clone();
    other.vocabulary.depth = 2;
    let (again, _, report) = load_or_build_support(&loc.dir, &loc, &caster, &other, false, &quiet).unwrap();
    assert!(report.indexed && !report.extracted, "{report:?}");
    assert_eq!(again, set);

    // A photo rewritten (new mtime): stale, everything rebuilt.
    let photo = loc.photo_path(1);
    let bytes = std::fs::read(&photo).unwrap();
    std::thread::sleep(Duration::from_millis(20));
    std::fs::write(&photo, &bytes).unwrap();
    let (rebuilt, _, report) = load_or_build_support(&loc.dir, &loc, &caster, &opts, false, &quiet).unwrap();
    assert!(report.extracted, "{report:?}");
    assert!(
        report.stale_reasons.iter().any(|r| r.contains("other inputs")),
        "{report:?}"
    );
    assert_eq!(rebuilt, set, "same pixels, same data");

    // Forced.
    let (_, _, report) = load_or_build_support(&loc.dir, &loc, &caster, &opts, true, &quiet).unwrap();
    assert!(report.extracted && report.stale_reasons == ["rebuild forced"]);
}

#[test]
fn round_trip_and_clear_errors_on_truncated_or_damaged_files() {
    let root = tempfile::tempdir().unwrap();
    let loc = location(root.path());
    let caster = RayCaster::new(&loc.mesh, &Default::default());
    let (set, _, _) = load_or_build_support(&loc.dir, &loc, &caster, &options(), false, &quiet).unwrap();
    let path = support_path(&loc.dir);
    let (back, key) = read_support(&path).unwrap();
    assert_eq!(back, set);
    let bytes = encode_support(&set, key);
    assert_eq!(bytes, std::fs::read(&path).unwrap());

    // Truncated anywhere: an error that says so, never a panic.
    for cut in [0, 5, 20, 40, bytes.len() / 3, bytes.len() - 9, bytes.len() - 1] {
        let e = decode_support(&path, &bytes[..cut]).unwrap_err().to_string();
        assert!(
            e.contains("truncated") || e.contains("not a GAILSUPP"),
            "cut at {cut}: {e}"
        );
    }
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = read_support(&path).unwrap_err().to_string();
    assert!(e.contains("truncated") && e.contains("support.bin"), "{e}");
    // … and load_or_build_support rebuilds it, saying why.
    let (again, _, report) =
        load_or_build_support(&loc.dir, &loc, &caster, &options(), false, &quiet).unwrap();
    assert!(report.extracted, "{report:?}");
    assert!(
        report.stale_reasons.iter().any(|r| r.contains("truncated")),
        "{report:?}"
    );
    assert_eq!(again, set);

    // A flipped byte: the checksum.
    let mut damaged = bytes.clone();
    let mid = damaged.len() / 2;
    damaged[mid] ^= 0x40;
    let e = decode_support(&path, &damaged).unwrap_err().to_string();
    assert!(e.contains("checksum"), "{e}");
    // A consistent file with a bad count (checksum recomputed): an error, not an allocation.
    let mut forged = bytes[..bytes.len() - 8].to_vec();
    forged[28..32].copy_from_slice(&u32::MAX.to_le_bytes()); // photo count
    let mut h = crate::engine::retrieval::vocabulary::Fnv64::new();
    h.write(&forged);
    forged.extend_from_slice(&h.finish().to_le_bytes());
    let e = decode_support(&path, &forged).unwrap_err().to_string();
    assert!(e.contains("exceeds the file"), "{e}");
    // Another format version.
    let mut v2 = bytes.clone();
    v2[8] = 2;
    let e = decode_support(&path, &v2).unwrap_err().to_string();
    assert!(e.contains("version 2"), "{e}");
}

#[test]
fn a_validated_photo_grows_the_location_and_its_cache_stays_fresh() {
    use crate::engine::features::{SiftScratch, extract_sift_with};
    let root = tempfile::tempdir().unwrap();
    let mut loc = location(root.path());
    let caster = RayCaster::new(&loc.mesh, &Default::default());
    let opts = options();
    let (mut set, mut index, _) =
        load_or_build_support(&loc.dir, &loc, &caster, &opts, false, &quiet).unwrap();
    let query = loc.queries().unwrap().remove(0);
    let (file, camera) = (query.path, query.truth);
    let photo = load_photo(&file, &opts.photo).unwrap();
    let features = extract_sift_with(
        &mut SiftScratch::new(),
        &photo.image,
        &opts.support.sift_for(&camera, photo.image.width()),
    );
    let size = (photo.image.width(), photo.image.height());
    let i = add_validated_photo(
        &mut loc,
        &file,
        &camera,
        size,
        features,
        &[0, 1, 2, 3, 4],
        &caster,
        &mut set,
        &mut index,
        &opts,
    )
    .unwrap();
    assert_eq!(i, 5);
    assert_eq!(index.photo(PhotoId(5)).unwrap().name, set.photos[5].name);
    assert!(loc.dir.join(&set.photos[5].name).is_file());
    // Retrievable: its own descriptors find it first.
    let top = index.query(&set.photos[5].features.descriptors, 1, &[]);
    assert_eq!(top[0].0, PhotoId(5));
    // The location reopened: the cache is fresh and holds the photo.
    let reopened = Location::open(&loc.dir).unwrap();
    assert_eq!(reopened.meta.photos.len(), 6);
    let (back, back_index, report) =
        load_or_build_support(&reopened.dir, &reopened, &caster, &opts, false, &quiet).unwrap();
    assert!(report.loaded, "{report:?}");
    assert_eq!(back, set);
    assert_eq!(back_index.num_photos(), 6);
}

#[test]
fn a_validated_photo_is_stored_whole_or_not_at_all_and_stale_caches_are_not_written() {
    let root = tempfile::tempdir().unwrap();
    let loc = location(root.path());
    let caster = RayCaster::new(&loc.mesh, &Default::default());
    let opts = options();
    let (set, index, _) = load_or_build_support(&loc.dir, &loc, &caster, &opts, false, &quiet).unwrap();
    let query = loc.queries().unwrap().remove(0);
    let (file, camera) = (query.path, query.truth);
    let bytes = std::fs::read(&file).unwrap();
    let mut meta = loc.meta.clone();

    let name = validated_photo_name(&loc.dir, &meta, "q.png");
    assert_eq!(name, "images/validated/q.png");
    append_validated_photo(&loc.dir, &mut meta, &name, &bytes, &camera).unwrap();
    assert_eq!(std::fs::read(loc.dir.join(&name)).unwrap(), bytes);
    let on_disk = crate::io::location::read_location_file(&loc.dir).unwrap();
    assert_eq!(on_disk, meta);
    assert_eq!(on_disk.photos.len(), 6);
    // The name is taken now: the next is numbered, and a second store of it is refused
    // with nothing changed.
    assert_eq!(
        validated_photo_name(&loc.dir, &meta, "q.png"),
        "images/validated/1-q.png"
    );
    assert!(append_validated_photo(&loc.dir, &mut meta, &name, &bytes, &camera).is_err());
    assert_eq!(meta.photos.len(), 6);
    assert_eq!(
        crate::io::location::read_location_file(&loc.dir).unwrap(),
        on_disk
    );

    // The caches of 5 photos do not describe a location of 6: refused, and
    // the files stay as they were (stale, so the next load rebuilds).
    let before = std::fs::read(support_path(&loc.dir)).unwrap();
    assert!(write_caches(&loc.dir, &meta, &set, &index, &opts).is_err());
    assert_eq!(std::fs::read(support_path(&loc.dir)).unwrap(), before);
    let reopened = Location::open(&loc.dir).unwrap();
    let (_, _, report) = load_or_build_support(&loc.dir, &reopened, &caster, &opts, false, &quiet).unwrap();
    assert!(!report.loaded && report.extracted, "{report:?}");
}
