/* Chebyshev-interpolation FMM for the Stokeslet sum with a skeletonised multipole-to-local
 * step (skein_fmm.h). Why this method and not the treecode (tree.c): the treecode's far field
 * costs proxies^2 kernel pairs per cluster pair (1000^2 at 1e-7), so at 64k points most of the
 * work stayed direct; here a far box pair costs k^2 pairs with k the skeleton size (240 at 1e-7),
 * and the uniform octree makes one skeleton serve every box. docs/performance.md has the
 * measurements. */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "skein_fmm.h"
#include "skein_stokes.h"
#include "skein_config.h"
#include "skein_port.h"
#include "../base/elem.h"
#include "../base/lanes.h"

#define SK_PI 3.14159265358979323846
#define SAMPLE_EDGE SKEIN_FMM_SAMPLE_EDGE /* sample Stokeslets per face edge */
#define SAMPLE_DIST 1.5    /* |y|_inf of that surface in box widths: the nearest face of any
                            * box of the interaction list (offsets 2..3 box widths) */
#define NSAMPLE (6 * SAMPLE_EDGE * SAMPLE_EDGE)
#if NSAMPLE != SKEIN_FMM_SAMPLES
#error "fmm.c: SAMPLE_EDGE and SKEIN_FMM_SAMPLES disagree"
#endif
#define GATHER_BOXES SKEIN_FMM_GATHER_BOXES
#define LMAX SKEIN_FMM_MAX_LEVEL
#define ALIGN 64

/* ---- memory carving ---------------------------------------------------------------------- */

typedef struct arena {
    unsigned char *p;
    size_t used, size;
} arena;

static size_t round_up(size_t b)
{
    return (b + ALIGN - 1) / ALIGN * ALIGN;
}

static void *take(arena *a, size_t bytes)
{
    void *q;
    bytes = round_up(bytes);
    if (a->used + bytes > a->size)
        return NULL;
    q = a->p + a->used;
    a->used += bytes;
    return q;
}

/* ---- parameters ---------------------------------------------------------------------------- */

static int params_ok(const skein_fmm_params *p)
{
    return p && p->order >= 3 && p->order <= SKEIN_FMM_MAX_ORDER && p->id_tol > 0.0 &&
           p->id_tol < 1.0 && p->leaf >= 1;
}

skein_status skein_fmm_params_from_tol(double tol, skein_fmm_params *p)
{
    if (!p || !(tol >= SKEIN_FMM_MIN_TOL && tol < 1.0))
        return SKEIN_ERR_ARG;
    /* Measured on 64000 rod nodes in a ball and in a shell (docs/performance.md, FMM
     * calibration; the ball is the harder): the order sets the interpolation error, the
     * skeleton is cut at 3 tol. */
    p->order = tol >= 1e-3 ? 5 : tol >= 1e-4 ? 6 : tol >= 1e-5 ? 7 : tol >= 1e-6 ? 8
             : tol >= 1e-7 ? 10 : 12;
    p->id_tol = 3.0 * tol;
    p->leaf = SKEIN_FMM_LEAF;
    return SKEIN_OK;
}

/* ---- the unit box's operators ---------------------------------------------------------------- */

size_t skein_fmm_ops_bytes(const skein_fmm_params *p)
{
    size_t n3;
    if (!params_ok(p))
        return 0;
    n3 = (size_t)p->order * (size_t)p->order * (size_t)p->order;
    return round_up(n3 * sizeof(int)) + round_up(3 * n3 * sizeof(double)) +
           round_up(3 * n3 * 3 * (size_t)SKEIN_FMM_MAX_SKELETON * sizeof(double)) + 4 * ALIGN;
}

size_t skein_fmm_ops_scratch_bytes(const skein_fmm_params *p)
{
    size_t n3, rows, cols, kmax;
    if (!params_ok(p))
        return 0;
    n3 = (size_t)p->order * (size_t)p->order * (size_t)p->order;
    rows = 3 * n3;
    cols = 3 * (size_t)NSAMPLE;
    kmax = 3 * (size_t)SKEIN_FMM_MAX_SKELETON;
    /* residual rows, orthonormal basis rows, the skeleton rows' coefficients (transposed),
     * node norms and flags, node and sample coordinates */
    return round_up(rows * cols * sizeof(double)) + round_up(kmax * cols * sizeof(double)) +
           round_up(kmax * kmax * sizeof(double)) + round_up(n3 * sizeof(double)) +
           round_up(n3 * sizeof(int)) + round_up(3 * n3 * sizeof(double)) +
           round_up(3 * NSAMPLE * sizeof(double)) +
           round_up((size_t)SKEIN_MAX_THREADS * cols * sizeof(double)) + 8 * ALIGN;
}

/* Lagrange basis of the n first-kind Chebyshev points at x (barycentric form with the
 * weights bw; exact at a node). */
static void lagrange(int n, const double *node, const double *bw, double x, double *l)
{
    double s = 0.0;
    int a;
    for (a = 0; a < n; a++) {
        if (x == node[a]) {
            memset(l, 0, (size_t)n * sizeof *l);
            l[a] = 1.0;
            return;
        }
    }
    for (a = 0; a < n; a++) {
        l[a] = bw[a] / (x - node[a]);
        s += l[a];
    }
    for (a = 0; a < n; a++)
        l[a] /= s;
}

/* Stokeslet G(r) without 1/(8 pi mu), component (c, e). */
static double oseen(const double *r, int c, int e)
{
    const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    const double inv = 1.0 / sqrt(r2);
    return ((c == e) ? inv : 0.0) + r[c] * r[e] * inv * inv * inv;
}

typedef struct build_ctx {
    int n3, cols, k0, K;   /* nodes, residual columns, first new basis row, basis rows */
    double *res, *q, *norm;
    const double *xn, *ys; /* node (3 n3) and sample (3 NSAMPLE) coordinates */
    const double *tt;      /* skeleton rows' coefficients, transposed (K x K) */
    const int *chosen;
    double *p;             /* P, rows x K */
    double *rowbuf;        /* per worker: one sample row (cols) */
} build_ctx;

/* In SKEIN_LANES partial sums (core/base/lanes.h): vectorised, one fixed order. */
static double dot(const double *a, const double *b, int n)
{
    double p[SKEIN_LANES] = {0};
    int i = 0, l;
    for (; i + SKEIN_LANES <= n; i += SKEIN_LANES)
        for (l = 0; l < SKEIN_LANES; l++)
            p[l] = fma(a[i + l], b[i + l], p[l]);
    for (l = 0; i + l < n; l++)
        p[l] = fma(a[i + l], b[i + l], p[l]);
    return skein_lanes_total(p);
}

/* Four dot products of a with b0..b3, each exactly as dot() computes it (same partials, same
 * order), a read once: the spread's inner loop. */
static void dot4(const double *a, const double *b0, const double *b1, const double *b2,
                 const double *b3, int n, double *r)
{
    double p0[SKEIN_LANES] = {0}, p1[SKEIN_LANES] = {0}, p2[SKEIN_LANES] = {0},
           p3[SKEIN_LANES] = {0};
    int i = 0, l;
    for (; i + SKEIN_LANES <= n; i += SKEIN_LANES)
        for (l = 0; l < SKEIN_LANES; l++) {
            const double x = a[i + l];
            p0[l] = fma(x, b0[i + l], p0[l]);
            p1[l] = fma(x, b1[i + l], p1[l]);
            p2[l] = fma(x, b2[i + l], p2[l]);
            p3[l] = fma(x, b3[i + l], p3[l]);
        }
    for (l = 0; i + l < n; l++) {
        const double x = a[i + l];
        p0[l] = fma(x, b0[i + l], p0[l]);
        p1[l] = fma(x, b1[i + l], p1[l]);
        p2[l] = fma(x, b2[i + l], p2[l]);
        p3[l] = fma(x, b3[i + l], p3[l]);
    }
    r[0] = skein_lanes_total(p0);
    r[1] = skein_lanes_total(p1);
    r[2] = skein_lanes_total(p2);
    r[3] = skein_lanes_total(p3);
}

