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

pub(super) fn particle_schema() -> String {
    array_schema(
        "swesph.ParticleFrame",
        &["x", "y", "depth", "vx", "vy", "h", "mass", "bed"],
        &["step"],
    )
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

pub(super) fn keyframe_schema() -> String {
    let numbers = serde_json::json!({"type": "array", "items": {"type": "number"}});
    let state = serde_json::json!({
        "type": "object",
        "properties": {
            "x": numbers, "y": numbers, "vx": numbers, "vy": numbers,
            "mass": numbers, "density": numbers, "h": numbers, "alpha": numbers,
        },
        "required": ["x", "y", "vx", "vy", "mass", "density", "h", "alpha"],
    });
    let number = serde_json::json!({"type": "number"});
    let integer = serde_json::json!({"type": "integer"});
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "swesph.Keyframe",
        "type": "object",
        "properties": {
            "time": number, "step": integer, "dt": number,
            "next_frame": number, "next_gauge": number, "next_keyframe": number,
            "fluid": state, "walls": state,
            "law_scale": numbers, "law_max": numbers,
            "sections": {
                "type": "object",
                "description": "each plugin's own state, by the plugin's name",
                "additionalProperties": true,
            },
        },
        "required": ["time", "step", "dt", "next_frame", "next_gauge", "next_keyframe",
                     "fluid", "walls", "law_scale", "law_max", "sections"],
    })
    .to_string()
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
