//! Files a run writes: VTU frames with a PVD index, diagnostics.csv, run.json.

pub mod vtu;

use sph_fluid::{FluidSystem, Real};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes frame `index` of `fluid` as `particles_<index>.vtu` in `dir`;
/// returns the file name. Fields: velocity, density, pressure, material, kind, id.
pub fn write_frame<const D: usize>(
    dir: &Path,
    index: u64,
    fluid: &FluidSystem<D>,
) -> std::io::Result<String> {
    let p = &fluid.particles;
    let pad = |v: &sph_fluid::Vector<D>| -> [f64; 3] {
        std::array::from_fn(|a| if a < D { v[a] } else { 0.0 })
    };
    let positions: Vec<[f64; 3]> = p.position.iter().map(pad).collect();
    let velocity: Vec<[f64; 3]> = p.velocity.iter().map(pad).collect();
    let material: Vec<i32> = p.material.iter().map(|&m| m as i32).collect();
    let kind: Vec<i32> = p.kind.iter().map(|&k| k as i32).collect();
    let id: Vec<i32> = p.id.iter().map(|&i| i as i32).collect();
    let mut scalars: Vec<(&str, &[f64])> = vec![("density", &p.density), ("pressure", &p.pressure)];
    for s in &p.scalars {
        scalars.push((s.name.as_str(), &s.values));
    }
    let frame = vtu::Frame {
        positions: &positions,
        vectors: vec![("velocity", &velocity)],
        scalars,
        integers: vec![("material", &material), ("kind", &kind), ("id", &id)],
    };
    let name = format!("particles_{index:05}.vtu");
    vtu::write_vtu(&dir.join(&name), &frame)?;
    Ok(name)
}

/// diagnostics.csv: one header row, then one row per diagnostics time.
pub struct DiagnosticsCsv {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
}

impl DiagnosticsCsv {
    /// Starts a new file with `columns` as header.
    pub fn create(path: &Path, columns: &[String]) -> std::io::Result<Self> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(file, "{}", columns.join(","))?;
        Ok(Self {
            path: path.to_owned(),
            file,
        })
    }

    /// Reopens after a resume, keeping the header and rows up to `last_step`
    /// (rows past the checkpoint are written again by the resumed run).
    pub fn resume(path: &Path, columns: &[String], last_step: u64) -> std::io::Result<Self> {
        let old = std::fs::read_to_string(path).unwrap_or_default();
        let mut kept = String::new();
        kept.push_str(&columns.join(","));
        kept.push('\n');
        for line in old.lines().skip(1) {
            let step: Option<u64> = line.split(',').next().and_then(|s| s.parse().ok());
            if step.is_some_and(|s| s <= last_step) {
                kept.push_str(line);
                kept.push('\n');
            }
        }
        let tmp = path.with_extension("csv.tmp");
        std::fs::write(&tmp, kept)?;
        std::fs::rename(&tmp, path)?;
        let file = std::io::BufWriter::new(std::fs::OpenOptions::new().append(true).open(path)?);
        Ok(Self {
            path: path.to_owned(),
            file,
        })
    }

    pub fn row(&mut self, values: &[String]) -> std::io::Result<()> {
        writeln!(self.file, "{}", values.join(","))
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Formats a number for CSV with full round-trip precision.
pub fn num(x: Real) -> String {
    format!("{x:e}")
}
