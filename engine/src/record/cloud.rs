//! The particle channel: each frame a `foxglove.PointCloud` in protobuf, the one copy
//! that Foxglove's 3D panel draws as it is and that swesph's readers decode. A point is
//! one fluid column: x and y, then the scene's `outputs.fields` (velocity as vx and vy,
//! the surface as z), each a little-endian f32 or f64. In f32 the positions are taken
//! from an origin (the cloud's pose), so that a projected CRS's six-figure eastings keep
//! their millimetres.

use std::collections::BTreeMap;

pub use foxglove::messages::PointCloud;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{PackedElementField, Pose, Quaternion, Timestamp, Vector3};
use glam::DVec2;
use prost::Message as _;

use super::ParticleFrame;
use super::foxglove::{FRAME_ID, Time};
use crate::scene::{FrameField, Precision};

/// How the frames of a log are packed.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudLayout {
    /// What each point records besides x and y, in order.
    pub fields: Vec<FrameField>,
    /// The number format.
    pub precision: Precision,
    /// Where positions are taken from (m): the domain's lower corner in f32, 0 in f64 (so
    /// that x reads back to the bit).
    pub origin: DVec2,
}

impl CloudLayout {
    /// The layout of `fields` in `precision`, positions from `lower_corner` in f32.
    pub fn new(fields: &[FrameField], precision: Precision, lower_corner: DVec2) -> Self {
        Self {
            fields: fields.to_vec(),
            precision,
            origin: match precision {
                Precision::F32 => lower_corner,
                Precision::F64 => DVec2::ZERO,
            },
        }
    }

    /// Every column of `frame` this layout records, by its name in the cloud.
    fn columns<'a>(&self, frame: &'a ParticleFrame) -> Vec<(&'static str, Column<'a>)> {
        let mut columns = vec![("x", Column::Of(&frame.x)), ("y", Column::Of(&frame.y))];
        for field in &self.fields {
            match field {
                FrameField::Depth => columns.push(("depth", Column::Of(&frame.depth))),
                FrameField::Velocity => {
                    columns.push(("vx", Column::Of(&frame.vx)));
                    columns.push(("vy", Column::Of(&frame.vy)));
                }
                FrameField::H => columns.push(("h", Column::Of(&frame.h))),
                FrameField::Mass => columns.push(("mass", Column::Of(&frame.mass))),
                FrameField::Bed => columns.push(("bed", Column::Of(&frame.bed))),
                FrameField::Surface => columns.push(("z", Column::Surface(frame))),
                FrameField::Speed => columns.push(("speed", Column::Speed(frame))),
            }
        }
        columns
    }

    /// The bed particles at `x`, `y` with their elevation as z, in this layout's
    /// precision and origin.
    pub fn pack_bed(&self, time: f64, x: &[f64], y: &[f64], elevation: &[f64]) -> PointCloud {
        let columns = [
            ("x", Column::Of(x)),
            ("y", Column::Of(y)),
            ("z", Column::Of(elevation)),
        ];
        pack(time, self.origin, self.precision, x.len(), &columns)
    }

    /// The cloud of `frame`.
    pub fn pack_frame(&self, frame: &ParticleFrame) -> PointCloud {
        let columns = self.columns(frame);
        pack(
            frame.time,
            self.origin,
            self.precision,
            frame.x.len(),
            &columns,
        )
    }
}

/// The values of one packed field.
pub enum Column<'a> {
    /// An array, one value a point.
    Of(&'a [f64]),
    /// Depth plus bed.
    Surface(&'a ParticleFrame),
    /// |v|.
    Speed(&'a ParticleFrame),
}

impl Column<'_> {
    fn at(&self, i: usize) -> f64 {
        match self {
            Column::Of(values) => values[i],
            Column::Surface(f) => f.depth[i] + f.bed[i],
            Column::Speed(f) => f.vx[i].hypot(f.vy[i]),
        }
    }
}

/// A cloud of `n` points at time `time` (s), each with `columns` in that order (x and y
/// taken from `origin`).
pub fn pack(
    time: f64,
    origin: DVec2,
    precision: Precision,
    n: usize,
    columns: &[(&str, Column)],
) -> PointCloud {
    let (size, numeric_type) = match precision {
        Precision::F32 => (4, NumericType::Float32),
        Precision::F64 => (8, NumericType::Float64),
    };
    let stride = size * columns.len();
    let offsets: Vec<f64> = (columns.iter())
        .map(|(name, _)| match *name {
            "x" => origin.x,
            "y" => origin.y,
            _ => 0.0,
        })
        .collect();
    let mut data = Vec::with_capacity(n * stride);
    for i in 0..n {
        for ((_, column), offset) in columns.iter().zip(&offsets) {
            let v = column.at(i) - offset;
            match precision {
                Precision::F32 => data.extend_from_slice(&(v as f32).to_le_bytes()),
                Precision::F64 => data.extend_from_slice(&v.to_le_bytes()),
            }
        }
    }
    let at = Time::of(time);
    PointCloud {
        timestamp: Some(Timestamp::new(at.sec, at.nsec)),
        frame_id: FRAME_ID.into(),
        pose: Some(Pose {
            position: Some(Vector3 {
                x: origin.x,
                y: origin.y,
                z: 0.0,
            }),
            orientation: Some(Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }),
        }),
        point_stride: stride as u32,
        fields: (columns.iter().enumerate())
            .map(|(k, (name, _))| PackedElementField {
                name: name.to_string(),
                offset: (k * size) as u32,
                r#type: numeric_type as i32,
            })
            .collect(),
        data: data.into(),
    }
}

