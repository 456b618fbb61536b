"""Reads a swesph run log with the independent Python `mcap` reader and prints what it
holds as JSON: message counts per topic, schema names and encodings, metadata names,
and the last particle frame's size and time."""
import json
import sys

from mcap.reader import make_reader

with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    counts = {}
    last = {}
    schemas = {}
    for schema, channel, message in reader.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        schemas[channel.topic] = [schema.name, schema.encoding, channel.message_encoding]
        last[channel.topic] = json.loads(message.data)
        json.loads(schema.data)
    metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    frame = last["/particles"]
    print(json.dumps({
        "counts": counts,
        "schemas": schemas,
        "metadata": sorted(metadata),
        "scene_starts": metadata["scene"]["text"][:40],
        "program": metadata["program"]["version"],
        "last_frame_time": frame["time"],
        "last_frame_particles": len(frame["x"]),
        "statistics_messages": summary.statistics.message_count,
    }))
