//! Growth of a bubble by mass transfer from the gas dissolved in the bath
//! (behaviour 7 of the paper's list), and its dissolution in an
//! undersaturated bath:
//!
//!   dn/dt = k_L A (C_u - C_sat(p_g, T)),     p_g = p_l + (D - 1) sigma / r,
//!   k_L = Sh D_l / d,   Sh = 2 + 0.552 Re^(1/2) Sc^(1/3)
//!
//! (Froessling 1938, as Ranz & Marshall 1952 wrote it for mass transfer),
//! Re = rho_l |u - v| d / mu_l, Sc = mu_l / (rho_l D_l), A = 4 pi r^2. The
//! gas inside is at the liquid's pressure plus the Laplace pressure
//! (2 sigma / r for a sphere, sigma / r for the 2D cylinder), so a small
//! bubble needs a supersaturated bath to grow. In 2D a bubble is a
//! cylinder of unit depth: A = 2 pi r per metre, and the sphere's
//! correlation stands in for the cylinder's, which has no steady
//! diffusive limit (say so when quoting 2D growth rates).
//!
//! The moles leave (or join) the bath particles of the bubble's share with
//! its kernel weights, so bath plus bubbles conserve the gas to round-off.
//!
//! **The undisturbed concentration.** The Sherwood law wants the
//! concentration far from the bubble, C_inf; the share samples the resolved
//! bath, which the bubble's own drain has already depleted (the scalar twin
//! of the self-induced velocity, self_induced.rs). For a steady point sink
//! q in still liquid (3D) the depletion is q / (4 pi D_l rho); spread over
//! the share's kernel and sampled with it, q / (4 pi D_l l) with l the
//! kernel's self-potential length (`depletion_length`). Taking it back,
//! C_u = C_s + q G with G = g(Pe) / (4 pi D_l l), so
//!
//!   q = k_L A (C_s - C_sat) / (1 - k_L A G),
//!
//! which for a still bubble (Sh = 2, k_L A = 4 pi r D_l) is
//! 4 pi D_l (C_s - C_sat) / (1/r - 1/l): the diffusive resistance from r
//! to l, the part the particles do not resolve. A slip U sweeps the
//! depletion downstream: the sphere average at l of the steady advected
//! point sink, exp(-U (rho - x) / (2 D)) / (4 pi D rho), is
//! g(Pe) = (1 - e^-Pe) / Pe of the still one, Pe = U l / D_l (real baths,
//! D ~ 1e-9 m^2/s, have Pe ~ 1e6 and no correction). k_L A G is capped at
//! `MAX_CORRECTION` (a bubble nearly as large as its share). In 2D the depletion of a line
//! sink has no steady state, and no correction is made.
//!
//! A particle gives at most `MAX_DRAIN` of its moles in one step to the
//! bubbles around it; a bubble can dissolve at most its own moles, and one
//! under `min_diameter` dissolves at once; the step is limited so that no
//! growing bubble's gas grows by more than `MAX_GROWTH_PER_STEP` in one.
//!
//! A bubble held on a solid takes ln 2 of the free sphere's Sherwood
//! number (the still sphere on an impermeable plane, by images); its
//! convective part is scaled the same, which is justified only at rest.

use crate::bubble::Bubble;
use crate::share::Share;
use serde::{Deserialize, Serialize};
use sph_fluid::fields::DISSOLVED_GAS;
use sph_fluid::{GAS_FRACTION_FIELD, ParticleKind, Particles, Real, SoluteLaws};
use sph_kernels::special::erfc;
use sph_kernels::{Dim, Kernel, KernelShape, Space, WendlandC2};
use std::f64::consts::{LN_2, PI};

/// The largest share of its dissolved gas a particle gives in one step.
pub const MAX_DRAIN: Real = 0.5;

/// The largest share of its gas a growing bubble gains in one step: the
/// phase limits the step to it (about 1.7 % of the radius; a dissolving
/// one may vanish within a step). The relative
/// rate is 3 Ja D / r^2 for a still bubble, Ja = (C - C_sat) R T / p: with
/// real diffusivities (1e-9 m^2/s) it never binds; with the artificial
/// ones of the validation cases it resolves the growth of small bubbles.
pub const MAX_GROWTH_PER_STEP: Real = 0.05;

