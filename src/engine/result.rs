//! The localization result: the contract README.md's "The result JSON" documents, shared by the CLI
//! (`gail localize`) and the HTTP service.
//!
//! Pure data. The pipeline produces it, the shells serialise it. A rejection
//! is a result (`status: rejected` with the `stage` where it happened and a
//! `reason`), never an error.
//!
//! The service's OpenAPI document describes these types through mirrors
//! (`service::result_schema`), held to this JSON by its tests.

use serde::{Deserialize, Serialize};

/// Accepted (the camera was verified) or rejected (with a stage and reason).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The camera was verified: `camera`, `validation` and `quality` are set.
    Accepted,
    /// No verified camera: `stage`, `code` and `reason` say where and why.
    Rejected,
}

impl Status {
    /// The status as it appears in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Accepted => "accepted",
            Status::Rejected => "rejected",
        }
    }
}

/// A stage of the pipeline, in order. Used both for progress reports and to
/// say where a photo was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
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

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 4] = [
        Stage::Retrieval,
        Stage::Reconstruction,
        Stage::Calibration,
        Stage::Validation,
    ];

    /// The stage as it appears in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Retrieval => "retrieval",
            Stage::Reconstruction => "reconstruction",
            Stage::Calibration => "calibration",
            Stage::Validation => "validation",
        }
    }

    /// The stage named `s` as in JSON (`None`: no such stage).
    pub fn parse(s: &str) -> Option<Stage> {
        Stage::ALL.into_iter().find(|st| st.as_str() == s)
    }
}

/// Why a photo was rejected, as a stable machine-readable code (kebab-case
/// in JSON, beside the words of `reason`). Each code belongs to one stage
/// ([`RejectionCode::stage`]); new codes may be added, existing ones keep
/// their meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RejectionCode {
    /// Retrieval: too few SIFT features in the photo (blank, blurred, tiny).
    TooFewFeatures,
    /// Retrieval: no location is loaded.
    NoLocationLoaded,
    /// Retrieval: the retrieval index holds no support photo (all excluded).
    EmptyIndex,
    /// Retrieval: no support photo shares a visual word with the photo.
    NoSimilarPhoto,
    /// Retrieval: too few support photos of one location look like the photo.
    TooFewSimilar,
    /// Retrieval: the winning location is indexed but not loaded.
    LocationNotLoaded,
    /// Retrieval: no geo-referenced location lies within the position hint
    /// (or the photo's GPS position) and its radius.
    NoLocationNearHint,
    /// Reconstruction: the local structure from motion failed.
    ReconstructionFailed,
    /// Reconstruction: the photo could not be registered among its neighbours.
    QueryNotRegistered,
    /// Reconstruction: too few support photos registered with it.
    TooFewRegisteredSupport,
    /// Calibration: no camera from the photo's 2D–3D correspondences.
    NoCamera,
    /// Validation: the calibrated camera's residuals keep a radial
    /// structure (a lens its model lacks).
    LensModelMisfit,
    /// Validation: the two branches' principal points lie too far apart
    /// (a cropped photo held at the centre).
    PrincipalPointDisagreement,
    /// Validation: the local reconstruction cannot be aligned with the
    /// support cameras (too few, no similarity, mirrored).
    NoAlignment,
    /// Validation: the two cameras' range maps of the mesh disagree
    /// (E_XOR or E_SSD over its threshold, or no shared foreground).
    RangeMapsDisagree,
    /// Validation: the maps agree but the two cameras differ directly by
    /// more than the pose agreement allows.
    CamerasDisagree,
    /// Validation: the verified camera stands farther from the position
    /// hint (or the photo's GPS position) than its radius and the camera's
    /// own accuracy.
    FarFromHint,
}

impl RejectionCode {
    /// Every code, by stage.
    pub const ALL: [RejectionCode; 17] = [
        RejectionCode::TooFewFeatures,
        RejectionCode::NoLocationLoaded,
        RejectionCode::EmptyIndex,
        RejectionCode::NoSimilarPhoto,
        RejectionCode::TooFewSimilar,
        RejectionCode::LocationNotLoaded,
        RejectionCode::NoLocationNearHint,
        RejectionCode::ReconstructionFailed,
        RejectionCode::QueryNotRegistered,
        RejectionCode::TooFewRegisteredSupport,
        RejectionCode::NoCamera,
        RejectionCode::LensModelMisfit,
        RejectionCode::PrincipalPointDisagreement,
        RejectionCode::NoAlignment,
        RejectionCode::RangeMapsDisagree,
        RejectionCode::CamerasDisagree,
        RejectionCode::FarFromHint,
    ];

