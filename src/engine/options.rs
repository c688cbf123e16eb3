//! Checks of the engine's options, COLMAP style: every options struct has a
//! `check(&self) -> Result<(), OptionsError>` that refuses a value its code
//! cannot work with (a NaN, a negative threshold, a ratio out of its range,
//! a count below the minimal sample, a maximum below its minimum), naming
//! the field. The callers check at start ([`PipelineOptions::check`] in
//! `gail serve`, `gail localize`, `gail eval`), so a bad configuration is
//! refused there instead of producing NaNs or panics deep inside a run.
//!
//! A parent's check prefixes its children's field names ([`nested`]), so the
//! error names the full dotted path from the struct checked:
//! `` `validation.thresholds.max_e_xor` must be in [0, 1], is 1.5 ``.
//!
//! Every test refuses NaN, as the rest of the crate does
//! ([`crate::engine::cmp`]).
//!
//! [`PipelineOptions::check`]: crate::engine::pipeline::PipelineOptions::check

/// An option its code cannot work with: the dotted path of the field and
/// what is wrong with its value.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{field}` {problem}")]
pub struct OptionsError {
    /// The field's path from the struct checked, e.g.
    /// `validation.thresholds.max_e_xor`.
    pub field: String,
    /// What the value must be, and what it is: `must be in [0, 1], is 1.5`.
    pub problem: String,
}

impl OptionsError {
    /// `field` (a name or a dotted path) with `problem`.
    pub fn new(field: &str, problem: impl Into<String>) -> Self {
        Self {
            field: field.to_owned(),
            problem: problem.into(),
        }
    }

    /// The same error with its field seen from the struct that holds this
    /// one as `parent`: `thresholds.max_e_xor` becomes
    /// `validation.thresholds.max_e_xor`.
    pub fn within(mut self, parent: &str) -> Self {
        self.field = format!("{parent}.{}", self.field);
        self
    }
}

/// What every check returns.
pub type Checked = Result<(), OptionsError>;

/// A child's check seen from its parent, which holds it as `parent`.
pub fn nested(parent: &str, child: Checked) -> Checked {
    child.map_err(|e| e.within(parent))
}

fn refuse(field: &str, rule: &str, value: impl std::fmt::Display) -> Checked {
    Err(OptionsError::new(field, format!("must be {rule}, is {value}")))
}

/// A finite number (not NaN, not ±∞).
pub fn finite(field: &str, v: f64) -> Checked {
    if v.is_finite() {
        Ok(())
    } else {
        refuse(field, "finite", v)
    }
}

/// A finite number above zero.
pub fn positive(field: &str, v: f64) -> Checked {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        refuse(field, "finite and positive", v)
    }
}

/// A finite number, zero or more.
pub fn non_negative(field: &str, v: f64) -> Checked {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        refuse(field, "finite and at least 0", v)
    }
}

/// A number above zero, or +∞ (no bound).
pub fn positive_or_infinite(field: &str, v: f64) -> Checked {
    if v > 0.0 {
        Ok(())
    } else {
        refuse(field, "positive (or infinite: no bound)", v)
    }
}

/// A number in the closed interval `[lo, hi]`.
pub fn in_closed(field: &str, v: f64, lo: f64, hi: f64) -> Checked {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        refuse(field, &format!("in [{lo}, {hi}]"), v)
    }
}

/// A number in the half-open interval `(lo, hi]`.
pub fn in_open_closed(field: &str, v: f64, lo: f64, hi: f64) -> Checked {
    if v > lo && v <= hi {
        Ok(())
    } else {
        refuse(field, &format!("in ({lo}, {hi}]"), v)
    }
}

/// A probability or a share that must not be zero: in `(0, 1]`.
pub fn probability(field: &str, v: f64) -> Checked {
    in_open_closed(field, v, 0.0, 1.0)
}

/// A share of something, zero allowed: in `[0, 1]`.
pub fn share(field: &str, v: f64) -> Checked {
    in_closed(field, v, 0.0, 1.0)
}

/// A relative gain threshold (`1 − new/old` of an RMS, say): finite and at
/// most 1, the most a gain can be; a negative one keeps any model.
pub fn gain(field: &str, v: f64) -> Checked {
    if v.is_finite() && v <= 1.0 {
        Ok(())
    } else {
        refuse(field, "finite and at most 1", v)
    }
}

/// A finite number at least `min` (a factor at least 1, say).
pub fn at_least(field: &str, v: f64, min: f64) -> Checked {
    if v.is_finite() && v >= min {
        Ok(())
    } else {
        refuse(field, &format!("finite and at least {min}"), v)
    }
}

/// A count at least `min` (a minimal sample size, say).
pub fn count_at_least(field: &str, n: usize, min: usize) -> Checked {
    if n >= min {
        Ok(())
    } else {
        refuse(field, &format!("at least {min}"), n)
    }
}

