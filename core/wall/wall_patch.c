/* Local patches of the wall grids: which nodes lie near a point, and the smooth window that
 * splits a near-wall correction into a local part and a remainder the wall grid carries. */
#include <math.h>
#include "wall_internal.h"
#include "../base/elem.h"

#define SK_PI 3.14159265358979323846

void skein_wall_grid_coarse(const skein_wall_geom *g, skein_wall_grid *gr)
{
    gr->axi = g->axisymmetric;
    gr->n_rings = g->n_rings;
    gr->n_az = g->n_az;
    gr->ring_x = g->ring_x;
    gr->ring_rho = g->ring_rho;
    gr->x = g->x; gr->y = g->y; gr->z = g->z;
    gr->nwx = g->nwx; gr->nwy = g->nwy; gr->nwz = g->nwz;
}

void skein_wall_grid_fine(const skein_wall_geom *g, const skein_wall_fine *f,
                          skein_wall_grid *gr)
{
    gr->axi = g->axisymmetric;
    gr->n_rings = f->n_rings;
    gr->n_az = f->n_az;
    gr->ring_x = f->ring_x;
    gr->ring_rho = f->ring_rho;
    gr->x = f->x; gr->y = f->y; gr->z = f->z;
    gr->nwx = f->nwx; gr->nwy = f->nwy; gr->nwz = f->nwz;
}

/* An upper bound of acos(x), |x| <= 1, within 2e-4 of it: Abramowitz & Stegun 4.4.45
 * (sqrt(1 - x) times a cubic, |error| <= 6.7e-5 on [0, 1], reflected for x < 0) plus 1e-4.
 * ball_runs only needs a run that contains every node within r (the callers test the
 * distance, a node outside adds an exact zero), and skein_acos at every ring of every patch
 * was ~5% of a near-wall step. */
static double acos_above(double x)
{
    double a = fabs(x), v = sqrt(1.0 - a) * (1.5707288 - a * (0.2121144 - a * (0.0742610 -
                                                                     a * 0.0187293)));
    return (x < 0.0 ? SK_PI - v : v) + 1e-4;
}

/* Ring i at (x_i, rho_i): |y - c|^2 = dx^2 + rho_c^2 + rho_i^2 - 2 rho_c rho_i cos(phi - phi_c),
 * so the nodes within r have cos(phi - phi_c) >= C, an azimuth interval about phi_c. */
int skein_wall_ball_runs(const skein_wall_grid *gr, const double c[3], double r, int *ring,
                         int *m0, int *cnt)
{
    const int na = gr->n_az;
    const double dph = 2.0 * SK_PI / na, rc = sqrt(c[1] * c[1] + c[2] * c[2]);
    double phc = skein_atan2(c[2], c[1]);
    int i, k = 0;
    for (i = 0; i < gr->n_rings; i++) {
        double dx, ri, C, half;
        long lo, hi;
        if (!gr->axi) {
            ring[k] = i;
            m0[k] = 0;
            cnt[k++] = na;
            continue;
        }
        dx = c[0] - gr->ring_x[i];
        ri = gr->ring_rho[i];
        if (dx * dx + (rc - ri) * (rc - ri) > r * r)
            continue;
        C = rc * ri > 0.0 ? (dx * dx + rc * rc + ri * ri - r * r) / (2.0 * rc * ri) : -2.0;
        if (C <= -1.0) {
            ring[k] = i;
            m0[k] = 0;
            cnt[k++] = na;
            continue;
        }
        half = acos_above(C > 1.0 ? 1.0 : C);
        lo = (long)ceil((phc - half) / dph - 1e-9);
        hi = (long)floor((phc + half) / dph + 1e-9);
        if (hi < lo)
            continue;
        ring[k] = i;
        m0[k] = (int)(((lo % na) + na) % na);
        cnt[k++] = hi - lo + 1 >= na ? na : (int)(hi - lo + 1);
    }
    return k;
}

/* 1 - the septic smoothstep 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7: C3 at both ends, no exp.
 * Measured against the C-infinity exp(-1/s) blend on the demo bed (bench_wall_near, fiber
 * nodes vs a 6272-node wall, 578 / 1152 / 2450 nodes): 1.8e-3 5.3e-4 1.1e-4 against 1.9e-3
 * 5.9e-4 2.8e-4, and 40% cheaper patches; its flatter ends suit the wall grid better. */
double skein_wall_window(double d, double r1, double r2)
{
    double s, s4;
    if (d <= r1)
        return 1.0;
    if (d >= r2)
        return 0.0;
    s = (d - r1) / (r2 - r1);
    s4 = s * s * s * s;
    return 1.0 - s4 * (35.0 - s * (84.0 - s * (70.0 - 20.0 * s)));
}
