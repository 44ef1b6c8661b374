//! POV-Ray's method 2: `samples Min, Max` evenly spaced positions per
//! interval, each jittered by one draw (forward only in POV-Ray), then the
//! same extra random samples as method 1 (docs/povray-media.md §4).

use super::{Placement, ViewEstimator};
use crate::color::Channel;
use crate::sampling::profile::Switches;
use crate::sampling::regular::even_position;
use crate::sampling::settings::Resolved;
use crate::sampling::tracer::{Along, IvState, Tracer};
use crate::sampling::uniform::Uniform;

/// Method 2.
pub struct Method2;

impl ViewEstimator for Method2 {
    const NAME: &'static str = "even";
    const STOP_RULE: bool = true;
    const PLACEMENT: Placement = Placement::Strata;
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
    fn position(j: u32, n: u32, r: f64, control: &Resolved, sw: &Switches) -> f64 {
        even_position(j, n, r, control.jitter, sw.jitter)
    }

    fn base_samples(control: &Resolved, _sw: &Switches) -> u64 {
        control.samples_min as u64
    }

    fn exps_per_subinterval(_sw: &Switches) -> u64 {
        0
    }
}
