//! Writes a generated site ([`crate::engine::synth`]) as a location folder:
//! `location.json`, `mesh.ply`, `images/NNNN.png`, `queries/` (photos and
//! `queries.json` with the true cameras) and `negatives/` (photos of another
//! site and `negatives.json`). PNG keeps the rendered pixels exactly. The
//! folder is staged and renamed into place, so a failed write leaves nothing.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::engine::geometry::CameraJson;
use crate::engine::synth::{SynthPhoto, SyntheticLocation};
use crate::io::error::{IoError, Result};
use crate::io::location::{
    LocationFile, NEGATIVES_DIR, NegativeEntry, NegativesFile, PhotoEntry, QUERIES_DIR, QueriesFile,
    QueryEntry, StagedDir, write_location_file, write_negatives, write_queries,
};
use crate::io::ply::write_ply_file;

/// The mesh file of a written synthetic location.
pub const MESH_FILE: &str = "mesh.ply";
/// The support photos' folder.
pub const IMAGES_DIR: &str = "images";

/// Write `loc` to `out` (refusing a non-empty `out` unless `overwrite`) under
/// the location name `name`; returns the final folder.
pub fn write_synthetic_location(
    loc: &SyntheticLocation,
    name: &str,
    out: &Path,
    overwrite: bool,
) -> Result<PathBuf> {
    let staged = StagedDir::new(out, overwrite)?;
    let dir = staged.path();
    for sub in [IMAGES_DIR, QUERIES_DIR, NEGATIVES_DIR] {
        let p = dir.join(sub);
        std::fs::create_dir_all(&p).map_err(|e| IoError::file(&p, e))?;
    }
    write_ply_file(&loc.scene.mesh, &dir.join(MESH_FILE))?;

    let mut meta = LocationFile::new(name, "m", MESH_FILE);
    meta.up = Some([0.0, 0.0, 1.0]);
    meta.photos = loc
        .support
        .iter()
        .map(|p| PhotoEntry {
            image: format!("{IMAGES_DIR}/{}.png", p.name),
            camera: CameraJson::from(&p.camera),
        })
        .collect();
    write_images(&dir.join(IMAGES_DIR), &loc.support)?;
    write_location_file(dir, &meta)?;

    let queries = QueriesFile::new(
        loc.queries
            .iter()
            .map(|p| {
                QueryEntry::from(PhotoEntry {
                    image: format!("{}.png", p.name),
                    camera: CameraJson::from(&p.camera),
                })
            })
            .collect(),
    );
    write_images(&dir.join(QUERIES_DIR), &loc.queries)?;
    write_queries(dir, &queries)?;

    let negatives = NegativesFile::new(
        loc.negatives
            .iter()
            .map(|p| NegativeEntry {
                image: format!("{}.png", p.name),
                width: p.image.width(),
                height: p.image.height(),
            })
            .collect(),
    );
    write_images(&dir.join(NEGATIVES_DIR), &loc.negatives)?;
    write_negatives(dir, &negatives)?;
    staged.commit()
}

/// `folder/NAME.png` for every photo, encoded in parallel.
fn write_images(folder: &Path, photos: &[SynthPhoto]) -> Result<()> {
    photos.par_iter().try_for_each(|p| {
        let path = folder.join(format!("{}.png", p.name));
        write_png(&path, &p.image)
    })
}

fn write_png(path: &Path, image: &image::RgbImage) -> Result<()> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let file = std::fs::File::create(path).map_err(|e| IoError::file(path, e))?;
    let mut w = std::io::BufWriter::new(file);
    PngEncoder::new_with_quality(&mut w, CompressionType::Fast, FilterType::Adaptive)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| IoError::invalid(path, format!("cannot encode PNG: {e}")))?;
    std::io::Write::flush(&mut w).map_err(|e| IoError::file(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::synth::{SynthOptions, generate};
    use crate::io::location::{Location, read_negatives, read_queries};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn writes_a_complete_location_byte_identically() {
        let options = SynthOptions {
            support: 3,
            queries: 1,
            negatives: 1,
            ..SynthOptions::tiny()
        };
        let loc = generate(&options, &mut ChaCha8Rng::seed_from_u64(7));
        let root = tempfile::tempdir().unwrap();
        let a = write_synthetic_location(&loc, "synth-7", &root.path().join("a"), false).unwrap();
        let b = write_synthetic_location(&loc, "synth-7", &root.path().join("b"), false).unwrap();
        assert!(
            write_synthetic_location(&loc, "synth-7", &a, false).is_err(),
            "refuses to overwrite"
        );

        let opened = Location::open(&a).unwrap();
        assert_eq!(opened.mesh, loc.scene.mesh, "the mesh reads back exactly");
        assert_eq!(opened.meta.photos.len(), 3);
        assert_eq!(opened.meta.up, Some([0.0, 0.0, 1.0]));
        assert_eq!(opened.cameras()[1], loc.support[1].camera);
        let png = image::open(opened.photo_path(2)).unwrap().to_rgb8();
        assert_eq!(png, loc.support[2].image);
        let queries = opened.queries().unwrap();
        assert_eq!(queries.len(), 1);
        assert_eq!(queries[0].truth, loc.queries[0].camera);
        assert!(queries[0].path.is_file());
        assert_eq!(opened.negatives().unwrap().len(), 1);
        assert!(read_queries(&a).unwrap().is_some() && read_negatives(&a).unwrap().is_some());

        for rel in [
            "location.json",
            "mesh.ply",
            "images/0001.png",
            "queries/queries.json",
            "queries/0000.png",
            "negatives/negatives.json",
            "negatives/0000.png",
        ] {
            let (x, y) = (
                std::fs::read(a.join(rel)).unwrap(),
                std::fs::read(b.join(rel)).unwrap(),
            );
            assert!(x == y, "{rel} differs between two writes");
        }
    }
}
