//! What can stop the engine drawing a frame, and what it warns about.

use std::fmt;

use crate::deck::Span;

/// Why a frame could not be drawn. Each names the frame's `draw` card;
/// [`HiddenError::message`] says what is wrong and [`HiddenError::help`]
/// what to do about it.
#[derive(Debug, Clone, PartialEq)]
pub enum HiddenError {
    /// A point of an outline is at or behind the observer's plane z = 0, so
    /// the perspective division would give infinite or mirrored points.
    BehindObserver {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The ellipsoid's name.
        ellipsoid: String,
        /// The offending depth.
        z: f64,
    },
    /// An ellipsoid whose matrix gives no real elliptical profile (a zero,
    /// negative or non-finite semi-axis or rotation, or numbers so large
    /// that the arithmetic overflows).
    Degenerate {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The ellipsoid's name.
        ellipsoid: String,
        /// What is wrong with it, in words ([`degenerate_why`]).
        why: String,
    },
    /// The eye (d_x, d_y, 0) is inside an ellipsoid or on its surface:
    /// the ellipsoid has no outline seen from there.
    EyeInside {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The ellipsoid's name.
        ellipsoid: String,
        /// The eye as a readable point.
        eye: String,
    },
    /// An ellipsoid does not lie wholly in front of the eye (z > 0): it
    /// crosses or touches the eye's plane z = 0, or lies behind it, so its
    /// perspective image is not an ellipse.
    NotInFront {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The ellipsoid's name.
        ellipsoid: String,
        /// Its nearest depth.
        z_min: f64,
        /// Its farthest depth.
        z_max: f64,
    },
    /// The view (d_x, d_y, d_z) is not finite.
    BadView {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The view as given.
        view: String,
    },
    /// The sampling option cannot be used.
    BadSampling {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The sampling as given.
        sampling: String,
    },
}

impl HiddenError {
    /// The frame's `draw` card.
    pub fn card(&self) -> &Span {
        match self {
            HiddenError::BehindObserver { card, .. }
            | HiddenError::Degenerate { card, .. }
            | HiddenError::EyeInside { card, .. }
            | HiddenError::NotInFront { card, .. }
            | HiddenError::BadView { card, .. }
            | HiddenError::BadSampling { card, .. } => card,
        }
    }

    /// The frame number.
    pub fn frame(&self) -> usize {
        match self {
            HiddenError::BehindObserver { frame, .. }
            | HiddenError::Degenerate { frame, .. }
            | HiddenError::EyeInside { frame, .. }
            | HiddenError::NotInFront { frame, .. }
            | HiddenError::BadView { frame, .. }
            | HiddenError::BadSampling { frame, .. } => *frame,
        }
    }

    /// What is wrong, without the place.
    pub fn message(&self) -> String {
        match self {
            HiddenError::BehindObserver { ellipsoid, z, .. } => format!(
                "the outline of ellipsoid `{ellipsoid}` reaches z = {z}, at or behind the \
                 observer (every outline point needs z > 0)"
            ),
            HiddenError::Degenerate { ellipsoid, why, .. } => {
                format!("ellipsoid `{ellipsoid}` has no elliptical outline: {why}")
            }
            HiddenError::EyeInside { ellipsoid, eye, .. } => {
                format!("the eye ({eye}) is inside or on ellipsoid `{ellipsoid}`")
            }
            HiddenError::NotInFront {
                ellipsoid,
                z_min,
                z_max,
                ..
            } => format!(
                "ellipsoid `{ellipsoid}` spans depths {z_min} to {z_max}, not wholly in front \
                 of the observer (every part needs z > 0)"
            ),
            HiddenError::BadView { view, .. } => format!("the view ({view}) is not finite"),
            HiddenError::BadSampling { sampling, .. } => format!(
                "unusable sampling: {sampling} (expected 3 to {} points per outline, or a \
                 positive finite chord tolerance)",
                super::MAX_POINTS
            ),
        }
    }

    /// What to do about it.
    pub fn help(&self) -> &'static str {
        match self {
            HiddenError::BehindObserver { .. } | HiddenError::NotInFront { .. } => {
                "shift the figure further away (to larger z), or move the `view` so the figure \
                 lies in front of the eye"
            }
            HiddenError::Degenerate { why, .. } if why.contains("overflow") => {
                "keep positions and sizes within about ±1e150 of the origin (a `shift` or \
                 `grow` may have pushed them out)"
            }
            HiddenError::Degenerate { .. } => {
                "give the ellipsoid finite, positive semi-axes (a `grow` factor near 0 or a huge \
                 one can make them unusable)"
            }
            HiddenError::EyeInside { .. } => {
                "move the view or the figure so the eye is outside every ellipsoid"
            }
            HiddenError::BadView { .. } => "give the `view` card finite numbers",
            HiddenError::BadSampling { .. } => {
                "use --points 3 to 100000 or a positive --tolerance in mm"
            }
        }
    }
}

impl fmt::Display for HiddenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: frame {}: {}",
            self.card(),
            self.frame(),
            self.message()
        )
    }
}

impl std::error::Error for HiddenError {}

/// Why an ellipsoid has no elliptical outline, in words: a bad semi-axis or
/// rotation, or numbers so large that squaring them overflows.
pub(crate) fn degenerate_why(
    centre: glam::DVec3,
    axes: glam::DVec3,
    rotation: glam::DMat3,
) -> String {
    /// Beyond this, a square overflows f64.
    const HUGE: f64 = 1e150;
    let n = |x: f64| {
        if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) {
            format!("{x:e}")
        } else {
            format!("{x}")
        }
    };
    let v = |p: glam::DVec3| format!("({}, {}, {})", n(p.x), n(p.y), n(p.z));
    if !axes.is_finite() || axes.min_element() <= 0.0 {
        format!(
            "its semi-axes are {} (expected finite and positive)",
            v(axes)
        )
    } else if !rotation.is_finite() {
        "its rotation is not finite".to_string()
    } else if !centre.is_finite() {
        format!("its centre is {} (not finite)", v(centre))
    } else if centre.abs().max_element() > HUGE {
        format!(
            "its centre {} is too far out for the arithmetic (squaring it overflows)",
            v(centre)
        )
    } else if axes.max_element() > HUGE {
        format!(
            "its semi-axes {} are too large for the arithmetic (their squares overflow)",
            v(axes)
        )
    } else if axes.min_element() < 1.0 / HUGE {
        format!(
            "its semi-axes {} are too small for the arithmetic (their inverse squares overflow)",
            v(axes)
        )
    } else {
        format!(
            "its numbers overflow the arithmetic (centre {}, semi-axes {})",
            v(centre),
            v(axes)
        )
    }
}

/// Something worth telling the user about a frame that was still drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// The frame breaks the report's error bound `z_m ≫ p·x_a/(π·u_a)`
    /// (taken as `z_m ≥ factor·p·x_a/(π·u_a)`): the orthographic visibility
    /// test may misplace hidden-line ends by more than the polygon error.
    ProjectionBound {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// Mean depth of the ellipsoid centres.
        z_m: f64,
        /// The report's right-hand side `p·x_a/(π·u_a)`.
        bound: f64,
        /// The factor taken for "≫".
        factor: f64,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::ProjectionBound {
                card,
                frame,
                z_m,
                bound,
                factor,
            } => write!(
                f,
                "{card}: frame {frame}: the figure is near the observer for the 1974 \
                 hidden-line test (mean depth {z_m:.4}, the report asks for ≫ {bound:.4}; \
                 taken as {factor}× that): hidden-line ends may be misplaced"
            ),
        }
    }
}
