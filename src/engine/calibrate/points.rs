//! The 3D points of the 2D–3D correspondences: lifted onto the mesh through
//! one support camera (the paper), or triangulated from every support camera
//! that sees the same feature.
//!
//! A mesh lift carries the mesh's error along the support ray (a coarse mesh
//! is centimetres off its surface, and at depth edges a ray that grazes a
//! silhouette lands on the background); a point triangulated from several
//! support cameras carries only their calibration and the keypoints' noise.
//! Where a support keypoint belongs to a track seen by ≥ 2 of the selected
//! support photos (their verified support–support matches), the track is
//! triangulated from those cameras, checked by its reprojection error in
//! every view, and preferred to the mesh lift; a triangulated point far from
//! every mesh lift of it is a wrong match or a wrong track, and the
//! correspondence is dropped. The triangulated point is one per query
//! feature and track, so a query feature matched to several photos of one
//! track gives one correspondence, not several near-copies that would count
//! it several times in the fit.
//!
//! Only the support photos the caller passes take part: the pipeline passes
//! the photos it selected for the query, so a left-out photo (evaluation)
//! never contributes its camera.

use std::collections::HashMap;

use nalgebra::{Point2, Point3};

use super::Correspondences;
use crate::engine::features::Keypoint;
use crate::engine::geometry::Camera;
use crate::engine::options::{self as opt, Checked};
use crate::engine::solvers::triangulation::{TriangulationOptions, TriangulationView, triangulate};

/// Where a correspondence's 3D point comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PointSource {
    /// The support feature's mesh lift (the paper); duplicates kept. On an
    /// accurate mesh with exact support cameras (sceaux with known
    /// intrinsics: 0.0026 against 0.0032) it beats the triangulated points.
    Mesh,
    /// Triangulated from the support cameras where the feature is tracked
    /// in ≥ 2 selected photos and the track reprojects well; the mesh lift
    /// elsewhere. Measured with `gail eval` (with the reconstruction's focal
    /// at gap 0.10 where stated): fountain known K median 0.0150 → 0.0145 m;
    /// fountain 7 parameters 0.0254 → 0.0233 m, 3 → 2 wrongly accepted
    /// (0.0173 m, 0 wrong, 90.9 % with the focal); sceaux 0.0053 → 0.0042,
    /// but known K 0.0026 → 0.0032; synthetic site 0.041 → 0.110 (7 photos
    /// accepted): where mesh and support cameras are exact, triangulation
    /// only adds the keypoints' noise. The default: measured again after the
    /// SfM and generator changes (`gail eval`, with the reconstruction's
    /// focal at gap 0.10), it is the safer one: fountain known K 1 → 0
    /// wrongly accepted, 7 parameters 93.9 %, 0.0173 m, 1 wrongly accepted
    /// (mesh lifts: 90.9 %, 0.0168 m, 1); synthetic site none either way.
    #[default]
    Triangulated,
    /// The mesh lift, kept only where the feature's triangulated track (if
    /// any) agrees with it: the triangulation checks the mesh, the mesh
    /// gives the point. Duplicates kept.
    Verified,
}

/// Options of [`correspondences_from_matches`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointOptions {
    pub source: PointSource,
    /// A track's point must reproject within this many pixels in every
    /// support view kept (default 3: the fountain's registered support
    /// cameras reproject matched features to 0.9–1.8 px). Otherwise views are
    /// dropped one at a time, the one whose removal fits best, while two remain.
    pub max_reprojection_px: f64,
    /// Smallest angle between two of a track's rays (degrees, default 3):
    /// below it the depth is less certain than the mesh's.
    pub min_angle_deg: f64,
    /// A triangulated point farther than this share of the support
    /// camera's range from every mesh lift of its track drops the
    /// correspondence (default 0.05; the validation's own tolerance).
    pub max_mesh_gap_ratio: f64,
}

impl Default for PointOptions {
    fn default() -> Self {
        Self {
            source: PointSource::default(),
            max_reprojection_px: 3.0,
            min_angle_deg: 3.0,
            max_mesh_gap_ratio: 0.05,
        }
    }
}

impl PointOptions {
    /// Refuses a reprojection or mesh-gap bound that is not a positive
    /// number and an angle outside [0°, 180°].
    pub fn check(&self) -> Checked {
        opt::positive("max_reprojection_px", self.max_reprojection_px)?;
        opt::in_closed("min_angle_deg", self.min_angle_deg, 0.0, 180.0)?;
        opt::positive("max_mesh_gap_ratio", self.max_mesh_gap_ratio)
    }
}

/// One selected support photo as the correspondences see it.
#[derive(Clone, Copy, Debug)]
pub struct SupportView<'a> {
    pub camera: &'a Camera,
    pub keypoints: &'a [Keypoint],
    /// Each keypoint's mesh lift (`SupportPhoto::points_in_world`).
    pub points_in_world: &'a [Option<Point3<f64>>],
}

