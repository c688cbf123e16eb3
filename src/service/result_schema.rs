//! The OpenAPI shapes of the engine's result types (`engine::result`), which name
//! no OpenAPI type themselves (the engine's no-I/O rule, ARCHITECTURE.md
//! "Invariants"). Each mirror here has its engine type's name, fields, serde
//! attributes and words, and only describes: nothing builds one. The tests below
//! hold them to the engine types' real JSON, so they cannot drift apart.
//!
//! Fields are documented on the engine types (README.md, "The result JSON");
//! the mirrors repeat the words the served document shows.

// The serde derives only let the `#[serde(...)]` attributes that utoipa reads
// be written; the mirrors are never serialised.
#![allow(dead_code)]

use serde::Serialize;
use utoipa::ToSchema;

/// Accepted (the camera was verified) or rejected (with a stage and reason).
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The camera was verified: `camera`, `validation` and `quality` are set.
    Accepted,
    /// No verified camera: `stage`, `code` and `reason` say where and why.
    Rejected,
}

/// A stage of the pipeline, in order. Used both for progress reports and to
/// say where a photo was rejected.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// Finding the location and the support photos that see what the photo sees.
    Retrieval,
    /// The local structure from motion of the photo and its support photos.
    Reconstruction,
    /// The camera from the photo's 2D–3D correspondences on the mesh.
    Calibration,
    /// The check of the calibrated camera against the reconstruction's.
    Validation,
}

/// Why a photo was rejected, as a stable machine-readable code (kebab-case
/// in JSON, beside the words of `reason`). Each code belongs to one stage;
/// new codes may be added, existing ones keep their meaning.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum RejectionCode {
    TooFewFeatures,
    NoLocationLoaded,
    EmptyIndex,
    NoSimilarPhoto,
    TooFewSimilar,
    LocationNotLoaded,
    NoLocationNearHint,
    ReconstructionFailed,
    QueryNotRegistered,
    TooFewRegisteredSupport,
    NoCamera,
    LensModelMisfit,
    PrincipalPointDisagreement,
    NoAlignment,
    RangeMapsDisagree,
    CamerasDisagree,
    FarFromHint,
}

/// The unit of the location's frame, as its `location.json` says.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    M,
    Sfm,
}

/// The frame the camera is given in: always the location's mesh frame;
/// `geo-referenced` when that frame has a known place on the Earth (the
/// result then carries a `geopose` too), `local` otherwise.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Frame {
    /// The mesh's own frame, with no known place on the Earth.
    Local,
    /// The mesh's frame, placed on the Earth (`geopose` is set).
    GeoReferenced,
}

/// `cam_from_world`: x_in_cam = R·x_in_world + t, R as a unit quaternion `[w, x, y, z]`.
#[derive(Serialize, ToSchema)]
pub struct PoseJson {
    /// R as a unit quaternion, scalar first.
    pub rotation_wxyz: [f64; 4],
    /// t, in the location's units.
    pub translation: [f64; 3],
}

/// The camera found for the query photo, in the location's (mesh's) frame.
/// Pixel (0, 0) is the top-left corner; the camera looks down +z.
#[derive(Serialize, ToSchema)]
pub struct CameraResult {
    /// The photo's width as uploaded (after its EXIF orientation), pixels.
    pub width: u32,
    /// The photo's height, pixels.
    pub height: u32,
    /// The focal length, pixels: the mean of `fx` and `fy`.
    pub focal_px: f64,
    /// The principal point `(cx, cy)`, pixels from the top-left corner.
    pub principal_point: [f64; 2],
    /// The pose: world (the location's mesh frame) to camera.
    pub cam_from_world: PoseJson,
    /// The camera centre in the world frame: -Rᵀ·t.
    pub position: [f64; 3],
    /// Where `focal_px` comes from, so a client knows how far the
    /// validation vouches for it (absent in results stored before it was
    /// reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub focal_source: Option<FocalSource>,
    /// The whole camera model (COLMAP's OPENCV: separate fx, fy, radial k1,
    /// k2, tangential p1, p2): what
    /// `focal_px` and `principal_point` summarise, plus the lens, each part
    /// with where it came from. Pixels of the reported `width × height`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intrinsics: Option<IntrinsicsResult>,
}

