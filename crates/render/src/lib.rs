#![warn(missing_docs)]
//! vipgran's synthetic camera: renders the simulated ensemble as the back-lit high-speed
//! cameras of Vip-Gran see it (Puzyrev et al. 2021, Fig. 2 and "'Synthetic' images are
//! created from these ensemble data"), so that real and synthetic footage go through the
//! same analysis.
//!
//! The camera model, in the order it is applied:
//! 1. orthographic projection along z (bottom view) or y (front view), docs/model.md
//!    "Coordinates, units, phase": col = cx + x·ppmm, row = cy + y·ppmm (bottom) or cy − z·ppmm (front);
//! 2. each rod is an opaque spherocylinder (tip-to-tip length ℓ, diameter d) whose shadow is
//!    a 2-D capsule: the projected axis segment, half-length (ℓ − d)/2 times the axis' in-plane
//!    component, widened by d/2. It is rasterised from its signed distance with exact
//!    box-filter (area) anti-aliasing ([`capsule`]); shadows combine as a union; the pistons
//!    are bands of grey `piston` outside their inner faces, and the fixed walls optional thin
//!    lines ([`pistons`]);
//! 3. a back-light `background` with a smooth radial fall-off, the shadow level `shadow`,
//!    optional motion blur over `exposure_us` ([`motion`]) and a Gaussian blur of σ
//!    `blur_sigma_px` for the optics ([`optics`]), applied where the image is not the smooth
//!    back-light (`dirty.rs`);
//! 4. read noise (σ `noise_sigma`) and shot noise (variance `shot_noise`·signal) seeded by
//!    (seed, view, frame) ([`noise`]), the response curve (`gamma`), and 8- or 16-bit
//!    quantisation ([`frame`]). Grey levels are given on the 8-bit scale and scaled by
//!    65535/255 for 16-bit frames.
//!
//! [`Renderer`] draws one frame (it is `Sync`: callers render frames in parallel).

pub mod capsule;
mod dirty;
mod dispatch;
pub mod frame;
pub mod motion;
pub mod noise;
pub mod optics;
pub mod pistons;
mod renderer;

pub use config::{ParseViewError, View};
pub use frame::{Frame, Pixel};
pub use renderer::Renderer;