static void axpy(double t, const double *x, double *y, int n)
{
    int i;
    for (i = 0; i < n; i++)
        y[i] = fma(-t, x[i], y[i]);
}

/* Row d (component c of node m) of the sample matrix: that component of the field at node m
 * of every sample Stokeslet, three unit forces each. */
static void sample_row(const build_ctx *c, size_t d, double *row)
{
    const size_t m = d % (size_t)c->n3;
    const int comp = (int)(d / (size_t)c->n3);
    int s, f;
    for (s = 0; s < NSAMPLE; s++) {
        double r[3];
        r[0] = c->xn[3 * m] - c->ys[3 * s];
        r[1] = c->xn[3 * m + 1] - c->ys[3 * s + 1];
        r[2] = c->xn[3 * m + 2] - c->ys[3 * s + 2];
        for (f = 0; f < 3; f++)
            row[3 * s + f] = oseen(r, comp, f);
    }
}

static void fill_range(void *vc, size_t b, size_t e, int worker)
{
    const build_ctx *c = (const build_ctx *)vc;
    size_t m;
    int comp;
    (void)worker;
    for (m = b; m < e; m++)
        for (comp = 0; comp < 3; comp++) {
            const size_t d = (size_t)comp * (size_t)c->n3 + m;
            sample_row(c, d, c->res + d * (size_t)c->cols);
        }
}

/* Remove the three new basis rows from the rows of the nodes not yet chosen (modified
 * Gram-Schmidt) and refresh the nodes' residual norms. */
static void eliminate_range(void *vc, size_t b, size_t e, int worker)
{
    const build_ctx *c = (const build_ctx *)vc;
    size_t m;
    (void)worker;
    for (m = b; m < e; m++) {
        double s = 0.0;
        int comp, j;
        if (c->chosen[m])
            continue;
        for (comp = 0; comp < 3; comp++) {
            double *r = c->res + ((size_t)comp * (size_t)c->n3 + m) * (size_t)c->cols;
            for (j = 0; j < 3; j++) {
                const double *qj = c->q + (size_t)(c->k0 + j) * (size_t)c->cols;
                axpy(dot(r, qj, c->cols), qj, r, c->cols);
            }
            s += dot(r, r, c->cols);
        }
        c->norm[m] = s;
    }
}

/* Rows of P = C T^-1, C = A Q^T (the rows of the sample matrix over the basis), T the
 * skeleton rows' C (lower triangular in pivot order). The sample row is recomputed into the
 * worker's row buffer. */
static void interp_range(void *vc, size_t b, size_t e, int worker)
{
    const build_ctx *c = (const build_ctx *)vc;
    double *row = c->rowbuf + (size_t)worker * (size_t)c->cols;
    size_t d;
    int kk, i;
    for (d = b; d < e; d++) {
        double *x = c->p + d * (size_t)c->K;
        sample_row(c, d, row);
        for (kk = 0; kk < c->K; kk++)
            x[kk] = dot(row, c->q + (size_t)kk * (size_t)c->cols, c->cols);
        for (kk = c->K - 1; kk >= 0; kk--) {
            const double *tc = c->tt + (size_t)kk * (size_t)c->K;
            double s = x[kk];
            for (i = kk + 1; i < c->K; i++)
                s = fma(-x[i], tc[i], s);
            x[kk] = s / tc[kk];
        }
    }
}

