//! Cross-checks against independent tools (values stored under tests/data/ with the script that made them).

mod control_margins_python_control;
mod control_tustin_scipy;
mod disk_margins;
mod identify_scipy_reference;
mod lti_lyap_kronecker_oracle;
mod lti_reference_python_control;
mod prioritized_numpy;
mod scipy_butter_sosfilt;
mod scipy_welch_csd_coherence;
mod sim_zoh_scipy;
mod tolerance_numpy;