/// A count in `lo..=hi` (a tree's branching, say).
pub fn count_in(field: &str, n: usize, lo: usize, hi: usize) -> Checked {
    if (lo..=hi).contains(&n) {
        Ok(())
    } else {
        refuse(field, &format!("in {lo}..={hi}"), n)
    }
}

/// A pair that must be ordered: `lo` (named `lo_field`) at most `hi`
/// (reported on `hi_field`, the one a caller most often sets).
pub fn ordered(lo_field: &str, lo: f64, hi_field: &str, hi: f64) -> Checked {
    if lo <= hi {
        Ok(())
    } else {
        Err(OptionsError::new(
            hi_field,
            format!("must be at least `{lo_field}` ({lo}), is {hi}"),
        ))
    }
}

/// [`ordered`] for counts.
pub fn ordered_counts(lo_field: &str, lo: usize, hi_field: &str, hi: usize) -> Checked {
    ordered(lo_field, lo as f64, hi_field, hi as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_full_path_and_the_rule() {
        let e = nested("validation", nested("thresholds", share("max_e_xor", 1.5))).unwrap_err();
        assert_eq!(e.field, "validation.thresholds.max_e_xor");
        assert_eq!(
            e.to_string(),
            "`validation.thresholds.max_e_xor` must be in [0, 1], is 1.5"
        );
    }

    #[test]
    fn every_rule_refuses_nan() {
        let n = f64::NAN;
        for r in [
            finite("x", n),
            positive("x", n),
            non_negative("x", n),
            positive_or_infinite("x", n),
            in_closed("x", n, 0.0, 1.0),
            in_open_closed("x", n, 0.0, 1.0),
            probability("x", n),
            share("x", n),
            gain("x", n),
            at_least("x", n, 1.0),
            ordered("lo", n, "hi", 1.0),
            ordered("lo", 0.0, "hi", n),
        ] {
            assert!(r.is_err(), "{r:?}");
        }
    }

    #[test]
    fn rules_keep_their_bounds() {
        assert!(positive("x", 0.0).is_err() && positive("x", f64::INFINITY).is_err());
        assert!(positive("x", 1e-300).is_ok() && non_negative("x", 0.0).is_ok());
        assert!(positive_or_infinite("x", f64::INFINITY).is_ok() && positive_or_infinite("x", 0.0).is_err());
        assert!(probability("x", 1.0).is_ok() && probability("x", 0.0).is_err());
        assert!(share("x", 0.0).is_ok() && share("x", 1.0).is_ok() && share("x", -0.1).is_err());
        assert!(gain("x", -5.0).is_ok() && gain("x", 1.01).is_err());
        assert!(count_at_least("n", 0, 1).is_err() && count_at_least("n", 1, 1).is_ok());
        assert!(count_in("n", 1, 2, 255).is_err() && count_in("n", 255, 2, 255).is_ok());
        assert_eq!(
            ordered_counts("min", 5, "max", 4).unwrap_err().to_string(),
            "`max` must be at least `min` (5), is 4"
        );
    }

    /// Every options struct's own defaults pass (the pipeline's test checks
    /// the ones it holds as it holds them), and those outside the pipeline
    /// refuse a bad value by name, NaN too.
    #[test]
    fn defaults_pass_and_the_others_refuse_by_name() {
        use crate::engine::calibrate::joint::JointOptions;
        use crate::engine::calibrate::{CalibrationOptions, ImprovedOptions, PaperOptions, PointOptions};
        use crate::engine::estimators::AbsolutePoseOptions;
        use crate::engine::estimators::relative_pose::RelativePoseOptions;
        use crate::engine::estimators::similarity::SimilarityRansacOptions;
        use crate::engine::features::{GuidedOptions, MatchOptions, SiftOptions};
        use crate::engine::mesh::raycast::RayCasterOptions;
        use crate::engine::mesh::{DepthKind, DepthMapOptions};
        use crate::engine::optim::bundle::BundleOptions;
        use crate::engine::optim::relative_pose::RelativePoseRefineOptions;
        use crate::engine::optim::{AbsolutePoseRefineOptions, LmOptions, RobustLoss};
        use crate::engine::ransac::RansacOptions;
        use crate::engine::render::OverlayOptions;
        use crate::engine::retrieval::inverted_file::InvertedFileOptions;
        use crate::engine::retrieval::rerank::RatioTestOptions;
        use crate::engine::retrieval::{MatchRerankOptions, SelectionOptions, VocabularyOptions};
        use crate::engine::sfm::{SfmOptions, VerifyOptions};
        use crate::engine::solvers::triangulation::TriangulationOptions;
        use crate::engine::support::SupportOptions;
        use crate::engine::validate::{
            RadialBiasOptions, RingSignificance, ValidateOptions, ValidationOptions,
        };

        for r in [
            SiftOptions::default().check(),
            MatchOptions::default().check(),
            GuidedOptions::default().check(),
            MatchRerankOptions::default().check(),
            RatioTestOptions::default().check(),
            SelectionOptions::default().check(),
            VocabularyOptions::default().check(),
            InvertedFileOptions::default().check(),
            SupportOptions::default().check(),
            RansacOptions::default().check(),
            LmOptions::default().check(),
            RelativePoseRefineOptions::default().check(),
            AbsolutePoseRefineOptions::default().check(),
            BundleOptions::default().check(),
            RelativePoseOptions::default().check(),
            AbsolutePoseOptions::default().check(),
            SimilarityRansacOptions::default().check(),
            TriangulationOptions::default().check(),
            VerifyOptions::default().check(),
            SfmOptions::default().check(),
            CalibrationOptions::default().check(),
            PaperOptions::default().check(),
            ImprovedOptions::default().check(),
            PointOptions::default().check(),
            JointOptions::default().check(),
            ValidateOptions::default().check(),
            ValidationOptions::default().check(),
            RadialBiasOptions::default().check(),
            RingSignificance::default().check(),
            OverlayOptions::default().check(),
            DepthMapOptions::new(64, 48, DepthKind::Range).check(),
            RayCasterOptions::default().check(),
            crate::engine::synth::SynthOptions::default().check(),
            crate::engine::synth::SynthOptions::tiny().check(),
            crate::engine::sfm::synthetic::SyntheticSfmOptions::default().check(),
        ] {
            r.unwrap();
        }

        let field = |r: Checked| r.unwrap_err().field;
        let guided = GuidedOptions {
            max_sampson_px: f64::NAN,
            ..Default::default()
        };
        assert_eq!(field(guided.check()), "max_sampson_px");
        let ratio = RatioTestOptions {
            block: 0,
            ..Default::default()
        };
        assert_eq!(field(ratio.check()), "block");
        let vocabulary = VocabularyOptions {
            branching: 1,
            ..Default::default()
        };
        assert_eq!(field(vocabulary.check()), "branching");
        let inverted = InvertedFileOptions {
            renormalize_after: f64::NAN,
        };
        assert_eq!(field(inverted.check()), "renormalize_after");
        let mut support = SupportOptions::default();
        support.vocabulary.depth = 13;
        assert_eq!(field(support.check()), "vocabulary.depth");
        support = SupportOptions::default();
        support.sift.sigma = f32::NAN;
        assert_eq!(field(support.check()), "sift.sigma");
        let lm = LmOptions {
            step_tolerance: -1.0,
            ..Default::default()
        };
        assert_eq!(field(lm.check()), "step_tolerance");
        // Alone, the relative pose refinement divides by its loss scale; in
        // `RelativePoseOptions` a zero scale is the RANSAC threshold.
        let refine = RelativePoseRefineOptions {
            loss: RobustLoss::Cauchy { scale: 0.0 },
            ..Default::default()
        };
        assert_eq!(field(refine.check()), "loss.scale");
        let bundle = BundleOptions {
            initial_damping: f64::NAN,
            ..Default::default()
        };
        assert_eq!(field(bundle.check()), "initial_damping");
        let overlay = OverlayOptions {
            opacity: 1.5,
            ..Default::default()
        };
        assert_eq!(field(overlay.check()), "opacity");
        let mut synth = crate::engine::synth::SynthOptions::default();
        synth.views.focal = (1.5, 0.7);
        assert_eq!(field(synth.check()), "views.focal.1");
        synth = crate::engine::synth::SynthOptions::default();
        synth.render.noise = f64::NAN;
        assert_eq!(field(synth.check()), "render.noise");
        synth = crate::engine::synth::SynthOptions::default();
        synth.site.floors = (0, 6);
        assert_eq!(field(synth.check()), "site.floors.0");
        synth = crate::engine::synth::SynthOptions::default();
        synth.real_queries.crop_share = 0.0;
        assert_eq!(field(synth.check()), "real_queries.crop_share");
        let sfm = crate::engine::sfm::synthetic::SyntheticSfmOptions {
            outlier_ratio: 1.5,
            ..Default::default()
        };
        assert_eq!(field(sfm.check()), "outlier_ratio");
        let depth = DepthMapOptions::new(0, 48, DepthKind::Range);
        assert_eq!(field(depth.check()), "width");
        let depth = DepthMapOptions {
            max_range: f64::NAN,
            ..DepthMapOptions::new(64, 48, DepthKind::Range)
        };
        assert_eq!(field(depth.check()), "max_range");
    }
}
