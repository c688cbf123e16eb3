//! The Rust half of `bench/retrieval` (run that script, not this directly).
//!
//! What it measures, exactly:
//! - Synthetic sites (`engine::retrieval::synthetic`, seeded): 10 "indexed"
//!   sites × 100 support photos at random places on each site's ring, plus 10
//!   "pool" sites × 100 photos used only to grow the index; 30 query photos
//!   (3 per indexed site, fresh noise, random places).
//! - One vocabulary (branching 10, depth 6) trained on ≤ 1 M descriptors sampled
//!   from all synthetic photos and the real photos; cached in bench/out/.
//! - Query time = quantise the query's descriptors + score every indexed photo
//!   through the inverted lists + take the best 50, on one thread, median over
//!   the queries, against indexes of 1k photos (the indexed sites), 10k and 100k
//!   photos (the 1k plus replicas of pool photos: each pool photo's bag of words
//!   with every word kept with probability 0.8, otherwise replaced by a word
//!   drawn from the pool's word frequencies; replicas are tagged with 100
//!   distractor locations). Re-ranking time (ratio-test matching of the 50
//!   shortlisted photos, one thread) is reported beside it, not in the goal.
//! - Memory per photo = (inverted file + tags) / photos at 100k, after
//!   shrink_to_fit; the vocabulary is shared and reported on its own.
//! - Recall = share of queries for which the selected 15 (tf-idf shortlist of
//!   50 re-ranked by ratio-test matches, top 15) contain all of the top 5 of an
//!   exhaustive ranking by ratio-test matches (Lowe 0.8) against every photo of
//!   the query's own site (other sites share no 3D point with it), counting only
//!   photos with at least 12 matches (the selection threshold: weaker ones are
//!   noise and would be pruned anyway); the strict variant (any count) and the
//!   tf-idf top 15 without re-ranking are printed too. At 10k/100k the tf-idf
//!   top 15 recall is measured again against the grown index.
//! - Real data (../shared/data, SIFT by OpenCV until the project's SIFT lands):
//!   sceaux (10) + fountain (33) indexed with the 1k synthetic photos as
//!   distractors; each real photo is a query with itself excluded (leave one
//!   out); exhaustive ranking over the other real photos.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use gail::engine::retrieval::synthetic::{Site, SiteModel, prototypes};
use gail::engine::retrieval::*;
use gail::io::retrieval_cache::{cache_key, read_vocabulary, write_vocabulary};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SITES: usize = 10;
const POOL_SITES: usize = 10;
const PHOTOS_PER_SITE: usize = 100;
const QUERIES_PER_SITE: usize = 3;
const SHORTLIST: usize = 50;
const K: usize = 15;
const TOP: usize = 5;
const MIN_MATCHES: usize = 12;

struct Photo {
    location: String,
    name: String,
    descriptors: Vec<Descriptor>,
}

