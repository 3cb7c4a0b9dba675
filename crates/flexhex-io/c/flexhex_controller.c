/* flexhex_controller.c: reference C99 implementation of the flexhex real-time decoupled
 * controller step; see flexhex_controller.h for the API and the signal path. Mirrors
 * flexhex::control::realtime::DecoupledController::step operation for operation (same
 * summation order), so results agree with the Rust step to rounding of T_u^-1. */
#include "flexhex_controller.h"

#include <limits.h>
#include <math.h>
#include <stddef.h>

#define NSEC FLEXHEX_CTRL_MAX_SECTIONS

/* y = m x, summed over j = 0..5 in order (as nalgebra's gemv). */
static void matvec6(const double m[6][6], const double x[6], double y[6])
{
    int i, j;
    for (i = 0; i < 6; ++i) {
        double acc = m[i][0] * x[0];
        for (j = 1; j < 6; ++j) {
            acc = m[i][j] * x[j] + acc;
        }
        y[i] = acc;
    }
}

/* inv = a^-1 by Gauss-Jordan elimination with partial pivoting; 0 if a pivot is zero or the
 * result is not finite. */
static int invert6(const double a[6][6], double inv[6][6])
{
    double m[6][12];
    int i, j, k;
    for (i = 0; i < 6; ++i) {
        for (j = 0; j < 6; ++j) {
            m[i][j] = a[i][j];
            m[i][6 + j] = (i == j) ? 1.0 : 0.0;
        }
    }
    for (k = 0; k < 6; ++k) {
        int p = k;
        double best = fabs(m[k][k]);
        double piv;
        for (i = k + 1; i < 6; ++i) {
            if (fabs(m[i][k]) > best) {
                best = fabs(m[i][k]);
                p = i;
            }
        }
        if (!(best > 0.0)) {
            return 0;
        }
        if (p != k) {
            for (j = 0; j < 12; ++j) {
                double t = m[k][j];
                m[k][j] = m[p][j];
                m[p][j] = t;
            }
        }
        piv = m[k][k];
        for (j = 0; j < 12; ++j) {
            m[k][j] /= piv;
        }
        for (i = 0; i < 6; ++i) {
            if (i != k && m[i][k] != 0.0) {
                double f = m[i][k];
                for (j = 0; j < 12; ++j) {
                    m[i][j] -= f * m[k][j];
                }
            }
        }
    }
    for (i = 0; i < 6; ++i) {
        for (j = 0; j < 6; ++j) {
            inv[i][j] = m[i][6 + j];
            if (!isfinite(inv[i][j])) {
                return 0;
            }
        }
    }
    return 1;
}

int flexhex_ctrl_init(flexhex_ctrl *c, double dt,
                      const double sos[6][FLEXHEX_CTRL_MAX_SECTIONS][6],
                      const double t_u[6][6], const double t_y[6][6],
                      const double u_max[6], int anti_windup)
{
    int i, j, s;
    if (c == NULL || sos == NULL || t_u == NULL || t_y == NULL || u_max == NULL) {
        return FLEXHEX_CTRL_ERR_ARGUMENT;
    }
    if (!(isfinite(dt) && dt > 0.0)) {
        return FLEXHEX_CTRL_ERR_ARGUMENT;
    }
    if (anti_windup != FLEXHEX_CTRL_AW_NONE && anti_windup != FLEXHEX_CTRL_AW_SATURATED_FEEDBACK) {
        return FLEXHEX_CTRL_ERR_ARGUMENT;
    }
    for (i = 0; i < 6; ++i) {
        if (isnan(u_max[i]) || !(u_max[i] > 0.0)) {
            return FLEXHEX_CTRL_ERR_ARGUMENT;
        }
        c->u_max[i] = u_max[i];
        c->reference[i] = 0.0;
        for (j = 0; j < 6; ++j) {
            if (!isfinite(t_u[i][j]) || !isfinite(t_y[i][j])) {
                return FLEXHEX_CTRL_ERR_NONFINITE;
            }
            c->t_u[i][j] = t_u[i][j];
            c->t_y[i][j] = t_y[i][j];
            c->t_u_inv[i][j] = 0.0;
        }
        for (s = 0; s < NSEC; ++s) {
            for (j = 0; j < 6; ++j) {
                if (!isfinite(sos[i][s][j])) {
                    return FLEXHEX_CTRL_ERR_NONFINITE;
                }
                c->sos[i][s][j] = sos[i][s][j];
            }
            if (sos[i][s][3] != 1.0) {
                return FLEXHEX_CTRL_ERR_NONFINITE;
            }
        }
    }
    if (anti_windup == FLEXHEX_CTRL_AW_SATURATED_FEEDBACK && !invert6((const double (*)[6])c->t_u, c->t_u_inv)) {
        return FLEXHEX_CTRL_ERR_SINGULAR;
    }
    c->dt = dt;
    c->anti_windup = anti_windup;
    c->faults = 0;
    flexhex_ctrl_reset(c);
    return FLEXHEX_CTRL_OK;
}

