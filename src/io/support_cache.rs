//! A location's derived data, cached beside it in `DIR/.gail-cache/`:
//! `support.bin` (the [`SupportSet`]: features, lifted points, support–support
//! matches) and `retrieval.bin` (the location's [`RetrievalIndex`] with its
//! vocabulary, by [`crate::io::retrieval_cache`]).
//!
//! `support.bin` layout (little endian): magic `GAILSUPP`, format version
//! (u32), the inputs' fingerprint (u64), the length of the body (u64), the
//! body, an FNV-1a 64 checksum of everything before it. Body: photo count,
//! per photo its name, camera (intrinsics, distortion, rotation wxyz,
//! translation), keypoints (x, y, scale, orientation, response as f32,
//! octave as i32), descriptors (128 bytes each), lifted points (a flag byte,
//! then x y z as f64 when lifted); pair count, per pair `a`, `b`, and the
//! matches as u32 pairs. Every count is checked against the bytes left before
//! anything is allocated, so a damaged file is an error, never a panic or a
//! huge allocation; a short file says how many bytes are missing.
//!
//! Staleness: the fingerprint ([`support_fingerprint`]) hashes the format
//! version, the crate version, `location.json`'s bytes (photo list and
//! cameras), the size and modification time of the mesh and of every support
//! photo, and the options. [`load_or_build_support`] rebuilds when it
//! differs; the index has its own key (the support key plus the vocabulary
//! options), so changing only those re-trains the vocabulary without
//! extracting features again.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use nalgebra::{Point3, Quaternion, UnitQuaternion, Vector3};

use crate::engine::features::{Features, Keypoint};
use crate::engine::geometry::{Camera, Distortion, Intrinsics, Rigid3};
use crate::engine::mesh::RayCaster;
use crate::engine::retrieval::{PhotoId, RetrievalIndex, VocabularyOptions};
use crate::engine::support::{
    Progress, SupportInput, SupportOptions, SupportPair, SupportPhoto, SupportSet, extract_support,
    match_support, support_index, train_vocabulary,
};
use crate::io::error::{IoError, Result};
use crate::io::image::{PhotoOptions, load_photo};
use crate::io::location::{Location, LocationFile, META_FILE, PhotoEntry, mesh_path, write_location_file};
use crate::io::retrieval_cache::{
    CACHE_DIR, Reader, Writer, atomic_write, cache_key, index_path, read_all, read_index, write_index,
};

/// Bump when the layout (or what the features mean) changes.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"GAILSUPP";
pub const SUPPORT_FILE: &str = "support.bin";

/// `LOCATION_DIR/.gail-cache/support.bin`.
pub fn support_path(location_dir: &Path) -> PathBuf {
    location_dir.join(CACHE_DIR).join(SUPPORT_FILE)
}

/// Everything that decides a location's derived data.
#[derive(Clone, Debug, PartialEq)]
pub struct IndexOptions {
    /// How support photos are decoded (working resolution: max side 1600). Default.
    pub photo: PhotoOptions,
    /// Features, lifting, pairs. Default.
    pub support: SupportOptions,
    /// The location's retrieval vocabulary. Default: branching 10, depth 6,
    /// trained on at most 1,000,000 descriptors (every photo the same share).
    pub vocabulary: VocabularyOptions,
    /// Seed of the vocabulary training. Default 1.
    pub seed: u64,
}

impl Default for IndexOptions {
    fn default() -> Self {
        Self {
            photo: PhotoOptions::default(),
            support: SupportOptions::default(),
            vocabulary: VocabularyOptions::default(),
            seed: 1,
        }
    }
}

fn file_stamp(path: &Path) -> Result<Vec<u8>> {
    let meta = std::fs::metadata(path).map_err(|e| IoError::file(path, e))?;
    let mtime = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .unwrap_or(Duration::ZERO);
    let mut v = meta.len().to_le_bytes().to_vec();
    v.extend_from_slice(&mtime.as_nanos().to_le_bytes());
    Ok(v)
}

/// The fingerprint of a location's inputs to `support.bin` (see the module docs).
pub fn support_fingerprint(location: &Location, options: &IndexOptions) -> Result<u64> {
    fingerprint_of(&location.dir, &location.meta, options)
}

