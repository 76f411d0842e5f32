//! The JSON frame dump, for tools and tests:
//!
//! ```text
//! {"frames":[{"index":1,"card":"FILE:LINE","eye":[dx,dy,0],"focal":dz,
//!   "ellipsoids":[{"name":"…","centre":[x,y,z],"axes":[v1,v2,v3],
//!                  "rotation":[[r11,r12,r13],[r21,r22,r23],[r31,r32,r33]],
//!                  "colour":"#rrggbb"}],
//!   "polylines":[[[px,py],…],…],"creases":[[[px,py],…],…]}]}
//! ```
//!
//! `rotation` is the report's R (a point x is on the surface when
//! `(x−u)ᵀRᵀVR(x−u) = 1`), row by row. The polylines are the visible runs on
//! the picture plane, p = ((x−d_x)·d_z/z, (y−d_y)·d_z/z), before any page
//! mapping; a closed run repeats its first point at the end. `colour` is the
//! ellipsoid's line colour in that frame (`#000000` unless a `colour` card
//! gave it another). The creases (visible runs of the curves where two
//! ellipsoids meet) are listed apart, in the same coordinates; `polylines`
//! holds the outlines.

use serde::Serialize;

use crate::hidden::Drawing;
use crate::script::Frame;

#[derive(Serialize)]
struct Dump<'a> {
    frames: Vec<FrameDump<'a>>,
}

#[derive(Serialize)]
struct FrameDump<'a> {
    index: usize,
    card: String,
    eye: [f64; 3],
    focal: f64,
    ellipsoids: Vec<EllipsoidDump<'a>>,
    polylines: Vec<Vec<[f64; 2]>>,
    creases: Vec<Vec<[f64; 2]>>,
}

#[derive(Serialize)]
struct EllipsoidDump<'a> {
    name: &'a str,
    centre: [f64; 3],
    axes: [f64; 3],
    rotation: [[f64; 3]; 3],
    colour: String,
}

/// The dump of `frames`, each with its drawing, as JSON text (one line, then a newline).
pub fn frames_to_string<'a>(frames: impl IntoIterator<Item = (&'a Frame, &'a Drawing)>) -> String {
    let dump = Dump {
        frames: frames
            .into_iter()
            .map(|(frame, drawing)| FrameDump {
                index: frame.index,
                card: frame.card.file_line(),
                eye: [frame.view.x, frame.view.y, 0.0],
                focal: frame.view.z,
                ellipsoids: frame
                    .ellipsoids
                    .iter()
                    .enumerate()
                    .map(|(i, e)| {
                        let r = e.rotation;
                        EllipsoidDump {
                            name: &e.name,
                            centre: e.centre.to_array(),
                            axes: e.axes.to_array(),
                            // glam stores columns; the dump is row by row.
                            rotation: [
                                r.row(0).to_array(),
                                r.row(1).to_array(),
                                r.row(2).to_array(),
                            ],
                            colour: frame.colour(i).to_string(),
                        }
                    })
                    .collect(),
                polylines: lines(drawing, false),
                creases: lines(drawing, true),
            })
            .collect(),
    };
    // Serialising plain numbers and strings cannot fail; non-finite numbers
    // become `null`, which the engine never produces.
    let mut s = serde_json::to_string(&dump).unwrap_or_default();
    s.push('\n');
    s
}

/// The stroke points of the drawing's outline runs, or of its crease runs.
fn lines(drawing: &Drawing, creases: bool) -> Vec<Vec<[f64; 2]>> {
    drawing
        .runs
        .iter()
        .filter(|run| run.is_crease() == creases)
        .map(|run| run.line.stroke_points().map(|p| p.to_array()).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{DMat3, DVec2, DVec3};

    use super::*;
    use crate::deck::Span;
    use crate::figure::Ellipsoid;
    use crate::geom::Polyline;
    use crate::hidden::{Run, RunKind};

    #[test]
    fn dump_matches_the_schema() {
        let frame = Frame {
            index: 1,
            card: Span {
                file: Arc::from("walk.deck"),
                line: 12,
                col: 1,
            },
            view: DVec3::new(1.0, 2.0, 3.0),
            ellipsoids: vec![Ellipsoid {
                name: "head".into(),
                centre: DVec3::new(0.0, 1.0, 2.0),
                axes: DVec3::new(1.0, 2.0, 3.0),
                // Row-major [[0,1,0],[-1,0,0],[0,0,1]].
                rotation: DMat3::from_cols_array(&[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
            }],
            colours: vec![crate::colour::Rgb::new(200, 40, 40)],
        };
        let drawing = Drawing {
            runs: vec![
                Run {
                    ellipsoid: 0,
                    line: Polyline::closed(vec![DVec2::ZERO, DVec2::X, DVec2::Y]),
                    kind: RunKind::Outline,
                },
                Run {
                    ellipsoid: 0,
                    line: Polyline::open(vec![DVec2::Y, DVec2::ONE]),
                    kind: RunKind::Crease { with: 1 },
                },
            ],
        };
        let text = frames_to_string([(&frame, &drawing)]);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let expected = serde_json::json!({"frames":[{
            "index":1,"card":"walk.deck:12","eye":[1.0,2.0,0.0],"focal":3.0,
            "ellipsoids":[{"name":"head","centre":[0.0,1.0,2.0],"axes":[1.0,2.0,3.0],
                "rotation":[[0.0,1.0,0.0],[-1.0,0.0,0.0],[0.0,0.0,1.0]],
                "colour":"#c82828"}],
            "polylines":[[[0.0,0.0],[1.0,0.0],[0.0,1.0],[0.0,0.0]]],
            "creases":[[[0.0,1.0],[1.0,1.0]]]}]});
        assert_eq!(v, expected);
        // Keys come in the documented order.
        let idx = |k: &str| text.find(k).unwrap();
        assert!(idx("\"index\"") < idx("\"card\"") && idx("\"card\"") < idx("\"eye\""));
        assert!(
            idx("\"focal\"") < idx("\"ellipsoids\"")
                && idx("\"ellipsoids\"") < idx("\"polylines\"")
                && idx("\"polylines\"") < idx("\"creases\"")
        );
    }
}
