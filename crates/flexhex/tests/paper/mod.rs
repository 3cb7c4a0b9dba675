//! A paper's claim, reproduced (the file name cites the equation, table or figure).

mod ch4_uw_similarity_li_eq_lo;
mod chen2001_ch2_decoupling;
mod chen2001_ch4_thm4_3_exact_hinf;
mod chen2001_corollary3_8;
mod chen2001_eq3_11;
mod chen2001_eq5_74_5_79;
mod chen2001_fig3_2_bias_theory;
mod chen2001_fig3_3_bias_claim;
mod chen2001_pointing;
mod chen2001_sec3_4_mp;
mod chen2001_sec5_3_scenario;
mod chen2001_thm4_1;
mod chen2001_thm4_3;
mod chen_mcinroy_eq28;
mod chen_mcinroy_figs2_4_calibrate;
mod lti_loop_transfers_chen2001_eq4_1_to_4_6;
mod yang2016_control;
mod yang2016_dynamics;
mod yang2016_scenarios;
