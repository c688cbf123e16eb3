//! Incremental reconstruction: initial pair, registration, triangulation,
//! bundle adjustment, filtering.

use nalgebra::{Point2, Point3, Vector2};
use rand::Rng;

use super::tracks::{Tracks, build_tracks};
use super::verify::ideal_pixel;
use super::{PrincipalPointTest, Reconstruction, SfmError, SfmView, VerifiedPair};
use crate::engine::deadline::Deadline;
use crate::engine::estimators::relative_pose::{RelativePoseOptions, estimate_relative_pose};
use crate::engine::estimators::{
    AbsolutePoseOptions, estimate_absolute_pose, estimate_absolute_pose_unknown_focal,
};
use crate::engine::geometry::{Camera, Intrinsics, Rigid3};
use crate::engine::optim::abs_pose::principal_point_std;
use crate::engine::optim::bundle::{BundleCamera, BundleObservation, BundleOptions, bundle_adjust};
use crate::engine::optim::{AbsolutePoseRefineOptions, RobustLoss, refine_absolute_pose};
use crate::engine::options::{self as opt, Checked};
use crate::engine::solvers::triangulation::{
    TriangulationOptions, TriangulationView, triangulate, triangulation_angle,
};

/// Options of [`reconstruct`]. Pixel thresholds are on ideal (undistorted)
/// pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SfmOptions {
    /// Tracks seen in fewer views are dropped (default 2).
    pub min_track_length: usize,
    /// An initial pair shares at least this many tracks (default 50).
    pub init_min_matches: usize,
    /// ... and has a median triangulation angle of at least this (default 4°):
    /// below it the relative translation is poorly determined.
    pub init_min_angle_deg: f64,
    /// Candidate initial pairs tried, most shared tracks first (default 8;
    /// pairs skipped because a model already held both views do not count).
    pub init_max_candidates: usize,
    /// [`reconstruct_around`]: models grown from different initial pairs
    /// until one holds the query (default 4).
    pub init_max_models: usize,
    /// [`reconstruct_around`]: a model holding the query with fewer views
    /// than this (default 4: the query and the three support photos the
    /// validation's similarity needs) does not end the search.
    pub around_min_views: usize,
    /// An initialisation keeping fewer points after its bundle adjustment is
    /// refused (default 40).
    pub init_min_points: usize,
    /// Relative pose of a candidate initial pair whose verified pair carries
    /// none (it was not in `pairs`, only connected through tracks).
    pub init_relative_pose: RelativePoseOptions,
    /// Checks on every new point (default: angle ≥ 1.5°, reprojection ≤ 4 px,
    /// positive depth, 5 refinement iterations).
    pub triangulation: TriangulationOptions,
    /// Robust pose of a new view (P3P for calibrated views, P4Pf otherwise;
    /// default 4 px threshold, at most 1,000 iterations). Its `min_inliers`
    /// is replaced by the two below.
    pub registration: AbsolutePoseOptions,
    /// A calibrated view needs this many 2D–3D correspondences (default 20)
    /// and this many inliers (default 15) to register.
    pub min_registration_points: usize,
    pub min_registration_inliers: usize,
    /// Views of unknown focal length need more: P4Pf has one more unknown and
    /// the focal length is poorly conditioned (defaults 40 and 30).
    pub min_registration_points_unknown_focal: usize,
    pub min_registration_inliers_unknown_focal: usize,
    /// Fewer inliers than this share of the correspondences: not registered
    /// (default 0.2).
    pub min_registration_inlier_ratio: f64,
    /// Register views without intrinsics only once no calibrated view can be
    /// registered (default true): their focal length is then estimated from
    /// the best-constrained structure.
    pub register_unknown_focal_last: bool,
    /// Views without intrinsics (the query) also refine their radial
    /// distortion `k1` in the bundle adjustments, as Bundler does (default
    /// true): a photo as the camera wrote it keeps its lens distortion, and
    /// a pinhole would absorb it into its focal length and pose. An
    /// adjustment that drives `k1` to an implausible lens
    /// ([`Intrinsics::has_plausible_radial`]) is not kept for that view.
    pub query_radial: bool,
    /// … and keep it only where it lowers the view's RMS reprojection error
    /// over its final observations by at least this share against a pinhole
    /// refitted to the same points (default 0.5): a lens the data do not
    /// ask for is noise in the focal length, which the pipeline may borrow.
    /// The pinhole refit keeps the points the lens was adjusted with, so the
    /// gain flatters the lens: measured by `gail eval` (lens always kept),
    /// the undistorted sceaux photos gain 0–44 % (the reconstruction holds
    /// their principal point at the centre, 2–3 % of the image from the
    /// truth, and `k1` takes up some of that), fountain's 0–17 %, the sceaux
    /// photos as the camera wrote them 67–86 %.
    pub query_radial_min_gain: f64,
    /// Views without intrinsics (the query) also refine their principal
    /// point in the bundle adjustments, with a Gaussian prior at the image
    /// centre of this share of the longer side per axis (default 0.1;
    /// `None`: held at the centre). A cropped photo's principal point is far
    /// from its centre; held there, the view's rotation and position absorb
    /// it, and the validation refused every sceaux photo at `crop:0.7`.
    /// Measured by `gail eval` (0.05 against 0.1): fountain at `crop:0.7`
    /// gets 6 wrongly accepted against 4; the plain figures are the same. A
    /// final resection alone (the adjustments held at the centre) does not
    /// find it: sceaux at `crop:0.7` stays at 0 % accepted.
    pub query_principal_point_sigma: Option<f64>,
    /// … and keep it only where it ends at least this share of the longer
    /// side from the centre (default 0.04); nearer, the view is refitted
    /// with its principal point at the centre against the final points.
    /// Measured by `gail eval`: the freed principal point of fountain's
    /// photos (true principal point at the centre) ends 0–2 % from it, and
    /// that noise moved the reconstruction's focal length, which the
    /// pipeline may borrow (median position error 0.0170 → 0.0228 m; with
    /// this refit 0.0184); at `crop:0.7` (truth 10.8 % and 7.9 % off) it
    /// ends 8–14 % off in most photos.
    pub query_principal_point_min_offset: f64,
    /// … and, when set, only where it ends at least this many standard
    /// deviations (from the geometry alone) from the centre.
    pub query_principal_point_min_z: Option<f64>,
    /// With a focal prior f, P4Pf searches `[lo·f, hi·f]` (default 0.5, 2).
    pub focal_prior_range: (f64, f64),
    /// Observations reprojecting farther than this after a bundle adjustment
    /// are dropped (default 4 px).
    pub max_reprojection_error_px: f64,
    /// The bundle adjustments' loss (default Cauchy at 2 px).
    pub loss: RobustLoss,
    /// Local bundle adjustment after each registration: the new view and its
    /// most connected registered views, up to this many, are free (default 6,
    /// 5 iterations).
    pub local_ba_views: usize,
    pub local_ba_iterations: usize,
    /// Points in a bundle adjustment: per free view, up to this many of the
    /// points it sees, spread over a grid of the image, longest tracks first
    /// (0: all; default 200). Cameras are what the pipeline needs, and a few hundred
    /// well-spread points fix a camera as well as thousands; the others are
    /// re-triangulated at the end.
    pub local_ba_points_per_view: usize,
    /// A global adjustment runs whenever the registered views have grown by
    /// this factor since the last one (default 1.5; 15 iterations, 250 points
    /// per view).
    pub global_ba_growth: f64,
    pub global_ba_iterations: usize,
    pub global_ba_points_per_view: usize,
    /// The final global adjustment (default 40 iterations, 600 points per view).
    pub final_ba_iterations: usize,
    pub final_ba_points_per_view: usize,
    /// Grid cells per image side for the choice of points (default 8).
    pub grid_cells: u32,
}

