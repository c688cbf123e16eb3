//! How much of a camera's view a mesh fills: rays through a grid of pixel
//! centres, the share that meets the surface. Used by the importer to name
//! cameras that do not see their site's model.

use nalgebra::Point2;
use rayon::prelude::*;

use super::RayCaster;
use crate::engine::geometry::Camera;

/// Options of [`view_coverage`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoverageOptions {
    /// Grid columns; rows follow the image's aspect ratio (at least 1).
    pub columns: u32,
}

impl Default for CoverageOptions {
    fn default() -> Self {
        Self { columns: 64 }
    }
}

/// Share of the view (in `[0, 1]`) where a ray through the pixel meets the
/// mesh: samples at the centres of a `columns × rows` grid of cells. A pixel
/// whose distortion cannot be inverted counts as a miss.
pub fn view_coverage(caster: &RayCaster, camera: &Camera, options: &CoverageOptions) -> f64 {
    let k = &camera.intrinsics;
    let cols = options.columns.max(1);
    let rows = ((cols as f64 * k.height as f64 / k.width.max(1) as f64).round() as u32).max(1);
    let (cell_w, cell_h) = (k.width as f64 / cols as f64, k.height as f64 / rows as f64);
    let hits: usize = (0..rows * cols)
        .into_par_iter()
        .with_min_len(64)
        .filter(|&i| {
            let (r, c) = (i / cols, i % cols);
            let px = Point2::new((c as f64 + 0.5) * cell_w, (r as f64 + 0.5) * cell_h);
            camera
                .ray_in_world(&px)
                .is_some_and(|ray| caster.any_hit(&ray, f64::INFINITY))
        })
        .count();
    hits as f64 / (rows * cols) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use crate::engine::mesh::{Mesh, RayCasterOptions};
    use nalgebra::{Point3, Vector3};

    #[test]
    fn half_covered_view() {
        // A big square in the plane x = 0, covering world y < 0 only.
        let mesh = Mesh::new(
            vec![
                Point3::new(0.0, -100.0, -100.0),
                Point3::new(0.0, 0.0, -100.0),
                Point3::new(0.0, 0.0, 100.0),
                Point3::new(0.0, -100.0, 100.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let caster = RayCaster::new(&mesh, &RayCasterOptions::default());
        let k = Intrinsics::centred(640, 480, 500.0);
        let c = Camera::look_at(k, Point3::new(10.0, 0.0, 0.0), Point3::origin(), Vector3::z());
        let cov = view_coverage(&caster, &c, &CoverageOptions::default());
        assert!((cov - 0.5).abs() < 0.02, "{cov}");
        let away = Camera::look_at(
            k,
            Point3::new(10.0, 0.0, 0.0),
            Point3::new(20.0, 0.0, 0.0),
            Vector3::z(),
        );
        assert_eq!(view_coverage(&caster, &away, &CoverageOptions::default()), 0.0);
    }
}
