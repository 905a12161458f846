//! `motion.json` read strictly: the text is parsed as JSON first (errors
//! carry a line), then walked by hand so that every complaint names its
//! place (`moves[1].keyframes[2]`) and any key the schema does not know is
//! refused instead of ignored.

use serde_json::{Map, Value};

use super::path::{Keyframe, MovePath, Pose, Transform};
use super::{GroupMove, Motion, MotionError, PaperCoefficients};

/// The largest `frames` accepted: far beyond any animation, small enough
/// that a typo (an extra zero or two is fine, a stray exponent is not)
/// cannot start a run of days.
pub const MAX_FRAMES: usize = 100_000;

/// The largest keyframe time in magnitude: any clock a simulation uses,
/// and far enough from overflow that differences of times stay exact
/// enough to interpolate.
pub const MAX_TIME: f64 = 1e12;

const TOP_KEYS: &str = "case, description, frames, moves, paper_coefficients";
const MOVE_KEYS: &str = "boundary, translate, rotate, scale, keyframes";
const KEYFRAME_KEYS: &str = "time, translate, rotate";
const ROTATE_KEYS: &str = "center, degrees";
const SCALE_KEYS: &str = "center, factor";
const COEFFICIENT_KEYS: &str = "alpha, beta";

/// Parses the text of a motion file.
pub fn motion_from_json(text: &str) -> Result<Motion, MotionError> {
    // A byte-order mark (Windows editors write one) is not JSON.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| MotionError::Json {
        line: e.line(),
        message: e.to_string(),
    })?;
    let top = Obj::new(&value, "top level".into(), TOP_KEYS)?;
    let moves = top
        .required("moves")?
        .as_array()
        .ok_or_else(|| top.schema("\"moves\" must be an array"))?;
    let moves = moves
        .iter()
        .enumerate()
        .map(|(index, m)| group_move(index, m))
        .collect::<Result<Vec<_>, _>>()?;
    // Two moves of one group do not compose: say so, rather than meet it as
    // a vertex the group moves to two places.
    for (index, m) in moves.iter().enumerate() {
        if let Some(first) = moves[..index].iter().position(|o| o.boundary == m.boundary) {
            return Err(MotionError::BadMove {
                index,
                boundary: m.boundary.clone(),
                message: format!(
                    "move {first} moves this group already; give each group one move (keyframes combine a translation and a rotation over time)"
                ),
            });
        }
    }
    Ok(Motion {
        moves,
        frames: top.get("frames").map(frames).transpose()?,
        case: top.string("case")?,
        description: top.string("description")?,
        paper_coefficients: top
            .get("paper_coefficients")
            .map(|v| {
                let c = Obj::new(v, "paper_coefficients".into(), COEFFICIENT_KEYS)?;
                Ok::<_, MotionError>(PaperCoefficients {
                    alpha: c.number("alpha")?,
                    beta: c.number("beta")?,
                })
            })
            .transpose()?,
    })
}

fn frames(v: &Value) -> Result<usize, MotionError> {
    let bad = || MotionError::BadFrames {
        found: v.to_string(),
        max: MAX_FRAMES,
    };
    // A whole number written as 72.0 means 72; 1.5, 0 and -3 mean nothing.
    let n = v.as_f64().ok_or_else(bad)?;
    if n.fract() != 0.0 || !(1.0..=MAX_FRAMES as f64).contains(&n) {
        return Err(bad());
    }
    Ok(n as usize)
}