impl Default for SfmOptions {
    fn default() -> Self {
        Self {
            min_track_length: 2,
            init_min_matches: 50,
            init_min_angle_deg: 4.0,
            init_max_candidates: 8,
            init_max_models: 4,
            around_min_views: 4,
            init_min_points: 40,
            init_relative_pose: RelativePoseOptions {
                ransac: crate::engine::ransac::RansacOptions {
                    max_error: 2.0,
                    max_iterations: 2_000,
                    ..Default::default()
                },
                ..RelativePoseOptions::default()
            },
            triangulation: TriangulationOptions {
                min_angle_deg: 1.5,
                max_reprojection_error_px: 4.0,
                min_depth: 0.0,
                refine: true,
                max_refine_iterations: 5,
            },
            registration: AbsolutePoseOptions {
                ransac: crate::engine::ransac::RansacOptions {
                    max_error: 4.0,
                    max_iterations: 1_000,
                    ..Default::default()
                },
                ..AbsolutePoseOptions::default()
            },
            min_registration_points: 20,
            min_registration_inliers: 15,
            min_registration_points_unknown_focal: 40,
            min_registration_inliers_unknown_focal: 30,
            min_registration_inlier_ratio: 0.2,
            register_unknown_focal_last: true,
            query_radial: true,
            query_radial_min_gain: 0.5,
            query_principal_point_sigma: Some(0.1),
            query_principal_point_min_offset: 0.04,
            query_principal_point_min_z: None,
            focal_prior_range: (0.5, 2.0),
            max_reprojection_error_px: 4.0,
            loss: RobustLoss::Cauchy { scale: 2.0 },
            local_ba_views: 6,
            local_ba_iterations: 5,
            local_ba_points_per_view: 200,
            global_ba_growth: 1.5,
            global_ba_iterations: 15,
            global_ba_points_per_view: 250,
            final_ba_iterations: 40,
            final_ba_points_per_view: 600,
            grid_cells: 8,
        }
    }
}

impl SfmOptions {
    /// Checks the estimators it runs; refuses angles outside [0°, 180°],
    /// shares outside [0, 1], gains above 1, priors and pixel bounds that
    /// are not positive numbers, and a focal prior range that is not
    /// positive or not ordered.
    pub fn check(&self) -> Checked {
        opt::in_closed("init_min_angle_deg", self.init_min_angle_deg, 0.0, 180.0)?;
        opt::nested("init_relative_pose", self.init_relative_pose.check())?;
        opt::nested("triangulation", self.triangulation.check())?;
        opt::nested("registration", self.registration.check())?;
        opt::share(
            "min_registration_inlier_ratio",
            self.min_registration_inlier_ratio,
        )?;
        opt::gain("query_radial_min_gain", self.query_radial_min_gain)?;
        if let Some(s) = self.query_principal_point_sigma {
            opt::positive("query_principal_point_sigma", s)?;
        }
        opt::non_negative(
            "query_principal_point_min_offset",
            self.query_principal_point_min_offset,
        )?;
        if let Some(z) = self.query_principal_point_min_z {
            opt::non_negative("query_principal_point_min_z", z)?;
        }
        let (lo, hi) = self.focal_prior_range;
        opt::positive("focal_prior_range.0", lo)?;
        opt::positive("focal_prior_range.1", hi)?;
        opt::ordered("focal_prior_range.0", lo, "focal_prior_range.1", hi)?;
        opt::positive("max_reprojection_error_px", self.max_reprojection_error_px)?;
        opt::nested("loss", self.loss.check())?;
        opt::positive("global_ba_growth", self.global_ba_growth)
    }
}

const NONE: u32 = u32::MAX;

/// Observations of a point: (view, keypoint).
type Observations = Vec<(usize, u32)>;

