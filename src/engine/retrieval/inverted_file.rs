//! Inverted file with tf-idf weights (Sivic & Zisserman 2003; Nistér &
//! Stewénius 2006), scored as the cosine of L2-normalised BoW vectors.
//!
//! For word `w` the list holds one posting per photo that contains `w`: the
//! photo's slot and its term count `tf` packed in a `u32` (24 bits of slot, 8
//! bits of count, saturating at 255): 4 bytes per distinct word of a photo.
//! The document frequency of `w` is the list's length, so it is always exact.
//!
//! Weights: `idf(w) = ln(N / df(w))` with `N` the number of indexed photos; a
//! photo's vector is `tf · idf`, a query's too. The score of photo `d` for
//! query `q` is `Σ_w q_w d_w / (‖q‖ ‖d‖)`, accumulated by walking only the
//! lists of the query's words. idf is computed from the live counts at query
//! time, so it is never stale. Only the photos' norms `‖d‖` depend on every
//! idf; they are recomputed for all photos (one pass over the postings) when
//! `N` has moved by more than `renormalize_after` (a fraction) since the last
//! recomputation. In between, an added photo's norm uses the current idf and
//! older norms lag a little: a uniform-ish rescaling that barely moves ranks.

use super::{RetrievalError, WordId};
use crate::engine::options::{self as opt, Checked};

/// Largest slot a posting can hold.
pub const MAX_SLOTS: usize = 1 << 24;
const SLOT_MASK: u32 = (1 << 24) - 1;

#[inline]
fn pack(slot: u32, tf: u32) -> u32 {
    slot | (tf.min(255) << 24)
}

#[inline]
fn unpack(p: u32) -> (u32, u32) {
    (p & SLOT_MASK, p >> 24)
}

/// Options of [`InvertedFile`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvertedFileOptions {
    /// Recompute every photo's norm once the number of photos has changed by
    /// more than this fraction since the last recomputation. Default 0.1.
    pub renormalize_after: f64,
}

impl Default for InvertedFileOptions {
    fn default() -> Self {
        Self {
            renormalize_after: 0.1,
        }
    }
}

impl InvertedFileOptions {
    /// Refuses a negative or NaN fraction.
    pub fn check(&self) -> Checked {
        opt::non_negative("renormalize_after", self.renormalize_after)
    }
}

/// The inverted file over photo slots `0..num_slots()`; removed slots stay empty.
#[derive(Clone, Debug, PartialEq)]
pub struct InvertedFile {
    pub(crate) options: InvertedFileOptions,
    /// Per word: packed postings, slots ascending.
    pub(crate) lists: Vec<Vec<u32>>,
    /// Per slot: norm of its tf-idf vector (0 for a removed or empty photo).
    pub(crate) norms: Vec<f32>,
    /// Per slot: still indexed.
    pub(crate) alive: Vec<bool>,
    pub(crate) num_alive: u32,
    /// `num_alive` when all norms were last recomputed.
    pub(crate) normalized_at: u32,
}

/// Term counts of a list of words: `(word, count)` sorted by word.
pub fn term_counts(words: &[WordId]) -> Vec<(WordId, u32)> {
    let mut sorted = words.to_vec();
    sorted.sort_unstable();
    let mut out: Vec<(WordId, u32)> = Vec::new();
    for w in sorted {
        match out.last_mut() {
            Some((lw, c)) if *lw == w => *c += 1,
            _ => out.push((w, 1)),
        }
    }
    out
}

impl InvertedFile {
    pub fn new(num_words: usize, options: InvertedFileOptions) -> Self {
        Self {
            options,
            lists: vec![Vec::new(); num_words],
            norms: Vec::new(),
            alive: Vec::new(),
            num_alive: 0,
            normalized_at: 0,
        }
    }

    pub fn num_words(&self) -> usize {
        self.lists.len()
    }

    /// Slots ever allocated (removed ones included).
    pub fn num_slots(&self) -> usize {
        self.alive.len()
    }

    /// Photos indexed now.
    pub fn num_photos(&self) -> usize {
        self.num_alive as usize
    }

    pub fn is_alive(&self, slot: u32) -> bool {
        self.alive.get(slot as usize).copied().unwrap_or(false)
    }

    pub fn num_postings(&self) -> usize {
        self.lists.iter().map(Vec::len).sum()
    }

    /// Bytes held (capacity of the lists, their headers, per-slot arrays).
    pub fn memory_bytes(&self) -> usize {
        self.lists.iter().map(|l| l.capacity() * 4).sum::<usize>()
            + self.lists.len() * std::mem::size_of::<Vec<u32>>()
            + self.norms.capacity() * 4
            + self.alive.capacity()
    }

