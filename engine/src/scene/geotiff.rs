//! GeoTIFF rasters, read for beds and roughness maps and written for flood maps.
//!
//! Read: one band of 8 to 64-bit integer or 32 or 64-bit float samples, in strips or
//! tiles, uncompressed, LZW or Deflate; placed by ModelPixelScale + ModelTiepoint or by a
//! ModelTransformation without rotation, PixelIsArea or PixelIsPoint; the GDAL no-data
//! value; the EPSG code of the projected or geographic system. Written: 32-bit float
//! samples, Deflate, the same tags, so that GDAL (QGIS, rasterio) reads what was read.

use std::io::Cursor;

use glam::DVec2;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use super::crs::Crs;
use super::raster::Raster;

/// GeoKey ids (GeoTIFF 1.1, section 7).
const MODEL_TYPE: u16 = 1024;
const RASTER_TYPE: u16 = 1025;
const GEOGRAPHIC_TYPE: u16 = 2048;
const PROJECTED_TYPE: u16 = 3072;
/// A code the file defines itself rather than takes from EPSG.
const USER_DEFINED: u16 = 32767;
/// GTRasterTypeGeoKey: a tiepoint names a cell's centre rather than its corner.
const PIXEL_IS_POINT: u16 = 2;

/// Whether `bytes` open as a TIFF file does.
pub fn is_tiff(bytes: &[u8]) -> bool {
    bytes.starts_with(b"II*\0") || bytes.starts_with(b"MM\0*")
}

/// The raster a GeoTIFF file's bytes hold; the error says what is missing or unsupported.
pub fn decode(bytes: &[u8]) -> Result<Raster, String> {
    let e = |e: tiff::TiffError| format!("not a readable TIFF: {e}");
    let mut d = Decoder::new(Cursor::new(bytes)).map_err(e)?;
    let (ncols, nrows) = d.dimensions().map_err(e)?;
    let (ncols, nrows) = (ncols as usize, nrows as usize);
    match d.colortype().map_err(e)? {
        tiff::ColorType::Gray(_) => {}
        tiff::ColorType::Multiband { num_samples, .. } => {
            return Err(format!(
                "has {num_samples} bands; give a raster of one band (gdal_translate -b 1)"
            ));
        }
        other => return Err(format!("is an image ({other:?}), not a raster of one band")),
    }
    let doubles = |d: &mut Decoder<_>, tag| -> Result<Option<Vec<f64>>, String> {
        (d.find_tag(tag).map_err(e)?)
            .map(|v| v.into_f64_vec().map_err(e))
            .transpose()
    };
    let keys = geokeys(&mut d)?;
    let key = |id: u16| keys.iter().find(|k| k.0 == id).map(|k| k.1);
    let nodata = match d.find_tag(Tag::GdalNodata).map_err(e)? {
        Some(v) => {
            let text = v.into_string().map_err(e)?;
            let text = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(
                (text.parse::<f64>())
                    .map_err(|_| format!("GDAL no-data {text:?} is not a number"))?,
            )
        }
        None => None,
    };
    // The model coordinates of cell (i, j)'s corner: x = x0 + i sx, y = y0 - j sy.
    let (x0, y0, sx, sy) = match (
        doubles(&mut d, Tag::ModelPixelScaleTag)?,
        doubles(&mut d, Tag::ModelTiepointTag)?,
        doubles(&mut d, Tag::ModelTransformationTag)?,
    ) {
        (Some(s), Some(t), _) if s.len() >= 2 && t.len() >= 6 => {
            (t[3] - t[0] * s[0], t[4] + t[1] * s[1], s[0], s[1])
        }
        (_, _, Some(m)) if m.len() == 16 => {
            if m[1] != 0.0 || m[4] != 0.0 {
                return Err(format!(
                    "its ModelTransformation rotates or shears the grid ({}, {}); warp it to a north-up grid (gdalwarp)",
                    m[1], m[4]
                ));
            }
            (m[3], m[7], m[0], -m[5])
        }
        _ => {
            return Err(
                "has no georeferencing (ModelPixelScale and ModelTiepoint, or ModelTransformation)"
                    .into(),
            );
        }
    };
    if !(sx > 0.0 && sy > 0.0 && sx.is_finite() && y0.is_finite() && x0.is_finite()) {
        return Err(format!(
            "cells of {sx} x {sy}: a north-up grid has positive cell sizes"
        ));
    }
    if (sx - sy).abs() > 1e-9 * sx {
        return Err(format!(
            "cells of {sx} x {sy} are not square; resample them (gdalwarp -tr)"
        ));
    }
    // PixelIsArea (the default): (x0, y0) is the north-west cell's outer corner;
    // PixelIsPoint: its centre. The origin is then found as an ESRI ASCII grid's is, from
    // the south-west corner, so that the same grid in either format gives the same bits.
    let (west, north) = match key(RASTER_TYPE) {
        Some(PIXEL_IS_POINT) => (x0 - 0.5 * sx, y0 + 0.5 * sy),
        _ => (x0, y0),
    };
    let south = north - nrows as f64 * sy;
    let origin = DVec2::new(west + 0.5 * sx, south + 0.5 * sy);
    let image = d.read_image().map_err(|err| match err {
        // tiff 0.11's LZW reader fails on some writers' tiles (README, known limits).
        tiff::TiffError::IoError(io) if io.to_string().contains("lzw") => format!(
            "its LZW-compressed data could not be decoded ({io}): recompress it with gdal_translate -co COMPRESS=DEFLATE"
        ),
        other => e(other),
    })?;
    let samples = samples(image, nodata)?;
    if samples.len() != ncols * nrows {
        return Err(format!(
            "{} samples for {ncols} x {nrows} cells",
            samples.len()
        ));
    }
    // TIFF rows run north to south; a Raster's south to north.
    let values = (samples.chunks(ncols).rev()).flatten().copied().collect();
    let crs = (key(PROJECTED_TYPE).or(key(GEOGRAPHIC_TYPE)))
        .filter(|&c| c != USER_DEFINED)
        .map(Crs::Epsg);
    Ok(Raster::new(ncols, nrows, origin, sx, values).with_crs(crs))
}

