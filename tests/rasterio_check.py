"""The GIS side of tests/gis.rs, through rasterio (GDAL), an independent reader and writer.

  write ASC DIR   writes the ESRI ASCII grid ASC as GeoTIFFs of float64 (strips, and
                  PixelIsPoint), float32 (tiles with Deflate and the floating-point
                  predictor; strips with LZW) and int16 (tiles, Deflate with the horizontal
                  predictor, a no-data corner), each in EPSG:32633, with an ESRI ASCII twin of the same values
                  and its .prj; prints the files as JSON.
  bad DIR         writes GeoTIFFs that cannot be a bed: rotated, of two bands, without
                  georeferencing, with non-square cells; prints the files as JSON.
  read DIR MAP..  opens each map's GeoTIFF and ESRI ASCII copy and prints, as JSON, their
                  size, transform, CRS, no-data, cells with data, greatest value, whether
                  the two agree cell by cell, and the values at the points of DIR/points.json.
"""
import json
import os
import sys

import numpy as np
import rasterio
from rasterio.crs import CRS
from rasterio.transform import Affine, from_origin

CRS_32633 = CRS.from_epsg(32633)


def read_asc(path):
    """The grid's values as float64, parsed here (not by GDAL, which reads float32)."""
    with open(path) as f:
        header = {}
        while True:
            pos = f.tell()
            words = f.readline().split()
            if words and words[0][0].isalpha():
                header[words[0].lower()] = float(words[1])
            else:
                f.seek(pos)
                break
        rows = [[float(w) for w in line.split()] for line in f if line.strip()]
    return header, np.array(rows, dtype=np.float64)


def full(v):
    """Every digit of a float64: it reads back to the same bits."""
    return repr(float(v))


def write_asc(path, header, values, fmt):
    with open(path, "w") as f:
        for k in ("ncols", "nrows", "xllcorner", "yllcorner", "cellsize", "nodata_value"):
            v = header[k]
            f.write(f"{k} {fmt(v) if k == 'nodata_value' else repr(int(v) if v == int(v) else v)}\n")
        for row in values:
            f.write(" ".join(fmt(v) for v in row) + "\n")
    with open(path[:-4] + ".prj", "w") as f:
        f.write(CRS_32633.to_wkt())


def write(asc, out):
    header, z = read_asc(asc)
    cell = header["cellsize"]
    top = header["yllcorner"] + header["nrows"] * cell
    transform = from_origin(header["xllcorner"], top, cell, cell)
    profile = dict(driver="GTiff", width=z.shape[1], height=z.shape[0], count=1,
                   crs=CRS_32633, transform=transform)
    files = {}

    def tif(name, data, **extra):
        path = os.path.join(out, name)
        with rasterio.open(path, "w", dtype=data.dtype, **profile, **extra) as d:
            d.write(data, 1)
            if "area_or_point" in extra:
                d.update_tags(AREA_OR_POINT=extra["area_or_point"])
        return path

    header["nodata_value"] = -9999.0
    write_asc(os.path.join(out, "f64.asc"), header, z, full)
    files["f64"] = [tif("f64_strips.tif", z, nodata=-9999.0), os.path.join(out, "f64.asc")]
    files["f64_point"] = [tif("f64_point.tif", z, nodata=-9999.0, area_or_point="Point"),
                          os.path.join(out, "f64.asc")]
    z32 = z.astype(np.float32)
    write_asc(os.path.join(out, "f32.asc"), header, z32.astype(np.float64), full)
    files["f32"] = [tif("f32_tiles.tif", z32, nodata=-9999.0, tiled=True, blockxsize=16,
                        blockysize=16, compress="deflate", predictor=3),
                    os.path.join(out, "f32.asc")]
    files["f32_lzw"] = [tif("f32_lzw_strips.tif", z32, nodata=-9999.0, compress="lzw"),
                        os.path.join(out, "f32.asc")]
    mm = np.round(z * 1000.0).astype(np.int16)
    mm[0, -1] = -32768
    header["nodata_value"] = -32768
    write_asc(os.path.join(out, "i16.asc"), header, mm, lambda v: str(int(v)))
    files["i16"] = [tif("i16_tiles.tif", mm, nodata=-32768, tiled=True, blockxsize=16,
                        blockysize=16, compress="deflate", predictor=2),
                    os.path.join(out, "i16.asc")]
    print(json.dumps(files))


def bad(out):
    z = np.zeros((20, 30), dtype=np.float32)
    files = {}
    cases = {
        "rotated": dict(count=1, transform=Affine.translation(-1, 3) * Affine.rotation(10)
                        * Affine.scale(0.25, -0.25)),
        "two_bands": dict(count=2, transform=from_origin(-1, 3, 0.25, 0.25)),
        "plain": dict(count=1),
        "oblong": dict(count=1, transform=from_origin(-1, 3, 0.25, 0.5)),
    }
    for name, extra in cases.items():
        path = os.path.join(out, name + ".tif")
        with rasterio.open(path, "w", driver="GTiff", width=30, height=20, dtype="float32",
                           **extra) as d:
            for band in range(1, extra["count"] + 1):
                d.write(z, band)
        files[name] = path
    print(json.dumps(files))


def read(out, maps):
    with open(os.path.join(out, "points.json")) as f:
        points = json.load(f)
    seen = {}
    for name in maps:
        with rasterio.open(os.path.join(out, name + ".tif")) as d:
            a = d.read(1, masked=True)
            info = dict(width=d.width, height=d.height, transform=list(d.transform)[:6],
                        epsg=d.crs.to_epsg() if d.crs else None, nodata=d.nodata,
                        dtype=d.dtypes[0], cells_with_data=int(a.count()),
                        greatest=float(a.max()) if a.count() else None)
            info["at"] = [None if a.mask[d.index(x, y)] else float(a[d.index(x, y)])
                          for x, y in points]
        with rasterio.open(os.path.join(out, name + ".asc")) as d:
            b = d.read(1, masked=True)
            info["asc_epsg"] = d.crs.to_epsg() if d.crs else None
            info["asc_transform"] = list(d.transform)[:6]
            info["asc_agrees"] = bool(np.array_equal(a.mask, b.mask)
                                      and np.array_equal(a.filled(0), b.filled(0)))
        seen[name] = info
    print(json.dumps(seen))


if __name__ == "__main__":
    if sys.argv[1] == "write":
        write(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "bad":
        bad(sys.argv[2])
    else:
        read(sys.argv[2], sys.argv[3:])
