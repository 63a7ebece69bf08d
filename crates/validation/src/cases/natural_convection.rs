//! Thermal buoyancy: the differentially heated square cavity of de Vahl
//! Davis (1983), Int. J. Numer. Meth. Fluids 3:249 (docs/references.md,
//! "Heat"). A square of side L, the left wall held at T_h, the right at
//! T_c, top and bottom insulated, no-slip walls, Pr = nu / alpha = 0.71,
//! Ra = g beta (T_h - T_c) L^3 / (nu alpha). His benchmark mean Nusselt
//! numbers: 2.243 at Ra = 1e4, 4.519 at Ra = 1e5.
//!
//! The Nusselt number is measured from the whole cavity: at steady state
//! the heat flowing across every vertical line, Q = int (rho c_p u T -
//! k dT/dx) dy, is the same, and averaging it over x gives
//! Nu = Q / (k dT) = 1 + int int u (T - T_ref) dA / (alpha dT L), the
//! SPH sum over the fluid particles of V_a u_x,a (T_a - T_ref) (the wall
//! temperatures close the conductive part). It is averaged over the last
//! fifth of a run of 0.3 diffusion times L^2 / alpha (the Nusselt number
//! at 80 % of the run is in the note, to show it has settled).
//!
//! Units: L = 0.1 m, alpha = 1e-3 m^2/s, dT = 10 K. The model is the
//! Boussinesq body force, as is the benchmark, so the size of beta dT does
//! not enter the comparison; only g beta dT = Ra nu alpha / L^3 does. g sets
//! the hydrostatic column, and with it c0 = 10 sqrt(g L) (a 1 % numerical
//! compression) and the step count, which grows as 1 / sqrt(beta dT):
//! beta dT = 0.1 (g = 71 m/s^2 at Ra 1e4). The Mach number stays below
//! 0.01 (de Vahl Davis's largest speed is 19.6 alpha / L = 0.2 m/s at
//! Ra 1e4).
//! Tolerance: the issue's 5 %.
//!
//! Rungs: h = 1.3 dx (the default) at L/dx = 30 in the quick ladder; in
//! the full ladder L/dx = 30 and 45 at h = 1.3 dx and h = 2 dx (Wendland
//! C2, the walls as thick as its support), and at Ra 1e5 L/dx 60 at
//! h = 1.3 dx and 45 at 2 dx (below).
//!
//! History (all at Ra 1e4, L/dx = 30, h = 1.3 dx unless said): Nu = 1.27
//! before the hydrostatic split reached closed boxes; 1.75 (1.83 at
//! L/dx 45) with it; 1.86 (1.93) once the held walls showed the bath their
//! mirrored temperature (they had been a thermal resistance ~0.56 dx
//! thick, case `heat_held_walls`); 2.14 since the closed box's reference
//! takes out the whole column with no ramp (sph_fluid::hydrostatic: the
//! 10 % of the column and the ramp's departure from it under the lid had
//! stayed in the pair term's pressure and stiffened the particle
//! arrangement). At h = 2 dx: 2.184 before the closed box's new
//! reference, 2.228 after. At L/dx = 45 now: 2.126 at h = 1.3 dx (5.2 %
//! low: that row fails) and 2.205 at 2 dx (1.7 %): the error does not
//! shrink from 30 to 45. What did not help (measured
//! before the mirror): the isotropic viscous operator, shifting, Morris's
//! operator, density diffusion off, the wall extrapolation with the
//! buoyancy in its hydrostatic part, c0 from 5 to 20 sqrt(g L) at Ra 1e3.
//! The mid-line speeds in the note are still low: 14.4 and 17.2 alpha/L
//! at h = 1.3 dx, 15.5 and 18.7 at 2 dx, against 16.18 and 19.62.
//!
//! The open bath (`natural_convection_open_2d`, full ladder): the same
//! square of liquid with no lid, the side walls carried on 0.3 L above
//! the surface, insulated. A free surface is the paper's bath (slag
//! chilled by cold pellets), and it runs the default hydrostatic split:
//! theta = 0.98 (1 - beta (T_h - T_ref)) = 0.931 here, and the 16 h ramp
//! under the surface, so p' keeps (1 - theta) rho g depth and up to
//! 0.21 x 16 theta rho g h in the ramp, where the closed box takes out
//! the whole column. No
//! published benchmark was found, so the reference is a grid solution
//! with a flat, stress-free, insulated top (`python3
//! scripts/open_cavity.py`: stream function and vorticity, second order,
//! Richardson-extrapolated from 40, 80 and 160 cells; with a no-slip lid
//! the same script gives 2.2449, against de Vahl Davis's 2.243 and
//! Hortmann, Peric and Scheuerer's (1990) 2.24475): Nu = 2.434. The flat
//! top stands for the SPH surface, which tilts by an estimated 8e-3 L
//! (0.2 dx at L/dx 30) under the pressure that drives the surface flow.
//! Measured (2026-12-25, Ra 1e4): Nu 2.056, 2.139 and 2.138 at L/dx 30
//! and 45 (h = 1.3 dx) and 30 (h = 2 dx): 15.5, 12.1 and 12.1 % low, all
//! three rows fail (1.880, 2.002, 2.103 with the split's ramp of before,
//! which left 4 h of column in p'). With that ramp about half of the
//! deficit was what the split left in p'; the rest, ~9 % at both h, comes
//! with the free surface: its top row crowds, and near the surface the
//! flow looks like the lidded cavity's, the lattice's yield stress that
//! case `inclined_film_2d` measures in its simplest form. The temporary
//! builds and the profiles behind this are in docs/references.md
//! ("Natural convection in an open bath").
//!
//! Two more rows put the grid solution's own top on the same square: a
//! flat lid that exerts no shear (`wall_condition = "free_slip"`), at
//! L/dx 30 and h = 1.3 and 2 dx, the corner blocks above the side walls
//! left no-slip. Measured (2026-12-25): Nu 2.3300 (4.3 % low, as the
//! no-slip lid's row is 4.6 % low at this h) and 2.4297 (0.18 %): the
//! reference and SPH's stress-free wall agree, and the open bath's deficit
//! is the free surface's, 12 % at both h.
//!
//! Ra 1e5 (de Vahl Davis: Nu 4.519, u_max 34.73, v_max 68.59 alpha/L),
//! full ladder, one rung: L/dx 60 at h = 1.3 dx, the thermal boundary
//! layers ~6.6 dx thick. g is ten times Ra 1e4's at the same beta dT, so
//! c0 and the step count are sqrt(10) times larger. Measured (2026-12-25,
//! 470,125 steps, 46 min on the shared 2 cores): Nu 4.2842, 5.2 % low (the
//! row fails, as the Ra 1e4 row at L/dx 45 and this h does by the same
//! 5.2 %); at 80 % of the run 4.2759, so it has settled; u_max 29.57 and
//! v_max 61.42 alpha/L, 15 % and 10 % low. A second rung at L/dx 45,
//! h = 2 dx (Wendland C2): Nu 4.5369, **0.40 %** high (passes; 229,311
//! steps, 556 s), u_max 32.29 and v_max 66.43 alpha/L (7 % and 3 % low).

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// The differentially heated cavity against de Vahl Davis's Nusselt numbers.
pub const CASE: Case = Case {
    name: "natural_convection_cavity_2d",
    order: None,
    full_only: false,
    run,
};

