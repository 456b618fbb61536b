//! Every message of every JSON channel of a run log validates against the JSON schema
//! its channel carries, and every point cloud decodes by its protobuf schema's type: the
//! schemas are what a viewer reads the messages by.

mod common;

use serde_json::Value;

/// The subset of JSON Schema the log's schemas use: object (properties, required,
/// additionalProperties: true for any further key),
/// array (items, maxItems), number, integer, string, boolean, and an enumeration as
/// oneOf of consts. Returns the first violation.
fn check(schema: &Value, value: &Value, at: &str) -> Result<(), String> {
    let fail = |what: &str| Err(format!("{at}: {what}, got {value}"));
    if let Some(options) = schema["oneOf"].as_array() {
        let matching = (options.iter())
            .filter(|o| o.get("const") == Some(value))
            .count();
        return match matching {
            1 => Ok(()),
            _ => fail("one of the enumeration's values expected"),
        };
    }
    match schema["type"].as_str() {
        Some("object") => {
            let Some(object) = value.as_object() else {
                return fail("an object expected");
            };
            for key in schema["required"].as_array().into_iter().flatten() {
                let key = key.as_str().unwrap();
                if !object.contains_key(key) {
                    return Err(format!("{at}: required {key:?} missing"));
                }
            }
            let properties = schema["properties"].as_object();
            for (key, v) in object {
                match properties.and_then(|p| p.get(key)) {
                    Some(s) => check(s, v, &format!("{at}.{key}"))?,
                    None if schema["additionalProperties"] == true => {}
                    None => return Err(format!("{at}: {key:?} is not in the schema")),
                }
            }
            Ok(())
        }
        Some("array") => {
            let Some(items) = value.as_array() else {
                return fail("an array expected");
            };
            if (schema["maxItems"].as_u64()).is_some_and(|n| items.len() as u64 > n) {
                return fail("fewer items expected");
            }
            (items.iter().enumerate())
                .try_for_each(|(i, v)| check(&schema["items"], v, &format!("{at}[{i}]")))
        }
        Some("number") if value.is_number() => Ok(()),
        Some("integer") if value.is_u64() || value.is_i64() => Ok(()),
        Some("string") if value.is_string() => Ok(()),
        Some("boolean") if value.is_boolean() => Ok(()),
        other => fail(&format!("type {other:?} expected")),
    }
}

/// Checks every JSON message of a log against its channel's schema, decodes every point
/// cloud, and counts the messages by topic.
fn validate_log(path: &std::path::Path) -> std::collections::BTreeMap<String, usize> {
    let bytes = std::fs::read(path).unwrap();
    let mut counts = std::collections::BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let topic = message.channel.topic.clone();
        let schema = message.channel.schema.as_ref();
        match message.channel.message_encoding.as_str() {
            "json" => {
                let schema = schema.expect("a JSON channel has a schema");
                assert_eq!(schema.encoding, "jsonschema");
                let schema: Value = serde_json::from_slice(&schema.data).unwrap();
                let value: Value = serde_json::from_slice(&message.data).unwrap();
                check(&schema, &value, &topic).unwrap_or_else(|e| panic!("{e}"));
            }
            "protobuf" => {
                let schema = schema.expect("a protobuf channel has a schema");
                assert_eq!(
                    (schema.name.as_str(), schema.encoding.as_str()),
                    ("foxglove.PointCloud", "protobuf")
                );
                swesph_engine::record::cloud::unpack(&message.data).unwrap();
            }
            other => assert_eq!((topic.as_str(), other), ("/keyframes", "cbor")),
        }
        *counts.entry(topic).or_insert(0) += 1;
    }
    counts
}

#[test]
fn every_message_validates_against_its_channels_schema() {
    let mut scene = common::with(common::scene("dem_example.ron"), None, Some(0.6));
    scene.outputs.lines = vec![swesph_engine::scene::LineGauge {
        name: "across".into(),
        from: glam::DVec2::new(0.5, 0.0),
        to: glam::DVec2::new(0.5, 2.0),
        points: 21,
    }];
    let out = std::env::temp_dir().join(format!("swesph-schemas-{}", std::process::id()));
    let options = swesph::run::RunOptions {
        out: out.clone(),
        force: true,
        ..Default::default()
    };
    swesph::run::run_scene(scene, "", &options).unwrap_or_else(|e| panic!("{e:#}"));
    let counts = validate_log(&out.join("run.mcap"));
    println!("validated against their schemas: {counts:?}");
    // A scene with open boundaries adds their plugin's section to its keyframes.
    let open = common::with(
        common::scene("open_channel_level_2d.ron"),
        Some(0.04),
        Some(0.5),
    );
    swesph::run::run_scene(open, "", &options).unwrap_or_else(|e| panic!("{e:#}"));
    validate_log(&out.join("run.mcap"));
    let log = swesph_engine::record::RunLog::read(&out.join("run.mcap")).unwrap();
    let buffers: usize = (log.keyframes.iter())
        .map(|k| {
            k.sections["open_boundaries"]["buffers"]
                .as_array()
                .map_or(0, Vec::len)
        })
        .sum();
    assert_eq!(buffers, 2, "the keyframe holds both buffers");
    // The check itself can fail: a wrong type, a missing field, a stray field.
    let schema = serde_json::json!({"type": "object", "required": ["time"],
        "properties": {"time": {"type": "number"}, "depth": {"type": "array", "items": {"type": "number"}},
                       "kind": {"oneOf": [{"const": 0}, {"const": 1}]}, "id": {"type": "string"},
                       "none": {"type": "array", "maxItems": 0}}});
    assert!(
        check(
            &schema,
            &serde_json::json!({"time": 1.0, "depth": [0.1], "kind": 1, "id": "a", "none": []}),
            "ok"
        )
        .is_ok()
    );
    for bad in [
        serde_json::json!({"time": 1.0, "depth": ["deep"]}),
        serde_json::json!({"depth": [0.1]}),
        serde_json::json!({"time": 1.0, "speed": 2.0}),
        serde_json::json!({"time": 1.0, "kind": 2}),
        serde_json::json!({"time": 1.0, "id": 7}),
        serde_json::json!({"time": 1.0, "none": [1]}),
    ] {
        assert!(check(&schema, &bad, "bad").is_err(), "{bad}");
    }
    let open = serde_json::json!({"type": "object", "additionalProperties": true});
    assert!(check(&open, &serde_json::json!({"any": [1, {"a": 2}]}), "open").is_ok());
    for topic in [
        "/particles",
        "/gauges",
        "/lines",
        "/diagnostics",
        "/keyframes",
        "/foxglove/bed",
        "/foxglove/walls",
    ] {
        assert!(
            counts.get(topic).is_some_and(|&n| n > 0),
            "no {topic} message"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}