/// The cloud as protobuf bytes, the message a log holds.
pub fn encode(cloud: &PointCloud) -> Vec<u8> {
    cloud.encode_to_vec()
}

/// Every float field of a cloud's points by name, x and y with the pose's origin added
/// back; the cloud's time (s).
pub fn unpack(bytes: &[u8]) -> Result<(f64, BTreeMap<String, Vec<f64>>), String> {
    let cloud = PointCloud::decode(bytes).map_err(|e| format!("is not a point cloud ({e})"))?;
    let stride = cloud.point_stride as usize;
    let data = &cloud.data[..];
    if stride == 0 || data.len() % stride != 0 {
        return Err(format!(
            "a point cloud of {} bytes is not in points of {stride}",
            data.len()
        ));
    }
    let origin =
        (cloud.pose.and_then(|p| p.position)).map_or(DVec2::ZERO, |p| DVec2::new(p.x, p.y));
    let mut columns = BTreeMap::new();
    for field in &cloud.fields {
        let (offset, name) = (field.offset as usize, field.name.as_str());
        let size = match NumericType::try_from(field.r#type) {
            Ok(NumericType::Float32) => 4,
            Ok(NumericType::Float64) => 8,
            _ => continue,
        };
        if offset + size > stride {
            return Err(format!("field {name} runs past the point's {stride} bytes"));
        }
        let shift = match name {
            "x" => origin.x,
            "y" => origin.y,
            _ => 0.0,
        };
        let values = (data.chunks_exact(stride))
            .map(|p| {
                let b = &p[offset..offset + size];
                let v = match size {
                    4 => f32::from_le_bytes(b.try_into().expect("4 bytes")) as f64,
                    _ => f64::from_le_bytes(b.try_into().expect("8 bytes")),
                };
                v + shift
            })
            .collect();
        columns.insert(name.to_string(), values);
    }
    let time = cloud
        .timestamp
        .map_or(0.0, |t| t.sec() as f64 + t.nsec() as f64 * 1e-9);
    Ok((time, columns))
}

/// The particle frame a cloud holds: what it does not record is left empty, except the
/// bed, taken from the surface where the cloud has that instead. `step` is the log's to
/// fill in.
pub fn unpack_frame(bytes: &[u8], time: f64) -> Result<ParticleFrame, String> {
    let (_, mut columns) = unpack(bytes)?;
    let mut take = |name: &str| columns.remove(name).unwrap_or_default();
    let mut frame = ParticleFrame {
        time,
        step: 0,
        x: take("x"),
        y: take("y"),
        depth: take("depth"),
        vx: take("vx"),
        vy: take("vy"),
        h: take("h"),
        mass: take("mass"),
        bed: take("bed"),
    };
    let surface = take("z");
    if frame.bed.is_empty() && !surface.is_empty() && surface.len() == frame.depth.len() {
        frame.bed = surface
            .iter()
            .zip(&frame.depth)
            .map(|(z, d)| z - d)
            .collect();
    }
    Ok(frame)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> ParticleFrame {
        ParticleFrame {
            time: 1.25,
            step: 7,
            x: vec![500_000.125, 500_010.5],
            y: vec![4_100_000.25, 4_100_003.0],
            depth: vec![0.2, 1e-5],
            vx: vec![3.0, -0.5],
            vy: vec![4.0, 0.0],
            h: vec![0.06, 0.07],
            mass: vec![1.5, 2.5],
            bed: vec![12.0, 12.5],
        }
    }

    #[test]
    fn f64_clouds_read_back_to_the_bit() {
        let f = frame();
        let layout = CloudLayout::new(&FrameField::DEFAULT, Precision::F64, DVec2::new(5e5, 4e6));
        let bytes = encode(&layout.pack_frame(&f));
        let mut back = unpack_frame(&bytes, f.time).unwrap();
        back.step = f.step;
        assert_eq!(back, f);
    }

    #[test]
    fn f32_clouds_keep_positions_from_the_origin_to_f32_rounding() {
        let f = frame();
        let corner = DVec2::new(499_990.0, 4_099_990.0);
        let mut fields = FrameField::DEFAULT.to_vec();
        fields.retain(|&k| k != FrameField::Bed);
        fields.extend([FrameField::Surface, FrameField::Speed]);
        let layout = CloudLayout::new(&fields, Precision::F32, corner);
        let cloud = layout.pack_frame(&f);
        assert_eq!(cloud.point_stride, 4 * 9);
        let back = unpack_frame(&encode(&cloud), f.time).unwrap();
        for i in 0..2 {
            // x - origin is at most 21 m: f32 keeps it within 21 m x 2^-24.
            assert!((back.x[i] - f.x[i]).abs() <= 21.0 * f32::EPSILON as f64 / 2.0);
            assert_eq!(back.depth[i], f.depth[i] as f32 as f64);
            // The bed from the surface: within the surface's f32 rounding.
            assert!((back.bed[i] - f.bed[i]).abs() < 13.0 * f32::EPSILON as f64);
        }
        let (time, columns) = unpack(&encode(&cloud)).unwrap();
        assert_eq!(time, 1.25);
        assert_eq!(columns["speed"][0], 5.0);
    }

    #[test]
    fn a_cloud_that_does_not_divide_into_points_is_an_error() {
        let f = frame();
        let layout = CloudLayout::new(&FrameField::DEFAULT, Precision::F32, DVec2::ZERO);
        let mut cloud = layout.pack_frame(&f);
        cloud.point_stride = 7;
        let err = unpack_frame(&encode(&cloud), 1.0).unwrap_err();
        assert!(err.contains("not in points of 7"), "{err}");
        assert!(unpack_frame(b"\xff\xff\xff", 1.0).is_err());
    }
}
