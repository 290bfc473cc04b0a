/* Restarted GMRES(m) with modified Gram-Schmidt Arnoldi and Givens rotations, right
 * preconditioned so the monitored residual is that of the original system. */
#include <math.h>
#include <string.h>
#include "skein_gmres.h"
#include "lanes.h"
#include "elem.h"

#define M_RST SKEIN_GMRES_RESTART

size_t skein_gmres_work_doubles(size_t n)
{
    return SKEIN_GMRES_WORK_DOUBLES(n);
}

double skein_gmres_dot(size_t n, const double *a, const double *b)
{
    /* Fixed partial sums (lanes.h): the same bits for any thread count, vector width and
       compiler. */
    double p[SKEIN_LANES];
    size_t i = 0;
    int k;
    skein_lanes_zero(p);
    for (; i + SKEIN_LANES <= n; i += SKEIN_LANES) {
#pragma omp simd
        for (k = 0; k < SKEIN_LANES; k++)
            p[k] += a[i + (size_t)k] * b[i + (size_t)k];
    }
    for (k = 0; i + (size_t)k < n; k++)
        p[k] += a[i + (size_t)k] * b[i + (size_t)k];
    return skein_lanes_total(p);
}

double skein_gmres_norm(size_t n, const double *a)
{
    return sqrt(skein_gmres_dot(n, a, a));
}

static skein_status apply_prec(skein_gmres_op prec, void *ctx, size_t n, const double *v,
                               double *out)
{
    if (!prec) {
        memcpy(out, v, n * sizeof *out);
        return SKEIN_OK;
    }
    return prec(ctx, v, out);
}

skein_status skein_gmres_solve(size_t n, skein_gmres_op op, void *op_ctx, skein_gmres_op prec,
                               void *prec_ctx, const double *b, double *x, double rtol,
                               int max_iter, double *work, size_t work_len,
                               skein_gmres_info *info)
{
    return skein_gmres_solve_flags(n, op, op_ctx, prec, prec_ctx, b, x, rtol, max_iter, work,
                                   work_len, 0, info);
}

