//! A location folder received as a tar archive (plain or gzip-compressed), unpacked
//! safely under a locations root.
//!
//! An archive comes from outside, so nothing in it is trusted:
//! - only regular files and folders are unpacked; symbolic and hard links, devices
//!   and FIFOs are refused (a link is how an archive reaches outside its folder);
//! - every path must be relative and made of plain names (no `/…`, no `..`), UTF-8;
//! - the number of entries and the total size of the files are bounded, counted as
//!   they are unpacked, so a small gzip body cannot fill the disk;
//! - modes, owners and times from the archive are ignored;
//! - `.gail-cache/` is skipped: derived data is rebuilt by the server, never taken
//!   from an upload.
//!
//! The archive is read twice: first to check every header and find `location.json`
//! (whose `name` names the target folder), then to write the files into a
//! [`StagedDir`] beside the target. The staged folder is checked as a location
//! (`location.json` valid, mesh and every photo present) before [`UnpackedLocation::install`]
//! renames it into place, so a bad archive leaves nothing visible.
//!
//! `location.json` may sit at the top of the archive or inside its one top folder
//! (what `tar czf site.tgz site/` makes).

use std::collections::HashSet;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Component, Path, PathBuf};

use crate::io::error::IoError;
use crate::io::location::{self, LocationFile, META_FILE, StagedDir};

/// Limits of [`unpack_location`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ArchiveOptions {
    /// Most bytes of file content unpacked (default 8 GiB: a 4M-triangle mesh and a
    /// few thousand photos fit).
    pub max_total_bytes: u64,
    /// Most entries, files and folders (default 200,000).
    pub max_entries: u64,
    /// Longest entry path in bytes (default 1,024).
    pub max_path_bytes: usize,
    /// Most bytes of files per byte of the archive as received (default 50): photos
    /// and binary meshes hardly compress, while a gzip bomb expands about 1000 times.
    /// Sizes come from the entries' headers, so a bomb is refused before its content
    /// is decompressed, let alone written.
    pub max_expansion: u64,
    /// Bytes of files always allowed, whatever the expansion (default 64 MiB): small
    /// archives of very compressible text (ASCII PLY) stay accepted.
    pub expansion_floor_bytes: u64,
}

impl Default for ArchiveOptions {
    fn default() -> Self {
        Self {
            max_total_bytes: 8 << 30,
            max_entries: 200_000,
            max_path_bytes: 1024,
            max_expansion: 50,
            expansion_floor_bytes: 64 << 20,
        }
    }
}

/// Why an archive was not unpacked. Every variant but [`ArchiveError::Io`] is the
/// archive's fault (the client's to fix).
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    #[error("not a tar archive (plain or gzip-compressed): {0}")]
    NotAnArchive(String),
    #[error("the archive is truncated or damaged: {0}")]
    Damaged(String),
    #[error("entry {path:?}: {why}")]
    UnsafePath { path: String, why: &'static str },
    #[error("entry {path:?} is a {kind}: only regular files and folders are accepted")]
    UnsupportedEntry { path: String, kind: String },
    #[error("entry {path:?} appears more than once, or as both a file and a folder")]
    Duplicate { path: String },
    #[error("the archive holds more than {limit} {what}")]
    TooLarge { what: &'static str, limit: u64 },
    #[error(
        "the archive's {body} bytes unpack to more than {limit} bytes of files ({ratio} times its size at most): a compression bomb?"
    )]
    Expands { body: u64, limit: u64, ratio: u64 },
    #[error("not a location: {0}")]
    NotALocation(String),
    #[error(
        "location name {name:?} cannot name a folder (1 to 64 of A-Z a-z 0-9 . _ -, not starting with a dot)"
    )]
    BadName { name: String },
    #[error("a location folder {name:?} exists already")]
    Exists { name: String },
    /// Writing on the server failed (not the archive's fault).
    #[error("{0}")]
    Io(#[from] IoError),
}

/// Whether `name` may name a location folder directly under the root.
pub fn is_folder_name(name: &str) -> bool {
    (1..=64).contains(&name.len())
        && !name.starts_with('.')
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"._-".contains(&b))
}

/// What pass 1 learnt: the folder prefix to strip and the location's metadata.
struct Scan {
    prefix: Option<String>,
    meta: LocationFile,
}

/// A path as an error message shows it: its first 200 bytes (an archive's paths are
/// the client's, and an error must stay short whatever they are).
fn shown_path(raw: &[u8]) -> String {
    const SHOWN: usize = 200;
    if raw.len() <= SHOWN {
        return String::from_utf8_lossy(raw).into_owned();
    }
    format!(
        "{}… ({} bytes)",
        String::from_utf8_lossy(&raw[..SHOWN]),
        raw.len()
    )
}

/// An entry's path, checked and split into plain names ("./" parts dropped).
fn entry_path(raw: &[u8], opts: &ArchiveOptions) -> Result<Vec<String>, ArchiveError> {
    let shown = shown_path(raw);
    let unsafe_path = |why| ArchiveError::UnsafePath {
        path: shown.clone(),
        why,
    };
    if raw.len() > opts.max_path_bytes {
        return Err(unsafe_path("the path is too long"));
    }
    let s = std::str::from_utf8(raw).map_err(|_| unsafe_path("the path is not UTF-8"))?;
    let p = Path::new(s);
    let mut parts = Vec::new();
    for c in p.components() {
        match c {
            // The file system's own limit (NAME_MAX): past it writing fails on the
            // server, which is the archive's fault, not the server's.
            Component::Normal(n) if n.len() > 255 => {
                return Err(unsafe_path("a name in the path is longer than 255 bytes"));
            }
            Component::Normal(n) => parts.push(n.to_string_lossy().into_owned()),
            Component::CurDir => {}
            Component::ParentDir => return Err(unsafe_path("the path climbs out with \"..\"")),
            Component::RootDir | Component::Prefix(_) => return Err(unsafe_path("the path is absolute")),
        }
    }
    // Empty for "./" itself, the archive's root folder (skipped by the caller).
    Ok(parts)
}

