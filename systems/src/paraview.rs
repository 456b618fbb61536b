//! A recorded run for ParaView: each frame's fluid columns as VTK PolyData (`.vtp`, a
//! vertex per column), the frames as one `.pvd` series with their times, the bed as a
//! structured grid (`.vts`) and the walls' outlines as lines (`.vtp`), in one pass over
//! the log. Files are VTK XML with binary (base64) arrays, written by `vtkio`.

use std::fmt::Write as _;

use anyhow::{Context, Result};
use glam::DVec2;
use swesph_engine::record::{ParticleFrame, RunLog};
use swesph_engine::scene::{BuiltBed, FrameField, Scene};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, Extent, PolyDataPiece, StructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

/// One file of the export: its path relative to the export's folder and its bytes.
pub struct VtkFile {
    /// Relative path (`frames/frame_0000.vtp`, `run.pvd`, ...).
    pub name: String,
    /// What it holds.
    pub bytes: Vec<u8>,
}

/// The export of `log`: a `.vtp` per frame under `frames/`, `run.pvd` listing them with
/// their times, and, where the recorded scene has them, `bed.vts` and `walls.vtp` (the
/// walls where they were spawned; moving walls and gates are not followed in time).
pub fn export(log: &RunLog, scene: Option<&Scene>, bed: Option<&BuiltBed>) -> Result<Vec<VtkFile>> {
    let needs = [FrameField::Depth, FrameField::Velocity, FrameField::Bed];
    log.require("replay --vtk", &needs)
        .map_err(anyhow::Error::msg)?;
    let mut files = Vec::with_capacity(log.frames.len() + 3);
    let mut series = Vec::with_capacity(log.frames.len());
    for (i, frame) in log.frames.iter().enumerate() {
        let name = format!("frames/frame_{i:04}.vtp");
        series.push((frame.time, name.clone()));
        files.push(VtkFile {
            bytes: xml(frame_data(frame))?,
            name,
        });
    }
    files.push(VtkFile {
        name: "run.pvd".into(),
        bytes: pvd(&series).into_bytes(),
    });
    if let Some(bed) = bed {
        files.push(VtkFile {
            name: "bed.vts".into(),
            bytes: xml(bed_data(bed))?,
        });
    }
    if let Some(scene) = scene.filter(|s| !s.wall_pieces().is_empty()) {
        files.push(VtkFile {
            name: "walls.vtp".into(),
            bytes: xml(wall_data(scene))?,
        });
    }
    Ok(files)
}

/// `data` as a VTK XML file.
fn xml(data: DataSet) -> Result<Vec<u8>> {
    let vtk = Vtk {
        version: Version::new(),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        data,
        file_path: None,
    };
    let mut bytes = Vec::new();
    vtk.write_xml(&mut bytes).context("cannot write VTK XML")?;
    Ok(bytes)
}

/// A point array of `components` per point.
fn array(name: &str, components: u32, values: Vec<f64>) -> Attribute {
    Attribute::generic(name, components).with_data(values)
}

/// The columns of a frame at (x, y, surface), a vertex each, with their fields.
fn frame_data(frame: &ParticleFrame) -> DataSet {
    let n = frame.x.len();
    let surface: Vec<f64> = (0..n).map(|i| frame.depth[i] + frame.bed[i]).collect();
    let points: Vec<f64> = (0..n)
        .flat_map(|i| [frame.x[i], frame.y[i], surface[i]])
        .collect();
    let velocity: Vec<f64> = (0..n)
        .flat_map(|i| [frame.vx[i], frame.vy[i], 0.0])
        .collect();
    let speed: Vec<f64> = (0..n)
        .map(|i| DVec2::new(frame.vx[i], frame.vy[i]).length())
        .collect();
    let mut point = vec![
        array("depth", 1, frame.depth.clone()),
        array("surface", 1, surface),
        array("velocity", 3, velocity),
        array("speed", 1, speed),
    ];
    // Where the log records them.
    for (name, values) in [("h", &frame.h), ("mass", &frame.mass)] {
        if values.len() == n {
            point.push(array(name, 1, values.clone()));
        }
    }
    point.push(array("bed", 1, frame.bed.clone()));
    DataSet::inline(PolyDataPiece {
        points: points.into(),
        verts: Some(cells((0..n).map(|i| vec![i as u64]))),
        lines: None,
        polys: None,
        strips: None,
        data: Attributes {
            point,
            cell: Vec::new(),
        },
    })
}

/// Cells of the given point lists.
fn cells(lists: impl Iterator<Item = Vec<u64>>) -> VertexNumbers {
    let (mut connectivity, mut offsets) = (Vec::new(), Vec::new());
    for list in lists {
        connectivity.extend(list);
        offsets.push(connectivity.len() as u64);
    }
    VertexNumbers::XML {
        connectivity,
        offsets,
    }
}

/// The bed particles' grid at (x, y, b), with b and Manning's n.
fn bed_data(bed: &BuiltBed) -> DataSet {
    let g = &bed.grid;
    let points: Vec<f64> = (0..g.nx * g.ny)
        .flat_map(|k| {
            let p = g.position(k);
            [p.x, p.y, bed.elevation[k]]
        })
        .collect();
    let extent = |n: usize| 0..=(n as i32 - 1);
    DataSet::inline(StructuredGridPiece {
        extent: Extent::Ranges([extent(g.nx), extent(g.ny), 0..=0]),
        points: points.into(),
        data: Attributes {
            point: vec![
                array("elevation", 1, bed.elevation.clone()),
                array("manning", 1, bed.manning.clone()),
            ],
            cell: Vec::new(),
        },
    })
}

/// Every wall piece's outlines, closed, as lines at z = 0, with the piece's index.
fn wall_data(scene: &Scene) -> DataSet {
    let (mut points, mut lines, mut piece) = (Vec::new(), Vec::new(), Vec::new());
    for (k, (shape, _)) in scene.wall_pieces().into_iter().enumerate() {
        for outline in shape.outlines() {
            let first = (points.len() / 3) as u64;
            points.extend(outline.iter().flat_map(|p| [p.x, p.y, 0.0]));
            let count = outline.len() as u64;
            lines.push((first..first + count).chain([first]).collect());
            piece.push(k as f64);
        }
    }
    DataSet::inline(PolyDataPiece {
        points: points.into(),
        verts: None,
        lines: Some(cells(lines.into_iter())),
        polys: None,
        strips: None,
        data: Attributes {
            point: Vec::new(),
            cell: vec![array("piece", 1, piece)],
        },
    })
}

/// A ParaView collection of `files` at their times.
fn pvd(files: &[(f64, String)]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (time, file) in files {
        writeln!(
            out,
            "    <DataSet timestep=\"{time}\" part=\"0\" file=\"{file}\"/>"
        )
        .expect("writing to a String");
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    out
}
