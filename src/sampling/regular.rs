//! Methods 1 and 2: a fixed number of samples per interval, then extra
//! random samples while the stop rule fails (docs/povray-media.md §3.2, §4).
//!
//! Method 1 samples at u = r. Method 2 samples evenly at
//! u = (j + 0.5)/n + r·jitter/n: POV-Ray's jitter only ever moves a sample
//! forward, past the interval's end for jitter near 1 (the `jitter` switch
//! offers a centred form bounded to the stratum). Both take one draw per
//! sample, even at jitter 0. The extra samples of either method are
//! uniform (method-1 style) and come only after every interval's minimum
//! samples, interval by interval.

use super::estimators::ViewEstimator;
use super::profile::JitterForm;
use super::stoprule::{variance_of_mean_inv, StopSums};
use super::tracer::{Along, IvState, Tracer};
use super::uniform::Uniform;
use super::StopEvent;
use crate::color::{Channel, Rgb};

/// One view-ray interval under the stop loop: its extra samples are
/// uniform (method-1 style), one draw each.
struct Extra<'t, 'a, T: Channel, U: Uniform> {
    tracer: &'t mut Tracer<'a, T, U>,
    iv: &'t mut IvState<T>,
}

impl<T: Channel, U: Uniform> StopSums<T> for Extra<'_, '_, T, U> {
    #[inline(always)]
    fn n(&self) -> u32 {
        self.iv.samples
    }

    #[inline(always)]
    fn va(&self) -> Rgb<T> {
        self.tracer.interval_va(self.iv)
    }

    #[inline(always)]
    fn take(&mut self) -> bool {
        if self.tracer.over_budget() {
            return false;
        }
        let u = self.tracer.draw();
        self.tracer.sample(Along::View, self.iv, u, false);
        true
    }
}

/// Method 2's position of sample `j` of `n` for draw `r`.
#[inline(always)]
pub fn even_position(j: u32, n: u32, r: f64, jitter: f64, form: JitterForm) -> f64 {
    let n = n as f64;
    let j = j as f64;
    match form {
        JitterForm::Forward => (j + 0.5) / n + (r * jitter / n),
        JitterForm::Centred => {
            let u = (j + 0.5 + jitter * (r - 0.5)) / n;
            u.clamp(j / n, (j + 1.0) / n)
        }
    }
}

impl<T: Channel, U: Uniform> Tracer<'_, T, U> {
    /// The variance of an interval's mean, Va: POV-Ray's
    /// (Σx²/n − (Σx/n)²)/n at channel precision, or under `stable_numerics`
    /// Welford's M2/n² in double, which neither cancels nor overflows.
    #[inline]
    fn interval_va(&self, iv: &IvState<T>) -> Rgb<T> {
        if self.plan.sw.stable_numerics {
            let n2 = iv.samples as f64 * iv.samples as f64;
            Rgb::from_f64(Rgb(iv.m2.map(|m| m / n2)))
        } else {
            let n = iv.samples as usize;
            let inv = match &self.plan.stop {
                Some(rule) if n < rule.inv.len() => rule.inv[n],
                _ => 1.0 / n as f64,
            };
            variance_of_mean_inv(iv.te, iv.te2, inv)
        }
    }

    /// Samples every view-ray interval with `E`'s positions (methods 1
    /// or 2), then the extra variance-driven samples.
    pub(crate) fn regular_view<E: ViewEstimator>(&mut self, ivs: &mut [IvState<T>]) {
        let plan = self.plan;
        for iv in ivs.iter_mut() {
            let min = plan.interval_min(iv.ds);
            for j in 0..min {
                let u = self.regular_position::<E>(j, min);
                self.sample(Along::View, iv, u, false);
            }
        }
        let Some(rule) = plan.stop.as_ref() else {
            return;
        };
        for (index, iv) in ivs.iter_mut().enumerate() {
            let capped = rule.drive(&mut Extra {
                tracer: &mut *self,
                iv: &mut *iv,
            });
            let n = iv.samples;
            let va = self.interval_va(iv);
            self.stop_event(StopEvent {
                interval: index as u32,
                n,
                capped,
                mean: iv.te.scale(1.0 / n as f64).to_array(),
                va: va.to_array(),
            });
        }
    }
}

impl<T: Channel, U: Uniform> Tracer<'_, T, U> {
    /// Samples a shadow ray's intervals with `E`'s positions: the minimum
    /// samples only, and one per interval when every density is a plain
    /// colour (§6.3).
    pub(crate) fn regular_shadow<E: ViewEstimator>(
        &mut self,
        along: Along,
        ivs: &mut [IvState<T>],
    ) {
        let plan = self.plan;
        for iv in ivs.iter_mut() {
            let min = plan.interval_min(iv.ds);
            for j in 0..min {
                let u = self.regular_position::<E>(j, min);
                self.sample(along, iv, u, false);
                if plan.all_plain {
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_jitter_moves_samples_forward_only() {
        // jitter 1, n = 1: u in [0.5, 1.5).
        assert_eq!(even_position(0, 1, 0.0, 1.0, JitterForm::Forward), 0.5);
        assert!((even_position(0, 1, 0.999, 1.0, JitterForm::Forward) - 1.499).abs() < 1e-12);
    }

    #[test]
    fn centred_jitter_stays_in_its_stratum() {
        for &r in &[0.0, 0.25, 0.5, 0.999] {
            let u = even_position(2, 4, r, 3.0, JitterForm::Centred);
            assert!((0.5..=0.75).contains(&u), "{u}");
        }
    }
}
