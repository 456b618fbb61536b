//! The Python tools users read results with (the `mcap` reader with `jsonschema`, its
//! protobuf decoder and `cbor2`, `rasterio` with `numpy`, VTK's readers as ParaView has them, `xarray` with `netCDF4`), installed into one virtual environment under the target
//! folder on first use, however many tests ask at once. Set SWESPH_PYTHON to a Python
//! that has them to skip the install.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The packages, pinned: what the tests were written against.
const PACKAGES: [&str; 10] = [
    "mcap==1.6.0",
    "mcap-protobuf-support==0.6.0",
    "protobuf==7.37.1",
    "cbor2==6.3.0",
    "jsonschema==4.26.0",
    "rasterio==1.4.3",
    "numpy==2.4.6",
    "vtk==9.7.2",
    "xarray==2026.9.0",
    "netCDF4==1.7.6",
];
const IMPORTS: &str = "import mcap, mcap_protobuf, cbor2, jsonschema, rasterio, numpy, vtkmodules.vtkIOXML, xarray, netCDF4";

/// The Python with every package.
pub fn python() -> PathBuf {
    static PYTHON: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PYTHON.get_or_init(make).clone()
}

fn make() -> PathBuf {
    if let Ok(p) = std::env::var("SWESPH_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("py-tools");
    let python = venv.join("bin/python");
    let ready = |p: &Path| {
        Command::new(p)
            .args(["-c", IMPORTS])
            .status()
            .is_ok_and(|s| s.success())
    };
    if !ready(&python) {
        let made = Command::new("python3")
            .args(["-m", "venv", venv.to_str().unwrap()])
            .status()
            .expect("python3 runs");
        assert!(made.success(), "cannot create a virtual environment");
        let pip = Command::new(venv.join("bin/pip"))
            .args(["install", "--quiet"])
            .args(PACKAGES)
            .status()
            .expect("pip runs");
        assert!(pip.success(), "cannot install {PACKAGES:?}");
    }
    python
}

/// Runs the Python on `args` and reads the JSON it prints.
pub fn json(args: &[&std::ffi::OsStr]) -> serde_json::Value {
    let out = Command::new(python()).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}
