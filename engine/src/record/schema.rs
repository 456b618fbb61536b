//! The JSON schemas of the log's own channels, embedded in the log so that a viewer
//! reads the messages by them (Draft 2020-12).

fn array_schema(title: &str, numbers: &[&str], integers: &[&str]) -> String {
    let mut props = serde_json::Map::new();
    for n in numbers {
        props.insert(
            n.to_string(),
            serde_json::json!({"type": "array", "items": {"type": "number"}}),
        );
    }
    for n in integers {
        props.insert(n.to_string(), serde_json::json!({"type": "integer"}));
    }
    props.insert("time".into(), serde_json::json!({"type": "number"}));
    let mut required: Vec<&str> = numbers.iter().chain(integers).copied().collect();
    required.push("time");
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": props,
        "required": required,
    })
    .to_string()
}

pub(super) fn gauge_schema() -> String {
    array_schema("swesph.GaugeSample", &["depth", "vx", "vy"], &[])
}

pub(super) fn line_schema() -> String {
    array_schema(
        "swesph.LineSample",
        &["x", "y", "depth", "surface", "vx", "vy"],
        &["line"],
    )
}

pub(super) fn diagnostics_schema() -> String {
    let number = serde_json::json!({"type": "number"});
    let integer = serde_json::json!({"type": "integer"});
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "swesph.Diagnostics",
        "type": "object",
        "properties": {
            "time": number, "step": integer, "dt": number, "mass": number,
            "momentum_x": number, "momentum_y": number,
            "newton_iterations_max": integer, "capped_particles": integer,
            "forced_rebuilds": integer, "energy": number,
        },
        "required": ["time", "step", "dt", "mass", "momentum_x", "momentum_y",
                     "newton_iterations_max", "capped_particles", "forced_rebuilds",
                     "energy"],
    })
    .to_string()
}
