//! A group's path in time: a steady transform followed in proportion to
//! the time (the fraction `f` of its translation, angle and scale change),
//! or keyframed poses interpolated linearly and held before the first and
//! after the last keyframe. Every pose is relative to the initial
//! positions, so a frame's targets never accumulate rounding.

/// A rigid pose: `new = (c + d) + R(θ)(old − c)`, a turn by `degrees`
/// (counter-clockwise when positive) about the centre `c` carried along by
/// the translation `d`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    /// Translation `d`.
    pub translate: [f64; 2],
    /// Rotation centre `c` (in initial coordinates).
    pub center: [f64; 2],
    /// Rotation angle `θ` in degrees; 360 is a full turn.
    pub degrees: f64,
}

impl Pose {
    /// The image of `p`.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = turn(self.degrees);
        let (x, y) = (p[0] - self.center[0], p[1] - self.center[1]);
        [
            self.center[0] + self.translate[0] + (c * x - s * y),
            self.center[1] + self.translate[1] + (s * x + c * y),
        ]
    }

    /// `(1 − w) self + w other`, every component on its own.
    pub fn lerp(&self, other: &Pose, w: f64) -> Pose {
        Pose {
            translate: lerp2(self.translate, other.translate, w),
            center: lerp2(self.center, other.center, w),
            degrees: lerp(self.degrees, other.degrees, w),
        }
    }
}

/// The transform of a group at one moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transform {
    /// A rigid pose (translation, rotation or both).
    Rigid(Pose),
    /// `new = c + factor (old − c)`.
    Scale {
        /// Centre.
        center: [f64; 2],
        /// Factor.
        factor: f64,
    },
}

impl Transform {
    /// The image of `p`.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        match *self {
            Transform::Rigid(pose) => pose.apply(p),
            Transform::Scale { center: c, factor } => {
                [c[0] + factor * (p[0] - c[0]), c[1] + factor * (p[1] - c[1])]
            }
        }
    }

    /// The fraction `f` (0 = identity, 1 = the whole transform) of the
    /// translation, of the angle and of the change of scale.
    pub fn fraction(&self, f: f64) -> Transform {
        match *self {
            Transform::Rigid(p) => Transform::Rigid(Pose {
                translate: [f * p.translate[0], f * p.translate[1]],
                center: p.center,
                degrees: f * p.degrees,
            }),
            Transform::Scale { center, factor } => Transform::Scale {
                center,
                factor: lerp(1.0, factor, f),
            },
        }
    }
}

/// A keyframe: the pose at `time`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keyframe {
    /// Its time.
    pub time: f64,
    /// The pose relative to the initial positions.
    pub pose: Pose,
}

/// How a group moves over the motion's time span.
#[derive(Clone, Debug, PartialEq)]
pub enum MovePath {
    /// The fraction `(t − start) / (end − start)` of the transform at time `t`.
    Steady(Transform),
    /// Poses at increasing times (at least one), linear between them.
    Keyframes(Vec<Keyframe>),
}

impl MovePath {
    /// The transform at time `t` of a motion spanning `span`; `t` outside
    /// the span (or outside the keyframes) is clamped.
    pub fn at(&self, t: f64, span: (f64, f64)) -> Transform {
        match self {
            MovePath::Steady(tr) => {
                let f = if t.is_nan() || t <= span.0 {
                    0.0
                } else if t >= span.1 {
                    1.0
                } else {
                    (t - span.0) / (span.1 - span.0)
                };
                tr.fraction(f)
            }
            MovePath::Keyframes(keys) => Transform::Rigid(pose_at(keys, t)),
        }
    }

    /// The keyframe times, empty for a steady move.
    pub fn keyframes(&self) -> &[Keyframe] {
        match self {
            MovePath::Steady(_) => &[],
            MovePath::Keyframes(k) => k,
        }
    }
}

/// The pose at `t`: linear between the keyframes around it, the first or
/// last one outside them.
fn pose_at(keys: &[Keyframe], t: f64) -> Pose {
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return Pose::default();
    };
    if t.is_nan() || t <= first.time {
        return first.pose;
    }
    if t >= last.time {
        return last.pose;
    }
    // keys[i - 1].time < t < keys[i].time (i ≥ 1 since t > first.time).
    let i = keys.partition_point(|k| k.time <= t);
    let (a, b) = (&keys[i - 1], &keys[i]);
    let w = (t - a.time) / (b.time - a.time);
    a.pose.lerp(&b.pose, w)
}