enum Kind {
    File,
    Dir,
}

fn entry_kind(t: tar::EntryType, path: &str) -> Result<Kind, ArchiveError> {
    use tar::EntryType as E;
    match t {
        E::Regular | E::Continuous => Ok(Kind::File),
        E::Directory => Ok(Kind::Dir),
        other => {
            let kind = match other {
                E::Symlink => "symbolic link",
                E::Link => "hard link",
                E::Char => "character device",
                E::Block => "block device",
                E::Fifo => "FIFO",
                E::GNUSparse => "sparse file",
                _ => "special entry",
            };
            Err(ArchiveError::UnsupportedEntry {
                path: path.into(),
                kind: kind.into(),
            })
        }
    }
}

/// Open the archive, decompressing gzip when the content says so.
fn open(archive: &Path) -> Result<tar::Archive<Box<dyn Read>>, ArchiveError> {
    let mut f = File::open(archive).map_err(|e| IoError::file(archive, e))?;
    let mut magic = [0u8; 2];
    let n = read_up_to(&mut f, &mut magic).map_err(|e| IoError::file(archive, e))?;
    if n == 0 {
        return Err(ArchiveError::NotAnArchive("the body is empty".into()));
    }
    let f = File::open(archive).map_err(|e| IoError::file(archive, e))?;
    let reader: Box<dyn Read> = if n == 2 && magic == [0x1f, 0x8b] {
        Box::new(flate2::read::MultiGzDecoder::new(BufReader::new(f)))
    } else {
        Box::new(BufReader::new(f))
    };
    // Only headers and content are read: files are written here, never by the tar
    // crate's `unpack`, so no mode, owner, time or link from the archive is applied.
    Ok(tar::Archive::new(reader))
}

