//! `dpna`: the Dynamic Planning Navigation Algorithm with sliding mode tracking, after
//! "Mobile Robot Navigation Using Planning Algorithm and Sliding Mode Control in a Cluttered
//! Environment". See ARCHITECTURE.md for the module map and where each equation lives.
//!
//! The core (world, sensing, planner, control, sim, metrics, report) has no GUI or GPU
//! dependency and builds for `wasm32-unknown-unknown`.

#[cfg(feature = "gui")]
pub mod app;
pub mod atomic_file;
pub mod bench;
pub mod control;
pub mod curves;
#[cfg(feature = "render")]
pub mod export;
#[cfg(feature = "figure")]
pub mod figure;
pub mod geom;
#[cfg(feature = "render")]
pub mod headless;
pub mod link;
pub mod metrics;
pub mod planner;
#[cfg(feature = "render")]
pub mod render;
pub mod report;
pub mod rng;
pub mod sensing;
pub mod sim;
#[cfg(feature = "render")]
pub mod snapshot;
pub mod world;
