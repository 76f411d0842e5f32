//! Scene builders shared by the engine tests: frames, ellipsoids, spheres.

use std::sync::Arc;

use glam::{DMat3, DVec3};
use ovoid::deck::Span;
use ovoid::figure::Ellipsoid;
use ovoid::script::Frame;

/// Frame `index`, made by the `draw` card at `scene.deck:line:col`.
pub fn frame_at(
    index: usize,
    line: u32,
    col: u32,
    view: DVec3,
    ellipsoids: Vec<Ellipsoid>,
) -> Frame {
    Frame {
        index,
        card: Span {
            file: Arc::from("scene.deck"),
            line,
            col,
        },
        view,
        ellipsoids,
        colours: Vec::new(),
    }
}

/// An ellipsoid: centre, semi-axes, rotation.
pub fn ell(name: &str, centre: DVec3, axes: DVec3, rotation: DMat3) -> Ellipsoid {
    Ellipsoid {
        name: name.into(),
        centre,
        axes,
        rotation,
    }
}

/// A sphere of radius r at (x, y, z).
pub fn sphere(name: &str, x: f64, y: f64, z: f64, r: f64) -> Ellipsoid {
    ell(name, DVec3::new(x, y, z), DVec3::splat(r), DMat3::IDENTITY)
}