/// The largest k_L A G of the undisturbed-concentration correction. A
/// still bubble has k_L A G = r / l, and with the share's smoothing length
/// f max(h, r) at most 1 / (0.931 f): 0.54 at the default f = 2. The cap
/// binds only below f = 1.43, where the share is hardly wider than the
/// bubble.
pub const MAX_CORRECTION: Real = 0.75;

/// The gas the bubbles have exchanged with the dissolved gas.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GrowthLedger {
    /// Net moles taken from the bath (negative: given to it), mol (per
    /// metre in 2D).
    pub absorbed: Real,
    /// Bubbles that dissolved completely.
    pub dissolutions: u64,
    /// Moles taken from the bath into new bubbles on the surfaces.
    pub nucleated: Real,
    /// Bubbles born on the surfaces.
    pub nucleations: u64,
    /// Held bubbles that reached their detachment diameter.
    pub detachments: u64,
}

/// Froessling's Sherwood number of a sphere, 1.
pub fn sherwood(reynolds: Real, schmidt: Real) -> Real {
    2.0 + 0.552 * reynolds.max(0.0).sqrt() * schmidt.max(0.0).cbrt()
}

/// The share of the still-liquid depletion a slip leaves at the share,
/// (1 - e^-Pe) / Pe, 1.
pub fn advected_depletion(peclet: Real) -> Real {
    if peclet < 1e-6 {
        1.0 - 0.5 * peclet
    } else {
        -(-peclet).exp_m1() / peclet
    }
}

/// The 3D Wendland C2 kernel's self-potential and its build-up, at unit
/// smoothing length, by radial quadrature (Newton's shell theorem): the
/// share's own depletion of the resolved bath, sampled with the share, is
/// q Phi / (4 pi D) once steady, Phi = int int W(x) W(y) / |x - y| dx dy
/// = 1 / l.
#[derive(Clone, Debug)]
pub struct KernelPotential {
    /// Phi at h = 1.
    inverse_length: Real,
    /// The share of Phi built up at a = 2 sqrt(D tau) / h, at
    /// a = exp(ln A0 + j dln) (`build_up`).
    built: Vec<Real>,
}

/// The build-up table's range of a = 2 sqrt(D tau) / h.
const BUILD_A0: Real = 0.01;
const BUILD_A1: Real = 100.0;

