//! vipgran's synthetic camera: renders the simulated ensemble as the back-lit high-speed
//! cameras of Vip-Gran see it (Puzyrev et al. 2021, Fig. 2 and "'Synthetic' images are
//! created from these ensemble data"), so that real and synthetic footage go through the
//! same analysis.
//!
//! The camera model, in the order it is applied:
//! 1. orthographic projection along z (bottom view) or y (front view), DESIGN.md
//!    "Coordinates": col = cx + x·ppmm, row = cy + y·ppmm (bottom) or cy − z·ppmm (front);
//! 2. each rod is an opaque spherocylinder whose shadow is a 2-D capsule, rasterised
//!    exactly from its signed distance with analytic anti-aliasing ([`capsule`]); shadows
//!    combine as a union; the pistons are dark bands outside their inner faces, and the
//!    fixed walls optional thin lines ([`pistons`]);
//! 3. a back-light with a smooth radial fall-off, a shadow level, optional motion blur over
//!    the exposure ([`motion`]) and a Gaussian blur for the optics ([`optics`]);
//! 4. read and shot noise seeded by (seed, view, frame) ([`noise`]), gamma, and 8- or 16-bit
//!    quantisation ([`frame`]).
//!
//! [`Renderer`] draws one frame; [`stream()`] renders an iterator of snapshots in parallel, in
//! order, with bounded memory.

pub mod capsule;
mod dirty;
mod dispatch;
pub mod frame;
pub mod motion;
pub mod noise;
pub mod optics;
pub mod pistons;
mod renderer;
pub mod stream;
mod view;

pub use frame::{Frame, Pixel};
pub use renderer::Renderer;
pub use stream::{stream, stream_u16, Stream};
pub use view::{ParseViewError, View};