skein_status skein_gmres_solve_flags(size_t n, skein_gmres_op op, void *op_ctx, skein_gmres_op prec,
                                     void *prec_ctx, const double *b, double *x, double rtol,
                                     int max_iter, double *work, size_t work_len, unsigned flags,
                                     skein_gmres_info *info)
{
    double *V, *w, *z, *H, *cs, *sn, *g, *y;
    double bnorm, beta = 0.0, stop = 0.0;
    skein_gmres_info loc = {0, 0, 0.0};
    skein_status st = SKEIN_OK;
    size_t i;
    int j, k;

    if (!op || !b || !x || !work || n == 0 || !(rtol > 0.0) || max_iter < 1)
        return SKEIN_ERR_ARG;
    if (work_len < SKEIN_GMRES_WORK_DOUBLES(n))
        return SKEIN_ERR_LIMIT;
    V = work;
    w = V + (size_t)(M_RST + 1) * n;
    z = w + n;
    H = z + n;                       /* (M_RST + 1) x M_RST, column j at H + j (M_RST + 1) */
    cs = H + (size_t)(M_RST + 1) * M_RST;
    sn = cs + M_RST;
    g = sn + M_RST;
    y = g + M_RST + 1;

    bnorm = skein_gmres_norm(n, b);
    if (!isfinite(bnorm))
        return SKEIN_ERR_NAN;
    if (bnorm == 0.0) {
        memset(x, 0, n * sizeof *x);
        if (info)
            *info = loc;
        return SKEIN_OK;
    }
    for (;;) {
        /* true residual r = b - A x into V_0 */
        st = op(op_ctx, x, w);
        if (st != SKEIN_OK)
            break;
        for (i = 0; i < n; i++)
            V[i] = b[i] - w[i];
        beta = skein_gmres_norm(n, V);
        if (!isfinite(beta)) {
            st = SKEIN_ERR_NAN;
            break;
        }
        loc.residual = beta / bnorm;
        if (loc.restarts == 0) { /* the first residual, that of the guess, sets the threshold */
            stop = rtol * bnorm;
            if (flags & SKEIN_GMRES_CORRECTION)
                stop = fmax(SKEIN_GMRES_CORRECTION_REDUCTION * beta, SKEIN_GMRES_CORRECTION_FLOOR * stop);
        }
        if (beta == 0.0 || (beta <= stop && !((flags & SKEIN_GMRES_CORRECTION) && loc.iterations == 0)))
            break;
        if (loc.iterations >= max_iter) {
            st = SKEIN_ERR_NO_CONVERGENCE;
            break;
        }
        for (i = 0; i < n; i++)
            V[i] /= beta;
        memset(g, 0, (M_RST + 1) * sizeof *g);
        g[0] = beta;
        for (k = 0; k < M_RST;) {
            double *h = H + (size_t)k * (M_RST + 1), *vk1 = V + (size_t)(k + 1) * n, hn, t;
            int done;
            st = apply_prec(prec, prec_ctx, n, V + (size_t)k * n, z);
            if (st == SKEIN_OK)
                st = op(op_ctx, z, vk1);
            if (st != SKEIN_OK)
                break;
            for (j = 0; j <= k; j++) {
                const double *vj = V + (size_t)j * n;
                h[j] = skein_gmres_dot(n, vk1, vj);
                for (i = 0; i < n; i++)
                    vk1[i] -= h[j] * vj[i];
            }
            hn = skein_gmres_norm(n, vk1);
            if (!isfinite(hn)) {
                st = SKEIN_ERR_NAN;
                break;
            }
            h[k + 1] = hn;
            if (hn > 0.0)
                for (i = 0; i < n; i++)
                    vk1[i] /= hn;
            for (j = 0; j < k; j++) {
                t = cs[j] * h[j] + sn[j] * h[j + 1];
                h[j + 1] = -sn[j] * h[j] + cs[j] * h[j + 1];
                h[j] = t;
            }
            t = skein_hypot(h[k], h[k + 1]);
            if (t == 0.0) {
                cs[k] = 1.0;
                sn[k] = 0.0;
            } else {
                cs[k] = h[k] / t;
                sn[k] = h[k + 1] / t;
            }
            h[k] = t;
            h[k + 1] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] = cs[k] * g[k];
            k++;
            loc.iterations++;
            done = fabs(g[k]) <= stop || loc.iterations >= max_iter || hn == 0.0;
            if (done)
                break;
        }
        if (st != SKEIN_OK)
            break;
        /* back substitution H(0:k,0:k) y = g, then x += M^-1 (V y) */
        for (j = k - 1; j >= 0; j--) {
            double s = g[j];
            int l;
            for (l = j + 1; l < k; l++)
                s -= H[(size_t)l * (M_RST + 1) + j] * y[l];
            y[j] = H[(size_t)j * (M_RST + 1) + j] != 0.0 ? s / H[(size_t)j * (M_RST + 1) + j]
                                                         : 0.0;
        }
        memset(w, 0, n * sizeof *w);
        for (j = 0; j < k; j++) {
            const double *vj = V + (size_t)j * n;
            for (i = 0; i < n; i++)
                w[i] += y[j] * vj[i];
        }
        st = apply_prec(prec, prec_ctx, n, w, z);
        if (st != SKEIN_OK)
            break;
        for (i = 0; i < n; i++)
            x[i] += z[i];
        loc.restarts++;
        if ((flags & SKEIN_GMRES_TRUST_ESTIMATE) && fabs(g[k]) <= stop) {
            /* the Givens estimate equals the true residual in exact arithmetic: skip the
               operator application that would only confirm it */
            loc.residual = fabs(g[k]) / bnorm;
            break;
        }
    }
    if (info)
        *info = loc;
    return st;
}
