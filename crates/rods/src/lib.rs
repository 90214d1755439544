//! vipgran's rod-level tracking: velocity and rotation of the rods' centres, not of the
//! features on their spinning tips (docs/rod-tracking.md).
//!
//! In an orthographic shadow the midpoint of a spherocylinder's projected axis is exactly the
//! projection of its centre, at any tilt, so a rod measured as a whole has no rotation bias.
//! Shadows overlap in dense gases, so rods are not segmented blob by blob: each frame's
//! shadow darkness ([`darkness`]) is explained by a union of smooth capsules whose centres,
//! in-plane angles and projected lengths are fitted by Gauss-Newton, rod by rod with the
//! others fixed ([`scene`], analysis by synthesis). [`RodTracker`] seeds each frame's fit
//! with the previous frame's rods moved by their predicted motion, detects new rods in
//! shadow that no rod explains ([`detect`]), and links the rods measured in consecutive
//! frames. [`RodProfiles`] bins the links by the rods' centres into velocity and in-plane
//! rotation profiles.

#![warn(missing_docs)]

pub mod capsule_model;
pub mod darkness;
pub mod detect;
mod profiles;
pub mod scene;
mod tracker;

pub use capsule_model::{angle_difference, EdgeModel, RodShape};
pub use profiles::{RodLinks, RodProfiles, RotationProfiles};
pub use tracker::{RodFrame, RodLink, RodObservation, RodParams, RodTracker, END_ON_FRACTION, MEASUREMENT_GATES};
