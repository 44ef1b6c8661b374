//! POV-Ray's method 1: `samples Min, Max` random positions per interval,
//! then extra random samples while the variance/confidence stop rule fails
//! (docs/povray-media.md §3.2).

use super::{Placement, ViewEstimator};
use crate::color::Channel;
use crate::sampling::profile::Switches;
use crate::sampling::settings::Resolved;
use crate::sampling::tracer::{Along, IvState, Tracer};
use crate::sampling::uniform::Uniform;

/// Method 1.
pub struct Method1;

impl ViewEstimator for Method1 {
    const NAME: &'static str = "random";
    const STOP_RULE: bool = true;
    const PLACEMENT: Placement = Placement::Uniform;
    const DEFERRED: bool = false;
    const WHOLE_RAY: bool = false;
    const COLLISIONS_ONLY: bool = false;

    fn view<T: Channel, U: Uniform>(t: &mut Tracer<'_, T, U>, ivs: &mut [IvState<T>]) {
        t.regular_view::<Self>(ivs);
    }

    fn shadow<T: Channel, U: Uniform>(
        t: &mut Tracer<'_, T, U>,
        along: Along,
        ivs: &mut [IvState<T>],
    ) {
        t.regular_shadow::<Self>(along, ivs);
    }

    #[inline(always)]
    fn position(_j: u32, _n: u32, r: f64, _control: &Resolved, _sw: &Switches) -> f64 {
        r
    }

    fn base_samples(control: &Resolved, _sw: &Switches) -> u64 {
        control.samples_min as u64
    }

    fn exps_per_subinterval(_sw: &Switches) -> u64 {
        0
    }
}
