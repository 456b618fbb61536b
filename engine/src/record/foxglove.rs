//! The run's walls and bed in Foxglove's well-known message types, so that a log opens
//! in Foxglove's 3D panel as it is: the walls as a `foxglove.SceneUpdate` of outlines
//! (JSON), the bed particles as a `foxglove.PointCloud` (protobuf, packed by
//! [`super::cloud`], as the particle frames are). Foxglove knows a type by its schema's
//! name; the JSON schemas embedded here are self-contained (Foxglove does not follow
//! `$ref`) and list exactly the fields written.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// The bed particles, once: they do not move.
pub const BED_TOPIC: &str = "/foxglove/bed";
/// The outlines of the wall pieces present, where they are.
pub const WALLS_TOPIC: &str = "/foxglove/walls";
/// The frame every message is drawn in.
pub const FRAME_ID: &str = "swesph";

/// `time` of Foxglove's schemas: seconds and nanoseconds since the epoch (here t = 0 of the run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds past them.
    pub nsec: u32,
}

impl Time {
    /// The time t (s).
    pub fn of(t: f64) -> Self {
        let ns = (t.max(0.0) * 1e9).round() as u64;
        Self {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `foxglove.Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Translation.
    pub position: Vector3,
    /// Rotation.
    pub orientation: Quaternion,
}

impl Pose {
    /// No translation, no rotation.
    pub const IDENTITY: Pose = Pose {
        position: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
    };
}

/// `foxglove.Color`, components in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Opacity.
    pub a: f64,
}

/// `foxglove.LinePrimitive`, as a closed loop (type 1, LINE_LOOP) of one colour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinePrimitive {
    /// Foxglove's LineType (1: a closed loop).
    #[serde(rename = "type")]
    pub line_type: u8,
    /// Where the line sits: the identity.
    pub pose: Pose,
    /// Thickness (pixels, being scale-invariant).
    pub thickness: f64,
    /// Thickness in pixels rather than metres.
    pub scale_invariant: bool,
    /// The loop's points (m).
    pub points: Vec<Vector3>,
    /// Its colour.
    pub color: Color,
    /// Per-point colours: none.
    pub colors: Vec<Color>,
    /// Indices into the points: none, all in order.
    pub indices: Vec<u32>,
}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyValuePair {
    /// The key.
    pub key: String,
    /// The value.
    pub value: String,
}

/// `foxglove.SceneEntity` drawn with lines only. The other primitive lists are written
/// empty, because Foxglove reads every list of an entity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneEntity {
    /// When it is drawn.
    pub timestamp: Time,
    /// The coordinate frame, [`FRAME_ID`].
    pub frame_id: String,
    /// Its id: one per wall piece.
    pub id: String,
    /// Zero: shown until replaced or deleted.
    pub lifetime: Time,
    /// Moves with its frame.
    pub frame_locked: bool,
    /// Key-value metadata (the piece's kind).
    pub metadata: Vec<KeyValuePair>,
    /// Its outlines.
    pub lines: Vec<LinePrimitive>,
    /// None.
    pub arrows: [Value; 0],
    /// None.
    pub cubes: [Value; 0],
    /// None.
    pub spheres: [Value; 0],
    /// None.
    pub cylinders: [Value; 0],
    /// None.
    pub triangles: [Value; 0],
    /// None.
    pub texts: [Value; 0],
    /// None.
    pub models: [Value; 0],
}

/// `foxglove.SceneEntityDeletion` of one entity (type 0, MATCHING_ID).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneEntityDeletion {
    /// When the entity goes.
    pub timestamp: Time,
    /// Foxglove's deletion type (0: the entity of this id).
    #[serde(rename = "type")]
    pub deletion_type: u8,
    /// The entity's id.
    pub id: String,
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneUpdate {
    /// Entities taken away.
    pub deletions: Vec<SceneEntityDeletion>,
    /// Entities added or replaced.
    pub entities: Vec<SceneEntity>,
}

/// A wall piece as the 3D panel draws it: its outlines where it is now, or its removal.
pub struct WallOutline {
    /// The piece's index among the scene's wall pieces.
    pub piece: usize,
    /// "wall", "moving wall" or "gate".
    pub kind: &'static str,
    /// None once the piece has been removed (a gate opened).
    pub outlines: Option<Vec<Vec<DVec2>>>,
}

fn wall_colour(kind: &str) -> Color {
    match kind {
        "gate" => Color {
            r: 0.95,
            g: 0.55,
            b: 0.1,
            a: 1.0,
        },
        "moving wall" => Color {
            r: 0.2,
            g: 0.45,
            b: 0.9,
            a: 1.0,
        },
        _ => Color {
            r: 0.55,
            g: 0.55,
            b: 0.55,
            a: 1.0,
        },
    }
}

impl SceneUpdate {
    /// Every piece present as an entity `piece K` of closed outlines at z = 0; every
    /// piece removed as a deletion of that id.
    pub fn walls(time: f64, pieces: &[WallOutline]) -> Self {
        let timestamp = Time::of(time);
        let id = |k: usize| format!("piece {k}");
        let mut update = SceneUpdate {
            deletions: Vec::new(),
            entities: Vec::new(),
        };
        for piece in pieces {
            let Some(outlines) = &piece.outlines else {
                update.deletions.push(SceneEntityDeletion {
                    timestamp,
                    deletion_type: 0,
                    id: id(piece.piece),
                });
                continue;
            };
            let lines = (outlines.iter())
                .map(|outline| LinePrimitive {
                    line_type: 1,
                    pose: Pose::IDENTITY,
                    thickness: 2.0,
                    scale_invariant: true,
                    points: (outline.iter())
                        .map(|p| Vector3 {
                            x: p.x,
                            y: p.y,
                            z: 0.0,
                        })
                        .collect(),
                    color: wall_colour(piece.kind),
                    colors: Vec::new(),
                    indices: Vec::new(),
                })
                .collect();
            update.entities.push(SceneEntity {
                timestamp,
                frame_id: FRAME_ID.into(),
                id: id(piece.piece),
                lifetime: Time { sec: 0, nsec: 0 },
                frame_locked: false,
                metadata: vec![KeyValuePair {
                    key: "kind".into(),
                    value: piece.kind.into(),
                }],
                lines,
                arrows: [],
                cubes: [],
                spheres: [],
                cylinders: [],
                triangles: [],
                texts: [],
                models: [],
            });
        }
        update
    }
}

/// An object schema whose every property is required.
fn object(title: Option<&str>, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map_or(Vec::new(), |p| p.keys().cloned().collect());
    let mut schema = json!({"type": "object", "properties": properties, "required": required});
    if let Some(t) = title {
        schema["title"] = json!(t);
    }
    schema
}

fn number() -> Value {
    json!({"type": "number"})
}

fn unsigned() -> Value {
    json!({"type": "integer", "minimum": 0})
}

fn time() -> Value {
    object(
        Some("time"),
        json!({"sec": unsigned(), "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}}),
    )
}

/// An enumeration as Foxglove's schemas write one: one `const` per named value.
fn one_of(values: &[(&str, u8)]) -> Value {
    json!({"oneOf": values.iter().map(|(t, c)| json!({"title": t, "const": c})).collect::<Vec<_>>()})
}

fn vector3(title: &str) -> Value {
    object(
        Some(title),
        json!({"x": number(), "y": number(), "z": number()}),
    )
}

fn pose() -> Value {
    object(
        Some("foxglove.Pose"),
        json!({
            "position": vector3("foxglove.Vector3"),
            "orientation": object(Some("foxglove.Quaternion"),
                json!({"x": number(), "y": number(), "z": number(), "w": number()})),
        }),
    )
}

fn with_schema_header(mut schema: Value) -> String {
    schema["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    schema.to_string()
}

/// The JSON schema of `foxglove.SceneUpdate`, as Foxglove publishes it.
pub fn scene_update_schema() -> String {
    let color = object(
        Some("foxglove.Color"),
        json!({"r": number(), "g": number(), "b": number(), "a": number()}),
    );
    let line = object(
        Some("foxglove.LinePrimitive"),
        json!({
            "type": one_of(&[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)]),
            "pose": pose(),
            "thickness": number(),
            "scale_invariant": {"type": "boolean"},
            "points": {"type": "array", "items": vector3("foxglove.Point3")},
            "color": color,
            "colors": {"type": "array", "items": color},
            "indices": {"type": "array", "items": unsigned()},
        }),
    );
    // Lists this log always writes empty: any item would be out of the schema.
    let empty = json!({"type": "array", "maxItems": 0});
    let mut entity = object(
        Some("foxglove.SceneEntity"),
        json!({
            "timestamp": time(),
            "frame_id": {"type": "string"},
            "id": {"type": "string"},
            "lifetime": time(),
            "frame_locked": {"type": "boolean"},
            "metadata": {"type": "array", "items": object(Some("foxglove.KeyValuePair"),
                json!({"key": {"type": "string"}, "value": {"type": "string"}}))},
            "lines": {"type": "array", "items": line},
            "arrows": empty, "cubes": empty, "spheres": empty, "cylinders": empty,
            "triangles": empty, "texts": empty, "models": empty,
        }),
    );
    entity["properties"]["lifetime"]["title"] = json!("duration");
    let deletion = object(
        Some("foxglove.SceneEntityDeletion"),
        json!({
            "timestamp": time(),
            "type": one_of(&[("MATCHING_ID", 0), ("ALL", 1)]),
            "id": {"type": "string"},
        }),
    );
    with_schema_header(object(
        Some("foxglove.SceneUpdate"),
        json!({
            "deletions": {"type": "array", "items": deletion},
            "entities": {"type": "array", "items": entity},
        }),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_removed_piece_is_a_deletion_and_the_others_are_entities() {
        let square = vec![vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y]];
        let update = SceneUpdate::walls(
            2.0,
            &[
                WallOutline {
                    piece: 0,
                    kind: "wall",
                    outlines: Some(square),
                },
                WallOutline {
                    piece: 1,
                    kind: "gate",
                    outlines: None,
                },
            ],
        );
        assert_eq!(update.entities.len(), 1);
        assert_eq!(update.entities[0].id, "piece 0");
        assert_eq!(update.entities[0].lines[0].points.len(), 4);
        assert_eq!(update.deletions.len(), 1);
        assert_eq!(update.deletions[0].id, "piece 1");
        let text = serde_json::to_value(&update).unwrap();
        assert_eq!(text["entities"][0]["cubes"], json!([]));
    }
}
