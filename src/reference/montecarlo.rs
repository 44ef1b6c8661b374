//! An independent Monte Carlo estimate of the ray integral, to cross-check
//! the quadrature (issue 4 item 3; references.md §4 for the estimators).
//!
//! Y = T̂(0,x)·Ŝ(x)/p(x), with
//!
//! - x drawn from a defensive mixture p: uniform on [0, D]; uniform on each
//!   light's window; equiangular sampling (Kulla and Fajardo 2012) of each
//!   point or spot light on its window, pdf h/((θ_b−θ_a)(h² + (x−Δ)²));
//!   and a truncated exponential with the smallest channel's mean
//!   extinction bound as rate, when the ray is optically thick;
//! - T̂ by **residual ratio tracking** (Novák et al. 2014): with a
//!   piecewise control σ_c (the lower bound of σ_t on each piece) and a
//!   residual majorant μ ≥ max_channel(σ̄ − σ_c), tentative collisions at
//!   rate μ and T̂ = e^{−∫σ_c}·Π(1 − (σ_t(x_i) − σ_c)/μ), unbiased for any
//!   valid bounds. Constant media get μ = 0, so T̂ is exact there. Once
//!   the tracked product falls below 0.05, Russian roulette ends or
//!   reweights the walk (unbiased), bounding the cost in thick media;
//! - Ŝ the model's source term with every shadow transmittance estimated
//!   the same way along the shadow ray.
//!
//! Nothing here calls the quadrature: bounds come from
//! `features::LineDensity::bounds`, transmittances from tracking.
//! The standard error is the sample standard deviation over √n.

use super::model::Model;
use super::rules::V3;
use super::{How, Physics, Reference, ReferenceError};
use crate::sampling::uniform::{Seeded, Uniform};
use crate::scene::geometry::Vec3;
use crate::scene::light::LightKind;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};

/// A Monte Carlo estimate with its standard errors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct McEstimate {
    pub value: [f64; 3],
    pub std_error: [f64; 3],
    pub transmittance: [f64; 3],
    pub transmittance_se: [f64; 3],
    pub samples: u64,
    pub seed: u64,
    /// Tentative collisions taken (cost).
    pub collisions: u64,
}

impl McEstimate {
    /// z = (MC − reference)/√(SE² + error²) per channel (0 when both are 0).
    pub fn z_scores(&self, r: &Reference) -> [f64; 3] {
        std::array::from_fn(|c| {
            let d = self.value[c] - r.value[c];
            let s = (self.std_error[c].powi(2) + r.error[c].powi(2)).sqrt();
            if s > 0.0 {
                d / s
            } else if d == 0.0 {
                0.0
            } else {
                f64::INFINITY * d.signum()
            }
        })
    }

    /// As a reference (error = one standard error).
    pub fn to_reference(&self) -> Reference {
        Reference {
            value: self.value,
            error: self.std_error,
            transmittance: self.transmittance,
            transmittance_error: self.transmittance_se,
            how: How::MonteCarlo,
            converged: true,
            evaluations: self.collisions,
            note: format!("{} samples, seed {}", self.samples, self.seed),
        }
    }
}

/// A piecewise-constant control and residual majorant along a line.
struct Majorant {
    /// (t0, t1, control σ_c per channel, residual majorant μ).
    pieces: Vec<(f64, f64, V3, f64)>,
}

impl Majorant {
    fn new(model: &Model, o: Vec3, d: Vec3, len: f64, k: usize) -> Majorant {
        let mut pieces = Vec::with_capacity(k);
        for i in 0..k {
            let t0 = len * i as f64 / k as f64;
            let t1 = if i + 1 == k {
                len
            } else {
                len * (i + 1) as f64 / k as f64
            };
            let (lo, hi) = model.sigma_t_bounds(o, d, t0, t1);
            let mu = (0..3).map(|c| hi[c] - lo[c]).fold(0.0, f64::max);
            pieces.push((t0, t1, lo, mu));
        }
        Majorant { pieces }
    }

