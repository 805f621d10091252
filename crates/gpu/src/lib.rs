//! Internal wgpu helpers shared by Onde's crates: bind-group-layout entries
//! ([`bindings`]), GPU pass timers ([`timing`]), WGSL files composed with
//! their prelude ([`shader`]), render pipeline and target builders
//! ([`render`]) and a blocking buffer read-back ([`readback`]).
//!
//! Not a stable API: embed `onde-sph` and `onde-water` instead.

#![warn(missing_docs)]

pub mod bindings;
pub mod indirect;
pub mod readback;
pub mod render;
pub mod shader;
pub mod timing;

pub use indirect::IndirectInstances;
pub use readback::{ReadBackError, read_buffer, read_rows, read_texture};
pub use shader::Kernel;
pub use timing::PassTimer;
