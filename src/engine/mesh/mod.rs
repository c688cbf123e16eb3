//! Triangle meshes: the site model the photos are localized on.

pub(crate) mod bvh;
pub mod decimate;
pub mod depth;
pub mod raycast;

pub use decimate::decimate;
pub use depth::{DepthKind, DepthMap, DepthMapOptions, render_depth};
pub use raycast::{Hit, RayCaster, RayCasterOptions};

use nalgebra::{Point3, Vector3};

/// An axis-aligned box. An empty box has `min > max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The smallest x, y and z of the box.
    pub min: Point3<f64>,
    /// The largest x, y and z of the box.
    pub max: Point3<f64>,
}

impl Aabb {
    /// The box of no point (`min` +∞, `max` −∞): growing it by a point gives
    /// that point.
    pub fn empty() -> Self {
        Self {
            min: Point3::from(Vector3::repeat(f64::INFINITY)),
            max: Point3::from(Vector3::repeat(f64::NEG_INFINITY)),
        }
    }

    /// Holds no point (`min > max` on some axis, or NaN).
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// Enlarged to hold `p`.
    pub fn grow(&mut self, p: &Point3<f64>) {
        self.min = self.min.inf(p);
        self.max = self.max.sup(p);
    }

    /// The smallest box holding `points` (empty for none).
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point3<f64>>) -> Self {
        let mut b = Self::empty();
        for p in points {
            b.grow(p);
        }
        b
    }

    /// The middle of `min` and `max`.
    pub fn centre(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// `max − min`: the box's size along each axis.
    pub fn extent(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// Length of the diagonal (0 for an empty box).
    pub fn diagonal(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.extent().norm()
        }
    }
}

/// An indexed triangle mesh with f64 positions.
///
/// Invariant (checked by [`Mesh::new`]): every index is below `positions.len()`
/// and every position is finite.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    positions: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

/// Why a mesh cannot be built from the given arrays.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A triangle names a vertex the mesh lacks.
    #[error("triangle {triangle} uses vertex {index}, but the mesh has {vertices} vertices")]
    IndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The vertex index it names.
        index: u32,
        /// Vertices in the mesh.
        vertices: usize,
    },
    /// A position has a NaN or infinite coordinate.
    #[error("vertex {vertex} is not finite")]
    NonFinite {
        /// Index of the vertex.
        vertex: usize,
    },
}

impl Mesh {
    /// A mesh of `positions` and `triangles` (three vertex indices each),
    /// checked: every index in range, every position finite.
    pub fn new(positions: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        if let Some(vertex) = positions
            .iter()
            .position(|p| !p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError::NonFinite { vertex });
        }
        let n = positions.len();
        for (i, t) in triangles.iter().enumerate() {
            for &index in t {
                if index as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: i,
                        index,
                        vertices: n,
                    });
                }
            }
        }
        Ok(Self { positions, triangles })
    }

    /// The vertices, in the mesh's frame σ.
    pub fn positions(&self) -> &[Point3<f64>] {
        &self.positions
    }

    /// The triangles, as indices into [`Self::positions`].
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// The corners of triangle `i`.
    pub fn triangle(&self, i: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Bounds of the vertices that triangles use (all vertices if none).
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter())
    }

    /// Area-weighted centroid of the surface (vertex mean for a mesh without area).
    pub fn centroid(&self) -> Point3<f64> {
        let mut sum = Vector3::zeros();
        let mut area = 0.0;
        for i in 0..self.triangles.len() {
            let [a, b, c] = self.triangle(i);
            let w = (b - a).cross(&(c - a)).norm();
            sum += (a.coords + b.coords + c.coords) * (w / 3.0);
            area += w;
        }
        if area > 0.0 {
            Point3::from(sum / area)
        } else if !self.positions.is_empty() {
            Point3::from(
                self.positions.iter().map(|p| p.coords).sum::<Vector3<f64>>() / self.positions.len() as f64,
            )
        } else {
            Point3::origin()
        }
    }

    /// Unit normal of triangle `i` (right-handed winding); zero if degenerate.
    pub fn triangle_normal(&self, i: usize) -> Vector3<f64> {
        let [a, b, c] = self.triangle(i);
        (b - a)
            .cross(&(c - a))
            .try_normalize(0.0)
            .unwrap_or_else(Vector3::zeros)
    }

    /// Append another mesh (indices shifted).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_checks_indices_and_finiteness() {
        let p = vec![
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        assert!(Mesh::new(p.clone(), vec![[0, 1, 2]]).is_ok());
        assert_eq!(
            Mesh::new(p.clone(), vec![[0, 1, 3]]),
            Err(MeshError::IndexOutOfRange {
                triangle: 0,
                index: 3,
                vertices: 3
            })
        );
        let mut bad = p;
        bad[1].x = f64::NAN;
        assert_eq!(Mesh::new(bad, vec![]), Err(MeshError::NonFinite { vertex: 1 }));
    }

    #[test]
    fn bounds_centroid_append() {
        let p = vec![
            Point3::origin(),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(0.0, 2.0, 0.0),
        ];
        let mut m = Mesh::new(p, vec![[0, 1, 2]]).unwrap();
        assert_eq!(m.bounds().max, Point3::new(2.0, 2.0, 0.0));
        assert!((m.centroid() - Point3::new(2.0 / 3.0, 2.0 / 3.0, 0.0)).norm() < 1e-12);
        assert_eq!(m.triangle_normal(0), Vector3::z());
        let other = m.clone();
        m.append(&other);
        assert_eq!(m.num_triangles(), 2);
        assert_eq!(m.triangles()[1], [3, 4, 5]);
    }
}
