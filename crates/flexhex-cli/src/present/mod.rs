//! Presentation shared by several verbs (reports, figures), so that no verb imports another.

pub mod calibrate;
