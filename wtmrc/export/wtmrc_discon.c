/*
 * wtmrc_discon.c: wtmrc's MRC PDC controller and its estimators as a Bladed-style DISCON library.
 *
 *   void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE, char *avcOUTNAME, char *avcMSG)
 *
 * Generic: every number of a design (the MRC row, the drive-train observer, the c_Q table, the
 * plant's limits, the reference schedule) is read at the first call from the parameter file that
 * accINFILE names (written by `wtmrc export-discon`; its format is documented in
 * wtmrc/export/parameters.py). The avrSWAP record numbers come from the generated header
 * wtmrc_discon.h (wtmrc.control.avrswap.RECORDS: Bladed numbers from 1, C index number - 1).
 *
 * A port of wtmrc's Python, function by function, the same arithmetic in the same order (double
 * precision inside; the records are float32 as the interface defines):
 *   segment                  wtmrc.plant.memberships.segment
 *   bicubic                  wtmrc.plant.cq_table.bicubic
 *   law_command              wtmrc.design.pdc.law_command
 *   partial_load_torque,
 *   derated_torque_reference wtmrc.control.partial_load
 *   mrc_*                    wtmrc.control.laws (the MRC PDC law, its derivatives)
 *   table_guard,
 *   observer_predict,
 *   observer_correct         wtmrc.measure.steps
 *   est_sample, rk4, actuate wtmrc.sim.kernel (_est_observe, _est_finish, _rk4, _actuate)
 *
 * Grid-fault emulation (optional [fault] section of the parameter file): inside the interval
 * start <= t < end (t on the sample grid, as the simulator's GridFault.active) the torque demand's rate
 * limit T_g_rate_max and its range [0, T_g_max] are lifted, as wtmrc's simulator lifts them for a
 * GridFault "lift-limits" (wtmrc.sim.kernel._actuate): the demand is the law's command. The simulator
 * still keeps its generator torque, the state behind its actuator lag, in [0, T_g_max]; a plant that
 * applies the demand as the generator torque itself (OpenFAST's ServoDyn) has no such state, so with
 * clip_demand 1 the demand keeps the range [0, T_g_max] inside the interval (only the rate limit is
 * lifted). Outside the interval, and without the section, the turbine's limits apply throughout. The
 * pitch's limits are never lifted.
 *
 * Call sequence: STATUS 0 reads the file and initialises in the steady state of that call's records
 * (no sample is taken: its demands are the pitch and torque of the records; a generator torque <= 0,
 * OpenFAST's at its first call, is taken as not measured: the torque reference instead); every STATUS 1 call is
 * one sample of the sensors; STATUS -1 frees the state. Standard C99 and libm only; every function
 * but DISCON is static; nothing is written to any file.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wtmrc_discon.h"

#define REC(n) avrSWAP[(n) - 1]
#define NX 5             /* observer states: omega_r, omega_g, delta_theta, T_g, v */
#define MAX_XC 16        /* controller states (reference model + 2 integrators) at most */
#define MAX_S (4 + MAX_XC + 1)
#define MAX_ARRAYS 32
#define LOST_NOT_FINITE 1
#define LOST_PITCH 2
#define LOST_OUTSIDE 3

typedef struct {
    /* interface and plant */
    double dt, n_G, k_S, R, k_aero;
    double beta_min, beta_max, beta_rate_max, T_g_max, T_g_rate_max, d_beta, d_T;
    /* c_Q table: knots and 16 coefficients per cell */
    int n_bx, n_by, ny;
    double *bx, *by, *cells;
    /* drive-train observer with the wind as fifth state */
    double c[9], tau_act, act, tau_premise, zg, lost_after;
    int m, rows[3], readings[3], n_obs_rules;
    double *obs_rules, *obs_K;
    /* MRC head and reference model */
    int l, anti_windup, partial_load, derate, aw_index[2];
    double fb_n_G, fine_pitch, c2, band[2];
    double *A_r, *E_r, *C_r, *F_r;
    /* PDC law */
    int n, nb, has_ff;
    double *rules, *K, *K_w, *x_bar0, *u0, w0[2];
    /* reference schedule: rows of (time, omega_r_ref, T_g_ref) */
    int n_refs;
    double *refs;
    /* grid-fault emulation: the torque demand's limits lifted for fault_start <= t < fault_end */
    int has_fault, clip_demand;
    double fault_start, fault_end;
    /* the state */
    double t0, x[NX], z, since, pin, xh[4], xc[MAX_XC], u[2];
    int have_in;
    /* every array allocated, freed at the end */
    void *arrays[MAX_ARRAYS];
    int n_arrays;
} Controller;

static Controller *ctl = NULL;   /* one instance per loaded copy of the library, as every DISCON */

/* ------------------------------------------------------------------------------------------------ */
/* The shared arithmetic                                                                             */
/* ------------------------------------------------------------------------------------------------ */

static void segment(const double *centers, int n, double z, int *k, double *f)
{
    int lo, hi, mid;
    if (n == 1 || z <= centers[0]) { *k = 0; *f = 0.0; return; }
    if (z >= centers[n - 1]) { *k = n - 2; *f = 1.0; return; }
    lo = 0;
    hi = n - 1;
    while (hi - lo > 1) {
        mid = (lo + hi) / 2;
        if (centers[mid] <= z) lo = mid; else hi = mid;
    }
    *k = lo;
    *f = (z - centers[lo]) / (centers[lo + 1] - centers[lo]);
}

