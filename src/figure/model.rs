//! The posed figure and the report's actions on it.

use glam::{DMat3, DVec3};

use crate::colour::Rgb;
use crate::deck::{Axis, Deck};

use super::actions::{turn_point, world_rotation};
use super::ellipsoid::Ellipsoid;
use super::error::{ActionError, CardRef, FigureError};
use super::tree::JointTree;

/// A joint: where two ellipsoids meet.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The name from the deck.
    pub name: String,
    /// Its position in world coordinates.
    pub position: DVec3,
    /// The two ellipsoids it connects (0-based indices).
    pub ellipsoids: [usize; 2],
}

/// An articulated figure: posed ellipsoids connected into one tree by joints.
///
/// Every action checks its inputs and its results: a non-finite input or
/// result is an [`ActionError`] and never a NaN in a pose. After an action
/// fails, the pose is unspecified (the script runner stops there).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    ellipsoids: Vec<Ellipsoid>,
    joints: Vec<Joint>,
    tree: JointTree,
    /// Each ellipsoid's line colour, in definition order.
    colours: Vec<Rgb>,
}

fn non_finite(action: &'static str, detail: impl Into<String>) -> ActionError {
    ActionError::NonFinite {
        action,
        detail: detail.into(),
    }
}

impl Figure {
    /// Builds the figure from a deck's `ellipsoid` and `joint` cards: the first
    /// ellipsoid's centre at the origin, every other centre and every joint
    /// position deduced through the joints, every rotation the identity.
    ///
    /// Errors: semi-axes not finite and > 0, a joint naming a missing
    /// ellipsoid, a joint connecting an ellipsoid to itself, a loop of
    /// joints, an ellipsoid no joint reaches, or a placement that overflows.
    pub fn new(deck: &Deck) -> Result<Figure, FigureError> {
        for card in &deck.ellipsoids {
            let a = card.axes;
            if !(a.is_finite() && a.min_element() > 0.0) {
                return Err(FigureError::BadAxes {
                    ellipsoid: CardRef {
                        name: card.name.clone(),
                        span: card.span.clone(),
                    },
                    axes: a.to_array(),
                });
            }
        }
        let tree = JointTree::new(deck)?;
        let mut ellipsoids: Vec<Ellipsoid> = deck
            .ellipsoids
            .iter()
            .map(|card| Ellipsoid {
                name: card.name.clone(),
                centre: DVec3::ZERO,
                axes: card.axes,
                rotation: DMat3::IDENTITY,
            })
            .collect();
        let mut joints: Vec<Joint> = deck
            .joints
            .iter()
            .map(|card| Joint {
                name: card.name.clone(),
                position: DVec3::ZERO,
                ellipsoids: card.ellipsoids,
            })
            .collect();
        for &(e, via) in tree.breadth_first() {
            let Some(k) = via else { continue };
            let card = &deck.joints[k];
            // The end already placed (nearer the first ellipsoid), and e.
            let (placed, reached) = if card.ellipsoids[0] == e {
                (1, 0)
            } else {
                (0, 1)
            };
            let position = ellipsoids[card.ellipsoids[placed]].centre + card.offsets[placed];
            let centre = position - card.offsets[reached];
            if !(position.is_finite() && centre.is_finite()) {
                return Err(FigureError::NonFinite {
                    joint: CardRef {
                        name: card.name.clone(),
                        span: card.span.clone(),
                    },
                });
            }
            joints[k].position = position;
            ellipsoids[e].centre = centre;
        }
        Ok(Figure {
            colours: vec![Rgb::BLACK; ellipsoids.len()],
            ellipsoids,
            joints,
            tree,
        })
    }

    /// The posed ellipsoids, in definition order.
    pub fn ellipsoids(&self) -> &[Ellipsoid] {
        &self.ellipsoids
    }

    /// The joints, in definition order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Each ellipsoid's line colour, in definition order (black until a
    /// `colour` card).
    pub fn colours(&self) -> &[Rgb] {
        &self.colours
    }

    /// `colour ELLIPSOID R G B`: ellipsoid `ellipsoid` (0-based) is drawn in
    /// `colour` from now on. Nothing moves.
    pub fn colour(&mut self, ellipsoid: usize, colour: Rgb) -> Result<(), ActionError> {
        self.ellipsoid_at("colour", ellipsoid)?;
        self.colours[ellipsoid] = colour;
        Ok(())
    }

    /// The joint tree.
    pub fn tree(&self) -> &JointTree {
        &self.tree
    }

    /// `shift X Y Z`: adds `d` to every joint and every ellipsoid centre.
    pub fn shift(&mut self, d: DVec3) -> Result<(), ActionError> {
        self.shift_as("shift", d)
    }

    fn shift_as(&mut self, action: &'static str, d: DVec3) -> Result<(), ActionError> {
        if !d.is_finite() {
            return Err(non_finite(action, format!("shift by {d}")));
        }
        for e in &mut self.ellipsoids {
            e.centre += d;
        }
        for j in &mut self.joints {
            j.position += d;
        }
        self.check(action)
    }

    /// `rotate A AXIS X Y Z`: turns the whole figure (joints, centres and
    /// rotation matrices) by `angle` degrees, right-hand rule, about the line
    /// through `point` parallel to `axis`.
    pub fn rotate(&mut self, angle: f64, axis: Axis, point: DVec3) -> Result<(), ActionError> {
        let w = rotation_for("rotate", angle, axis)?;
        if !point.is_finite() {
            return Err(non_finite("rotate", format!("centre of rotation {point}")));
        }
        for e in &mut self.ellipsoids {
            e.turn(w, point);
        }
        for j in &mut self.joints {
            j.position = turn_point(j.position, w, point);
        }
        self.check("rotate")
    }

