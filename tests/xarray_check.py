"""The NetCDF side of tests/netcdf.rs, through xarray (with the netCDF4 library): opens
what `swesph replay --netcdf` writes and prints, as JSON, its dimensions, coordinates,
times (decoded, in seconds from the epoch), the depth at the (time, y, x) indices of
FILE.points.json, the count of points outside the water, and its CF attributes.

  read FILE
"""
import json
import sys

import numpy as np
import xarray as xr


def main(path):
    with open(path + ".points.json") as f:
        points = json.load(f)
    d = xr.open_dataset(path, engine="netcdf4")
    seconds = (d.time.values - np.datetime64("1970-01-01T00:00:00")) / np.timedelta64(1, "ns") * 1e-9
    depth = d.depth.values
    out = {
        "dims": {k: int(v) for k, v in d.sizes.items()},
        "x": d.x.values.tolist(),
        "y": d.y.values.tolist(),
        "time": seconds.tolist(),
        "depth_at": [None if np.isnan(depth[t, r, c]) else float(depth[t, r, c]) for t, r, c in points],
        "dry_points": int(np.isnan(depth).sum()),
        "conventions": d.attrs.get("Conventions"),
        "grid_mapping": d.depth.attrs.get("grid_mapping") or d.depth.encoding.get("grid_mapping"),
        "crs_wkt": d["crs"].attrs.get("crs_wkt") if "crs" in d else None,
        "units": {k: d[k].attrs.get("units") for k in ("depth", "surface", "u", "v", "x", "y")},
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[2] if sys.argv[1] == "read" else sys.exit(__doc__))
