//! Control (eqs. 62-79).