/// The same square bath with no lid, a free surface, against a grid
/// solution with a flat stress-free top (`scripts/open_cavity.py`); and
/// under that top itself, a free-slip lid.
pub const OPEN: Case = Case {
    name: "natural_convection_open_2d",
    order: None,
    full_only: true,
    run: run_open,
};

const METRIC: &str = "|Nu - Nu_dVD| / Nu_dVD (mean Nusselt number)";
const METRIC_OPEN: &str =
    "|Nu - Nu_grid| / Nu_grid (mean Nusselt number, grid solution with a stress-free top)";
const TOLERANCE: f64 = 0.05;

/// One cavity run: the Rayleigh number, the reference Nusselt number and
/// mid-line speeds (alpha / L), particles per side, h / dx, and what
/// closes the top.
#[derive(Clone, Copy)]
struct Rung {
    ra: f64,
    reference: Reference,
    per_side: f64,
    smoothing_ratio: f64,
    top: Top,
}

/// What closes the cavity's top.
#[derive(Clone, Copy, PartialEq)]
enum Top {
    /// De Vahl Davis's no-slip lid.
    Lid,
    /// A flat lid that exerts no shear (`wall_condition = "free_slip"`):
    /// the grid solution's top as it is written.
    FreeSlipLid,
    /// No lid: a free surface.
    Open,
}

/// A reference solution: mean Nusselt number, the largest |u| on x = L/2
/// and the largest |v| on y = L/2, in alpha / L.
#[derive(Clone, Copy)]
struct Reference {
    nusselt: f64,
    u_mid: f64,
    v_mid: f64,
}

/// de Vahl Davis (1983) at Ra 1e4.
const DE_VAHL_DAVIS_1E4: Reference = Reference {
    nusselt: 2.243,
    u_mid: 16.18,
    v_mid: 19.62,
};

