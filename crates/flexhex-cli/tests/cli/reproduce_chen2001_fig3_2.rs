//! `flexhex reproduce chen2001-fig3.2` rejects `--experiments 1` as an input error and writes
//! nothing. The paper's claims are tested through the library
//! (crates/flexhex/tests/paper_chen2001_fig3_2_bias_theory.rs); the numbers by the golden test.

use crate::common;

#[test]
fn too_few_experiments_is_an_input_error() {
    common::assert_one_experiment_rejected("chen2001-fig3.2");
}
