//! Chi-square quantiles.