/// The flat stress-free top at Ra 1e4 (`python3 scripts/open_cavity.py`:
/// 2.4280, 2.4319, 2.4332 on 40, 80, 160 cells, extrapolated 2.4338 at an
/// observed order of 1.6; the same script's no-slip lid gives 2.2449,
/// against de Vahl Davis's 2.243 and Hortmann, Peric and Scheuerer's
/// (1990) 2.24475). The speeds (parabolic peaks, extrapolated): 22.01 on
/// the surface and 21.36; the lid's 16.18 and 19.63 against 16.178 and
/// 19.617.
const OPEN_TOP_1E4: Reference = Reference {
    nusselt: 2.434,
    u_mid: 22.01,
    v_mid: 21.36,
};

/// de Vahl Davis (1983) at Ra 1e5.
const DE_VAHL_DAVIS_1E5: Reference = Reference {
    nusselt: 4.519,
    u_mid: 34.73,
    v_mid: 68.59,
};

fn run(quick: bool) -> Vec<Row> {
    let rung = |per_side, smoothing_ratio| Rung {
        ra: 1e4,
        reference: DE_VAHL_DAVIS_1E4,
        per_side,
        smoothing_ratio,
        top: Top::Lid,
    };
    let rungs = if quick {
        vec![rung(30.0, 1.3)]
    } else {
        // Ra 1e5: the thermal boundary layers are ~L / (2 Nu) ~ 0.11 L
        // thick, 6.6 dx at L/dx = 60, 5 dx at 45.
        let ra_1e5 = |per_side, smoothing_ratio| Rung {
            ra: 1e5,
            reference: DE_VAHL_DAVIS_1E5,
            ..rung(per_side, smoothing_ratio)
        };
        vec![
            rung(30.0, 1.3),
            rung(45.0, 1.3),
            rung(30.0, 2.0),
            rung(45.0, 2.0),
            ra_1e5(60.0, 1.3),
            ra_1e5(45.0, 2.0),
        ]
    };
    rungs.into_iter().map(cavity).collect()
}

fn run_open(_quick: bool) -> Vec<Row> {
    let rung = |per_side, smoothing_ratio, top| Rung {
        ra: 1e4,
        reference: OPEN_TOP_1E4,
        per_side,
        smoothing_ratio,
        top,
    };
    // Full ladder only: every free-surface rung fails (module
    // documentation); the flat free-slip lid, the grid solution's own
    // top, is the check that the reference and the stress-free wall agree.
    [
        rung(30.0, 1.3, Top::Open),
        rung(45.0, 1.3, Top::Open),
        rung(30.0, 2.0, Top::Open),
        rung(30.0, 1.3, Top::FreeSlipLid),
        rung(30.0, 2.0, Top::FreeSlipLid),
    ]
    .into_iter()
    .map(cavity)
    .collect()
}

