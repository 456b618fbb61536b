"""Reads a swesph run log with the independent Python `mcap` reader and prints what it
holds as JSON: message counts per topic, schema names and encodings, metadata names,
how many JSON messages fail their channel's schema (checked by the `jsonschema`
package), the last particle frame decoded from its protobuf point cloud by
`mcap-protobuf-support`, and the last keyframe decoded from CBOR by `cbor2`."""
import json
import struct
import sys

import cbor2
from jsonschema import Draft202012Validator
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def decode_cloud(cloud):
    """The points of a foxglove.PointCloud as {field: [values]} (FLOAT32, FLOAT64), x
    and y with the pose's position added."""
    formats = {7: "<f", 8: "<d"}
    data, stride = cloud.data, cloud.point_stride
    shift = {"x": cloud.pose.position.x, "y": cloud.pose.position.y}
    return {
        f.name: [struct.unpack_from(formats[f.type], data, k + f.offset)[0] + shift.get(f.name, 0.0)
                 for k in range(0, len(data), stride)]
        for f in cloud.fields
    }

with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    summary = reader.get_summary()
    counts = {}
    last = {}
    schemas = {}
    validators = {}
    invalid = []
    for schema, channel, message in reader.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        schemas[channel.topic] = [schema.name if schema else "", schema.encoding if schema else "",
                                  channel.message_encoding]
        last[channel.topic] = (schema, channel, message)
        if channel.message_encoding != "json":
            continue
        body = json.loads(message.data)
        if channel.topic not in validators:
            schema_json = json.loads(schema.data)
            Draft202012Validator.check_schema(schema_json)
            validators[channel.topic] = Draft202012Validator(schema_json)
        for error in validators[channel.topic].iter_errors(body):
            invalid.append(f"{channel.topic}: {error.message}")
    metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    decoded = DecoderFactory().decoder_for("protobuf", last["/particles"][0])
    cloud = decoded(last["/particles"][2].data)
    points = decode_cloud(cloud)
    keyframe = cbor2.loads(last["/keyframes"][2].data)
    print(json.dumps({
        "counts": counts,
        "schemas": schemas,
        "metadata": sorted(metadata),
        "scene_starts": metadata["scene"]["text"][:40],
        "program": metadata["program"]["version"],
        "statistics_messages": summary.statistics.message_count,
        "compression": sorted({c.compression for c in summary.chunk_indexes}),
        "invalid_messages": len(invalid),
        "first_invalid": invalid[:3],
        "cloud_time": cloud.timestamp.seconds + cloud.timestamp.nanos * 1e-9,
        "cloud_frame_id": cloud.frame_id,
        "cloud_fields": [f.name for f in cloud.fields],
        "cloud": points,
        "keyframe_time": keyframe["time"],
        "keyframe_fluid_x": keyframe["fluid"]["x"],
    }))
