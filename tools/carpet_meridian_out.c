/* The carpet model's meridian frames (carpet_meridian.h): sample, average over azimuth,
 * integrate psi, find the cells, write VTK and CSV. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "carpet_meridian.h"
#include "fileio.h"
#include "vtk.h"

#define MERIDIAN_PI 3.14159265358979323846
#define MERIDIAN_AZIMUTHS 8          /* exact for the azimuthal modes |m| < 8 of the flow */
#define MERIDIAN_AZIMUTHS_OFFAXIS 32 /* an off-axis nucleus: the flow has every mode, and is 0 inside it */
#define MERIDIAN_SHELL_RINGS 8       /* near-nucleus shell: rings about x ... */
#define MERIDIAN_SHELL_AZIMUTHS 16   /* ... times azimuths (rings about x keep the BIE's work shared) */
#define MERIDIAN_SHELL_GAP 0.15      /* shell radius = (1 + this) x nucleus radius */

typedef struct meridian_grid {
    long nx, nr;
    int na;      /* azimuths per ring */
    double phi0; /* azimuth of the first one: the nucleus centre's (0 without an off-axis nucleus) */
    double x0, x1, rmax;
    unsigned char *fluid;
    double *ux, *ur, *uphi, *psi, *asym, *srange;
    int *label;
    long *stack;
    /* the two half-planes phi0 (sector 0, through the nucleus centre) and phi0 + pi (sector 1) */
    unsigned char *sfluid[2];
    double *sux[2], *sur[2], *sup[2], *spsi[2];
    int *slabel[2];
    double e_mean, e_dev; /* volume-weighted sums of |mean|^2 and of the non-axisymmetric part */
} meridian_grid;

static void grid_free(meridian_grid *g)
{
    int s;
    free(g->fluid);
    free(g->ux);
    free(g->ur);
    free(g->uphi);
    free(g->psi);
    free(g->asym);
    free(g->srange);
    free(g->label);
    free(g->stack);
    for (s = 0; s < 2; s++) {
        free(g->sfluid[s]);
        free(g->sux[s]);
        free(g->sur[s]);
        free(g->sup[s]);
        free(g->spsi[s]);
        free(g->slabel[s]);
    }
}

static int in_wall(const skein_carpet *c, double x, double y, double z)
{
    const double *a = c->par.axes;
    return (x / a[0]) * (x / a[0]) + (y / a[1]) * (y / a[1]) + (z / a[2]) * (z / a[2]) < 1.0;
}

/* Sample the flow of c on the grid: na points per (x, rho), one ring after the other (the BIE
 * shares the work of a ring). A point is fluid if its whole ring is inside the wall and not
 * all of it inside the nucleus; azimuths inside the nucleus (off-axis) have u = 0, the held
 * nucleus's velocity. Fills the azimuthal means, the asymmetry, the swirl range, the two
 * sectors and the energy sums. */