/// A view as the reconstruction sees it: ideal pixels of every keypoint.
struct ViewState {
    pixels: Vec<Point2<f64>>,
    usable: Vec<bool>,
    /// Pinhole intrinsics without distortion (calibrated views).
    k: Option<Intrinsics>,
    width: u32,
    height: u32,
    focal_prior: Option<f64>,
}

#[derive(Clone)]
struct Point {
    pos: Point3<f64>,
    track: u32,
    obs: Vec<(usize, u32)>,
    alive: bool,
}

struct State<'o> {
    options: &'o SfmOptions,
    views: Vec<ViewState>,
    tracks: Tracks,
    /// Internal cameras: ideal pinhole intrinsics.
    cams: Vec<Option<Camera>>,
    track_point: Vec<u32>,
    points: Vec<Point>,
}

fn usable_intrinsics(k: &Intrinsics) -> bool {
    k.fx.is_finite() && k.fy.is_finite() && k.fx > 0.0 && k.fy > 0.0 && k.cx.is_finite() && k.cy.is_finite()
}

impl<'o> State<'o> {
    fn reset(&mut self) {
        self.cams.iter_mut().for_each(|c| *c = None);
        self.track_point.iter_mut().for_each(|t| *t = NONE);
        self.points.clear();
    }

    fn registered(&self) -> Vec<usize> {
        (0..self.cams.len()).filter(|&v| self.cams[v].is_some()).collect()
    }

    fn point_of(&self, view: usize, kp: u32) -> Option<usize> {
        let t = self.tracks.of(view, kp)?;
        let p = self.track_point[t];
        (p != NONE && self.points[p as usize].alive).then_some(p as usize)
    }

    fn reprojection_error(&self, view: usize, kp: u32, pos: &Point3<f64>) -> f64 {
        let Some(cam) = &self.cams[view] else {
            return f64::INFINITY;
        };
        match cam.project(pos) {
            Some(px) if cam.depth_of(pos) > 0.0 => (px - self.views[view].pixels[kp as usize]).norm(),
            _ => f64::INFINITY,
        }
    }

    /// Triangulate `obs` (registered views); on failure with more than two
    /// views, from `anchor` and one other view, then keep the views that agree.
    fn triangulate_obs(&self, obs: &[(usize, u32)], anchor: usize) -> Option<(Point3<f64>, Observations)> {
        let tri = |o: &[(usize, u32)]| {
            let views: Vec<TriangulationView> = o
                .iter()
                .map(|&(v, k)| TriangulationView {
                    camera: self.cams[v].as_ref().expect("registered"),
                    pixel: self.views[v].pixels[k as usize],
                })
                .collect();
            triangulate(&views, &self.options.triangulation).ok()
        };
        if let Some(p) = tri(obs) {
            return Some((p.point_in_world, obs.to_vec()));
        }
        if obs.len() < 3 {
            return None;
        }
        let a = *obs.iter().find(|o| o.0 == anchor)?;
        for &b in obs.iter().filter(|o| o.0 != anchor).take(3) {
            let Some(p) = tri(&[a, b]) else {
                continue;
            };
            let max = self.options.triangulation.max_reprojection_error_px;
            let kept: Vec<(usize, u32)> = obs
                .iter()
                .copied()
                .filter(|&(v, k)| self.reprojection_error(v, k, &p.point_in_world) <= max)
                .collect();
            if kept.len() > 2
                && let Some(q) = tri(&kept)
            {
                return Some((q.point_in_world, kept));
            }
            return Some((p.point_in_world, vec![a, b]));
        }
        None
    }

    fn add_point(&mut self, track: usize, pos: Point3<f64>, obs: Vec<(usize, u32)>) {
        self.track_point[track] = self.points.len() as u32;
        self.points.push(Point {
            pos,
            track: track as u32,
            obs,
            alive: true,
        });
    }

    /// New points for the tracks of `view` without one.
    fn triangulate_new(&mut self, view: usize) {
        for kp in 0..self.views[view].pixels.len() as u32 {
            let Some(t) = self.tracks.of(view, kp) else {
                continue;
            };
            if self.track_point[t] != NONE {
                continue;
            }
            let obs: Vec<(usize, u32)> = self.tracks.tracks[t]
                .iter()
                .copied()
                .filter(|&(v, _)| self.cams[v].is_some())
                .collect();
            if obs.len() < 2 {
                continue;
            }
            if let Some((pos, obs)) = self.triangulate_obs(&obs, view) {
                self.add_point(t, pos, obs);
            }
        }
    }

    /// 2D–3D correspondences of an unregistered view: (keypoint, point).
    fn correspondences(&self, view: usize) -> (Vec<u32>, Vec<usize>) {
        let mut kps = Vec::new();
        let mut pts = Vec::new();
        for kp in 0..self.views[view].pixels.len() as u32 {
            if let Some(p) = self.point_of(view, kp) {
                kps.push(kp);
                pts.push(p);
            }
        }
        (kps, pts)
    }

    fn count_correspondences(&self, view: usize) -> usize {
        (0..self.views[view].pixels.len() as u32)
            .filter(|&kp| self.point_of(view, kp).is_some())
            .count()
    }

