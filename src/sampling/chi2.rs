//! Chi-square quantiles (placeholder until the chi2 branch is merged).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Chi2Routine {
    Pov,
    Exact,
}
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Illegal values in chdtri(): df = {df}, y = {y}")]
pub struct Chi2DomainError {
    pub df: f64,
    pub y: f64,
}
impl Chi2Routine {
    pub fn chdtri(self, df: f64, y: f64) -> Result<f64, Chi2DomainError> {
        let _ = (df, y);
        Ok(1.0)
    }
}
