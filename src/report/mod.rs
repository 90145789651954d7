//! Rendering of study results: Markdown and CSV tables, figures (plotters, SVG and PNG), progress on
//! standard error, and the output directory written atomically file by file. The only I/O of the studies lives here.

pub mod figures;
pub mod fleet;
pub mod gap;
pub mod paper;
pub mod progress;
pub mod sim;
pub mod sweep;
pub mod table;