static double bicubic(const Controller *s, double x, double y)
{
    int i, j, o;
    double fx, fy, dx, dy, r0, r1, r2, r3;
    const double *c = s->cells;
    segment(s->bx, s->n_bx, x, &i, &fx);
    segment(s->by, s->n_by, y, &j, &fy);
    o = (i * s->ny + j) * 16;
    dx = x - s->bx[i];
    dy = y - s->by[j];
    r0 = c[o] + dy * (c[o + 1] + dy * (c[o + 2] + dy * c[o + 3]));
    r1 = c[o + 4] + dy * (c[o + 5] + dy * (c[o + 6] + dy * c[o + 7]));
    r2 = c[o + 8] + dy * (c[o + 9] + dy * (c[o + 10] + dy * c[o + 11]));
    r3 = c[o + 12] + dy * (c[o + 13] + dy * (c[o + 14] + dy * c[o + 15]));
    return r0 + dx * (r1 + dx * (r2 + dx * r3));
}

static double partial_load_torque(double omega_g, double omega_g_ref, double T_g_ref, double c2, double slip)
{
    double r = omega_g / omega_g_ref;
    double a = c2 * r * r, b = (r - slip) / (1.0 - slip);
    return T_g_ref * (b > a ? b : a);
}

static double derated_torque_reference(double omega_g, double omega_g_ref, double T_g_ref, double c2,
                                       const double *band)
{
    double r = omega_g / omega_g_ref, optimal, f;
    if (r >= band[1]) return T_g_ref;
    optimal = c2 * r * r;
    if (r <= band[0]) return T_g_ref * optimal;
    f = (r - band[0]) / (band[1] - band[0]);
    return T_g_ref * ((1.0 - f) * optimal + f);
}

/* wtmrc.design.pdc.law_command on the law's arrays; xb = x_bar (nb) */
static void law_command(const Controller *s, int k, double f, const double *xb, double w0, double w1,
                        double *out0, double *out1)
{
    int nb = s->nb, two = f != 0.0, k1 = two ? k + 1 : k, j, q;
    double a = 1.0 - f, u0, u1, dw0, dw1, f0, f1, g0 = 0.0, g1 = 0.0, h0 = 0.0, h1 = 0.0, d;
    const double *ka = s->K + k * 2 * nb, *kb = s->K + k1 * 2 * nb;
    const double *xa = s->x_bar0 + k * nb, *xc = s->x_bar0 + k1 * nb;
    u0 = a * s->u0[2 * k] + (two ? f * s->u0[2 * k1] : 0.0);
    u1 = a * s->u0[2 * k + 1] + (two ? f * s->u0[2 * k1 + 1] : 0.0);
    if (s->has_ff) {
        dw0 = w0 - s->w0[0];
        dw1 = w1 - s->w0[1];
        q = 4 * k;
        f0 = s->K_w[q] * dw0 + s->K_w[q + 1] * dw1;
        f1 = s->K_w[q + 2] * dw0 + s->K_w[q + 3] * dw1;
        if (two) {
            q = 4 * k1;
            f0 = a * f0 + f * (s->K_w[q] * dw0 + s->K_w[q + 1] * dw1);
            f1 = a * f1 + f * (s->K_w[q + 2] * dw0 + s->K_w[q + 3] * dw1);
        }
        u0 += f0;
        u1 += f1;
    }
    for (j = 0; j < nb; j++) {
        d = xb[j] - (two ? (a * xa[j] + f * xc[j]) : xa[j]);
        g0 += ka[j] * d;
        g1 += ka[nb + j] * d;
        if (two) {
            h0 += kb[j] * d;
            h1 += kb[nb + j] * d;
        }
    }
    if (two) {
        *out0 = u0 - (a * g0 + f * h0);
        *out1 = u1 - (a * g1 + f * h1);
    } else {
        *out0 = u0 - g0;
        *out1 = u1 - g1;
    }
}

/* ------------------------------------------------------------------------------------------------ */
/* The MRC PDC law (wtmrc.control.laws), on s = [x_plant (4), x_r (l), x_I (2), z]                    */
/* ------------------------------------------------------------------------------------------------ */

#define MRC_SLIP (1.0 / 1.1)

static double mrc_partial_load_limit(const Controller *s, double beta, double omega_g, double w0, double w1)
{
    double w_ref;
    if (!s->partial_load) return INFINITY;
    w_ref = s->fb_n_G * w0;
    if (omega_g >= w_ref || beta >= s->fine_pitch) return INFINITY;
    return partial_load_torque(omega_g, w_ref, w1, s->c2, MRC_SLIP);
}

static double mrc_torque_reference(const Controller *s, double omega_g, double w0, double w1)
{
    if (!s->derate) return w1;
    return derated_torque_reference(omega_g, s->fb_n_G * w0, w1, s->c2, s->band);
}

static void mrc_command(const Controller *s, const double *st, double z, double w0, double w1,
                        double *beta, double *T_d)
{
    int k;
    double f, b, T, lim;
    w1 = mrc_torque_reference(s, st[1], w0, w1);
    segment(s->rules, s->n, z, &k, &f);
    law_command(s, k, f, st, w0, w1, &b, &T);
    lim = mrc_partial_load_limit(s, b, st[1], w0, w1);
    *beta = b;
    *T_d = T <= lim ? T : lim;
}

static void mrc_output(const Controller *s, const double *st, double w0, double w1, double *y0, double *y1)
{
    int j, l = s->l;
    double a = 0.0, b = 0.0;
    for (j = 0; j < l; j++) {
        a += s->C_r[j] * st[4 + j];
        b += s->C_r[l + j] * st[4 + j];
    }
    *y0 = a + s->F_r[0] * w0 + s->F_r[1] * w1;
    *y1 = b + s->F_r[2] * w0 + s->F_r[3] * w1;
}