/// [`support_fingerprint`] of the location in `dir` described by `meta`
/// (its `location.json` as written there), without its mesh in memory.
pub fn fingerprint_of(dir: &Path, meta: &LocationFile, options: &IndexOptions) -> Result<u64> {
    let meta_bytes = read_all(&dir.join(META_FILE))?;
    let mut parts: Vec<Vec<u8>> = vec![
        format!("gail-support v{FORMAT_VERSION} {}", env!("CARGO_PKG_VERSION")).into_bytes(),
        meta_bytes,
        file_stamp(&mesh_path(dir, meta))?,
        format!("{:?} {:?}", options.photo, options.support).into_bytes(),
    ];
    for p in &meta.photos {
        parts.push(file_stamp(&dir.join(&p.image))?);
    }
    Ok(cache_key(parts.iter().map(Vec::as_slice)))
}

/// The index key: the support fingerprint and the vocabulary's options.
pub fn index_fingerprint(support_key: u64, options: &IndexOptions) -> u64 {
    cache_key([
        support_key.to_le_bytes().as_slice(),
        format!("{:?} seed {}", options.vocabulary, options.seed).as_bytes(),
    ])
}

fn write_camera(w: &mut Writer, c: &Camera) {
    let k = &c.intrinsics;
    w.u32(k.width);
    w.u32(k.height);
    for v in [
        k.fx,
        k.fy,
        k.cx,
        k.cy,
        k.distortion.k1,
        k.distortion.k2,
        k.distortion.p1,
        k.distortion.p2,
    ] {
        w.f64(v);
    }
    let q = c.cam_from_world.rotation.quaternion();
    for v in [q.w, q.i, q.j, q.k] {
        w.f64(v);
    }
    for v in c.cam_from_world.translation.iter() {
        w.f64(*v);
    }
}

fn read_camera(r: &mut Reader) -> Result<Camera> {
    let width = r.u32()?;
    let height = r.u32()?;
    let mut v = [0f64; 15];
    for x in &mut v {
        *x = r.f64()?;
    }
    if v.iter().any(|x| !x.is_finite()) || v[0] <= 0.0 || v[1] <= 0.0 {
        return Err(r.err("a camera has non-finite or non-positive parameters"));
    }
    let q = Quaternion::new(v[8], v[9], v[10], v[11]);
    if (q.norm() - 1.0).abs() > 1e-6 {
        return Err(r.err("a camera rotation is not a unit quaternion"));
    }
    let intrinsics = Intrinsics {
        width,
        height,
        fx: v[0],
        fy: v[1],
        cx: v[2],
        cy: v[3],
        distortion: Distortion {
            k1: v[4],
            k2: v[5],
            p1: v[6],
            p2: v[7],
        },
    };
    let pose = Rigid3::new(
        UnitQuaternion::new_unchecked(q),
        Vector3::new(v[12], v[13], v[14]),
    );
    Ok(Camera::new(intrinsics, pose))
}

const KEYPOINT_BYTES: usize = 24;
/// Smallest bytes per keypoint on disk: keypoint, descriptor, a miss flag.
const FEATURE_MIN_BYTES: usize = KEYPOINT_BYTES + 128 + 1;

/// The bytes of `support.bin` for `set` under `key`.
pub fn encode_support(set: &SupportSet, key: u64) -> Vec<u8> {
    let mut body = Writer(Vec::with_capacity(set.memory_bytes() + 1024));
    body.u32(set.photos.len() as u32);
    for p in &set.photos {
        body.str(&p.name);
        write_camera(&mut body, &p.camera);
        body.u32(p.features.len() as u32);
        for k in &p.features.keypoints {
            for v in [k.x, k.y, k.scale, k.orientation, k.response] {
                body.f32(v);
            }
            body.u32(k.octave as u32);
        }
        for d in &p.features.descriptors {
            body.bytes(d);
        }
        for x in &p.points_in_world {
            match x {
                Some(x) => {
                    body.u8(1);
                    body.f64(x.x);
                    body.f64(x.y);
                    body.f64(x.z);
                }
                None => body.u8(0),
            }
        }
    }
    body.u32(set.pairs.len() as u32);
    for pair in &set.pairs {
        body.u32(pair.a);
        body.u32(pair.b);
        body.u32(pair.matches.len() as u32);
        for &(i, j) in &pair.matches {
            body.u32(i);
            body.u32(j);
        }
    }
    let body = body.0;
    let mut w = Writer(Vec::with_capacity(body.len() + 40));
    w.bytes(MAGIC);
    w.u32(FORMAT_VERSION);
    w.u64(key);
    w.u64(body.len() as u64);
    w.bytes(&body);
    w.finish()
}

