/* Convergence of the boundary-integral carpet solver (solver = bie) where no closed form
 * exists (make bench; not a test): prolate cell 1.5 x 1 x 1, offset 0.15, nucleus r = 0.35 at
 * (0.5, 0, 0), the smooth non-axisymmetric forcing fbar = (0.3 + y z, x - 0.5 z, x y) at the
 * tips. For wall rings 8..40 (nucleus rings about half): the max error of the wall shear at
 * the nodes of a fixed 17 x 34 wall grid (interpolated traction), of the flow at points 2% of
 * the nucleus radius off the nucleus, 1% of the short axis off the wall and in the bulk, and of
 * the nucleus force/torque, each against the finest grid (relative to the max of the quantity),
 * plus the slip |u| on that wall grid. Data and command: docs/data/carpet_bie_convergence.txt. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "skein.h"
#include "skein_port.h"

#define NR 9
#define NG (17 * 34)
#define NP 60

static skein_carpet C;
static skein_carpet_work W;
static double fx[SKEIN_MAX_CARPET_NODES], fy[SKEIN_MAX_CARPET_NODES], fz[SKEIN_MAX_CARPET_NODES];
static double gx[NG], gy[NG], gz[NG], gnx[NG], gny[NG], gnz[NG];
static double px[NP], py[NP], pz[NP];
static double sh[NR][3][NG], vel[NR][3][NP], slip[NR], ft[NR][6];

static double maxdiff(const double *a0, const double *a1, const double *a2, const double *b0, const double *b1,
                      const double *b2, int n, int lo, int hi, double *scale)
{
    double d = 0.0, s = 0.0;
    int i;
    for (i = lo; i < hi && i < n; i++) {
        d = fmax(d, sqrt(pow(a0[i] - b0[i], 2) + pow(a1[i] - b1[i], 2) + pow(a2[i] - b2[i], 2)));
        s = fmax(s, sqrt(b0[i] * b0[i] + b1[i] * b1[i] + b2[i] * b2[i]));
    }
    *scale = s;
    return d;
}

int main(void)
{
    const int rings[NR] = {8, 10, 12, 16, 20, 24, 28, 32, 37};
    const double ax[3] = {1.5, 1.0, 1.0};
    int k, i, kmax = 0;
    skein_port_set_threads(0);
    if (skein_quad_ring_ellipsoid(ax, NULL, 17, 34, -1.0, gx, gy, gz, gnx, gny, gnz, NULL, NULL, NULL) != SKEIN_OK)
        return 1;
    for (i = 0; i < NP; i++) {
        /* 20 points 2% of r off the nucleus, 20 at 1% of the short axis off the wall, 20 in the bulk */
        const double a = 2.0 * 3.14159265358979 * (i % 20) / 20.0, th = 0.3 + 2.5 * (i % 20) / 19.0;
        const double dx = cos(th), dy = sin(th) * cos(a), dz = sin(th) * sin(a);
        if (i < 20) {
            px[i] = 0.5 + 0.357 * dx;
            py[i] = 0.357 * dy;
            pz[i] = 0.357 * dz;
        } else if (i < 40) {
            /* the wall point in direction d, moved 0.01 along the inward normal */
            const double t = 1.0 / sqrt(dx * dx / 2.25 + dy * dy + dz * dz);
            double nx = -dx * t / 2.25, ny = -dy * t, nz = -dz * t, nn = sqrt(nx * nx + ny * ny + nz * nz);
            px[i] = dx * t + 0.01 * nx / nn;
            py[i] = dy * t + 0.01 * ny / nn;
            pz[i] = dz * t + 0.01 * nz / nn;
        } else {
            px[i] = -0.6 + 0.05 * (i - 40);
            py[i] = 0.3 * dy;
            pz[i] = 0.3 * dz;
        }
    }
    for (k = 0; k < NR; k++) {
        skein_carpet_params p;
        skein_carpet_obs o;
        double *sys;
        skein_carpet_params_default(&p);
        p.solver = SKEIN_CARPET_SOLVER_BIE;
        p.shape = SKEIN_CARPET_SPHEROID;
        p.axes[0] = 1.5;
        p.axes[1] = p.axes[2] = 1.0;
        p.offset = 0.15;
        p.wall_rings = rings[k];
        p.has_nucleus = 1;
        p.nucleus_center[0] = 0.5;
        p.nucleus_radius = 0.35;
        p.nucleus_rings = rings[k] / 2 < 4 ? 4 : rings[k] / 2;
        if (2 * rings[k] * rings[k] > SKEIN_MAX_CARPET_NODES || 2 * p.nucleus_rings * p.nucleus_rings > SKEIN_MAX_NUCLEUS_NODES)
            break;
        sys = malloc(sizeof(double) * skein_carpet_system_doubles(&p));
        if (!sys || skein_carpet_init(&C, &p, sys, skein_carpet_system_doubles(&p), &W) != SKEIN_OK)
            return 1;
        for (i = 0; i < C.nw; i++) {
            fx[i] = 0.3 + C.sy[i] * C.sz[i];
            fy[i] = C.sx[i] - 0.5 * C.sz[i];
            fz[i] = C.sx[i] * C.sy[i];
        }
        if (skein_carpet_solve_forcing(&C, &W, fx, fy, fz, NULL) != SKEIN_OK ||
            skein_carpet_wall_shear(&C, NG, gx, gy, gz, gnx, gny, gnz, sh[k][0], sh[k][1], sh[k][2]) != SKEIN_OK ||
            skein_carpet_velocity(&C, NP, px, py, pz, vel[k][0], vel[k][1], vel[k][2]) != SKEIN_OK ||
            skein_carpet_observe(&C, &W, &o) != SKEIN_OK)
            return 1;
        {
            static double ux[NG], uy[NG], uz[NG];
            if (skein_carpet_velocity(&C, NG, gx, gy, gz, ux, uy, uz) != SKEIN_OK)
                return 1;
            slip[k] = 0.0;
            for (i = 0; i < NG; i++)
                slip[k] = fmax(slip[k], sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]));
        }
        for (i = 0; i < 3; i++) {
            ft[k][i] = o.nucleus_force[i];
            ft[k][3 + i] = o.nucleus_torque[i];
        }
        kmax = k;
        skein_carpet_deinit(&C);
        free(sys);
    }
    printf("# prolate 1.5x1x1, offset 0.15, nucleus 0.35 at x = 0.5, smooth forcing; errors against rings %d\n",
           rings[kmax]);
    printf("# %5s %6s %10s %10s %10s %10s %10s %10s\n", "rings", "nucl", "wall_shear", "u_nucl2%", "u_wall1%",
           "u_bulk", "force_torq", "slip");
    for (k = 0; k < kmax; k++) {
        double s0, s1, s2, s3, e0, e1, e2, e3, ef = 0.0, sf = 0.0;
        e0 = maxdiff(sh[k][0], sh[k][1], sh[k][2], sh[kmax][0], sh[kmax][1], sh[kmax][2], NG, 0, NG, &s0);
        e1 = maxdiff(vel[k][0], vel[k][1], vel[k][2], vel[kmax][0], vel[kmax][1], vel[kmax][2], NP, 0, 20, &s1);
        e2 = maxdiff(vel[k][0], vel[k][1], vel[k][2], vel[kmax][0], vel[kmax][1], vel[kmax][2], NP, 20, 40, &s2);
        e3 = maxdiff(vel[k][0], vel[k][1], vel[k][2], vel[kmax][0], vel[kmax][1], vel[kmax][2], NP, 40, 60, &s3);
        for (i = 0; i < 6; i++) {
            ef = fmax(ef, fabs(ft[k][i] - ft[kmax][i]));
            sf = fmax(sf, fabs(ft[kmax][i]));
        }
        printf("  %5d %6d %10.3e %10.3e %10.3e %10.3e %10.3e %10.3e\n", rings[k], rings[k] / 2 < 4 ? 4 : rings[k] / 2,
               e0 / s0, e1 / s1, e2 / s2, e3 / s3, ef / sf, slip[k] / s3);
    }
    return 0;
}