    /// Robust pose of `view` from its 2D–3D correspondences; on success the
    /// camera is set and the inliers join their points.
    fn register<R: Rng + ?Sized>(&mut self, view: usize, rng: &mut R, deadline: &dyn Deadline) -> bool {
        let o = self.options;
        let (kps, pids) = self.correspondences(view);
        let vs = &self.views[view];
        let pixels: Vec<Point2<f64>> = kps.iter().map(|&k| vs.pixels[k as usize]).collect();
        let points: Vec<Point3<f64>> = pids.iter().map(|&p| self.points[p].pos).collect();
        let (min_points, min_inliers) = if vs.k.is_some() {
            (o.min_registration_points, o.min_registration_inliers)
        } else {
            (
                o.min_registration_points_unknown_focal,
                o.min_registration_inliers_unknown_focal,
            )
        };
        if kps.len() < min_points.max(4) {
            return false;
        }
        let mut ao = o.registration;
        ao.ransac.min_inliers = min_inliers;
        let report = match vs.k {
            Some(k) => estimate_absolute_pose(&pixels, &points, &k, &ao, rng, deadline).ok(),
            None => {
                let size = vs.width.max(vs.height).max(1) as f64;
                if let Some(f) = vs.focal_prior.filter(|f| f.is_finite() && *f > 0.0) {
                    ao.min_focal_ratio = f * o.focal_prior_range.0 / size;
                    ao.max_focal_ratio = f * o.focal_prior_range.1 / size;
                }
                let found = estimate_absolute_pose_unknown_focal(
                    &pixels, &points, vs.width, vs.height, &ao, rng, deadline,
                )
                .ok();
                // P4Pf needs four clean points and a well-spread view; with a
                // prior, the known-focal P3P may still find the pose (the
                // bundle adjustment then frees the focal length).
                found.or_else(|| {
                    let f = vs.focal_prior.filter(|f| f.is_finite() && *f > 0.0)?;
                    let k = Intrinsics::centred(vs.width, vs.height, f);
                    estimate_absolute_pose(&pixels, &points, &k, &ao, rng, deadline).ok()
                })
            }
        };
        let Some(report) = report else {
            return false;
        };
        if report.inliers.len() < min_inliers
            || (report.inliers.len() as f64) < o.min_registration_inlier_ratio * kps.len() as f64
        {
            return false;
        }
        let f = report.camera.intrinsics.fx;
        let k =
            vs.k.unwrap_or_else(|| Intrinsics::centred(vs.width, vs.height, f));
        self.cams[view] = Some(Camera::new(k, report.camera.cam_from_world));
        for &i in &report.inliers {
            self.points[pids[i]].obs.push((view, kps[i]));
        }
        true
    }

    /// Registered views ranked by shared points with `view` (most first).
    fn neighbours(&self, view: usize) -> Vec<usize> {
        let mut shared = vec![0usize; self.cams.len()];
        for kp in 0..self.views[view].pixels.len() as u32 {
            if let Some(p) = self.point_of(view, kp) {
                for &(v, _) in &self.points[p].obs {
                    shared[v] += 1;
                }
            }
        }
        let mut order: Vec<usize> = (0..self.cams.len())
            .filter(|&v| v != view && self.cams[v].is_some() && shared[v] > 0)
            .collect();
        order.sort_by_key(|&v| (std::cmp::Reverse(shared[v]), v));
        order
    }

    /// Points for an adjustment of `views`: per view up to `per_view` of those
    /// it observes, round-robin over a grid of its image, longest tracks
    /// first (0: all). Sorted, distinct.
    fn select_points(&self, views: &[usize], per_view: usize) -> Vec<usize> {
        let mut chosen = vec![false; self.points.len()];
        let in_set = {
            let mut s = vec![false; self.cams.len()];
            views.iter().for_each(|&v| s[v] = true);
            s
        };
        if per_view == 0 {
            for (p, pt) in self.points.iter().enumerate() {
                if pt.alive && pt.obs.iter().any(|o| in_set[o.0]) {
                    chosen[p] = true;
                }
            }
        } else {
            let g = self.options.grid_cells.max(1);
            for &v in views {
                let vs = &self.views[v];
                // (cell, −track length, point)
                let mut cand: Vec<(u32, usize, usize)> = Vec::new();
                for kp in 0..vs.pixels.len() as u32 {
                    let Some(p) = self.point_of(v, kp) else {
                        continue;
                    };
                    if !self.points[p].obs.iter().any(|o| o.0 == v) {
                        continue;
                    }
                    let px = vs.pixels[kp as usize];
                    let cx =
                        ((px.x / vs.width.max(1) as f64 * g as f64).floor() as i64).clamp(0, g as i64 - 1);
                    let cy =
                        ((px.y / vs.height.max(1) as f64 * g as f64).floor() as i64).clamp(0, g as i64 - 1);
                    let cell = (cy * g as i64 + cx) as u32;
                    cand.push((cell, usize::MAX - self.points[p].obs.len(), p));
                }
                cand.sort_unstable();
                // Rank within the cell, then take rank 0 of every cell, rank 1, …
                let mut ranked: Vec<(usize, u32, usize)> = Vec::with_capacity(cand.len());
                let mut rank = 0;
                for i in 0..cand.len() {
                    rank = if i > 0 && cand[i].0 == cand[i - 1].0 {
                        rank + 1
                    } else {
                        0
                    };
                    ranked.push((rank, cand[i].0, cand[i].2));
                }
                ranked.sort_unstable();
                for &(_, _, p) in ranked.iter().take(per_view) {
                    chosen[p] = true;
                }
            }
        }
        (0..self.points.len()).filter(|&p| chosen[p]).collect()
    }