/// The camera model of a result: project a point in the camera frame to
/// `(x, y) = (x/z, y/z)`, distort it, with `r²` = x² + y² and
/// `d = 1 + k1 r² + k2 r⁴`, to `x_d = x·d + 2 p1 x y + p2 (r² + 2x²)`,
/// `y_d = y·d + p1 (r² + 2y²) + 2 p2 x y`, then `u = fx·x_d + cx`,
/// `v = fy·y_d + cy` (pixel (0, 0) the top-left corner).
#[derive(Serialize, ToSchema)]
pub struct IntrinsicsResult {
    /// Horizontal focal length, pixels.
    pub fx: f64,
    /// Vertical focal length, pixels.
    pub fy: f64,
    /// Principal point, pixels from the left edge.
    pub cx: f64,
    /// Principal point, pixels from the top edge.
    pub cy: f64,
    /// Radial distortion on normalised coordinates (0, 0: none).
    pub k1: f64,
    /// The radial term in r⁴.
    pub k2: f64,
    /// Tangential (decentring) distortion, COLMAP's OPENCV model (0, 0:
    /// none; absent in results stored before it was estimated).
    #[serde(default)]
    pub p1: f64,
    #[serde(default)]
    pub p2: f64,
    /// Where `cx`, `cy` come from.
    pub principal_point_source: ParameterSource,
    /// Where `k1`, `k2`, `p1`, `p2` come from.
    pub distortion_source: ParameterSource,
}

/// Where a part of the camera model comes from.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ParameterSource {
    Known,
    Calibration,
    Prior,
    Reconstruction,
}

/// Where a result's focal length comes from.
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum FocalSource {
    Known,
    Calibration,
    Reconstruction,
}

/// The geometric check of the paper (range maps from the calibrated and the
/// SfM camera compared): accept iff `e_xor` and `e_ssd` are below their thresholds.
#[derive(Serialize, ToSchema)]
pub struct ValidationResult {
    /// Share of all pixels that are background in exactly one of the two range
    /// maps, in [0, 1].
    pub e_xor: f64,
    /// Mean squared difference of the normalised depths over the pixels
    /// foreground in both maps, in [0, 1].
    pub e_ssd: f64,
    /// Whether both are under their thresholds (`quality.max_e_xor`, `max_e_ssd`).
    pub passed: bool,
}

/// Wall time spent in each stage, milliseconds (0 for a stage not reached).
#[derive(Serialize, ToSchema)]
pub struct Timings {
    /// The retrieval stage.
    #[serde(default)]
    pub retrieval: u64,
    /// The reconstruction stage.
    #[serde(default)]
    pub reconstruction: u64,
    /// The calibration stage.
    #[serde(default)]
    pub calibration: u64,
    /// The validation stage.
    #[serde(default)]
    pub validation: u64,
    /// The whole localization, stages and what lies between them.
    #[serde(default)]
    pub total: u64,
}

/// WGS84 position of a GeoPose.
#[derive(Serialize, ToSchema)]
pub struct GeoPosition {
    /// Latitude, degrees north.
    pub lat: f64,
    /// Longitude, degrees east.
    pub lon: f64,
    /// Ellipsoidal height, metres.
    pub h: f64,
}

/// Orientation of a GeoPose as a unit quaternion (x, y, z, w) from the local
/// east-north-up frame.
#[derive(Serialize, ToSchema)]
pub struct GeoQuaternion {
    /// The vector part's x (east).
    pub x: f64,
    /// The vector part's y (north).
    pub y: f64,
    /// The vector part's z (up).
    pub z: f64,
    /// The scalar part.
    pub w: f64,
}

/// OGC GeoPose 1.0 (Basic-Quaternion), present when the location is geo-referenced.
#[derive(Serialize, ToSchema)]
pub struct GeoPose {
    /// Where the camera stands.
    pub position: GeoPosition,
    /// Which way it looks.
    pub quaternion: GeoQuaternion,
}

