//! Files a run writes: VTU frames with a PVD index, diagnostics.csv, run.json.

pub mod probes;
pub mod snapshot;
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
        scalars.push((s.name(), &s.values));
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

/// One VTU frame of a phase's table (`bubbles_00012.vtu`): a point per
/// member at its `x [m]`, `y [m]` (, `z [m]`) columns, every other column
/// a point field named as in the CSV without its unit. Returns the file name.
pub fn write_table_frame(
    dir: &Path,
    phase: &str,
    index: u64,
    table: &sph_fluid::PhaseTable,
) -> std::io::Result<String> {
    let column = |name: &str| table.columns.iter().position(|c| c == name);
    let axes: Vec<Option<usize>> = ["x [m]", "y [m]", "z [m]"]
        .iter()
        .map(|c| column(c))
        .collect();
    let positions: Vec<[f64; 3]> = table
        .rows
        .iter()
        .map(|r| std::array::from_fn(|a| axes[a].map_or(0.0, |i| r[i])))
        .collect();
    let fields: Vec<(String, Vec<f64>)> = table
        .columns
        .iter()
        .enumerate()
        .filter(|(i, _)| !axes.contains(&Some(*i)))
        .map(|(i, c)| {
            let name = c
                .split(" [")
                .next()
                .unwrap_or(c)
                .split(" (")
                .next()
                .unwrap_or(c);
            (
                name.replace(' ', "_"),
                table.rows.iter().map(|r| r[i]).collect(),
            )
        })
        .collect();
    let frame = vtu::Frame {
        positions: &positions,
        vectors: Vec::new(),
        scalars: fields
            .iter()
            .map(|(n, v)| (n.as_str(), v.as_slice()))
            .collect(),
        integers: Vec::new(),
    };
    let name = format!("{phase}_{index:05}.vtu");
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

    /// Appends one row of already formatted `values`.
    pub fn row(&mut self, values: &[String]) -> std::io::Result<()> {
        writeln!(self.file, "{}", values.join(","))
    }

    /// Flushes the buffered rows to the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Formats a number for CSV with full round-trip precision.
pub fn num(x: Real) -> String {
    format!("{x:e}")
}

/// The particles a picture draws, in drawing order, and the two axes it
/// shows: in 2D all of them; in 3D a slab 1.5 dx thick across `view_axis`
/// (default y) at the domain's mid-plane, far side first. Pellets go on top.
fn drawn_particles<const D: usize>(
    fluid: &FluidSystem<D>,
    view_axis: Option<usize>,
) -> (Vec<usize>, usize, usize) {
    let p = &fluid.particles;
    let dx = fluid.config.spacing;
    let ([u, v], slab) = <sph_kernels::Space<D> as sph_kernels::Dim>::section_axes(view_axis);
    let mut chosen: Vec<usize> = (0..p.len()).collect();
    if let Some(a) = slab {
        let (lo, hi) = (fluid.config.domain.lo[a], fluid.config.domain.hi[a]);
        let centre = 0.5 * (lo + hi);
        let nearest = chosen
            .iter()
            .map(|&i| (p.position[i][a] - centre).abs())
            .fold(Real::INFINITY, Real::min);
        // 1.5 dx thick: a disordered bath still fills the picture.
        chosen.retain(|&i| (p.position[i][a] - centre).abs() <= nearest + 0.75 * dx);
        // Far side first, so the nearer particles are drawn over them.
        chosen.sort_by(|&i, &j| p.position[j][a].total_cmp(&p.position[i][a]));
    }
    // Pellets on top of the bath and walls (a stable sort keeps the depth order).
    chosen.sort_by_key(|&i| p.kind[i] == sph_fluid::ParticleKind::Rigid);
    (chosen, u, v)
}

/// The colour scale: as given, 0-25 % for the gas fraction (the paper's
/// plume pictures), else the finite values' range.
fn colour_range(given: Option<[f64; 2]>, field: &str, vals: &[f64]) -> (f64, f64) {
    let range = match given {
        Some([a, b]) => (a, b),
        // The paper's plume pictures: 0 to 25 % gas.
        None if field == sph_fluid::GAS_FRACTION_FIELD.name() => (0.0, 0.25),
        None => vals
            .iter()
            .filter(|x| x.is_finite())
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            }),
    };
    if range.0.is_finite() {
        range
    } else {
        (0.0, 1.0)
    }
}

/// The colour bar's label, with the unit.
fn field_label(field: &str) -> String {
    match field {
        "temperature" => "temperature (K)".to_owned(),
        "pressure" => "pressure (Pa)".to_owned(),
        "density" => "density (kg/m^3)".to_owned(),
        "speed" => "speed (m/s)".to_owned(),
        "gas_fraction" => "gas fraction".to_owned(),
        other => other.to_owned(),
    }
}