/// Parse the bytes of `support.bin` (`path` names it in errors): the set and its key.
pub fn decode_support(path: &Path, data: &[u8]) -> Result<(SupportSet, u64)> {
    const HEADER: usize = 8 + 4 + 8 + 8;
    if data.len() < 8 || &data[..8] != MAGIC {
        return Err(IoError::malformed(path, "byte 0", "not a GAILSUPP support cache"));
    }
    if data.len() < HEADER {
        return Err(IoError::malformed(
            path,
            format!("byte {}", data.len()),
            format!("truncated: {} bytes, the header alone has {HEADER}", data.len()),
        ));
    }
    let mut r = Reader { data, pos: 8, path };
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(IoError::unsupported(
            path,
            format!("support cache format version {version} (this build reads {FORMAT_VERSION})"),
        ));
    }
    let key = r.u64()?;
    let body_len = r.u64()?;
    let expected = (HEADER as u64).saturating_add(body_len).saturating_add(8);
    if (data.len() as u64) != expected {
        let what = if (data.len() as u64) < expected {
            "truncated"
        } else {
            "too long"
        };
        return Err(IoError::malformed(
            path,
            format!("byte {}", data.len()),
            format!("{what}: {} bytes, the header announces {expected}", data.len()),
        ));
    }
    let body_end = data.len() - 8;
    let mut h = crate::engine::retrieval::vocabulary::Fnv64::new();
    h.write(&data[..body_end]);
    let stored = u64::from_le_bytes(data[body_end..].try_into().expect("8 bytes"));
    if h.finish() != stored {
        return Err(IoError::malformed(
            path,
            "end",
            "checksum mismatch: the file is damaged",
        ));
    }
    let mut r = Reader {
        data: &data[..body_end],
        pos: HEADER,
        path,
    };
    let n_photos = r.count(4 + 8 + 15 * 8 + 4)?;
    let mut photos = Vec::with_capacity(n_photos);
    for _ in 0..n_photos {
        let name = r.str()?;
        let camera = read_camera(&mut r)?;
        let n = r.count(FEATURE_MIN_BYTES)?;
        let mut keypoints = Vec::with_capacity(n);
        for _ in 0..n {
            let b = r.take(KEYPOINT_BYTES)?;
            let f = |i: usize| f32::from_le_bytes(b[4 * i..4 * i + 4].try_into().expect("4 bytes"));
            keypoints.push(Keypoint {
                x: f(0),
                y: f(1),
                scale: f(2),
                orientation: f(3),
                response: f(4),
                octave: i32::from_le_bytes(b[20..24].try_into().expect("4 bytes")),
            });
        }
        let descriptors: Vec<[u8; 128]> = r
            .take(n * 128)?
            .chunks_exact(128)
            .map(|c| c.try_into().expect("128 bytes"))
            .collect();
        let mut points_in_world = Vec::with_capacity(n);
        for _ in 0..n {
            points_in_world.push(match r.u8()? {
                0 => None,
                1 => {
                    let p = Point3::new(r.f64()?, r.f64()?, r.f64()?);
                    if !p.coords.iter().all(|v| v.is_finite()) {
                        return Err(r.err("a lifted point is not finite"));
                    }
                    Some(p)
                }
                t => return Err(r.err(format!("bad lifted-point flag {t}"))),
            });
        }
        photos.push(SupportPhoto {
            name,
            camera,
            features: Features {
                keypoints,
                descriptors,
            },
            points_in_world,
        });
    }
    let n_pairs = r.count(12)?;
    let mut pairs: Vec<SupportPair> = Vec::with_capacity(n_pairs);
    for _ in 0..n_pairs {
        let (a, b) = (r.u32()?, r.u32()?);
        if a >= b || b as usize >= photos.len() {
            return Err(r.err(format!("pair ({a}, {b}) is not a < b < {}", photos.len())));
        }
        if pairs.last().is_some_and(|p| (p.a, p.b) >= (a, b)) {
            return Err(r.err("pairs are not sorted"));
        }
        let m = r.count(8)?;
        let (na, nb) = (
            photos[a as usize].features.len(),
            photos[b as usize].features.len(),
        );
        let mut matches = Vec::with_capacity(m);
        for _ in 0..m {
            let (i, j) = (r.u32()?, r.u32()?);
            if i as usize >= na || j as usize >= nb {
                return Err(r.err(format!("pair ({a}, {b}): match ({i}, {j}) out of range")));
            }
            matches.push((i, j));
        }
        pairs.push(SupportPair { a, b, matches });
    }
    if r.pos != r.data.len() {
        return Err(r.err("trailing bytes"));
    }
    Ok((SupportSet { photos, pairs }, key))
}