/* d xc / dt into out[0 : l + 2] (the kernel's out[4:]) */
static void mrc_derivatives(const Controller *s, const double *st, double z, double w0, double w1,
                            double uc0, double uc1, double ua0, double ua1, double *out)
{
    int i, j, l = s->l, nb = s->nb, k, inp, col;
    double acc, y0, y1, e0, e1, lim, f, a, gap, kb, du;
    w1 = mrc_torque_reference(s, st[1], w0, w1);
    for (i = 0; i < l; i++) {
        acc = 0.0;
        for (j = 0; j < l; j++) acc += s->A_r[i * l + j] * st[4 + j];
        out[i] = acc + s->E_r[2 * i] * w0 + s->E_r[2 * i + 1] * w1;
    }
    mrc_output(s, st, w0, w1, &y0, &y1);
    e0 = y0 - st[0];
    e1 = y1 - st[3];
    if (s->partial_load) {
        lim = mrc_partial_load_limit(s, uc0, st[1], w0, w1);
        if (uc1 >= lim && e1 > 0.0) e1 = 0.0;
    }
    if (s->anti_windup) {
        segment(s->rules, s->n, z, &k, &f);
        a = 1.0 - f;
        for (inp = 0; inp < 2; inp++) {
            gap = inp == 0 ? (uc0 - ua0) : (uc1 - ua1);
            if (gap == 0.0) continue;
            j = s->aw_index[inp];
            col = 4 + l + j;
            kb = a * s->K[(k * 2 + inp) * nb + col];
            if (f != 0.0) kb = kb + f * s->K[((k + 1) * 2 + inp) * nb + col];
            else kb = kb + 0.0;
            du = -kb * (j == 0 ? e0 : e1);
            if (du * gap > 0.0) {
                if (j == 0) e0 = 0.0; else e1 = 0.0;
            }
        }
    }
    out[l] = e0;
    out[l + 1] = e1;
}

/* ------------------------------------------------------------------------------------------------ */
/* The estimator (wtmrc.measure.steps, the kernel's est_sample)                                       */
/* ------------------------------------------------------------------------------------------------ */

static int table_guard(Controller *s, double t, double *v, double w, double beta)
{
    double v_lo, v_hi, tsr_lo = s->bx[0], tsr_hi = s->bx[s->n_bx - 1];
    if (!(isfinite(*v) && isfinite(w)) || w <= 0.0) return LOST_NOT_FINITE;
    if (!(s->by[0] <= beta && beta <= s->by[s->n_by - 1])) return LOST_PITCH;
    v_lo = w * s->R / tsr_hi;
    v_hi = w * s->R / tsr_lo;
    if (v_lo <= *v && *v <= v_hi) {
        s->since = NAN;
        return 0;
    }
    if (isnan(s->since)) s->since = t;
    if (t - s->since >= s->lost_after) return LOST_OUTSIDE;
    *v = fmin(fmax(*v, v_lo), v_hi);
    return 0;
}

static void observe(Controller *s, const double *y, double v, double pitch)
{
    const double *c = s->c;
    double w = s->x[0], T_r, w_r1, w_g1, dth1, T_g1, inn[3], f, g1, g2, ha, hb;
    int k, i, r, m = s->m;
    T_r = s->k_aero * v * v * bicubic(s, w * s->R / v, pitch);
    w_r1 = w + s->dt * (T_r * c[7] - c[0] * w + c[1] * s->x[1] - c[2] * s->x[2]);
    w_g1 = s->x[1] + s->dt * (c[3] * w - c[4] * s->x[1] + c[5] * s->x[2] - s->x[3] * c[6]);
    dth1 = s->x[2] + s->dt * (w_r1 - w_g1 * c[8]);
    T_g1 = s->x[3] + s->act * (s->u[1] - s->x[3]);
    s->x[0] = w_r1;
    s->x[1] = w_g1;
    s->x[2] = dth1;
    s->x[3] = T_g1;
    s->x[4] = v;
    segment(s->obs_rules, s->n_obs_rules, v, &k, &f);
    for (r = 0; r < m; r++) inn[r] = y[s->readings[r]] - s->x[s->rows[r]];
    ha = 1.0 - f;
    hb = f;
    for (i = 0; i < NX; i++) {
        g1 = 0.0;
        for (r = 0; r < m; r++) g1 += s->obs_K[(k * NX + i) * m + r] * inn[r];
        if (hb != 0.0) {
            g2 = 0.0;
            for (r = 0; r < m; r++) g2 += s->obs_K[((k + 1) * NX + i) * m + r] * inn[r];
            s->x[i] = s->x[i] + ha * g1 + hb * g2;
        } else {
            s->x[i] = s->x[i] + g1;
        }
    }
}

/* one sample: y = readings (generator speed, rotor speed, pitch, generator torque); 0 or a lost code */
static int est_sample(Controller *s, double t, const double *y)
{
    double pitch = s->have_in ? s->pin : y[2], v = s->x[4];
    int i, code = table_guard(s, t, &v, s->x[0], pitch);
    if (code != 0) return code;
    observe(s, y, v, pitch);
    s->z = s->z + s->zg * (s->x[4] - s->z);
    for (i = 0; i < 4; i++) s->xh[i] = s->x[i];
    s->have_in = 1;
    s->pin = y[2];
    return 0;
}

/* ------------------------------------------------------------------------------------------------ */
/* Per step: references, actuator limits, RK4 of the controller states (the kernel's)                */
/* ------------------------------------------------------------------------------------------------ */