skein_status skein_fmm_ops_build(const skein_fmm_params *p, void *mem, size_t bytes,
                                 void *scratch, size_t scratch_bytes, skein_fmm_ops *ops)
{
    arena am, as;
    int n, n3, rows, cols, a, b, h, k, kk, K, kmax;
    double *res, *q, *norm, *xn, *ys, *tt, ref, stop;
    int *chosen;
    build_ctx bc;
    skein_status st;
    memset(&bc, 0, sizeof bc);
    if (!params_ok(p) || !mem || !scratch || !ops)
        return SKEIN_ERR_ARG;
    if (bytes < skein_fmm_ops_bytes(p) || scratch_bytes < skein_fmm_ops_scratch_bytes(p))
        return SKEIN_ERR_LIMIT;
    memset(ops, 0, sizeof *ops);
    ops->par = *p;
    n = p->order;
    n3 = n * n * n;
    rows = 3 * n3;
    cols = 3 * NSAMPLE;
    kmax = n3 < SKEIN_FMM_MAX_SKELETON ? n3 : SKEIN_FMM_MAX_SKELETON;
    ops->n = n;
    ops->n3 = n3;
    for (a = 0; a < n; a++) {
        ops->node[a] = skein_cos(SK_PI * (2 * a + 1) / (2.0 * n));
        ops->bw[a] = ((a & 1) ? -1.0 : 1.0) * skein_sin(SK_PI * (2 * a + 1) / (2.0 * n));
    }
    for (h = 0; h < 2; h++)
        for (b = 0; b < n; b++) {
            double l[SKEIN_FMM_MAX_ORDER];
            lagrange(n, ops->node, ops->bw, 0.5 * (ops->node[b] + (h ? 1.0 : -1.0)), l);
            for (a = 0; a < n; a++)
                ops->m2m[h][a][b] = l[a];
        }
    am.p = (unsigned char *)mem;
    am.size = bytes;
    am.used = (size_t)((ALIGN - (uintptr_t)am.p % ALIGN) % ALIGN);
    as.p = (unsigned char *)scratch;
    as.size = scratch_bytes;
    as.used = (size_t)((ALIGN - (uintptr_t)as.p % ALIGN) % ALIGN);
    ops->skel = (int *)take(&am, (size_t)n3 * sizeof(int));
    ops->skx = (double *)take(&am, 3 * (size_t)n3 * sizeof(double));
    ops->p = (double *)take(&am, 9 * (size_t)n3 * (size_t)SKEIN_FMM_MAX_SKELETON * sizeof(double));
    res = (double *)take(&as, (size_t)rows * (size_t)cols * sizeof(double));
    q = (double *)take(&as, 3 * (size_t)SKEIN_FMM_MAX_SKELETON * (size_t)cols * sizeof(double));
    tt = (double *)take(&as, 9 * (size_t)SKEIN_FMM_MAX_SKELETON *
                                 (size_t)SKEIN_FMM_MAX_SKELETON * sizeof(double));
    norm = (double *)take(&as, (size_t)n3 * sizeof(double));
    chosen = (int *)take(&as, (size_t)n3 * sizeof(int));
    xn = (double *)take(&as, 3 * (size_t)n3 * sizeof(double));
    ys = (double *)take(&as, 3 * (size_t)NSAMPLE * sizeof(double));
    bc.rowbuf = (double *)take(&as, (size_t)SKEIN_MAX_THREADS * (size_t)cols * sizeof(double));
    if (!ops->skel || !ops->skx || !ops->p || !res || !q || !tt || !norm || !chosen || !xn ||
        !ys || !bc.rowbuf)
        return SKEIN_ERR_LIMIT;

    /* Samples on the cube |y|_inf = SAMPLE_DIST (box widths; the unit box is [-1/2, 1/2]^3):
     * any Stokes flow inside it from sources outside is a single layer on it, so the fields
     * of these samples span the far fields of every interaction-list box. */
    {
        int f, i, j, s = 0;
        for (f = 0; f < 6; f++)
            for (i = 0; i < SAMPLE_EDGE; i++)
                for (j = 0; j < SAMPLE_EDGE; j++, s++) {
                    const int ax = f / 2;
                    ys[3 * s + ax] = (f & 1) ? SAMPLE_DIST : -SAMPLE_DIST;
                    ys[3 * s + (ax + 1) % 3] = SAMPLE_DIST * (2.0 * (i + 0.5) / SAMPLE_EDGE - 1.0);
                    ys[3 * s + (ax + 2) % 3] = SAMPLE_DIST * (2.0 * (j + 0.5) / SAMPLE_EDGE - 1.0);
                }
    }
    for (a = 0; a < n3; a++) {
        xn[3 * a] = 0.5 * ops->node[a / (n * n)];
        xn[3 * a + 1] = 0.5 * ops->node[(a / n) % n];
        xn[3 * a + 2] = 0.5 * ops->node[a % n];
    }
    bc.n3 = n3;
    bc.cols = cols;
    bc.res = res;
    bc.q = q;
    bc.norm = norm;
    bc.chosen = chosen;
    bc.xn = xn;
    bc.ys = ys;
    st = skein_port_parallel_for((size_t)n3, fill_range, &bc);
    if (st != SKEIN_OK)
        return st;
    memset(chosen, 0, (size_t)n3 * sizeof(int));
    ref = 0.0;
    for (a = 0; a < n3; a++) {
        int comp;
        norm[a] = 0.0;
        for (comp = 0; comp < 3; comp++) {
            const double *r = res + ((size_t)comp * (size_t)n3 + (size_t)a) * (size_t)cols;
            norm[a] += dot(r, r, cols);
        }
        if (norm[a] > ref)
            ref = norm[a];
    }
    stop = p->id_tol * p->id_tol * ref;

    /* Greedy node-pivoted Gram-Schmidt on the rows (a row interpolative decomposition): the
     * node with the largest residual joins the skeleton with its three rows, until every
     * node's residual is below id_tol times the largest row norm. */
    K = 0;
    for (k = 0;; k++) {
        int best = -1, comp, j;
        double bn = stop;
        for (a = 0; a < n3; a++)
            if (!chosen[a] && norm[a] > bn) {
                bn = norm[a];
                best = a;
            }
        if (best < 0)
            break;
        if (k == kmax)
            return SKEIN_ERR_LIMIT;
        chosen[best] = 1;
        ops->skel[k] = best;
        for (comp = 0; comp < 3; comp++) {
            double *r = res + ((size_t)comp * (size_t)n3 + (size_t)best) * (size_t)cols, nr;
            double *qn = q + (size_t)K * (size_t)cols;
            /* once more against the whole basis, this node's earlier rows included (the
             * eliminations already made it orthogonal to the older rows: this pass
             * re-orthogonalises, which keeps the basis orthonormal to rounding) */
            for (j = 0; j < K; j++) {
                const double *qj = q + (size_t)j * (size_t)cols;
                axpy(dot(r, qj, cols), qj, r, cols);
            }
            nr = sqrt(dot(r, r, cols));
            if (!(nr > 0.0))
                return SKEIN_ERR_SINGULAR;
            for (j = 0; j < cols; j++)
                qn[j] = r[j] / nr;
            K++;
        }
        bc.k0 = K - 3;
        st = skein_port_parallel_for((size_t)n3, eliminate_range, &bc);
        if (st != SKEIN_OK)
            return st;
    }
    ops->k = k;
    bc.K = K;
    /* T: the skeleton rows over the basis, transposed (tt[j][i] = A_i . q_j), from the
     * recomputed rows (the residual storage's first rows serve as the row buffer) */
    for (kk = 0; kk < K; kk++) {
        const size_t d = (size_t)(kk % 3) * (size_t)n3 + (size_t)ops->skel[kk / 3];
        sample_row(&bc, d, res);
        for (a = 0; a < K; a++)
            tt[(size_t)a * (size_t)K + (size_t)kk] =
                a <= kk ? dot(res, q + (size_t)a * (size_t)cols, cols) : 0.0;
    }
    bc.tt = tt;
    bc.p = ops->p;
    st = skein_port_parallel_for((size_t)rows, interp_range, &bc);
    if (st != SKEIN_OK)
        return st;
    /* P's skeleton rows are exact unit rows */
    for (kk = 0; kk < K; kk++) {
        const size_t d = (size_t)(kk % 3) * (size_t)n3 + (size_t)ops->skel[kk / 3];
        for (a = 0; a < K; a++)
            ops->p[d * (size_t)K + (size_t)a] = (a == kk) ? 1.0 : 0.0;
    }
    for (kk = 0; kk < k; kk++) {
        const int m = ops->skel[kk];
        ops->skx[3 * kk] = 0.5 * ops->node[m / (n * n)];
        ops->skx[3 * kk + 1] = 0.5 * ops->node[(m / n) % n];
        ops->skx[3 * kk + 2] = 0.5 * ops->node[m % n];
    }
    return SKEIN_OK;
}

/* ---- the octree ------------------------------------------------------------------------------ */

typedef struct fbox {
    uint32_t code;       /* Morton code at the box's level */
    int ix, iy, iz;      /* integer coordinates at that level */
    size_t s0, s1;       /* sorted sources [s0, s1) */
    size_t t0, t1;       /* sorted targets [t0, t1) */
    size_t parent;       /* index of the parent box (level l - 1), or 0 at level 2 */
    int spread;          /* its skeleton's far field is to be spread to its nodes */
} fbox;

typedef struct fmm_plan {
    const skein_fmm_ops *ops;
    double mu;
    size_t nt, ns;
    int depth;                        /* leaf level, 2 .. LMAX */
    double lo[3], width;              /* the root cube: corner and side */
    fbox *box;                        /* all levels, level l at box[lev[l] .. lev[l+1]) */
    size_t lev[LMAX + 2];
    double *data;                     /* per box: 3 n3 node values (forces, then fields) */
    double *eq;                       /* per box: 3 k equivalent forces at the skeleton */
    double *sx, *sy, *sz, *sf[3];     /* sorted sources */
    double *tx, *ty, *tz, *v[3];      /* sorted targets and their sums */
    size_t *sperm, *tperm;
    double *scratch;                  /* per worker */
    size_t scratch_stride;
    size_t nt1;                       /* targets [0, nt1) are the first set, the rest the second */
    double *ux, *uy, *uz;             /* the first set's sums */
    double *u2x, *u2y, *u2z;          /* the second's */
    skein_status st[SKEIN_MAX_THREADS];
} fmm_plan;

static uint32_t spread3(uint32_t v)
{
    uint32_t r = 0;
    int i;
    for (i = 0; i < LMAX; i++)
        r |= ((v >> i) & 1u) << (3 * i);
    return r;
}

static uint32_t morton(int ix, int iy, int iz)
{
    return (spread3((uint32_t)ix) << 2) | (spread3((uint32_t)iy) << 1) | spread3((uint32_t)iz);
}

static int unspread3(uint32_t c)
{
    int r = 0, i;
    for (i = 0; i < LMAX; i++)
        r |= (int)((c >> (3 * i)) & 1u) << i;
    return r;
}

/* Per box: 3 n3 node values (forces, then fields), 3 k equivalent forces at the skeleton, 3 k
 * far-field values at the skeleton (interleaved x, y, z per node). */
static size_t per_box_doubles(const skein_fmm_ops *ops)
{
    return 3 * (size_t)ops->n3 + 6 * (size_t)ops->k;
}