fn read_up_to(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

/// A read error of the archive: before any entry it is not an archive; after, damaged.
fn read_error(e: std::io::Error, entries: u64) -> ArchiveError {
    if entries == 0 {
        ArchiveError::NotAnArchive(e.to_string())
    } else {
        ArchiveError::Damaged(e.to_string())
    }
}

/// Most bytes of one PAX extended header (`x` or `g` entry). Real ones hold a path,
/// times and a few attributes; the `tar` crate would read any size into memory.
const MAX_PAX_BYTES: u64 = 64 << 10;

/// Path and size taken from the extension entries (GNU long name, PAX `x`) before the
/// entry they describe.
#[derive(Default)]
struct Pending {
    long_name: Option<Vec<u8>>,
    pax_path: Option<Vec<u8>>,
    headers: u32,
}

/// An extension entry's content, read only when it is within `limit` bytes: the `tar`
/// crate's own handling reads GNU long names and PAX records into memory whatever their
/// size (a 60 MB name is a 60 MB allocation, repeated in the error message).
fn read_extension(
    entry: &mut dyn Read,
    size: u64,
    limit: u64,
    what: &'static str,
) -> Result<Vec<u8>, ArchiveError> {
    if size > limit {
        return Err(ArchiveError::TooLarge { what, limit });
    }
    let mut buf = Vec::with_capacity(size as usize);
    entry
        .take(size)
        .read_to_end(&mut buf)
        .map_err(|e| ArchiveError::Damaged(e.to_string()))?;
    if buf.len() as u64 != size {
        return Err(ArchiveError::Damaged(format!("{what}: cut short")));
    }
    Ok(buf)
}

/// Walk every entry, checking it; `visit` gets the checked entries to unpack (with
/// their path split into names, and the content's size from the header) and may read them.
///
/// Entries are read raw: GNU long names and PAX records are this function's to read,
/// bounded by `max_path_bytes` and [`MAX_PAX_BYTES`].
fn walk(
    archive: &Path,
    opts: &ArchiveOptions,
    mut visit: impl FnMut(&[String], Kind, u64, &mut dyn Read) -> Result<(), ArchiveError>,
) -> Result<(), ArchiveError> {
    use tar::EntryType as E;
    let mut a = open(archive)?;
    let mut entries = 0u64;
    let mut total = 0u64;
    let mut pending = Pending::default();
    let body = std::fs::metadata(archive)
        .map_err(|e| IoError::file(archive, e))?
        .len();
    let expansion_limit = body
        .saturating_mul(opts.max_expansion)
        .max(opts.expansion_floor_bytes);
    let iter = a.entries().map_err(|e| read_error(e, 0))?.raw(true);
    for entry in iter {
        let mut entry = entry.map_err(|e| read_error(e, entries))?;
        entries += 1;
        if entries > opts.max_entries {
            return Err(ArchiveError::TooLarge {
                what: "entries",
                limit: opts.max_entries,
            });
        }
        let t = entry.header().entry_type();
        let size = entry.size();
        match t {
            E::GNULongName | E::XHeader => {
                pending.headers += 1;
                // An extension header describes the next entry; a chain of them is a
                // way of growing memory or hiding a path.
                if pending.headers > 2 {
                    return Err(ArchiveError::Damaged(
                        "more than two extension headers describe one entry".into(),
                    ));
                }
                if t == E::GNULongName {
                    // NUL-terminated name, at most max_path_bytes long.
                    let limit = opts.max_path_bytes as u64 + 1;
                    let mut name = read_extension(&mut entry, size, limit, "bytes of a long entry path")?;
                    while name.last() == Some(&0) {
                        name.pop();
                    }
                    pending.long_name = Some(name);
                } else {
                    let records = read_extension(&mut entry, size, MAX_PAX_BYTES, "bytes of a PAX header")?;
                    for record in tar::PaxExtensions::new(&records) {
                        let record = record.map_err(|e| ArchiveError::Damaged(format!("PAX header: {e}")))?;
                        match record.key_bytes() {
                            b"path" => pending.pax_path = Some(record.value_bytes().to_vec()),
                            // Raw reading takes the size from the header; a PAX size
                            // (files over 8 GiB) would make the two disagree.
                            b"size" => {
                                return Err(ArchiveError::UnsupportedEntry {
                                    path: "(PAX header)".into(),
                                    kind: "file with a PAX size record".into(),
                                });
                            }
                            k if k.starts_with(b"GNU.sparse.") => {
                                return Err(ArchiveError::UnsupportedEntry {
                                    path: "(PAX header)".into(),
                                    kind: "sparse file".into(),
                                });
                            }
                            _ => {}
                        }
                    }
                }
                continue;
            }
            E::XGlobalHeader => {
                // Applies to the whole archive; nothing in it is used: only its size is bounded.
                if size > MAX_PAX_BYTES {
                    return Err(ArchiveError::TooLarge {
                        what: "bytes of a PAX header",
                        limit: MAX_PAX_BYTES,
                    });
                }
                continue;
            }
            E::GNULongLink => {
                // Only links have link names, and links are refused.
                return Err(ArchiveError::UnsupportedEntry {
                    path: "(GNU long link name)".into(),
                    kind: "link".into(),
                });
            }
            _ => {}
        }
        let described = std::mem::take(&mut pending);
        let raw = match (described.pax_path, described.long_name) {
            (Some(p), _) | (None, Some(p)) => p,
            (None, None) => entry.header().path_bytes().into_owned(),
        };
        let parts = entry_path(&raw, opts)?;
        let shown = parts.join("/");
        let kind = entry_kind(t, &shown)?;
        if parts.is_empty() {
            continue;
        }
        if matches!(kind, Kind::File) {
            total = total.saturating_add(size);
            if total > opts.max_total_bytes {
                return Err(ArchiveError::TooLarge {
                    what: "bytes of files",
                    limit: opts.max_total_bytes,
                });
            }
            if total > expansion_limit {
                return Err(ArchiveError::Expands {
                    body,
                    limit: expansion_limit,
                    ratio: opts.max_expansion,
                });
            }
        }
        visit(&parts, kind, size, &mut entry)?;
    }
    if pending.headers > 0 {
        return Err(ArchiveError::Damaged(
            "the archive ends with an extension header and no entry".into(),
        ));
    }
    if entries == 0 {
        return Err(ArchiveError::NotAnArchive("no entries".into()));
    }
    Ok(())
}

/// Pass 1: every header checked, no file written; finds `location.json`.
fn scan(archive: &Path, opts: &ArchiveOptions) -> Result<Scan, ArchiveError> {
    let mut files: HashSet<Vec<String>> = HashSet::new();
    let mut dirs: HashSet<Vec<String>> = HashSet::new();
    let mut metas: Vec<(Option<String>, Vec<u8>)> = Vec::new();
    let mut tops: HashSet<String> = HashSet::new();
    walk(archive, opts, |parts, kind, _size, r| {
        tops.insert(parts[0].clone());
        for i in 1..parts.len() {
            dirs.insert(parts[..i].to_vec());
        }
        match kind {
            Kind::Dir => {
                dirs.insert(parts.to_vec());
            }
            Kind::File => {
                if !files.insert(parts.to_vec()) {
                    return Err(ArchiveError::Duplicate {
                        path: parts.join("/"),
                    });
                }
                let is_meta = match parts {
                    [m] => Some(None).filter(|_| m == META_FILE),
                    [top, m] => Some(Some(top.clone())).filter(|_| m == META_FILE),
                    _ => None,
                };
                if let Some(prefix) = is_meta {
                    // location.json is small; a huge one is not a location.
                    let mut buf = Vec::new();
                    r.take(64 << 20)
                        .read_to_end(&mut buf)
                        .map_err(|e| ArchiveError::Damaged(e.to_string()))?;
                    metas.push((prefix, buf));
                }
            }
        }
        Ok(())
    })?;
    if let Some(both) = files.iter().find(|f| dirs.contains(*f)) {
        return Err(ArchiveError::Duplicate { path: both.join("/") });
    }
    // At the top, or in the one top folder.
    let at_top = metas.iter().position(|(p, _)| p.is_none());
    let inside = (tops.len() == 1)
        .then(|| metas.iter().position(|(p, _)| p.is_some()))
        .flatten();
    let Some(i) = at_top.or(inside) else {
        return Err(ArchiveError::NotALocation(format!(
            "no {META_FILE} at the top of the archive nor inside its one top folder"
        )));
    };
    let (prefix, bytes) = metas.swap_remove(i);
    let meta: LocationFile = serde_json::from_slice(&bytes)
        .map_err(|e| ArchiveError::NotALocation(format!("{META_FILE}: {e}")))?;
    if !is_folder_name(&meta.name) {
        return Err(ArchiveError::BadName { name: meta.name });
    }
    // The files location.json names must be in the archive before anything is written
    // (the staged folder is checked again after unpacking).
    let held = |rel: &str| {
        let mut parts: Vec<String> = prefix.iter().cloned().collect();
        parts.extend(Path::new(rel).components().filter_map(|c| match c {
            Component::Normal(n) => Some(n.to_string_lossy().into_owned()),
            _ => None,
        }));
        files.contains(&parts)
    };
    let named = std::iter::once(meta.mesh.as_str()).chain(meta.photos.iter().map(|p| p.image.as_str()));
    missing_files(named.filter(|rel| !held(rel)).collect())?;
    Ok(Scan { prefix, meta })
}

/// A location unpacked into a staged folder beside its target, checked, not yet visible.
pub struct UnpackedLocation {
    staged: StagedDir,
    target: PathBuf,
    meta: LocationFile,
    files: u64,
    bytes: u64,
}

impl UnpackedLocation {
    pub fn name(&self) -> &str {
        &self.meta.name
    }

    /// The checked `location.json`.
    pub fn meta(&self) -> &LocationFile {
        &self.meta
    }

    /// Where [`UnpackedLocation::install`] puts it: `ROOT/NAME`.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Files and bytes unpacked.
    pub fn size(&self) -> (u64, u64) {
        (self.files, self.bytes)
    }

    /// Rename the staged folder into place. An existing folder is refused unless
    /// `replace`; a replaced one is moved aside until [`Installed::keep`] deletes it or
    /// [`Installed::rollback`] (or dropping the [`Installed`]) puts it back, so a
    /// location that then fails to load does not cost the old one.
    pub fn install(self, replace: bool) -> Result<Installed, ArchiveError> {
        let target = self.target.clone();
        let mut previous = None;
        if target.symlink_metadata().is_ok() {
            if !replace {
                return Err(ArchiveError::Exists {
                    name: self.meta.name.clone(),
                });
            }
            let parent = target.parent().unwrap_or(Path::new("."));
            let aside = parent.join(format!(".{}.previous-{}", self.meta.name, std::process::id()));
            if aside.symlink_metadata().is_ok() {
                std::fs::remove_dir_all(&aside).map_err(|e| IoError::file(&aside, e))?;
            }
            std::fs::rename(&target, &aside).map_err(|e| IoError::file(&target, e))?;
            previous = Some(aside);
        }
        match self.staged.commit() {
            Ok(path) => Ok(Installed {
                path,
                previous,
                settled: false,
            }),
            Err(e) => {
                if let Some(aside) = previous {
                    let _ = std::fs::rename(&aside, &target);
                }
                Err(e.into())
            }
        }
    }
}

/// An installed location folder, and the one it replaced (kept aside until settled).
pub struct Installed {
    path: PathBuf,
    previous: Option<PathBuf>,
    settled: bool,
}

impl Installed {
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether it replaced an existing folder.
    pub fn replaced(&self) -> bool {
        self.previous.is_some()
    }

    /// Keep the new folder; delete the replaced one.
    pub fn keep(mut self) -> Result<PathBuf, ArchiveError> {
        self.settled = true;
        if let Some(aside) = self.previous.take() {
            std::fs::remove_dir_all(&aside).map_err(|e| IoError::file(&aside, e))?;
        }
        Ok(self.path.clone())
    }

    /// Remove the new folder; put the replaced one back.
    pub fn rollback(mut self) -> Result<(), ArchiveError> {
        self.settled = true;
        self.undo()
    }

    fn undo(&mut self) -> Result<(), ArchiveError> {
        std::fs::remove_dir_all(&self.path).map_err(|e| IoError::file(&self.path, e))?;
        if let Some(aside) = self.previous.take() {
            std::fs::rename(&aside, &self.path).map_err(|e| IoError::file(&aside, e))?;
        }
        Ok(())
    }
}

impl Drop for Installed {
    fn drop(&mut self) {
        if !self.settled {
            let _ = self.undo();
        }
    }
}

/// Unpack the location archive at `archive` into a staged folder beside
/// `ROOT/NAME` (NAME from its `location.json`) and check it is a location: its
/// `location.json` valid, its mesh and every photo it names present. Nothing under
/// `root` is visible until [`UnpackedLocation::install`].
///
/// Two uploads of the same name must not be unpacked at once in one process (their
/// staged folders would be the same); the caller serialises them.
pub fn unpack_location(
    archive: &Path,
    root: &Path,
    opts: &ArchiveOptions,
) -> Result<UnpackedLocation, ArchiveError> {
    let Scan { prefix, meta } = scan(archive, opts)?;
    let target = root.join(&meta.name);
    // Replacement is decided at install; staging only needs the name.
    let staged = StagedDir::new(&target, true)?;
    let base = staged.path().to_path_buf();
    let (mut files, mut bytes) = (0u64, 0u64);
    walk(archive, opts, |parts, kind, size, r| {
        let rel: &[String] = match &prefix {
            Some(p) if parts.first() == Some(p) => &parts[1..],
            Some(_) => return Ok(()), // pass 1 found one top folder: nothing else
            None => parts,
        };
        if rel.is_empty() || rel[0] == ".gail-cache" {
            return Ok(());
        }
        let path = rel.iter().fold(base.clone(), |p, n| p.join(n));
        match kind {
            Kind::Dir => std::fs::create_dir_all(&path).map_err(|e| IoError::file(&path, e))?,
            Kind::File => {
                if let Some(dir) = path.parent() {
                    std::fs::create_dir_all(dir).map_err(|e| IoError::file(dir, e))?;
                }
                // create_new: never through anything already there.
                let mut out = std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&path)
                    .map_err(|e| IoError::file(&path, e))?;
                let n = copy(r, &mut out, &path, &rel.join("/"))?;
                // The entry's reader just ends early when the archive is cut short.
                if n != size {
                    return Err(ArchiveError::Damaged(format!(
                        "{}: {n} of {size} bytes (cut short)",
                        rel.join("/")
                    )));
                }
                out.sync_all().map_err(|e| IoError::file(&path, e))?;
                files += 1;
                bytes += n;
            }
        }
        Ok(())
    })?;
    check_location(&base)?;
    Ok(UnpackedLocation {
        staged,
        target,
        meta,
        files,
        bytes,
    })
}

