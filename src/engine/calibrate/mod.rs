//! Calibration on the mesh (the paper's third stage): matched support
//! features lifted onto the mesh, then the query's camera `C_X` from those
//! 2D–3D correspondences.
//!
//! A support photo's feature matched to a query feature gives a 2D–3D
//! correspondence by casting the feature's ray through the support camera
//! `S_i` onto the mesh `M`. The paper keeps every such correspondence,
//! duplicates included (one query feature may match several support photos);
//! so does [`lift_matches`], and it records which query feature each came from
//! so a sampler can avoid repeating one.
//!
//! [`calibrate`] turns them into a camera, by the paper's method (RANSAC over
//! Tsai calibrations scored by casting the query features onto the mesh,
//! [`paper`]) or the improved one (P4Pf LO-RANSAC and refinement of focal
//! and principal point), with or without known intrinsics.

mod calibration;
pub mod joint;
pub mod paper;
pub mod points;

pub use calibration::{
    Calibration, CalibrationError, CalibrationMethod, CalibrationOptions, ImprovedOptions, LensSensitivity,
    PaperOptions, PrincipalPointPolicy, calibrate, default_pose_options, default_radial, with_borrowed_lens,
    with_lens_refit,
};
pub use points::{
    PointOptions, PointSource, PointStats, SupportView, ViewMatches, correspondences_from_matches,
};

use nalgebra::{Point2, Point3};

use crate::engine::features::{Keypoint, Match};
use crate::engine::geometry::Camera;
use crate::engine::mesh::RayCaster;

/// 2D (query) – 3D (mesh) correspondences.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Correspondences {
    /// Query pixels.
    pub pixels: Vec<Point2<f64>>,
    /// Mesh points, in the mesh frame σ.
    pub points: Vec<Point3<f64>>,
    /// Index of the query feature of each correspondence.
    pub query_features: Vec<usize>,
    /// The support observations each point was made from: `(view, pixel)`
    /// with `view` an index into the support views the correspondences were
    /// built from. Empty when not recorded ([`lift_matches`]); otherwise one
    /// entry per correspondence.
    pub support_pixels: Vec<Vec<(usize, Point2<f64>)>>,
}

impl Correspondences {
    /// Number of correspondences (query pixel, mesh point, feature).
    pub fn len(&self) -> usize {
        self.pixels.len()
    }

    /// No correspondence.
    pub fn is_empty(&self) -> bool {
        self.pixels.is_empty()
    }

    /// Add one correspondence with the support observations its point was
    /// made from (keeps the four columns in step).
    pub fn push(
        &mut self,
        pixel: Point2<f64>,
        point: Point3<f64>,
        query_feature: usize,
        support_pixels: Vec<(usize, Point2<f64>)>,
    ) {
        self.pixels.push(pixel);
        self.points.push(point);
        self.query_features.push(query_feature);
        self.support_pixels.push(support_pixels);
    }
}

/// Add to `out` the correspondences of `matches` between the query's keypoints
/// and one support photo's (`support_camera`, `support_keypoints`) whose rays
/// meet the mesh. Returns how many rays missed it.
pub fn lift_matches(
    caster: &RayCaster,
    support_camera: &Camera,
    support_keypoints: &[Keypoint],
    query_keypoints: &[Keypoint],
    matches: &[Match],
    out: &mut Correspondences,
) -> usize {
    let mut missed = 0;
    for m in matches {
        let s = &support_keypoints[m.train as usize];
        let q = &query_keypoints[m.query as usize];
        let hit = support_camera
            .ray_in_world(&Point2::new(s.x as f64, s.y as f64))
            .and_then(|ray| caster.closest_hit(&ray, f64::INFINITY));
        match hit {
            Some(hit) => {
                out.pixels.push(Point2::new(q.x as f64, q.y as f64));
                out.points.push(hit.point_in_world);
                out.query_features.push(m.query as usize);
            }
            None => missed += 1,
        }
    }
    missed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use crate::engine::mesh::Mesh;
    use nalgebra::Vector3;

    fn keypoint(x: f32, y: f32) -> Keypoint {
        Keypoint {
            x,
            y,
            scale: 2.0,
            orientation: 0.0,
            response: 1.0,
            octave: 0,
        }
    }

    #[test]
    fn lifts_onto_the_mesh_and_counts_misses() {
        // A wall z = 0 spanning [-5, 5]², seen from z = 10 looking down −z.
        let mesh = Mesh::new(
            vec![
                Point3::new(-5.0, -5.0, 0.0),
                Point3::new(5.0, -5.0, 0.0),
                Point3::new(5.0, 5.0, 0.0),
                Point3::new(-5.0, 5.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let caster = RayCaster::new(&mesh, &Default::default());
        let k = Intrinsics::centred(100, 100, 100.0);
        let support = Camera::look_at(k, Point3::new(0.0, 0.0, 10.0), Point3::origin(), Vector3::y());
        // Support keypoint at the image centre sees (0, 0, 0); one at the
        // corner sees beyond the wall (|x| = 5 at 10 m needs 50 px: at 0 px it is 5 m off).
        let support_kp = [keypoint(50.0, 50.0), keypoint(0.0, 0.0), keypoint(-500.0, 50.0)];
        let query_kp = [keypoint(10.0, 20.0), keypoint(30.0, 40.0)];
        let matches = [
            Match {
                query: 0,
                train: 0,
                distance_sq: 0,
            },
            Match {
                query: 1,
                train: 2,
                distance_sq: 0,
            },
            Match {
                query: 1,
                train: 0,
                distance_sq: 0,
            },
        ];
        let mut out = Correspondences::default();
        let missed = lift_matches(&caster, &support, &support_kp, &query_kp, &matches, &mut out);
        assert_eq!(missed, 1);
        assert_eq!(out.len(), 2);
        assert!((out.points[0] - Point3::origin()).norm() < 1e-9);
        assert_eq!(out.pixels[0], Point2::new(10.0, 20.0));
        // The same support feature lifted for two query features: kept twice.
        assert_eq!(out.query_features, vec![0, 1]);
    }
}