/* The tree holds at most this many boxes over all levels (the depth rule below). */
static size_t max_boxes(const skein_fmm_ops *ops, size_t n)
{
    return 2 * (n / (size_t)ops->par.leaf + 1) + 64 + 8;
}

static size_t worker_doubles(const skein_fmm_ops *ops)
{
    /* gathered far sources (6 arrays of GATHER_BOXES k), skeleton targets and sums (6 k),
     * the sums interleaved (3 k), transfer scratch (2 n3; the leaves' transposed node forces
     * or fields, 3 n3, in other passes) */
    return 6 * (size_t)GATHER_BOXES * (size_t)ops->k + 9 * (size_t)ops->k +
           3 * (size_t)ops->n3 + 8;
}

size_t skein_fmm_bytes(const skein_fmm_ops *ops, size_t nt, size_t ns)
{
    size_t n = nt + ns, mx = nt > ns ? nt : ns, b;
    if (!ops || ops->n3 == 0)
        return 0;
    b = round_up(6 * ns * sizeof(double)) + round_up(6 * nt * sizeof(double)) +
        round_up(ns * sizeof(size_t)) + round_up(nt * sizeof(size_t)) +
        round_up(ns * sizeof(uint32_t)) + round_up(nt * sizeof(uint32_t)) +
        round_up(mx * (sizeof(size_t) + sizeof(uint32_t))) + round_up(1024 * sizeof(size_t));
    b += round_up(max_boxes(ops, n) * sizeof(fbox)) +
         round_up(max_boxes(ops, n) * per_box_doubles(ops) * sizeof(double));
    b += round_up((size_t)SKEIN_MAX_THREADS * worker_doubles(ops) * sizeof(double));
    return b + 16 * ALIGN;
}

/* Stable LSD radix sort of perm[0..n) by key (30 bits, three 10-bit digits). */
static void radix_sort(size_t n, uint32_t *key, size_t *perm, uint32_t *tkey, size_t *tperm,
                       size_t *count)
{
    int pass;
    size_t i;
    for (i = 0; i < n; i++)
        perm[i] = i;
    for (pass = 0; pass < 3; pass++) {
        const int sh = 10 * pass;
        size_t sum = 0;
        memset(count, 0, 1024 * sizeof *count);
        for (i = 0; i < n; i++)
            count[(key[i] >> sh) & 1023u]++;
        for (i = 0; i < 1024; i++) {
            const size_t c = count[i];
            count[i] = sum;
            sum += c;
        }
        for (i = 0; i < n; i++) {
            const size_t d = count[(key[i] >> sh) & 1023u]++;
            tkey[d] = key[i];
            tperm[d] = perm[i];
        }
        memcpy(key, tkey, n * sizeof *key);
        memcpy(perm, tperm, n * sizeof *perm);
    }
}

static uint32_t point_code(const fmm_plan *P, double x, double y, double z)
{
    const double s = (double)(1 << LMAX) / P->width;
    int q[3], i;
    const double c[3] = {x, y, z};
    for (i = 0; i < 3; i++) {
        double f = floor((c[i] - P->lo[i]) * s);
        q[i] = !(f >= 0.0) ? 0 : f > (double)((1 << LMAX) - 1) ? (1 << LMAX) - 1 : (int)f;
    }
    return morton(q[0], q[1], q[2]);
}

/* Distinct prefixes at level l among the two sorted code lists. */
static size_t count_boxes(const uint32_t *a, size_t na, const uint32_t *b, size_t nb, int l)
{
    const int sh = 3 * (LMAX - l);
    size_t i = 0, j = 0, n = 0;
    uint32_t last = 0xffffffffu;
    while (i < na || j < nb) {
        uint32_t c;
        if (j >= nb || (i < na && (a[i] >> sh) <= (b[j] >> sh)))
            c = a[i++] >> sh;
        else
            c = b[j++] >> sh;
        if (c != last) {
            n++;
            last = c;
        }
    }
    return n;
}

/* The leaf level's boxes from the sorted codes. */
static size_t make_leaves(fmm_plan *P, const uint32_t *a, const uint32_t *b, fbox *out)
{
    const int sh = 3 * (LMAX - P->depth);
    size_t i = 0, j = 0, n = 0;
    while (i < P->ns || j < P->nt) {
        uint32_t c;
        fbox *x = out + n++;
        if (j >= P->nt || (i < P->ns && (a[i] >> sh) <= (b[j] >> sh)))
            c = a[i] >> sh;
        else
            c = b[j] >> sh;
        x->code = c;
        x->s0 = i;
        while (i < P->ns && (a[i] >> sh) == c)
            i++;
        x->s1 = i;
        x->t0 = j;
        while (j < P->nt && (b[j] >> sh) == c)
            j++;
        x->t1 = j;
    }
    return n;
}

static void set_coords(fbox *x)
{
    x->ix = unspread3(x->code >> 2);
    x->iy = unspread3(x->code >> 1);
    x->iz = unspread3(x->code);
}

