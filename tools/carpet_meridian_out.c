/* The carpet model's meridian frames (carpet_meridian.h): sample, average over azimuth,
 * integrate psi, find the cells, write VTK and CSV. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "skein.h"
#include "carpet_meridian.h"
#include "fileio.h"
#include "vtk.h"

#define MERIDIAN_PI 3.14159265358979323846
#define MERIDIAN_AZIMUTHS 8 /* exact for the azimuthal modes |m| < 8 of the flow */

typedef struct meridian_grid {
    long nx, nr;
    double x0, x1, rmax;
    unsigned char *fluid;
    double *ux, *ur, *uphi, *psi, *asym;
    int *label;
    long *stack;
} meridian_grid;

static void grid_free(meridian_grid *g)
{
    free(g->fluid);
    free(g->ux);
    free(g->ur);
    free(g->uphi);
    free(g->psi);
    free(g->asym);
    free(g->label);
    free(g->stack);
}

/* Sample the flow of c on the grid: MERIDIAN_AZIMUTHS points per (x, rho), one ring after
 * the other (the BIE shares the work of a ring); a point is fluid if every azimuth is. */
static int grid_sample(const skein_carpet *c, meridian_grid *g, char *err, size_t errlen)
{
    const long n = g->nx * g->nr, na = MERIDIAN_AZIMUTHS, np = n * na;
    /* calloc: gcc -O1 (the sanitizer build) cannot see that only the first cnt points are read */
    double *x = calloc((size_t)np, sizeof(double)), *y = calloc((size_t)np, sizeof(double)),
           *z = calloc((size_t)np, sizeof(double)), *vx = calloc((size_t)np, sizeof(double)),
           *vy = calloc((size_t)np, sizeof(double)), *vz = calloc((size_t)np, sizeof(double));
    long k, q, cnt = 0;
    int rc = -1;
    skein_status st;
    if (!x || !y || !z || !vx || !vy || !vz) {
        snprintf(err, errlen, "meridian: out of memory");
        goto done;
    }
    for (k = 0; k < n; k++) {
        const double xi = g->x0 + (g->x1 - g->x0) * (double)(k % g->nx) / (double)(g->nx - 1);
        const double rj = g->rmax * (double)(k / g->nx) / (double)(g->nr - 1);
        g->fluid[k] = 1;
        for (q = 0; q < na; q++) {
            const double ph = 2.0 * MERIDIAN_PI * (double)q / (double)na;
            if (!skein_carpet_in_fluid(c, xi, rj * cos(ph), rj * sin(ph)))
                g->fluid[k] = 0;
        }
        if (!g->fluid[k])
            continue;
        for (q = 0; q < na; q++) {
            const double ph = 2.0 * MERIDIAN_PI * (double)q / (double)na;
            x[cnt] = xi;
            y[cnt] = rj * cos(ph);
            z[cnt] = rj * sin(ph);
            cnt++;
        }
    }
    st = skein_carpet_velocity(c, (size_t)cnt, x, y, z, vx, vy, vz);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "meridian: flow samples: %s", skein_status_str(st));
        goto done;
    }
    cnt = 0;
    for (k = 0; k < n; k++) {
        double sx = 0.0, sr = 0.0, sp = 0.0, dev = 0.0;
        g->ux[k] = g->ur[k] = g->uphi[k] = g->asym[k] = 0.0;
        if (!g->fluid[k])
            continue;
        for (q = 0; q < na; q++) {
            const double ph = 2.0 * MERIDIAN_PI * (double)q / (double)na, cp = cos(ph), sn = sin(ph);
            sx += vx[cnt + q];
            sr += vy[cnt + q] * cp + vz[cnt + q] * sn;
            sp += -vy[cnt + q] * sn + vz[cnt + q] * cp;
        }
        g->ux[k] = sx / (double)na;
        g->ur[k] = k / g->nx == 0 ? 0.0 : sr / (double)na; /* on the axis u_rho of the mean is 0 */
        g->uphi[k] = k / g->nx == 0 ? 0.0 : sp / (double)na;
        for (q = 0; q < na; q++) {
            /* distance of each azimuth's velocity from the axisymmetric field rotated there */
            const double ph = 2.0 * MERIDIAN_PI * (double)q / (double)na, cp = cos(ph), sn = sin(ph);
            const double ex = vx[cnt + q] - g->ux[k], ey = vy[cnt + q] - (g->ur[k] * cp - g->uphi[k] * sn),
                         ez = vz[cnt + q] - (g->ur[k] * sn + g->uphi[k] * cp);
            dev += ex * ex + ey * ey + ez * ez;
        }
        g->asym[k] = sqrt(dev / (double)na);
        cnt += na;
    }
    rc = 0;
