//! What can stop the engine drawing a frame, and what it warns about.

use std::fmt;

use crate::deck::Span;

/// Why a frame could not be drawn. Each names the frame's `draw` card.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HiddenError {
    /// A point of an outline is at or behind the observer's plane z = 0, so
    /// the perspective division would give infinite or mirrored points.
    #[error(
        "{card}: frame {frame}: the outline of ellipsoid `{ellipsoid}` reaches z = {z}, \
         at or behind the observer (every outline point needs z > 0; shift the figure \
         further away)"
    )]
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
    /// negative or non-finite semi-axis or rotation).
    #[error(
        "{card}: frame {frame}: ellipsoid `{ellipsoid}` has no elliptical outline \
         (expected finite, positive semi-axes and a finite rotation)"
    )]
    Degenerate {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The ellipsoid's name.
        ellipsoid: String,
    },
    /// The eye (d_x, d_y, 0) is inside an ellipsoid or on its surface:
    /// the ellipsoid has no outline seen from there.
    #[error(
        "{card}: frame {frame}: the eye ({eye}) is inside or on ellipsoid `{ellipsoid}` \
         (move the view or the figure so the eye is outside every ellipsoid)"
    )]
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
    #[error(
        "{card}: frame {frame}: ellipsoid `{ellipsoid}` spans depths {z_min} to {z_max}, \
         not wholly in front of the observer (every part needs z > 0; shift the figure \
         further away)"
    )]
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
    #[error("{card}: frame {frame}: the view ({view}) is not finite")]
    BadView {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The view as given.
        view: String,
    },
    /// The sampling option cannot be used.
    #[error(
        "{card}: frame {frame}: unusable sampling: {sampling} (expected 3 to 100000 points \
         per outline, or a positive finite chord tolerance)"
    )]
    BadSampling {
        /// The frame's `draw` card.
        card: Span,
        /// The frame number.
        frame: usize,
        /// The sampling as given.
        sampling: String,
    },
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