/// How far to trust an accepted camera. The accuracies are the
/// calibration's covariance from its inliers scaled by factors measured
/// with `gail eval` so that about 68 % of accepted cameras lie within them
/// (`PipelineOptions::accuracy`; the README says how).
#[derive(Serialize, ToSchema)]
pub struct Quality {
    /// Radius around `camera.position` holding the true centre with about
    /// 68 % confidence, in the location's units.
    pub position_accuracy: f64,
    /// The same in metres, where the location's units are metres or its
    /// frame is geo-referenced (whose scale is known).
    pub position_accuracy_m: Option<f64>,
    /// Angle of the true orientation from the camera's, 68 %, degrees.
    pub rotation_accuracy_deg: f64,
    /// The focal length's relative accuracy, 68 %, per cent (`null` when
    /// the focal length was given).
    pub focal_accuracy_pct: Option<f64>,
    /// The calibration's inliers among its 2D–3D correspondences.
    pub inliers: usize,
    /// The photo's 2D–3D correspondences on the mesh.
    pub correspondences: usize,
    /// Root mean square reprojection error of the inliers, pixels of the photo.
    pub inlier_rms_px: f64,
    /// The validation's thresholds, beside `validation.e_xor` and `e_ssd`.
    pub max_e_xor: f64,
    /// The threshold on `validation.e_ssd`.
    pub max_e_ssd: f64,
}

/// The answer for one photo (README.md, "The result JSON").
#[derive(Serialize, ToSchema)]
pub struct LocalizationResult {
    pub status: Status,
    /// The location the photo was localized on (or voted for before a rejection).
    pub location: Option<String>,
    /// Where the photo was rejected; `null` when accepted.
    pub stage: Option<Stage>,
    /// Why the photo was rejected; `null` when accepted.
    pub reason: Option<String>,
    /// The reason as a stable code ([`RejectionCode`]); `null` when
    /// accepted (and in results stored before codes existed).
    #[serde(default)]
    pub code: Option<RejectionCode>,
    /// The unit of the location's frame (`null` when no location was chosen).
    #[serde(default)]
    pub units: Option<Units>,
    /// The frame of `camera` (`null` when no location was chosen).
    #[serde(default)]
    pub frame: Option<Frame>,
    /// The verified camera (accepted only).
    pub camera: Option<CameraResult>,
    /// The validation's figures, where it compared the range maps.
    pub validation: Option<ValidationResult>,
    /// How far to trust the camera (accepted only; `null` in results
    /// stored before it existed).
    #[serde(default)]
    pub quality: Option<Quality>,
    /// Time spent, milliseconds.
    pub timings_ms: Timings,
    /// The camera as an OGC GeoPose (accepted on a geo-referenced location only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geopose: Option<GeoPose>,
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use serde_json::Value;
    use utoipa::openapi::{RefOr, Schema};

    use crate::engine::result as engine;

    /// Every mirror's schema, as JSON, by name.
    fn schemas() -> BTreeMap<String, Value> {
        let mut all = Vec::<(String, RefOr<Schema>)>::new();
        <super::LocalizationResult as utoipa::ToSchema>::schemas(&mut all);
        all.push((
            "LocalizationResult".into(),
            <super::LocalizationResult as utoipa::PartialSchema>::schema(),
        ));
        all.into_iter()
            .map(|(name, s)| (name, serde_json::to_value(s).expect("a schema serialises")))
            .collect()
    }

    /// The schema a `$ref` or an `Option`'s `oneOf: [null, $ref]` names, if any.
    fn referenced<'a>(schema: &'a Value, all: &'a BTreeMap<String, Value>) -> Option<&'a Value> {
        let name = |r: &Value| {
            r.as_str()?
                .strip_prefix("#/components/schemas/")
                .map(str::to_owned)
        };
        if let Some(r) = schema.get("$ref") {
            return all.get(&name(r)?);
        }
        schema
            .get("oneOf")?
            .as_array()?
            .iter()
            .find_map(|s| s.get("$ref").and_then(name))
            .and_then(|n| all.get(&n))
    }

    /// `value` (the engine type's JSON) against `schema` (its mirror's): the same
    /// properties, each required one present, enum values listed, recursively.
    fn check(path: &str, value: &Value, schema: &Value, all: &BTreeMap<String, Value>) {
        let schema = referenced(schema, all).unwrap_or(schema);
        match value {
            Value::Object(fields) => {
                let props = schema["properties"]
                    .as_object()
                    .unwrap_or_else(|| panic!("{path}: the mirror has no properties: {schema}"));
                let names = |m: &serde_json::Map<String, Value>| m.keys().cloned().collect::<Vec<_>>();
                assert_eq!(names(fields), names(props), "{path}: fields");
                for r in schema["required"].as_array().into_iter().flatten() {
                    assert!(fields.contains_key(r.as_str().unwrap()), "{path}: {r} required");
                }
                for (k, v) in fields {
                    check(&format!("{path}.{k}"), v, &props[k], all);
                }
            }
            Value::String(s) if schema.get("enum").is_some() => {
                assert!(
                    schema["enum"].as_array().unwrap().contains(value),
                    "{path}: {s} not in {}",
                    schema["enum"]
                );
            }
            _ => {}
        }
    }

