//! A recorded run as CSV: a frame's particles, the point gauges' series, the line gauges.

use std::fmt::Write as _;

use swesph_engine::record::{ParticleFrame, RunLog};

/// The fluid particles of a frame, columns `x,y,depth,vx,vy,h,mass,bed`, those the
/// log records. Numbers are written in Rust's shortest round-trip form, so equal states
/// give equal bytes.
pub fn frame_csv(frame: &ParticleFrame) -> String {
    let n = frame.x.len();
    let columns: Vec<(&str, &[f64])> = [
        ("x", &frame.x),
        ("y", &frame.y),
        ("depth", &frame.depth),
        ("vx", &frame.vx),
        ("vy", &frame.vy),
        ("h", &frame.h),
        ("mass", &frame.mass),
        ("bed", &frame.bed),
    ]
    .into_iter()
    .filter(|(_, values)| values.len() == n)
    .map(|(name, values)| (name, values.as_slice()))
    .collect();
    let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
    let mut out = names.join(",") + "\n";
    for i in 0..n {
        let row: Vec<String> = columns.iter().map(|(_, v)| v[i].to_string()).collect();
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The gauge series: columns `t`, the depth at each gauge under its name, then its
/// velocity as `<name>_vx` and `<name>_vy`.
pub fn gauges_csv(log: &RunLog) -> String {
    let mut out = String::from("t");
    for name in &log.gauge_names {
        write!(out, ",{name}").expect("writing to a String");
    }
    for name in &log.gauge_names {
        write!(out, ",{name}_vx,{name}_vy").expect("writing to a String");
    }
    out.push('\n');
    for sample in &log.gauges {
        write!(out, "{}", sample.time).expect("writing to a String");
        for d in &sample.depth {
            write!(out, ",{d}").expect("writing to a String");
        }
        for (vx, vy) in sample.vx.iter().zip(&sample.vy) {
            write!(out, ",{vx},{vy}").expect("writing to a String");
        }
        out.push('\n');
    }
    out
}

/// The line gauges in long form, one row per point and sample:
/// `t,line,x,y,depth,surface,vx,vy`, with the line by its name.
pub fn lines_csv(log: &RunLog) -> String {
    let mut out = String::from("t,line,x,y,depth,surface,vx,vy\n");
    for sample in &log.lines {
        let name = &log.line_names[sample.line as usize];
        for i in 0..sample.x.len() {
            writeln!(
                out,
                "{},{name},{},{},{},{},{},{}",
                sample.time,
                sample.x[i],
                sample.y[i],
                sample.depth[i],
                sample.surface[i],
                sample.vx[i],
                sample.vy[i]
            )
            .expect("writing to a String");
        }
    }
    out
}
