//! vipgran's figures and report: plain data in, PNG files and one self-contained HTML page out.
//!
//! Each figure kind of the paper (Puzyrev et al., Sci. Rep. 2021) has its own module and
//! function:
//!
//! - [`profile_figure`]: profiles along x with error bars against ground-truth lines
//!   (density, Fig. 3; E_T at chosen frames, Fig. 6);
//! - [`space_time_figure`]: space-time maps, x horizontal and frame number vertical, panels
//!   side by side with one colour scale and the pistons drawn in (Figs. 4 and 8);
//! - [`vectors_figure`]: a frame with its tracked displacements drawn over it (Fig. 5);
//! - [`heatmap_figure`]: the calibration map of an error against two analysis parameters;
//! - [`write_report_html`]: one HTML page embedding the figures and tables of parameters and
//!   metrics, readable in a browser with no network.
//!
//! Text is drawn with DejaVu Sans, embedded in the crate, so figures render on a machine with
//! no fonts installed. Every file is written to a temporary name and renamed into place, so a
//! reader never sees half a figure. Errors name the output path.

#![warn(missing_docs)]

mod colorbar;
pub mod colormap;
mod error;
mod font;
mod heatmap;
mod html;
mod output;
mod profile;
mod space_time;
mod vectors;

pub use error::Error;
pub use heatmap::{heatmap_figure, HeatmapPlot};
pub use html::{write_report_html, Figure, Report, Section, Table};
pub use profile::{profile_figure, Curve, CurveKind, ProfilePlot};
pub use space_time::{space_time_figure, Panel, SpaceTimePlot, NAN_GREY, PISTON_GREY};
pub use vectors::{rods_figure, vectors_figure, Outline};
