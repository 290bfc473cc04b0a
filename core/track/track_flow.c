/* Velocity field and flow statistics of the tracking pipeline (tracking.md): one vector
 * per link, grid interpolation with a growing radius, the cell frame from a direct ellipse
 * fit, binned flow angle, handedness and the maximum curl. */
#include <math.h>
#include <string.h>
#include "skein_track.h"
#include "skein_la.h"
#include "../base/elem.h"

#define SKEIN_TRACK_PI_ 3.14159265358979323846

skein_status skein_track_velocities(const skein_track_spot *s, long n_spots,
                                    const skein_track_link *links, long n_links, double dt,
                                    skein_track_vec *vec)
{
    long k;
    if ((!s && n_spots > 0) || (!links && n_links > 0) || (!vec && n_links > 0) || n_links < 0 ||
        !(dt > 0) || !isfinite(dt))
        return SKEIN_ERR_ARG;
    for (k = 0; k < n_links; k++) {
        const skein_track_spot *a, *b;
        double t;
        if (links[k].source < 0 || links[k].source >= n_spots || links[k].target < 0 ||
            links[k].target >= n_spots)
            return SKEIN_ERR_ARG;
        a = &s[links[k].source];
        b = &s[links[k].target];
        if (b->frame <= a->frame)
            return SKEIN_ERR_ARG;
        t = (b->frame - a->frame) * dt;
        vec[k].x = 0.5 * (a->x + b->x);
        vec[k].y = 0.5 * (a->y + b->y);
        vec[k].z = 0.5 * (a->z + b->z);
        vec[k].vx = (b->x - a->x) / t;
        vec[k].vy = (b->y - a->y) / t;
        vec[k].vz = (b->z - a->z) / t;
        vec[k].track = links[k].track;
    }
    return SKEIN_OK;
}

/* k-th smallest (0-based) of v[0..n) by quickselect; v is permuted. */
static double select_kth(double *v, long n, long k)
{
    long lo = 0, hi = n - 1;
    while (lo < hi) {
        double pivot = v[lo + (hi - lo) / 2];
        long i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                double t = v[i];
                v[i] = v[j];
                v[j] = t;
                i++;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return v[k];
    }
    return v[k];
}

skein_status skein_track_grid_interp(const skein_track_vec *vec, long n_vec, const double *gx,
                                     const double *gy, long n_nodes, double r0, long min_count,
                                     double *scratch, double *gvx, double *gvy, long *cnt,
                                     double *rad)
{
    long g, k;
    if (!vec || !gx || !gy || !scratch || !gvx || !gvy || !cnt || !rad || n_vec < 1 ||
        n_nodes < 0 || !(r0 > 0) || min_count < 1)
        return SKEIN_ERR_ARG;
    for (g = 0; g < n_nodes; g++) {
        double r2 = r0 * r0, sx = 0, sy = 0;
        long inside = 0, used = 0;
        for (k = 0; k < n_vec; k++) {
            double dx = vec[k].x - gx[g], dy = vec[k].y - gy[g];
            scratch[k] = dx * dx + dy * dy;
            if (scratch[k] <= r2)
                inside++;
        }
        if (inside < min_count) {
            /* grow the radius to the min_count-th nearest vector (all if fewer) */
            long kk = (min_count <= n_vec ? min_count : n_vec) - 1;
            double rk = select_kth(scratch, n_vec, kk);
            if (rk > r2)
                r2 = rk;
        }
        for (k = 0; k < n_vec; k++) {
            double dx = vec[k].x - gx[g], dy = vec[k].y - gy[g];
            if (dx * dx + dy * dy <= r2) {
                sx += vec[k].vx;
                sy += vec[k].vy;
                used++;
            }
        }
        gvx[g] = used ? sx / used : 0.0;
        gvy[g] = used ? sy / used : 0.0;
        cnt[g] = used;
        rad[g] = sqrt(r2);
    }
    return SKEIN_OK;
}