    /// Bundle adjustment of the points `pids` with the cameras `free` free
    /// (calibrated views: pose only; others: pose and focal length) and every
    /// other camera seeing them fixed.
    fn bundle(&mut self, free: &[usize], pids: &[usize], iterations: usize, deadline: &dyn Deadline) {
        if pids.is_empty() || iterations == 0 {
            return;
        }
        let n = self.cams.len();
        let mut is_free = vec![false; n];
        free.iter().for_each(|&v| is_free[v] = true);
        let mut slot = vec![usize::MAX; n];
        let mut cams: Vec<BundleCamera> = Vec::new();
        let mut views_of: Vec<usize> = Vec::new();
        let mut observations = Vec::new();
        for (i, &p) in pids.iter().enumerate() {
            for &(v, k) in &self.points[p].obs {
                if slot[v] == usize::MAX {
                    let Some(cam) = self.cams[v] else {
                        continue;
                    };
                    slot[v] = cams.len();
                    views_of.push(v);
                    cams.push(if is_free[v] {
                        BundleCamera {
                            refine_focal: self.views[v].k.is_none(),
                            refine_k1: self.views[v].k.is_none() && self.options.query_radial,
                            principal_point_sigma_px: self
                                .options
                                .query_principal_point_sigma
                                .filter(|_| self.views[v].k.is_none())
                                .map(|s| s * self.views[v].width.max(self.views[v].height) as f64),
                            ..BundleCamera::free(cam)
                        }
                    } else {
                        BundleCamera::fixed(cam)
                    });
                }
                observations.push(BundleObservation {
                    camera: slot[v],
                    point: i,
                    pixel: self.views[v].pixels[k as usize],
                });
            }
        }
        let mut pts: Vec<Point3<f64>> = pids.iter().map(|&p| self.points[p].pos).collect();
        let options = BundleOptions {
            loss: self.options.loss,
            max_iterations: iterations,
            function_tolerance: 1e-6,
            ..BundleOptions::default()
        };
        if bundle_adjust(&mut cams, &mut pts, &observations, &options, deadline).is_err() {
            return;
        }
        for (c, &v) in cams.iter().zip(&views_of) {
            if is_free[v] {
                // A focal length driven to nonsense (e.g. a view seen along
                // too few points) would poison the rest: keep the old one.
                let f = c.camera.intrinsics.fx;
                if f.is_finite() && f > 0.0 && c.camera.intrinsics.has_plausible_radial() {
                    self.cams[v] = Some(c.camera);
                }
            }
        }
        for (&p, q) in pids.iter().zip(&pts) {
            self.points[p].pos = *q;
        }
    }

    /// Drop observations reprojecting too far, and points left with fewer
    /// than two (their tracks may be triangulated again later).
    fn filter(&mut self, pids: &[usize], check_angle: bool) {
        let max = self.options.max_reprojection_error_px;
        for &p in pids {
            if !self.points[p].alive {
                continue;
            }
            let pos = self.points[p].pos;
            let obs = std::mem::take(&mut self.points[p].obs);
            let kept: Vec<(usize, u32)> = obs
                .into_iter()
                .filter(|&(v, k)| self.reprojection_error(v, k, &pos) <= max)
                .collect();
            let angle_ok = !check_angle
                || triangulation_angle(
                    kept.iter()
                        .filter_map(|&(v, _)| self.cams[v].map(|c| c.position())),
                    &pos,
                )
                .to_degrees()
                    >= self.options.triangulation.min_angle_deg;
            if kept.len() < 2 || !angle_ok {
                self.points[p].alive = false;
                self.track_point[self.points[p].track as usize] = NONE;
            }
            self.points[p].obs = kept;
        }
    }

    /// View `v`'s radial `k1` (found by the adjustments) against a pinhole
    /// refitted to the same final points (pose and focal, the points held):
    /// the pinhole replaces the camera when the lens lowers the RMS
    /// reprojection error by less than `min_gain`. Returns that gain.
    /// The query view's observations: (pixels, points).
    fn observations_of(&self, v: usize) -> (Vec<Point2<f64>>, Vec<Point3<f64>>) {
        let (mut pixels, mut points) = (Vec::new(), Vec::new());
        for p in self.points.iter().filter(|p| p.alive) {
            for &(w, k) in &p.obs {
                if w == v {
                    pixels.push(self.views[v].pixels[k as usize]);
                    points.push(p.pos);
                }
            }
        }
        (pixels, points)
    }

    /// Decides whether a view keeps its freed principal point: it is kept
    /// where it ends at least `min_offset` (share of the longer side) from
    /// the image centre and, with `min_z`, at least `min_z` standard
    /// deviations (from the geometry alone: [`principal_point_std`] on the
    /// view's final observations, along the offset) from it. Otherwise the
    /// view is refitted with its principal point at the centre (pose and
    /// focal length, lens held).
    fn choose_principal_point(
        &mut self,
        v: usize,
        min_offset: f64,
        min_z: Option<f64>,
    ) -> Option<PrincipalPointTest> {
        let cam = self.cams[v]?;
        let k = cam.intrinsics;
        let (w, h) = (k.width as f64, k.height as f64);
        let size = w.max(h).max(1.0);
        let d = Vector2::new(k.cx - w / 2.0, k.cy - h / 2.0);
        let offset = d.norm() / size;
        if offset == 0.0 {
            return Some(PrincipalPointTest {
                offset,
                std: None,
                kept: true,
            });
        }
        let (pixels, points) = self.observations_of(v);
        // The deviation along the offset, from the per-axis ones.
        let std = principal_point_std(&cam, &pixels, &points, None).map(|s| {
            let u = d / d.norm();
            (u.x * s.x).hypot(u.y * s.y) / size
        });
        let significant = match min_z {
            None => true,
            Some(z) => std.is_some_and(|s| offset >= z * s),
        };
        if offset >= min_offset && significant {
            return Some(PrincipalPointTest {
                offset,
                std,
                kept: true,
            });
        }
        let mut start = cam;
        start.intrinsics.cx = w / 2.0;
        start.intrinsics.cy = h / 2.0;
        let options = AbsolutePoseRefineOptions {
            loss: self.options.loss,
            refine_focal: true,
            ..AbsolutePoseRefineOptions::default()
        };
        if let Ok(r) = refine_absolute_pose(&start, &pixels, &points, None, &options)
            && r.camera.intrinsics.fx.is_finite()
            && r.camera.intrinsics.fx > 0.0
        {
            self.cams[v] = Some(r.camera);
        }
        Some(PrincipalPointTest {
            offset,
            std,
            kept: false,
        })
    }