/* First box at level l whose code is >= code. */
static size_t lower_box(const fmm_plan *P, int l, uint32_t code)
{
    size_t lo = P->lev[l], hi = P->lev[l + 1];
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (P->box[mid].code < code)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Index of the box with this code at level l, or (size_t)-1. */
static size_t find_box(const fmm_plan *P, int l, uint32_t code)
{
    const size_t i = lower_box(P, l, code);
    return (i < P->lev[l + 1] && P->box[i].code == code) ? i : (size_t)-1;
}

/* The level-l box at integer coordinates (cx, cy, cz) if it exists and holds sources (its
 * index in *index), else NULL. */
static const fbox *source_box(const fmm_plan *P, int l, int cx, int cy, int cz, size_t *index)
{
    const int nmax = 1 << l;
    size_t sb;
    if (cx < 0 || cy < 0 || cz < 0 || cx >= nmax || cy >= nmax || cz >= nmax)
        return NULL;
    sb = find_box(P, l, morton(cx, cy, cz));
    if (sb == (size_t)-1 || P->box[sb].s0 == P->box[sb].s1)
        return NULL;
    *index = sb;
    return P->box + sb;
}

static void box_centre(const fmm_plan *P, int l, const fbox *x, double *c, double *w)
{
    *w = P->width / (double)(1 << l);
    c[0] = P->lo[0] + (x->ix + 0.5) * *w;
    c[1] = P->lo[1] + (x->iy + 0.5) * *w;
    c[2] = P->lo[2] + (x->iz + 0.5) * *w;
}

/* ---- passes ---------------------------------------------------------------------------------- */

static double *worker_scratch(const fmm_plan *P, int worker)
{
    return P->scratch + (size_t)worker * P->scratch_stride;
}

/* The three 1-D Lagrange weight sets of point (x, y, z) in the box of centre c and width w. */
static void box_weights(const skein_fmm_ops *o, const double *c, double w, double x, double y,
                        double z, double *lx, double *ly, double *lz)
{
    lagrange(o->n, o->node, o->bw, 2.0 * (x - c[0]) / w, lx);
    lagrange(o->n, o->node, o->bw, 2.0 * (y - c[1]) / w, ly);
    lagrange(o->n, o->node, o->bw, 2.0 * (z - c[2]) / w, lz);
}

/* t = a^T for a rows x cols (row-major). A box's node values, index (comp n^2 + a1 n + a2) n
 * + a3, are a (3 n^2) x n matrix; its transpose puts the third axis outermost. */
static void transpose(const double *a, size_t rows, size_t cols, double *t)
{
    size_t r, c;
    for (r = 0; r < rows; r++)
        for (c = 0; c < cols; c++)
            t[c * rows + r] = a[r * cols + c];
}

/* Leaf sources -> node forces (tensor Lagrange weights). The sums run transposed, third axis
 * outermost (wt[a3][comp][a1 a2], in worker scratch), so each source's update is n long runs
 * of 3 n^2 contiguous fmas instead of 3 n^2 runs of n: the same operations in the same order
 * per node force (the same bits), vectorised. */
static void p2m_range(void *vc, size_t b, size_t e, int worker)
{
    const fmm_plan *P = (const fmm_plan *)vc;
    const skein_fmm_ops *o = P->ops;
    const int n = o->n, n3 = o->n3, nn = n * n;
    double *wt = worker_scratch(P, worker);
    size_t i, j;
    for (i = b; i < e; i++) {
        const size_t bi = P->lev[P->depth] + i;
        const fbox *x = P->box + bi;
        double *w = P->data + bi * per_box_doubles(o), c[3], wd;
        int a1, a2, a3, comp;
        memset(wt, 0, 3 * (size_t)n3 * sizeof *wt);
        box_centre(P, P->depth, x, c, &wd);
        for (j = x->s0; j < x->s1; j++) {
            double lx[SKEIN_FMM_MAX_ORDER], ly[SKEIN_FMM_MAX_ORDER], lz[SKEIN_FMM_MAX_ORDER];
            double a[3 * SKEIN_FMM_MAX_ORDER * SKEIN_FMM_MAX_ORDER];
            int r;
            box_weights(o, c, wd, P->sx[j], P->sy[j], P->sz[j], lx, ly, lz);
            for (comp = 0; comp < 3; comp++) {
                const double f = P->sf[comp][j];
                for (a1 = 0; a1 < n; a1++)
                    for (a2 = 0; a2 < n; a2++)
                        a[comp * nn + a1 * n + a2] = lx[a1] * ly[a2] * f;
            }
            for (a3 = 0; a3 < n; a3++) {
                const double z = lz[a3];
                double *row = wt + (size_t)a3 * 3 * (size_t)nn;
                for (r = 0; r < 3 * nn; r++)
                    row[r] = fma(a[r], z, row[r]);
            }
        }
        transpose(wt, (size_t)n, 3 * (size_t)nn, w);
    }
}

/* out[a1 a2 a3] (+)= sum_b t1[a1][b1] t2[a2][b2] t3[a3][b3] in[b1 b2 b3] over one component;
 * transposed (L2L) when tr: t[b][a]. tmp: 2 n3. */
static void transfer(int n, const double (*m)[SKEIN_FMM_MAX_ORDER][SKEIN_FMM_MAX_ORDER],
                     const int *h, int tr, const double *in, double *out, double *tmp)
{
    double *t1 = tmp, *t2 = tmp + n * n * n;
    int a, b, c, d;
#define M(dim, i, j) (tr ? m[h[dim]][j][i] : m[h[dim]][i][j])
    /* along the third axis */
    for (a = 0; a < n * n; a++)
        for (c = 0; c < n; c++) {
            double s = 0.0;
            for (d = 0; d < n; d++)
                s = fma(M(2, c, d), in[a * n + d], s);
            t1[a * n + c] = s;
        }
    /* along the second */
    for (a = 0; a < n; a++)
        for (b = 0; b < n; b++)
            for (c = 0; c < n; c++) {
                double s = 0.0;
                for (d = 0; d < n; d++)
                    s = fma(M(1, b, d), t1[(a * n + d) * n + c], s);
                t2[(a * n + b) * n + c] = s;
            }
    /* along the first, into out */
    for (a = 0; a < n; a++)
        for (b = 0; b < n * n; b++) {
            double s = 0.0;
            for (d = 0; d < n; d++)
                s = fma(M(0, a, d), t2[d * n * n + b], s);
            out[a * n * n + b] += s;
        }
#undef M
}

typedef struct level_ctx {
    fmm_plan *P;
    int l;
} level_ctx;

/* Children's node forces -> the parent's (level l boxes). */
static void m2m_range(void *vc, size_t b, size_t e, int worker)
{
    const level_ctx *lc = (const level_ctx *)vc;
    const fmm_plan *P = lc->P;
    const skein_fmm_ops *o = P->ops;
    const size_t stride = per_box_doubles(o), n3 = (size_t)o->n3;
    double *tmp = worker_scratch(P, worker);
    size_t i;
    for (i = b; i < e; i++) {
        const size_t bi = P->lev[lc->l] + i;
        double *w = P->data + bi * stride;
        const uint32_t code = P->box[bi].code;
        size_t k;
        memset(w, 0, 3 * n3 * sizeof *w);
        for (k = lower_box(P, lc->l + 1, code << 3);
             k < P->lev[lc->l + 2] && (P->box[k].code >> 3) == code; k++) {
            const fbox *ch = P->box + k;
            int h[3], comp;
            if (ch->s0 == ch->s1)
                continue;
            h[0] = ch->ix & 1;
            h[1] = ch->iy & 1;
            h[2] = ch->iz & 1;
            for (comp = 0; comp < 3; comp++)
                transfer(o->n, o->m2m, h, 0, P->data + k * stride + (size_t)comp * n3,
                         w + (size_t)comp * n3, tmp);
        }
    }
}

#define BLOCK 32/* boxes per pass over P: P is read once per block, not once per box */

/* Node forces -> equivalent forces at the skeleton, eq = P^T w, for the boxes with more
 * sources than skeleton nodes (the others act through their own sources). */
static void equiv_range(void *vc, size_t b, size_t e, int worker)
{
    const fmm_plan *P = (const fmm_plan *)vc;
    const skein_fmm_ops *o = P->ops;
    const size_t stride = per_box_doubles(o), K = 3 * (size_t)o->k, rows = 3 * (size_t)o->n3;
    size_t i, d, j;
    (void)worker;
    for (i = b; i < e;) {
        size_t blk[BLOCK], nb = 0, t;
        for (; i < e && nb < BLOCK; i++)
            if (P->box[i].s1 - P->box[i].s0 > (size_t)o->k) {
                memset(P->data + i * stride + rows, 0, K * sizeof(double));
                blk[nb++] = i;
            }
        for (d = 0; d < rows; d++) {
            const double *pr = o->p + d * K;
            for (t = 0; t < nb; t++) {
                const double wd = P->data[blk[t] * stride + d];
                double *q = P->data + blk[t] * stride + rows;
                if (wd == 0.0)
                    continue;
                for (j = 0; j < K; j++)
                    q[j] = fma(pr[j], wd, q[j]);
            }
        }
    }
}

/* The skeleton's far field spread to the nodes, f += P u (level l boxes marked by m2l). */
static void spread_range(void *vc, size_t b, size_t e, int worker)
{
    const level_ctx *lc = (const level_ctx *)vc;
    const fmm_plan *P = lc->P;
    const skein_fmm_ops *o = P->ops;
    const size_t stride = per_box_doubles(o), K = 3 * (size_t)o->k, rows = 3 * (size_t)o->n3;
    size_t i, d;
    (void)worker;
    for (i = P->lev[lc->l] + b; i < P->lev[lc->l] + e;) {
        size_t blk[BLOCK], nb = 0, t;
        for (; i < P->lev[lc->l] + e && nb < BLOCK; i++)
            if (P->box[i].spread)
                blk[nb++] = i;
        for (d = 0; d < rows; d++) {
            const double *pr = o->p + d * K;
            for (t = 0; t + 4 <= nb; t += 4) {
                double *f0 = P->data + blk[t] * stride, *f1 = P->data + blk[t + 1] * stride;
                double *f2 = P->data + blk[t + 2] * stride, *f3 = P->data + blk[t + 3] * stride;
                double r[4];
                dot4(pr, f0 + rows + K, f1 + rows + K, f2 + rows + K, f3 + rows + K, (int)K, r);
                f0[d] += r[0];
                f1[d] += r[1];
                f2[d] += r[2];
                f3[d] += r[3];
            }
            for (; t < nb; t++) {
                double *f = P->data + blk[t] * stride;
                f[d] += dot(pr, f + rows + K, (int)K);
            }
        }
    }
}

/* A worker's gathered far sources; flushed into the kernel when full. */
typedef struct gather {
    double *x, *y, *z, *f[3];
    size_t n, cap;
    /* where the sums go: nt targets at (tx, ty, tz) into (u0, u1, u2) */
    size_t nt;
    const double *tx, *ty, *tz;
    double *u[3];
} gather;

static skein_status flush(gather *g, double mu)
{
    skein_status st = SKEIN_OK;
    if (g->n)
        st = skein_stokeslet_sum(g->nt, g->tx, g->ty, g->tz, g->n, g->x, g->y, g->z, g->f[0],
                                 g->f[1], g->f[2], mu, g->u[0], g->u[1], g->u[2]);
    g->n = 0;
    return st;
}

/* Far field of the interaction list, at the box's skeleton nodes and spread to its nodes (or,
 * for a box with no more targets than skeleton nodes, at its targets), plus the parent's
 * field (level l boxes with targets; levels run top down, so the parent's is complete). */
static void m2l_range(void *vc, size_t b, size_t e, int worker)
{
    const level_ctx *lc = (const level_ctx *)vc;
    fmm_plan *P = lc->P;
    const skein_fmm_ops *o = P->ops;
    const int l = lc->l, k = o->k;
    const size_t stride = per_box_doubles(o), n3 = (size_t)o->n3, K = 3 * (size_t)k;
    const size_t cap = (size_t)GATHER_BOXES * (size_t)k;
    double *ws = worker_scratch(P, worker);
    double *kx = ws + 6 * cap, *ky = kx + k, *kz = ky + k;
    double *u0 = kz + k, *u1 = u0 + k, *u2 = u1 + k, *ui, *tmp = u2 + k;
    const int pmax = 1 << (l - 1);
    gather g;
    size_t i;
    g.x = ws;
    g.y = g.x + cap;
    g.z = g.y + cap;
    g.f[0] = g.z + cap;
    g.f[1] = g.f[0] + cap;
    g.f[2] = g.f[1] + cap;
    g.cap = cap;
    for (i = b; i < e; i++) {
        const size_t bi = P->lev[l] + i;
        const fbox *x = P->box + bi;
        double *f = P->data + bi * stride, c[3], w;
        const int direct = x->t1 - x->t0 <= (size_t)k;
        size_t used = 0;
        int dx, dy, dz, j;
        skein_status st = SKEIN_OK;
        if (x->t0 == x->t1)
            continue;
        box_centre(P, l, x, c, &w);
        /* the parent's field first */
        memset(f, 0, 3 * n3 * sizeof *f);
        if (l > 2) {
            int h[3], comp;
            h[0] = x->ix & 1;
            h[1] = x->iy & 1;
            h[2] = x->iz & 1;
            for (comp = 0; comp < 3; comp++)
                transfer(o->n, o->m2m, h, 1, P->data + x->parent * stride + (size_t)comp * n3,
                         f + (size_t)comp * n3, tmp);
        }
        g.n = 0;
        if (direct) {
            /* fewer targets than skeleton nodes: the targets themselves (this box owns
             * them, and each level adds into them in one fixed order) */
            g.nt = x->t1 - x->t0;
            g.tx = P->tx + x->t0;
            g.ty = P->ty + x->t0;
            g.tz = P->tz + x->t0;
            g.u[0] = P->v[0] + x->t0;
            g.u[1] = P->v[1] + x->t0;
            g.u[2] = P->v[2] + x->t0;
        } else {
            for (j = 0; j < k; j++) {
                kx[j] = c[0] + w * o->skx[3 * j];
                ky[j] = c[1] + w * o->skx[3 * j + 1];
                kz[j] = c[2] + w * o->skx[3 * j + 2];
                u0[j] = u1[j] = u2[j] = 0.0;
            }
            g.nt = (size_t)k;
            g.tx = kx;
            g.ty = ky;
            g.tz = kz;
            g.u[0] = u0;
            g.u[1] = u1;
            g.u[2] = u2;
        }
        for (dz = -1; dz <= 1; dz++)
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++) {
                    const int px = (x->ix >> 1) + dx, py = (x->iy >> 1) + dy,
                              pz = (x->iz >> 1) + dz;
                    int ch;
                    if (px < 0 || py < 0 || pz < 0 || px >= pmax || py >= pmax || pz >= pmax)
                        continue;
                    for (ch = 0; ch < 8; ch++) {
                        const int cx = 2 * px + (ch >> 2), cy = 2 * py + ((ch >> 1) & 1),
                                  cz = 2 * pz + (ch & 1);
                        const int ax = cx - x->ix, ay = cy - x->iy, az = cz - x->iz;
                        size_t sb = 0, t;
                        const fbox *s;
                        double sc[3], sw;
                        const double *q;
                        if (ax >= -1 && ax <= 1 && ay >= -1 && ay <= 1 && az >= -1 && az <= 1)
                            continue;
                        s = source_box(P, l, cx, cy, cz, &sb);
                        if (!s)
                            continue;
                        if (g.n + (size_t)k > g.cap) {
                            const skein_status fs = flush(&g, P->mu);
                            st = st == SKEIN_OK ? fs : st;
                        }
                        used = 1;
                        if (s->s1 - s->s0 <= (size_t)k) {
                            /* fewer sources than skeleton nodes: the sources themselves */
                            for (t = s->s0; t < s->s1; t++, g.n++) {
                                g.x[g.n] = P->sx[t];
                                g.y[g.n] = P->sy[t];
                                g.z[g.n] = P->sz[t];
                                g.f[0][g.n] = P->sf[0][t];
                                g.f[1][g.n] = P->sf[1][t];
                                g.f[2][g.n] = P->sf[2][t];
                            }
                            continue;
                        }
                        box_centre(P, l, s, sc, &sw);
                        q = P->data + sb * stride + 3 * n3;
                        for (j = 0; j < k; j++, g.n++) {
                            g.x[g.n] = sc[0] + sw * o->skx[3 * j];
                            g.y[g.n] = sc[1] + sw * o->skx[3 * j + 1];
                            g.z[g.n] = sc[2] + sw * o->skx[3 * j + 2];
                            g.f[0][g.n] = q[3 * j];
                            g.f[1][g.n] = q[3 * j + 1];
                            g.f[2][g.n] = q[3 * j + 2];
                        }
                    }
                }
        {
            const skein_status fs = flush(&g, P->mu);
            st = st == SKEIN_OK ? fs : st;
        }
        if (st != SKEIN_OK)
            P->st[worker] = st;
        if (direct || !used)
            continue;
        ui = f + 3 * n3 + K;
        for (j = 0; j < k; j++) {
            ui[3 * j] = u0[j];
            ui[3 * j + 1] = u1[j];
            ui[3 * j + 2] = u2[j];
        }
        P->box[bi].spread = 1;
    }
}