impl KernelPotential {
    /// The tables (a few milliseconds).
    pub fn wendland() -> Self {
        let kernel = Kernel::<WendlandC2, 3>::new(1.0);
        let support = WendlandC2::SUPPORT;
        let n = 2000;
        let ds = support / n as Real;
        let t = |i: usize| i as Real * ds;
        let shell = |s: Real| 4.0 * PI * s * s * kernel.w(s);
        // The kernel's potential phi(t) from the mass inside t and
        // int_t^R 4 pi s W ds (trapezoids), then Phi = int 4 pi t^2 W phi.
        let mut inside = vec![0.0; n + 1];
        for i in 1..=n {
            inside[i] = inside[i - 1] + 0.5 * ds * (shell(t(i - 1)) + shell(t(i)));
        }
        let mut outside = vec![0.0; n + 1];
        for i in (0..n).rev() {
            outside[i] = outside[i + 1]
                + 0.5 * ds * 4.0 * PI * (t(i) * kernel.w(t(i)) + t(i + 1) * kernel.w(t(i + 1)));
        }
        let phi = |i: usize| {
            if i == 0 {
                outside[0]
            } else {
                inside[i] / t(i) + outside[i]
            }
        };
        let inverse_length = (1..=n)
            .map(|i| 0.5 * ds * (shell(t(i - 1)) * phi(i - 1) + shell(t(i)) * phi(i)))
            .sum();
        // The kernel's autocorrelation A(d) = int W(x) W(x + d) dx, from
        // the angular means of W (cumulative int_0^t W(u) u du), and with
        // it the separations' density 4 pi d^2 A(d): a point sink switched
        // on tau ago depletes at distance d by erfc(d / 2 sqrt(D tau)) of
        // the steady 1/d, so the sampled share is
        // int 4 pi d A(d) erfc(d / a) dd of Phi(0) = int 4 pi d A(d) dd.
        let mut cumulative = vec![0.0; n + 1];
        for i in 1..=n {
            cumulative[i] = cumulative[i - 1]
                + 0.5 * ds * (kernel.w(t(i - 1)) * t(i - 1) + kernel.w(t(i)) * t(i));
        }
        let w_cum = |x: Real| {
            let x = x.min(support) / ds;
            let i = (x as usize).min(n - 1);
            let f = x - i as Real;
            cumulative[i] * (1.0 - f) + cumulative[i + 1] * f
        };
        // On a coarser grid of m nodes (the table is a smooth share).
        let m = 400;
        let dc = support / m as Real;
        let c = |i: usize| i as Real * dc;
        let autocorrelation: Vec<Real> = (0..=2 * m)
            .map(|j| {
                let d = c(j);
                let f = |i: usize| {
                    let s = c(i);
                    let mean = if s * d < 1e-12 {
                        kernel.w(s.max(d))
                    } else {
                        (w_cum(d + s) - w_cum((d - s).abs())) / (2.0 * s * d)
                    };
                    shell(s) * mean
                };
                (1..=m).map(|i| 0.5 * dc * (f(i - 1) + f(i))).sum()
            })
            .collect();
        let steps = 200;
        let dln = (BUILD_A1 / BUILD_A0).ln() / steps as Real;
        let full: Real = (1..=2 * m)
            .map(|j| 4.0 * PI * c(j) * autocorrelation[j] * dc)
            .sum();
        let built = (0..=steps)
            .map(|k| {
                let a = BUILD_A0 * (k as Real * dln).exp();
                (1..=2 * m)
                    .map(|j| 4.0 * PI * c(j) * autocorrelation[j] * erfc(c(j) / a) * dc)
                    .sum::<Real>()
                    / full
            })
            .collect();
        Self {
            inverse_length,
            built,
        }
    }

    /// The share of the steady self-depletion the resolved bath has built
    /// up tau (s) after a sink of smoothing length `hk` (m) was switched on
    /// in liquid of diffusivity D (m^2/s), 1.
    pub fn build_up(&self, diffusivity: Real, tau: Real, hk: Real) -> Real {
        let a = 2.0 * (diffusivity * tau).max(0.0).sqrt() / hk;
        if a <= BUILD_A0 {
            return 0.0;
        }
        let steps = self.built.len() - 1;
        let x = (a / BUILD_A0).ln() / (BUILD_A1 / BUILD_A0).ln() * steps as Real;
        if x >= steps as Real {
            return 1.0;
        }
        let j = x as usize;
        let f = x - j as Real;
        self.built[j] * (1.0 - f) + self.built[j + 1] * f
    }

    /// Phi at smoothing length `hk` (m), 1/m.
    pub fn self_potential(&self, hk: Real) -> Real {
        self.inverse_length / hk
    }

    /// The self-potential length l = 1 / Phi at smoothing length `hk`, m.
    pub fn depletion_length(&self, hk: Real) -> Real {
        hk / self.inverse_length
    }
}

/// What growth needs of the bath beyond the share's weights.
pub struct GrowthInputs<'a> {
    /// The materials' solubility and diffusivity.
    pub laws: &'a dyn SoluteLaws,
    /// Number of fluid materials.
    pub materials: usize,
    /// Gas-liquid surface tension, N/m.
    pub surface_tension: Real,
    /// The share kernel's potentials.
    pub potential: &'a KernelPotential,
    /// Whether each bubble is held on a solid (nucleation.rs).
    pub held: &'a [bool],
    /// Each share's smoothing length h_k, m (by bubble).
    pub smoothing_length: &'a [Real],
    /// The liquid's viscosity at each bubble, Pa s.
    pub viscosity: &'a [Real],
    /// The step, s.
    pub dt: Real,
    /// A dissolving bubble under this diameter dissolves at once, m.
    pub min_diameter: Real,
}

/// The gas exchanged in one step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Transfer {
    /// Into each bubble, mol/s (negative: dissolving).
    pub rate: Vec<Real>,
    /// Into each particle, mol/s: sums to minus the bubbles' rates.
    pub source: Vec<Real>,
}

