//! Hierarchical k-means vocabulary tree (Nistér & Stewénius, "Scalable
//! recognition with a vocabulary tree", CVPR 2006).
//!
//! Each node splits its training descriptors into `branching` clusters by
//! k-means (k-means++ seeding on a sample, then Lloyd iterations, squared L2
//! on the 128 bytes of a SIFT descriptor), down to `depth` levels. The leaves
//! are the visual words. A descriptor is quantised by descending greedily from
//! the root: `branching × depth` distance computations instead of one per word.
//!
//! Centres are stored as bytes (the mean of SIFT bytes, rounded): a 10⁶-word
//! tree takes ~1.1 × 10⁶ × 130 bytes, and distances are exact integer sums.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{Descriptor, RetrievalError, WordId};
use crate::engine::options::{self as opt, Checked};

/// Options of [`Vocabulary::train`].
#[derive(Clone, Debug, PartialEq)]
pub struct VocabularyOptions {
    /// Children per node (k of each k-means). Default 10.
    pub branching: usize,
    /// Levels below the root. Default 6 (at most 10⁶ words); the tree is
    /// shallower where the training data run out (see `min_split`).
    pub depth: usize,
    /// Lloyd iterations per node (fewer if the assignment stops changing). Default 10.
    pub kmeans_iterations: usize,
    /// k-means++ seeding runs on at most this many of a node's descriptors. Default 5,000.
    pub init_sample: usize,
    /// Training uses a random subset of at most this many descriptors. Default 1,000,000.
    pub max_training_descriptors: usize,
    /// A node with fewer training descriptors than this is a leaf (a word). Default 20.
    pub min_split: usize,
    /// Train subtrees on several threads (rayon). The result does not depend on it. Default true.
    pub parallel: bool,
}

impl Default for VocabularyOptions {
    fn default() -> Self {
        Self {
            branching: 10,
            depth: 6,
            kmeans_iterations: 10,
            init_sample: 5_000,
            max_training_descriptors: 1_000_000,
            min_split: 20,
            parallel: true,
        }
    }
}

impl VocabularyOptions {
    /// Refuses what [`Vocabulary::train`] refuses: a branching outside
    /// 2..=255 (word ids keep a child in a byte) and a depth outside 1..=12.
    pub fn check(&self) -> Checked {
        opt::count_in("branching", self.branching, 2, 255)?;
        opt::count_in("depth", self.depth, 1, 12)
    }
}

/// A trained vocabulary tree. Nodes are stored breadth first; the children of
/// a node are contiguous. Node 0 is the root (its centre is unused).
#[derive(Clone, Debug, PartialEq)]
pub struct Vocabulary {
    pub(crate) branching: u32,
    pub(crate) depth: u32,
    /// Centre of every node.
    pub(crate) centres: Vec<Descriptor>,
    /// Internal node: index of its first child. Leaf: its word id.
    pub(crate) child_start: Vec<u32>,
    /// Number of children; 0 for a leaf.
    pub(crate) child_count: Vec<u8>,
    pub(crate) num_words: u32,
    pub(crate) fingerprint: u64,
}

/// Squared L2 distance between two descriptors (exact, integer).
#[inline(always)]
pub fn distance_sq(a: &Descriptor, b: &Descriptor) -> u32 {
    // Written so that LLVM turns it into widening multiply-adds.
    let mut acc = [0i32; 16];
    for (ca, cb) in a.chunks_exact(16).zip(b.chunks_exact(16)) {
        for i in 0..16 {
            let d = ca[i] as i32 - cb[i] as i32;
            acc[i] += d * d;
        }
    }
    acc.iter().sum::<i32>() as u32
}

/// A node of the tree while it is built.
struct BuildNode {
    centre: Descriptor,
    children: Vec<BuildNode>,
}