/* Leaves: the field at the targets from the nodes, plus the adjacent leaves directly. */
static void leaf_range(void *vc, size_t b, size_t e, int worker)
{
    fmm_plan *P = (fmm_plan *)vc;
    const skein_fmm_ops *o = P->ops;
    const int l = P->depth, n = o->n, nn = n * n;
    const size_t stride = per_box_doubles(o);
    double *ft = worker_scratch(P, worker);
    size_t i, j;
    for (i = b; i < e; i++) {
        const size_t bi = P->lev[l] + i;
        const fbox *x = P->box + bi;
        const double *f = P->data + bi * stride;
        double c[3], w;
        int dx, dy, dz, a1, a2, a3, comp;
        if (x->t0 == x->t1)
            continue;
        box_centre(P, l, x, c, &w);
        /* the node fields transposed, ft[a3][comp][a1 a2], so that the contraction along the
         * third axis runs over 3 n^2 contiguous values (as p2m_range; the same bits) */
        transpose(f, 3 * (size_t)nn, (size_t)n, ft);
        for (j = x->t0; j < x->t1; j++) {
            double lx[SKEIN_FMM_MAX_ORDER], ly[SKEIN_FMM_MAX_ORDER], lz[SKEIN_FMM_MAX_ORDER];
            double r[3 * SKEIN_FMM_MAX_ORDER * SKEIN_FMM_MAX_ORDER];
            int q;
            box_weights(o, c, w, P->tx[j], P->ty[j], P->tz[j], lx, ly, lz);
            for (q = 0; q < 3 * nn; q++)
                r[q] = 0.0;
            for (a3 = 0; a3 < n; a3++) {
                const double z = lz[a3], *row = ft + (size_t)a3 * 3 * (size_t)nn;
                for (q = 0; q < 3 * nn; q++)
                    r[q] = fma(row[q], z, r[q]);
            }
            for (comp = 0; comp < 3; comp++) {
                double s = 0.0;
                for (a1 = 0; a1 < n; a1++)
                    for (a2 = 0; a2 < n; a2++)
                        s = fma(lx[a1] * ly[a2], r[comp * nn + a1 * n + a2], s);
                P->v[comp][j] += s;
            }
        }
        for (dz = -1; dz <= 1; dz++)
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++) {
                    size_t sb;
                    const fbox *s = source_box(P, l, x->ix + dx, x->iy + dy, x->iz + dz, &sb);
                    skein_status st;
                    if (!s)
                        continue;
                    st = skein_stokeslet_sum(x->t1 - x->t0, P->tx + x->t0, P->ty + x->t0,
                                             P->tz + x->t0, s->s1 - s->s0, P->sx + s->s0,
                                             P->sy + s->s0, P->sz + s->s0, P->sf[0] + s->s0,
                                             P->sf[1] + s->s0, P->sf[2] + s->s0, P->mu,
                                             P->v[0] + x->t0, P->v[1] + x->t0, P->v[2] + x->t0);
                    if (st != SKEIN_OK)
                        P->st[worker] = st;
                }
    }
}