fn cavity(rung: Rung) -> Row {
    let Rung {
        ra,
        reference,
        per_side,
        smoothing_ratio,
        top,
    } = rung;
    let (name, metric) = match top {
        Top::Lid => (CASE.name, METRIC),
        Top::FreeSlipLid | Top::Open => (OPEN.name, METRIC_OPEN),
    };
    let nu_ref = reference.nusselt;
    let l = 0.1;
    let dx = l / per_side;
    let (alpha, pr) = (1e-3, 0.71);
    let (rho, cp) = (1000.0, 1000.0);
    let nu = pr * alpha;
    let (t_hot, t_cold) = (1005.0, 995.0);
    let t_ref = 0.5 * (t_hot + t_cold);
    let dt_wall = t_hot - t_cold;
    let beta = 0.1 / dt_wall;
    let g = ra * nu * alpha / (beta * dt_wall * l.powi(3));
    let c0 = 10.0 * (g * l).sqrt();
    let t_end = 0.3 * l * l / alpha;
    let t_avg = 0.8 * t_end;
    let layers = util::wall_thickness(smoothing_ratio, dx);
    // The lid, or for the open bath the side walls carried on, insulated,
    // 0.3 L above the surface (which tilts by ~0.2 dx).
    let (top_walls, described) = match top {
        Top::Open => (
            format!(
                "[[wall]]\nlo = [-{layers}, {l}]\nhi = [0.0, {t}]\n\
                 [[wall]]\nlo = [{l}, {l}]\nhi = [{r}, {t}]\n",
                t = 1.3 * l,
                r = l + layers,
            ),
            "free surface",
        ),
        Top::Lid => (
            format!(
                "[[wall]]\nlo = [-{layers}, {l}]\nhi = [{r}, {r}]\n",
                r = l + layers
            ),
            "no-slip lid",
        ),
        // Free-slip over the square only: the corner blocks above the side
        // walls stay no-slip (insulated, as the lid's corners are), so the
        // side walls shear the bath up to the corner, as the grid's do.
        Top::FreeSlipLid => (
            format!(
                "[[wall]]\nlo = [0.0, {l}]\nhi = [{l}, {r}]\nwall_condition = \"free_slip\"\n\
                 [[wall]]\nlo = [-{layers}, {l}]\nhi = [0.0, {r}]\n\
                 [[wall]]\nlo = [{l}, {l}]\nhi = [{r}, {r}]\n",
                r = l + layers
            ),
            "free-slip lid",
        ),
    };
    let src = format!(
        r#"name = "cavity"
dimension = 2
[particles]
spacing = {dx}
smoothing_ratio = {smoothing_ratio}
[physics]
gravity = [0.0, -{g}]
[time]
end = {t_end}
[heat]
reference_temperature = {t_ref}
[[material]]
name = "fluid"
density = {rho}
viscosity = {mu}
sound_speed = {c0}
conductivity = {k}
heat_capacity = {cp}
thermal_expansion = {beta}
[[fluid_block]]
material = "fluid"
lo = [0.0, 0.0]
hi = [{l}, {l}]
temperature = {t_ref}
[[wall]]
lo = [-{layers}, 0.0]
hi = [0.0, {l}]
temperature = {t_hot}
[[wall]]
lo = [{l}, 0.0]
hi = [{lr}, {l}]
temperature = {t_cold}
[[wall]]
lo = [-{layers}, -{layers}]
hi = [{lr}, 0.0]
{top_walls}"#,
        mu = nu * rho,
        k = alpha * rho * cp,
        lr = l + layers,
    );
    let res = format!("Ra = {ra:.0e}, L/dx = {per_side}, h = {smoothing_ratio} dx, {described}");
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(&src, "cavity.toml") {
        Ok(s) => s,
        Err(e) => return failed(name, dx, metric, TOLERANCE, format!("{res}: {e}")),
    };
    let nusselt = |sim: &pyro_driver::Scheme<2>| -> f64 {
        let p = &sim.fluid.particles;
        let Some(t) = p.scalar(sph_fluid::heat::TEMPERATURE) else {
            return f64::NAN;
        };
        let flux: f64 = (0..p.len())
            .filter(|&a| p.kind[a] == sph_fluid::ParticleKind::Fluid)
            .map(|a| p.mass[a] / p.density[a] * p.velocity[a][0] * (t[a] - t_ref))
            .sum();
        1.0 + flux / (alpha * dt_wall * l)
    };
    let (mut sum, mut n, mut k) = (0.0, 0usize, 0u64);
    let mut early = f64::NAN;
    let r = util::run_until(&mut sim, t_end, |sim| {
        k += 1;
        if sim.fluid.time < t_avg || !k.is_multiple_of(5) {
            return;
        }
        let nu_now = nusselt(sim);
        if n == 0 {
            early = nu_now;
        }
        sum += nu_now;
        n += 1;
    });
    if let Err(e) = r {
        return failed(name, dx, metric, TOLERANCE, format!("{res}: {e}"));
    }
    let measured = sum / n.max(1) as f64;
    // The flow's strength against the reference's: the largest horizontal
    // speed on the vertical mid-line and the largest vertical speed on the
    // horizontal one, from the fluid particles within dx / 2 of each line
    // at the end.
    let (u_mid, v_mid) = {
        let p = &sim.fluid.particles;
        let fluid = (0..p.len()).filter(|&a| p.kind[a] == sph_fluid::ParticleKind::Fluid);
        let on = |a: usize, axis: usize| (p.position[a][axis] - 0.5 * l).abs() < 0.5 * dx;
        let largest = |along: usize, component: usize| {
            fluid
                .clone()
                .filter(|&a| on(a, along))
                .map(|a| p.velocity[a][component].abs())
                .fold(0.0, f64::max)
                * l
                / alpha
        };
        (largest(0, 0), largest(1, 1))
    };
    row(
        name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        metric,
        (measured - nu_ref).abs() / nu_ref,
        TOLERANCE,
        format!(
            "{res}: Nu = {measured:.4} vs {nu_ref} (mean of {n} samples over t {t_avg:.2}-{t_end:.2} s; \
             Nu at {t_avg:.2} s: {early:.4}); largest |u| on x = L/2 {u_mid:.2} alpha/L ({}), \
             |v| on y = L/2 {v_mid:.2} ({}); beta dT = {:.2e}",
            reference.u_mid,
            reference.v_mid,
            beta * dt_wall
        ),
    )
}