    fn choose_lens(&mut self, v: usize, min_gain: f64) -> Option<f64> {
        let cam = self.cams[v]?;
        if cam.intrinsics.distortion.is_zero() {
            return None;
        }
        let (pixels, points) = self.observations_of(v);
        let rms = |c: &Camera| {
            let sq: f64 = pixels
                .iter()
                .zip(&points)
                .map(|(u, x)| c.project(x).map_or(1e8, |p| (p - u).norm_squared()))
                .sum();
            (sq / pixels.len().max(1) as f64).sqrt()
        };
        let mut start = cam;
        start.intrinsics.distortion = Default::default();
        let options = AbsolutePoseRefineOptions {
            loss: self.options.loss,
            refine_focal: true,
            ..AbsolutePoseRefineOptions::default()
        };
        let pinhole = refine_absolute_pose(&start, &pixels, &points, None, &options)
            .ok()?
            .camera;
        let gain = 1.0 - rms(&cam) / rms(&pinhole).max(1e-12);
        if gain < min_gain {
            self.cams[v] = Some(pinhole);
        }
        Some(gain)
    }

    fn alive_points(&self) -> Vec<usize> {
        (0..self.points.len()).filter(|&p| self.points[p].alive).collect()
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            cams: self.cams.clone(),
            track_point: self.track_point.clone(),
            points: self.points.clone(),
        }
    }

    fn restore(&mut self, snapshot: Snapshot) {
        self.cams = snapshot.cams;
        self.track_point = snapshot.track_point;
        self.points = snapshot.points;
    }

    /// The relative pose of a candidate initial pair and its median
    /// triangulation angle (degrees): from its verified pair, or estimated
    /// on the tracks it shares when it was only connected through them.
    fn initial_pose<R: Rng + ?Sized>(
        &self,
        a: usize,
        b: usize,
        pairs: &[VerifiedPair],
        rng: &mut R,
        deadline: &dyn Deadline,
    ) -> Option<(Rigid3, f64)> {
        let given = pairs
            .iter()
            .find_map(|p| match (p.b_from_a, p.median_triangulation_angle_deg) {
                (Some(pose), Some(angle)) if p.a == a && p.b == b => Some((pose, angle)),
                (Some(pose), Some(angle)) if p.a == b && p.b == a => Some((pose.inverse(), angle)),
                _ => None,
            });
        if given.is_some() {
            return given;
        }
        let (ka, kb) = (self.views[a].k?, self.views[b].k?);
        let norm = |k: &Intrinsics, p: &Point2<f64>| Vector2::new((p.x - k.cx) / k.fx, (p.y - k.cy) / k.fy);
        let (mut xa, mut xb) = (Vec::new(), Vec::new());
        for t in &self.tracks.tracks {
            if let (Some(oa), Some(ob)) = (t.iter().find(|o| o.0 == a), t.iter().find(|o| o.0 == b)) {
                xa.push(norm(&ka, &self.views[a].pixels[oa.1 as usize]));
                xb.push(norm(&kb, &self.views[b].pixels[ob.1 as usize]));
            }
        }
        let focal = (ka.fx * ka.fy * kb.fx * kb.fy).powf(0.25);
        estimate_relative_pose(&xa, &xb, focal, &self.options.init_relative_pose, rng, deadline)
            .ok()
            .map(|r| (r.cam2_from_cam1, r.median_triangulation_angle_deg))
    }

    /// Register views one by one (calibrated first unless told otherwise,
    /// most correspondences first), triangulating and adjusting as the model
    /// grows, until no view can join. True when the deadline stopped it.
    fn grow<R: Rng + ?Sized>(&mut self, rng: &mut R, deadline: &dyn Deadline) -> bool {
        let options = self.options;
        let n = self.cams.len();
        let mut failed_at = vec![0usize; n];
        let mut last_global = self.registered().len().max(2);
        loop {
            if deadline.expired() {
                return true;
            }
            let mut best: Option<(bool, usize, usize)> = None;
            for (v, &failed) in failed_at.iter().enumerate() {
                if self.cams[v].is_some() {
                    continue;
                }
                let count = self.count_correspondences(v);
                // A view that failed is retried once it has a quarter more points.
                if failed > 0 && count * 4 < failed * 5 {
                    continue;
                }
                let calibrated = self.views[v].k.is_some() || !options.register_unknown_focal_last;
                let min = if self.views[v].k.is_some() {
                    options.min_registration_points
                } else {
                    options.min_registration_points_unknown_focal
                };
                if count < min {
                    continue;
                }
                let key = (calibrated, count, usize::MAX - v);
                if best.is_none_or(|b| key > b) {
                    best = Some(key);
                }
            }
            let Some((_, count, inv)) = best else {
                return false;
            };
            let v = usize::MAX - inv;
            let ok = self.register(v, rng, deadline);
            if !ok {
                failed_at[v] = count.max(1);
                continue;
            }
            self.triangulate_new(v);
            let mut free = vec![v];
            free.extend(
                self.neighbours(v)
                    .into_iter()
                    .take(options.local_ba_views.saturating_sub(1)),
            );
            let pids = self.select_points(&free, options.local_ba_points_per_view);
            self.bundle(&free, &pids, options.local_ba_iterations, deadline);
            self.filter(&pids, false);
            let registered = self.registered();
            if registered.len() as f64 >= last_global as f64 * options.global_ba_growth {
                let pids = self.select_points(&registered, options.global_ba_points_per_view);
                self.bundle(&registered, &pids, options.global_ba_iterations, deadline);
                self.filter(&pids, false);
                last_global = registered.len();
            }
        }
    }

    /// Try the initial pair (a, b) with `b_from_a`; true on success.
    fn initialise(&mut self, a: usize, b: usize, b_from_a: Rigid3, deadline: &dyn Deadline) -> bool {
        let (Some(ka), Some(kb)) = (self.views[a].k, self.views[b].k) else {
            return false;
        };
        self.cams[a] = Some(Camera::new(ka, Rigid3::identity()));
        self.cams[b] = Some(Camera::new(kb, b_from_a));
        for t in 0..self.tracks.tracks.len() {
            let track = &self.tracks.tracks[t];
            let (Some(oa), Some(ob)) = (
                track.iter().find(|o| o.0 == a).copied(),
                track.iter().find(|o| o.0 == b).copied(),
            ) else {
                continue;
            };
            if let Some((pos, obs)) = self.triangulate_obs(&[oa, ob], a) {
                self.add_point(t, pos, obs);
            }
        }
        if self.points.len() < self.options.init_min_points {
            self.reset();
            return false;
        }
        let all = self.alive_points();
        self.bundle(&[a, b], &all, self.options.global_ba_iterations, deadline);
        self.filter(&all, true);
        if self.alive_points().len() < self.options.init_min_points {
            self.reset();
            return false;
        }
        true
    }
}

