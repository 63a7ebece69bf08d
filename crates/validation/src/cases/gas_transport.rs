//! The continuum gas model's transport (docs/references.md,
//! "Continuum gas"), through the whole driver:
//!
//! - closed box, no source, no venting, sloshing bath: the gas in the bath
//!   is constant to round-off (the pairwise fluxes are antisymmetric);
//! - Kynch: uniform eps0 in a still bath with a constant slip u_s vents at
//!   eps0 u_s A until t = D / u_s: V(t) = eps0 u_s A min(t, D / u_s);
//! - swelling (eq 10): gas added to a still bath raises its level by the
//!   gas volume over the bath's area.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use pyro_driver::Scheme;
use std::time::Instant;

/// Gas in a closed, sloshing box constant to round-off.
pub const CASE_CLOSED: Case = Case {
    name: "gas_closed_box_2d",
    order: None,
    full_only: false,
    run: run_closed,
};

/// Kynch venting of uniform gas at a constant slip.
pub const CASE_KYNCH: Case = Case {
    name: "gas_kynch_vent_2d",
    order: None,
    full_only: false,
    run: run_kynch,
};

/// The bath level rising by the added gas volume (eq 10).
pub const CASE_LEVEL: Case = Case {
    name: "gas_swelling_level_2d",
    order: None,
    full_only: false,
    run: run_level,
};

/// A named total of the composition's `diagnostics.csv` columns.
pub fn total<const D: usize>(sim: &Scheme<D>, name: &str) -> f64 {
    sim.model_diagnostics()
        .into_iter()
        .find(|(n, _)| n.starts_with(name))
        .map_or(f64::NAN, |(_, v)| v)
}

/// A 2D slag bath (2800 kg/m^3, viscosity `mu`, sound speed `c0`, no tension)
/// filling [0, block] of a tank [0, tank], Fourtakas density diffusion, run
/// to `end`. `gas` holds the [gas] table and any [[gas_source]]; `block`
/// keys may follow in `block_keys`, and `tank_keys` in the tank.
#[allow(clippy::too_many_arguments)]
pub(crate) fn slag_bath(
    name: &str,
    dx: f64,
    (mu, c0): (f64, f64),
    end: f64,
    block: [f64; 2],
    tank: [f64; 2],
    gas: &str,
    block_keys: &str,
    tank_keys: &str,
) -> String {
    format!(
        r#"name = "{name}"
dimension = 2
[particles]
spacing = {dx}
[physics]
gravity = [0.0, -9.81]
density_diffusion = {{ kind = "fourtakas", delta = 0.1 }}
[time]
end = {end}
cfl = 0.4
{gas}
[[material]]
name = "slag"
density = 2800.0
viscosity = {mu}
sound_speed = {c0}
cavitation_pressure = 0.0
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [{}, {}]
{block_keys}
[tank]
lo = [0.0, 0.0]
hi = [{}, {}]
{tank_keys}
"#,
        block[0], block[1], tank[0], tank[1]
    )
}

/// The slag baths' sound speed, m/s: 10 sqrt(g H) for H up to 0.4 m.
pub(crate) const SLAG_C0: f64 = 20.0;

const METRIC_CLOSED: &str = "max |N(t) - N(0)| / N(0), gas in the bath";
/// Round-off of ~1e3 pair fluxes per particle over 2000 steps.
const TOLERANCE_CLOSED: f64 = 1e-12;

fn run_closed(_quick: bool) -> Vec<Row> {
    closed_box(CASE_CLOSED.name, 0.1)
}

