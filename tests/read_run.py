"""Reads a swesph run log with the independent Python `mcap` reader and prints what it
holds as JSON: message counts per topic, schema names and encodings, metadata names,
the last particle frame's size and time, how many messages fail their channel's schema
(checked by the `jsonschema` package), and the last Foxglove point cloud decoded."""
import base64
import json
import struct
import sys

from jsonschema import Draft202012Validator
from mcap.reader import make_reader


def decode_cloud(cloud):
    """The points of a foxglove.PointCloud as {field: [values]} (FLOAT32 and UINT8)."""
    data = base64.b64decode(cloud["data"])
    stride = cloud["point_stride"]
    formats = {7: "<f", 1: "<B"}
    return {
        f["name"]: [struct.unpack_from(formats[f["type"]], data, k + f["offset"])[0]
                    for k in range(0, len(data), stride)]
        for f in cloud["fields"]
    }

with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    counts = {}
    last = {}
    schemas = {}
    validators = {}
    invalid = []
    for schema, channel, message in reader.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        schemas[channel.topic] = [schema.name, schema.encoding, channel.message_encoding]
        body = json.loads(message.data)
        last[channel.topic] = body
        if channel.topic not in validators:
            schema_json = json.loads(schema.data)
            Draft202012Validator.check_schema(schema_json)
            validators[channel.topic] = Draft202012Validator(schema_json)
        for error in validators[channel.topic].iter_errors(body):
            invalid.append(f"{channel.topic}: {error.message}")
    metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    frame = last["/particles"]
    cloud = decode_cloud(last["/foxglove/particles"])
    fluid = [i for i, k in enumerate(cloud["kind"]) if k == 0]
    print(json.dumps({
        "counts": counts,
        "schemas": schemas,
        "metadata": sorted(metadata),
        "scene_starts": metadata["scene"]["text"][:40],
        "program": metadata["program"]["version"],
        "last_frame_time": frame["time"],
        "last_frame_particles": len(frame["x"]),
        "statistics_messages": summary.statistics.message_count,
        "invalid_messages": len(invalid),
        "first_invalid": invalid[:3],
        "cloud_points": len(cloud["x"]),
        "cloud_fluid_points": len(fluid),
        "cloud_x_error": max(abs(cloud["x"][i] - x) for i, x in zip(fluid, frame["x"])),
        "cloud_depth_error": max(abs(cloud["depth"][i] - d) for i, d in zip(fluid, frame["depth"])),
    }))
