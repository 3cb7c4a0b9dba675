/* flexhex_controller.h: reference C99 implementation of the flexhex real-time decoupled
 * controller step, the C twin of flexhex::control::realtime::DecoupledController::step
 * (Chen 2001, eq. 4.15: K' = D2 K(z) D1 with D1 = T_y, D2 = T_u).
 *
 * Written by `flexhex control --design FILE.toml --export ctl.h` next to the generated
 * coefficient header `ctl.h`. No allocation, no global state, no I/O: all storage is in a
 * caller-owned `flexhex_ctrl` (about 5 KB; put it in static storage on small targets).
 *
 * Signal path of one step, 6 measurements y in, 6 strut commands u out:
 *
 *     e   = T_y (r - y)                 measurement -> decoupled channel coordinates
 *     v_i = K_i(z) e_i,  i = 1..6       SOS cascade per channel, direct form II transposed
 *     u   = sat(T_u v)                  channel -> strut commands, |u_i| <= u_max_i
 *
 * Each section: w = b0 x + s1;  s1' = b1 x - a1 w + s2;  s2' = b2 x - a2 w  (a0 = 1).
 * Anti-windup (FLEXHEX_CTRL_AW_SATURATED_FEEDBACK): when a command saturates, the LAST
 * section of every channel updates its states with w_eff = T_u^-1 sat(T_u v) instead of its
 * own output w, so an integrator integrates only up to the applied limit. Identical to the
 * linear controller while nothing saturates. Sections run in the order given (the exported
 * FLEXHEX_CTRL_SOS already has identity padding first and each channel's slowest section
 * last, as the scheme needs).
 * Faults: if a command comes out non-finite (NaN/inf input or overflow), the step resets
 * every filter state, outputs zeros and counts a fault.
 *
 * Usage with the generated header:
 *
 *     #include "ctl.h"                  // FLEXHEX_CTRL_SOS, _INPUT/_OUTPUT_TRANSFORM, _U_MAX, _DT
 *     #include "flexhex_controller.h"
 *     static flexhex_ctrl ctl;
 *     if (flexhex_ctrl_init(&ctl, FLEXHEX_CTRL_DT, FLEXHEX_CTRL_SOS,
 *                           FLEXHEX_CTRL_INPUT_TRANSFORM, FLEXHEX_CTRL_OUTPUT_TRANSFORM,
 *                           FLEXHEX_CTRL_U_MAX, FLEXHEX_CTRL_AW_SATURATED_FEEDBACK) != 0) {...}
 *     every sample period:  flexhex_ctrl_step(&ctl, y, u);
 *
 * Compile the .c with any C99 compiler and link with -lm. Keep floating-point contraction
 * off (ISO modes such as -std=c99 do so in GCC/Clang) to reproduce the Rust step bit for bit
 * up to the rounding of T_u^-1.
 */
#ifndef FLEXHEX_CONTROLLER_STEP_H
#define FLEXHEX_CONTROLLER_STEP_H

#ifdef __cplusplus
extern "C" {
#endif

/** Number of channels (= struts). */
#define FLEXHEX_CTRL_CHANNELS 6
/** Second-order sections per channel (the same value as in the generated header). */
#define FLEXHEX_CTRL_MAX_SECTIONS 8

/** Anti-windup schemes (flexhex::control::AntiWindup). */
#define FLEXHEX_CTRL_AW_NONE 0
#define FLEXHEX_CTRL_AW_SATURATED_FEEDBACK 1

/** Return codes of flexhex_ctrl_init. */
#define FLEXHEX_CTRL_OK 0
/** A NULL pointer, a bad dt (not positive and finite), an unknown anti-windup scheme, or a
 *  u_max entry that is NaN or not positive (HUGE_VAL means no limit). */
#define FLEXHEX_CTRL_ERR_ARGUMENT (-1)
/** A non-finite transform entry or SOS coefficient, or a section with a0 != 1. */
#define FLEXHEX_CTRL_ERR_NONFINITE (-2)
/** Anti-windup is on and T_u is singular (no non-zero pivot). */
#define FLEXHEX_CTRL_ERR_SINGULAR (-3)

/** The controller: coefficients and state. Treat as opaque; read it through the functions. */
typedef struct flexhex_ctrl {
    double t_y[6][6];     /* output transform T_y (D1) */
    double t_u[6][6];     /* input transform T_u (D2) */
    double t_u_inv[6][6]; /* T_u^-1 (anti-windup only; zero otherwise) */
    double sos[6][FLEXHEX_CTRL_MAX_SECTIONS][6]; /* {b0, b1, b2, 1, a1, a2} per section */
    double state[6][FLEXHEX_CTRL_MAX_SECTIONS][2];
    double reference[6];  /* r, measurement coordinates */
    double u_max[6];      /* per-strut limit, HUGE_VAL for none */
    double dt;            /* sample period (s) */
    int anti_windup;      /* FLEXHEX_CTRL_AW_* */
    int saturated;        /* a command was clamped in the last step */
    unsigned long faults; /* steps with a non-finite command */
} flexhex_ctrl;

/** Initialize `c`: copy the coefficients, zero the states, the reference and the fault count.
 *
 *  dt          sample period (s), positive and finite (informational: the step does not use it)
 *  sos         [channel][section] = {b0, b1, b2, a0 = 1, a1, a2}, execution order
 *              (FLEXHEX_CTRL_SOS of the generated header)
 *  t_u         input transform T_u, f_m = T_u v (FLEXHEX_CTRL_INPUT_TRANSFORM), row-major
 *  t_y         output transform T_y, e = T_y (r - y) (FLEXHEX_CTRL_OUTPUT_TRANSFORM)
 *  u_max       per-strut command limit (> 0; HUGE_VAL for none) (FLEXHEX_CTRL_U_MAX)
 *  anti_windup FLEXHEX_CTRL_AW_NONE or FLEXHEX_CTRL_AW_SATURATED_FEEDBACK
 *
 *  Returns FLEXHEX_CTRL_OK or one of the FLEXHEX_CTRL_ERR_* codes (then `c` is unusable). */
int flexhex_ctrl_init(flexhex_ctrl *c, double dt,
                      const double sos[6][FLEXHEX_CTRL_MAX_SECTIONS][6],
                      const double t_u[6][6], const double t_y[6][6],
                      const double u_max[6], int anti_windup);

/** One control step: measurements y[6] in, strut commands u[6] out (may not alias y):
 *  u = sat(T_u K(z) T_y (r - y)). Constant time, no allocation; a non-finite command resets
 *  the states, writes zeros and counts a fault. */
void flexhex_ctrl_step(flexhex_ctrl *c, const double y[6], double u[6]);

/** Zero every filter state (the reference and the fault count are kept). */
void flexhex_ctrl_reset(flexhex_ctrl *c);

/** Set the reference r[6] (measurement coordinates) of e = r - y; zero after init. */
void flexhex_ctrl_set_reference(flexhex_ctrl *c, const double r[6]);

/** Number of steps whose command came out non-finite (each reset the controller). */
unsigned long flexhex_ctrl_faults(const flexhex_ctrl *c);

/** 1 if any strut command was clamped in the last step, else 0. */
int flexhex_ctrl_is_saturated(const flexhex_ctrl *c);

#ifdef __cplusplus
}
#endif

#endif /* FLEXHEX_CONTROLLER_STEP_H */
