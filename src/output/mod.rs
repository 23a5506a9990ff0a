//! Everything that leaves the program as a file.
pub mod append;
pub mod atomic;
pub mod colormap;
pub mod frames;
pub mod lock;
pub mod npy;
pub mod plot;
