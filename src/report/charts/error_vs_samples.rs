//! Error against samples per ray: relative RMSE against the mean view-ray
//! media samples per ray (summary.csv), in the layout of
//! [`super::error_vs_time`]. Drawn only for experiments with sweeps.

use super::{render, slug, tradeoff, Chart, DrawError};
use crate::report::data::{Cell, Results};

/// The sample cost of a cell: mean view-ray samples per ray.
fn cost(c: &Cell) -> Option<f64> {
    c.samples_mean
}

/// One chart per scene group; none without sweeps.
pub fn charts(r: &Results) -> Result<Vec<Chart>, DrawError> {
    tradeoff::figures(
        r,
        "samples per ray",
        "view-ray media samples (samples per ray)",
        cost,
    )
    .into_iter()
    .map(|(group, fig)| {
        render(
            format!("error-vs-samples-{}", slug(&group)),
            format!("Error against samples per ray: {group} scenes"),
            format!(
                "Relative RMSE (mean over channels) against the mean view-ray media samples per ray, both \
                 log scale; one line per configuration across its sweep, Pareto frontier ringed on the grey \
                 band. Errors below {} (rounding) are drawn at {}, errors above {} (blow-ups) at {}.",
                tradeoff::FLOOR,
                tradeoff::FLOOR,
                tradeoff::CEILING,
                tradeoff::CEILING
            ),
            &fig,
        )
    })
    .collect()
}