/// Write `support.bin` (to a temporary sibling, renamed into place).
pub fn write_support(path: &Path, set: &SupportSet, key: u64) -> Result<()> {
    atomic_write(path, &encode_support(set, key))
}

/// Read `support.bin`, with its key.
pub fn read_support(path: &Path) -> Result<(SupportSet, u64)> {
    let data = read_all(path)?;
    decode_support(path, &data)
}

/// What [`load_or_build_support`] did, with timings.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuildReport {
    /// Read from the cache (both files fresh).
    pub loaded: bool,
    /// Features extracted (the support cache was missing or stale).
    pub extracted: bool,
    /// Vocabulary trained and index built (the index was missing or stale).
    pub indexed: bool,
    /// Why a cache file was not used (missing, stale, unreadable), if so.
    pub stale_reasons: Vec<String>,
    pub photos: usize,
    pub features: usize,
    pub lifted: usize,
    pub pairs: usize,
    pub vocabulary_words: usize,
    pub load: Duration,
    pub features_time: Duration,
    pub vocabulary_time: Duration,
    pub pairs_time: Duration,
    pub write_time: Duration,
    pub total: Duration,
}

/// Why a cached file cannot be used, or `None` when it is fresh.
fn staleness<T>(path: &Path, read: Result<(T, u64)>, key: u64) -> (Option<T>, Option<String>) {
    match read {
        Ok((v, k)) if k == key => (Some(v), None),
        Ok(_) => (None, Some(format!("{}: built from other inputs", path.display()))),
        Err(IoError::File { error, .. }) if error.kind() == std::io::ErrorKind::NotFound => {
            (None, Some(format!("{}: missing", path.display())))
        }
        Err(e) => (None, Some(format!("{e}"))),
    }
}

