//! The `flexhex` binary: flags, exit codes, files written, messages.

mod analysis;
mod calibrate;
mod calibrate_any_hexapod;
mod control;
mod control_c_step;
mod control_disk;
mod docs_hexapod_toml;
mod excite;
mod fmu_export;
mod foundation;
mod golden;
mod hardening;
mod identify_cli;
mod issue12_verbs;
mod lti_norm_cli;
mod mat_io;
mod mvs;
mod prioritize;
mod quality_gates;
mod reproduce_chen2001_ch4_export_lti_norm;
mod reproduce_chen2001_fig3_2;
mod reproduce_chen2001_fig3_3;
mod reproduce_isolation_outputs;
mod shard_merge;
mod stroke_dehaeze;
mod tolerance;