    fn accepted() -> engine::LocalizationResult {
        let pose = engine::PoseJson {
            rotation_wxyz: [1.0, 0.0, 0.0, 0.0],
            translation: [0.0, 0.0, 1.0],
        };
        engine::LocalizationResult {
            status: engine::Status::Accepted,
            location: Some("plaza".into()),
            stage: None,
            reason: None,
            code: None,
            units: Some(engine::Units::M),
            frame: Some(engine::Frame::GeoReferenced),
            camera: Some(engine::CameraResult {
                width: 640,
                height: 480,
                focal_px: 500.0,
                principal_point: [320.0, 240.0],
                cam_from_world: pose,
                position: [0.0, 0.0, -1.0],
                focal_source: Some(engine::FocalSource::Calibration),
                intrinsics: Some(engine::IntrinsicsResult {
                    fx: 500.0,
                    fy: 500.0,
                    cx: 320.0,
                    cy: 240.0,
                    k1: -0.1,
                    k2: 0.01,
                    p1: 0.0,
                    p2: 0.0,
                    principal_point_source: engine::ParameterSource::Prior,
                    distortion_source: engine::ParameterSource::Reconstruction,
                }),
            }),
            validation: Some(engine::ValidationResult {
                e_xor: 0.01,
                e_ssd: 0.001,
                passed: true,
            }),
            quality: Some(engine::Quality {
                position_accuracy: 0.01,
                position_accuracy_m: Some(0.01),
                rotation_accuracy_deg: 0.1,
                focal_accuracy_pct: Some(0.5),
                inliers: 100,
                correspondences: 120,
                inlier_rms_px: 0.8,
                max_e_xor: 0.05,
                max_e_ssd: 0.01,
            }),
            timings_ms: engine::Timings::default(),
            geopose: Some(engine::GeoPose {
                position: engine::GeoPosition {
                    lat: 45.0,
                    lon: 7.0,
                    h: 300.0,
                },
                quaternion: engine::GeoQuaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            }),
        }
    }

    #[test]
    fn the_mirrors_describe_the_engines_json() {
        let all = schemas();
        let root = &all["LocalizationResult"];
        check("accepted", &serde_json::to_value(accepted()).unwrap(), root, &all);
        // Every code, units, frame and source a result can carry is in its enum.
        for code in engine::RejectionCode::ALL {
            let mut r = engine::LocalizationResult::rejected(Some("plaza".into()), code, "why");
            (r.units, r.frame) = (Some(engine::Units::Sfm), Some(engine::Frame::Local));
            let mut json = serde_json::to_value(r).unwrap();
            // The fields a rejection leaves out are in the schema (checked above);
            // here the present ones are checked.
            let obj = json.as_object_mut().unwrap();
            for k in ["camera", "validation", "quality", "geopose"] {
                obj.remove(k);
            }
            for (k, v) in obj.iter() {
                check(&format!("rejected.{k}"), v, &root["properties"][k], &all);
            }
        }
        for source in [engine::FocalSource::Known, engine::FocalSource::Reconstruction] {
            let mut r = accepted();
            r.camera.as_mut().unwrap().focal_source = Some(source);
            for p in [
                engine::ParameterSource::Known,
                engine::ParameterSource::Calibration,
            ] {
                r.camera
                    .as_mut()
                    .unwrap()
                    .intrinsics
                    .as_mut()
                    .unwrap()
                    .principal_point_source = p;
                check("sources", &serde_json::to_value(&r).unwrap(), root, &all);
            }
        }
    }

    #[test]
    fn a_mirror_that_drifts_is_caught() {
        let all = schemas();
        let mut json = serde_json::to_value(accepted()).unwrap();
        json["camera"]["lens"] = Value::from(1.0);
        let drifted = std::panic::catch_unwind(|| check("x", &json, &all["LocalizationResult"], &all));
        assert!(drifted.is_err(), "a field the mirror lacks passed");
        let mut json = serde_json::to_value(accepted()).unwrap();
        json["code"] = Value::from("no-such-code");
        let drifted = std::panic::catch_unwind(|| check("x", &json, &all["LocalizationResult"], &all));
        assert!(drifted.is_err(), "a code the mirror lacks passed");
    }
}