/// `(sin θ, cos θ)` of an angle in degrees, reduced to one turn first so
/// that whole and quarter turns are exact (a 360° frame lands where it
/// started, a 180° frame exactly opposite).
fn turn(degrees: f64) -> (f64, f64) {
    let r = degrees.rem_euclid(360.0);
    if r == 0.0 || r == 360.0 {
        (0.0, 1.0)
    } else if r == 90.0 {
        (1.0, 0.0)
    } else if r == 180.0 {
        (0.0, -1.0)
    } else if r == 270.0 {
        (-1.0, 0.0)
    } else {
        r.to_radians().sin_cos()
    }
}

/// `(1 − w) a + w b`, exact at both ends and without the overflow of
/// `a + w (b − a)` for far-apart values.
fn lerp(a: f64, b: f64, w: f64) -> f64 {
    if w == 0.0 {
        a
    } else if w == 1.0 {
        b
    } else {
        (1.0 - w) * a + w * b
    }
}

fn lerp2(a: [f64; 2], b: [f64; 2], w: f64) -> [f64; 2] {
    [lerp(a[0], b[0], w), lerp(a[1], b[1], w)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12
    }

    #[test]
    fn rotation_turns_about_the_translated_centre() {
        let pose = Pose {
            translate: [1.0, 0.0],
            center: [0.0, 0.0],
            degrees: 90.0,
        };
        // (1, 0) turns to (0, 1) about the origin, then moves by (1, 0).
        assert_eq!(pose.apply([1.0, 0.0]), [1.0, 1.0]);
        // The centre itself only translates.
        assert_eq!(pose.apply([0.0, 0.0]), [1.0, 0.0]);
    }

    #[test]
    fn whole_and_half_turns_are_exact() {
        let p = [0.3, -0.7];
        let at = |d: f64| {
            Pose {
                degrees: d,
                ..Pose::default()
            }
            .apply(p)
        };
        assert_eq!(at(360.0), p);
        assert_eq!(at(-720.0), p);
        assert_eq!(at(180.0), [-0.3, 0.7]);
        assert!(close(at(45.0), at(405.0)));
    }

    #[test]
    fn a_steady_full_turn_passes_through_the_half_turn() {
        let path = MovePath::Steady(Transform::Rigid(Pose {
            degrees: 360.0,
            ..Pose::default()
        }));
        let p = [1.0, 0.0];
        assert_eq!(path.at(0.5, (0.0, 1.0)).apply(p), [-1.0, 0.0]);
        assert_eq!(path.at(1.0, (0.0, 1.0)).apply(p), p);
        // Clamped outside the span.
        assert_eq!(path.at(-3.0, (0.0, 1.0)).apply(p), p);
        assert_eq!(path.at(f64::NAN, (0.0, 1.0)).apply(p), p);
    }

    #[test]
    fn steady_scale_interpolates_its_factor() {
        let path = MovePath::Steady(Transform::Scale {
            center: [0.0, 0.0],
            factor: 3.0,
        });
        assert_eq!(path.at(0.5, (0.0, 1.0)).apply([1.0, 1.0]), [2.0, 2.0]);
        assert_eq!(path.at(2.0, (1.0, 3.0)).apply([1.0, 1.0]), [2.0, 2.0]);
    }

    #[test]
    fn keyframes_interpolate_and_clamp() {
        let key = |time: f64, dy: f64| Keyframe {
            time,
            pose: Pose {
                translate: [0.0, dy],
                ..Pose::default()
            },
        };
        let path = MovePath::Keyframes(vec![key(1.0, 0.0), key(2.0, 2.0), key(4.0, 0.0)]);
        let y = |t: f64| path.at(t, (0.0, 10.0)).apply([0.0, 0.0])[1];
        assert_eq!(y(0.0), 0.0);
        assert_eq!(y(1.5), 1.0);
        assert_eq!(y(2.0), 2.0);
        assert_eq!(y(3.0), 1.0);
        assert_eq!(y(9.0), 0.0);
    }
}
