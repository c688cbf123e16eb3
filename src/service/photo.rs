//! Uploaded photos: checking an upload before accepting it, and the
//! content-addressed store under `DATA_DIR/photos/`.
//!
//! The check walks the file's structure (JPEG markers to the end-of-image
//! marker, PNG chunks to IEND) without decoding pixels: it is fast enough for
//! the request path, learns the size from the header, and catches truncated
//! files (which lenient decoders would fill with grey).

use std::io::Write;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::error::ServiceError;

pub use crate::io::image::PhotoFormat;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PhotoInfo {
    pub format: PhotoFormat,
    pub width: u32,
    pub height: u32,
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PhotoError {
    #[error("the body is empty")]
    Empty,
    #[error("not a JPEG, PNG, WebP or HEIF image")]
    NotAnImage,
    #[error("the {0} file is truncated or damaged: {1}")]
    Damaged(&'static str, String),
}

/// Check an upload's structure and read its size.
pub fn probe(bytes: &[u8]) -> Result<PhotoInfo, PhotoError> {
    if bytes.is_empty() {
        return Err(PhotoError::Empty);
    }
    if bytes.starts_with(&[0xFF, 0xD8]) {
        probe_jpeg(bytes).map_err(|m| PhotoError::Damaged("JPEG", m))
    } else if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        probe_png(bytes).map_err(|m| PhotoError::Damaged("PNG", m))
    } else {
        probe_other(bytes)
    }
}

/// WebP and HEIF: the io layer walks their containers (RIFF chunks, ISO base
/// media boxes) and reads the size from the header; no pixel is decoded.
fn probe_other(bytes: &[u8]) -> Result<PhotoInfo, PhotoError> {
    use crate::io::IoError;
    let format = match crate::io::image::detect_format(bytes) {
        Ok(f @ (PhotoFormat::WebP | PhotoFormat::Heic | PhotoFormat::Avif | PhotoFormat::Heif)) => f,
        _ => return Err(PhotoError::NotAnImage),
    };
    let name = if format == PhotoFormat::WebP {
        "WebP"
    } else {
        "HEIF"
    };
    match crate::io::image::probe_dimensions(bytes) {
        Ok((width, height, _)) if width > 0 && height > 0 => Ok(PhotoInfo {
            format,
            width,
            height,
        }),
        Ok(_) => Err(PhotoError::Damaged(name, "zero width or height".into())),
        Err(IoError::CorruptImage { reason }) => Err(PhotoError::Damaged(name, reason)),
        Err(e) => Err(PhotoError::Damaged(name, e.to_string())),
    }
}

fn be16(b: &[u8], i: usize) -> Result<usize, String> {
    b.get(i..i + 2)
        .map(|s| u16::from_be_bytes([s[0], s[1]]) as usize)
        .ok_or_else(|| format!("ends inside a segment at byte {i}"))
}

fn probe_jpeg(b: &[u8]) -> Result<PhotoInfo, String> {
    let mut i = 2;
    let mut size: Option<(u32, u32)> = None;
    let mut seen_scan = false;
    loop {
        if i >= b.len() {
            return Err("no end-of-image marker".into());
        }
        if b[i] != 0xFF {
            return Err(format!("expected a marker at byte {i}"));
        }
        while i < b.len() && b[i] == 0xFF {
            i += 1;
        }
        let Some(&m) = b.get(i) else {
            return Err("no end-of-image marker".into());
        };
        i += 1;
        match m {
            0xD9 => break,
            0x01 | 0xD0..=0xD7 => continue,
            _ => {}
        }
        let len = be16(b, i)?;
        if len < 2 || i + len > b.len() {
            return Err(format!("segment at byte {} runs past the end", i - 2));
        }
        let seg = &b[i + 2..i + len];
        if matches!(m, 0xC0..=0xCF) && !matches!(m, 0xC4 | 0xC8 | 0xCC) {
            if seg.len() < 5 {
                return Err("short frame header".into());
            }
            // The first frame header is the one the decoder reads; it refuses a second.
            if size.is_some() {
                return Err(format!("a second frame header at byte {}", i - 2));
            }
            let h = u16::from_be_bytes([seg[1], seg[2]]) as u32;
            let w = u16::from_be_bytes([seg[3], seg[4]]) as u32;
            size = Some((w, h));
        }
        i += len;
        if m == 0xDA {
            seen_scan = true;
            // Entropy-coded data: runs to the next marker that is not a stuffed
            // byte (FF 00) nor a restart marker.
            loop {
                let Some(off) = b[i..].iter().position(|&x| x == 0xFF) else {
                    return Err("image data ends without an end-of-image marker".into());
                };
                i += off;
                match b.get(i + 1) {
                    None => return Err("image data ends without an end-of-image marker".into()),
                    Some(0x00) | Some(0xD0..=0xD7) | Some(0xFF) => i += 1,
                    Some(_) => break,
                }
            }
        }
    }
    let (w, h) = size.ok_or("no frame header")?;
    if !seen_scan {
        return Err("no image data".into());
    }
    if w == 0 || h == 0 {
        return Err("zero width or height".into());
    }
    Ok(PhotoInfo {
        format: PhotoFormat::Jpeg,
        width: w,
        height: h,
    })
}

fn probe_png(b: &[u8]) -> Result<PhotoInfo, String> {
    let mut i = 8;
    let mut size = None;
    let mut seen_data = false;
    loop {
        let head = b.get(i..i + 8).ok_or("no IEND chunk")?;
        let len = u32::from_be_bytes([head[0], head[1], head[2], head[3]]) as usize;
        let kind = &head[4..8];
        let end = i
            .checked_add(12)
            .and_then(|x| x.checked_add(len))
            .ok_or("chunk too long")?;
        if end > b.len() {
            return Err(format!(
                "chunk {:?} runs past the end",
                String::from_utf8_lossy(kind)
            ));
        }
        let data = &b[i + 8..i + 8 + len];
        if size.is_none() && kind != b"IHDR" {
            return Err("the first chunk is not IHDR".into());
        }
        match kind {
            b"IHDR" => {
                if len != 13 {
                    return Err("bad IHDR".into());
                }
                let w = u32::from_be_bytes([data[0], data[1], data[2], data[3]]);
                let h = u32::from_be_bytes([data[4], data[5], data[6], data[7]]);
                if w == 0 || h == 0 {
                    return Err("zero width or height".into());
                }
                size = Some((w, h));
            }
            b"IDAT" => seen_data = true,
            b"IEND" => break,
            _ => {}
        }
        i = end;
    }
    if !seen_data {
        return Err("no image data".into());
    }
    let (width, height) = size.ok_or("no IHDR")?;
    Ok(PhotoInfo {
        format: PhotoFormat::Png,
        width,
        height,
    })
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

pub fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(bytes.len() * 2);
    for b in bytes {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// Photos by SHA-256 under `root/ab/abcdef…`: one file per distinct content.
#[derive(Clone, Debug)]
pub struct PhotoStore {
    root: PathBuf,
}

impl PhotoStore {
    pub fn open(root: &Path) -> Result<Self, ServiceError> {
        std::fs::create_dir_all(root).map_err(|e| ServiceError::file(root, e))?;
        Ok(Self {
            root: root.to_path_buf(),
        })
    }

    fn path(&self, sha: &str) -> PathBuf {
        self.root.join(&sha[..2]).join(sha)
    }

    /// Store durably (written, synced, renamed into place) and return the hash.
    pub fn put(&self, bytes: &[u8]) -> Result<String, ServiceError> {
        let sha = sha256_hex(bytes);
        let path = self.path(&sha);
        // Fresh again: the cleanup spares photos touched within the hour
        // (`remove_if_untouched_since`), and this one is about to be referenced by a
        // new job. A file the cleanup took away meanwhile is written anew below.
        let touched = std::fs::File::options()
            .append(true)
            .open(&path)
            .and_then(|f| f.set_modified(std::time::SystemTime::now()));
        if touched.is_ok() {
            return Ok(sha);
        }
        let dir = path.parent().expect("has a parent");
        std::fs::create_dir_all(dir).map_err(|e| ServiceError::file(dir, e))?;
        let tmp = dir.join(format!(".{sha}.{}.tmp", rand::random::<u64>()));
        let write = || -> std::io::Result<()> {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()?;
            std::fs::rename(&tmp, &path)?;
            std::fs::File::open(dir)?.sync_all()
        };
        write().map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            ServiceError::file(&path, e)
        })?;
        Ok(sha)
    }

    /// Write, sync and remove a small file in the store: whether photos can be stored
    /// now (a full or read-only disk cannot). `tag` keeps servers sharing the store apart.
    pub fn probe_write(&self, tag: &str) -> Result<(), ServiceError> {
        let path = self.root.join(format!(".write-probe-{tag}"));
        let write = || -> std::io::Result<()> {
            let mut f = std::fs::File::create(&path)?;
            f.write_all(&[0u8; 4096])?;
            f.sync_all()
        };
        let written = write();
        let _ = std::fs::remove_file(&path);
        written.map_err(|e| ServiceError::file(&path, e))
    }

    pub fn get(&self, sha: &str) -> Result<Vec<u8>, ServiceError> {
        let path = self.path(sha);
        std::fs::read(&path).map_err(|e| ServiceError::file(&path, e))
    }

    /// The hashes of the stored photos last written before `cutoff` (left-over
    /// temporary files are not photos and are not listed).
    pub fn stored_before(&self, cutoff: std::time::SystemTime) -> Result<Vec<String>, ServiceError> {
        let mut out = Vec::new();
        let dirs = std::fs::read_dir(&self.root).map_err(|e| ServiceError::file(&self.root, e))?;
        for dir in dirs.flatten() {
            let Ok(files) = std::fs::read_dir(dir.path()) else {
                continue;
            };
            for f in files.flatten() {
                let name = f.file_name().to_string_lossy().into_owned();
                let is_sha = name.len() == 64 && name.bytes().all(|b| b.is_ascii_hexdigit());
                let old = f.metadata().and_then(|m| m.modified()).is_ok_and(|t| t < cutoff);
                if is_sha && old {
                    out.push(name);
                }
            }
        }
        out.sort_unstable();
        Ok(out)
    }

    /// Remove the photo `sha` unless it was stored or submitted again at or after
    /// `cutoff` (its mtime, which [`Self::put`] refreshes): the retention cleanup's
    /// removal, safe against a submission of the same photo running meanwhile. The file
    /// is first renamed aside, so a `put` either touched it before (it is then young and
    /// put back) or finds it gone and writes it again. Returns whether it was removed.
    pub fn remove_if_untouched_since(
        &self,
        sha: &str,
        cutoff: std::time::SystemTime,
    ) -> Result<bool, ServiceError> {
        let path = self.path(sha);
        let aside = path.with_file_name(format!(".{sha}.{}.removing.tmp", rand::random::<u64>()));
        match std::fs::rename(&path, &aside) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
            Err(e) => return Err(ServiceError::file(&path, e)),
        }
        let young = std::fs::metadata(&aside)
            .and_then(|m| m.modified())
            .map_or(true, |t| t >= cutoff);
        if young {
            // Same content as any file a `put` wrote meanwhile: either may win.
            std::fs::rename(&aside, &path).map_err(|e| ServiceError::file(&path, e))?;
            return Ok(false);
        }
        std::fs::remove_file(&aside).map_err(|e| ServiceError::file(&aside, e))?;
        Ok(true)
    }

    pub fn remove(&self, sha: &str) -> Result<(), ServiceError> {
        let path = self.path(sha);
        match std::fs::remove_file(&path) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(ServiceError::file(&path, e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn old_photos_are_listed_and_a_put_makes_one_young_again() {
        use std::time::{Duration, SystemTime};
        let dir = tempfile::tempdir().unwrap();
        let store = PhotoStore::open(dir.path()).unwrap();
        let a = store.put(b"photo a").unwrap();
        let b = store.put(b"photo b").unwrap();
        let two_hours_ago = SystemTime::now() - Duration::from_secs(7200);
        let age = |sha: &str| {
            std::fs::File::options()
                .append(true)
                .open(store.path(sha))
                .unwrap()
                .set_modified(two_hours_ago)
                .unwrap()
        };
        age(&a);
        age(&b);
        std::fs::write(dir.path().join(&a[..2]).join(".tmp-leftover"), b"x").unwrap();
        let hour_ago = SystemTime::now() - Duration::from_secs(3600);
        let mut both = vec![a.clone(), b.clone()];
        both.sort_unstable();
        assert_eq!(store.stored_before(hour_ago).unwrap(), both);
        // Submitting `a` again refreshes it: no longer a sweep candidate.
        assert_eq!(store.put(b"photo a").unwrap(), a);
        assert_eq!(store.stored_before(hour_ago).unwrap(), vec![b]);
    }

    fn png(w: u32, h: u32) -> Vec<u8> {
        let img = image::RgbImage::from_pixel(w, h, image::Rgb([10, 20, 30]));
        let mut out = Vec::new();
        image::DynamicImage::ImageRgb8(img)
            .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
            .unwrap();
        out
    }

    fn jpeg(w: u32, h: u32) -> Vec<u8> {
        let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x * 7) as u8, (y * 3) as u8, 90]));
        let mut out = Vec::new();
        image::DynamicImage::ImageRgb8(img)
            .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Jpeg)
            .unwrap();
        out
    }

    #[test]
    fn reads_sizes_and_catches_damage() {
        let j = jpeg(64, 48);
        assert_eq!(
            probe(&j).unwrap(),
            PhotoInfo {
                format: PhotoFormat::Jpeg,
                width: 64,
                height: 48
            }
        );
        let mut trailer = j.clone();
        trailer.extend_from_slice(b"vendor trailer after EOI");
        assert!(probe(&trailer).is_ok());
        for cut in [3, j.len() / 2, j.len() - 2] {
            assert!(
                matches!(probe(&j[..cut]), Err(PhotoError::Damaged(..))),
                "cut {cut}"
            );
        }
        let p = png(5, 7);
        assert_eq!(probe(&p).unwrap().width, 5);
        assert!(matches!(probe(&p[..p.len() - 5]), Err(PhotoError::Damaged(..))));
        assert_eq!(probe(b""), Err(PhotoError::Empty));
        assert_eq!(probe(b"hello world"), Err(PhotoError::NotAnImage));
    }

    /// A JPEG with a second frame header claiming another size: the submit-time check
    /// and the decoder must read the same size (the first), and the decoder refuses a
    /// second frame header, so the check refuses it too.
    #[test]
    fn a_second_frame_header_is_refused_as_the_decoder_refuses_it() {
        let j = jpeg(64, 48);
        let sof = j.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap();
        let len = u16::from_be_bytes([j[sof + 2], j[sof + 3]]) as usize;
        let mut frame = j[sof..sof + 2 + len].to_vec();
        frame[5..7].copy_from_slice(&9000u16.to_be_bytes());
        frame[7..9].copy_from_slice(&29000u16.to_be_bytes());
        let mut twice = j[..sof + 2 + len].to_vec();
        twice.extend_from_slice(&frame);
        twice.extend_from_slice(&j[sof + 2 + len..]);
        let check = probe(&twice);
        assert!(
            matches!(&check, Err(PhotoError::Damaged("JPEG", m)) if m.contains("second frame header")),
            "{check:?}"
        );
        let decoded = crate::io::image::decode_photo(&twice, &crate::io::image::PhotoOptions::default());
        assert!(decoded.is_err(), "the decoder refuses it too");
        // What both read of a file with one frame header.
        assert_eq!(
            crate::io::image::probe_dimensions(&j).unwrap().0,
            probe(&j).unwrap().width
        );
    }

    #[test]
    fn the_cleanup_spares_a_photo_submitted_again_meanwhile() {
        use std::time::{Duration, SystemTime};
        let dir = tempfile::tempdir().unwrap();
        let store = PhotoStore::open(dir.path()).unwrap();
        let a = store.put(b"photo a").unwrap();
        let b = store.put(b"photo b").unwrap();
        let two_hours_ago = SystemTime::now() - Duration::from_secs(7200);
        for sha in [&a, &b] {
            std::fs::File::options()
                .append(true)
                .open(store.path(sha))
                .unwrap()
                .set_modified(two_hours_ago)
                .unwrap();
        }
        // The cleanup found both unreferenced (their jobs deleted); then `a` is submitted
        // again (stored, about to be admitted) before the cleanup removes it.
        let cutoff = SystemTime::now() - Duration::from_secs(3600);
        assert_eq!(store.put(b"photo a").unwrap(), a);
        assert!(!store.remove_if_untouched_since(&a, cutoff).unwrap());
        assert!(store.remove_if_untouched_since(&b, cutoff).unwrap());
        assert_eq!(store.get(&a).unwrap(), b"photo a");
        assert!(store.get(&b).is_err());
        // Gone already: nothing to do; and a put after a removal writes it again.
        assert!(!store.remove_if_untouched_since(&b, cutoff).unwrap());
        assert_eq!(store.put(b"photo b").unwrap(), b);
        assert_eq!(store.get(&b).unwrap(), b"photo b");
        let leftovers: Vec<_> = std::fs::read_dir(dir.path().join(&a[..2]))
            .unwrap()
            .flatten()
            .collect();
        assert_eq!(leftovers.len(), 1, "no file set aside stays behind");
    }

    #[test]
    fn store_is_content_addressed() {
        let dir = tempfile::tempdir().unwrap();
        let store = PhotoStore::open(dir.path()).unwrap();
        let a = store.put(b"abc").unwrap();
        assert_eq!(
            a,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(store.put(b"abc").unwrap(), a);
        assert_eq!(store.get(&a).unwrap(), b"abc");
        store.remove(&a).unwrap();
        assert!(store.get(&a).is_err());
        store.remove(&a).unwrap();
    }
}