    /// Release spare capacity (after a bulk build).
    pub fn shrink_to_fit(&mut self) {
        for l in &mut self.lists {
            l.shrink_to_fit();
        }
    }

    #[inline]
    fn idf(&self, df: usize) -> f32 {
        if df == 0 {
            0.0
        } else {
            (self.num_alive as f32 / df as f32).ln()
        }
    }

    /// Index a photo's words in a new slot; returns the slot. Norms are
    /// refreshed per [`InvertedFileOptions::renormalize_after`].
    pub fn add(&mut self, words: &[WordId]) -> Result<u32, RetrievalError> {
        let slot = self.push(words)?;
        self.maybe_renormalize();
        if self.normalized_at != self.num_alive {
            self.norms[slot as usize] = self.norm_of_slot_words(&term_counts(words));
        }
        Ok(slot)
    }

    /// Index many photos, then recompute all norms once. Returns their slots.
    pub fn add_many<'a>(
        &mut self,
        photos: impl IntoIterator<Item = &'a [WordId]>,
    ) -> Result<Vec<u32>, RetrievalError> {
        let mut slots = Vec::new();
        for words in photos {
            slots.push(self.push(words)?);
        }
        self.renormalize();
        Ok(slots)
    }

    fn push(&mut self, words: &[WordId]) -> Result<u32, RetrievalError> {
        let slot = self.alive.len();
        if slot >= MAX_SLOTS {
            return Err(RetrievalError::TooManyPhotos { max: MAX_SLOTS });
        }
        let counts = term_counts(words);
        if let Some(&(w, _)) = counts.last()
            && w as usize >= self.lists.len()
        {
            return Err(RetrievalError::WordOutOfRange {
                word: w,
                num_words: self.lists.len(),
            });
        }
        for (w, tf) in counts {
            self.lists[w as usize].push(pack(slot as u32, tf));
        }
        self.alive.push(true);
        self.norms.push(0.0);
        self.num_alive += 1;
        Ok(slot as u32)
    }

    fn norm_of_slot_words(&self, counts: &[(WordId, u32)]) -> f32 {
        counts
            .iter()
            .map(|&(w, tf)| {
                let x = tf.min(255) as f32 * self.idf(self.lists[w as usize].len());
                x * x
            })
            .sum::<f32>()
            .sqrt()
    }

    /// Remove a photo: one pass over all postings (O(postings)); its slot is not reused.
    /// Returns false if the slot was not indexed.
    pub fn remove(&mut self, slot: u32) -> bool {
        if !self.is_alive(slot) {
            return false;
        }
        for l in &mut self.lists {
            if let Ok(pos) = l.binary_search_by_key(&slot, |&p| p & SLOT_MASK) {
                l.remove(pos);
            }
        }
        self.alive[slot as usize] = false;
        self.norms[slot as usize] = 0.0;
        self.num_alive -= 1;
        self.maybe_renormalize();
        true
    }

    fn maybe_renormalize(&mut self) {
        let at = self.normalized_at as f64;
        let now = self.num_alive as f64;
        if (now - at).abs() > self.options.renormalize_after * at {
            self.renormalize();
        }
    }

    /// Recompute every photo's norm with the current idf.
    pub fn renormalize(&mut self) {
        let mut sq = vec![0f32; self.alive.len()];
        for l in &self.lists {
            let idf = self.idf(l.len());
            if idf == 0.0 {
                continue;
            }
            for &p in l {
                let (slot, tf) = unpack(p);
                let x = tf as f32 * idf;
                sq[slot as usize] += x * x;
            }
        }
        self.norms = sq.into_iter().map(f32::sqrt).collect();
        self.normalized_at = self.num_alive;
    }

    /// Cosine similarity of the query's words with every indexed photo; the
    /// `top` best `(slot, score)`, best first (ties by slot), scores > 0 only.
    /// Slots for which `exclude` is true are skipped.
    pub fn score(&self, words: &[WordId], top: usize, exclude: &dyn Fn(u32) -> bool) -> Vec<(u32, f32)> {
        let mut acc = vec![0f32; self.alive.len()];
        let mut q_norm_sq = 0f32;
        for (w, tf) in term_counts(words) {
            let Some(list) = self.lists.get(w as usize) else {
                continue;
            };
            let idf = self.idf(list.len());
            if idf == 0.0 {
                continue;
            }
            let qw = tf as f32 * idf;
            q_norm_sq += qw * qw;
            let f = qw * idf;
            for &p in list {
                let (slot, dtf) = unpack(p);
                acc[slot as usize] += f * dtf as f32;
            }
        }
        if q_norm_sq == 0.0 {
            return Vec::new();
        }
        let q_norm = q_norm_sq.sqrt();
        let mut hits: Vec<(u32, f32)> = acc
            .iter()
            .enumerate()
            .filter(|&(s, &a)| a > 0.0 && self.norms[s] > 0.0 && !exclude(s as u32))
            .map(|(s, &a)| (s as u32, (a / (q_norm * self.norms[s])).min(1.0)))
            .collect();
        let better = |a: &(u32, f32), b: &(u32, f32)| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0));
        if hits.len() > top {
            if top == 0 {
                return Vec::new();
            }
            hits.select_nth_unstable_by(top - 1, better);
            hits.truncate(top);
        }
        hits.sort_unstable_by(better);
        hits
    }

    /// Check stored parts (the io layer) for consistency.
    pub(crate) fn validate(&self) -> Result<(), String> {
        let n = self.alive.len();
        if self.norms.len() != n {
            return Err("norms and slots differ in length".into());
        }
        if self.alive.iter().filter(|&&a| a).count() != self.num_alive as usize {
            return Err("live photo count disagrees with the slots".into());
        }
        for (w, l) in self.lists.iter().enumerate() {
            let mut last = None;
            for &p in l {
                let (slot, tf) = unpack(p);
                if slot as usize >= n || !self.alive[slot as usize] || tf == 0 {
                    return Err(format!(
                        "word {w}: a posting names a bad slot {slot} or count {tf}"
                    ));
                }
                if last.is_some_and(|s| s >= slot) {
                    return Err(format!("word {w}: postings are not in slot order"));
                }
                last = Some(slot);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no(_: u32) -> bool {
        false
    }

    #[test]
    fn scores_are_cosines_of_tf_idf_vectors() {
        let mut inv = InvertedFile::new(10, InvertedFileOptions::default());
        let photos: Vec<Vec<WordId>> = vec![vec![0, 1, 2, 2], vec![2, 3, 4], vec![5, 6, 7], vec![0, 1, 9]];
        inv.add_many(photos.iter().map(|p| p.as_slice())).unwrap();
        // Brute-force cosine.
        let n = photos.len() as f32;
        let df = |w: WordId| photos.iter().filter(|p| p.contains(&w)).count() as f32;
        let vec_of = |ws: &[WordId]| {
            let mut v = [0f32; 10];
            for &w in ws {
                if df(w) > 0.0 {
                    v[w as usize] += (n / df(w)).ln();
                }
            }
            v
        };
        let q = [0u32, 1, 2, 8];
        let qv = vec_of(&q);
        let got = inv.score(&q, 10, &no);
        for (slot, s) in &got {
            let dv = vec_of(&photos[*slot as usize]);
            let dot: f32 = qv.iter().zip(&dv).map(|(a, b)| a * b).sum();
            let nq = qv.iter().map(|a| a * a).sum::<f32>().sqrt();
            let nd = dv.iter().map(|a| a * a).sum::<f32>().sqrt();
            assert!(
                (dot / (nq * nd) - s).abs() < 1e-5,
                "{slot}: {s} vs {}",
                dot / (nq * nd)
            );
        }
        assert_eq!(got[0].0, 0);
        assert!(got.iter().all(|&(s, _)| s != 2), "photo 2 shares no word");
        assert_eq!(inv.score(&q, 1, &no).len(), 1);
        assert!(inv.score(&q, 10, &|s| s == 0).iter().all(|&(s, _)| s != 0));
    }

    #[test]
    fn add_and_remove_keep_lists_consistent() {
        let mut inv = InvertedFile::new(6, InvertedFileOptions::default());
        let a = inv.add(&[0, 1]).unwrap();
        let b = inv.add(&[1, 2, 3]).unwrap();
        let c = inv.add(&[3, 4, 5]).unwrap();
        inv.validate().unwrap();
        assert_eq!(inv.score(&[4, 5], 5, &no)[0].0, c);
        assert!(inv.remove(c));
        assert!(!inv.remove(c));
        inv.validate().unwrap();
        assert!(inv.score(&[4, 5], 5, &no).is_empty());
        assert_eq!(inv.num_photos(), 2);
        assert_eq!(inv.score(&[0], 5, &no)[0].0, a);
        let _ = b;
        assert!(inv.add(&[6]).is_err(), "word out of range");
    }
}
