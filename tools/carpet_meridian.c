/* Meridional stream function and recirculating cells (carpet_meridian.h). */
#include <math.h>
#include <string.h>
#include "carpet_meridian.h"

#define MERIDIAN_PI_ 3.14159265358979323846

void skein_meridian_psi(long nx, long nr, double rmax, const double *ux, double *psi)
{
    const double h = rmax / (double)(nr - 1);
    long i, j;
    for (i = 0; i < nx; i++) {
        psi[i] = 0.0;
        for (j = 1; j < nr; j++) {
            const double r0 = h * (double)(j - 1), r1 = h * (double)j;
            psi[j * nx + i] = psi[(j - 1) * nx + i] + 0.5 * h * (r0 * ux[(j - 1) * nx + i] + r1 * ux[j * nx + i]);
        }
    }
}

void skein_meridian_ring_mean(int na, double phi0, const double *vx, const double *vy, const double *vz,
                              const unsigned char *solid, double mean[3], double *dev2, double *swirl_lo,
                              double *swirl_hi)
{
    double sx = 0.0, sr = 0.0, sp = 0.0, dev = 0.0, lo = 0.0, hi = 0.0;
    int q, any = 0;
    for (q = 0; q < na; q++) {
        const double ph = phi0 + 2.0 * MERIDIAN_PI_ * (double)q / (double)na, cp = cos(ph), sn = sin(ph);
        const double up = -vy[q] * sn + vz[q] * cp;
        sx += vx[q];
        sr += vy[q] * cp + vz[q] * sn;
        sp += up;
        if (!solid || !solid[q]) {
            lo = any && lo < up ? lo : up;
            hi = any && hi > up ? hi : up;
            any = 1;
        }
    }
    mean[0] = sx / (double)na;
    mean[1] = sr / (double)na;
    mean[2] = sp / (double)na;
    for (q = 0; q < na; q++) {
        const double ph = phi0 + 2.0 * MERIDIAN_PI_ * (double)q / (double)na, cp = cos(ph), sn = sin(ph);
        const double ex = vx[q] - mean[0], ey = vy[q] - (mean[1] * cp - mean[2] * sn),
                     ez = vz[q] - (mean[1] * sn + mean[2] * cp);
        dev += ex * ex + ey * ey + ez * ez;
    }
    *dev2 = dev / (double)na;
    *swirl_lo = lo;
    *swirl_hi = hi;
}

/* d f / d(index) along a grid line by central differences, one-sided where a neighbour is
 * off the grid or not fluid (a slip field has a jump there that is no part of the cell). */
static double grid_diff(const double *f, const unsigned char *fluid, long k, long idx, long n, long stride)
{
    const int lo = idx > 0 && fluid[k - stride], hi = idx + 1 < n && fluid[k + stride];
    if (lo && hi)
        return 0.5 * (f[k + stride] - f[k - stride]);
    if (hi)
        return f[k + stride] - f[k];
    if (lo)
        return f[k] - f[k - stride];
    return 0.0;
}

/* Offset in (-1/2, 1/2) of the vertex of the parabola through (-1, a), (0, b), (1, c). */
static double vertex_offset(double a, double b, double c)
{
    const double d = a - 2.0 * b + c;
    double t;
    if (d == 0.0)
        return 0.0;
    t = 0.5 * (a - c) / d;
    return t > 0.5 ? 0.5 : (t < -0.5 ? -0.5 : t);
}

/* Flood-fill the region of sign s of psi that holds seed, into label value id; returns the
 * points filled and leaves the extremum's index in *ext. */
static long fill_region(long nx, long nr, const unsigned char *fluid, const double *psi, int s, long seed, int id,
                        int *label, long *stack, long *ext)
{
    long top = 0, n = 0;
    *ext = seed;
    label[seed] = id;
    stack[top++] = seed;
    while (top > 0) {
        const long k = stack[--top], i = k % nx, j = k / nx;
        long nb[4];
        int q;
        n++;
        if (s * psi[k] > s * psi[*ext])
            *ext = k;
        nb[0] = i > 0 ? k - 1 : -1;
        nb[1] = i + 1 < nx ? k + 1 : -1;
        nb[2] = j > 0 ? k - nx : -1;
        nb[3] = j + 1 < nr ? k + nx : -1;
        for (q = 0; q < 4; q++) {
            const long m = nb[q];
            if (m >= 0 && label[m] == -2 && fluid[m] && s * psi[m] > 0.0) {
                label[m] = id;
                stack[top++] = m;
            }
        }
    }
    return n;
}