/// The dissolved gas at a point, read over a share: C_s, and the share's
/// carrying particles' weight per material.
pub(crate) struct Sampled {
    /// mol/m^3 of liquid (the carriers' weighted mean).
    pub concentration: Real,
    /// The carriers' sum of weights, 1 (0: none in reach).
    pub weight: Real,
    pub per_material: Vec<Real>,
}

pub(crate) fn carries<const D: usize>(p: &Particles<D>, laws: &dyn SoluteLaws, a: usize) -> bool {
    p.kind[a] == ParticleKind::Fluid && laws.diffusivity(p.material[a] as usize) > 0.0
}

/// C = n / V_l of particle a, mol/m^3 of liquid.
pub(crate) fn concentration<const D: usize>(p: &Particles<D>, n: &[Real], a: usize) -> Real {
    let eps = p.scalar(GAS_FRACTION_FIELD);
    let liquid = eps.map_or(1.0, |e| 1.0 - e[a]) * p.mass[a] / p.density[a];
    n[a] / liquid
}

/// The dissolved gas over `share`'s carrying particles.
pub(crate) fn sample<const D: usize>(
    share: &Share,
    p: &Particles<D>,
    n: &[Real],
    laws: &dyn SoluteLaws,
    materials: usize,
) -> Sampled {
    let mut s = Sampled {
        concentration: 0.0,
        weight: 0.0,
        per_material: vec![0.0; materials],
    };
    for &(a, w) in &share.weights {
        let a = a as usize;
        if carries(p, laws, a) {
            s.weight += w;
            s.concentration += w * concentration(p, n, a);
            s.per_material[p.material[a] as usize] += w;
        }
    }
    if s.weight > 0.0 {
        s.concentration /= s.weight;
    }
    s
}

/// The carriers' saturation at `temperature` (K) under gas pressure
/// `pressure` (Pa), over the materials with a law, mol/m^3 (None: none
/// has one).
pub(crate) fn saturation(
    s: &Sampled,
    laws: &dyn SoluteLaws,
    temperature: Real,
    pressure: Real,
) -> Option<Real> {
    let (mut sum, mut weight) = (0.0, 0.0);
    for (m, &w) in s.per_material.iter().enumerate() {
        if w > 0.0
            && let Some(c) = laws.saturation(m, temperature, pressure)
        {
            sum += w * c;
            weight += w;
        }
    }
    (weight > 0.0).then(|| sum / weight)
}

/// The gas pressure inside a bubble of radius r in liquid at `pressure`:
/// plus the Laplace pressure, 2 sigma / r (sphere) or sigma / r (2D
/// cylinder), Pa.
pub fn gas_pressure(pressure: Real, surface_tension: Real, radius: Real, dimension: usize) -> Real {
    pressure + (dimension as Real - 1.0) * surface_tension / radius
}

/// dn/dt of each bubble and the matching sources on the bath particles.
pub fn mass_transfer<const D: usize>(
    bubbles: &[Bubble<D>],
    shares: &[Share],
    p: &Particles<D>,
    input: &GrowthInputs,
) -> Transfer {
    let mut out = Transfer {
        rate: vec![0.0; bubbles.len()],
        source: Vec::new(),
    };
    let Some(n) = p.scalar(DISSOLVED_GAS) else {
        return out;
    };
    let laws = input.laws;
    let mut sampled = Vec::with_capacity(bubbles.len());
    for (k, b) in bubbles.iter().enumerate() {
        let s = sample(&shares[k], p, n, laws, input.materials);
        if s.weight > 0.0 && b.state.in_bath() && b.wetted {
            out.rate[k] = bubble_rate(b, &s, input, k);
        }
        sampled.push(s);
    }
    // What the growing bubbles ask of each particle, capped at MAX_DRAIN
    // of its moles; the dissolving ones give without a cap.
    let mut drain = vec![0.0; p.len()];
    for (k, s) in sampled.iter().enumerate() {
        if out.rate[k] > 0.0 {
            for &(a, w) in &shares[k].weights {
                if carries(p, laws, a as usize) {
                    drain[a as usize] += out.rate[k] * w / s.weight;
                }
            }
        }
    }
    let scale: Vec<Real> = drain
        .iter()
        .zip(n)
        .map(|(&d, &n_a)| {
            if d * input.dt > MAX_DRAIN * n_a {
                (MAX_DRAIN * n_a.max(0.0) / (d * input.dt)).min(1.0)
            } else {
                1.0
            }
        })
        .collect();
    out.source = vec![0.0; p.len()];
    for (k, s) in sampled.iter().enumerate() {
        if out.rate[k] == 0.0 {
            continue;
        }
        let growing = out.rate[k] > 0.0;
        let mut taken = 0.0;
        for &(a, w) in &shares[k].weights {
            let a = a as usize;
            if carries(p, laws, a) {
                let each = out.rate[k] * w / s.weight * if growing { scale[a] } else { 1.0 };
                out.source[a] -= each;
                taken += each;
            }
        }
        out.rate[k] = taken;
    }
    out
}