static void scatter_range(void *vc, size_t b, size_t e, int worker)
{
    const fmm_plan *P = (const fmm_plan *)vc;
    size_t i;
    (void)worker;
    for (i = b; i < e; i++) {
        const size_t t = P->tperm[i];
        if (t < P->nt1) {
            P->ux[t] += P->v[0][i];
            P->uy[t] += P->v[1][i];
            P->uz[t] += P->v[2][i];
        } else {
            P->u2x[t - P->nt1] += P->v[0][i];
            P->u2y[t - P->nt1] += P->v[1][i];
            P->u2z[t - P->nt1] += P->v[2][i];
        }
    }
}

/* Widen the bounds [mn, mx] by the n points; 0 if a coordinate is not finite. */
static int grow_bounds(size_t n, const double *x, const double *y, const double *z, double *mn,
                       double *mx)
{
    size_t i;
    int d;
    for (i = 0; i < n; i++) {
        const double c[3] = {x[i], y[i], z[i]};
        for (d = 0; d < 3; d++) {
            if (!isfinite(c[d]))
                return 0;
            mn[d] = c[d] < mn[d] ? c[d] : mn[d];
            mx[d] = c[d] > mx[d] ? c[d] : mx[d];
        }
    }
    return 1;
}

/* Each pass is a profile region of its own (`skein run --profile` splits the FMM by them). */
static skein_status run(fmm_plan *P, const char *region, size_t n, skein_port_range_fn fn,
                        void *ctx)
{
    int w;
    skein_status st;
    for (w = 0; w < SKEIN_MAX_THREADS; w++)
        P->st[w] = SKEIN_OK;
    skein_port_trace(region, 1);
    st = skein_port_parallel_for(n, fn, ctx);
    skein_port_trace(region, 0);
    if (st != SKEIN_OK)
        return st;
    for (w = 0; w < SKEIN_MAX_THREADS; w++)
        if (P->st[w] != SKEIN_OK)
            return P->st[w];
    return SKEIN_OK;
}

/* Target j of the two sets taken as one: [0, n1) the first, the rest the second. */
typedef struct tsets {
    size_t n1;
    const double *x[2], *y[2], *z[2];
} tsets;

static void target_at(const tsets *t, size_t j, double *c)
{
    const int s = j >= t->n1;
    const size_t i = s ? j - t->n1 : j;
    c[0] = t->x[s][i];
    c[1] = t->y[s][i];
    c[2] = t->z[s][i];
}

skein_status skein_fmm_stokeslet_sum(const skein_fmm_ops *ops, void *mem, size_t bytes,
                                     size_t nt, const double *tx, const double *ty,
                                     const double *tz, size_t ns, const double *sx,
                                     const double *sy, const double *sz, const double *fx,
                                     const double *fy, const double *fz, double mu, double *ux,
                                     double *uy, double *uz)
{
    return skein_fmm_stokeslet_sum2(ops, mem, bytes, nt, tx, ty, tz, 0, NULL, NULL, NULL, ns, sx,
                                    sy, sz, fx, fy, fz, mu, ux, uy, uz, NULL, NULL, NULL);
}