/// The file's GeoKeys that hold a short value in place: (id, value).
fn geokeys<R: std::io::Read + std::io::Seek>(
    d: &mut Decoder<R>,
) -> Result<Vec<(u16, u16)>, String> {
    let Some(v) =
        (d.find_tag(Tag::GeoKeyDirectoryTag)).map_err(|e| format!("GeoKeyDirectory: {e}"))?
    else {
        return Ok(Vec::new());
    };
    let dir = v
        .into_u16_vec()
        .map_err(|e| format!("GeoKeyDirectory: {e}"))?;
    // A header of four shorts (version, revision, minor revision, key count), then four
    // per key: id, where the value is (0: in place), count, value.
    let count = dir.get(3).copied().unwrap_or(0) as usize;
    Ok((dir[4.min(dir.len())..].chunks_exact(4))
        .take(count)
        .filter(|k| k[1] == 0)
        .map(|k| (k[0], k[3]))
        .collect())
}

/// Samples as f64, no data (the GDAL value, compared in the samples' own type) as NaN.
fn samples(image: DecodingResult, nodata: Option<f64>) -> Result<Vec<f64>, String> {
    fn each<T: Copy + PartialEq>(v: Vec<T>, nodata: Option<T>, f64_of: fn(T) -> f64) -> Vec<f64> {
        (v.into_iter())
            .map(|x| {
                if Some(x) == nodata {
                    f64::NAN
                } else {
                    f64_of(x)
                }
            })
            .collect()
    }
    let nd = nodata.unwrap_or(f64::NAN);
    // An integer no-data value that the samples' type cannot hold matches no sample.
    macro_rules! int {
        ($v:expr, $t:ty) => {
            each(
                $v,
                (nd.fract() == 0.0 && nd >= <$t>::MIN as f64 && nd <= <$t>::MAX as f64)
                    .then(|| nd as $t),
                |x| x as f64,
            )
        };
    }
    Ok(match image {
        DecodingResult::U8(v) => int!(v, u8),
        DecodingResult::U16(v) => int!(v, u16),
        DecodingResult::U32(v) => int!(v, u32),
        DecodingResult::U64(v) => int!(v, u64),
        DecodingResult::I8(v) => int!(v, i8),
        DecodingResult::I16(v) => int!(v, i16),
        DecodingResult::I32(v) => int!(v, i32),
        DecodingResult::I64(v) => int!(v, i64),
        DecodingResult::F32(v) => each(v, nodata.map(|x| x as f32), |x| x as f64),
        DecodingResult::F64(v) => each(v, nodata, |x| x),
        DecodingResult::F16(_) => return Err("has 16-bit float samples; give 32 or 64-bit floats or integers (gdal_translate -ot Float32)".into()),
    })
}