/// dn/dt of bubble k before the particles' caps, mol/s.
fn bubble_rate<const D: usize>(b: &Bubble<D>, s: &Sampled, input: &GrowthInputs, k: usize) -> Real {
    let laws = input.laws;
    let r = b.radius;
    let d = 2.0 * r;
    if r <= 0.0 {
        return 0.0;
    }
    let p_gas = gas_pressure(b.pressure, input.surface_tension, r, D);
    let Some(saturation) = saturation(s, laws, b.temperature, p_gas) else {
        return 0.0;
    };
    let diffusivity = s
        .per_material
        .iter()
        .enumerate()
        .map(|(m, &w)| w * laws.diffusivity(m))
        .sum::<Real>()
        / s.weight;
    let rho = b.liquid_density;
    let mu = input.viscosity[k];
    let slip = b.slip.norm();
    let re = rho * slip * d / mu;
    let sc = mu / (rho * diffusivity);
    // In 3D the diffusive boundary layer is young after the birth:
    // Epstein & Plesset's still sphere takes up 4 pi r D (1 + r / sqrt(pi D
    // tau)) dC. Its 1/sqrt(tau) tail is the resolved bath's own (the
    // build-up below has the same one), so the part under the share
    // settles to the steady one.
    let tau = b.age + 0.5 * input.dt;
    let steady_exists = Space::<D>::STEADY_DIFFUSION_TO_BALL;
    let young = if steady_exists {
        r / (PI * diffusivity * tau).sqrt()
    } else {
        0.0
    };
    let held = input.held.get(k).copied().unwrap_or(false);
    // A still sphere touching an impermeable plane takes up ln 2 of a free
    // one's (by images: half the capacitance of two touching spheres); the
    // young layer covers it all the same.
    let steady = sherwood(re, sc) * if steady_exists && held { LN_2 } else { 1.0 };
    let kl = (steady + 2.0 * young) * diffusivity / d;
    let conductance = kl * Space::<D>::sphere_area(r);
    // The resolved bath's depletion around the bubble, through the 3D
    // Green's function 1 / (4 pi D r); a disc's is logarithmic, unbounded.
    let correction = if steady_exists {
        let hk = input.smoothing_length[k];
        let l = input.potential.depletion_length(hk);
        // The resolved depletion builds up from the bubble's birth.
        let built = input.potential.build_up(diffusivity, tau, hk);
        let g =
            built * advected_depletion(slip * l / diffusivity) * input.potential.self_potential(hk)
                / (4.0 * PI * diffusivity);
        (conductance * g).min(MAX_CORRECTION)
    } else {
        0.0
    };
    let rate = conductance * (s.concentration - saturation) / (1.0 - correction);
    // A dissolving bubble gives at most what it holds, and a free one
    // shrunk under the smallest diameter gives the rest at once: its
    // relative rate, and its drag's relaxation, would otherwise collapse
    // the step as it vanishes (a held one is not integrated).
    if rate < 0.0 && 2.0 * r < input.min_diameter && !held {
        return -b.moles / input.dt;
    }
    rate.max(-b.moles / input.dt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bubble::BubbleState;

    /// One material: Henry with C_sat = k p, diffusivity `d`.
    struct Henry {
        k: Real,
        d: Real,
    }

    impl SoluteLaws for Henry {
        fn saturation(&self, _m: usize, _t: Real, p: Real) -> Option<Real> {
            Some(self.k * p)
        }
        fn diffusivity(&self, _m: usize) -> Real {
            self.d
        }
    }

    /// Four bath particles of 1e-6 m^3 holding `moles` each, and one wall
    /// particle, two bubbles sharing the first three.
    fn bath(moles: Real) -> (Particles<3>, Vec<Bubble<3>>, Vec<Share>) {
        let mut p = Particles::<3>::default();
        for a in 0..5 {
            let kind = if a < 4 {
                ParticleKind::Fluid
            } else {
                ParticleKind::Boundary
            };
            let x = sph_fluid::Vector::<3>::new(a as Real * 0.01, 0.0, 0.0);
            p.push(kind, 0, 1e-3, x, x * 0.0, 1000.0, x * 0.0);
        }
        p.set_scalar(DISSOLVED_GAS, vec![moles; 5]);
        let mut bubbles = Vec::new();
        for id in 0..2 {
            let mut b = Bubble::<3>::new(id, p.position[1], 1e-3, 1773.0, 1e5);
            b.wetted = true;
            b.liquid_density = 1000.0;
            bubbles.push(b);
        }
        let share = Share {
            weights: vec![(0, 0.25), (1, 0.5), (2, 0.125), (4, 0.125)],
            kernel_sum: 1.0,
        };
        (p, bubbles, vec![share.clone(), share])
    }

    fn inputs<'a>(
        laws: &'a Henry,
        potential: &'a KernelPotential,
        h: &'a [Real],
        mu: &'a [Real],
        dt: Real,
    ) -> GrowthInputs<'a> {
        GrowthInputs {
            laws,
            materials: 1,
            surface_tension: 0.0,
            potential,
            held: &[],
            smoothing_length: h,
            viscosity: mu,
            dt,
            min_diameter: 1e-3,
        }
    }

    #[test]
    fn what_the_bubbles_take_the_bath_gives_and_no_particle_gives_more_than_half() {
        let laws = Henry { k: 1e-5, d: 1.0 };
        let potential = KernelPotential::wendland();
        let (h, mu) = ([0.02; 2], [0.3; 2]);
        // Supersaturated (C = 10 against C_sat = 1 mol/m^3) with a long
        // step: the caps bind.
        let (p, bubbles, shares) = bath(1e-5);
        let dt = 1.0;
        let t = mass_transfer(
            &bubbles,
            &shares,
            &p,
            &inputs(&laws, &potential, &h, &mu, dt),
        );
        let taken: Real = t.rate.iter().sum();
        let given: Real = t.source.iter().sum();
        assert!(taken > 0.0);
        assert!((taken + given).abs() < 1e-15 * taken, "{taken} vs {given}");
        for a in 0..4 {
            assert!(
                -t.source[a] * dt <= MAX_DRAIN * 1e-5 * (1.0 + 1e-12),
                "particle {a}"
            );
        }
        assert_eq!(t.source[3], 0.0, "outside the shares");
        assert_eq!(t.source[4], 0.0, "a wall carries none");
        // Uncapped (a short step), old bubbles (the young layer gone, the
        // depletion built up): the law with the steady correction; C_s is
        // the carriers' mean, 10 mol/m^3.
        let mut old_ones = bubbles.clone();
        for b in &mut old_ones {
            b.age = 1e9;
        }
        let short = inputs(&laws, &potential, &h, &mu, 1e-9);
        let t = mass_transfer(&old_ones, &shares, &p, &short);
        let b = &old_ones[0];
        let young = b.radius / (PI * 1e9).sqrt();
        let conductance = 4.0 * PI * b.radius * (1.0 + young);
        let l = potential.depletion_length(0.02);
        let expect = conductance * (10.0 - 1.0) / (1.0 - conductance / (4.0 * PI * l));
        assert!(
            (t.rate[0] / expect - 1.0).abs() < 1e-6,
            "{} vs {expect}",
            t.rate[0]
        );
        // Newborn: nothing built up, the layer as young as half a step.
        let t = mass_transfer(&bubbles, &shares, &p, &short);
        let conductance = 4.0 * PI * b.radius * (1.0 + b.radius / (PI * 0.5e-9).sqrt());
        let newborn = conductance * (10.0 - 1.0);
        assert!(
            (t.rate[0] / newborn - 1.0).abs() < 1e-9,
            "{} vs {newborn}",
            t.rate[0]
        );
    }

    #[test]
    fn a_bubble_in_a_gas_free_bath_gives_at_most_its_own_gas() {
        let laws = Henry { k: 1e-5, d: 1.0 };
        let potential = KernelPotential::wendland();
        let (h, mu) = ([0.02; 2], [0.3; 2]);
        let (p, bubbles, shares) = bath(0.0);
        let dt = 10.0;
        let t = mass_transfer(
            &bubbles,
            &shares,
            &p,
            &inputs(&laws, &potential, &h, &mu, dt),
        );
        for (b, &q) in bubbles.iter().zip(&t.rate) {
            assert!(q < 0.0);
            assert!(
                (q * dt + b.moles).abs() < 1e-15 * b.moles,
                "all of it, no more"
            );
        }
        let given: Real = t.source.iter().sum();
        let taken: Real = t.rate.iter().sum();
        assert!((taken + given).abs() < 1e-15 * taken.abs());
        // A foam bubble exchanges nothing.
        let mut foam = bubbles.clone();
        foam[0].state = BubbleState::Foam;
        let t = mass_transfer(&foam, &shares, &p, &inputs(&laws, &potential, &h, &mu, dt));
        assert_eq!(t.rate[0], 0.0);
    }

    #[test]
    fn the_still_sphere_has_sherwood_two() {
        assert_eq!(sherwood(0.0, 1e6), 2.0);
        // Re = 100, Sc = 1000: 2 + 0.552 * 10 * 10.
        assert!((sherwood(100.0, 1000.0) - 57.2).abs() < 1e-9);
    }

    #[test]
    fn the_advected_depletion_falls_from_one_as_one_over_peclet() {
        assert!((advected_depletion(0.0) - 1.0).abs() < 1e-15);
        assert!((advected_depletion(1e-7) - (1.0 - 0.5e-7)).abs() < 1e-14);
        assert!((advected_depletion(1.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        assert!((advected_depletion(1e4) - 1e-4).abs() < 1e-12);
    }

    #[test]
    fn the_depletion_length_is_the_kernels_self_potential() {
        // A uniform ball of radius R has self-potential 6/(5R); the
        // kernel's lies between that of balls of its support and of half
        // of it (it is peaked in the centre).
        let potential = KernelPotential::wendland();
        let l = potential.depletion_length(1.0);
        let support = WendlandC2::SUPPORT;
        let ball = |radius: Real| 5.0 * radius / 6.0;
        assert!(l < ball(support) && l > ball(0.5 * support), "l = {l}");
        // Independently, in Fourier space: 1/l = (2/pi) int |W^(k)|^2 dk,
        // W^(k) = int 4 pi s^2 W(s) sin(ks)/(ks) ds.
        let kernel = Kernel::<WendlandC2, 3>::new(1.0);
        let ns = 400;
        let ds = support / ns as Real;
        let transform = |k: Real| -> Real {
            (0..ns)
                .map(|i| {
                    let s = (i as Real + 0.5) * ds;
                    let sinc = if k * s > 0.0 {
                        (k * s).sin() / (k * s)
                    } else {
                        1.0
                    };
                    4.0 * PI * s * s * kernel.w(s) * sinc * ds
                })
                .sum()
        };
        let (nk, k_max) = (4000, 200.0);
        let dk = k_max / nk as Real;
        let inverse: Real = (0..nk)
            .map(|i| transform((i as Real + 0.5) * dk).powi(2) * dk)
            .sum::<Real>()
            * 2.0
            / PI;
        assert!(
            (l * inverse - 1.0).abs() < 1e-3,
            "l = {l}, Fourier 1/l = {inverse}"
        );
        // It scales with h.
        assert!((potential.depletion_length(0.01) / (0.01 * l) - 1.0).abs() < 1e-12);
    }
}
