//! Text outputs of runs: CSV time series ([`csv`]), SVG figures ([`plot`] is the small
//! self-contained plotting module, [`figures`] chooses what to plot), and the Markdown
//! summary table ([`summary`]). Everything returns `String`s; writing files (atomically)
//! is the caller's job.

pub mod csv;
pub mod figures;
pub mod plot;
pub mod summary;