skein_status skein_fmm_stokeslet_sum2(const skein_fmm_ops *ops, void *mem, size_t bytes,
                                      size_t nt1, const double *tx, const double *ty,
                                      const double *tz, size_t nt2, const double *t2x,
                                      const double *t2y, const double *t2z, size_t ns,
                                      const double *sx, const double *sy, const double *sz,
                                      const double *fx, const double *fy, const double *fz,
                                      double mu, double *ux, double *uy, double *uz, double *u2x,
                                      double *u2y, double *u2z)
{
    fmm_plan plan, *P = &plan;
    arena ar;
    tsets ts;
    uint32_t *skey, *tkey, *tmpk;
    size_t *tmpp, *count, i, mx, cap, stride;
    const size_t nt = nt1 + nt2;
    double mn[3], mxc[3], half;
    int l, d;
    skein_status st;
    if ((nt1 && (!tx || !ty || !tz || !ux || !uy || !uz)) ||
        (nt2 && (!t2x || !t2y || !t2z || !u2x || !u2y || !u2z)) ||
        (ns && (!sx || !sy || !sz || !fx || !fy || !fz)) || !(mu > 0.0))
        return SKEIN_ERR_ARG;
    if (nt == 0 || ns == 0)
        return SKEIN_OK;
    if (!ops || !mem || ops->n3 == 0)
        return SKEIN_ERR_ARG;
    if (bytes < skein_fmm_bytes(ops, nt, ns))
        return SKEIN_ERR_LIMIT;
    ts.n1 = nt1;
    ts.x[0] = tx;
    ts.y[0] = ty;
    ts.z[0] = tz;
    ts.x[1] = t2x;
    ts.y[1] = t2y;
    ts.z[1] = t2z;
    memset(P, 0, sizeof *P);
    P->ops = ops;
    P->mu = mu;
    P->nt = nt;
    P->ns = ns;
    P->nt1 = nt1;
    P->ux = ux;
    P->uy = uy;
    P->uz = uz;
    P->u2x = u2x;
    P->u2y = u2y;
    P->u2z = u2z;
    mx = nt > ns ? nt : ns;
    stride = per_box_doubles(ops);
    cap = max_boxes(ops, nt + ns);
    ar.p = (unsigned char *)mem;
    ar.size = bytes;
    ar.used = (size_t)((ALIGN - (uintptr_t)ar.p % ALIGN) % ALIGN);
    P->sx = (double *)take(&ar, 6 * ns * sizeof(double));
    P->tx = (double *)take(&ar, 6 * nt * sizeof(double));
    P->sperm = (size_t *)take(&ar, ns * sizeof(size_t));
    P->tperm = (size_t *)take(&ar, nt * sizeof(size_t));
    skey = (uint32_t *)take(&ar, ns * sizeof(uint32_t));
    tkey = (uint32_t *)take(&ar, nt * sizeof(uint32_t));
    tmpp = (size_t *)take(&ar, mx * (sizeof(size_t) + sizeof(uint32_t)));
    count = (size_t *)take(&ar, 1024 * sizeof(size_t));
    P->box = (fbox *)take(&ar, cap * sizeof(fbox));
    P->data = (double *)take(&ar, cap * stride * sizeof(double));
    P->scratch_stride = worker_doubles(ops);
    P->scratch = (double *)take(&ar, (size_t)SKEIN_MAX_THREADS * P->scratch_stride *
                                         sizeof(double));
    if (!P->sx || !P->tx || !P->sperm || !P->tperm || !skey || !tkey || !tmpp || !count ||
        !P->box || !P->data || !P->scratch)
        return SKEIN_ERR_LIMIT;
    tmpk = (uint32_t *)(tmpp + mx);
    P->sy = P->sx + ns;
    P->sz = P->sy + ns;
    P->sf[0] = P->sz + ns;
    P->sf[1] = P->sf[0] + ns;
    P->sf[2] = P->sf[1] + ns;
    P->ty = P->tx + nt;
    P->tz = P->ty + nt;
    P->v[0] = P->tz + nt;
    P->v[1] = P->v[0] + nt;
    P->v[2] = P->v[1] + nt;

    /* the root cube: the points' bounding box, made a cube, grown by a relative 1e-9 so that
     * no point sits on its upper faces */
    for (d = 0; d < 3; d++) {
        mn[d] = HUGE_VAL;
        mxc[d] = -HUGE_VAL;
    }
    if (!grow_bounds(ns, sx, sy, sz, mn, mxc) || !grow_bounds(nt1, tx, ty, tz, mn, mxc) ||
        !grow_bounds(nt2, t2x, t2y, t2z, mn, mxc))
        return SKEIN_ERR_ARG;
    half = 0.0;
    for (d = 0; d < 3; d++)
        if (0.5 * (mxc[d] - mn[d]) > half)
            half = 0.5 * (mxc[d] - mn[d]);
    if (!isfinite(half * (1.0 + 1e-9) * (double)(1 << LMAX)))
        return SKEIN_ERR_ARG; /* an extent of ~1e308: the codes would overflow */
    half = half * (1.0 + 1e-9) + 1e-300;
    for (d = 0; d < 3; d++)
        P->lo[d] = 0.5 * (mn[d] + mxc[d]) - half;
    P->width = 2.0 * half;

    /* sort both sets by Morton code */
    for (i = 0; i < ns; i++)
        skey[i] = point_code(P, sx[i], sy[i], sz[i]);
    for (i = 0; i < nt; i++) {
        double c[3];
        target_at(&ts, i, c);
        tkey[i] = point_code(P, c[0], c[1], c[2]);
    }
    radix_sort(ns, skey, P->sperm, tmpk, tmpp, count);
    radix_sort(nt, tkey, P->tperm, tmpk, tmpp, count);
    for (i = 0; i < ns; i++) {
        const size_t j = P->sperm[i];
        P->sx[i] = sx[j];
        P->sy[i] = sy[j];
        P->sz[i] = sz[j];
        P->sf[0][i] = fx[j];
        P->sf[1][i] = fy[j];
        P->sf[2][i] = fz[j];
    }
    for (i = 0; i < nt; i++) {
        double c[3];
        target_at(&ts, P->tperm[i], c);
        P->tx[i] = c[0];
        P->ty[i] = c[1];
        P->tz[i] = c[2];
        P->v[0][i] = P->v[1][i] = P->v[2][i] = 0.0;
    }

    /* depth: the deepest level whose boxes over levels 2..depth fit the budget (a function
     * of the points only) */
    {
        size_t total = 0;
        P->depth = 2;
        for (l = 2; l <= LMAX; l++) {
            total += count_boxes(skey, ns, tkey, nt, l);
            if (total > cap - 8)
                break;
            P->depth = l;
        }
    }
    /* boxes: the leaves from the codes, each coarser level from the one below */
    {
        /* levels are stored coarse to fine: count them first */
        size_t cnt[LMAX + 2], off, nb;
        for (l = 2; l <= P->depth; l++)
            cnt[l] = count_boxes(skey, ns, tkey, nt, l);
        off = 0;
        for (l = 2; l <= P->depth; l++) {
            P->lev[l] = off;
            off += cnt[l];
        }
        P->lev[P->depth + 1] = off;
        nb = make_leaves(P, skey, tkey, P->box + P->lev[P->depth]);
        if (nb != cnt[P->depth])
            return SKEIN_ERR_STATE;
        for (l = P->depth - 1; l >= 2; l--) {
            const fbox *ch = P->box + P->lev[l + 1];
            fbox *pa = P->box + P->lev[l];
            size_t j, np = 0;
            for (j = 0; j < cnt[l + 1]; j++) {
                const uint32_t c = ch[j].code >> 3;
                if (np == 0 || pa[np - 1].code != c) {
                    pa[np].code = c;
                    pa[np].s0 = ch[j].s0;
                    pa[np].t0 = ch[j].t0;
                    np++;
                }
                pa[np - 1].s1 = ch[j].s1;
                pa[np - 1].t1 = ch[j].t1;
            }
            if (np != cnt[l])
                return SKEIN_ERR_STATE;
        }
        for (l = 2; l <= P->depth; l++)
            for (i = P->lev[l]; i < P->lev[l + 1]; i++) {
                set_coords(P->box + i);
                P->box[i].spread = 0;
                P->box[i].parent = l > 2 ? find_box(P, l - 1, P->box[i].code >> 3) : 0;
            }
    }

    /* upward: leaves, then each coarser level */
    st = run(P, "fmm_p2m", P->lev[P->depth + 1] - P->lev[P->depth], p2m_range, P);
    for (l = P->depth - 1; st == SKEIN_OK && l >= 2; l--) {
        level_ctx lc;
        lc.P = P;
        lc.l = l;
        st = run(P, "fmm_m2m", P->lev[l + 1] - P->lev[l], m2m_range, &lc);
    }
    if (st == SKEIN_OK)
        st = run(P, "fmm_equiv", P->lev[P->depth + 1], equiv_range, P);
    /* downward: each level's far field and its parent's, top down */
    for (l = 2; st == SKEIN_OK && l <= P->depth; l++) {
        level_ctx lc;
        lc.P = P;
        lc.l = l;
        st = run(P, "fmm_m2l", P->lev[l + 1] - P->lev[l], m2l_range, &lc);
        if (st == SKEIN_OK)
            st = run(P, "fmm_spread", P->lev[l + 1] - P->lev[l], spread_range, &lc);
    }
    if (st == SKEIN_OK)
        st = run(P, "fmm_leaf", P->lev[P->depth + 1] - P->lev[P->depth], leaf_range, P);
    if (st == SKEIN_OK)
        st = run(P, "fmm_scatter", nt, scatter_range, P);
    return st;
}