    /// The stage the code belongs to.
    pub fn stage(self) -> Stage {
        use RejectionCode::*;
        match self {
            TooFewFeatures | NoLocationLoaded | EmptyIndex | NoSimilarPhoto | TooFewSimilar
            | LocationNotLoaded | NoLocationNearHint => Stage::Retrieval,
            ReconstructionFailed | QueryNotRegistered | TooFewRegisteredSupport => Stage::Reconstruction,
            NoCamera => Stage::Calibration,
            LensModelMisfit
            | PrincipalPointDisagreement
            | NoAlignment
            | RangeMapsDisagree
            | CamerasDisagree
            | FarFromHint => Stage::Validation,
        }
    }

    /// The code as it appears in JSON.
    pub fn as_str(self) -> &'static str {
        use RejectionCode::*;
        match self {
            TooFewFeatures => "too-few-features",
            NoLocationLoaded => "no-location-loaded",
            EmptyIndex => "empty-index",
            NoSimilarPhoto => "no-similar-photo",
            TooFewSimilar => "too-few-similar",
            LocationNotLoaded => "location-not-loaded",
            NoLocationNearHint => "no-location-near-hint",
            ReconstructionFailed => "reconstruction-failed",
            QueryNotRegistered => "query-not-registered",
            TooFewRegisteredSupport => "too-few-registered-support",
            NoCamera => "no-camera",
            LensModelMisfit => "lens-model-misfit",
            PrincipalPointDisagreement => "principal-point-disagreement",
            NoAlignment => "no-alignment",
            RangeMapsDisagree => "range-maps-disagree",
            CamerasDisagree => "cameras-disagree",
            FarFromHint => "far-from-hint",
        }
    }
}

/// The unit of the location's frame, as its `location.json` says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Metres.
    M,
    /// Arbitrary structure-from-motion units (a similarity away from metres).
    Sfm,
}

impl Units {
    /// `"m"` is metres; anything else is arbitrary units.
    pub fn of(location_units: &str) -> Self {
        if location_units == "m" {
            Units::M
        } else {
            Units::Sfm
        }
    }
}

/// The frame the camera is given in: always the location's mesh frame;
/// `geo-referenced` when that frame has a known place on the Earth (the
/// result then carries a `geopose` too), `local` otherwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Frame {
    /// The mesh's own frame, with no known place on the Earth.
    Local,
    /// The mesh's frame, placed on the Earth (`geopose` is set).
    GeoReferenced,
}

/// `cam_from_world`: x_in_cam = R·x_in_world + t, R as a unit quaternion `[w, x, y, z]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseJson {
    /// R as a unit quaternion, scalar first.
    pub rotation_wxyz: [f64; 4],
    /// t, in the location's units.
    pub translation: [f64; 3],
}

/// The camera found for the query photo, in the location's (mesh's) frame.
/// Pixel (0, 0) is the top-left corner; the camera looks down +z.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterSource {
    /// The caller's intrinsics, used as given.
    Known,
    /// Estimated by the calibration, where the correspondences pinned it.
    Calibration,
    /// Held at its prior (the image centre; no distortion) because the data
    /// did not ask for more.
    Prior,
    /// The local reconstruction's estimate (the lens: where the mesh's
    /// correspondences left it loose and it explained them better); the
    /// validation's model check judged it on the calibration's residuals.
    Reconstruction,
}

/// Where a result's focal length comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FocalSource {
    /// The caller's intrinsics (`fx`, `fy`, `cx`, `cy`), used as given.
    Known,
    /// Calibrated on the mesh, and checked by the validation against the
    /// reconstruction's independent camera.
    Calibration,
    /// The reconstruction's own estimate, adopted because the mesh left the
    /// focal length loose and both agreed within the calibration's gap. The
    /// validation's two cameras then share it, so it was not checked
    /// independently: on RGB-D fountain frames it is 0.8 % off in the
    /// median and up to 5–7 %.
    Reconstruction,
}

/// The geometric check of the paper (range maps from the calibrated and the
/// SfM camera compared): accept iff `e_xor` and `e_ssd` are below their thresholds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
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

