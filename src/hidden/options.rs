//! How the engine is asked to work: method, sampling and pretest.

use std::fmt;
use std::str::FromStr;

use crate::script::Frame;

use super::HiddenError;

/// Whether one frame's outlines are drawn on the calling thread or shared
/// out over rayon's threads (the same drawing, counts and order either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parallelism {
    /// Every outline on the calling thread (frames are then drawn in
    /// parallel instead, as [`crate::render::render_frames`] does).
    #[default]
    Serial,
    /// The outlines shared out over rayon's threads: for one large frame.
    Rayon,
}

/// Which hidden-line method to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The exact method (written `exact`, the default): true perspective
    /// outlines through the projective map about the eye, visibility along
    /// the eye rays, and visibility changes found on the analytic outline
    /// (independent of the number of points).
    #[default]
    Exact,
    /// The report's method: sampled outlines, each point tested along a
    /// z-parallel line against the other ellipsoids (written `1974`).
    Report1974,
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Report1974 => f.write_str("1974"),
            Method::Exact => f.write_str("exact"),
        }
    }
}

/// A method name that is not known.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown hidden-line method `{0}` (expected `exact` or `1974`)")]
pub struct UnknownMethod(pub String);

impl FromStr for Method {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "1974" => Ok(Method::Report1974),
            "exact" => Ok(Method::Exact),
            other => Err(UnknownMethod(other.to_string())),
        }
    }
}

/// How many points go round each outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// The same number of points p on every outline (3 to [`MAX_POINTS`]).
    Points(usize),
    /// A maximum chord error in picture-plane units: each outline gets
    /// `p = ⌈π / arccos(1 − ε/β)⌉` points, β its projected semi-major axis,
    /// clamped to [`MIN_POINTS`]..=[`MAX_POINTS`].
    Tolerance(f64),
}

/// The fewest points a tolerance gives an outline.
pub const MIN_POINTS: usize = 8;
/// The most points a tolerance gives an outline.
pub const MAX_POINTS: usize = 100_000;

impl Sampling {
    /// [`Sampling::points_for`] for an outline of `frame`, with the
    /// frame's error when the setting is unusable.
    #[inline]
    pub fn points_in(&self, frame: &Frame, beta: f64) -> Result<usize, HiddenError> {
        self.points_for(beta)
            .ok_or_else(|| HiddenError::BadSampling {
                card: frame.card.clone(),
                frame: frame.index,
                sampling: self.to_string(),
            })
    }

    /// The number of points for an outline whose projected semi-major axis
    /// is `beta` (picture-plane units). `None` for an unusable setting
    /// (fewer than 3 or more than [`MAX_POINTS`] points, or a tolerance that
    /// is not a positive number).
    #[inline]
    pub fn points_for(&self, beta: f64) -> Option<usize> {
        match *self {
            Sampling::Points(p) => (3..=MAX_POINTS).contains(&p).then_some(p),
            Sampling::Tolerance(eps) => {
                if !(eps > 0.0 && eps.is_finite()) {
                    return None;
                }
                if !(beta.is_finite() && beta > 0.0) {
                    return Some(MIN_POINTS);
                }
                let ratio = eps / beta;
                if ratio >= 1.0 {
                    // arccos(1 − ε/β) ≥ π/2: even a square is within tolerance.
                    return Some(MIN_POINTS);
                }
                let p = (std::f64::consts::PI / (1.0 - ratio).acos()).ceil();
                Some(if p.is_finite() {
                    (p as usize).clamp(MIN_POINTS, MAX_POINTS)
                } else {
                    MAX_POINTS
                })
            }
        }
    }
}

impl fmt::Display for Sampling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sampling::Points(p) => write!(f, "{p} points per outline"),
            Sampling::Tolerance(eps) => write!(f, "chord tolerance {eps}"),
        }
    }
}

/// Everything the engine is told.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineOptions {
    /// The method.
    pub method: Method,
    /// Points per outline.
    pub sampling: Sampling,
    /// Run the report's bounding-circle pretest (`false`: test every point
    /// against every other ellipsoid, the report's brute force).
    pub pretest: bool,
    /// Draw the creases where ellipsoids interpenetrate (exact method
    /// only; the 1974 method never draws them).
    pub creases: bool,
}

impl Default for EngineOptions {
    fn default() -> Self {
        Self {
            method: Method::default(),
            sampling: Sampling::Points(64),
            pretest: true,
            creases: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_round_trips() {
        assert_eq!("1974".parse::<Method>(), Ok(Method::Report1974));
        assert_eq!(Method::Report1974.to_string(), "1974");
        assert_eq!("exact".parse::<Method>(), Ok(Method::Exact));
        assert_eq!(Method::Exact.to_string(), "exact");
        assert_eq!(Method::default(), Method::Exact);
        assert!("1975".parse::<Method>().is_err());
    }

    #[test]
    fn tolerance_matches_the_reference_examples() {
        // β = 100, ε = 0.01 → ≈ 222; β = 20, ε = 0.01 → ≈ 100 (reference §3c).
        let p = Sampling::Tolerance(0.01).points_for(100.0).unwrap();
        assert!((221..=223).contains(&p), "{p}");
        let p = Sampling::Tolerance(0.01).points_for(20.0).unwrap();
        assert!((99..=101).contains(&p), "{p}");
        // The chord error β(1 − cos(π/p)) is then within ε, and p − 1 is not.
        let beta: f64 = 37.0;
        let p = Sampling::Tolerance(0.02).points_for(beta).unwrap();
        let err = |p: usize| beta * (1.0 - (std::f64::consts::PI / p as f64).cos());
        assert!(err(p) <= 0.02 && err(p - 1) > 0.02);
    }

    #[test]
    fn tolerance_is_clamped_and_checked() {
        assert_eq!(Sampling::Tolerance(5.0).points_for(1.0), Some(MIN_POINTS));
        assert_eq!(
            Sampling::Tolerance(1e-300).points_for(1e6),
            Some(MAX_POINTS)
        );
        assert_eq!(Sampling::Tolerance(0.0).points_for(1.0), None);
        assert_eq!(Sampling::Tolerance(f64::NAN).points_for(1.0), None);
        assert_eq!(Sampling::Points(2).points_for(1.0), None);
        assert_eq!(Sampling::Points(5).points_for(1.0), Some(5));
        assert_eq!(Sampling::Points(MAX_POINTS + 1).points_for(1.0), None);
        assert_eq!(Sampling::Points(7).to_string(), "7 points per outline");
    }
}