/// The closed box with the column started at gas fraction `eps0` (the
/// default `gas.max_fraction` is 0.3), rows named `name`.
pub(crate) fn closed_box(name: &str, eps0: f64) -> Vec<Row> {
    let dx = 0.005;
    // A column of gassy bath collapsing in a closed box: the bath sloshes,
    // the gas slips up by the drag balance and gathers under the free
    // surface (venting off), and none is made or lost.
    let src = slag_bath(
        "gas_closed_box",
        dx,
        (0.1, SLAG_C0),
        0.5,
        [0.1, 0.1],
        [0.25, 0.15],
        "[gas]\ntemperature = 1773.0\nvent = false",
        &format!("gas_fraction = {eps0}"),
        "open_top = false",
    );
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(&src, "gas_closed_box.toml") {
        Ok(s) => s,
        Err(e) => {
            return vec![failed(name, dx, METRIC_CLOSED, TOLERANCE_CLOSED, e)];
        }
    };
    let n0 = total(&sim, "gas_in_bath");
    let mut worst: f64 = 0.0;
    let mut max_speed: f64 = 0.0;
    let r = util::run_until(&mut sim, 0.5, |s| {
        worst = worst.max((total(s, "gas_in_bath") - n0).abs() / n0);
        max_speed = max_speed.max(s.fluid.diagnostics().max_speed);
    });
    if let Err(e) = r {
        return vec![failed(name, dx, METRIC_CLOSED, TOLERANCE_CLOSED, e)];
    }
    vec![row(
        name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_CLOSED,
        worst,
        TOLERANCE_CLOSED,
        format!(
            "0.1 x 0.1 m column of slag at eps {eps0} collapsing in a closed 0.25 x 0.15 m box, drag-balance slip \
             1 m/s, vent off; N0 = {n0:.4e} mol/m; bath speeds to {max_speed:.2} m/s"
        ),
    )]
}

const METRIC_KYNCH: &str = "max over outputs |V(t) - V_ref(t)| / V_ref(t), vented gas";
/// The issue's criterion.
const TOLERANCE_KYNCH: f64 = 0.05;

fn run_kynch(_quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    let depth = 0.1;
    let width = 0.1;
    let u_s = 0.5;
    let eps0 = 0.05;
    // 100 bar above the bath: the gas's volume changes by rho g D / P =
    // 3e-4 over the depth, so the incompressible reference applies (at
    // 1 atm the deep gas would arrive 3 % expanded).
    let gas = format!(
        "[gas]\nclosure = \"constant_slip\"\nrise_speed = {u_s}\ntemperature = 1773.0\nambient_pressure = 1e7"
    );
    let src = slag_bath(
        "gas_kynch",
        dx,
        (0.5, SLAG_C0),
        0.3,
        [width, depth],
        [width, 0.15],
        &gas,
        &format!("gas_fraction = {eps0}"),
        "",
    );
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(&src, "gas_kynch.toml") {
        Ok(s) => s,
        Err(e) => {
            return vec![failed(
                CASE_KYNCH.name,
                dx,
                METRIC_KYNCH,
                TOLERANCE_KYNCH,
                e,
            )];
        }
    };
    // In moles: all N0 leaves by D / u_s, at a constant rate (the gas's
    // molar volume is the same everywhere to 3e-4).
    let n0 = total(&sim, "gas_in_bath");
    let t_end = depth / u_s;
    let reference = |t: f64| n0 * (t / t_end).min(1.0);
    let mut next = 0.02;
    let mut worst: f64 = 0.0;
    let mut worst_at = 0.0;
    let mut samples = Vec::new();
    let r = util::run_until(&mut sim, 0.3, |s| {
        let t = s.fluid.time;
        if t >= next {
            let v = total(s, "gas_vented");
            let e = (v - reference(t)).abs() / reference(t);
            samples.push((t, v / n0));
            if e > worst {
                worst = e;
                worst_at = t;
            }
            next += 0.02;
        }
    });
    if let Err(e) = r {
        return vec![failed(
            CASE_KYNCH.name,
            dx,
            METRIC_KYNCH,
            TOLERANCE_KYNCH,
            e,
        )];
    }
    let curve: Vec<String> = samples
        .iter()
        .step_by(2)
        .map(|(t, v)| format!("{t:.2}:{v:.3}"))
        .collect();
    vec![row(
        CASE_KYNCH.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_KYNCH,
        worst,
        TOLERANCE_KYNCH,
        format!(
            "eps0 {eps0} in a 0.1 m deep, 0.1 m wide still slag bath, constant slip {u_s} m/s (vent ends at \
             D/u_s = {t_end} s), outputs every 0.02 s to 0.3 s; worst at t = {worst_at:.2} s; V/N0 {}",
            curve.join(" ")
        ),
    )]
}