void flexhex_ctrl_reset(flexhex_ctrl *c)
{
    int i, s;
    for (i = 0; i < 6; ++i) {
        for (s = 0; s < NSEC; ++s) {
            c->state[i][s][0] = 0.0;
            c->state[i][s][1] = 0.0;
        }
    }
    c->saturated = 0;
}

void flexhex_ctrl_set_reference(flexhex_ctrl *c, const double r[6])
{
    int i;
    for (i = 0; i < 6; ++i) {
        c->reference[i] = r[i];
    }
}

unsigned long flexhex_ctrl_faults(const flexhex_ctrl *c)
{
    return c->faults;
}

int flexhex_ctrl_is_saturated(const flexhex_ctrl *c)
{
    return c->saturated;
}

void flexhex_ctrl_step(flexhex_ctrl *c, const double y[6], double u[6])
{
    double d[6], e[6], v[6], x_last[6], u_sat[6], v_eff[6];
    int ch, s, i, saturated = 0, finite = 1;

    for (i = 0; i < 6; ++i) {
        d[i] = c->reference[i] - y[i];
    }
    matvec6((const double (*)[6])c->t_y, d, e);

    /* every section but the last, then the last section's output */
    for (ch = 0; ch < 6; ++ch) {
        double x = e[ch];
        const double *last;
        const double *st_last;
        for (s = 0; s < NSEC - 1; ++s) {
            const double *k = c->sos[ch][s];
            double *st = c->state[ch][s];
            double w = k[0] * x + st[0];
            st[0] = k[1] * x - k[4] * w + st[1];
            st[1] = k[2] * x - k[5] * w;
            x = w;
        }
        x_last[ch] = x;
        last = c->sos[ch][NSEC - 1];
        st_last = c->state[ch][NSEC - 1];
        v[ch] = last[0] * x + st_last[0];
    }

    matvec6((const double (*)[6])c->t_u, v, u_sat);
    for (i = 0; i < 6; ++i) {
        if (fabs(u_sat[i]) > c->u_max[i]) {
            u_sat[i] = copysign(c->u_max[i], u_sat[i]);
            saturated = 1;
        }
    }
    c->saturated = saturated;
    if (saturated && c->anti_windup == FLEXHEX_CTRL_AW_SATURATED_FEEDBACK) {
        matvec6((const double (*)[6])c->t_u_inv, u_sat, v_eff);
    } else {
        for (i = 0; i < 6; ++i) {
            v_eff[i] = v[i];
        }
    }

    /* the last section's state update, with the applied output under anti-windup */
    for (ch = 0; ch < 6; ++ch) {
        const double *k = c->sos[ch][NSEC - 1];
        double *st = c->state[ch][NSEC - 1];
        double x = x_last[ch];
        double w = v_eff[ch];
        st[0] = k[1] * x - k[4] * w + st[1];
        st[1] = k[2] * x - k[5] * w;
    }

    for (i = 0; i < 6; ++i) {
        if (!isfinite(u_sat[i])) {
            finite = 0;
        }
    }
    if (finite) {
        for (i = 0; i < 6; ++i) {
            u[i] = u_sat[i];
        }
    } else {
        flexhex_ctrl_reset(c);
        if (c->faults < ULONG_MAX) {
            c->faults += 1;
        }
        for (i = 0; i < 6; ++i) {
            u[i] = 0.0;
        }
    }
}