/// Per pair of views, the number of tracks seen in both.
fn covisibility(tracks: &Tracks, views: usize) -> Vec<usize> {
    let mut c = vec![0usize; views * views];
    for t in &tracks.tracks {
        for (i, &(a, _)) in t.iter().enumerate() {
            for &(b, _) in &t[i + 1..] {
                c[a * views + b] += 1;
                c[b * views + a] += 1;
            }
        }
    }
    c
}

/// Per pair of views, the number of tracks seen in both and in `query`.
fn covisibility_with(tracks: &Tracks, views: usize, query: usize) -> Vec<usize> {
    let mut c = vec![0usize; views * views];
    for t in tracks.tracks.iter().filter(|t| t.iter().any(|o| o.0 == query)) {
        for (i, &(a, _)) in t.iter().enumerate() {
            for &(b, _) in &t[i + 1..] {
                c[a * views + b] += 1;
                c[b * views + a] += 1;
            }
        }
    }
    c
}

/// How a grown model compares with another: holding the query first, then
/// by registered views.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct ModelRank {
    /// Holds the query and at least [`SfmOptions::around_min_views`] views.
    enough: bool,
    has_query: bool,
    views: usize,
}

/// A model kept aside while another is grown.
struct Snapshot {
    cams: Vec<Option<Camera>>,
    track_point: Vec<u32>,
    points: Vec<Point>,
}