fn group_move(index: usize, v: &Value) -> Result<GroupMove, MotionError> {
    let at = format!("moves[{index}]");
    let m = Obj::new(v, at.clone(), MOVE_KEYS)?;
    let boundary = m.string("boundary")?.ok_or_else(|| m.missing("boundary"))?;
    let bad = |message: &str| MotionError::BadMove {
        index,
        boundary: boundary.clone(),
        message: message.into(),
    };
    let translate = m
        .get("translate")
        .map(|v| pair(v, &m.at("translate")))
        .transpose()?;
    let rotate = m
        .get("rotate")
        .map(|v| rotation(v, m.at("rotate")))
        .transpose()?;
    let scale = m
        .get("scale")
        .map(|v| scaling(v, m.at("scale")))
        .transpose()?;
    let path = if let Some(keys) = m.get("keyframes") {
        if translate.is_some() || rotate.is_some() || scale.is_some() {
            return Err(bad(
                "has keyframes and translate/rotate/scale: give the keyframes alone",
            ));
        }
        MovePath::Keyframes(keyframes(index, &boundary, keys, &m.at("keyframes"))?)
    } else {
        MovePath::Steady(match (translate, rotate, scale) {
            (None, None, None) => {
                return Err(bad("needs translate, rotate, scale or keyframes"));
            }
            (None, None, Some((center, factor))) => Transform::Scale { center, factor },
            (_, _, Some(_)) => {
                return Err(bad("scale combines with neither translate nor rotate"));
            }
            (d, r, None) => {
                let (center, degrees) = r.unwrap_or(([0.0; 2], 0.0));
                Transform::Rigid(Pose {
                    translate: d.unwrap_or([0.0; 2]),
                    center,
                    degrees,
                })
            }
        })
    };
    if !path_is_finite(&path) {
        return Err(MotionError::NonFinite { index, boundary });
    }
    Ok(GroupMove { boundary, path })
}

fn keyframes(
    index: usize,
    boundary: &str,
    v: &Value,
    at: &str,
) -> Result<Vec<Keyframe>, MotionError> {
    let list = v.as_array().ok_or_else(|| MotionError::Schema {
        at: at.into(),
        message: "must be an array of keyframes".into(),
    })?;
    if list.is_empty() {
        return Err(MotionError::BadMove {
            index,
            boundary: boundary.into(),
            message: "has an empty keyframes list".into(),
        });
    }
    // Raw keyframes first: one without a rotation takes its centre from
    // the neighbours, so its turn is interpolated about the same point.
    // One with neither a translation nor a rotation is the initial pose
    // (`{"time": 0}` starts a path where the body is).
    let mut raw = Vec::with_capacity(list.len());
    for (k, kv) in list.iter().enumerate() {
        let o = Obj::new(kv, format!("{at}[{k}]"), KEYFRAME_KEYS)?;
        let time = o.number("time")?;
        // JSON numbers are finite (serde_json refuses overflowing ones).
        if time.abs() > MAX_TIME {
            return Err(schema(
                &o.at("time"),
                &format!("must be within ±{MAX_TIME:e}, found {time}"),
            ));
        }
        let translate = o
            .get("translate")
            .map(|v| pair(v, &o.at("translate")))
            .transpose()?;
        let rotate = o
            .get("rotate")
            .map(|v| rotation(v, o.at("rotate")))
            .transpose()?;
        if let Some(prev) = raw.last().map(|r: &(f64, _, _)| r.0) {
            if time <= prev {
                return Err(MotionError::KeyframeOrder {
                    index,
                    boundary: boundary.into(),
                    keyframe: k,
                    time,
                    previous: prev,
                });
            }
        }
        raw.push((time, translate, rotate));
    }
    let centers: Vec<Option<[f64; 2]>> = raw.iter().map(|r| r.2.map(|(c, _)| c)).collect();
    Ok(raw
        .iter()
        .enumerate()
        .map(|(k, &(time, translate, rotate))| {
            let (center, degrees) = rotate.unwrap_or_else(|| {
                let before = centers[..k].iter().rev().find_map(|c| *c);
                let after = centers[k..].iter().find_map(|c| *c);
                (before.or(after).unwrap_or([0.0; 2]), 0.0)
            });
            Keyframe {
                time,
                pose: Pose {
                    translate: translate.unwrap_or([0.0; 2]),
                    center,
                    degrees,
                },
            }
        })
        .collect())
}

fn rotation(v: &Value, at: String) -> Result<([f64; 2], f64), MotionError> {
    let o = Obj::new(v, at, ROTATE_KEYS)?;
    Ok((
        pair(o.required("center")?, &o.at("center"))?,
        o.number("degrees")?,
    ))
}

fn scaling(v: &Value, at: String) -> Result<([f64; 2], f64), MotionError> {
    let o = Obj::new(v, at, SCALE_KEYS)?;
    Ok((
        pair(o.required("center")?, &o.at("center"))?,
        o.number("factor")?,
    ))
}