/// The no-data value written maps carry.
pub const NODATA: f32 = -9999.0;

/// `raster` as a GeoTIFF of 32-bit floats: the raster's values rounded to f32, NaN as
/// [`NODATA`], its CRS as EPSG GeoKeys (a CRS without an EPSG code is left out: it goes
/// to the `.prj` of an ESRI ASCII copy).
pub fn encode(raster: &Raster) -> Result<Vec<u8>, String> {
    let e = |e: tiff::TiffError| format!("cannot encode GeoTIFF: {e}");
    let mut out = Cursor::new(Vec::new());
    let compression = tiff::encoder::Compression::Deflate(tiff::encoder::DeflateLevel::Balanced);
    let mut tiff =
        (tiff::encoder::TiffEncoder::new(&mut out).map_err(e)?).with_compression(compression);
    let mut image = tiff
        .new_image::<tiff::encoder::colortype::Gray32Float>(
            raster.ncols as u32,
            raster.nrows as u32,
        )
        .map_err(e)?;
    let (lo, hi) = raster.bounds();
    let tags = image.encoder();
    tags.write_tag(
        Tag::ModelPixelScaleTag,
        &[raster.cell, raster.cell, 0.0][..],
    )
    .map_err(e)?;
    tags.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, lo.x, hi.y, 0.0][..])
        .map_err(e)?;
    let mut keys = vec![(RASTER_TYPE, 1)];
    if let Some(crs) = &raster.crs
        && let Some(code) = crs.epsg()
    {
        let geographic = crs.is_geographic() == Some(true);
        keys.push((MODEL_TYPE, if geographic { 2 } else { 1 }));
        keys.push((
            if geographic {
                GEOGRAPHIC_TYPE
            } else {
                PROJECTED_TYPE
            },
            code,
        ));
    }
    keys.sort();
    let mut dir = vec![1, 1, 0, keys.len() as u16];
    for (id, value) in keys {
        dir.extend([id, 0, 1, value]);
    }
    tags.write_tag(Tag::GeoKeyDirectoryTag, &dir[..])
        .map_err(e)?;
    tags.write_tag(Tag::GdalNodata, &*format!("{NODATA}"))
        .map_err(e)?;
    let north_first: Vec<f32> = (0..raster.nrows)
        .rev()
        .flat_map(|row| (0..raster.ncols).map(move |col| (col, row)))
        .map(|(col, row)| match raster.value(col, row) {
            v if v.is_nan() => NODATA,
            v => v as f32,
        })
        .collect();
    image.write_data(&north_first).map_err(e)?;
    Ok(out.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Raster {
        let values = vec![1.0, 2.5, f64::NAN, -4.0, 5.0, 6.25];
        Raster::new(3, 2, DVec2::new(100.5, 200.5), 1.0, values).with_crs(Some(Crs::Epsg(32633)))
    }

    #[test]
    fn a_written_geotiff_reads_back_placed_and_with_its_crs() {
        let r = grid();
        let back = decode(&encode(&r).unwrap()).unwrap();
        assert_eq!(
            (back.ncols, back.nrows, back.origin, back.cell),
            (3, 2, r.origin, 1.0)
        );
        assert_eq!(back.crs, Some(Crs::Epsg(32633)));
        for (col, row) in [(0, 0), (1, 0), (0, 1), (1, 1), (2, 1)] {
            assert_eq!(back.value(col, row), r.value(col, row), "({col}, {row})");
        }
        assert!(back.value(2, 0).is_nan(), "no data stays no data");
        let geographic = Raster::new(2, 2, DVec2::new(10.0, 45.0), 0.5, vec![0.0; 4])
            .with_crs(Some(Crs::Epsg(4326)));
        assert_eq!(
            decode(&encode(&geographic).unwrap()).unwrap().crs,
            Some(Crs::Epsg(4326))
        );
    }

    #[test]
    fn what_cannot_be_read_is_named() {
        assert!(
            decode(b"II*\0junk")
                .unwrap_err()
                .starts_with("not a readable TIFF")
        );
        // A plain TIFF: no georeferencing.
        let mut plain = Cursor::new(Vec::new());
        (tiff::encoder::TiffEncoder::new(&mut plain).unwrap())
            .write_image::<tiff::encoder::colortype::Gray32Float>(2, 1, &[1.0, 2.0])
            .unwrap();
        assert!(
            decode(plain.get_ref())
                .unwrap_err()
                .contains("no georeferencing")
        );
    }
}