    /// ∫₀^x σ_c per channel.
    fn control_depth(&self, x: f64) -> V3 {
        let mut tau = [0.0; 3];
        for &(t0, t1, lo, _) in &self.pieces {
            if t0 >= x {
                break;
            }
            let w = t1.min(x) - t0;
            for c in 0..3 {
                tau[c] += lo[c] * w;
            }
        }
        tau
    }
}

struct Tracker<'m> {
    model: &'m Model,
    rng: Seeded,
    collisions: u64,
}

impl Tracker<'_> {
    fn u(&mut self) -> f64 {
        self.rng.next()
    }

    /// Residual ratio tracking of T over [0, x] of the line o + t·d.
    fn transmittance(&mut self, maj: &Majorant, o: Vec3, d: Vec3, x: f64) -> V3 {
        let tau = maj.control_depth(x);
        let t = [(-tau[0]).exp(), (-tau[1]).exp(), (-tau[2]).exp()];
        if t == [0.0; 3] {
            return t;
        }
        // The product of the ratio-tracking factors.
        let mut f = [1.0; 3];
        for &(t0, t1, lo, mu) in &maj.pieces {
            if t0 >= x {
                break;
            }
            if mu <= 0.0 {
                continue;
            }
            let end = t1.min(x);
            let mut s = t0;
            loop {
                s += -(1.0 - self.u()).ln() / mu;
                if s >= end {
                    break;
                }
                self.collisions += 1;
                let sig = self.model.sigma_t(o + d * s);
                for c in 0..3 {
                    f[c] *= 1.0 - ((sig[c] - lo[c]) / mu).clamp(0.0, 1.0);
                }
                // Russian roulette once the tracked factor is small: go on
                // with probability q and weight 1/q (unbiased), so a thick
                // medium under a loose majorant costs a bounded number of
                // collisions.
                let fm = f[0].max(f[1]).max(f[2]);
                if fm < ROULETTE {
                    let q = fm / ROULETTE;
                    if q > 0.0 && self.u() < q {
                        for fc in f.iter_mut() {
                            *fc /= q;
                        }
                    } else {
                        return [0.0; 3];
                    }
                }
            }
        }
        [t[0] * f[0], t[1] * f[1], t[2] * f[2]]
    }
}

/// The tracked factor below which Russian roulette starts.
const ROULETTE: f64 = 0.05;

/// One component of the position mixture.
enum Component {
    Uniform {
        a: f64,
        b: f64,
    },
    Equiangular {
        delta: f64,
        h: f64,
        th_a: f64,
        th_b: f64,
    },
    Exponential {
        rate: f64,
        len: f64,
    },
}

impl Component {
    fn sample(&self, u: f64) -> f64 {
        match *self {
            Component::Uniform { a, b } => a + (b - a) * u,
            Component::Equiangular {
                delta,
                h,
                th_a,
                th_b,
            } => delta + h * (th_a + u * (th_b - th_a)).tan(),
            Component::Exponential { rate, len } => {
                // Inverse CDF of rate·e^{−rate x}/(1 − e^{−rate len}).
                let z = -(-rate * len).exp_m1();
                -(-u * z).ln_1p() / rate
            }
        }
    }
    fn pdf(&self, x: f64) -> f64 {
        match *self {
            Component::Uniform { a, b } => {
                if x >= a && x <= b && b > a {
                    1.0 / (b - a)
                } else {
                    0.0
                }
            }
            Component::Equiangular {
                delta,
                h,
                th_a,
                th_b,
            } => {
                let lo = delta + h * th_a.tan();
                let hi = delta + h * th_b.tan();
                if x < lo || x > hi {
                    return 0.0;
                }
                h / ((th_b - th_a) * (h * h + (x - delta) * (x - delta)))
            }
            Component::Exponential { rate, len } => {
                if x < 0.0 || x > len {
                    return 0.0;
                }
                let z = -(-rate * len).exp_m1();
                rate * (-rate * x).exp() / z
            }
        }
    }
}

/// The Monte Carlo estimate of `scene` under `physics`.
pub fn estimate(
    scene: &Scene,
    physics: &Physics,
    samples: u64,
    seed: u64,
) -> Result<McEstimate, ReferenceError> {
    let model = Model::new(scene, physics)?;
    Ok(estimate_model(&model, samples, seed))
}