fn pair(v: &Value, at: &str) -> Result<[f64; 2], MotionError> {
    match v.as_array().map(Vec::as_slice) {
        Some([x, y]) => match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => Ok([x, y]),
            _ => Err(schema(at, "must be two numbers [x, y]")),
        },
        _ => Err(schema(at, "must be two numbers [x, y]")),
    }
}

fn path_is_finite(path: &MovePath) -> bool {
    let pose_ok = |p: &Pose| {
        p.translate.iter().chain(&p.center).all(|x| x.is_finite()) && p.degrees.is_finite()
    };
    match path {
        MovePath::Steady(Transform::Rigid(p)) => pose_ok(p),
        MovePath::Steady(Transform::Scale { center, factor }) => {
            center.iter().all(|x| x.is_finite()) && factor.is_finite()
        }
        MovePath::Keyframes(k) => k.iter().all(|k| k.time.is_finite() && pose_ok(&k.pose)),
    }
}

fn schema(at: &str, message: &str) -> MotionError {
    MotionError::Schema {
        at: at.into(),
        message: message.into(),
    }
}

/// A JSON object whose keys have been checked against the schema.
struct Obj<'a> {
    map: &'a Map<String, Value>,
    at: String,
}

impl<'a> Obj<'a> {
    fn new(v: &'a Value, at: String, known: &'static str) -> Result<Self, MotionError> {
        let map = v
            .as_object()
            .ok_or_else(|| schema(&at, "must be an object {...}"))?;
        if let Some(key) = map
            .keys()
            .find(|k| !known.split(", ").any(|n| n == k.as_str()))
        {
            return Err(MotionError::UnknownKey {
                at,
                key: key.clone(),
                known,
            });
        }
        Ok(Obj { map, at })
    }

    /// The place of a key inside this object.
    fn at(&self, key: &str) -> String {
        if self.at == "top level" {
            key.into()
        } else {
            format!("{}.{key}", self.at)
        }
    }