done:
    free(x);
    free(y);
    free(z);
    free(vx);
    free(vy);
    free(vz);
    return rc;
}

static int write_vtp(const meridian_grid *g, const char *path, int binary, char *err, size_t errlen)
{
    const long n = g->nx * g->nr, nq = (g->nx - 1) * (g->nr - 1);
    double *pts = malloc(sizeof(double) * 3 * (size_t)n), *vel = malloc(sizeof(double) * 3 * (size_t)n),
           *mer = malloc(sizeof(double) * 3 * (size_t)n), *fl = malloc(sizeof(double) * (size_t)n),
           *cl = malloc(sizeof(double) * (size_t)n);
    long *conn = malloc(sizeof(long) * 4 * (size_t)nq), *off = malloc(sizeof(long) * (size_t)nq);
    skein_vtk_poly poly;
    long k, i, j, q = 0;
    int rc = -1;
    if (!pts || !vel || !mer || !fl || !cl || !conn || !off) {
        snprintf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    for (k = 0; k < n; k++) {
        pts[3 * k] = g->x0 + (g->x1 - g->x0) * (double)(k % g->nx) / (double)(g->nx - 1);
        pts[3 * k + 1] = g->rmax * (double)(k / g->nx) / (double)(g->nr - 1);
        pts[3 * k + 2] = 0.0;
        vel[3 * k] = mer[3 * k] = g->ux[k];
        vel[3 * k + 1] = mer[3 * k + 1] = g->ur[k];
        vel[3 * k + 2] = g->uphi[k];
        mer[3 * k + 2] = 0.0;
        fl[k] = (double)g->fluid[k];
        cl[k] = (double)g->label[k];
    }
    for (j = 0; j + 1 < g->nr; j++)
        for (i = 0; i + 1 < g->nx; i++) {
            conn[4 * q] = j * g->nx + i;
            conn[4 * q + 1] = j * g->nx + i + 1;
            conn[4 * q + 2] = (j + 1) * g->nx + i + 1;
            conn[4 * q + 3] = (j + 1) * g->nx + i;
            off[q] = 4 * (q + 1);
            q++;
        }
    skein_vtk_poly_init(&poly);
    poly.n_points = n;
    poly.points = pts;
    poly.n_polys = nq;
    poly.poly_conn = conn;
    poly.poly_offsets = off;
    skein_vtk_add_point_data(&poly, "psi", 1, g->psi);
    skein_vtk_add_point_data(&poly, "velocity", 3, vel);
    skein_vtk_add_point_data(&poly, "meridional_velocity", 3, mer);
    skein_vtk_add_point_data(&poly, "fluid", 1, fl);
    skein_vtk_add_point_data(&poly, "cell", 1, cl);
    skein_vtk_add_point_data(&poly, "asymmetry", 1, g->asym);
    rc = skein_vtk_write(path, &poly, binary, err, errlen);
done:
    free(pts);
    free(vel);
    free(mer);
    free(fl);
    free(cl);
    free(conn);
    free(off);
    return rc;
}

static int write_csvs(const meridian_grid *g, const skein_meridian_cells *cs, const char *gpath, const char *cpath,
                      char *err, size_t errlen)
{
    skein_tool_afile af;
    FILE *f = skein_tool_afile_open(&af, gpath);
    double am = 0.0, um = 0.0;
    long k;
    int q;
    if (!f) {
        snprintf(err, errlen, "%s: cannot write", gpath);
        return -1;
    }
    fprintf(f, "x,rho,fluid,u_x,u_rho,u_phi,psi,cell,asymmetry\n");
    for (k = 0; k < g->nx * g->nr; k++) {
        const double u2 = g->ux[k] * g->ux[k] + g->ur[k] * g->ur[k] + g->uphi[k] * g->uphi[k];
        fprintf(f, "%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%d,%.9g\n",
                g->x0 + (g->x1 - g->x0) * (double)(k % g->nx) / (double)(g->nx - 1),
                g->rmax * (double)(k / g->nx) / (double)(g->nr - 1), g->fluid[k], g->ux[k], g->ur[k], g->uphi[k],
                g->psi[k], g->label[k], g->asym[k]);
        am = g->asym[k] > am ? g->asym[k] : am;
        um = u2 > um ? u2 : um;
    }
    if (skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: write failed", gpath);
        return -1;
    }
    f = skein_tool_afile_open(&af, cpath);
    if (!f) {
        snprintf(err, errlen, "%s: cannot write", cpath);
        return -1;
    }
    /* asymmetry: max over the grid of the non-axisymmetric part over the max axisymmetric speed */
    fprintf(f, "cells,dropped,psi_max,closure,asymmetry,cell,sign,x,rho,psi,flux,area,circulation,points\n");
    for (q = 0; q < cs->count; q++) {
        const skein_meridian_cell *c = &cs->cell[q];
        fprintf(f, "%d,%d,%.9g,%.9g,%.9g,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%ld\n", cs->count, cs->dropped,
                cs->psi_max, cs->closure, um > 0.0 ? am / sqrt(um) : 0.0, q, c->sign, c->x, c->rho, c->psi,
                2.0 * MERIDIAN_PI * fabs(c->psi), c->area, c->circulation, c->points);
    }
    if (cs->count == 0)
        fprintf(f, "0,%d,%.9g,%.9g,%.9g,-1,0,nan,nan,nan,nan,nan,nan,0\n", cs->dropped, cs->psi_max, cs->closure,
                um > 0.0 ? am / sqrt(um) : 0.0);
    if (skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: write failed", cpath);
        return -1;
    }
    return 0;
}

int skein_tool_carpet_meridian_write(const skein_carpet *c, long nx, const char *dir, long index, int binary,
                                     char *err, size_t errlen)
{
    meridian_grid g;
    skein_meridian_cells cs;
    char name[64], path[1200], gpath[1200], cpath[1200];
    long n, k;
    double umax = 0.0;
    int rc = -1;
    g.nx = nx < 3 ? 3 : nx;
    g.nr = (long)floor((double)(g.nx - 1) * c->par.axes[1] / c->par.axes[0] + 0.5) + 1;
    if (g.nr < 3)
        g.nr = 3;
    g.x0 = -c->par.axes[0];
    g.x1 = c->par.axes[0];
    g.rmax = c->par.axes[1];
    n = g.nx * g.nr;
    g.fluid = malloc((size_t)n);
    g.ux = malloc(sizeof(double) * (size_t)n);
    g.ur = malloc(sizeof(double) * (size_t)n);
    g.uphi = malloc(sizeof(double) * (size_t)n);
    g.psi = malloc(sizeof(double) * (size_t)n);
    g.asym = malloc(sizeof(double) * (size_t)n);
    g.label = malloc(sizeof(int) * (size_t)n);
    g.stack = malloc(sizeof(long) * (size_t)n);
    if (!g.fluid || !g.ux || !g.ur || !g.uphi || !g.psi || !g.asym || !g.label || !g.stack) {
        snprintf(err, errlen, "meridian: out of memory");
        goto done;
    }
    if (grid_sample(c, &g, err, errlen) != 0)
        goto done;
    skein_meridian_psi(g.nx, g.nr, g.rmax, g.ux, g.psi);
    /* cells below 2% of the largest |psi| are fringes of the separatrix, not cells; below
     * 1e-9 umax a b they are round-off of a flow without meridional part */
    for (k = 0; k < n; k++) {
        const double u2 = g.ux[k] * g.ux[k] + g.ur[k] * g.ur[k] + g.uphi[k] * g.uphi[k];
        umax = u2 > umax ? u2 : umax;
    }
    umax = sqrt(umax);
    if (skein_meridian_find_cells(g.nx, g.nr, g.x0, g.x1, g.rmax, g.fluid, g.ux, g.ur, g.psi, 0.02,
                                  1e-9 * umax * g.x1 * g.rmax, g.label,
                                  g.stack, &cs) != 0)
        fprintf(stderr, "skein run: note: meridian frame %ld: more than %d cells; the first %d are listed\n", index,
                SKEIN_MERIDIAN_MAX_CELLS, SKEIN_MERIDIAN_MAX_CELLS);
    snprintf(name, sizeof name, "meridian_%06ld.vtp", index);
    if (skein_tool_path_join(path, sizeof path, dir, name) != 0)
        goto toolong;
    snprintf(name, sizeof name, "meridian_%06ld.csv", index);
    if (skein_tool_path_join(gpath, sizeof gpath, dir, name) != 0)
        goto toolong;
    snprintf(name, sizeof name, "meridian_cells_%06ld.csv", index);
    if (skein_tool_path_join(cpath, sizeof cpath, dir, name) != 0)
        goto toolong;
    if (write_vtp(&g, path, binary, err, errlen) != 0 || write_csvs(&g, &cs, gpath, cpath, err, errlen) != 0)
        goto done;
    rc = 0;
    goto done;
toolong:
    snprintf(err, errlen, "%s: path too long", dir);
done:
    grid_free(&g);
    return rc;
}