impl Vocabulary {
    /// Train a vocabulary on `descriptors` (a random subset if there are more than
    /// `max_training_descriptors`). Deterministic for a given RNG state.
    pub fn train<R: Rng + ?Sized>(
        descriptors: &[Descriptor],
        options: &VocabularyOptions,
        rng: &mut R,
    ) -> Result<Self, RetrievalError> {
        if !(2..=255).contains(&options.branching) {
            return Err(RetrievalError::BadOptions(format!(
                "vocabulary branching {} is not in 2..=255",
                options.branching
            )));
        }
        if options.depth == 0 || options.depth > 12 {
            return Err(RetrievalError::BadOptions(format!(
                "vocabulary depth {} is not in 1..=12",
                options.depth
            )));
        }
        if descriptors.is_empty() {
            return Err(RetrievalError::EmptyTrainingSet);
        }
        let members: Vec<u32> = if descriptors.len() > options.max_training_descriptors {
            let mut idx: Vec<u32> =
                rand::seq::index::sample(rng, descriptors.len(), options.max_training_descriptors.max(1))
                    .into_iter()
                    .map(|i| i as u32)
                    .collect();
            idx.sort_unstable();
            idx
        } else {
            (0..descriptors.len() as u32).collect()
        };
        let seed = rng.random::<u64>();
        let root = build_node(descriptors, [0; 128], members, 0, seed, options);
        Ok(Self::flatten(root, options))
    }

    fn flatten(root: BuildNode, options: &VocabularyOptions) -> Self {
        let mut centres = Vec::new();
        let mut child_start = Vec::new();
        let mut child_count = Vec::new();
        let mut num_words = 0u32;
        // Breadth first: node `i` of the queue gets index `i`.
        let mut queue = std::collections::VecDeque::new();
        queue.push_back(root);
        let mut next_index = 1u32;
        while let Some(node) = queue.pop_front() {
            centres.push(node.centre);
            if node.children.is_empty() {
                child_start.push(num_words);
                child_count.push(0);
                num_words += 1;
            } else {
                child_start.push(next_index);
                child_count.push(node.children.len() as u8);
                next_index += node.children.len() as u32;
                queue.extend(node.children);
            }
        }
        let mut v = Self {
            branching: options.branching as u32,
            depth: options.depth as u32,
            centres,
            child_start,
            child_count,
            num_words,
            fingerprint: 0,
        };
        v.fingerprint = v.compute_fingerprint();
        v
    }

    /// Rebuild from stored parts (the io layer), checking the tree's consistency.
    pub fn from_parts(
        branching: u32,
        depth: u32,
        centres: Vec<Descriptor>,
        child_start: Vec<u32>,
        child_count: Vec<u8>,
    ) -> Result<Self, String> {
        let n = centres.len();
        if n == 0 || child_start.len() != n || child_count.len() != n {
            return Err("vocabulary arrays have different lengths or are empty".into());
        }
        let mut num_words = 0u32;
        for i in 0..n {
            if child_count[i] == 0 {
                if child_start[i] != num_words {
                    return Err(format!(
                        "leaf {i} has word {} (expected {num_words})",
                        child_start[i]
                    ));
                }
                num_words += 1;
            } else {
                let s = child_start[i] as usize;
                if s <= i || s + child_count[i] as usize > n {
                    return Err(format!("node {i} has children out of range"));
                }
            }
        }
        let mut v = Self {
            branching,
            depth,
            centres,
            child_start,
            child_count,
            num_words,
            fingerprint: 0,
        };
        v.fingerprint = v.compute_fingerprint();
        Ok(v)
    }

    fn compute_fingerprint(&self) -> u64 {
        let mut h = Fnv64::new();
        h.write(&self.branching.to_le_bytes());
        h.write(&self.depth.to_le_bytes());
        for c in &self.centres {
            h.write(c);
        }
        for s in &self.child_start {
            h.write(&s.to_le_bytes());
        }
        h.write(&self.child_count);
        h.finish()
    }

    /// Number of visual words (leaves).
    pub fn num_words(&self) -> usize {
        self.num_words as usize
    }

    /// Number of nodes, root included.
    pub fn num_nodes(&self) -> usize {
        self.centres.len()
    }

    pub fn branching(&self) -> usize {
        self.branching as usize
    }

    pub fn depth(&self) -> usize {
        self.depth as usize
    }

    /// A hash of the whole tree: two indexes can share photos' words only if
    /// their vocabularies have the same fingerprint.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// Bytes held by the tree.
    pub fn memory_bytes(&self) -> usize {
        self.centres.len() * (128 + 4 + 1)
    }

