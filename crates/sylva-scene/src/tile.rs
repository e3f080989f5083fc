//! The tile: the scene's horizontal extent and its boundary condition.

/// What happens at the tile's side faces (PHYSICS.md, "Boundary condition").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// The tile repeats without end in x and y.
    #[default]
    Periodic,
    /// Nothing repeats; rays leaving sideways escape (up) or are lost (down).
    Open,
}

/// The scene's tile [x0, x1] × [y0, y1] (m).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tile {
    /// West and east edges.
    pub x: [f64; 2],
    /// South and north edges.
    pub y: [f64; 2],
    /// Boundary condition.
    pub boundary: Boundary,
}

impl Tile {
    /// Width in x (m).
    pub fn width(&self) -> f64 {
        self.x[1] - self.x[0]
    }
    /// Depth in y (m).
    pub fn depth(&self) -> f64 {
        self.y[1] - self.y[0]
    }
    /// Horizontal area (m²).
    pub fn area(&self) -> f64 {
        self.width() * self.depth()
    }
}