static int grid_sample(const skein_carpet *c, meridian_grid *g, char *err, size_t errlen)
{
    const long n = g->nx * g->nr, na = g->na, np = n * na, half = g->na / 2;
    /* calloc: gcc -O1 (the sanitizer build) cannot see that only the first cnt points are read */
    double *x = calloc((size_t)np, sizeof(double)), *y = calloc((size_t)np, sizeof(double)),
           *z = calloc((size_t)np, sizeof(double)), *vx = calloc((size_t)np, sizeof(double)),
           *vy = calloc((size_t)np, sizeof(double)), *vz = calloc((size_t)np, sizeof(double));
    unsigned char *solid = calloc((size_t)np, 1);
    double *rx = calloc((size_t)na, sizeof(double)), *ry = calloc((size_t)na, sizeof(double)),
           *rz = calloc((size_t)na, sizeof(double));
    long k, q, cnt = 0;
    int rc = -1, s;
    skein_status st;
    if (!x || !y || !z || !vx || !vy || !vz || !solid || !rx || !ry || !rz) {
        snprintf(err, errlen, "meridian: out of memory");
        goto done;
    }
    for (k = 0; k < n; k++) {
        const double xi = g->x0 + (g->x1 - g->x0) * (double)(k % g->nx) / (double)(g->nx - 1);
        const double rj = g->rmax * (double)(k / g->nx) / (double)(g->nr - 1);
        long nsolid = 0;
        g->fluid[k] = 1;
        for (q = 0; q < na; q++) {
            const double ph = g->phi0 + 2.0 * MERIDIAN_PI * (double)q / (double)na;
            const double py = rj * cos(ph), pz = rj * sin(ph);
            solid[k * na + q] = 0;
            if (!in_wall(c, xi, py, pz))
                g->fluid[k] = 0;
            else if (!skein_carpet_in_fluid(c, xi, py, pz)) {
                solid[k * na + q] = 1;
                nsolid++;
            }
        }
        if (nsolid == na)
            g->fluid[k] = 0;
        if (!g->fluid[k])
            continue;
        for (q = 0; q < na; q++) {
            const double ph = g->phi0 + 2.0 * MERIDIAN_PI * (double)q / (double)na;
            if (solid[k * na + q])
                continue;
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
    g->e_mean = g->e_dev = 0.0;
    for (k = 0; k < n; k++) {
        const int axis = k / g->nx == 0;
        const double rj = g->rmax * (double)(k / g->nx) / (double)(g->nr - 1);
        double mean[3], dev2, lo, hi;
        g->ux[k] = g->ur[k] = g->uphi[k] = g->asym[k] = g->srange[k] = 0.0;
        for (s = 0; s < 2; s++) {
            g->sfluid[s][k] = 0;
            g->sux[s][k] = g->sur[s][k] = g->sup[s][k] = 0.0;
        }
        if (!g->fluid[k])
            continue;
        for (q = 0; q < na; q++) {
            if (solid[k * na + q]) {
                rx[q] = ry[q] = rz[q] = 0.0;
                continue;
            }
            rx[q] = vx[cnt];
            ry[q] = vy[cnt];
            rz[q] = vz[cnt];
            cnt++;
        }
        skein_meridian_ring_mean((int)na, g->phi0, rx, ry, rz, solid + k * na, mean, &dev2, &lo, &hi);
        g->ux[k] = mean[0];
        g->ur[k] = axis ? 0.0 : mean[1]; /* on the axis u_rho and u_phi of the mean are 0 */
        g->uphi[k] = axis ? 0.0 : mean[2];
        if (axis) {
            /* the deviation from the mean with its exact axis values */
            dev2 = 0.0;
            for (q = 0; q < na; q++)
                dev2 += (rx[q] - g->ux[k]) * (rx[q] - g->ux[k]) + ry[q] * ry[q] + rz[q] * rz[q];
            dev2 /= (double)na;
        }
        g->asym[k] = sqrt(dev2);
        g->srange[k] = axis ? 0.0 : hi - lo;
        /* volume element 2 pi rho dx drho: the rho factor is enough for a ratio */
        g->e_mean += rj * (g->ux[k] * g->ux[k] + g->ur[k] * g->ur[k] + g->uphi[k] * g->uphi[k]);
        g->e_dev += rj * dev2;
        for (s = 0; s < 2; s++) {
            const long qs = s == 0 ? 0 : half;
            const double ph = g->phi0 + 2.0 * MERIDIAN_PI * (double)qs / (double)na, cp = cos(ph), sn = sin(ph);
            if (solid[k * na + qs])
                continue;
            g->sfluid[s][k] = 1;
            g->sux[s][k] = rx[qs];
            g->sur[s][k] = axis ? 0.0 : ry[qs] * cp + rz[qs] * sn;
            g->sup[s][k] = axis ? 0.0 : -ry[qs] * sn + rz[qs] * cp;
        }
    }
    rc = 0;
done:
    free(x);
    free(y);
    free(z);
    free(vx);
    free(vy);
    free(vz);
    free(solid);
    free(rx);
    free(ry);
    free(rz);
    return rc;
}

/* Mean speed on a sphere of radius (1 + MERIDIAN_SHELL_GAP) a_N about the nucleus centre and on
 * the same sphere mirrored to the anterior side (x -> -x), over the directions whose points
 * are in the fluid in both (rings about x through the centre, weight sin t). */
static int shell_speeds(const skein_carpet *c, double *near, double *mirror, long *used, char *err, size_t errlen)
{
    enum { NS = MERIDIAN_SHELL_RINGS * MERIDIAN_SHELL_AZIMUTHS };
    const double *cn = c->par.nucleus_center, r = (1.0 + MERIDIAN_SHELL_GAP) * c->par.nucleus_radius;
    double x[2 * NS], y[2 * NS], z[2 * NS], vx[2 * NS], vy[2 * NS], vz[2 * NS], w[NS], sw = 0.0, s0 = 0.0,
        s1 = 0.0;
    long k, m = 0;
    skein_status st;
    for (k = 0; k < NS; k++) {
        const long it = k / MERIDIAN_SHELL_AZIMUTHS, ip = k % MERIDIAN_SHELL_AZIMUTHS;
        const double t = MERIDIAN_PI * ((double)it + 0.5) / MERIDIAN_SHELL_RINGS,
                     p = 2.0 * MERIDIAN_PI * (double)ip / MERIDIAN_SHELL_AZIMUTHS;
        const double px = cn[0] + r * cos(t), py = cn[1] + r * sin(t) * cos(p), pz = cn[2] + r * sin(t) * sin(p);
        if (!skein_carpet_in_fluid(c, px, py, pz) || !skein_carpet_in_fluid(c, -px, py, pz))
            continue;
        x[m] = px;
        y[m] = py;
        z[m] = pz;
        w[m] = sin(t);
        m++;
    }
    for (k = 0; k < m; k++) {
        x[m + k] = -x[k];
        y[m + k] = y[k];
        z[m + k] = z[k];
    }
    *used = m;
    *near = *mirror = 0.0;
    if (m == 0)
        return 0;
    st = skein_carpet_velocity(c, (size_t)(2 * m), x, y, z, vx, vy, vz);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "meridian: nucleus shell: %s", skein_status_str(st));
        return -1;
    }
    for (k = 0; k < m; k++) {
        sw += w[k];
        s0 += w[k] * sqrt(vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]);
        s1 += w[k] * sqrt(vx[m + k] * vx[m + k] + vy[m + k] * vy[m + k] + vz[m + k] * vz[m + k]);
    }
    *near = s0 / sw;
    *mirror = s1 / sw;
    return 0;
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

