//! Ground models: transfer mobilities from first principles.

pub mod bessel_j0;
pub mod dispersion;
pub mod halfspace;
pub mod layered;
pub mod line_source;

pub use halfspace::{HalfSpace, HalfSpaceError, LambDiscretisation, SurfaceGreen};
pub use layered::{GroundError, Layer, LayeredGround, MAX_LAYERS, halfspace_surface_compliance};
pub use line_source::{LineLength, line_transfer_mobility};