fn read_real(path: &Path) -> anyhow::Result<Vec<Photo>> {
    let data = std::fs::read(path).with_context(|| format!("{}", path.display()))?;
    let mut pos = 0;
    let u32_at = |pos: &mut usize| {
        let v = u32::from_le_bytes(data[*pos..*pos + 4].try_into().unwrap());
        *pos += 4;
        v as usize
    };
    let n = u32_at(&mut pos);
    let mut out = Vec::new();
    for _ in 0..n {
        let mut s = [String::new(), String::new()];
        for x in &mut s {
            let l = u32_at(&mut pos);
            *x = String::from_utf8(data[pos..pos + l].to_vec())?;
            pos += l;
        }
        let c = u32_at(&mut pos);
        let descriptors = data[pos..pos + c * 128]
            .chunks_exact(128)
            .map(|d| d.try_into().unwrap())
            .collect();
        pos += c * 128;
        let [location, name] = s;
        out.push(Photo {
            location,
            name,
            descriptors,
        });
    }
    Ok(out)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

/// CPU time of this thread, ns (Linux: /proc/thread-self/schedstat), so that
/// other processes on a shared machine do not inflate the figure.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Exhaustive ranking: ratio-test matches of `query` to each candidate, best first.
fn exhaustive(query: &RatioTestSet, candidates: &[(PhotoId, &RatioTestSet)]) -> Vec<(PhotoId, usize)> {
    let mut r: Vec<(PhotoId, usize)> = candidates
        .iter()
        .map(|(id, c)| (*id, ratio_test_matches(query, c, &RatioTestOptions::default())))
        .collect();
    r.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    r
}

#[derive(Default)]
struct Recall {
    queries: usize,
    strict_all: usize,
    useful_all: usize,
    bow_useful_all: usize,
    useful_fraction: f64,
}

impl Recall {
    fn add(&mut self, truth: &[(PhotoId, usize)], selected: &[PhotoId], bow15: &[PhotoId]) {
        self.queries += 1;
        let strict: Vec<PhotoId> = truth.iter().take(TOP).map(|t| t.0).collect();
        let useful: Vec<PhotoId> = truth
            .iter()
            .take(TOP)
            .filter(|t| t.1 >= MIN_MATCHES)
            .map(|t| t.0)
            .collect();
        self.strict_all += strict.iter().all(|p| selected.contains(p)) as usize;
        self.useful_all += useful.iter().all(|p| selected.contains(p)) as usize;
        self.bow_useful_all += useful.iter().all(|p| bow15.contains(p)) as usize;
        self.useful_fraction += if useful.is_empty() {
            1.0
        } else {
            useful.iter().filter(|p| selected.contains(p)).count() as f64 / useful.len() as f64
        };
    }
    fn rate(&self) -> f64 {
        self.useful_all as f64 / self.queries.max(1) as f64
    }
    fn print(&self, what: &str) {
        let q = self.queries.max(1) as f64;
        println!(
            "recall {what}: {} queries; selected 15 hold the exhaustive top {TOP} (≥{MIN_MATCHES} matches): {:.3} \
             (mean share {:.3}); strict top {TOP} (any count): {:.3}; tf-idf top 15 alone: {:.3}",
            self.queries,
            self.useful_all as f64 / q,
            self.useful_fraction / q,
            self.strict_all as f64 / q,
            self.bow_useful_all as f64 / q,
        );
    }
}

fn main() -> anyhow::Result<()> {
    let out = PathBuf::from("bench/out");
    std::fs::create_dir_all(&out)?;
    let total = Instant::now();
    let real_path = out.join("real_sift.bin");
    let real = if real_path.exists() {
        read_real(&real_path)?
    } else {
        println!(
            "no {} (OpenCV SIFT of ../shared/data): real-data part skipped",
            real_path.display()
        );
        Vec::new()
    };

    // Synthetic sites.
    let t = Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let protos = prototypes(200, &mut rng);
    let model = SiteModel::default();
    let sites: Vec<Site> = (0..SITES + POOL_SITES)
        .map(|_| Site::generate(model, &protos, &mut rng))
        .collect();
    let mut photos: Vec<Photo> = Vec::new();
    let mut centres: Vec<f64> = Vec::new();
    for (s, site) in sites.iter().enumerate() {
        for i in 0..PHOTOS_PER_SITE {
            let c = rng.random::<f64>();
            photos.push(Photo {
                location: format!("site{s:02}"),
                name: format!("{i:03}"),
                descriptors: site.photo(c, &mut rng).0,
            });
            centres.push(c);
        }
    }
    let queries: Vec<(usize, Vec<Descriptor>)> = (0..SITES)
        .flat_map(|s| (0..QUERIES_PER_SITE).map(move |_| s))
        .map(|s| (s, sites[s].photo(rng.random::<f64>(), &mut rng).0))
        .collect();
    let mean_desc = photos.iter().map(|p| p.descriptors.len()).sum::<usize>() as f64 / photos.len() as f64;
    println!(
        "synthetic: {} sites x {PHOTOS_PER_SITE} photos, {mean_desc:.0} descriptors per photo, {} queries ({:.1} s)",
        SITES + POOL_SITES,
        queries.len(),
        t.elapsed().as_secs_f64()
    );

    // Vocabulary (cached).
    let vopts = VocabularyOptions::default();
    let key = cache_key([
        format!("{vopts:?} sites{SITES}+{POOL_SITES}x{PHOTOS_PER_SITE} seed2026 v1").as_bytes(),
        &(real.iter().map(|p| p.descriptors.len()).sum::<usize>() as u64).to_le_bytes(),
    ]);
    let vocab_path = out.join("vocabulary.bin");
    let vocabulary = match read_vocabulary(&vocab_path) {
        Ok((v, k)) if k == key => {
            println!("vocabulary: cached {}", vocab_path.display());
            v
        }
        _ => {
            let training: Vec<Descriptor> = photos
                .iter()
                .chain(&real)
                .flat_map(|p| p.descriptors.iter().copied())
                .collect();
            let t = Instant::now();
            let v = Vocabulary::train(&training, &vopts, &mut ChaCha8Rng::seed_from_u64(1))?;
            println!(
                "vocabulary: trained on {} of {} descriptors in {:.1} s (2 threads)",
                vopts.max_training_descriptors.min(training.len()),
                training.len(),
                t.elapsed().as_secs_f64()
            );
            write_vocabulary(&vocab_path, &v, key)?;
            v
        }
    };
    println!(
        "vocabulary: {} words, {} nodes, branching {}, depth {}, {:.1} MB",
        vocabulary.num_words(),
        vocabulary.num_nodes(),
        vocabulary.branching(),
        vocabulary.depth(),
        vocabulary.memory_bytes() as f64 / 1e6
    );
    let vocabulary = Arc::new(vocabulary);

    // Quantise.
    let t = Instant::now();
    let words: Vec<Vec<WordId>> = photos
        .iter()
        .map(|p| vocabulary.quantize_all(&p.descriptors))
        .collect();
    println!(
        "quantised {} descriptors in {:.1} s",
        photos.iter().map(|p| p.descriptors.len()).sum::<usize>(),
        t.elapsed().as_secs_f64()
    );

    // The 1k index: the indexed sites.
    let n_indexed = SITES * PHOTOS_PER_SITE;
    let mut index = RetrievalIndex::new(vocabulary.clone(), InvertedFileOptions::default());
    let locs: Vec<LocationId> = (0..SITES)
        .map(|s| index.location(&format!("site{s:02}")))
        .collect();
    index.add_photos_words((0..n_indexed).map(|i| {
        (
            locs[i / PHOTOS_PER_SITE],
            photos[i].name.clone(),
            words[i].as_slice(),
        )
    }))?;
    let prepared: Vec<RatioTestSet> = photos[..n_indexed]
        .iter()
        .map(|p| RatioTestSet::new(&p.descriptors))
        .collect();

    // Recall and re-ranking on the 1k index.
    let sel_opts = SelectionOptions {
        shortlist: SHORTLIST,
        k: K,
        parallel_rerank: false,
        ..Default::default()
    };
    let mut recall = Recall::default();
    let mut rerank_ms = Vec::new();
    let mut exhaustive_ms = Vec::new();
    let mut right_location = 0;
    let mut truths: Vec<Vec<(PhotoId, usize)>> = Vec::new();
    for (s, q) in &queries {
        let qset = RatioTestSet::new(q);
        let own: Vec<(PhotoId, &RatioTestSet)> = (s * PHOTOS_PER_SITE..(s + 1) * PHOTOS_PER_SITE)
            .map(|i| (PhotoId(i as u32), &prepared[i]))
            .collect();
        let t = Instant::now();
        let truth = exhaustive(&qset, &own);
        exhaustive_ms.push(ms(t));
        let rerank = |p: PhotoId| {
            ratio_test_matches(&qset, &prepared[p.0 as usize], &RatioTestOptions::default()) as f64
        };
        let t = Instant::now();
        let sel = index.select(q, &[], &sel_opts, Some(&rerank));
        rerank_ms.push(ms(t));
        let selected: Vec<PhotoId> = sel.neighbours.iter().map(|c| c.photo).collect();
        let bow15: Vec<PhotoId> = index.query(q, K, &[]).into_iter().map(|(p, _)| p).collect();
        recall.add(&truth, &selected, &bow15);
        truths.push(truth);
        right_location += (sel.selected().map(|x| x.location) == Some(locs[*s])) as usize;
    }
    recall.print("synthetic, 1k index");
    println!(
        "selection on synthetic queries: right location {right_location}/{}; select() with re-ranking of {SHORTLIST} \
         (one thread) median {:.0} ms; exhaustive matching against one site's {PHOTOS_PER_SITE} photos median {:.0} ms",
        queries.len(),
        median(&mut rerank_ms),
        median(&mut exhaustive_ms)
    );
    let synthetic_recall = recall.rate();

    // Query time at 1k, 10k, 100k.
    let pool: Vec<&Vec<WordId>> = words[n_indexed..].iter().collect();
    let pool_words: Vec<WordId> = pool.iter().flat_map(|w| w.iter().copied()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut times: Vec<(usize, f64, f64)> = Vec::new();
    let mut memory_per_photo = f64::NAN;
    let distractor_locs: Vec<LocationId> = (0..100)
        .map(|i| index.location(&format!("distractor{i:03}")))
        .collect();
    for &size in &[1_000usize, 10_000, 100_000] {
        let t = Instant::now();
        let missing = size - index.num_photos();
        if missing > 0 {
            let replicas: Vec<Vec<WordId>> = (0..missing)
                .map(|i| {
                    pool[i % pool.len()]
                        .iter()
                        .map(|&w| {
                            if rng.random::<f64>() < 0.8 {
                                w
                            } else {
                                pool_words[rng.random_range(0..pool_words.len())]
                            }
                        })
                        .collect()
                })
                .collect();
            let base = index.num_photos();
            index.add_photos_words(replicas.iter().enumerate().map(|(i, w)| {
                (
                    distractor_locs[(base + i) % distractor_locs.len()],
                    format!("r{}", base + i),
                    w.as_slice(),
                )
            }))?;
            index.shrink_to_fit();
            println!(
                "index grown to {} photos in {:.1} s",
                index.num_photos(),
                t.elapsed().as_secs_f64()
            );
        }
        // One thread: quantisation and scoring are sequential code.
        let mut quant = Vec::new();
        let mut total_q = Vec::new();
        let mut bow_recall = Recall::default();
        let (mut cpu_quant, mut cpu_total, mut runs) = (0u64, 0u64, 0u64);
        for _ in 0..3 {
            for (_, q) in &queries {
                let c0 = thread_cpu_ns();
                let t = Instant::now();
                let w = index.words(q);
                quant.push(ms(t));
                let c1 = thread_cpu_ns();
                let top = index.query_words(&w, SHORTLIST, &[]);
                total_q.push(ms(t));
                let c2 = thread_cpu_ns();
                std::hint::black_box(&top);
                if let (Some(c0), Some(c1), Some(c2)) = (c0, c1, c2) {
                    cpu_quant += c1 - c0;
                    cpu_total += c2 - c0;
                    runs += 1;
                }
            }
        }
        // tf-idf recall at this size (truth from the 1k run's exhaustive ranking).
        for ((_, q), truth) in queries.iter().zip(&truths) {
            let bow15: Vec<PhotoId> = index.query(q, K, &[]).into_iter().map(|(p, _)| p).collect();
            let bow50: Vec<PhotoId> = index
                .query(q, SHORTLIST, &[])
                .into_iter()
                .map(|(p, _)| p)
                .collect();
            // The re-ranked selection holds the top 5 iff they are in the shortlist of 50
            // (re-ranking uses the same matcher as the exhaustive ranking).
            bow_recall.add(truth, &bow50, &bow15);
        }
        let wall_q = median(&mut total_q);
        let wall_qt = median(&mut quant);
        // One-core figure: mean thread CPU time (wall-clock medians if unavailable).
        let (q, qt) = if runs > 0 {
            (
                cpu_total as f64 / runs as f64 / 1e6,
                cpu_quant as f64 / runs as f64 / 1e6,
            )
        } else {
            (wall_q, wall_qt)
        };
        let mem = index.memory_bytes() as f64 / index.num_photos() as f64;
        println!(
            "query {size:>6} photos: CPU {q:.2} ms per query (quantise {qt:.2} ms, score + top {SHORTLIST} {:.2} ms; \
             wall-clock median {wall_q:.2} ms on this shared machine); \
             index {:.1} MB, {:.0} bytes/photo, {:.1} postings/photo",
            q - qt,
            index.memory_bytes() as f64 / 1e6,
            mem,
            index.inverted_file().num_postings() as f64 / index.num_photos() as f64
        );
        bow_recall.print(&format!(
            "synthetic, {size} index (shortlist of {SHORTLIST} as the selection)"
        ));
        times.push((size, q, q - qt));
        memory_per_photo = mem;
    }
    // Incremental add and remove at 100k.
    let t = Instant::now();
    let added = index.add_photo(locs[0], "validated", &queries[0].1)?;
    let add_ms = ms(t);
    let t = Instant::now();
    index.remove_photo(added);
    println!(
        "at {} photos: add one photo {add_ms:.2} ms, remove one {:.0} ms",
        index.num_photos(),
        ms(t)
    );
    drop(index);

    // Real data.
    let mut real_recall = None;
    if !real.is_empty() {
        let mut index = RetrievalIndex::new(vocabulary.clone(), InvertedFileOptions::default());
        let locs: Vec<LocationId> = (0..SITES)
            .map(|s| index.location(&format!("site{s:02}")))
            .collect();
        index.add_photos_words((0..n_indexed).map(|i| {
            (
                locs[i / PHOTOS_PER_SITE],
                photos[i].name.clone(),
                words[i].as_slice(),
            )
        }))?;
        let real_words: Vec<Vec<WordId>> = real
            .iter()
            .map(|p| vocabulary.quantize_all(&p.descriptors))
            .collect();
        let mut ids = Vec::new();
        for (p, w) in real.iter().zip(&real_words) {
            let l = index.location(&p.location);
            ids.push(index.add_photo_words(l, &p.name, w)?);
        }
        let sets: Vec<RatioTestSet> = real.iter().map(|p| RatioTestSet::new(&p.descriptors)).collect();
        let by_id: HashMap<PhotoId, usize> = ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
        let mut per_loc: HashMap<&str, Recall> = HashMap::new();
        let mut all = Recall::default();
        let mut accepted_right = 0;
        let mut times = Vec::new();
        let mut cross = Vec::new();
        let mut own_best = Vec::new();
        for (i, p) in real.iter().enumerate() {
            let others: Vec<(PhotoId, &RatioTestSet)> = (0..real.len())
                .filter(|&j| j != i)
                .map(|j| (ids[j], &sets[j]))
                .collect();
            let truth = exhaustive(&sets[i], &others);
            // Best score of a photo of the other real location (a wrong site) and of its own.
            cross.push(
                truth
                    .iter()
                    .filter(|t| real[by_id[&t.0]].location != p.location)
                    .map(|t| t.1 as f64)
                    .fold(0.0, f64::max),
            );
            own_best.push(
                truth
                    .iter()
                    .filter(|t| real[by_id[&t.0]].location == p.location)
                    .map(|t| t.1 as f64)
                    .fold(0.0, f64::max),
            );
            let rerank = |pid: PhotoId| match by_id.get(&pid) {
                Some(&j) => ratio_test_matches(&sets[i], &sets[j], &RatioTestOptions::default()) as f64,
                None => ratio_test_matches(&sets[i], &prepared[pid.0 as usize], &RatioTestOptions::default())
                    as f64,
            };
            let t = Instant::now();
            let sel = index.select_words(&real_words[i], &[ids[i]], &sel_opts, Some(&rerank));
            times.push(ms(t));
            let selected: Vec<PhotoId> = sel.neighbours.iter().map(|c| c.photo).collect();
            let bow15: Vec<PhotoId> = index
                .query_words(&real_words[i], K, &[ids[i]])
                .into_iter()
                .map(|(p, _)| p)
                .collect();
            per_loc
                .entry(p.location.as_str())
                .or_default()
                .add(&truth, &selected, &bow15);
            all.add(&truth, &selected, &bow15);
            accepted_right +=
                (sel.selected().map(|s| s.location_name.as_str()) == Some(p.location.as_str())) as usize;
        }
        let mut names: Vec<_> = per_loc.keys().copied().collect();
        names.sort();
        for n in names {
            per_loc[n].print(&format!(
                "real {n} (SIFT by OpenCV, leave-one-out, 1k synthetic distractors)"
            ));
        }
        all.print("real, all");
        println!(
            "selection on real photos: right location {accepted_right}/{}, select() median {:.0} ms",
            real.len(),
            median(&mut times)
        );
        let max_cross = cross.iter().copied().fold(0.0, f64::max);
        println!(
            "ratio-test matches on real photos: best photo of the own location median {:.0} (min {:.0}); \
             best photo of the other real location median {:.0}, max {max_cross:.0} (threshold {})",
            median(&mut own_best.clone()),
            own_best.iter().copied().fold(f64::INFINITY, f64::min),
            median(&mut cross),
            sel_opts.min_score
        );
        real_recall = Some(all.rate());
    }

    println!("total {:.0} s", total.elapsed().as_secs_f64());
    let t10k = times
        .iter()
        .find(|t| t.0 == 10_000)
        .map(|t| t.1)
        .unwrap_or(f64::NAN);
    let t1k = times[0].1;
    let t100k = times
        .iter()
        .find(|t| t.0 == 100_000)
        .map(|t| t.1)
        .unwrap_or(f64::NAN);
    let growth = t100k / t1k;
    let verdict = |ok: bool| if ok { "met" } else { "missed" };
    println!("goal query_ms_10k {t10k:.2} <=20 {}", verdict(t10k <= 20.0));
    println!(
        "goal query_growth_1k_to_100k {growth:.2}x <100x(sub-linear) {}",
        verdict(growth < 100.0)
    );
    println!(
        "goal memory_per_photo_kb {:.1} <=50 {}",
        memory_per_photo / 1e3,
        verdict(memory_per_photo <= 50e3)
    );
    println!(
        "goal recall_synthetic {synthetic_recall:.3} >=0.95 {}",
        verdict(synthetic_recall >= 0.95)
    );
    match real_recall {
        Some(r) => println!("goal recall_real {r:.3} >=0.95 {}", verdict(r >= 0.95)),
        None => println!("goal recall_real n/a >=0.95 missed"),
    }
    Ok(())
}
