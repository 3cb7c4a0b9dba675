//! Behaviour of the library: known answers, errors, edge cases.

mod analysis_stroke;
mod analysis_stroke_pi_uvw;
mod control_design;
mod control_realtime;
mod data_quality_streaming;
mod frf_recovers_known_lti;
mod identify_errors;
mod identify_monte_carlo_thread_independence;
mod identify_noise_free_recovery;
mod identify_standard_errors;
mod isolation_iff_linear_attenuation;
mod lti_balance_badly_scaled;
mod model_joint_stiffness;
mod prioritized_errors;
mod prioritized_pointing_nonlinear;
mod prioritized_pointing_uw;
mod scenario_isolation_design_target;
mod scenario_tolerance;
mod signal_butterworth_analytic;
mod signal_excitation;
mod sim_chain_saturation;
mod sim_closed_loop;
mod sim_coriolis_vs_appendix_eq28;
mod sim_linear_zoh;
mod sim_nonlinear_physics;
mod sim_nonlinear_vs_linear;
