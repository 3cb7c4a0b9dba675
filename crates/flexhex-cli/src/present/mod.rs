//! Presentation shared by several verbs: JSON documents, SVG figures, reports and readable
//! tables built from the library's result structs, so that no verb imports another. Nothing
//! here computes physics.

pub mod chen2001_fig3_2;
pub mod chen2001_fig3_3;
pub mod frf_csv;
pub mod mvs;
pub mod shard;
pub mod tolerance;