skein_status skein_track_grid_boxes(const skein_track_vec *vec, long n_vec, double x0, double y0,
                                    double h, int nx, int ny, long min_count, double *gvx,
                                    double *gvy, long *cnt)
{
    long g, k, n_nodes;
    if (!vec || !gvx || !gvy || !cnt || n_vec < 0 || nx < 1 || ny < 1 || !(h > 0) ||
        !isfinite(x0) || !isfinite(y0) || min_count < 1)
        return SKEIN_ERR_ARG;
    n_nodes = (long)nx * ny;
    for (g = 0; g < n_nodes; g++) {
        gvx[g] = gvy[g] = 0.0;
        cnt[g] = 0;
    }
    /* sums in vector order: the result does not depend on anything but the input order */
    for (k = 0; k < n_vec; k++) {
        double fx = floor((vec[k].x - x0) / h), fy = floor((vec[k].y - y0) / h);
        if (!(fx >= 0 && fx < nx && fy >= 0 && fy < ny))
            continue;
        g = (long)fy * nx + (long)fx;
        gvx[g] += vec[k].vx;
        gvy[g] += vec[k].vy;
        cnt[g]++;
    }
    for (g = 0; g < n_nodes; g++) {
        if (cnt[g] >= min_count) {
            gvx[g] /= (double)cnt[g];
            gvy[g] /= (double)cnt[g];
        } else
            gvx[g] = gvy[g] = NAN;
    }
    return SKEIN_OK;
}

/* ---- ellipse fit ---------------------------------------------------------------------- */

/* Real roots of x^3 + a x^2 + b x + c; returns their number (1 or 3). */
static int cubic_roots(double a, double b, double c, double *r)
{
    double q = (a * a - 3.0 * b) / 9.0, rr = (2.0 * a * a * a - 9.0 * a * b + 27.0 * c) / 54.0;
    double q3 = q * q * q;
    if (rr * rr < q3) {
        double th = skein_acos(rr / sqrt(q3)), sq = -2.0 * sqrt(q);
        r[0] = sq * skein_cos(th / 3.0) - a / 3.0;
        r[1] = sq * skein_cos((th + 2.0 * SKEIN_TRACK_PI_) / 3.0) - a / 3.0;
        r[2] = sq * skein_cos((th - 2.0 * SKEIN_TRACK_PI_) / 3.0) - a / 3.0;
        return 3;
    } else {
        double A = -copysign(skein_cbrt(fabs(rr) + sqrt(rr * rr - q3)), rr), B = A != 0 ? q / A : 0;
        r[0] = A + B - a / 3.0;
        return 1;
    }
}

static void conic_to_geometry(const double *cf, double *cx, double *cy, double *a, double *b,
                              double *ang)
{
    double A = cf[0], B = cf[1], C = cf[2], D = cf[3], E = cf[4], F = cf[5];
    double det = 4 * A * C - B * B, x0, y0, fc, l1, l2, m, d, lmaj, vx, vy;
    x0 = (B * E - 2 * C * D) / det;
    y0 = (B * D - 2 * A * E) / det;
    fc = A * x0 * x0 + B * x0 * y0 + C * y0 * y0 + D * x0 + E * y0 + F;
    m = 0.5 * (A + C);
    d = sqrt(0.25 * (A - C) * (A - C) + 0.25 * B * B);
    l1 = m - d;
    l2 = m + d;
    if (fabs(l1) < fabs(l2)) {
        lmaj = l1;
        *a = sqrt(-fc / l1);
        *b = sqrt(-fc / l2);
    } else {
        lmaj = l2;
        *a = sqrt(-fc / l2);
        *b = sqrt(-fc / l1);
    }
    /* eigenvector of [[A, B/2], [B/2, C]] for lmaj */
    {
        double ux = 0.5 * B, uy = lmaj - A, wx = lmaj - C, wy = 0.5 * B;
        if (ux * ux + uy * uy >= wx * wx + wy * wy) {
            vx = ux;
            vy = uy;
        } else {
            vx = wx;
            vy = wy;
        }
        if (vx == 0 && vy == 0) {
            vx = 1;
            vy = 0;
        }
    }
    *ang = skein_atan2(vy, vx);
    if (*ang > SKEIN_TRACK_PI_ / 2)
        *ang -= SKEIN_TRACK_PI_;
    if (*ang <= -SKEIN_TRACK_PI_ / 2)
        *ang += SKEIN_TRACK_PI_;
    *cx = x0;
    *cy = y0;
}