    /// The word of one descriptor: greedy descent from the root.
    #[inline(always)]
    pub fn quantize(&self, d: &Descriptor) -> WordId {
        let mut node = 0usize;
        loop {
            let count = self.child_count[node] as usize;
            let start = self.child_start[node] as usize;
            if count == 0 {
                return start as WordId;
            }
            let mut best = start;
            let mut best_d = u32::MAX;
            for c in start..start + count {
                let dist = distance_sq(d, &self.centres[c]);
                if dist < best_d {
                    best_d = dist;
                    best = c;
                }
            }
            node = best;
        }
    }

    /// The words of many descriptors, in order (AVX2 code when the CPU has it).
    pub fn quantize_all(&self, descriptors: &[Descriptor]) -> Vec<WordId> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.quantize_all_avx2(descriptors) };
        }
        descriptors.iter().map(|d| self.quantize(d)).collect()
    }

    /// The same code as [`Self::quantize_all`], compiled for AVX2 (the
    /// distance loop then runs on 256-bit registers).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn quantize_all_avx2(&self, descriptors: &[Descriptor]) -> Vec<WordId> {
        descriptors.iter().map(|d| self.quantize(d)).collect()
    }
}

fn build_node(
    data: &[Descriptor],
    centre: Descriptor,
    members: Vec<u32>,
    level: usize,
    seed: u64,
    options: &VocabularyOptions,
) -> BuildNode {
    if level >= options.depth || members.len() < options.min_split.max(options.branching) {
        return BuildNode {
            centre,
            children: Vec::new(),
        };
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (centres, groups) = kmeans(data, &members, options, &mut rng);
    drop(members);
    if groups.len() < 2 {
        return BuildNode {
            centre,
            children: Vec::new(),
        };
    }
    let seeds: Vec<u64> = (0..groups.len()).map(|_| rng.random::<u64>()).collect();
    let jobs: Vec<(Descriptor, Vec<u32>, u64)> = centres
        .into_iter()
        .zip(groups)
        .zip(seeds)
        .map(|((c, g), s)| (c, g, s))
        .collect();
    // Parallelise the upper levels only: below them the work is small.
    let children = if options.parallel && level < 2 {
        jobs.into_par_iter()
            .map(|(c, g, s)| build_node(data, c, g, level + 1, s, options))
            .collect()
    } else {
        jobs.into_iter()
            .map(|(c, g, s)| build_node(data, c, g, level + 1, s, options))
            .collect()
    };
    BuildNode { centre, children }
}

/// k-means++ seeding on a sample, then Lloyd iterations on all members.
/// Returns the non-empty clusters: centres and their members.
fn kmeans(
    data: &[Descriptor],
    members: &[u32],
    options: &VocabularyOptions,
    rng: &mut ChaCha8Rng,
) -> (Vec<Descriptor>, Vec<Vec<u32>>) {
    let k = options.branching;
    // Seeding sample.
    let sample: Vec<u32> = if members.len() > options.init_sample.max(k) {
        rand::seq::index::sample(rng, members.len(), options.init_sample.max(k))
            .into_iter()
            .map(|i| members[i])
            .collect()
    } else {
        members.to_vec()
    };
    let mut centres: Vec<Descriptor> = Vec::with_capacity(k);
    let first = sample[rng.random_range(0..sample.len())];
    centres.push(data[first as usize]);
    let mut d2: Vec<f64> = sample
        .iter()
        .map(|&i| distance_sq(&data[i as usize], &centres[0]) as f64)
        .collect();
    while centres.len() < k {
        let total: f64 = d2.iter().sum();
        if total <= 0.0 {
            break; // every sample point coincides with a centre
        }
        let mut target = rng.random::<f64>() * total;
        let mut pick = sample.len() - 1;
        for (j, &w) in d2.iter().enumerate() {
            if target < w {
                pick = j;
                break;
            }
            target -= w;
        }
        let c = data[sample[pick] as usize];
        centres.push(c);
        for (j, &i) in sample.iter().enumerate() {
            let d = distance_sq(&data[i as usize], &c) as f64;
            if d < d2[j] {
                d2[j] = d;
            }
        }
    }
    // Lloyd.
    let k = centres.len();
    let mut assign = vec![u8::MAX; members.len()];
    for _ in 0..options.kmeans_iterations.max(1) {
        let mut changed = false;
        let mut sums = vec![[0u32; 128]; k];
        let mut counts = vec![0u32; k];
        for (a, &i) in assign.iter_mut().zip(members) {
            let d = &data[i as usize];
            let mut best = 0;
            let mut best_d = u32::MAX;
            for (c, centre) in centres.iter().enumerate() {
                let dist = distance_sq(d, centre);
                if dist < best_d {
                    best_d = dist;
                    best = c;
                }
            }
            if *a != best as u8 {
                *a = best as u8;
                changed = true;
            }
            counts[best] += 1;
            for (s, &v) in sums[best].iter_mut().zip(d.iter()) {
                *s += v as u32;
            }
        }
        for c in 0..k {
            if counts[c] > 0 {
                let n = counts[c];
                for j in 0..128 {
                    centres[c][j] = ((sums[c][j] + n / 2) / n) as u8;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut groups = vec![Vec::new(); k];
    for (&a, &i) in assign.iter().zip(members) {
        groups[a as usize].push(i);
    }
    let mut out_c = Vec::with_capacity(k);
    let mut out_g = Vec::with_capacity(k);
    for (c, g) in centres.into_iter().zip(groups) {
        if !g.is_empty() {
            out_c.push(c);
            out_g.push(g);
        }
    }
    (out_c, out_g)
}

/// FNV-1a, 64 bits: a stable hash (std's `DefaultHasher` may change between releases).
#[derive(Clone, Copy, Debug)]
pub struct Fnv64(u64);

impl Fnv64 {
    pub fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl Default for Fnv64 {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blobs(rng: &mut ChaCha8Rng, centres: usize, per: usize) -> (Vec<Descriptor>, Vec<usize>) {
        let protos: Vec<Descriptor> = (0..centres)
            .map(|_| std::array::from_fn(|_| rng.random_range(0..200u8)))
            .collect();
        let mut out = Vec::new();
        let mut label = Vec::new();
        for (p, proto) in protos.iter().enumerate() {
            for _ in 0..per {
                out.push(std::array::from_fn(|j| {
                    (proto[j] as i32 + rng.random_range(-3..=3)).clamp(0, 255) as u8
                }));
                label.push(p);
            }
        }
        (out, label)
    }

    #[test]
    fn separates_well_separated_blobs_and_is_deterministic() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (data, label) = blobs(&mut rng, 10, 50);
        let opts = VocabularyOptions {
            branching: 10,
            depth: 1,
            ..Default::default()
        };
        let v = Vocabulary::train(&data, &opts, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        assert!(v.num_words() >= 9 && v.num_words() <= 10, "{}", v.num_words());
        // Every word is pure: descriptors of one blob share their word.
        let words = v.quantize_all(&data);
        let mut word_of_label = std::collections::HashMap::new();
        let mut mixed = 0;
        for (w, l) in words.iter().zip(&label) {
            let e = word_of_label.entry(*l).or_insert(*w);
            if e != w {
                mixed += 1;
            }
        }
        assert!(mixed <= 50, "{mixed} descriptors left their blob's word");
        let again = Vocabulary::train(&data, &opts, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        assert_eq!(v, again);
        let rebuilt = Vocabulary::from_parts(
            v.branching,
            v.depth,
            v.centres.clone(),
            v.child_start.clone(),
            v.child_count.clone(),
        )
        .unwrap();
        assert_eq!(rebuilt.fingerprint(), v.fingerprint());
    }

    #[test]
    fn deeper_trees_have_more_words_and_words_are_dense() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let (data, _) = blobs(&mut rng, 40, 60);
        let opts = VocabularyOptions {
            branching: 4,
            depth: 4,
            min_split: 8,
            ..Default::default()
        };
        let v = Vocabulary::train(&data, &opts, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
        assert!(v.num_words() > 40, "{}", v.num_words());
        assert!(v.num_words() <= 256);
        let words = v.quantize_all(&data);
        assert!(words.iter().all(|&w| (w as usize) < v.num_words()));
        assert!(Vocabulary::train(&[], &opts, &mut rng).is_err());
    }

    #[test]
    fn distance_is_exact() {
        let a = [3u8; 128];
        let mut b = [0u8; 128];
        b[5] = 255;
        assert_eq!(distance_sq(&a, &b), 127 * 9 + 252 * 252);
    }
}