int skein_meridian_find_cells(long nx, long nr, double x0, double x1, double rmax, const unsigned char *fluid,
                              const double *ux, const double *ur, const double *psi, double min_fraction,
                              double psi_floor, int *label, long *stack, skein_meridian_cells *out)
{
    const double hx = (x1 - x0) / (double)(nx - 1), hr = rmax / (double)(nr - 1);
    const long n = nx * nr;
    long k, i;
    int id = 0, a, b, over = 0;
    double keep;
    memset(out, 0, sizeof *out);
    for (k = 0; k < n; k++) {
        label[k] = -2; /* unvisited */
        if (fluid[k] && fabs(psi[k]) > out->psi_max)
            out->psi_max = fabs(psi[k]);
    }
    for (i = 0; i < nx; i++)
        if (out->psi_max > 0.0 && fabs(psi[(nr - 1) * nx + i]) / out->psi_max > out->closure)
            out->closure = fabs(psi[(nr - 1) * nx + i]) / out->psi_max;
    if (out->psi_max == 0.0) {
        for (k = 0; k < n; k++)
            label[k] = -1;
        return 0;
    }
    keep = min_fraction * out->psi_max > psi_floor ? min_fraction * out->psi_max : psi_floor;
    for (k = 0; k < n; k++) {
        const int s = psi[k] > 0.0 ? 1 : -1;
        long ext, npts, m;
        skein_meridian_cell *c;
        if (label[k] != -2 || !fluid[k] || psi[k] == 0.0)
            continue;
        npts = fill_region(nx, nr, fluid, psi, s, k, id, label, stack, &ext);
        if (fabs(psi[ext]) < keep || id >= SKEIN_MERIDIAN_MAX_CELLS) {
            over |= fabs(psi[ext]) >= keep;
            out->dropped++;
            for (m = 0; m < n; m++)
                if (label[m] == id)
                    label[m] = -3; /* visited, not a cell */
            continue;
        }
        c = &out->cell[id];
        c->sign = s;
        c->points = npts;
        c->psi = psi[ext];
        {
            const long ei = ext % nx, ej = ext / nx;
            double di = 0.0, dj = 0.0;
            if (ei > 0 && ei + 1 < nx && label[ext - 1] == id && label[ext + 1] == id)
                di = vertex_offset(psi[ext - 1], psi[ext], psi[ext + 1]);
            if (ej > 0 && ej + 1 < nr && label[ext - nx] == id && label[ext + nx] == id)
                dj = vertex_offset(psi[ext - nx], psi[ext], psi[ext + nx]);
            c->x = x0 + hx * ((double)ei + di);
            c->rho = hr * ((double)ej + dj);
        }
        for (m = 0; m < n; m++)
            if (label[m] == id) {
                const long mi = m % nx, mj = m / nx;
                const double om = grid_diff(ur, fluid, m, mi, nx, 1) / hx - grid_diff(ux, fluid, m, mj, nr, nx) / hr;
                c->area += hx * hr;
                c->circulation += om * hx * hr;
            }
        id++;
    }
    out->count = id;
    for (k = 0; k < n; k++)
        if (label[k] < 0)
            label[k] = -1;
    /* largest |psi| first (insertion sort of a handful), labels follow */
    for (a = 1; a < out->count; a++)
        for (b = a; b > 0 && fabs(out->cell[b].psi) > fabs(out->cell[b - 1].psi); b--) {
            const skein_meridian_cell t = out->cell[b];
            out->cell[b] = out->cell[b - 1];
            out->cell[b - 1] = t;
            for (k = 0; k < n; k++)
                label[k] = label[k] == b ? b - 1 : (label[k] == b - 1 ? b : label[k]);
        }
    return over ? -1 : 0;
}