/* One row per cell of a sector (sector 0: the half-plane through the nucleus centre). */
static void sector_cells_rows(FILE *f, int sec, double phi, const skein_meridian_cells *cs)
{
    int q;
    for (q = 0; q < cs->count; q++) {
        const skein_meridian_cell *c = &cs->cell[q];
        fprintf(f, "%d,%.9g,%d,%d,%.9g,%.9g,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%ld\n", sec, phi, cs->count, cs->dropped,
                cs->psi_max, cs->closure, q, c->sign, c->x, c->rho, c->psi, c->area, c->circulation, c->points);
    }
    if (cs->count == 0)
        fprintf(f, "%d,%.9g,0,%d,%.9g,%.9g,-1,0,nan,nan,nan,nan,nan,0\n", sec, phi, cs->dropped, cs->psi_max,
                cs->closure);
}

/* 1 if the segment between the centres of the strongest cell of each sign of sector 0 passes
 * through the nucleus's section in that half-plane (the nucleus sits between the cells). */
static int nucleus_between(const skein_carpet *c, double phi0, const skein_meridian_cells *cs)
{
    const double *cn = c->par.nucleus_center;
    const double xn = cn[0], rn = cn[1] * cos(phi0) + cn[2] * sin(phi0), a = c->par.nucleus_radius;
    int q, ip = -1, im = -1;
    double ax, ar, bx, br, t, dx, dr, L2;
    for (q = 0; q < cs->count; q++) {
        if (cs->cell[q].sign > 0 && ip < 0)
            ip = q;
        if (cs->cell[q].sign < 0 && im < 0)
            im = q;
    }
    if (!c->par.has_nucleus || ip < 0 || im < 0)
        return 0;
    ax = cs->cell[ip].x;
    ar = cs->cell[ip].rho;
    bx = cs->cell[im].x;
    br = cs->cell[im].rho;
    L2 = (bx - ax) * (bx - ax) + (br - ar) * (br - ar);
    t = L2 > 0.0 ? ((xn - ax) * (bx - ax) + (rn - ar) * (br - ar)) / L2 : 0.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    dx = ax + t * (bx - ax) - xn;
    dr = ar + t * (br - ar) - rn;
    return dx * dx + dr * dr < a * a;
}

/* The sectors (the half-planes phi0 and phi0 + pi: the plane through the long axis and the
 * nucleus centre) and the summary of the non-axisymmetric flow. */
