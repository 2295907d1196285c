//! The shape of a membrane's lattice.

use serde::{Deserialize, Serialize};

/// What the lattice is, which fixes how a pressure load is spread over the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LatticeShape {
    /// One closed ring in the plane (2D cross-section of a tube).
    Ring,
    /// A cylindrical tube of rings along the x axis (3D).
    Tube,
    /// Two planar walls `y = centre ± half_width` along x (2D channel).
    Channel,
}