/// Copy an entry's content: a read error is the archive's (cut short, bad gzip data),
/// a write error the server's.
fn copy(r: &mut dyn Read, out: &mut File, path: &Path, shown: &str) -> Result<u64, ArchiveError> {
    use std::io::Write;
    let mut buf = vec![0u8; 1 << 16];
    let mut n = 0u64;
    loop {
        let k = match r.read(&mut buf) {
            Ok(0) => return Ok(n),
            Ok(k) => k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(ArchiveError::Damaged(format!("{shown}: {e}"))),
        };
        out.write_all(&buf[..k]).map_err(|e| IoError::file(path, e))?;
        n += k as u64;
    }
}

/// The staged folder is a location: `location.json` passes the reader's checks and
/// names files that are there.
fn check_location(dir: &Path) -> Result<(), ArchiveError> {
    let meta =
        location::read_location_file(dir).map_err(|e| ArchiveError::NotALocation(relative(&e, dir)))?;
    let named = std::iter::once(meta.mesh.as_str()).chain(meta.photos.iter().map(|p| p.image.as_str()));
    missing_files(named.filter(|rel| !dir.join(rel).is_file()).collect())
}

/// Refuse a location whose `location.json` names files that are not there.
fn missing_files(missing: Vec<&str>) -> Result<(), ArchiveError> {
    if !missing.is_empty() {
        let n = missing.len();
        let shown: Vec<String> = missing
            .into_iter()
            .take(5)
            .map(|m| shown_path(m.as_bytes()))
            .collect();
        return Err(ArchiveError::NotALocation(format!(
            "{META_FILE} names {n} file(s) the archive does not hold: {}{}",
            shown.join(", "),
            if n > 5 { ", …" } else { "" }
        )));
    }
    Ok(())
}