    /// `rotate A AXIS ELLIPSOID`: [`rotate`](Self::rotate) about the centre
    /// of ellipsoid `ellipsoid` (0-based).
    pub fn rotate_about_ellipsoid(
        &mut self,
        angle: f64,
        axis: Axis,
        ellipsoid: usize,
    ) -> Result<(), ActionError> {
        let e = self.ellipsoid_at("rotate", ellipsoid)?;
        let point = e.centre;
        self.rotate(angle, axis, point)
    }

    /// The height of the figure's lowest point (`None` without ellipsoids).
    pub fn lowest_y(&self) -> Option<f64> {
        self.ellipsoids
            .iter()
            .map(Ellipsoid::lowest_y)
            .min_by(f64::total_cmp)
    }

    /// `ground`: shifts the figure vertically so that its lowest point is on
    /// y = 0. A figure without ellipsoids stays where it is.
    pub fn ground(&mut self) -> Result<(), ActionError> {
        self.ground_as("ground")
    }

    fn ground_as(&mut self, action: &'static str) -> Result<(), ActionError> {
        match self.lowest_y() {
            Some(low) => self.shift_as(action, DVec3::new(0.0, -low, 0.0)),
            None => Ok(()),
        }
    }

    /// `grow F`: multiplies all semi-axes, joint positions and centres by `f`
    /// (about the origin), then grounds the figure.
    pub fn grow(&mut self, f: f64) -> Result<(), ActionError> {
        if !(f.is_finite() && f > 0.0) {
            return Err(ActionError::BadFactor { factor: f });
        }
        for e in &mut self.ellipsoids {
            e.axes *= f;
            e.centre *= f;
        }
        for j in &mut self.joints {
            j.position *= f;
        }
        self.check("grow")?;
        if self.ellipsoids.iter().any(|e| e.axes.min_element() <= 0.0) {
            return Err(non_finite(
                "grow",
                format!("factor {f} shrinks a semi-axis to 0"),
            ));
        }
        self.ground_as("grow")
    }

    /// The ellipsoids that `bend joint ellipsoid …` moves: those on the side
    /// of `joint` not containing `ellipsoid`, in definition order.
    pub fn moving_ellipsoids(
        &self,
        joint: usize,
        ellipsoid: usize,
    ) -> Result<Vec<usize>, ActionError> {
        let side = self.side("bend", joint, ellipsoid)?;
        Ok((0..self.ellipsoids.len())
            .filter(|&e| self.tree.on_side(side, e))
            .collect())
    }

    /// `bend JOINT ELLIPSOID A AXIS`: turns by `angle` degrees about the line
    /// through the joint parallel to `axis` the centres and rotation matrices
    /// of the ellipsoids on the side of the joint NOT containing `ellipsoid`,
    /// and the joints lying wholly on that side; the joint itself and the
    /// `ellipsoid` side stay still. Then grounds the figure.
    pub fn bend(
        &mut self,
        joint: usize,
        ellipsoid: usize,
        angle: f64,
        axis: Axis,
    ) -> Result<(), ActionError> {
        let side = self.side("bend", joint, ellipsoid)?;
        let w = rotation_for("bend", angle, axis)?;
        let point = self.joints[joint].position;
        for (i, e) in self.ellipsoids.iter_mut().enumerate() {
            if self.tree.on_side(side, i) {
                e.turn(w, point);
            }
        }
        for (k, j) in self.joints.iter_mut().enumerate() {
            if self.tree.joint_on_side(side, k, j.ellipsoids) {
                j.position = turn_point(j.position, w, point);
            }
        }
        self.check("bend")?;
        self.ground_as("bend")
    }

    fn side(
        &self,
        action: &'static str,
        joint: usize,
        ellipsoid: usize,
    ) -> Result<super::tree::Side, ActionError> {
        let Some(j) = self.joints.get(joint) else {
            return Err(ActionError::NoSuchJoint {
                action,
                index: joint,
                count: self.joints.len(),
            });
        };
        let e = self.ellipsoid_at(action, ellipsoid)?;
        if !j.ellipsoids.contains(&ellipsoid) {
            let name = |i: usize| {
                self.ellipsoids
                    .get(i)
                    .map_or_else(|| format!("#{}", i + 1), |e| e.name.clone())
            };
            return Err(ActionError::NotOnJoint {
                joint: j.name.clone(),
                ellipsoid: e.name.clone(),
                on_joint: [name(j.ellipsoids[0]), name(j.ellipsoids[1])],
            });
        }
        Ok(self.tree.moving_side(joint, j.ellipsoids, ellipsoid))
    }

    fn ellipsoid_at(&self, action: &'static str, index: usize) -> Result<&Ellipsoid, ActionError> {
        self.ellipsoids
            .get(index)
            .ok_or(ActionError::NoSuchEllipsoid {
                action,
                index,
                count: self.ellipsoids.len(),
            })
    }

    /// Every coordinate finite, or an error for `action`.
    fn check(&self, action: &'static str) -> Result<(), ActionError> {
        if let Some(e) = self.ellipsoids.iter().find(|e| !e.is_finite()) {
            return Err(non_finite(
                action,
                format!("ellipsoid `{}` would leave the range of numbers", e.name),
            ));
        }
        if let Some(j) = self.joints.iter().find(|j| !j.position.is_finite()) {
            return Err(non_finite(
                action,
                format!("joint `{}` would leave the range of numbers", j.name),
            ));
        }
        Ok(())
    }
}

fn rotation_for(action: &'static str, angle: f64, axis: Axis) -> Result<DMat3, ActionError> {
    if !angle.is_finite() {
        return Err(non_finite(action, format!("angle {angle}")));
    }
    Ok(world_rotation(angle, axis))
}