static int write_sectors(const skein_carpet *c, const meridian_grid *g, const skein_meridian_cells scs[2],
                         const char *gpath, const char *cpath, const char *spath, char *err, size_t errlen)
{
    skein_tool_afile af;
    FILE *f = skein_tool_afile_open(&af, gpath);
    double um = 0.0, near = 0.0, mirror = 0.0;
    long k, used = 0;
    int s;
    if (!f) {
        snprintf(err, errlen, "%s: cannot write", gpath);
        return -1;
    }
    fprintf(f, "sector,phi,x,rho,fluid,u_x,u_rho,u_phi,psi,cell,swirl_range\n");
    for (s = 0; s < 2; s++)
        for (k = 0; k < g->nx * g->nr; k++)
            fprintf(f, "%d,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%d,%.9g\n", s, g->phi0 + MERIDIAN_PI * s,
                    g->x0 + (g->x1 - g->x0) * (double)(k % g->nx) / (double)(g->nx - 1),
                    g->rmax * (double)(k / g->nx) / (double)(g->nr - 1), g->sfluid[s][k], g->sux[s][k],
                    g->sur[s][k], g->sup[s][k], g->spsi[s][k], g->slabel[s][k], g->srange[k]);
    if (skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: write failed", gpath);
        return -1;
    }
    if (!(f = skein_tool_afile_open(&af, cpath))) {
        snprintf(err, errlen, "%s: cannot write", cpath);
        return -1;
    }
    fprintf(f, "sector,phi,cells,dropped,psi_max,closure,cell,sign,x,rho,psi,area,circulation,points\n");
    for (s = 0; s < 2; s++)
        sector_cells_rows(f, s, g->phi0 + MERIDIAN_PI * s, &scs[s]);
    if (skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: write failed", cpath);
        return -1;
    }
    if (c->par.has_nucleus && shell_speeds(c, &near, &mirror, &used, err, errlen) != 0)
        return -1;
    for (k = 0; k < g->nx * g->nr; k++)
        um = fabs(g->uphi[k]) > um ? fabs(g->uphi[k]) : um;
    if (!(f = skein_tool_afile_open(&af, spath))) {
        snprintf(err, errlen, "%s: cannot write", spath);
        return -1;
    }
    fprintf(f, "azimuths,phi0,nonaxisymmetric_energy,swirl_variation,sector0_cells,sector1_cells,nucleus_between,"
               "shell_radius,shell_points,speed_near_nucleus,speed_mirror,speed_ratio\n");
    {
        double srm = 0.0;
        for (k = 0; k < g->nx * g->nr; k++)
            srm = g->srange[k] > srm ? g->srange[k] : srm;
        fprintf(f, "%d,%.9g,%.9g,%.9g,%d,%d,%d,%.9g,%ld,%.9g,%.9g,%.9g\n", g->na, g->phi0,
                g->e_mean + g->e_dev > 0.0 ? g->e_dev / (g->e_mean + g->e_dev) : 0.0, um > 0.0 ? srm / um : 0.0,
                scs[0].count, scs[1].count, nucleus_between(c, g->phi0, &scs[0]),
                c->par.has_nucleus ? (1.0 + MERIDIAN_SHELL_GAP) * c->par.nucleus_radius : 0.0, used, near, mirror,
                mirror > 0.0 ? near / mirror : 0.0);
    }
    if (skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: write failed", spath);
        return -1;
    }
    return 0;
}

#define PATH_LEN 1200

/* out (PATH_LEN bytes) = dir/printf(fmt, index); nonzero when it does not fit. */
static int frame_path(char *out, const char *dir, const char *fmt, long index)
{
    char name[64];
    snprintf(name, sizeof name, fmt, index);
    return skein_tool_path_join(out, PATH_LEN, dir, name) != 0;
}

