//! The variance/confidence stop rule of methods 1 and 2
//! (povray-media.md §1.4 step 4, §3.2).
//!
//! After an interval's minimum samples, POV-Ray keeps sampling while the
//! variance of the mean, Va = (Σx²/n − (Σx/n)²)/n, is at or above
//! Threshold[n−1] = Variance·chdtri(n, c)/chdtri(Max−1, c) on some channel.
//! The cap is tested after sampling, so up to Max+1 samples are taken.

use super::chi2::{Chi2DomainError, Chi2Routine};
use super::profile::{StopTest, Switches};
use crate::color::{Channel, Rgb};

/// POV-Ray's `EPSILON`, used when chdtri(Max−1, c) is not positive.
const THRESHOLD_EPSILON: f64 = 1.0e-10;

/// The stop rule of one configuration: its threshold table and switches.
#[derive(Clone, Debug, PartialEq)]
pub struct StopRule {
    /// `thresholds[n−1]` for n = 1 … Max (POV-Ray's `Sample_Threshold`).
    pub thresholds: Vec<f64>,
    pub max: u32,
    /// The cap is tested after sampling (Max+1 samples possible).
    pub max_plus_one: bool,
    /// The rule never decides on fewer samples than this.
    pub min_n: u32,
    pub test: StopTest,
}

impl StopRule {
    /// Builds the rule for `max` samples at `confidence` and `variance`.
    pub fn new(
        max: u32,
        confidence: f64,
        variance: f64,
        sw: &Switches,
    ) -> Result<Self, Chi2DomainError> {
        Ok(StopRule {
            thresholds: threshold_table(max, confidence, variance, sw.chi2)?,
            max,
            max_plus_one: sw.max_plus_one,
            min_n: sw.stop_min_n,
            test: sw.stop_test,
        })
    }

    /// True when sampling may stop with `n` samples and variance of the
    /// mean `va`.
    #[inline]
    pub fn satisfied<T: Channel>(&self, n: u32, va: Rgb<T>) -> bool {
        if n < self.min_n {
            return false;
        }
        let t = self.thresholds[(n - 1) as usize];
        match self.test {
            // POV-Ray keeps sampling while Va >= threshold on some channel;
            // a NaN Va (overflowed sums) therefore stops it.
            StopTest::SignedAny => !va.0.iter().any(|&c| c.to_f64() >= t),
            // 3.8's IsNearZero takes the threshold as a colour channel.
            StopTest::AbsAll => {
                let t = T::from_f64(t);
                va.0.iter().all(|&c| c.abs() < t)
            }
        }
    }

    /// True when, after a sample, `n` samples reach the cap.
    #[inline]
    pub fn capped(&self, n: u32) -> bool {
        if self.max_plus_one {
            n > self.max
        } else {
            n >= self.max
        }
    }
}

/// POV-Ray's `Sample_Threshold` table (PostProcess): with
/// t = Variance / chdtri(Max−1, c) (or Variance·1e-10 when that quantile is
/// not positive), Threshold[i] = t·chdtri(i+1, c) for i < Max. With Max = 1
/// the table is the single entry 0.
pub fn threshold_table(
    max: u32,
    confidence: f64,
    variance: f64,
    routine: Chi2Routine,
) -> Result<Vec<f64>, Chi2DomainError> {
    if max <= 1 {
        return Ok(vec![0.0]);
    }
    let q = routine.chdtri((max - 1) as f64, confidence)?;
    let t = if q > 0.0 {
        variance / q
    } else {
        variance * THRESHOLD_EPSILON
    };
    (0..max)
        .map(|i| {
            let qi = routine.chdtri((i + 1) as f64, confidence)?;
            // 0·∞ (variance 0 with an infinite exact quantile) means "no
            // tolerance": the threshold is 0, as for any finite quantile.
            Ok(if t == 0.0 { 0.0 } else { t * qi })
        })
        .collect()
}

/// Va = (Σx²/n − (Σx/n)²)/n per channel, at channel precision, formed as
/// POV-Ray forms it with n⁻¹ = 1/n.
#[inline]
pub fn variance_of_mean<T: Channel>(te: Rgb<T>, te2: Rgb<T>, n: u32) -> Rgb<T> {
    let inv = 1.0 / n as f64;
    let mean = te.scale(inv);
    (te2.scale(inv) - mean * mean).scale(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pov_thresholds_match_the_spec_example() {
        // povray-media.md §3.2: Variance 1/128, conf 0.9, Max 10.
        let t = threshold_table(10, 0.9, 1.0 / 128.0, Chi2Routine::Pov).unwrap();
        let expected = [
            3.16e-5, 3.90e-4, 1.113e-3, 1.967e-3, 3.038e-3, 4.075e-3, 5.323e-3, 6.452e-3,
            7.8125e-3, 8.996e-3,
        ];
        for (got, want) in t.iter().zip(expected) {
            assert!((got / want - 1.0).abs() < 2e-3, "{got} vs {want}");
        }
        assert!((t[8] * 128.0 - 1.0).abs() < 1e-15);
    }

    #[test]
    fn variance_of_one_sample_is_zero() {
        let x = Rgb::<f64>::new(0.3, 0.7, 1.1);
        assert_eq!(variance_of_mean(x, x * x, 1), Rgb::ZERO);
    }
}
