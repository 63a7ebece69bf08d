//! Helpers shared by the cases: building a scene from TOML text, stepping to a time.

use pyro_driver::Scheme;
use pyro_driver::scene::LoadedScene;
use std::path::Path;

/// Builds the composition of a scene given as TOML text.
pub fn composition<const D: usize>(toml: &str, name: &str) -> Result<Scheme<D>, String>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let loaded = LoadedScene::from_str(toml, Path::new(name)).map_err(|e| e.to_string())?;
    pyro_driver::compiled::scheme::<D>(&loaded).map_err(|e| e.to_string())
}

/// The scene with plain eq 3 (no density diffusion) unless it names a
/// diffusion: the cases that check the base scheme (channel flows, Taylor-Green,
/// conservation, the hydrostatic column) state it, since the scene default is
/// Fourtakas diffusion.
pub fn plain_continuity(toml: &str) -> String {
    if toml.contains("density_diffusion") {
        return toml.to_owned();
    }
    let key = "density_diffusion = { kind = \"none\" }\n";
    match toml.find("[physics]\n") {
        Some(i) => {
            let at = i + "[physics]\n".len();
            format!("{}{key}{}", &toml[..at], &toml[at..])
        }
        None => format!("{toml}\n[physics]\n{key}"),
    }
}

/// The scene with `kernel` in its `[particles]` table (the scene builders
/// here leave the default, the cubic spline).
pub fn with_kernel(toml: &str, kernel: &str) -> String {
    toml.replacen(
        "[particles]\n",
        &format!("[particles]\nkernel = \"{kernel}\"\n"),
        1,
    )
}

/// The thickness of a wall that holds every layer a fluid particle's
/// kernel reaches from about dx / 2 off its face (sph_fluid::walls:
/// ceil(2h/dx + 1/4) - 1 layers), and at least three, m.
pub fn wall_thickness(smoothing_ratio: f64, dx: f64) -> f64 {
    ((2.0 * smoothing_ratio + 0.25).ceil() - 1.0).max(3.0) * dx
}

/// Builds the composition of a scene given as TOML text and evaluates its
/// initial rates: ready to step.
pub fn initialised<const D: usize>(toml: &str, name: &str) -> Result<Scheme<D>, String>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let mut sim = composition::<D>(toml, name)?;
    pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
    Ok(sim)
}

/// Steps until `t`, calling `each` after every step.
pub fn run_until<const D: usize>(
    sim: &mut Scheme<D>,
    t: f64,
    mut each: impl FnMut(&Scheme<D>),
) -> Result<(), String> {
    while sim.fluid.time < t {
        pyro_driver::compiled::step(sim).map_err(|e| e.to_string())?;
        each(sim);
    }
    Ok(())
}

/// The head of a quasi-1D conduction-only scene (2D, periodic across with a
/// width of 8 dx, flow off, heat on, step `dt_max`) spanning x in
/// [x_lo, x_hi]; the case appends its materials, blocks and walls.
pub fn conduction_strip(
    name: &str,
    x_lo: f64,
    x_hi: f64,
    dx: f64,
    t_end: f64,
    dt_max: f64,
) -> String {
    format!(
        "name = \"{name}\"\ndimension = 2\n[domain]\nlo = [{x_lo}, 0.0]\nhi = [{x_hi}, {ly}]\nperiodic = [false, true]\n\
         [particles]\nspacing = {dx}\n[physics]\nflow = false\n[heat]\n[time]\nend = {t_end}\ndt_max = {dt_max}\n",
        ly = 8.0 * dx
    )
}

/// A material "m" of unit density, conductivity and heat capacity
/// (alpha = 1 m^2/s; sound speed 1 m/s, for conduction-only runs) filling
/// the block [0, x_hi] x [0, ly] at `temperature`: the TOML of the
/// conduction cases.
pub fn unit_conductor(x_hi: f64, ly: f64, temperature: f64) -> String {
    format!(
        "[[material]]\nname = \"m\"\ndensity = 1.0\nsound_speed = 1.0\nconductivity = 1.0\nheat_capacity = 1.0\n\
         [[fluid_block]]\nmaterial = \"m\"\nlo = [0.0, 0.0]\nhi = [{x_hi}, {ly}]\ntemperature = {temperature}\n"
    )
}