skein_status skein_track_ellipse_fit(const double *x, const double *y, long n,
                                     skein_track_ellipse *e)
{
    double mx = 0, my = 0, s = 0, S1[9], S2[9], S3[9], T[9], M[9], Mp[9], a1[3] = {0, 0, 0}, a2[3];
    double suu = 0, svv = 0, suv = 0;
    double best_cond = -1;
    int ipiv[3], i, j, k, nr;
    long p;
    if (!x || !y || !e || n < 5)
        return SKEIN_ERR_ARG;
    for (p = 0; p < n; p++) {
        if (!isfinite(x[p]) || !isfinite(y[p]))
            return SKEIN_ERR_ARG;
        mx += x[p];
        my += y[p];
    }
    mx /= n;
    my /= n;
    for (p = 0; p < n; p++)
        s += (x[p] - mx) * (x[p] - mx) + (y[p] - my) * (y[p] - my);
    s = sqrt(s / n);
    if (!(s > 1e-12 * (fabs(mx) + fabs(my))) || !(s > 0))
        return SKEIN_ERR_GEOMETRY; /* all points (numerically) identical */
    memset(S1, 0, sizeof S1);
    memset(S2, 0, sizeof S2);
    memset(S3, 0, sizeof S3);
    /* column-major 3x3: X[r + 3c] */
    for (p = 0; p < n; p++) {
        double u = (x[p] - mx) / s, v = (y[p] - my) / s;
        double d1[3], d2[3];
        d1[0] = u * u;
        d1[1] = u * v;
        d1[2] = v * v;
        d2[0] = u;
        d2[1] = v;
        d2[2] = 1.0;
        suu += u * u;
        svv += v * v;
        suv += u * v;
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                S1[i + 3 * j] += d1[i] * d1[j];
                S2[i + 3 * j] += d1[i] * d2[j];
                S3[i + 3 * j] += d2[i] * d2[j];
            }
    }
    /* Collinear points: the centred second moments have a zero determinant. */
    if (suu * svv - suv * suv <= 1e-12 * (suu + svv) * (suu + svv))
        return SKEIN_ERR_GEOMETRY;
    /* T = -S3^-1 S2^T */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            T[i + 3 * j] = -S2[j + 3 * i];
    if (skein_la_dgetrf(3, S3, 3, ipiv) != SKEIN_OK)
        return SKEIN_ERR_SINGULAR;
    if (skein_la_dgetrs(3, 3, S3, 3, ipiv, T, 3) != SKEIN_OK)
        return SKEIN_ERR_SINGULAR;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double t = S1[i + 3 * j];
            for (k = 0; k < 3; k++)
                t += S2[i + 3 * k] * T[k + 3 * j];
            M[i + 3 * j] = t;
        }
    /* premultiply by inv(C1), C1 = [[0,0,2],[0,-1,0],[2,0,0]] */
    for (j = 0; j < 3; j++) {
        Mp[0 + 3 * j] = 0.5 * M[2 + 3 * j];
        Mp[1 + 3 * j] = -M[1 + 3 * j];
        Mp[2 + 3 * j] = 0.5 * M[0 + 3 * j];
    }
    {
        double tr = Mp[0] + Mp[4] + Mp[8];
        double c1 = Mp[0] * Mp[4] - Mp[3] * Mp[1] + Mp[0] * Mp[8] - Mp[6] * Mp[2] +
                    Mp[4] * Mp[8] - Mp[7] * Mp[5];
        double det = Mp[0] * (Mp[4] * Mp[8] - Mp[7] * Mp[5]) -
                     Mp[3] * (Mp[1] * Mp[8] - Mp[7] * Mp[2]) +
                     Mp[6] * (Mp[1] * Mp[5] - Mp[4] * Mp[2]);
        double roots[3];
        nr = cubic_roots(-tr, c1, -det, roots);
        for (k = 0; k < nr; k++) {
            double A[9], r0[3], r1[3], r2[3], c[3][3], nrm[3], v[3], cond;
            int bi = 0, q;
            memcpy(A, Mp, sizeof A);
            A[0] -= roots[k];
            A[4] -= roots[k];
            A[8] -= roots[k];
            for (q = 0; q < 3; q++) {
                r0[q] = A[0 + 3 * q];
                r1[q] = A[1 + 3 * q];
                r2[q] = A[2 + 3 * q];
            }
#define CROSS(o, a, b) do { o[0] = a[1] * b[2] - a[2] * b[1]; o[1] = a[2] * b[0] - a[0] * b[2]; o[2] = a[0] * b[1] - a[1] * b[0]; } while (0)
            CROSS(c[0], r0, r1);
            CROSS(c[1], r0, r2);
            CROSS(c[2], r1, r2);
#undef CROSS
            for (q = 0; q < 3; q++) {
                nrm[q] = c[q][0] * c[q][0] + c[q][1] * c[q][1] + c[q][2] * c[q][2];
                if (nrm[q] > nrm[bi])
                    bi = q;
            }
            if (!(nrm[bi] > 0))
                continue;
            for (q = 0; q < 3; q++)
                v[q] = c[bi][q] / sqrt(nrm[bi]);
            cond = 4.0 * v[0] * v[2] - v[1] * v[1];
            if (cond > 0 && cond > best_cond) {
                best_cond = cond;
                memcpy(a1, v, sizeof a1);
            }
        }
    }
    if (!(best_cond > 1e-14))
        return SKEIN_ERR_GEOMETRY; /* no ellipse among the solutions */
    for (i = 0; i < 3; i++)
        a2[i] = T[i] * a1[0] + T[i + 3] * a1[1] + T[i + 6] * a1[2];
    {
        double cu[6], cx, cy, aa, bb, ang, nrm = 0;
        double A = a1[0], B = a1[1], C = a1[2], D = a2[0], E = a2[1], F = a2[2], s2 = s * s;
        cu[0] = A; cu[1] = B; cu[2] = C; cu[3] = D; cu[4] = E; cu[5] = F;
        conic_to_geometry(cu, &cx, &cy, &aa, &bb, &ang);
        if (!isfinite(aa) || !isfinite(bb) || !(aa > 0) || !(bb > 0))
            return SKEIN_ERR_GEOMETRY;
        e->cx = mx + s * cx;
        e->cy = my + s * cy;
        e->a = s * aa;
        e->b = s * bb;
        e->angle = ang;
        /* conic in the input frame: u = (x - mx)/s, v = (y - my)/s substituted */
        e->conic[0] = A / s2;
        e->conic[1] = B / s2;
        e->conic[2] = C / s2;
        e->conic[3] = D / s - (2 * A * mx + B * my) / s2;
        e->conic[4] = E / s - (2 * C * my + B * mx) / s2;
        e->conic[5] = F + (A * mx * mx + B * mx * my + C * my * my) / s2 - (D * mx + E * my) / s;
        for (i = 0; i < 6; i++)
            nrm += e->conic[i] * e->conic[i];
        nrm = sqrt(nrm);
        for (i = 0; i < 6; i++)
            e->conic[i] /= nrm;
    }
    return SKEIN_OK;
}