static void references_at(const Controller *s, double t, double *w0, double *w1)
{
    int j = 0, i;
    for (i = 1; i < s->n_refs; i++)
        if (s->refs[3 * i] <= t) j = i;
    *w0 = s->refs[3 * j + 1];
    *w1 = s->refs[3 * j + 2];
}

/* the kernel's _actuate: in_fault lifts the torque demand's rate limit and range (clip_demand: the range stays) */
static void actuate(Controller *s, double uc0, double uc1, int in_fault)
{
    double b_new = fmin(fmax(uc0, s->u[0] - s->d_beta), s->u[0] + s->d_beta);
    double T_new = fmin(fmax(uc1, s->u[1] - s->d_T), s->u[1] + s->d_T);
    s->u[0] = fmin(fmax(b_new, s->beta_min), s->beta_max);
    if (!in_fault) s->u[1] = fmin(fmax(T_new, 0.0), s->T_g_max);
    else if (s->clip_demand) s->u[1] = fmin(fmax(uc1, 0.0), s->T_g_max);
    else s->u[1] = uc1;
}

static void held_state(const Controller *s, const double *xc, double *st)
{
    int i, nxc = s->l + 2;
    for (i = 0; i < 4; i++) st[i] = s->xh[i];
    for (i = 0; i < nxc; i++) st[4 + i] = xc[i];
    st[4 + nxc] = s->z;
}

