//! Presentation shared by several verbs: JSON documents, SVG figures and readable tables
//! built from the library's result structs. Nothing here computes physics.

pub mod mvs;
