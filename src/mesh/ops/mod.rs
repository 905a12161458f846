//! Local edits: edge flip, edge split, half-edge collapse.
//!
//! Each edit comes as `can_X` (a dry run that says why not) and `X` (which
//! applies a valid edit or changes nothing and returns the same error).

mod collapse;
mod flip;
mod split;

pub use collapse::CollapseError;
pub use flip::FlipError;
pub use split::SplitError;