impl Timings {
    /// The time of `stage`.
    pub fn of(&self, stage: Stage) -> u64 {
        match stage {
            Stage::Retrieval => self.retrieval,
            Stage::Reconstruction => self.reconstruction,
            Stage::Calibration => self.calibration,
            Stage::Validation => self.validation,
        }
    }
}

/// WGS84 position of a GeoPose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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

impl LocalizationResult {
    /// A rejection at `code`'s stage, with everything else empty.
    pub fn rejected(location: Option<String>, code: RejectionCode, reason: impl Into<String>) -> Self {
        Self {
            status: Status::Rejected,
            location,
            stage: Some(code.stage()),
            reason: Some(reason.into()),
            code: Some(code),
            units: None,
            frame: None,
            camera: None,
            validation: None,
            quality: None,
            timings_ms: Timings::default(),
            geopose: None,
        }
    }

    /// Whether the camera was verified.
    pub fn is_accepted(&self) -> bool {
        self.status == Status::Accepted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serialises_in_the_documented_shape() {
        let r = LocalizationResult {
            status: Status::Accepted,
            location: Some("sceaux".into()),
            stage: None,
            reason: None,
            code: None,
            units: Some(Units::Sfm),
            frame: Some(Frame::Local),
            camera: Some(CameraResult {
                width: 2832,
                height: 2128,
                focal_px: 2985.3,
                principal_point: [1416.0, 1064.0],
                cam_from_world: PoseJson {
                    rotation_wxyz: [1.0, 0.0, 0.0, 0.0],
                    translation: [0.57, 0.30, 8.22],
                },
                position: [1.2, -3.4, 7.9],
                focal_source: Some(FocalSource::Calibration),
                intrinsics: None,
            }),
            validation: Some(ValidationResult {
                e_xor: 0.03,
                e_ssd: 0.004,
                passed: true,
            }),
            quality: None,
            timings_ms: Timings {
                retrieval: 3,
                reconstruction: 180,
                calibration: 40,
                validation: 6,
                total: 260,
            },
            geopose: None,
        };
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["status"], "accepted");
        assert!(v["stage"].is_null() && v["reason"].is_null());
        assert_eq!(v["camera"]["cam_from_world"]["translation"][2], 8.22);
        assert_eq!(v["timings_ms"]["total"], 260);
        assert!(v.get("geopose").is_none());
        assert_eq!(v["camera"]["focal_source"], "calibration");
        assert_eq!(v["units"], "sfm");
        assert_eq!(v["frame"], "local");
        let back: LocalizationResult = serde_json::from_value(v.clone()).unwrap();
        assert_eq!(back, r);
        // A result stored before `focal_source` existed still reads.
        let mut old = v;
        old["camera"].as_object_mut().unwrap().remove("focal_source");
        let back: LocalizationResult = serde_json::from_value(old).unwrap();
        assert_eq!(back.camera.unwrap().focal_source, None);

        // A result stored before codes, units and frames still reads.
        let mut old = serde_json::to_value(&r).unwrap();
        for key in ["code", "units", "frame"] {
            old.as_object_mut().unwrap().remove(key);
        }
        let back: LocalizationResult = serde_json::from_value(old).unwrap();
        assert_eq!((back.code, back.units, back.frame), (None, None, None));

        let rej = LocalizationResult::rejected(None, RejectionCode::RangeMapsDisagree, "E_XOR 0.4 > 0.15");
        let v = serde_json::to_value(&rej).unwrap();
        assert_eq!(v["status"], "rejected");
        assert_eq!(v["stage"], "validation");
        assert_eq!(v["code"], "range-maps-disagree");
        assert!(v["camera"].is_null());
    }

    #[test]
    fn every_rejection_code_serialises_as_its_documented_name_and_belongs_to_one_stage() {
        for code in RejectionCode::ALL {
            let v = serde_json::to_value(code).unwrap();
            assert_eq!(v, code.as_str(), "{code:?}");
            let back: RejectionCode = serde_json::from_value(v).unwrap();
            assert_eq!(back, code);
            assert!(Stage::ALL.contains(&code.stage()));
        }
        // The list is complete: every stage has at least one code.
        for stage in Stage::ALL {
            assert!(RejectionCode::ALL.iter().any(|c| c.stage() == stage), "{stage:?}");
        }
    }
}