/// Verified matches between two of the views: `(keypoint of a, keypoint of b)`.
#[derive(Clone, Copy, Debug)]
pub struct ViewMatches<'a> {
    pub a: usize,
    pub b: usize,
    pub matches: &'a [(u32, u32)],
}

/// What [`correspondences_from_matches`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PointStats {
    /// Correspondences with a mesh-lifted point.
    pub lifted: usize,
    /// Correspondences with a triangulated point.
    pub triangulated: usize,
    /// Query–support matches merged into a triangulated correspondence of
    /// the same query feature (duplicates not emitted).
    pub merged: usize,
    /// Dropped: the triangulated point disagrees with every mesh lift.
    pub dropped: usize,
    /// Matches whose support keypoint has no mesh lift nor a triangulated point.
    pub unlifted: usize,
}

/// Union-find over `(view, keypoint)` nodes.
struct Tracks {
    parent: Vec<u32>,
}

impl Tracks {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // The smaller id is the root: the result does not depend on the order of unions.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}

/// The 2D–3D correspondences of a query: `query_matches[v]` are the verified
/// `(query keypoint, keypoint of view v)` matches, `support_matches` the
/// verified matches between views (they make the tracks). In
/// [`PointSource::Mesh`] mode the result is the mesh lifts in match order
/// (the paper's correspondences).
pub fn correspondences_from_matches(
    query_keypoints: &[Keypoint],
    views: &[SupportView<'_>],
    query_matches: &[&[(u32, u32)]],
    support_matches: &[ViewMatches<'_>],
    options: &PointOptions,
) -> (Correspondences, PointStats) {
    let mut corr = Correspondences::default();
    let mut stats = PointStats::default();
    let pixel = |k: &Keypoint| Point2::new(k.x as f64, k.y as f64);
    if options.source == PointSource::Mesh {
        for (v, matches) in query_matches.iter().enumerate() {
            for &(q, s) in matches.iter() {
                match views[v].points_in_world.get(s as usize).copied().flatten() {
                    Some(point) => {
                        corr.push(
                            pixel(&query_keypoints[q as usize]),
                            point,
                            q as usize,
                            vec![(v, pixel(&views[v].keypoints[s as usize]))],
                        );
                        stats.lifted += 1;
                    }
                    None => stats.unlifted += 1,
                }
            }
        }
        return (corr, stats);
    }

    let offsets: Vec<u32> = views
        .iter()
        .scan(0u32, |acc, v| {
            let o = *acc;
            *acc += v.keypoints.len() as u32;
            Some(o)
        })
        .collect();
    let total: usize = views.iter().map(|v| v.keypoints.len()).sum();
    let node = |v: usize, k: u32| offsets[v] + k;
    let mut tracks = Tracks::new(total);
    for m in support_matches {
        for &(ka, kb) in m.matches {
            if (ka as usize) < views[m.a].keypoints.len() && (kb as usize) < views[m.b].keypoints.len() {
                tracks.union(node(m.a, ka), node(m.b, kb));
            }
        }
    }
    // Members of every track that holds a query-matched keypoint.
    let mut wanted: HashMap<u32, Vec<(usize, u32)>> = HashMap::new();
    for (v, matches) in query_matches.iter().enumerate() {
        for &(_, s) in matches.iter() {
            if (s as usize) < views[v].keypoints.len() {
                wanted.entry(tracks.find(node(v, s))).or_default();
            }
        }
    }
    for m in support_matches {
        for &(ka, kb) in m.matches {
            for (v, k) in [(m.a, ka), (m.b, kb)] {
                if (k as usize) >= views[v].keypoints.len() {
                    continue;
                }
                let root = tracks.find(node(v, k));
                if let Some(members) = wanted.get_mut(&root)
                    && !members.contains(&(v, k))
                {
                    members.push((v, k));
                }
            }
        }
    }
    let triangulation = TriangulationOptions {
        min_angle_deg: options.min_angle_deg,
        max_reprojection_error_px: f64::INFINITY,
        ..TriangulationOptions::default()
    };
    type TrackPoint = Option<(Point3<f64>, Vec<(usize, Point2<f64>)>)>;
    let mut points: HashMap<u32, TrackPoint> = HashMap::new();
    let mut track_point = |root: u32, members: &[(usize, u32)]| -> TrackPoint {
        points
            .entry(root)
            .or_insert_with(|| triangulate_track(views, members, &triangulation, options.max_reprojection_px))
            .clone()
    };

    // A mesh lift is made from its one support keypoint.
    let lifted_from = |v: usize, s: u32| vec![(v, pixel(&views[v].keypoints[s as usize]))];

    // Per query feature, its matches grouped by track, in first-seen order.
    let mut by_feature: Vec<(u32, Vec<(usize, u32)>)> = Vec::new();
    let mut feature_slot: HashMap<u32, usize> = HashMap::new();
    for (v, matches) in query_matches.iter().enumerate() {
        for &(q, s) in matches.iter() {
            let slot = *feature_slot.entry(q).or_insert_with(|| {
                by_feature.push((q, Vec::new()));
                by_feature.len() - 1
            });
            by_feature[slot].1.push((v, s));
        }
    }
    for (q, obs) in &by_feature {
        let qpx = pixel(&query_keypoints[*q as usize]);
        let mut done: Vec<u32> = Vec::new();
        for &(v, s) in obs {
            let valid = (s as usize) < views[v].keypoints.len();
            let lift = views[v].points_in_world.get(s as usize).copied().flatten();
            let root = valid.then(|| tracks.find(node(v, s)));
            let members = root.and_then(|r| wanted.get(&r)).filter(|m| !m.is_empty());
            let triangulated = match (root, members) {
                (Some(r), Some(m)) => track_point(r, m).map(|(p, seen)| (r, p, m, seen)),
                _ => None,
            };
            if options.source == PointSource::Verified {
                let Some(point) = lift else {
                    stats.unlifted += 1;
                    continue;
                };
                let range = (point - views[v].camera.position()).norm();
                match triangulated {
                    Some((_, p, _, _)) if (point - p).norm() > options.max_mesh_gap_ratio * range => {
                        stats.dropped += 1;
                    }
                    t => {
                        corr.push(qpx, point, *q as usize, lifted_from(v, s));
                        if t.is_some() {
                            stats.triangulated += 1;
                        } else {
                            stats.lifted += 1;
                        }
                    }
                }
                continue;
            }
            match triangulated {
                Some((r, p, members, seen)) => {
                    if done.contains(&r) {
                        stats.merged += 1;
                        continue;
                    }
                    done.push(r);
                    // The mesh must hold the point somewhere along one of its rays.
                    let agrees = members.iter().any(|&(mv, mk)| {
                        views[mv].points_in_world[mk as usize].is_none_or(|lift| {
                            let range = (lift - views[mv].camera.position()).norm();
                            (lift - p).norm() <= options.max_mesh_gap_ratio * range
                        })
                    });
                    if agrees {
                        corr.push(qpx, p, *q as usize, seen);
                        stats.triangulated += 1;
                    } else {
                        stats.dropped += 1;
                    }
                }
                None => match lift {
                    Some(point) => {
                        corr.push(qpx, point, *q as usize, lifted_from(v, s));
                        stats.lifted += 1;
                    }
                    None => stats.unlifted += 1,
                },
            }
        }
    }
    (corr, stats)
}

/// A track's point and the observations it was made from (view, pixel).
type TrackPoint = (Point3<f64>, Vec<(usize, Point2<f64>)>);

/// A track's point and the `(view, pixel)` observations it was made from,
/// or `None`: fewer than two views, two keypoints in one view (an ambiguous
/// track), a degenerate or narrow-angle geometry, or no subset of ≥ 2 views
/// (dropping one view at a time) within `max_px` everywhere.
fn triangulate_track(
    views: &[SupportView<'_>],
    members: &[(usize, u32)],
    options: &TriangulationOptions,
    max_px: f64,
) -> Option<TrackPoint> {
    let mut seen: Vec<usize> = members.iter().map(|m| m.0).collect();
    seen.sort_unstable();
    if seen.windows(2).any(|w| w[0] == w[1]) {
        return None;
    }
    let mut obs: Vec<TriangulationView<'_>> = members
        .iter()
        .map(|&(v, k)| {
            let kp = &views[v].keypoints[k as usize];
            TriangulationView {
                camera: views[v].camera,
                pixel: Point2::new(kp.x as f64, kp.y as f64),
            }
        })
        .collect();
    let mut view_of: Vec<usize> = members.iter().map(|m| m.0).collect();
    // The point and its worst reprojection error over `obs`.
    let fit = |obs: &[TriangulationView<'_>]| -> Option<(Point3<f64>, f64)> {
        let point = triangulate(obs, options).ok()?.point_in_world;
        let worst = obs
            .iter()
            .map(|o| {
                o.camera
                    .project(&point)
                    .map_or(f64::INFINITY, |u| (u - o.pixel).norm())
            })
            .fold(0.0, f64::max);
        Some((point, worst))
    };
    let (mut point, mut worst) = fit(&obs)?;
    // Drop the view whose removal fits the others best (not the one with the
    // largest residual: with cameras on a line, a wrong keypoint along its
    // epipolar line moves the point in depth, and the largest residual is
    // then another view's), while two views or more remain.
    while worst > max_px && obs.len() > 2 {
        let best = (0..obs.len())
            .filter_map(|i| {
                let mut rest = obs.clone();
                rest.remove(i);
                fit(&rest).map(|f| (i, f))
            })
            .min_by(|a, b| a.1.1.total_cmp(&b.1.1))?;
        obs.remove(best.0);
        view_of.remove(best.0);
        (point, worst) = best.1;
    }
    (worst <= max_px).then(|| {
        (
            point,
            view_of.into_iter().zip(obs.iter().map(|o| o.pixel)).collect(),
        )
    })
}

#[cfg(test)]
pub(crate) mod tests;