skein_status skein_track_cell_frame(const skein_track_ellipse *e, double post_x, double post_y,
                                    skein_track_frame *f)
{
    double c, s, d;
    if (!e || !f || !isfinite(post_x) || !isfinite(post_y))
        return SKEIN_ERR_ARG;
    c = skein_cos(e->angle);
    s = skein_sin(e->angle);
    d = (post_x - e->cx) * c + (post_y - e->cy) * s;
    if (d == 0 && (post_x != e->cx || post_y != e->cy))
        d = 1e-300; /* on the short axis: ambiguous, keep +angle */
    if (post_x == e->cx && post_y == e->cy)
        return SKEIN_ERR_ARG;
    if (d < 0) {
        c = -c;
        s = -s;
    }
    f->ell = *e;
    f->e1[0] = c;
    f->e1[1] = s;
    f->e2[0] = -s;
    f->e2[1] = c;
    return SKEIN_OK;
}

int skein_track_frame_coords(const skein_track_frame *f, double x, double y, double window,
                             double *s, double *t)
{
    double dx = x - f->ell.cx, dy = y - f->ell.cy;
    double ss = (dx * f->e1[0] + dy * f->e1[1]) / f->ell.a;
    double tt = (dx * f->e2[0] + dy * f->e2[1]) / f->ell.b;
    if (s)
        *s = ss;
    if (t)
        *t = tt;
    return ss * ss + tt * tt <= window * window;
}

