//! The seam for view-ray estimators: every way of estimating a ray's
//! radiance and transmittance is one `ViewEstimator` in its own file and
//! one row of the registry below. POV-Ray's three methods are the first
//! rows (docs/povray-media.md §3 to §5).
//!
//! The registry (the `estimators!` macro in `scene::keywords`, beside the
//! `method` keyword it names) generates [`Method`] there and `dispatch!`
//! here, the one match that maps a [`Method`] to its estimator type. Everything else in the harness asks
//! the estimator through the trait, so the compiler lists every item a new
//! estimator must fill in (the trait has no default items) and every place
//! that must learn of a new row (the generated matches are exhaustive).
//!
//! To add an estimator: write `NAME.rs` here implementing
//! `ViewEstimator`, and add one row to `estimators!` (the row also
//! declares the module).

use super::profile::Switches;
use super::settings::Resolved;
use super::tracer::{Along, IvState, Tracer};
use super::uniform::Uniform;
use crate::color::Channel;
pub use crate::scene::keywords::Method;

/// Where an estimator puts the minimum samples of an interval: what the
/// coverage measures need to compute the exact moments of the first pass
/// (docs/coverage.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// Independent uniform positions (method 1).
    Uniform,
    /// One sample per stratum, jittered (method 2).
    Strata,
    /// Neither: adaptive or recursive positions (method 3).
    Adaptive,
}

/// One view-ray estimator. Implementations are unit types; every item is
/// required, so a new estimator cannot silently take another's path.
pub(crate) trait ViewEstimator {
    /// A short name for listings.
    const NAME: &'static str;
    /// True when a stop rule decides the number of samples (its events
    /// are scored by the coverage measures).
    const STOP_RULE: bool;
    /// Where the minimum samples go.
    const PLACEMENT: Placement;
    /// True when samples return the unattenuated source term C = ds·S and
    /// the estimator combines them itself (method 3); false when each
    /// sample is attenuated from its interval's start and summed into the
    /// interval (methods 1 and 2).
    const DEFERRED: bool;
    /// True when the estimator estimates the whole ray itself (the modern
    /// estimators of docs/radiance.md): `view` leaves its radiance and
    /// transmittance in the tracer's buffers, and the plan precomputes the
    /// majorants and transmittance estimators it needs.
    const WHOLE_RAY: bool;
    /// True when the estimator scores only at real collisions (delta
    /// tracking's analogue estimator): it is then biased where an emitting
    /// medium has no extinction (docs/radiance.md).
    const COLLISIONS_ONLY: bool;

    /// Samples every view-ray interval of one estimate, leaving te/samples
    /// and od/samples as each interval's estimates.
    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, ivs: &mut [IvState<T>]);

    /// Samples the intervals of one shadow ray, `along` it.
    fn shadow<T: Channel, U: Uniform>(
        t: &mut Tracer<'_, T, U>,
        along: Along,
        ivs: &mut [IvState<T>],
    );

    /// The fraction of its interval at which minimum sample `j` of `n`
    /// lies, for the uniform draw `r`.
    fn position(j: u32, n: u32, r: f64, control: &Resolved, sw: &Switches) -> f64;

    /// View-ray samples one interval takes before any adaptive step.
    fn base_samples(control: &Resolved, sw: &Switches) -> u64;

    /// The exp calls the estimator's own combination makes per
    /// sub-interval (for the bare loop of `mediabench bench`; 0 without
    /// sub-intervals).
    fn exps_per_subinterval(sw: &Switches) -> u64;
}