/// An error's message with the staging folder's path left out (it means nothing to
/// the client).
fn relative(e: &IoError, dir: &Path) -> String {
    let prefix = format!("{}/", dir.display());
    e.to_string().replace(&prefix, "")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal valid location's files: location.json naming a mesh and one photo.
    fn location_files(name: &str) -> Vec<(String, Vec<u8>)> {
        let json = format!(
            r#"{{"format":"gail-location","version":1,"name":"{name}","units":"m","mesh":"mesh.ply",
            "photos":[{{"image":"images/0000.png","camera":{{"width":4,"height":3,"fx":5.0,"fy":5.0,"cx":2.0,"cy":1.5,
            "cam_from_world":{{"rotation_wxyz":[1,0,0,0],"translation":[0,0,5]}}}}}}]}}"#
        );
        vec![
            ("location.json".into(), json.into_bytes()),
            ("mesh.ply".into(), b"ply\nformat ascii 1.0\nend_header\n".to_vec()),
            ("images/0000.png".into(), vec![0x89, b'P', b'N', b'G']),
        ]
    }

    /// A header with `path` written verbatim (tar::Builder refuses unsafe paths, which
    /// is the point of these tests).
    fn raw_header(path: &str, size: u64, kind: tar::EntryType) -> tar::Header {
        let mut h = tar::Header::new_gnu();
        let name = &mut h.as_gnu_mut().unwrap().name;
        name[..path.len()].copy_from_slice(path.as_bytes());
        h.set_size(size);
        h.set_mode(0o644);
        h.set_entry_type(kind);
        h.set_cksum();
        h
    }

    fn tar_of(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
        let mut b = tar::Builder::new(Vec::new());
        for (p, data) in entries {
            let h = raw_header(p, data.len() as u64, tar::EntryType::Regular);
            b.append(&h, data.as_slice()).unwrap();
        }
        b.into_inner().unwrap()
    }

    fn gzip(bytes: &[u8]) -> Vec<u8> {
        use std::io::Write;
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(bytes).unwrap();
        e.finish().unwrap()
    }

    struct Env {
        _tmp: tempfile::TempDir,
        root: PathBuf,
        file: PathBuf,
    }

    fn env(bytes: &[u8]) -> Env {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().join("locations");
        std::fs::create_dir_all(&root).unwrap();
        let file = tmp.path().join("upload.tar");
        std::fs::write(&file, bytes).unwrap();
        Env {
            _tmp: tmp,
            root,
            file,
        }
    }

    fn unpack(bytes: &[u8]) -> (Env, Result<UnpackedLocation, ArchiveError>) {
        let e = env(bytes);
        let r = unpack_location(&e.file, &e.root, &ArchiveOptions::default());
        (e, r)
    }

    /// Nothing visible in the root (staging folders are hidden and gone after a failure).
    fn root_is_empty(root: &Path) -> bool {
        std::fs::read_dir(root).unwrap().next().is_none()
    }

    #[test]
    fn unpacks_plain_and_gzip_at_top_or_in_one_folder() {
        let files = location_files("plaza");
        let nested: Vec<_> = files
            .iter()
            .map(|(p, d)| (format!("./plaza-v2/{p}"), d.clone()))
            .collect();
        for bytes in [tar_of(&files), gzip(&tar_of(&files)), gzip(&tar_of(&nested))] {
            let (e, r) = unpack(&bytes);
            let u = r.unwrap();
            assert_eq!(u.name(), "plaza");
            assert_eq!(u.size().0, 3);
            assert!(!e.root.join("plaza").exists(), "not visible before install");
            let inst = u.install(false).unwrap();
            assert_eq!(inst.path(), e.root.join("plaza"));
            let dir = inst.keep().unwrap();
            assert_eq!(std::fs::read(dir.join("images/0000.png")).unwrap(), files[2].1);
            assert!(location::read_location_file(&dir).is_ok());
            let names: Vec<_> = std::fs::read_dir(&e.root)
                .unwrap()
                .map(|d| d.unwrap().file_name())
                .collect();
            assert_eq!(names, vec![std::ffi::OsString::from("plaza")], "no leftovers");
        }
    }

    #[test]
    fn refuses_unsafe_entries_and_writes_nothing() {
        let good = location_files("plaza");
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (
                {
                    let mut f = good.clone();
                    f.push(("../evil".into(), b"x".to_vec()));
                    tar_of(&f)
                },
                "climbs",
            ),
            (
                {
                    let mut f = good.clone();
                    f.push(("images/../../evil".into(), b"x".to_vec()));
                    tar_of(&f)
                },
                "climbs",
            ),
            (
                {
                    let mut f = good.clone();
                    f.push(("/tmp/evil".into(), b"x".to_vec()));
                    tar_of(&f)
                },
                "absolute",
            ),
            (
                {
                    let mut b = tar::Builder::new(Vec::new());
                    for (p, d) in &good {
                        b.append(
                            &raw_header(p, d.len() as u64, tar::EntryType::Regular),
                            d.as_slice(),
                        )
                        .unwrap();
                    }
                    let mut h = raw_header("images/link", 0, tar::EntryType::Symlink);
                    h.set_link_name("/etc/passwd").unwrap();
                    h.set_cksum();
                    b.append(&h, &[][..]).unwrap();
                    b.into_inner().unwrap()
                },
                "symbolic link",
            ),
            (
                {
                    let mut b = tar::Builder::new(Vec::new());
                    let mut h = raw_header("hard", 0, tar::EntryType::Link);
                    h.set_link_name("location.json").unwrap();
                    h.set_cksum();
                    b.append(&h, &[][..]).unwrap();
                    b.into_inner().unwrap()
                },
                "hard link",
            ),
            (
                {
                    let mut f = good.clone();
                    f.push(("mesh.ply".into(), b"again".to_vec()));
                    tar_of(&f)
                },
                "more than once",
            ),
        ];
        for (bytes, want) in cases {
            let (e, r) = unpack(&bytes);
            let err = r.err().expect(want).to_string();
            assert!(err.contains(want), "{err} (wanted {want})");
            assert!(root_is_empty(&e.root), "nothing written for {want}");
            assert!(!e.root.parent().unwrap().join("evil").exists());
        }
    }

    #[test]
    fn refuses_damaged_foreign_and_incomplete_archives() {
        let good = tar_of(&location_files("plaza"));
        // Cut inside the second file's content.
        let truncated = good[..512 * 3 + 10].to_vec();
        let gz = gzip(&good);
        let truncated_gz = gz[..gz.len() - 20].to_vec();
        let not_location = tar_of(&[("readme.txt".into(), b"hello".to_vec())]);
        let missing_mesh = tar_of(&location_files("plaza")[..1]);
        let bad_name = tar_of(&location_files("../up"));
        type Check = fn(&ArchiveError) -> bool;
        let cases: Vec<(Vec<u8>, Check)> = vec![
            (Vec::new(), |e| matches!(e, ArchiveError::NotAnArchive(_))),
            (b"just some text, not a tar".repeat(40), |e| {
                matches!(e, ArchiveError::NotAnArchive(_))
            }),
            (truncated, |e| matches!(e, ArchiveError::Damaged(_))),
            (truncated_gz, |e| {
                matches!(e, ArchiveError::Damaged(_) | ArchiveError::NotAnArchive(_))
            }),
            (not_location, |e| matches!(e, ArchiveError::NotALocation(_))),
            (
                missing_mesh,
                |e| matches!(e, ArchiveError::NotALocation(m) if m.contains("mesh.ply")),
            ),
            (bad_name, |e| matches!(e, ArchiveError::BadName { .. })),
        ];
        for (i, (bytes, ok)) in cases.into_iter().enumerate() {
            let (e, r) = unpack(&bytes);
            let err = r.err().unwrap_or_else(|| panic!("case {i} unpacked"));
            assert!(ok(&err), "case {i}: {err:?}");
            assert!(root_is_empty(&e.root), "case {i} left files");
        }
    }

    #[test]
    fn limits_count_what_is_unpacked() {
        let files = location_files("plaza");
        let e = env(&gzip(&tar_of(&files)));
        let small = ArchiveOptions {
            max_total_bytes: 20,
            ..ArchiveOptions::default()
        };
        let err = unpack_location(&e.file, &e.root, &small).err().unwrap();
        assert!(
            matches!(
                err,
                ArchiveError::TooLarge {
                    what: "bytes of files",
                    ..
                }
            ),
            "{err:?}"
        );
        let few = ArchiveOptions {
            max_entries: 2,
            ..ArchiveOptions::default()
        };
        let err = unpack_location(&e.file, &e.root, &few).err().unwrap();
        assert!(
            matches!(err, ArchiveError::TooLarge { what: "entries", .. }),
            "{err:?}"
        );
        assert!(root_is_empty(&e.root));
    }

    #[test]
    fn install_refuses_or_replaces_and_rolls_back() {
        let bytes = tar_of(&location_files("plaza"));
        let e = env(&bytes);
        let opts = ArchiveOptions::default();
        unpack_location(&e.file, &e.root, &opts)
            .unwrap()
            .install(false)
            .unwrap()
            .keep()
            .unwrap();
        std::fs::write(e.root.join("plaza/old-marker"), b"old").unwrap();
        let again = unpack_location(&e.file, &e.root, &opts).unwrap();
        assert!(matches!(
            again.install(false).err(),
            Some(ArchiveError::Exists { .. })
        ));
        assert!(
            e.root.join("plaza/old-marker").exists(),
            "refusal keeps the old one"
        );

        // Replaced, then rolled back: the old folder is back, nothing else is left.
        let inst = unpack_location(&e.file, &e.root, &opts)
            .unwrap()
            .install(true)
            .unwrap();
        assert!(inst.replaced() && !e.root.join("plaza/old-marker").exists());
        inst.rollback().unwrap();
        assert!(e.root.join("plaza/old-marker").exists());
        // Dropped unsettled: rolled back too.
        drop(
            unpack_location(&e.file, &e.root, &opts)
                .unwrap()
                .install(true)
                .unwrap(),
        );
        assert!(e.root.join("plaza/old-marker").exists());
        // Replaced and kept.
        let inst = unpack_location(&e.file, &e.root, &opts)
            .unwrap()
            .install(true)
            .unwrap();
        inst.keep().unwrap();
        assert!(!e.root.join("plaza/old-marker").exists());
        let names: Vec<_> = std::fs::read_dir(&e.root)
            .unwrap()
            .map(|d| d.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[test]
    fn cache_is_not_taken_from_uploads() {
        let mut files = location_files("plaza");
        files.push((".gail-cache/retrieval.bin".into(), b"forged".to_vec()));
        let (_e, r) = unpack(&tar_of(&files));
        let dir = r.unwrap().install(false).unwrap().keep().unwrap();
        assert!(!dir.join(".gail-cache").exists());
    }

    /// A tar of `entries` after one raw extension entry (`L` or `x`) of `content`.
    fn tar_with_extension(kind: tar::EntryType, content: &[u8], entries: &[(String, Vec<u8>)]) -> Vec<u8> {
        let mut b = tar::Builder::new(Vec::new());
        let h = raw_header("././@LongLink", content.len() as u64, kind);
        b.append(&h, content).unwrap();
        for (p, data) in entries {
            b.append(
                &raw_header(p, data.len() as u64, tar::EntryType::Regular),
                data.as_slice(),
            )
            .unwrap();
        }
        b.into_inner().unwrap()
    }

    fn pax_record(key: &str, value: &[u8]) -> Vec<u8> {
        // "LEN key=value\n", LEN counting itself.
        let rest = key.len() + value.len() + 3;
        let mut len = rest + 1;
        while len != rest + len.to_string().len() {
            len = rest + len.to_string().len();
        }
        let mut r = format!("{len} {key}=").into_bytes();
        r.extend_from_slice(value);
        r.push(b'\n');
        r
    }

    #[test]
    fn long_names_and_pax_records_are_bounded_before_they_are_read() {
        let files = location_files("plaza");
        // An 8 MB GNU long name and an 8 MB PAX path: refused by their size, with a
        // short message (the tar crate alone reads both whole, and the path ended up
        // in the error).
        let huge = vec![b'a'; 8 << 20];
        for bytes in [
            tar_with_extension(tar::EntryType::GNULongName, &huge, &files),
            tar_with_extension(tar::EntryType::XHeader, &pax_record("path", &huge), &files),
            tar_with_extension(
                tar::EntryType::XGlobalHeader,
                &pax_record("comment", &huge),
                &files,
            ),
        ] {
            let (e, r) = unpack(&bytes);
            let err = r.err().expect("refused");
            assert!(matches!(err, ArchiveError::TooLarge { .. }), "{err:?}");
            assert!(err.to_string().len() < 200, "{}", err.to_string().len());
            assert!(root_is_empty(&e.root));
        }
        // A PAX path just over the path limit: refused, the message still short.
        let long = vec![b'b'; 5000];
        let bytes = tar_with_extension(tar::EntryType::XHeader, &pax_record("path", &long), &files);
        let err = unpack(&bytes).1.err().expect("refused");
        assert!(matches!(err, ArchiveError::UnsafePath { .. }), "{err:?}");
        assert!(err.to_string().len() < 400, "{err}");
        // A name longer than the file system takes is the archive's fault.
        let long_part = format!("images/{}.png", "n".repeat(300));
        let bytes = tar_with_extension(tar::EntryType::GNULongName, long_part.as_bytes(), &files);
        let err = unpack(&bytes).1.err().expect("refused");
        assert!(matches!(err, ArchiveError::UnsafePath { .. }), "{err:?}");
        // A PAX size record would make raw reading and the header disagree.
        let bytes = tar_with_extension(tar::EntryType::XHeader, &pax_record("size", b"4"), &files);
        assert!(matches!(
            unpack(&bytes).1.err(),
            Some(ArchiveError::UnsupportedEntry { .. })
        ));
        // Extension headers with nothing after them.
        let mut cut = tar_with_extension(tar::EntryType::GNULongName, b"x\0", &[]);
        cut.extend_from_slice(&[0; 1024]);
        assert!(matches!(unpack(&cut).1.err(), Some(ArchiveError::Damaged(_))));
    }

    #[test]
    fn long_names_and_pax_paths_within_the_limits_are_unpacked() {
        let files = location_files("plaza");
        let deep = format!("extra/{}/notes.txt", "d".repeat(180));
        let pax = format!("extra/{}/{}/pax.txt", "p".repeat(150), "q".repeat(150));
        // tar::Builder writes a GNU long-name entry for a path over 100 bytes.
        let mut b = tar::Builder::new(Vec::new());
        for (p, d) in &files {
            b.append(
                &raw_header(p, d.len() as u64, tar::EntryType::Regular),
                d.as_slice(),
            )
            .unwrap();
        }
        let mut h = tar::Header::new_gnu();
        h.set_size(4);
        h.set_mode(0o644);
        h.set_entry_type(tar::EntryType::Regular);
        b.append_data(&mut h, &deep, &b"deep"[..]).unwrap();
        // A PAX record naming the next entry (as bsdtar and Python write them).
        let record = pax_record("path", pax.as_bytes());
        b.append(
            &raw_header("PaxHeaders/x", record.len() as u64, tar::EntryType::XHeader),
            record.as_slice(),
        )
        .unwrap();
        b.append(&raw_header("short-name", 3, tar::EntryType::Regular), &b"pax"[..])
            .unwrap();
        let bytes = b.into_inner().unwrap();
        let (_e, r) = unpack(&bytes);
        let dir = r.unwrap().install(false).unwrap().keep().unwrap();
        assert_eq!(std::fs::read(dir.join(&deep)).unwrap(), b"deep");
        assert_eq!(std::fs::read(dir.join(&pax)).unwrap(), b"pax");
        assert!(!dir.join("short-name").exists());
    }

    /// A gzip bomb: a valid location whose mesh is 100 MB of zeros (about 100 KB
    /// compressed), streamed to a file.
    #[test]
    fn gzip_bomb_is_refused_from_its_headers_before_anything_is_written() {
        use std::io::Write;
        let e = env(b"");
        let files = location_files("plaza");
        let out = File::create(&e.file).unwrap();
        let gz = flate2::write::GzEncoder::new(out, flate2::Compression::fast());
        let mut b = tar::Builder::new(gz);
        for (p, d) in &files {
            let d: Box<dyn Read> = if p == "mesh.ply" {
                Box::new(std::io::repeat(0).take(100 << 20))
            } else {
                Box::new(d.as_slice())
            };
            let size = if p == "mesh.ply" {
                100 << 20
            } else {
                files.iter().find(|f| &f.0 == p).unwrap().1.len() as u64
            };
            b.append(&raw_header(p, size, tar::EntryType::Regular), d)
                .unwrap();
        }
        b.into_inner().unwrap().finish().unwrap().flush().unwrap();
        let body = std::fs::metadata(&e.file).unwrap().len();
        assert!(body < 1 << 20, "{body}");
        let err = unpack_location(&e.file, &e.root, &ArchiveOptions::default())
            .err()
            .expect("refused");
        assert!(matches!(err, ArchiveError::Expands { .. }), "{err:?}");
        assert!(root_is_empty(&e.root));
        // The same archive is accepted where the expansion is allowed.
        let lax = ArchiveOptions {
            max_expansion: 10_000,
            ..ArchiveOptions::default()
        };
        assert!(unpack_location(&e.file, &e.root, &lax).is_ok());
    }

    #[test]
    fn named_files_are_checked_before_anything_is_unpacked() {
        let files = location_files("plaza");
        // The photo is missing; the mesh comes first and must not be written.
        let bytes = tar_of(&files[..2]);
        let e = env(&bytes);
        let err = scan(&e.file, &ArchiveOptions::default()).err().expect("refused");
        assert!(
            matches!(&err, ArchiveError::NotALocation(m) if m.contains("images/0000.png")),
            "{err:?}"
        );
    }

    #[test]
    fn folder_names() {
        for ok in ["plaza", "sceaux-2", "a.b_c", "X"] {
            assert!(is_folder_name(ok), "{ok}");
        }
        for bad in ["", ".hidden", "a/b", "..", "a b", &"x".repeat(65), "é"] {
            assert!(!is_folder_name(bad), "{bad}");
        }
    }
}
