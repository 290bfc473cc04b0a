/* Active carpet: the evolving state as bytes (checkpoints are the host's framing around
 * these), the fluid domain test and the polarity defects through the analysis module. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "skein_carpet.h"

/* Version 1 layout (native byte order, no padding): this header, then P_x, P_y, P_z and the
 * warm start P.grad u.P that the solution of P was computed from, Nw doubles each. The layout is the one `skein run` checkpoints
 * used before the kernel owned it, so those checkpoints still load. */
#define STATE_MAGIC 0x534b4350u /* "SKCP" */
typedef struct state_header {
    uint32_t magic, version;
    int32_t nw, pad;
    double t, dt;
    int64_t steps;
} state_header;

size_t skein_carpet_state_bytes(const skein_carpet *c)
{
    if (!c || !c->ready)
        return 0;
    return sizeof(state_header) + sizeof(double) * 4 * (size_t)c->nw;
}

/* The statuses save and load share: arguments, lifecycle, exact length. */
static skein_status check_buffer(const skein_carpet *c, const void *buf, size_t len)
{
    if (!c || !buf)
        return SKEIN_ERR_ARG;
    if (!c->ready)
        return SKEIN_ERR_STATE;
    if (len != skein_carpet_state_bytes(c))
        return SKEIN_ERR_ARG;
    return SKEIN_OK;
}

skein_status skein_carpet_save(const skein_carpet *c, void *buf, size_t len)
{
    unsigned char *b = (unsigned char *)buf;
    size_t nb;
    state_header h;
    skein_status st = check_buffer(c, buf, len);
    if (st != SKEIN_OK)
        return st;
    nb = sizeof(double) * (size_t)c->nw;
    memset(&h, 0, sizeof h);
    h.magic = STATE_MAGIC;
    h.version = SKEIN_CARPET_STATE_VERSION;
    h.nw = c->nw;
    h.t = c->t;
    h.dt = c->par.dt;
    h.steps = c->steps;
    memcpy(b, &h, sizeof h);
    memcpy(b + sizeof h, c->px, nb);
    memcpy(b + sizeof h + nb, c->py, nb);
    memcpy(b + sizeof h + 2 * nb, c->pz, nb);
    memcpy(b + sizeof h + 3 * nb, c->epp_in, nb);
    return SKEIN_OK;
}

static int all_finite(const unsigned char *b, size_t count)
{
    size_t i;
    for (i = 0; i < count; i++) {
        double v;
        memcpy(&v, b + i * sizeof v, sizeof v);
        if (!isfinite(v))
            return 0;
    }
    return 1;
}

skein_status skein_carpet_load(skein_carpet *c, const void *buf, size_t len)
{
    const unsigned char *b = (const unsigned char *)buf;
    size_t nb;
    state_header h;
    skein_status st = check_buffer(c, buf, len);
    if (st != SKEIN_OK)
        return st;
    memcpy(&h, b, sizeof h);
    if (h.magic != STATE_MAGIC || h.version != SKEIN_CARPET_STATE_VERSION || h.nw != c->nw || !isfinite(h.t) ||
        h.steps < 0 || !all_finite(b + sizeof h, 4 * (size_t)c->nw))
        return SKEIN_ERR_FORMAT;
    nb = sizeof(double) * (size_t)c->nw;
    memcpy(c->px, b + sizeof h, nb);
    memcpy(c->py, b + sizeof h + nb, nb);
    memcpy(c->pz, b + sizeof h + 2 * nb, nb);
    memcpy(c->epp, b + sizeof h + 3 * nb, nb);
    memcpy(c->epp_in, c->epp, nb);
    c->t = h.t;
    c->steps = (long)h.steps;
    c->solved = 0;
    return SKEIN_OK;
}

int skein_carpet_in_fluid(const skein_carpet *c, double x, double y, double z)
{
    const double *a;
    double e;
    if (!c)
        return 0;
    a = c->par.axes;
    e = (x / a[0]) * (x / a[0]) + (y / a[1]) * (y / a[1]) + (z / a[2]) * (z / a[2]);
    if (!(e < 1.0))
        return 0;
    if (c->par.has_nucleus) {
        const double dx = x - c->par.nucleus_center[0], dy = y - c->par.nucleus_center[1],
                     dz = z - c->par.nucleus_center[2];
        if (dx * dx + dy * dy + dz * dz <= c->par.nucleus_radius * c->par.nucleus_radius)
            return 0;
    }
    return 1;
}

skein_status skein_carpet_defects(const skein_carpet *c, skein_carpet_work *ws, skein_analysis_defects *out)
{
    double tilt = 0.0;
    int i, nth, nph;
    skein_status st;
    if (!c || !ws || !out)
        return SKEIN_ERR_ARG;
    if (!c->ready)
        return SKEIN_ERR_STATE;
    memset(out, 0, sizeof *out);
    for (i = 0; i < c->nw; i++) {
        const double d = c->px[i] * c->wnx[i] + c->py[i] * c->wny[i] + c->pz[i] * c->wnz[i];
        double *p = ws->dpv + 3 * i;
        p[0] = c->px[i] - d * c->wnx[i];
        p[1] = c->py[i] - d * c->wny[i];
        p[2] = c->pz[i] - d * c->wnz[i];
        tilt += sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        ws->dpos[3 * i] = c->wx[i];
        ws->dpos[3 * i + 1] = c->wy[i];
        ws->dpos[3 * i + 2] = c->wz[i];
    }
    /* a normal bed has only round-off tangential parts: its minima are noise, not defects */
    if (!(tilt / c->nw > 1e-3))
        return SKEIN_OK;
    nth = c->nt < SKEIN_ANALYSIS_MAX_THETA ? c->nt : SKEIN_ANALYSIS_MAX_THETA;
    nph = c->np < SKEIN_ANALYSIS_MAX_PHI ? c->np : SKEIN_ANALYSIS_MAX_PHI;
    st = skein_analysis_grid_init(&ws->grid, c->par.axes, nth, nph, 1.5 * c->h_wall);
    if (st == SKEIN_OK)
        st = skein_analysis_grid_average(&ws->grid, (size_t)c->nw, ws->dpos, ws->dpv);
    if (st == SKEIN_OK)
        st = skein_analysis_find_defects(&ws->grid, (size_t)c->nw, ws->dpos, ws->dpv, 0.5, 0, 0, out);
    return st;
}