    fn get(&self, key: &str) -> Option<&'a Value> {
        self.map.get(key)
    }

    fn required(&self, key: &str) -> Result<&'a Value, MotionError> {
        self.get(key).ok_or_else(|| self.missing(key))
    }

    fn missing(&self, key: &str) -> MotionError {
        self.schema(&format!("missing key {key:?}"))
    }

    fn schema(&self, message: &str) -> MotionError {
        schema(&self.at, message)
    }

    fn number(&self, key: &str) -> Result<f64, MotionError> {
        self.required(key)?
            .as_f64()
            .ok_or_else(|| schema(&self.at(key), "must be a number"))
    }

    fn string(&self, key: &str) -> Result<Option<String>, MotionError> {
        self.get(key)
            .map(|v| {
                v.as_str()
                    .map(str::to_owned)
                    .ok_or_else(|| schema(&self.at(key), "must be a string"))
            })
            .transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> MotionError {
        motion_from_json(text).expect_err(text)
    }

    fn unknown(text: &str) -> (String, String) {
        match err(text) {
            MotionError::UnknownKey { at, key, .. } => (at, key),
            e => panic!("{text}: {e}"),
        }
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let text = r#"{"moves": [{"boundary": "a", "translate": [1, 0]}]}"#;
        let marked = format!("\u{feff}{text}");
        assert_eq!(motion_from_json(&marked), motion_from_json(text));
        assert!(motion_from_json(text).is_ok());
    }

    #[test]
    fn unknown_keys_are_named_with_their_place() {
        let (at, key) = unknown(r#"{"moves": [], "frame": 72}"#);
        assert_eq!((at.as_str(), key.as_str()), ("top level", "frame"));
        let (at, key) = unknown(r#"{"moves": [{"boundary": "a", "translat": [1, 0]}]}"#);
        assert_eq!((at.as_str(), key.as_str()), ("moves[0]", "translat"));
        let (at, key) = unknown(
            r#"{"moves": [{"boundary": "a", "translate": [1, 0]},
               {"boundary": "b", "keyframes": [{"time": 0, "translate": [0, 0]},
                                              {"tme": 1, "translate": [0, 1]}]}]}"#,
        );
        assert_eq!(
            (at.as_str(), key.as_str()),
            ("moves[1].keyframes[1]", "tme")
        );
        let (at, key) = unknown(
            r#"{"moves": [{"boundary": "a", "rotate": {"centre": [0, 0], "degrees": 9}}]}"#,
        );
        assert_eq!((at.as_str(), key.as_str()), ("moves[0].rotate", "centre"));
        let (at, key) = unknown(r#"{"moves": [], "paper_coefficients": {"alpha": 1, "gamma": 0}}"#);
        assert_eq!((at.as_str(), key.as_str()), ("paper_coefficients", "gamma"));
        let text = err(r#"{"moves": [], "frame": 72}"#).to_string();
        assert!(
            text.contains("\"frame\"") && text.contains("frames"),
            "{text}"
        );
    }

    #[test]
    fn frames_must_be_a_sensible_whole_number() {
        for bad in ["0", "-3", "1.5", "1e9", "100001", "\"72\"", "null", "[72]"] {
            let text = format!(r#"{{"moves": [], "frames": {bad}}}"#);
            match err(&text) {
                e @ MotionError::BadFrames { .. } => {
                    let message = e.to_string();
                    assert!(message.contains("\"frames\"") && message.contains("100000"));
                }
                e => panic!("{text}: {e}"),
            }
        }
        for (good, n) in [("72", 72), ("72.0", 72), ("1", 1), ("100000", 100_000)] {
            let text = format!(r#"{{"moves": [], "frames": {good}}}"#);
            assert_eq!(motion_from_json(&text).unwrap().frames, Some(n), "{text}");
        }
        assert_eq!(motion_from_json(r#"{"moves": []}"#).unwrap().frames, None);
    }

    #[test]
    fn keyframe_times_must_increase() {
        let e = err(r#"{"moves": [{"boundary": "bar", "keyframes": [
            {"time": 0, "translate": [0, 0]},
            {"time": 1, "translate": [0, 1]},
            {"time": 1, "translate": [0, 0]}]}]}"#);
        assert_eq!(
            e,
            MotionError::KeyframeOrder {
                index: 0,
                boundary: "bar".into(),
                keyframe: 2,
                time: 1.0,
                previous: 1.0
            }
        );
        let text = e.to_string();
        assert!(text.contains("move 0") && text.contains("\"bar\"") && text.contains("keyframe 2"));
        assert!(matches!(
            err(r#"{"moves": [{"boundary": "bar", "keyframes": [
                {"time": 2, "translate": [0, 0]}, {"time": -1, "translate": [0, 1]}]}]}"#),
            MotionError::KeyframeOrder { keyframe: 1, .. }
        ));
    }

    #[test]
    fn keyframes_need_a_time() {
        // A time alone is the initial pose (see the motion's tests).
        assert!(
            motion_from_json(r#"{"moves": [{"boundary": "a", "keyframes": [{"time": 0}]}]}"#)
                .is_ok()
        );
        let e = err(r#"{"moves": [{"boundary": "a", "keyframes": [{"translate": [0, 1]}]}]}"#);
        assert!(
            matches!(e, MotionError::Schema { ref at, ref message } if at == "moves[0].keyframes[0]" && message.contains("time")),
            "{e}"
        );
        let e = err(
            r#"{"moves": [{"boundary": "a", "keyframes": [{"time": 1e13, "translate": [0, 1]}]}]}"#,
        );
        assert!(
            matches!(e, MotionError::Schema { ref at, .. } if at == "moves[0].keyframes[0].time"),
            "{e}"
        );
        let e = err(r#"{"moves": [{"boundary": "a", "keyframes": []}]}"#);
        assert!(matches!(e, MotionError::BadMove { index: 0, .. }), "{e}");
        let e = err(r#"{"moves": [{"boundary": "a", "keyframes": {"time": 0}}]}"#);
        assert!(matches!(e, MotionError::Schema { ref at, .. } if at == "moves[0].keyframes"));
    }

    #[test]
    fn a_move_has_keyframes_or_transforms() {
        let bad = |text: &str| match err(text) {
            MotionError::BadMove { index, message, .. } => (index, message),
            e => panic!("{text}: {e}"),
        };
        let (i, m) = bad(r#"{"moves": [{"boundary": "a", "translate": [0, 1],
            "keyframes": [{"time": 0, "translate": [0, 0]}]}]}"#);
        assert_eq!(i, 0);
        assert!(m.contains("keyframes"), "{m}");
        let (_, m) = bad(r#"{"moves": [{"boundary": "a", "translate": [0, 1],
            "scale": {"center": [0, 0], "factor": 2}}]}"#);
        assert!(m.contains("scale"), "{m}");
        let (i, _) =
            bad(r#"{"moves": [{"boundary": "a", "translate": [0, 1]}, {"boundary": "b"}]}"#);
        assert_eq!(i, 1);
        // Translation and rotation together turn about the translated centre.
        let m = motion_from_json(
            r#"{"moves": [{"boundary": "a", "translate": [1, 2],
                "rotate": {"center": [3, 4], "degrees": 90}}]}"#,
        )
        .unwrap();
        assert_eq!(
            m.moves[0].path,
            MovePath::Steady(Transform::Rigid(Pose {
                translate: [1.0, 2.0],
                center: [3.0, 4.0],
                degrees: 90.0
            }))
        );
    }

    #[test]
    fn wrong_types_and_missing_keys_name_their_place() {
        let at = |text: &str| match err(text) {
            MotionError::Schema { at, .. } => at,
            e => panic!("{text}: {e}"),
        };
        assert_eq!(
            at(r#"{"moves": [{"boundary": "a", "translate": [1]}]}"#),
            "moves[0].translate"
        );
        assert_eq!(
            at(r#"{"moves": [{"boundary": 3, "translate": [1, 0]}]}"#),
            "moves[0].boundary"
        );
        assert_eq!(at(r#"{"moves": [{"translate": [1, 0]}]}"#), "moves[0]");
        assert_eq!(
            at(r#"{"moves": [{"boundary": "a", "rotate": {"center": [0, 0]}}]}"#),
            "moves[0].rotate"
        );
        assert_eq!(at(r#"{"case": 3, "moves": []}"#), "case");
        assert_eq!(at(r#"{"case": "c"}"#), "top level");
        assert_eq!(at(r#"[1, 2]"#), "top level");
        assert!(matches!(
            err("{\"moves\": [\n{\"boundary\": \"a\",, }]}"),
            MotionError::Json { line: 2, .. }
        ));
    }

    #[test]
    fn a_keyframe_without_rotation_turns_about_its_neighbours_centre() {
        let m = motion_from_json(
            r#"{"moves": [{"boundary": "a", "keyframes": [
                {"time": 0, "translate": [0, 0]},
                {"time": 1, "rotate": {"center": [5, 1], "degrees": 30}},
                {"time": 2, "translate": [1, 0]},
                {"time": 3, "rotate": {"center": [7, 1], "degrees": 0}}]}]}"#,
        )
        .unwrap();
        let centers: Vec<[f64; 2]> = m.moves[0]
            .path
            .keyframes()
            .iter()
            .map(|k| k.pose.center)
            .collect();
        assert_eq!(
            centers,
            vec![[5.0, 1.0], [5.0, 1.0], [5.0, 1.0], [7.0, 1.0]]
        );
        assert_eq!(m.moves[0].path.keyframes()[2].pose.degrees, 0.0);
    }

    #[test]
    fn metadata_is_kept() {
        let m = motion_from_json(
            r#"{"case": "bar", "description": "d", "moves": [],
                "paper_coefficients": {"alpha": 0.0, "beta": 1.0}}"#,
        )
        .unwrap();
        assert_eq!(m.case.as_deref(), Some("bar"));
        assert_eq!(m.description.as_deref(), Some("d"));
        assert_eq!(
            m.paper_coefficients,
            Some(PaperCoefficients {
                alpha: 0.0,
                beta: 1.0
            })
        );
    }

    #[test]
    fn a_group_moved_twice_is_refused_naming_both_moves() {
        let text = err(r#"{"moves": [{"boundary": "a", "translate": [1, 0]},
                          {"boundary": "b", "translate": [0, 1]},
                          {"boundary": "a", "rotate": {"center": [0, 0], "degrees": 9}}]}"#)
        .to_string();
        assert!(
            text.contains("move 2 (boundary \"a\"): move 0 moves this group already"),
            "{text}"
        );
    }
}