/// A location's support set and retrieval index, from `DIR/.gail-cache/` when
/// both files are fresh, otherwise (re)built and written there.
///
/// - `dir`: the location folder (usually `location.dir`); the cache goes in
///   `dir/.gail-cache/`.
/// - `caster`: the location's mesh, for lifting features.
/// - `force`: rebuild everything whatever the cache holds.
/// - `progress`: `(stage, done, total)` while building.
///
/// In the index, the location's photo `i` is `PhotoId(i)` and is named like
/// `set.photos[i]`. A cache file that is damaged, of another format version
/// or built from other inputs is rebuilt (the reason is in the report);
/// errors are for unreadable photos, an unwritable cache, or I/O failures.
pub fn load_or_build_support(
    dir: &Path,
    location: &Location,
    caster: &RayCaster,
    options: &IndexOptions,
    force: bool,
    progress: Progress,
) -> Result<(SupportSet, RetrievalIndex, BuildReport)> {
    let start = Instant::now();
    let mut report = BuildReport::default();
    let key = support_fingerprint(location, options)?;
    let ikey = index_fingerprint(key, options);
    let (spath, ipath) = (support_path(dir), index_path(dir));
    let (mut set, mut index) = (None::<SupportSet>, None::<RetrievalIndex>);
    if force {
        report.stale_reasons.push("rebuild forced".into());
    } else {
        let (s, why) = staleness(&spath, read_support(&spath), key);
        set = s;
        report.stale_reasons.extend(why);
        let (i, why) = staleness(&ipath, read_index(&ipath), ikey);
        index = i.filter(|i| set.as_ref().is_some_and(|s| index_matches(i, s)));
        report.stale_reasons.extend(why);
    }
    report.load = start.elapsed();
    match (set, index) {
        (Some(set), Some(index)) => {
            report.loaded = true;
            fill_counts(&mut report, &set, &index);
            report.total = start.elapsed();
            return Ok((set, index, report));
        }
        (Some(set), None) => {
            // Only the index is stale: re-train it on the cached features.
            let t = Instant::now();
            let index = build_index(location, &set.photos, options)?;
            report.indexed = true;
            report.vocabulary_time = t.elapsed();
            let t = Instant::now();
            write_index(&ipath, &index, ikey)?;
            report.write_time = t.elapsed();
            fill_counts(&mut report, &set, &index);
            report.total = start.elapsed();
            return Ok((set, index, report));
        }
        _ => {}
    }
    let t = Instant::now();
    let cameras = location.cameras();
    let load = |i: usize| -> Result<SupportInput> {
        let path = location.photo_path(i);
        let photo = load_photo(&path, &options.photo)?;
        Ok((location.meta.photos[i].image.clone(), cameras[i], photo.image))
    };
    let photos = extract_support(cameras.len(), &load, caster, &options.support, progress)?;
    report.extracted = true;
    report.features_time = t.elapsed();
    let t = Instant::now();
    let index = build_index(location, &photos, options)?;
    report.indexed = true;
    report.vocabulary_time = t.elapsed();
    let t = Instant::now();
    let ids: Vec<PhotoId> = (0..photos.len() as u32).map(PhotoId).collect();
    let set = match_support(photos, Some((&index, &ids)), &options.support, progress);
    report.pairs_time = t.elapsed();
    let t = Instant::now();
    write_support(&spath, &set, key)?;
    write_index(&ipath, &index, ikey)?;
    report.write_time = t.elapsed();
    fill_counts(&mut report, &set, &index);
    report.total = start.elapsed();
    Ok((set, index, report))
}

/// Grow a location with a validated query (the paper's suggestion) without a
/// rebuild: the photo file is copied to `DIR/images/validated/NAME`, its
/// camera (of the original image) appended to `location.json`, its
/// `features` (extracted by the pipeline at the working size `size`) added
/// to `set` with pairs to `neighbours` (photo indices, e.g. those it was
/// localized against) and to `index` (quantised with its vocabulary), and
/// both cache files rewritten under the new fingerprint. Returns the photo's
/// index in `set` (and `PhotoId` in `index` when the index is the
/// location's own, fresh from [`load_or_build_support`]).
///
/// The service does the same in steps ([`validated_photo_name`],
/// [`append_validated_photo`], then [`write_caches`]) so that the support
/// set it serves from is changed only in a short swap.
#[allow(clippy::too_many_arguments)] // the photo's parts, then the location's state
pub fn add_validated_photo(
    location: &mut Location,
    photo_file: &Path,
    camera: &Camera,
    size: (usize, usize),
    features: Features,
    neighbours: &[usize],
    caster: &RayCaster,
    set: &mut SupportSet,
    index: &mut RetrievalIndex,
    options: &IndexOptions,
) -> Result<usize> {
    let file_name = photo_file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| IoError::invalid(photo_file, "not a file name"))?;
    let bytes = read_all(photo_file)?;
    let name = validated_photo_name(&location.dir, &location.meta, &file_name);
    let descriptors = features.descriptors.clone();
    let i = crate::engine::support::add_support_features(
        set,
        name.clone(),
        camera,
        size,
        features,
        neighbours,
        caster,
        &options.support,
    );
    let loc = index.location(location.name());
    index
        .add_photo(loc, &name, &descriptors)
        .map_err(|e| IoError::invalid(location.dir.join(&name), format!("cannot index the photo: {e}")))?;
    append_validated_photo(&location.dir, &mut location.meta, &name, &bytes, camera)?;
    write_caches(&location.dir, &location.meta, set, index, options)?;
    Ok(i)
}

/// The folder of validated photos inside a location.
pub const VALIDATED_DIR: &str = "images/validated";