/// The Monte Carlo estimate of a compiled model with `samples` samples.
pub fn estimate_model(model: &Model, samples: u64, seed: u64) -> McEstimate {
    let d = model.depth;
    let (o, dir) = (model.ray.origin, model.ray.direction);
    let view = Majorant::new(model, o, dir, d, 64);
    let mut comps = vec![Component::Uniform { a: 0.0, b: d }];
    if model.lit {
        for l in &model.lights {
            let Some((w0, w1)) = l.window else { continue };
            if !(w1 > w0) {
                continue;
            }
            comps.push(Component::Uniform { a: w0, b: w1 });
            if !matches!(l.prepared.light.kind, LightKind::Cylinder { .. }) {
                let loc = l.prepared.light.location;
                let delta = (loc - o).dot(dir);
                let h = (model.ray.at(delta) - loc).length();
                if h > 0.0 && h.is_finite() {
                    let th_a = ((w0 - delta) / h).atan();
                    let th_b = ((w1 - delta) / h).atan();
                    if th_b > th_a {
                        comps.push(Component::Equiangular {
                            delta,
                            h,
                            th_a,
                            th_b,
                        });
                    }
                }
            }
        }
    }
    // The exponential component's rate: the smallest channel's mean of
    // the extinction bounds (so a density bounded below by 0 still gets
    // one).
    let mut mid = [0.0; 3];
    for &(t0, t1, lo, _) in &view.pieces {
        let (_, hi) = model.sigma_t_bounds(o, dir, t0, t1);
        for c in 0..3 {
            mid[c] += 0.5 * (lo[c] + hi[c]) * (t1 - t0);
        }
    }
    let rate = mid.iter().cloned().fold(f64::INFINITY, f64::min) / d;
    if rate * d > 0.5 && rate.is_finite() {
        comps.push(Component::Exponential { rate, len: d });
    }
    let w = 1.0 / comps.len() as f64;
    let mut tr = Tracker {
        model,
        rng: Seeded::new(seed),
        collisions: 0,
    };
    let mut mean = [0.0; 3];
    let mut m2 = [0.0; 3];
    let mut tmean = [0.0; 3];
    let mut tm2 = [0.0; 3];
    let mut scratch = Vec::new();
    for i in 0..samples {
        let pick = ((tr.u() * comps.len() as f64) as usize).min(comps.len() - 1);
        let x = comps[pick].sample(tr.u()).clamp(0.0, d);
        let pdf: f64 = comps.iter().map(|c| w * c.pdf(x)).sum();
        let mut y = [0.0; 3];
        if pdf > 0.0 {
            let t = tr.transmittance(&view, o, dir, x);
            if t != [0.0; 3] {
                let s = {
                    let tr_ref = &mut tr;
                    model.source(x, true, &mut scratch, |_, p, lr, len, _| {
                        let maj = if model.constant {
                            Majorant::new(model, p, lr.direction, len, 1)
                        } else {
                            Majorant::new(model, p, lr.direction, len, 8)
                        };
                        tr_ref.transmittance(&maj, p, lr.direction, len)
                    })
                };
                for c in 0..3 {
                    y[c] = t[c] * s[c] / pdf;
                }
            }
        }
        let tt = tr.transmittance(&view, o, dir, d);
        let n = (i + 1) as f64;
        for c in 0..3 {
            let dlt = y[c] - mean[c];
            mean[c] += dlt / n;
            m2[c] += dlt * (y[c] - mean[c]);
            let dt = tt[c] - tmean[c];
            tmean[c] += dt / n;
            tm2[c] += dt * (tt[c] - tmean[c]);
        }
    }
    let n = samples as f64;
    let se = |m2: f64| {
        if samples > 1 {
            (m2 / (n - 1.0) / n).sqrt()
        } else {
            f64::INFINITY
        }
    };
    McEstimate {
        value: mean,
        std_error: std::array::from_fn(|c| se(m2[c])),
        transmittance: tmean,
        transmittance_se: std::array::from_fn(|c| se(tm2[c])),
        samples,
        seed,
        collisions: tr.collisions,
    }
}