/// Local incremental structure from motion over `views` and their verified
/// `pairs` (see the module docs). Deterministic for a seed. Views that could
/// not be registered have no camera. When the deadline expires after the
/// initial pair, the reconstruction so far is finished off (without further
/// adjustment) and returned with `stopped_by_deadline`.
pub fn reconstruct<R: Rng + ?Sized>(
    views: &[SfmView],
    pairs: &[VerifiedPair],
    options: &SfmOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<Reconstruction, SfmError> {
    reconstruct_impl(views, pairs, None, options, rng, deadline)
}

/// [`reconstruct`] for the sake of one view, `query` (the photo to
/// localize): initial pairs that see most of what it sees are tried first,
/// and when a model grows without it, another is grown from the next pair
/// whose views that model did not hold (at most
/// [`SfmOptions::init_max_models`]). The model holding the query wins, then
/// the one with most views.
///
/// A support set is rarely one connected reconstruction around every
/// query: the query is the hub its selected photos share, and the pair most
/// connected overall may lie in a cluster the query hardly sees.
pub fn reconstruct_around<R: Rng + ?Sized>(
    views: &[SfmView],
    pairs: &[VerifiedPair],
    query: usize,
    options: &SfmOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<Reconstruction, SfmError> {
    if query >= views.len() {
        return Err(SfmError::QueryIndex {
            query,
            views: views.len(),
        });
    }
    reconstruct_impl(views, pairs, Some(query), options, rng, deadline)
}

fn reconstruct_impl<R: Rng + ?Sized>(
    views: &[SfmView],
    pairs: &[VerifiedPair],
    query: Option<usize>,
    options: &SfmOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<Reconstruction, SfmError> {
    for (v, view) in views.iter().enumerate() {
        if let Some(k) = &view.intrinsics
            && !usable_intrinsics(k)
        {
            return Err(SfmError::BadIntrinsics { view: v });
        }
    }
    let calibrated = views.iter().filter(|v| v.intrinsics.is_some()).count();
    if views.len() < 2 || calibrated < 2 {
        return Err(SfmError::TooFewViews {
            views: views.len(),
            calibrated,
        });
    }
    let states: Vec<ViewState> = views
        .iter()
        .map(|view| {
            let mut usable = Vec::with_capacity(view.keypoints.len());
            let pixels = view
                .keypoints
                .iter()
                .map(|kp| {
                    let p = ideal_pixel(view.intrinsics.as_ref(), kp.x, kp.y);
                    usable.push(p.is_some_and(|p| p.x.is_finite() && p.y.is_finite()));
                    p.unwrap_or(Point2::origin())
                })
                .collect();
            ViewState {
                pixels,
                usable,
                k: view.intrinsics.map(|k| Intrinsics {
                    distortion: Default::default(),
                    ..k
                }),
                width: view.width,
                height: view.height,
                focal_prior: view.focal_prior,
            }
        })
        .collect();
    let num_kp: Vec<usize> = views.iter().map(|v| v.keypoints.len()).collect();
    let tracks = build_tracks(&num_kp, pairs, options.min_track_length, |v, k| {
        states[v].usable[k as usize]
    })?;
    let n = views.len();
    let mut st = State {
        options,
        views: states,
        cams: vec![None; n],
        track_point: vec![NONE; tracks.tracks.len()],
        tracks,
        points: Vec::new(),
    };

    // Initial pairs: calibrated, many shared tracks, a wide enough angle;
    // around a query, those that see most of what it sees first.
    let covis = covisibility(&st.tracks, n);
    let seen_with_query = query.map(|q| covisibility_with(&st.tracks, n, q));
    let score = |a: usize, b: usize| match (query, &seen_with_query) {
        (Some(q), _) if q == a || q == b => covis[a * n + b],
        (Some(_), Some(with)) => with[a * n + b],
        _ => 0,
    };
    let mut candidates: Vec<(usize, usize)> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .filter(|&(a, b)| {
            st.views[a].k.is_some() && st.views[b].k.is_some() && covis[a * n + b] >= options.init_min_matches
        })
        .collect();
    candidates.sort_by_key(|&(a, b)| {
        (
            std::cmp::Reverse(score(a, b)),
            std::cmp::Reverse(covis[a * n + b]),
            a,
            b,
        )
    });
    let num_candidates = candidates.len();

    // Grow a model from each candidate in turn until one holds the query (or,
    // without a query, from the first that initialises); keep the best.
    let max_models = if query.is_some() {
        options.init_max_models.max(1)
    } else {
        1
    };
    let mut best: Option<(ModelRank, Snapshot)> = None;
    let mut covered = vec![false; n];
    let mut models = 0;
    let mut stopped = false;
    let mut tried = 0;
    for &(a, b) in &candidates {
        if models >= max_models || tried >= options.init_max_candidates || stopped {
            break;
        }
        if deadline.expired() {
            stopped = true;
            break;
        }
        // Both views already in a model that missed the query: it would grow
        // the same model again.
        if covered[a] && covered[b] {
            continue;
        }
        tried += 1;
        let Some((b_from_a, angle)) = st.initial_pose(a, b, pairs, rng, deadline) else {
            continue;
        };
        if angle.is_nan() || angle < options.init_min_angle_deg {
            continue;
        }
        let ok = st.initialise(a, b, b_from_a, deadline);
        if !ok {
            continue;
        }
        models += 1;
        stopped = st.grow(rng, deadline);
        let registered = st.registered();
        let has_query = query.is_none_or(|q| st.cams[q].is_some());
        let rank = ModelRank {
            enough: has_query && registered.len() >= options.around_min_views,
            has_query,
            views: registered.len(),
        };
        registered.iter().for_each(|&v| covered[v] = true);
        if best.as_ref().is_none_or(|(r, _)| rank > *r) {
            best = Some((rank, st.snapshot()));
        }
        if rank.enough {
            break;
        }
        st.reset();
    }
    if best.is_none() && deadline.expired() {
        return Err(SfmError::Interrupted);
    }
    let Some((_, model)) = best else {
        return Err(SfmError::NoInitialPair {
            candidates: num_candidates,
            min_matches: options.init_min_matches,
            min_angle_deg: options.init_min_angle_deg,
            min_points: options.init_min_points,
        });
    };
    st.restore(model);

    // Final adjustment, then every point re-triangulated on the final cameras.
    let registered = st.registered();
    let selected = st.select_points(&registered, options.final_ba_points_per_view);
    st.bundle(&registered, &selected, options.final_ba_iterations, deadline);
    let mut in_ba = vec![false; st.points.len()];
    selected.iter().for_each(|&p| in_ba[p] = true);
    for (p, &adjusted) in in_ba.iter().enumerate() {
        if !st.points[p].alive || adjusted {
            continue;
        }
        let obs = st.points[p].obs.clone();
        let views: Vec<TriangulationView> = obs
            .iter()
            .filter_map(|&(v, k)| {
                Some(TriangulationView {
                    camera: st.cams[v].as_ref()?,
                    pixel: st.views[v].pixels[k as usize],
                })
            })
            .collect();
        let relaxed = TriangulationOptions {
            min_angle_deg: 0.0,
            max_reprojection_error_px: f64::INFINITY,
            ..options.triangulation
        };
        if let Ok(t) = triangulate(&views, &relaxed) {
            st.points[p].pos = t.point_in_world;
        }
    }
    let all = st.alive_points();
    st.filter(&all, true);
    let principal_point_tests: Vec<Option<PrincipalPointTest>> = (0..n)
        .map(|v| {
            if options.query_principal_point_sigma.is_none() || st.views[v].k.is_some() {
                return None;
            }
            st.choose_principal_point(
                v,
                options.query_principal_point_min_offset,
                options.query_principal_point_min_z,
            )
        })
        .collect();
    let radial_rms_gain: Vec<Option<f64>> = (0..n)
        .map(|v| {
            if !options.query_radial || st.views[v].k.is_some() {
                return None;
            }
            st.choose_lens(v, options.query_radial_min_gain)
        })
        .collect();
    let stopped = stopped || deadline.expired();

    // Output: the given intrinsics for calibrated views, alive points compacted.
    let cameras: Vec<Option<Camera>> = (0..n)
        .map(|v| {
            let cam = st.cams[v]?;
            Some(match views[v].intrinsics {
                Some(k) => Camera::new(k, cam.cam_from_world),
                None => cam,
            })
        })
        .collect();
    let mut points_in_gamma = Vec::new();
    let mut out_tracks = Vec::new();
    let (mut sq, mut count) = (0.0, 0usize);
    for p in st.alive_points() {
        let pt = &st.points[p];
        for &(v, k) in &pt.obs {
            let e = st.reprojection_error(v, k, &pt.pos);
            sq += e * e;
            count += 1;
        }
        points_in_gamma.push(pt.pos);
        let mut obs = pt.obs.clone();
        obs.sort_unstable();
        out_tracks.push(obs);
    }
    Ok(Reconstruction {
        cameras,
        points_in_gamma,
        tracks: out_tracks,
        radial_rms_gain,
        principal_point_tests,
        reprojection_rms_px: if count > 0 {
            (sq / count as f64).sqrt()
        } else {
            0.0
        },
        stopped_by_deadline: stopped,
    })
}