/// A free name for a validated photo called `file_name`:
/// `images/validated/FILE_NAME`, else `images/validated/N-FILE_NAME` with the
/// smallest N ≥ 1 that neither `meta` nor the folder `dir` uses.
pub fn validated_photo_name(dir: &Path, meta: &LocationFile, file_name: &str) -> String {
    let mut name = format!("{VALIDATED_DIR}/{file_name}");
    let mut n = 1;
    while meta.photos.iter().any(|p| p.image == name) || dir.join(&name).exists() {
        name = format!("{VALIDATED_DIR}/{n}-{file_name}");
        n += 1;
    }
    name
}

/// Store a validated photo in the location folder `dir`: its bytes written
/// to `dir/name` (a free name, e.g. from [`validated_photo_name`]), its
/// `camera` (of the original image) appended to `meta`, and `location.json`
/// rewritten. On failure nothing is left behind: the file is removed and
/// `meta` is as it was. The caches are then stale until [`write_caches`].
pub fn append_validated_photo(
    dir: &Path,
    meta: &mut LocationFile,
    name: &str,
    bytes: &[u8],
    camera: &Camera,
) -> Result<()> {
    let target = dir.join(name);
    if meta.photos.iter().any(|p| p.image == name) || target.exists() {
        return Err(IoError::invalid(&target, "a photo of that name exists already"));
    }
    if let Some(parent) = target.parent() {
        std::fs::create_dir_all(parent).map_err(|e| IoError::file(parent, e))?;
    }
    atomic_write(&target, bytes)?;
    meta.photos.push(PhotoEntry {
        image: name.to_string(),
        camera: camera.into(),
    });
    if let Err(e) = write_location_file(dir, meta) {
        meta.photos.pop();
        let _ = std::fs::remove_file(&target);
        return Err(e);
    }
    Ok(())
}

/// Rewrite a location's `support.bin` and `retrieval.bin` for `set` and its
/// own `index` (photo `i` = `PhotoId(i)`), under the fingerprint of the
/// location as `meta` and the files in `dir` now describe it: the next load
/// reads them instead of rebuilding.
pub fn write_caches(
    dir: &Path,
    meta: &LocationFile,
    set: &SupportSet,
    index: &RetrievalIndex,
    options: &IndexOptions,
) -> Result<()> {
    if !index_matches(index, set) || set.photos.len() != meta.photos.len() {
        return Err(IoError::invalid(
            dir.join(META_FILE),
            "the support set, its index and location.json disagree: caches not written",
        ));
    }
    let key = fingerprint_of(dir, meta, options)?;
    write_support(&support_path(dir), set, key)?;
    write_index(&index_path(dir), index, index_fingerprint(key, options))
}

/// The cached index names the set's photos in order (`PhotoId(i)` ↔ photo `i`).
fn index_matches(index: &RetrievalIndex, set: &SupportSet) -> bool {
    index.num_photos() == set.photos.len()
        && set.photos.iter().enumerate().all(|(i, p)| {
            index
                .photo(PhotoId(i as u32))
                .is_some_and(|info| info.name == p.name)
        })
}

fn build_index(
    location: &Location,
    photos: &[SupportPhoto],
    options: &IndexOptions,
) -> Result<RetrievalIndex> {
    let meta = location.dir.join(META_FILE);
    let vocabulary = train_vocabulary(photos, &options.vocabulary, options.seed)
        .map_err(|e| IoError::invalid(&meta, format!("cannot build the retrieval index: {e}")))?;
    let mut index = support_index(Arc::new(vocabulary), location.name(), photos)
        .map_err(|e| IoError::invalid(&meta, format!("cannot build the retrieval index: {e}")))?;
    index.shrink_to_fit();
    Ok(index)
}

fn fill_counts(report: &mut BuildReport, set: &SupportSet, index: &RetrievalIndex) {
    report.photos = set.photos.len();
    report.features = set.photos.iter().map(|p| p.features.len()).sum();
    report.lifted = set.photos.iter().map(SupportPhoto::num_lifted).sum();
    report.pairs = set.pairs.len();
    report.vocabulary_words = index.vocabulary().num_words();
}

#[cfg(test)]
mod tests;