/// Linear interpolation in a monotone table (clamped at the ends).
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let f = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + f * (ys[i] - ys[i - 1]);
        }
    }
    ys[ys.len() - 1]
}

/// A 2D open tank of `width` holding a still bath of `depth` (density
/// `rho_f`, viscosity `mu`, sound speed `c0`) and one pellet of density
/// `rho_p` given by `pellet` (the body of a `[[pellet]]` table, material
/// and all but `material`), at h/dx = `smoothing_ratio`. Fourtakas density
/// diffusion (still baths need it on long runs).
#[allow(clippy::too_many_arguments)]
pub fn pellet_tank_2d(
    name: &str,
    dx: f64,
    width: f64,
    depth: f64,
    bath: (f64, f64, f64),
    rho_p: f64,
    pellet: &str,
    t_end: f64,
    smoothing_ratio: f64,
) -> String {
    pellet_tank(
        2,
        name,
        dx,
        (width, depth),
        bath,
        rho_p,
        pellet,
        (t_end, smoothing_ratio),
    )
}

/// The 3D analogue of `pellet_tank_2d`: a square tank `width` wide, a
/// bath `depth` deep (gravity along -z).
#[allow(clippy::too_many_arguments)]
pub fn pellet_tank_3d(
    name: &str,
    dx: f64,
    width: f64,
    depth: f64,
    bath: (f64, f64, f64),
    rho_p: f64,
    pellet: &str,
    t_end: f64,
    smoothing_ratio: f64,
) -> String {
    pellet_tank(
        3,
        name,
        dx,
        (width, depth),
        bath,
        rho_p,
        pellet,
        (t_end, smoothing_ratio),
    )
}

/// Both tanks: the horizontal axes `width` wide, the last axis vertical.
#[allow(clippy::too_many_arguments)]
fn pellet_tank(
    dim: usize,
    name: &str,
    dx: f64,
    (width, depth): (f64, f64),
    (rho_f, mu, c0): (f64, f64, f64),
    rho_p: f64,
    pellet: &str,
    (t_end, smoothing_ratio): (f64, f64),
) -> String {
    let vector = |horizontal: f64, vertical: f64| {
        let mut v = vec![format!("{horizontal:?}"); dim - 1];
        v.push(format!("{vertical:?}"));
        format!("[{}]", v.join(", "))
    };
    let (zero, gravity) = (vector(0.0, 0.0), vector(0.0, -9.81));
    let (bath_hi, tank_hi) = (vector(width, depth), vector(width, 1.4 * depth));
    format!(
        r#"name = "{name}"
dimension = {dim}
[particles]
spacing = {dx}
smoothing_ratio = {smoothing_ratio}
[physics]
gravity = {gravity}
density_diffusion = {{ kind = "fourtakas", delta = 0.1 }}
[time]
end = {t_end}
cfl = 0.4
[[material]]
name = "bath"
density = {rho_f}
viscosity = {mu}
sound_speed = {c0}
[[material]]
name = "pellet"
density = {rho_p}
sound_speed = {c0}
[[fluid_block]]
material = "bath"
lo = {zero}
hi = {bath_hi}
[tank]
lo = {zero}
hi = {tank_hi}
[[pellet]]
material = "pellet"
{pellet}
"#
    )
}

/// Pellet `k`'s body, cloned.
pub fn pellet_body<const D: usize>(sim: &Scheme<D>, k: usize) -> Option<rigid_pellets::RigidBody<D>>
where
    sph_kernels::Space<D>: rigid_pellets::RigidDim<D>,
{
    sim.get::<rigid_pellets::PelletPhase<D>>()?
        .bodies
        .get(k)
        .cloned()
}

#[cfg(test)]
mod tests {
    #[test]
    fn interp_is_linear_and_clamped() {
        let (x, y) = ([0.0, 1.0, 3.0], [0.0, 2.0, 0.0]);
        assert_eq!(super::interp(&x, &y, 0.5), 1.0);
        assert_eq!(super::interp(&x, &y, 2.0), 1.0);
        assert_eq!(super::interp(&x, &y, -1.0), 0.0);
        assert_eq!(super::interp(&x, &y, 9.0), 0.0);
    }
}
