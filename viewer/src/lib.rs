//! # quadload-viewer
//!
//! The interactive flight viewer: a flight as data ([`flight::Flight`]: the scenario's world,
//! the bodies placed at every frame, the reference as a ghost, the cable, the corridor, the
//! plotted series and the marked events), built from a flight's files ([`files`]) or by any
//! program that flew one ([`assemble`]), and written as one self-contained HTML page
//! ([`page`]) that plays, pauses, scrubs and links its plots to the time.
//!
//! - [`flight`]: the data model and what must hold of it ([`flight::Flight::check`]);
//! - [`table`]: the master's result CSV, columns by name;
//! - [`assemble`]: a flight from a scenario, a reference (and corridor) and a flown table,
//!   for either vehicle ([`assemble::ViewedVehicle`]); every vertex by the physics' placement
//!   of the bodies, every clearance by the planner's exact distances;
//! - [`files`]: the companions of a result found or given (`quadload view`);
//! - [`page`]: the HTML (inline script, style and data; no network);
//! - [`error`]: the one error type, naming file, field and expectation.
//!
//! Modules import in one direction: `flight` <- `table`, `error` <- `assemble` <- `files`;
//! `flight` <- `page`. The page computes nothing of the physics: the script only draws the
//! numbers written here.

pub mod assemble;
pub mod error;
pub mod files;
pub mod flight;
pub mod page;
pub mod table;

pub use error::ViewerError;
pub use flight::Flight;
pub use page::Page;
