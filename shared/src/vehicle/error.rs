//! Errors of the vehicle models.

/// Errors of the vehicle models (loading and validating data files and grids).
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The engine table file is malformed (format, shapes, values).
    #[error("engine data: {0}")]
    EngineData(String),
    /// The aerodynamic fit file or the table grid is malformed.
    #[error("aerodynamic data: {0}")]
    AeroData(String),
    /// The file is not valid JSON for its format.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
}