const METRIC_LEVEL: &str = "|dh - V_gas/A| / (V_gas/A), bath level rise";
/// The level is read from the top particle of each column: its settled
/// position carries ~0.1 dx of noise against a 2 dx rise.
const TOLERANCE_LEVEL: f64 = 0.05;

/// Mean height of the highest bath particle over the columns of the
/// middle half of the bath, m.
fn level(sim: &Scheme<2>, width: f64, dx: f64) -> f64 {
    let p = &sim.fluid.particles;
    let columns = (width / dx).round() as usize;
    let mut top = vec![f64::NEG_INFINITY; columns];
    for a in 0..p.len() {
        if p.is_fluid(a) {
            let c = ((p.position[a][0] / dx).floor() as usize).min(columns - 1);
            top[c] = top[c].max(p.position[a][1]);
        }
    }
    let middle = &top[columns / 4..3 * columns / 4];
    middle.iter().sum::<f64>() / middle.len() as f64
}

fn run_level(quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    let width = 0.1;
    let depth = 0.1;
    // A uniform source in the whole bath, gas held (slip 1e-9 m/s, vent
    // off), then time to settle: 0.5 s of it and 0.3 s (full ladder), or
    // the same gas in 0.25 s and 0.15 s (quick: 2.9 % against 2.1 % for the
    // full run, measured 2026-12-23 at hydrostatic split 0.9; 0.02 % at the
    // gassy default 0.7, 2026-12-24, full run not rerun; 2.9 % since the
    // split's 16 h ramp, 2026-12-25). A trial at dx = 5 mm rose 9.5 % over
    // V/A: that spacing is not in the asymptotic range.
    let (source_end, end) = if quick { (0.25, 0.4) } else { (0.5, 0.8) };
    let rate = 0.006 / source_end;
    let gas = format!(
        "[gas]\nclosure = \"constant_slip\"\nrise_speed = 1e-9\ntemperature = 1773.0\nvent = false\n\
         [[gas_source]]\nlo = [0.0, 0.0]\nhi = [{width}, {depth}]\nrate = RATE\nend = {source_end}"
    );
    let src = slag_bath(
        "gas_level",
        dx,
        (0.5, SLAG_C0),
        end,
        [width, depth],
        [width, 0.15],
        &gas,
        "",
        "",
    );
    let started = Instant::now();
    // The level change with the source on, less the same bath's own
    // settling with it off (the top row moves ~0.1 dx as a WCSPH bath
    // settles, a few per cent of the rise).
    let run = |rate: f64| -> Result<(f64, Scheme<2>), String> {
        let mut sim =
            util::initialised::<2>(&src.replace("RATE", &rate.to_string()), "gas_level.toml")?;
        let h0 = level(&sim, width, dx);
        util::run_until(&mut sim, end, |_| {})?;
        Ok((level(&sim, width, dx) - h0, sim))
    };
    let (with_gas, control) = match (run(rate), run(0.0)) {
        (Ok(a), Ok(b)) => (a, b.0),
        (a, b) => {
            let why = format!("{:?} / {:?}", a.err(), b.err());
            return vec![failed(
                CASE_LEVEL.name,
                dx,
                METRIC_LEVEL,
                TOLERANCE_LEVEL,
                why,
            )];
        }
    };
    let (raw, sim) = with_gas;
    let rise = raw - control;
    // The model's own gas volume, at each particle's temperature and pressure.
    let volume = total(&sim, "gas_volume");
    // The bath stretches upward uniformly (the walls hold its width), so
    // the top particles' centres, dx/2 below the surface, rise by
    // (1 - dx / (2 depth)) of the surface's V/A.
    let expected = volume / width * (1.0 - dx / (2.0 * depth));
    vec![row(
        CASE_LEVEL.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_LEVEL,
        (rise - expected).abs() / expected,
        TOLERANCE_LEVEL,
        format!(
            "{depth} m deep, {width} m wide still slag bath, {rate} mol/(s m) for {source_end} s spread over it, held; \
             top-row rise {:.3} mm (less {:.3} mm of settling without gas) against (1 - dx/2D) V/A = {:.3} mm ({:.1} dx)",
            1e3 * rise,
            1e3 * control,
            1e3 * expected,
            expected / dx
        ),
    )]
}