/// Draws `fluid` as a PNG picture coloured by `spec.field` into `path`
/// (3D: the mid-plane slab across `spec.view_axis`, 1.5 spacings thick).
/// `discs`: (centre, radius, fill, dot) of each bubble or fine, drawn over
/// the particles at its radius in order; 3D: a bubble's cut through the
/// slab's mid-plane, a dot (a fine) whole when its centre is in the slab.
pub fn write_snapshot<const D: usize>(
    path: &Path,
    fluid: &FluidSystem<D>,
    spec: &crate::scene::SnapshotSpec,
    default_field: &str,
    discs: &[(sph_fluid::Vector<D>, Real, [u8; 3], bool)],
) -> Result<(), String> {
    let p = &fluid.particles;
    let dx = fluid.config.spacing;
    let field = spec.field.as_deref().unwrap_or(default_field);
    let values = snapshot_values(fluid, field)?;
    let (chosen, u, v) = drawn_particles(fluid, spec.view_axis);
    let points: Vec<[f64; 2]> = chosen
        .iter()
        .map(|&i| [p.position[i][u], p.position[i][v]])
        .collect();
    let vals: Vec<f64> = chosen.iter().map(|&i| values[i]).collect();
    let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
    for x in &points {
        for k in 0..2 {
            lo[k] = lo[k].min(x[k] - dx);
            hi[k] = hi[k].max(x[k] + dx);
        }
    }
    let range = colour_range(spec.range, field, &vals);
    let label = field_label(field);
    let title = format!("{label}   t = {:.3} s", fluid.time);
    let colormap = spec
        .colormap
        .as_deref()
        .unwrap_or("blue_red")
        .parse::<snapshot::Colormap>()
        .map_err(|e| e.to_string())?;
    let (_, slab) = <sph_kernels::Space<D> as sph_kernels::Dim>::section_axes(spec.view_axis);
    let d = &fluid.config.domain;
    let centre = slab.map_or(0.0, |a| 0.5 * (d.lo[a] + d.hi[a]));
    let discs: Vec<snapshot::Disc> = discs
        .iter()
        .filter_map(|(x, r, fill, dot)| {
            // The bubble's cut through the slab's mid-plane; a dot whole
            // within the slab drawn (1.5 dx thick).
            let radius = match slab {
                Some(a) if *dot => {
                    if (x[a] - centre).abs() <= 0.75 * dx {
                        *r
                    } else {
                        0.0
                    }
                }
                Some(a) => {
                    let off = x[a] - centre;
                    (r * r - off * off).max(0.0).sqrt()
                }
                None => *r,
            };
            (radius > 0.0).then(|| snapshot::Disc {
                centre: [x[u], x[v]],
                radius,
                fill: *fill,
                outline: !*dot,
            })
        })
        .collect();
    let picture = snapshot::Snapshot {
        points: &points,
        values: &vals,
        order: None,
        lo,
        hi,
        particle_size: 1.25 * dx,
        range,
        colormap,
        title: &title,
        label: &label,
        width_px: spec.width,
        discs: &discs,
    };
    snapshot::write_png(path, &picture).map_err(|e| e.to_string())
}

/// Per-particle values of a snapshot field (NaN: no value, drawn grey).
fn snapshot_values<const D: usize>(
    fluid: &FluidSystem<D>,
    field: &str,
) -> Result<Vec<Real>, String> {
    let p = &fluid.particles;
    Ok(match field {
        "speed" => (0..p.len())
            .map(|a| match p.kind[a] {
                sph_fluid::ParticleKind::Fluid => p.velocity[a].norm(),
                _ => p.wall_velocity[a].norm(),
            })
            .collect(),
        "pressure" => p.pressure.clone(),
        "density" => p.density.clone(),
        "kind" => p.kind.iter().map(|&k| k as u8 as Real).collect(),
        "material" => p.material.iter().map(|&m| m as Real).collect(),
        name => {
            let carried = sph_fluid::FieldId::from_name(name).and_then(|id| p.scalar(id));
            match carried {
                // Walls and pellets hold no gas: grey, so the plumes stand out.
                Some(eps) if name == sph_fluid::GAS_FRACTION_FIELD.name() => (0..p.len())
                    .map(|a| if p.is_fluid(a) { eps[a] } else { Real::NAN })
                    .collect(),
                Some(v) => v.to_vec(),
                None => return Err(unknown_snapshot_field(p, name)),
            }
        }
    })
}

/// The error for a snapshot field the run does not carry.
fn unknown_snapshot_field<const D: usize>(p: &sph_fluid::Particles<D>, name: &str) -> String {
    let mut known: Vec<&str> = vec!["speed", "pressure", "density", "kind", "material"];
    known.extend(p.scalars.iter().map(|s| s.name()));
    format!(
        "snapshot field `{name}` is not carried by this run (known: {})",
        known.join(", ")
    )
}