int skein_tool_carpet_meridian_write(const skein_carpet *c, long nx, const char *dir, long index, int binary,
                                     char *err, size_t errlen)
{
    meridian_grid g;
    skein_meridian_cells cs, scs[2];
    char path[PATH_LEN], gpath[PATH_LEN], cpath[PATH_LEN], sgpath[PATH_LEN], scpath[PATH_LEN], spath[PATH_LEN];
    const double *cn = c->par.nucleus_center;
    long n, k;
    double umax = 0.0;
    int rc = -1, s;
    memset(&g, 0, sizeof g);
    g.nx = nx < 3 ? 3 : nx;
    g.nr = (long)floor((double)(g.nx - 1) * c->par.axes[1] / c->par.axes[0] + 0.5) + 1;
    if (g.nr < 3)
        g.nr = 3;
    g.x0 = -c->par.axes[0];
    g.x1 = c->par.axes[0];
    g.rmax = c->par.axes[1];
    /* an off-axis nucleus: more azimuths, the first through its centre */
    if (c->par.has_nucleus && (cn[1] != 0.0 || cn[2] != 0.0)) {
        g.na = MERIDIAN_AZIMUTHS_OFFAXIS;
        g.phi0 = atan2(cn[2], cn[1]);
    } else {
        g.na = MERIDIAN_AZIMUTHS;
        g.phi0 = 0.0;
    }
    n = g.nx * g.nr;
    g.fluid = malloc((size_t)n);
    g.ux = malloc(sizeof(double) * (size_t)n);
    g.ur = malloc(sizeof(double) * (size_t)n);
    g.uphi = malloc(sizeof(double) * (size_t)n);
    g.psi = malloc(sizeof(double) * (size_t)n);
    g.asym = malloc(sizeof(double) * (size_t)n);
    g.srange = malloc(sizeof(double) * (size_t)n);
    g.label = malloc(sizeof(int) * (size_t)n);
    g.stack = malloc(sizeof(long) * (size_t)n);
    for (s = 0; s < 2; s++) {
        g.sfluid[s] = malloc((size_t)n);
        g.sux[s] = malloc(sizeof(double) * (size_t)n);
        g.sur[s] = malloc(sizeof(double) * (size_t)n);
        g.sup[s] = malloc(sizeof(double) * (size_t)n);
        g.spsi[s] = malloc(sizeof(double) * (size_t)n);
        g.slabel[s] = malloc(sizeof(int) * (size_t)n);
        if (!g.sfluid[s] || !g.sux[s] || !g.sur[s] || !g.sup[s] || !g.spsi[s] || !g.slabel[s]) {
            snprintf(err, errlen, "meridian: out of memory");
            goto done;
        }
    }
    if (!g.fluid || !g.ux || !g.ur || !g.uphi || !g.psi || !g.asym || !g.srange || !g.label || !g.stack) {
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
    /* each sector's own psi = int_0^rho u_x r dr at that azimuth: the stream function of the
     * half-plane's flow where the flow is locally axisymmetric (docs/carpet.md, Meridian output) */
    for (s = 0; s < 2; s++) {
        skein_meridian_psi(g.nx, g.nr, g.rmax, g.sux[s], g.spsi[s]);
        if (skein_meridian_find_cells(g.nx, g.nr, g.x0, g.x1, g.rmax, g.sfluid[s], g.sux[s], g.sur[s], g.spsi[s],
                                      0.02, 1e-9 * umax * g.x1 * g.rmax, g.slabel[s], g.stack, &scs[s]) != 0)
            fprintf(stderr, "skein run: note: meridian frame %ld, sector %d: more than %d cells; the first %d are "
                    "listed\n", index, s, SKEIN_MERIDIAN_MAX_CELLS, SKEIN_MERIDIAN_MAX_CELLS);
    }
    if (frame_path(path, dir, "meridian_%06ld.vtp", index) || frame_path(gpath, dir, "meridian_%06ld.csv", index) ||
        frame_path(cpath, dir, "meridian_cells_%06ld.csv", index) ||
        frame_path(sgpath, dir, "meridian_sectors_%06ld.csv", index) ||
        frame_path(scpath, dir, "meridian_sector_cells_%06ld.csv", index) ||
        frame_path(spath, dir, "meridian_summary_%06ld.csv", index))
        goto toolong;
    if (write_vtp(&g, path, binary, err, errlen) != 0 || write_csvs(&g, &cs, gpath, cpath, err, errlen) != 0 ||
        write_sectors(c, &g, scs, sgpath, scpath, spath, err, errlen) != 0)
        goto done;
    rc = 0;
    goto done;
toolong:
    snprintf(err, errlen, "%s: path too long", dir);
done:
    grid_free(&g);
    return rc;
}