/// The interval items a whole-ray estimator (methods 4 to 8) has but
/// never uses: it samples the whole ray in `view` and casts its shadow
/// rays with its transmittance estimator, so these items only keep the
/// seam total. One definition for all of them; POV-Ray's methods write
/// their own.
macro_rules! whole_ray_interval_items {
    () => {
        fn shadow<T: $crate::color::Channel, U: $crate::sampling::Uniform>(
            t: &mut $crate::sampling::tracer::Tracer<'_, T, U>,
            along: $crate::sampling::tracer::Along,
            ivs: &mut [$crate::sampling::tracer::IvState<T>],
        ) {
            // Never reached: a whole-ray estimator casts its shadow rays
            // with the configured transmittance estimator, not through
            // the intervals. Method 1's shadow sampling keeps the seam
            // total.
            t.regular_shadow::<Self>(along, ivs);
        }

        #[inline(always)]
        fn position(
            _j: u32,
            _n: u32,
            r: f64,
            _control: &$crate::sampling::settings::Resolved,
            _sw: &$crate::sampling::profile::Switches,
        ) -> f64 {
            r
        }

        /// No fixed per-interval minimum: the budget is per ray (`samples`).
        fn base_samples(
            _control: &$crate::sampling::settings::Resolved,
            _sw: &$crate::sampling::profile::Switches,
        ) -> u64 {
            0
        }

        fn exps_per_subinterval(_sw: &$crate::sampling::profile::Switches) -> u64 {
            0
        }
    };
}
pub(crate) use whole_ray_interval_items;

/// Declares each registered estimator's file as a module of this one.
macro_rules! declare_modules {
    (() $($variant:ident = $number:literal => $file:ident :: $ty:ident, $doc:literal;)*) => {
        $(pub(crate) mod $file;)*
    };
}
pub(crate) use declare_modules;
crate::scene::keywords::estimators!(crate::sampling::estimators::declare_modules!());

/// Runs `$body` with `$E` bound to the estimator type of `$method`. The
/// only match on [`Method`] outside the registry's generated code.
macro_rules! dispatch {
    ($method:expr, $E:ident => $body:expr) => {
        $crate::scene::keywords::estimators!(crate::sampling::estimators::dispatch_rows!(
            $method, $E, $body
        ))
    };
}

macro_rules! dispatch_rows {
    (($method:expr, $E:ident, $body:expr) $($variant:ident = $number:literal => $file:ident :: $ty:ident, $doc:literal;)*) => {
        match $method {
            $($crate::sampling::estimators::Method::$variant => {
                #[allow(unused_imports)]
                use $crate::sampling::estimators::ViewEstimator as _;
                type $E = $crate::sampling::estimators::$file::$ty;
                $body
            })*
        }
    };
}

pub(crate) use dispatch;
pub(crate) use dispatch_rows;

impl Method {
    /// The estimator's short name.
    pub fn name(self) -> &'static str {
        dispatch!(self, E => E::NAME)
    }

    /// True when a stop rule decides the samples (methods 1 and 2).
    pub fn stop_rule(self) -> bool {
        dispatch!(self, E => E::STOP_RULE)
    }

    /// Where the minimum samples go.
    pub fn placement(self) -> Placement {
        dispatch!(self, E => E::PLACEMENT)
    }

    /// The exp calls per sub-interval of the estimator's combination.
    pub fn exps_per_subinterval(self, sw: &Switches) -> u64 {
        dispatch!(self, E => E::exps_per_subinterval(sw))
    }

    /// True when the estimator scores only at real collisions.
    pub fn collisions_only(self) -> bool {
        dispatch!(self, E => E::COLLISIONS_ONLY)
    }

    /// True when the estimator estimates the whole ray (docs/radiance.md).
    pub fn whole_ray(self) -> bool {
        dispatch!(self, E => E::WHOLE_RAY)
    }

    /// True when samples are combined by the estimator itself.
    pub fn deferred(self) -> bool {
        dispatch!(self, E => E::DEFERRED)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyword_values_are_unique_and_round_trip() {
        for &m in Method::ALL {
            assert_eq!(Method::from_number(m.number() as i64), Some(m));
        }
        assert_eq!(Method::from_number(0), None);
        assert_eq!(
            Method::ALL.iter().map(|m| m.number()).collect::<Vec<_>>(),
            [1, 2, 3, 4, 5, 6, 7, 8]
        );
    }

    #[test]
    fn only_the_regular_methods_run_a_stop_rule() {
        assert!(Method::Random.stop_rule() && Method::Even.stop_rule());
        assert!(!Method::Adaptive.stop_rule());
        assert_eq!(Method::Even.placement(), Placement::Strata);
    }
}