skein_status skein_track_flow_bins(const skein_track_frame *f, const double *gvx,
                                   const double *gvy, const long *cnt, int nx, int ny, double x0,
                                   double y0, double h, double window, int nbins, int slab_side,
                                   double curl_threshold, skein_track_bins *out)
{
    int i, j, b;
    double s1 = 0, s2 = 0, s22 = 0, sp = 0, maxc = 0;
    long nall = 0;
    if (!f || !gvx || !gvy || !cnt || !out || nx < 1 || ny < 1 || !(h > 0) || !(window > 0) ||
        nbins < 1 || nbins > SKEIN_TRACK_MAX_BINS || (slab_side != 1 && slab_side != -1))
        return SKEIN_ERR_ARG;
    memset(out, 0, sizeof *out);
    out->nbins = nbins;
    for (b = 0; b < nbins; b++) {
        out->s_lo[b] = -window + 2.0 * window * b / nbins;
        out->s_hi[b] = -window + 2.0 * window * (b + 1) / nbins;
    }
    for (j = 0; j < ny; j++)
        for (i = 0; i < nx; i++) {
            long g = (long)j * nx + i;
            double s, t, v1, v2;
            if (cnt[g] <= 0)
                continue;
            if (!skein_track_frame_coords(f, x0 + i * h, y0 + j * h, window, &s, &t))
                continue;
            v1 = gvx[g] * f->e1[0] + gvy[g] * f->e1[1];
            v2 = gvx[g] * f->e2[0] + gvy[g] * f->e2[1];
            b = (int)floor((s + window) / (2.0 * window) * nbins);
            if (b < 0)
                b = 0;
            if (b >= nbins)
                b = nbins - 1;
            out->v1[b] += v1;
            out->v2[b] += v2;
            out->count[b]++;
            s1 += v1;
            s2 += v2;
            s22 += v2 * v2;
            sp += sqrt(v1 * v1 + v2 * v2);
            nall++;
            {
                /* curl dvy/dx - dvx/dy from the valid neighbours (central where possible) */
                double dvydx = 0, dvxdy = 0;
                int okx = 0, oky = 0;
                long gl = i > 0 ? g - 1 : -1, gr = i < nx - 1 ? g + 1 : -1;
                long gd = j > 0 ? g - nx : -1, gu = j < ny - 1 ? g + nx : -1;
                if (gl >= 0 && gr >= 0 && cnt[gl] > 0 && cnt[gr] > 0) {
                    dvydx = (gvy[gr] - gvy[gl]) / (2 * h);
                    okx = 1;
                } else if (gr >= 0 && cnt[gr] > 0) {
                    dvydx = (gvy[gr] - gvy[g]) / h;
                    okx = 1;
                } else if (gl >= 0 && cnt[gl] > 0) {
                    dvydx = (gvy[g] - gvy[gl]) / h;
                    okx = 1;
                }
                if (gd >= 0 && gu >= 0 && cnt[gd] > 0 && cnt[gu] > 0) {
                    dvxdy = (gvx[gu] - gvx[gd]) / (2 * h);
                    oky = 1;
                } else if (gu >= 0 && cnt[gu] > 0) {
                    dvxdy = (gvx[gu] - gvx[g]) / h;
                    oky = 1;
                } else if (gd >= 0 && cnt[gd] > 0) {
                    dvxdy = (gvx[g] - gvx[gd]) / h;
                    oky = 1;
                }
                if (okx && oky && fabs(dvydx - dvxdy) > maxc)
                    maxc = fabs(dvydx - dvxdy);
            }
        }
    for (b = 0; b < nbins; b++) {
        if (out->count[b] > 0) {
            out->v1[b] /= out->count[b];
            out->v2[b] /= out->count[b];
            out->theta[b] = skein_atan2(fabs(out->v2[b]), fabs(out->v1[b])) * 180.0 / SKEIN_TRACK_PI_;
        } else
            out->theta[b] = NAN;
    }
    if (nall > 0) {
        out->v1_all = s1 / nall;
        out->v2_all = s2 / nall;
        out->speed_all = sp / nall;
        out->theta_all = skein_atan2(fabs(out->v2_all), fabs(out->v1_all)) * 180.0 / SKEIN_TRACK_PI_;
    } else
        out->theta_all = NAN;
    if (nall > 1) {
        double var = (s22 - s2 * s2 / nall) / (nall - 1);
        out->v2_se = sqrt(var > 0 ? var / nall : 0.0);
    }
    /* a transverse mean within three standard errors of zero (or at rounding level) has no
     * sign: no rotation about the long axis is resolved. Three, not two: neighbouring nodes
     * share tracers, so the node means are not independent and v2_se is a lower bound. */
    if (nall > 0 && fabs(out->v2_all) > 3.0 * out->v2_se && fabs(out->v2_all) > 1e-9 * out->speed_all)
        out->handedness = out->v2_all > 0 ? -slab_side : slab_side;
    else
        out->handedness = 0;
    out->max_curl = maxc;
    out->vortex = curl_threshold > 0 && maxc > curl_threshold;
    return SKEIN_OK;
}