static void rk4(Controller *s, double w0, double w1, double uc0, double uc1)
{
    int i, nxc = s->l + 2;
    double k1[MAX_XC] = {0}, k2[MAX_XC] = {0}, k3[MAX_XC] = {0}, k4[MAX_XC] = {0}, x2[MAX_XC] = {0}, st[MAX_S];
    double h2 = s->dt / 2.0, h6 = s->dt / 6.0, ua0 = s->u[0], ua1 = s->u[1];
    held_state(s, s->xc, st);
    mrc_derivatives(s, st, s->z, w0, w1, uc0, uc1, ua0, ua1, k1);
    for (i = 0; i < nxc; i++) x2[i] = s->xc[i] + h2 * k1[i];
    held_state(s, x2, st);
    mrc_derivatives(s, st, s->z, w0, w1, uc0, uc1, ua0, ua1, k2);
    for (i = 0; i < nxc; i++) x2[i] = s->xc[i] + h2 * k2[i];
    held_state(s, x2, st);
    mrc_derivatives(s, st, s->z, w0, w1, uc0, uc1, ua0, ua1, k3);
    for (i = 0; i < nxc; i++) x2[i] = s->xc[i] + s->dt * k3[i];
    held_state(s, x2, st);
    mrc_derivatives(s, st, s->z, w0, w1, uc0, uc1, ua0, ua1, k4);
    for (i = 0; i < nxc; i++) s->xc[i] = s->xc[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

/* ------------------------------------------------------------------------------------------------ */
/* The parameter file                                                                                 */
/* ------------------------------------------------------------------------------------------------ */

typedef struct {
    char *text, *p;
    const char *path;
    char *msg;
    size_t msg_size;
    Controller *s;
} Reader;

static int fail(Reader *rd, const char *what, const char *detail)
{
    snprintf(rd->msg, rd->msg_size, "wtmrc_discon: parameter file %.300s: %.300s%.300s", rd->path, what, detail);
    return -1;
}

/* the next whitespace-separated token, or NULL at the end (comments were blanked when the file was read) */
static char *token(Reader *rd)
{
    char *p = rd->p, *start;
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') p++;
    if (!*p) { rd->p = p; return NULL; }
    start = p;
    while (*p && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') p++;
    if (*p) *p++ = '\0';
    rd->p = p;
    return start;
}

/* comments, from '#' to the end of the line, become blanks */
static void blank_comments(char *p)
{
    int comment = 0;
    for (; *p; p++) {
        if (*p == '#') comment = 1;
        else if (*p == '\n') comment = 0;
        if (comment) *p = ' ';
    }
}

static int expect(Reader *rd, const char *word)
{
    char detail[160];
    char *t = token(rd);
    if (t == NULL) return fail(rd, "ends early: missing ", word);
    if (strcmp(t, word) != 0) {
        snprintf(detail, sizeof detail, "'%s' expected, found '%.60s'", word, t);
        return fail(rd, "", detail);
    }
    return 0;
}

static int number(Reader *rd, const char *key, double *out)
{
    char detail[160], *end, *t = token(rd);
    if (t == NULL) return fail(rd, "ends inside the values of ", key);
    *out = strtod(t, &end);
    if (*end != '\0' || !isfinite(*out)) {
        snprintf(detail, sizeof detail, "'%.60s' in the values of %s is not a finite number", t, key);
        return fail(rd, "", detail);
    }
    return 0;
}

/* the count of an entry "key count v_1 ... v_count": a whole number >= 1, equal to expected if expected >= 0 */
static int count_of(Reader *rd, const char *key, long expected, long *n)
{
    char detail[200];
    double c;
    if (expect(rd, key) != 0 || number(rd, key, &c) != 0) return -1;
    if (c != floor(c) || c < 1 || c > 1e8 || (expected >= 0 && (long)c != expected)) {
        if (expected >= 0) snprintf(detail, sizeof detail, "%s has count %.17g, expected %ld", key, c, expected);
        else snprintf(detail, sizeof detail, "%s has count %.17g, expected a whole number >= 1", key, c);
        return fail(rd, "", detail);
    }
    *n = (long)c;
    return 0;
}

static int values(Reader *rd, const char *key, long n, double *out)
{
    long i;
    for (i = 0; i < n; i++)
        if (number(rd, key, &out[i]) != 0) return -1;
    return 0;
}

/* an entry of exactly `expected` values into out */
static int entry(Reader *rd, const char *key, long expected, double *out)
{
    long n;
    if (count_of(rd, key, expected, &n) != 0) return -1;
    return values(rd, key, n, out);
}

static double *array(Reader *rd, long n)
{
    Controller *s = rd->s;
    double *a;
    if (s->n_arrays >= MAX_ARRAYS || n < 1) return NULL;
    a = (double *)calloc((size_t)n, sizeof(double));
    if (a) s->arrays[s->n_arrays++] = a;
    return a;
}

/* an entry of `expected` values (any count >= 1 if expected < 0) into allocated memory; the count into n */
static int vector(Reader *rd, const char *key, long expected, double **out, long *n)
{
    long count;
    if (count_of(rd, key, expected, &count) != 0) return -1;
    *out = array(rd, count);
    if (*out == NULL) return fail(rd, "out of memory reading ", key);
    if (n) *n = count;
    return values(rd, key, count, *out);
}

static int scalar(Reader *rd, const char *key, double *out)
{
    return entry(rd, key, 1, out);
}

static int integer(Reader *rd, const char *key, int lo, int hi, int *out)
{
    char detail[160];
    double v;
    if (scalar(rd, key, &v) != 0) return -1;
    if (v != floor(v) || v < lo || v > hi) {
        snprintf(detail, sizeof detail, "%s = %.17g, expected a whole number in [%d, %d]", key, v, lo, hi);
        return fail(rd, "", detail);
    }
    *out = (int)v;
    return 0;
}

static int read_plant(Reader *rd)
{
    Controller *s = rd->s;
    if (expect(rd, "[interface]") || scalar(rd, "sample_period", &s->dt)) return -1;
    if (expect(rd, "[plant]") || scalar(rd, "gear_ratio", &s->n_G) || scalar(rd, "shaft_stiffness", &s->k_S)
        || scalar(rd, "rotor_radius", &s->R) || scalar(rd, "aero_torque_factor", &s->k_aero)) return -1;
    if (expect(rd, "[limits]") || scalar(rd, "beta_min", &s->beta_min) || scalar(rd, "beta_max", &s->beta_max)
        || scalar(rd, "beta_rate_max", &s->beta_rate_max) || scalar(rd, "T_g_max", &s->T_g_max)
        || scalar(rd, "T_g_rate_max", &s->T_g_rate_max)) return -1;
    if (!(s->dt > 0.0 && s->n_G > 0.0 && s->k_S > 0.0 && s->R > 0.0 && s->beta_max > s->beta_min))
        return fail(rd, "sample_period, gear_ratio, shaft_stiffness, rotor_radius must be > 0 and beta_max > beta_min", "");
    s->d_beta = s->beta_rate_max * s->dt;
    s->d_T = s->T_g_rate_max * s->dt;
    if (expect(rd, "[cq_table]")) return -1;
    {
        long nx, ny;
        if (vector(rd, "tsr_knots", -1, &s->bx, &nx) || vector(rd, "pitch_knots", -1, &s->by, &ny)) return -1;
        if (nx < 2 || ny < 2) return fail(rd, "tsr_knots and pitch_knots need 2 knots or more", "");
        s->n_bx = (int)nx;
        s->n_by = (int)ny;
        s->ny = (int)ny - 1;
        if (vector(rd, "cells", (nx - 1) * (ny - 1) * 16, &s->cells, NULL)) return -1;
    }
    return 0;
}

static int read_observer(Reader *rd)
{
    Controller *s = rd->s;
    double rows[3], readings[3];
    long nr;
    int i;
    if (expect(rd, "[observer]") || entry(rd, "coefficients", 9, s->c) || scalar(rd, "tau_T_g_act", &s->tau_act)
        || scalar(rd, "tau_premise", &s->tau_premise) || scalar(rd, "lost_after", &s->lost_after)
        || integer(rd, "readings_used", 1, 3, &s->m)) return -1;
    if (!(s->tau_act > 0.0 && s->tau_premise > 0.0)) return fail(rd, "tau_T_g_act and tau_premise must be > 0", "");
    if (entry(rd, "corrected_states", s->m, rows) || entry(rd, "readings", s->m, readings)) return -1;
    for (i = 0; i < s->m; i++) {
        s->rows[i] = (int)rows[i];
        s->readings[i] = (int)readings[i];
        if (rows[i] != s->rows[i] || s->rows[i] < 0 || s->rows[i] >= NX || readings[i] != s->readings[i]
            || s->readings[i] < 0 || s->readings[i] > 3)
            return fail(rd, "corrected_states must be state indices 0..4 and readings indices 0..3", "");
    }
    if (vector(rd, "rules", -1, &s->obs_rules, &nr)) return -1;
    s->n_obs_rules = (int)nr;
    if (vector(rd, "gains", nr * NX * s->m, &s->obs_K, NULL)) return -1;
    s->act = 1.0 - exp(-s->dt / s->tau_act);
    s->zg = 1.0 - exp(-s->dt / s->tau_premise);
    return 0;
}

static int read_mrc(Reader *rd)
{
    Controller *s = rd->s;
    double aw[2];
    long n;
    int l;
    if (expect(rd, "[mrc]") || integer(rd, "reference_states", 1, MAX_XC - 2, &s->l)
        || integer(rd, "anti_windup", 0, 1, &s->anti_windup) || integer(rd, "partial_load", 0, 1, &s->partial_load)
        || entry(rd, "anti_windup_integrators", 2, aw) || scalar(rd, "fallback_gear_ratio", &s->fb_n_G)
        || scalar(rd, "fine_pitch", &s->fine_pitch) || scalar(rd, "optimal_mode_c2", &s->c2)
        || integer(rd, "derate", 0, 1, &s->derate) || entry(rd, "derating_band", 2, s->band)) return -1;
    if ((aw[0] != 0.0 && aw[0] != 1.0) || (aw[1] != 0.0 && aw[1] != 1.0))
        return fail(rd, "anti_windup_integrators must be 0 or 1", "");
    s->aw_index[0] = (int)aw[0];
    s->aw_index[1] = (int)aw[1];
    l = s->l;
    if (vector(rd, "A_r", (long)l * l, &s->A_r, NULL) || vector(rd, "E_r", 2L * l, &s->E_r, NULL)
        || vector(rd, "C_r", 2L * l, &s->C_r, NULL) || vector(rd, "F_r", 4, &s->F_r, NULL)) return -1;
    s->nb = 4 + l + 2;
    if (expect(rd, "[pdc_law]") || vector(rd, "rules", -1, &s->rules, &n)) return -1;
    s->n = (int)n;
    if (integer(rd, "feedforward_on", 0, 1, &s->has_ff) || vector(rd, "K", n * 2 * s->nb, &s->K, NULL)
        || vector(rd, "K_w", n * 4, &s->K_w, NULL) || vector(rd, "x_bar0", n * s->nb, &s->x_bar0, NULL)
        || vector(rd, "u0", n * 2, &s->u0, NULL) || entry(rd, "w0", 2, s->w0)) return -1;
    return 0;
}

static int read_references(Reader *rd)
{
    Controller *s = rd->s;
    int i, n;
    if (expect(rd, "[references]") || integer(rd, "rows", 1, 1000000, &n) || vector(rd, "schedule", 3L * n, &s->refs, NULL))
        return -1;
    s->n_refs = n;
    for (i = 0; i < n; i++)
        if ((i > 0 && !(s->refs[3 * i] > s->refs[3 * i - 3])) || !(s->refs[3 * i + 1] > 0.0))
            return fail(rd, "schedule times must increase and omega_r_ref be > 0", "");
    return 0;
}

/* the optional last section: [fault] lift_torque_limits 2 start end, clip_demand 1 (0 or 1) */
static int read_fault(Reader *rd)
{
    Controller *s = rd->s;
    double interval[2];
    char *t = token(rd);
    if (t == NULL) return 0;
    if (strcmp(t, "[fault]") != 0) return fail(rd, "has data after the last entry (schedule)", "");
    if (entry(rd, "lift_torque_limits", 2, interval) || integer(rd, "clip_demand", 0, 1, &s->clip_demand)) return -1;
    if (!(interval[0] >= 0.0 && interval[1] > interval[0]))
        return fail(rd, "lift_torque_limits must be start >= 0 and end > start (s)", "");
    s->has_fault = 1;
    s->fault_start = interval[0];
    s->fault_end = interval[1];
    if (token(rd) != NULL) return fail(rd, "has data after the last entry (clip_demand)", "");
    return 0;
}

static int read_file(Controller *s, const char *path, char *msg, size_t msg_size)
{
    Reader rd;
    FILE *fh;
    long size;
    int ok;
    double version;
    char detail[96];
    rd.path = path;
    rd.msg = msg;
    rd.msg_size = msg_size;
    rd.s = s;
    fh = fopen(path, "rb");
    if (fh == NULL) return fail(&rd, "cannot be opened", "");
    if (fseek(fh, 0, SEEK_END) != 0 || (size = ftell(fh)) < 0 || fseek(fh, 0, SEEK_SET) != 0) {
        fclose(fh);
        return fail(&rd, "cannot be read", "");
    }
    rd.text = (char *)malloc((size_t)size + 2);
    if (rd.text == NULL) { fclose(fh); return fail(&rd, "too large to read", ""); }
    ok = fread(rd.text, 1, (size_t)size, fh) == (size_t)size;
    fclose(fh);
    rd.text[size] = '\0';
    rd.text[size + 1] = '\0';
    rd.p = rd.text;
    blank_comments(rd.text);
    if (!ok) { free(rd.text); return fail(&rd, "cannot be read", ""); }
    ok = expect(&rd, "wtmrc-discon-parameters") == 0 && number(&rd, "the version", &version) == 0;
    if (ok && version != WTMRC_FORMAT_VERSION) {
        snprintf(detail, sizeof detail, "is version %.17g; this library reads version %d", version, WTMRC_FORMAT_VERSION);
        fail(&rd, detail, "");
        ok = 0;
    }
    ok = ok && read_plant(&rd) == 0 && read_observer(&rd) == 0 && read_mrc(&rd) == 0 && read_references(&rd) == 0
         && read_fault(&rd) == 0;
    free(rd.text);
    return ok ? 0 : -1;
}

/* ------------------------------------------------------------------------------------------------ */
/* Initialisation in the steady state (MRCPDCController.initial_state, EstimatedMeasurements')        */
/* ------------------------------------------------------------------------------------------------ */

/* solve A x = b (n x n, row-major, copied) by Gaussian elimination with partial pivoting; 0 if singular */
static int solve(int n, const double *A_in, const double *b_in, double *x)
{
    double A[MAX_XC * MAX_XC], b[MAX_XC], t;
    int i, j, k, p;
    memcpy(A, A_in, sizeof(double) * n * n);
    memcpy(b, b_in, sizeof(double) * n);
    for (k = 0; k < n; k++) {
        p = k;
        for (i = k + 1; i < n; i++) if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
        if (A[p * n + k] == 0.0) return 0;
        if (p != k) {
            for (j = 0; j < n; j++) { t = A[k * n + j]; A[k * n + j] = A[p * n + j]; A[p * n + j] = t; }
            t = b[k]; b[k] = b[p]; b[p] = t;
        }
        for (i = k + 1; i < n; i++) {
            t = A[i * n + k] / A[k * n + k];
            for (j = k; j < n; j++) A[i * n + j] -= t * A[k * n + j];
            b[i] -= t * b[k];
        }
    }
    for (i = n - 1; i >= 0; i--) {
        t = b[i];
        for (j = i + 1; j < n; j++) t -= A[i * n + j] * x[j];
        x[i] = t / A[i * n + i];
    }
    return 1;
}

static int initialise(Controller *s, double omega_g, double beta, double T_g, double v0, char *msg, size_t size)
{
    int i, j, k, l = s->l, nb = s->nb, n_p = 4;
    double x0[4], w0, w1, rhs_r[MAX_XC], xr0[MAX_XC], f, a, Kb[2 * (4 + MAX_XC)], xb[4 + MAX_XC], uo[2], dw0, dw1;
    double KI[4], rhs[2], xI[2], big, det, sum;
    if (!(T_g > 0.0)) {
        /* no torque measured yet: OpenFAST's ServoDyn sends the previous step's torque, 0 at its first
           call. The turbine is taken to run at its (derated) torque reference, as the plant of a
           steady start would. */
        references_at(s, s->t0, &w0, &w1);
        T_g = mrc_torque_reference(s, omega_g, w0, w1);
    }
    x0[0] = omega_g / s->n_G;
    x0[1] = omega_g;
    x0[2] = T_g / (s->k_S * s->n_G);
    x0[3] = T_g;
    for (i = 0; i < 4; i++) s->x[i] = s->xh[i] = x0[i];
    s->x[4] = v0;
    s->z = v0;
    s->since = NAN;
    s->have_in = 0;
    s->u[0] = beta;
    s->u[1] = T_g;
    references_at(s, s->t0, &w0, &w1);
    w1 = mrc_torque_reference(s, x0[1], w0, w1);
    for (i = 0; i < l; i++) rhs_r[i] = -(s->E_r[2 * i] * w0 + s->E_r[2 * i + 1] * w1);
    if (!solve(l, s->A_r, rhs_r, xr0)) {
        snprintf(msg, size, "wtmrc_discon: the reference model's A_r is singular");
        return -1;
    }
    segment(s->rules, s->n, v0, &k, &f);
    a = 1.0 - f;
    for (j = 0; j < 2 * nb; j++) Kb[j] = a * s->K[k * 2 * nb + j] + (f != 0.0 ? f * s->K[(k + 1) * 2 * nb + j] : 0.0);
    for (j = 0; j < nb; j++) xb[j] = a * s->x_bar0[k * nb + j] + (f != 0.0 ? f * s->x_bar0[(k + 1) * nb + j] : 0.0);
    dw0 = w0 - s->w0[0];
    dw1 = w1 - s->w0[1];
    for (i = 0; i < 2; i++) {
        double kw0 = a * s->K_w[4 * k + 2 * i] + (f != 0.0 ? f * s->K_w[4 * (k + 1) + 2 * i] : 0.0);
        double kw1 = a * s->K_w[4 * k + 2 * i + 1] + (f != 0.0 ? f * s->K_w[4 * (k + 1) + 2 * i + 1] : 0.0);
        uo[i] = a * s->u0[2 * k + i] + (f != 0.0 ? f * s->u0[2 * (k + 1) + i] : 0.0) + (kw0 * dw0 + kw1 * dw1);
        /* u0 = u_off - Kb (x_bar - x_bar_off), solved for the integrator part of x_bar */
        sum = (uo[i] - s->u[i]);
        for (j = 0; j < n_p; j++) sum -= Kb[i * nb + j] * (x0[j] - xb[j]);
        for (j = 0; j < l; j++) sum -= Kb[i * nb + n_p + j] * (xr0[j] - xb[n_p + j]);
        rhs[i] = sum;
        KI[2 * i] = Kb[i * nb + n_p + l];
        KI[2 * i + 1] = Kb[i * nb + n_p + l + 1];
    }
    big = fmax(1.0, fmax(fmax(fabs(KI[0]), fabs(KI[1])), fmax(fabs(KI[2]), fabs(KI[3]))));
    det = KI[0] * KI[3] - KI[1] * KI[2];
    if (fabs(det) < 1e-12 * big * big || !solve(2, KI, rhs, xI)) {
        snprintf(msg, size, "wtmrc_discon: the integral gain at the premise %.6g m/s is singular: no bumpless start", v0);
        return -1;
    }
    for (i = 0; i < l; i++) s->xc[i] = xr0[i];
    s->xc[l] = xI[0] + xb[n_p + l];
    s->xc[l + 1] = xI[1] + xb[n_p + l + 1];
    return 0;
}

/* ------------------------------------------------------------------------------------------------ */
/* The entry point                                                                                    */
/* ------------------------------------------------------------------------------------------------ */

static void release(void)
{
    int i;
    if (ctl == NULL) return;
    for (i = 0; i < ctl->n_arrays; i++) free(ctl->arrays[i]);
    free(ctl);
    ctl = NULL;
}

static void outputs(float *avrSWAP, const Controller *s)
{
    float beta = (float)s->u[0];
    REC(WTMRC_R_DEMANDED_PITCH) = beta;
    REC(WTMRC_R_DEMANDED_BLADE1_PITCH) = beta;
    REC(WTMRC_R_DEMANDED_BLADE2_PITCH) = beta;
    REC(WTMRC_R_DEMANDED_BLADE3_PITCH) = beta;
    REC(WTMRC_R_DEMANDED_PITCH_RATE) = 0.0f;
    REC(WTMRC_R_DEMANDED_GENERATOR_TORQUE) = (float)s->u[1];
    REC(WTMRC_R_DEMANDED_YAW_RATE) = 0.0f;
    REC(WTMRC_R_GENERATOR_CONTACTOR) = 1.0f;
    REC(WTMRC_R_SHAFT_BRAKE) = 0.0f;
    REC(WTMRC_R_PITCH_OVERRIDE) = 0.0f;
    REC(WTMRC_R_TORQUE_OVERRIDE) = 0.0f;
    REC(WTMRC_R_LOG_COUNT) = 0.0f;
}

static int first_call(float *avrSWAP, const char *accINFILE, char *msg, size_t msg_size)
{
    char path[4096];
    size_t n = 0, limit = sizeof path - 1;
    int given = (int)REC(WTMRC_R_INFILE_LENGTH);
    double interval = REC(WTMRC_R_COMMUNICATION_INTERVAL);
    if (given > 0 && (size_t)given < limit) limit = (size_t)given;
    while (n < limit && accINFILE[n] != '\0') { path[n] = accINFILE[n]; n++; }
    while (n > 0 && path[n - 1] == ' ') n--;   /* a Fortran caller pads with blanks */
    path[n] = '\0';
    release();
    ctl = (Controller *)calloc(1, sizeof(Controller));
    if (ctl == NULL) { snprintf(msg, msg_size, "wtmrc_discon: out of memory"); return -1; }
    if (read_file(ctl, path, msg, msg_size) != 0) return -1;
    if (fabs(interval - ctl->dt) > 1e-6 * ctl->dt) {
        snprintf(msg, msg_size, "wtmrc_discon: the communication interval %.9g s (record %d) differs from the "
                 "parameter file's sample_period %.9g s", interval, WTMRC_R_COMMUNICATION_INTERVAL, ctl->dt);
        return -1;
    }
    ctl->t0 = REC(WTMRC_R_TIME);
    return initialise(ctl, REC(WTMRC_R_GENERATOR_SPEED), REC(WTMRC_R_BLADE1_PITCH), REC(WTMRC_R_GENERATOR_TORQUE),
                      REC(WTMRC_R_HUB_WIND_SPEED), msg, msg_size);
}

static int sample(float *avrSWAP, char *msg, size_t msg_size)
{
    static const char *reasons[] = {"", "the rotor speed is not finite or not positive",
                                    "the pitch lies outside the c_Q table",
                                    "the wind estimate stayed outside the table's tip-speed range"};
    Controller *s = ctl;
    double y[4], st[MAX_S], t, w0, w1, uc0, uc1;
    int code;
    t = s->t0 + s->dt * floor(((double)REC(WTMRC_R_TIME) - s->t0) / s->dt + 0.5);
    y[0] = REC(WTMRC_R_GENERATOR_SPEED);
    y[1] = REC(WTMRC_R_ROTOR_SPEED);
    y[2] = REC(WTMRC_R_BLADE1_PITCH);
    y[3] = REC(WTMRC_R_GENERATOR_TORQUE);
    code = est_sample(s, t, y);
    if (code != 0) {
        snprintf(msg, msg_size, "wtmrc_discon: the drive-train observer lost track at t = %.6g s: %s", t,
                 reasons[code]);
        return -1;
    }
    held_state(s, s->xc, st);
    references_at(s, t, &w0, &w1);
    mrc_command(s, st, s->z, w0, w1, &uc0, &uc1);
    if (!(isfinite(uc0) && isfinite(uc1))) {
        snprintf(msg, msg_size, "wtmrc_discon: non-finite command (%g, %g) at t = %.6g s", uc0, uc1, t);
        return -1;
    }
    actuate(s, uc0, uc1, s->has_fault && s->fault_start <= t && t < s->fault_end);
    rk4(s, w0, w1, uc0, uc1);
    return 0;
}

void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE, char *avcOUTNAME, char *avcMSG)
{
    char msg[1024];
    int status = (int)REC(WTMRC_R_STATUS), size = (int)REC(WTMRC_R_MESSAGE_LENGTH), rc = 0;
    size_t msg_size = (size > 0 && size < (int)sizeof msg) ? (size_t)size : sizeof msg;
    (void)avcOUTNAME;
    msg[0] = '\0';
    if (status == 0) {
        rc = first_call(avrSWAP, accINFILE, msg, msg_size);
    } else if (status < 0) {
        if (ctl != NULL) outputs(avrSWAP, ctl);
        release();
        *aviFAIL = 0;
        avcMSG[0] = '\0';
        return;
    } else if (ctl == NULL) {
        snprintf(msg, msg_size, "wtmrc_discon: called with STATUS %d before the first call (STATUS 0)", status);
        rc = -1;
    } else {
        rc = sample(avrSWAP, msg, msg_size);
    }
    if (rc != 0) {
        release();
        *aviFAIL = -1;
        memcpy(avcMSG, msg, strlen(msg) + 1);
        return;
    }
    outputs(avrSWAP, ctl);
    *aviFAIL = 0;
    avcMSG[0] = '\0';
}
