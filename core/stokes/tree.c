/* Barycentric Lagrange treecode for the Stokeslet and stresslet sums (skein_tree.h).
 * Why this method: it is kernel-independent (the kernel is evaluated, never expanded), so
 * the far field of a cluster is the direct SIMD kernel applied to its proxy points, and the
 * only new arithmetic is the tensor-product Lagrange weights; docs/performance.md has the
 * measurements that chose it and its parameters. */
#include <math.h>
#include <string.h>
#include "skein_tree.h"
#include "skein_stokes.h"
#include "skein_config.h"
#include "skein_port.h"
#include "../base/elem.h"

#define SK_PI 3.14159265358979323846
#define NO_PROXY ((size_t)-1)
#define NCH 12          /* proxy charges per point: stresslet q n^T (9) and n (3) */
#define PROXY_STRIDE (3 + NCH)
#define MAX_DEPTH 64

enum { K_STOKESLET, K_STRESSLET };

typedef struct tnode {
    double lo[3], hi[3]; /* tight bounding box */
    double c[3], r;      /* centre and half diagonal */
    size_t b, e;         /* points [b, e) of the permuted order */
    size_t kid[2];       /* children, or NO_PROXY for a leaf */
    size_t proxy;        /* offset of the proxy block, or NO_PROXY */
    size_t parent;       /* NO_PROXY at the root */
    int depth;           /* 0 at the root */
} tnode;

typedef struct tree {
    tnode *node;
    size_t nnode;
    size_t *perm;
} tree;

typedef struct plan {
    int kind, p1;          /* kernel, degree + 1 */
    size_t p3;             /* proxies per cluster */
    double theta, mu;
    tree s, t;
    size_t ns, nt;
    double *sx, *sy, *sz;  /* permuted sources */
    double *d[6];          /* permuted source data: f (3) or q (3) and n w (3) */
    double *tx, *ty, *tz;  /* permuted targets */
    double *tc[3];         /* permuted subtracted density (stresslet) or NULL */
    double *vx, *vy, *vz;  /* per-target results in permuted order */
    double *proxy;         /* source proxy blocks: 3 coordinate then NCH charge arrays of p3 */
    double *tproxy;        /* target proxy blocks (Stokeslet): 3 coordinate, 3 velocity arrays */
    size_t *plist, nplist; /* source clusters with a proxy block */
    size_t *task, ntask;   /* target nodes with work of their own: proxy nodes and leaves */
    size_t *sorder, *torder; /* source / target proxy nodes by depth (level lists) */
    size_t slvl[MAX_DEPTH + 2], tlvl[MAX_DEPTH + 2]; /* level d: order[lvl[d], lvl[d+1]) */
    double *ux, *uy, *uz;  /* caller output, original order */
    skein_status st[SKEIN_MAX_THREADS];
} plan;

/* ---- sizes ---------------------------------------------------------------------------- */

static int params_ok(const skein_tree_params *p)
{
    return p && p->degree >= 1 && p->degree <= SKEIN_TREE_MAX_DEGREE && p->theta > 0.0 &&
           p->theta < 1.0 && p->leaf >= 1 && p->batch >= 1;
}

/* The median split makes the tree's shape a function of the point count alone, so node
 * and proxy counts are known before the points are seen. */
static void count_tree(size_t n, size_t leaf, size_t p3, size_t *nodes, size_t *proxies)
{
    ++*nodes;
    if (n > p3)
        *proxies += p3;
    if (n <= leaf)
        return;
    count_tree(n / 2, leaf, p3, nodes, proxies);
    count_tree(n - n / 2, leaf, p3, nodes, proxies);
}

static size_t round16(size_t b)
{
    return (b + 15) / 16 * 16;
}

typedef struct layout {
    size_t nodes_s, nodes_t, proxies, tproxies, bytes;
} layout;

static layout layout_of(size_t nt, size_t ns, const skein_tree_params *p)
{
    layout L = {0, 0, 0, 0, 0};
    size_t p1 = (size_t)p->degree + 1, p3 = p1 * p1 * p1;
    if (ns)
        count_tree(ns, (size_t)p->leaf, p3, &L.nodes_s, &L.proxies);
    if (nt)
        count_tree(nt, (size_t)p->batch, p3, &L.nodes_t, &L.tproxies);
    L.bytes = round16((L.nodes_s + L.nodes_t) * sizeof(tnode)) +
              round16((ns + nt) * sizeof(size_t)) +
              round16(2 * (L.nodes_s + L.nodes_t) * sizeof(size_t)) +
              round16(sizeof(double) *
                      (9 * ns + 9 * nt + PROXY_STRIDE * L.proxies + 6 * L.tproxies));
    return L;
}

size_t skein_tree_bytes(size_t nt, size_t ns, const skein_tree_params *p)
{
    if (!params_ok(p))
        return 0;
    return layout_of(nt, ns, p).bytes;
}

skein_status skein_tree_params_from_tol(double tol, skein_tree_params *p)
{
    /* degree by tolerance at theta 0.7: calibrated in docs/performance.md (error falls
       roughly like theta^degree; the table keeps the measured error below tol) */
    /* measured relative error of each degree at theta 0.7 on fiber-like sets of 64k
       points (docs/performance.md), rounded up; the smallest degree meeting tol is used */
    static const double tol_of_degree[SKEIN_TREE_MAX_DEGREE + 1] = {
        1, 1, 1e-2, 3e-3, 1e-4, 3e-5, 6e-6, 1.5e-6, 3e-7, 7e-8, 1.5e-8, 4e-9, 1e-9, 2.5e-10, 6e-11};
    int d = 1;
    if (!p || !(tol >= 1e-14 && tol < 1.0))
        return SKEIN_ERR_ARG;
    while (d < SKEIN_TREE_MAX_DEGREE && tol_of_degree[d] > tol)
        d++;
    p->degree = d;
    p->theta = 0.7;
    /* clusters just above the proxy count: a cluster of fewer points than proxies is
       never approximated, much larger leaves only add near-field work (measured at 64k:
       leaves of 400 and 1000 at degree 8 cost the same) */
    p->leaf = (d + 1) * (d + 1) * (d + 1);
    if (p->leaf < 64)
        p->leaf = 64;
    p->batch = p->leaf;
    return SKEIN_OK;
}

/* ---- tree build ------------------------------------------------------------------------ */

/* Reorder perm[b, e) so that position m holds the element of rank m - b by key (x, then
 * index to make the order total), smaller before, larger after. Deterministic quickselect. */
static void select_median(size_t *perm, size_t b, size_t e, size_t m, const double *x)
{
    while (e - b > 1) {
        size_t i = b, j = e - 1, mid = b + (e - b) / 2, pv;
        double kv;
        /* median of three as pivot */
        size_t a0 = perm[b], a1 = perm[mid], a2 = perm[e - 1];
        double x0 = x[a0], x1 = x[a1], x2 = x[a2];
        if ((x0 <= x1 && x1 <= x2) || (x2 <= x1 && x1 <= x0))
            pv = a1;
        else if ((x1 <= x0 && x0 <= x2) || (x2 <= x0 && x0 <= x1))
            pv = a0;
        else
            pv = a2;
        kv = x[pv];
        while (i <= j) {
            while (x[perm[i]] < kv || (x[perm[i]] == kv && perm[i] < pv))
                i++;
            while (x[perm[j]] > kv || (x[perm[j]] == kv && perm[j] > pv))
                j--;
            if (i <= j) {
                size_t t = perm[i];
                perm[i] = perm[j];
                perm[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        /* now [b, j] <= pivot <= [i, e) */
        if (m <= j)
            e = j + 1;
        else if (m >= i)
            b = i;
        else
            return;
    }
}

typedef struct build_ctx {
    tree *t;
    const double *x[3];
    size_t leaf, p3, next_proxy, stride;
    size_t *plist, nplist; /* clusters given proxies; NULL: none */
} build_ctx;

static size_t build(build_ctx *c, size_t b, size_t e, size_t parent, int depth)
{
    tnode *nd = &c->t->node[c->t->nnode];
    size_t id = c->t->nnode++, i;
    int d, ax = 0;
    double ext = -1.0;
    for (d = 0; d < 3; d++) {
        nd->lo[d] = HUGE_VAL;
        nd->hi[d] = -HUGE_VAL;
    }
    for (i = b; i < e; i++)
        for (d = 0; d < 3; d++) {
            double v = c->x[d][c->t->perm[i]];
            if (v < nd->lo[d])
                nd->lo[d] = v;
            if (v > nd->hi[d])
                nd->hi[d] = v;
        }
    nd->r = 0.0;
    for (d = 0; d < 3; d++) {
        double h = nd->hi[d] - nd->lo[d];
        nd->c[d] = 0.5 * (nd->lo[d] + nd->hi[d]);
        nd->r += 0.25 * h * h;
        if (h > ext) {
            ext = h;
            ax = d;
        }
    }
    nd->r = sqrt(nd->r);
    nd->b = b;
    nd->e = e;
    nd->kid[0] = nd->kid[1] = NO_PROXY;
    nd->proxy = NO_PROXY;
    nd->parent = parent;
    nd->depth = depth;
    if (c->plist && e - b > c->p3) {
        /* reserve even for a zero-extent cluster (the size query counted it); only
           clusters with extent are interpolated */
        if (ext > 0.0) {
            nd->proxy = c->next_proxy;
            c->plist[c->nplist++] = id;
        }
        c->next_proxy += c->stride * c->p3;
    }
    if (e - b <= c->leaf || depth >= MAX_DEPTH)
        return id;
    {
        size_t m = b + (e - b) / 2, k0, k1;
        select_median(c->t->perm, b, e, m, c->x[ax]);
        k0 = build(c, b, m, id, depth + 1);
        k1 = build(c, m, e, id, depth + 1);
        c->t->node[id].kid[0] = k0;
        c->t->node[id].kid[1] = k1;
    }
    return id;
}

/* ---- proxies ---------------------------------------------------------------------------- */

/* Chebyshev points of the second kind on [lo, hi] and their barycentric weights; a flat
 * side is widened so the points stay distinct (the cluster radius is unchanged). */
static void cheb(double lo, double hi, double wide, int p1, double *s, double *w)
{
    int k, p = p1 - 1;
    double h = hi - lo, mid = 0.5 * (lo + hi);
    if (h < 1e-3 * wide)
        h = 1e-3 * wide;
    for (k = 0; k < p1; k++) {
        s[k] = mid + 0.5 * h * skein_cos(SK_PI * k / p);
        w[k] = (k % 2 ? -1.0 : 1.0) * (k == 0 || k == p ? 0.5 : 1.0);
    }
}

static void lagrange(const double *s, const double *w, int p1, double x, double *L)
{
    double sum = 0.0, inv;
    int k;
    for (k = 0; k < p1; k++) {
        double dx = x - s[k];
        if (dx == 0.0) {
            int m;
            for (m = 0; m < p1; m++)
                L[m] = m == k ? 1.0 : 0.0;
            return;
        }
        L[k] = w[k] / dx;
        sum += L[k];
    }
    inv = 1.0 / sum;
    for (k = 0; k < p1; k++)
        L[k] *= inv;
}

enum { P1MAX = SKEIN_TREE_MAX_DEGREE + 1 };

/* The node's Chebyshev points and weights per axis. */
static void node_grid(const tnode *nd, int p1, double s[3][P1MAX], double w[3][P1MAX])
{
    double wide = 0.0;
    int d;
    for (d = 0; d < 3; d++)
        if (nd->hi[d] - nd->lo[d] > wide)
            wide = nd->hi[d] - nd->lo[d];
    for (d = 0; d < 3; d++)
        cheb(nd->lo[d], nd->hi[d], wide, p1, s[d], w[d]);
}

/* Tensor grid coordinates: three arrays of p1^3, x slowest. */
static void grid_coords(double s[3][P1MAX], int p1, size_t p3, double *blk)
{
    int a, b, c;
    size_t k;
    for (a = 0, k = 0; a < p1; a++)
        for (b = 0; b < p1; b++)
            for (c = 0; c < p1; c++, k++) {
                blk[k] = s[0][a];
                blk[p3 + k] = s[1][b];
                blk[2 * p3 + k] = s[2][c];
            }
}

/* Point charges of sources [b, e) interpolated onto nd's proxies and added to its charges,
 * Q_k += sum_j L_k(y_j) q_j (anterpolation). The weights are formed as
 * L_x(a) q * (L_y(b) L_z(c)) so that the innermost loop runs over the p1^2 contiguous
 * (b, c) of one x-plane: elementwise, so it vectorises without reordering any sum. */
static void p2m(const plan *P, double s[3][P1MAX], double w[3][P1MAX], size_t b, size_t e,
                double *ch)
{
    double L[3][P1MAX], q[NCH], wbc[P1MAX * P1MAX];
    const int p1 = P->p1, p2 = p1 * p1, nch = P->kind == K_STOKESLET ? 3 : NCH;
    const size_t p3 = P->p3;
    size_t i;
    int a, k, m;
    for (i = b; i < e; i++) {
        lagrange(s[0], w[0], p1, P->sx[i], L[0]);
        lagrange(s[1], w[1], p1, P->sy[i], L[1]);
        lagrange(s[2], w[2], p1, P->sz[i], L[2]);
        if (P->kind == K_STOKESLET) {
            q[0] = P->d[0][i]; q[1] = P->d[1][i]; q[2] = P->d[2][i];
        } else {
            for (a = 0; a < 3; a++)
                for (k = 0; k < 3; k++)
                    q[3 * a + k] = P->d[a][i] * P->d[3 + k][i];
            q[9] = P->d[3][i]; q[10] = P->d[4][i]; q[11] = P->d[5][i];
        }
        for (k = 0; k < p2; k++)
            wbc[k] = L[1][k / p1] * L[2][k % p1];
        for (m = 0; m < nch; m++)
            for (a = 0; a < p1; a++) {
                const double lq = L[0][a] * q[m];
                double *restrict row = ch + (size_t)m * p3 + (size_t)a * (size_t)p2;
                for (k = 0; k < p2; k++)
                    row[k] += lq * wbc[k];
            }
    }
}

/* A[d][i * p1 + j] = L_j(x_i): the Lagrange basis of the grid (s, w) on axis d evaluated at
 * the points x[d][i] of another grid (the child's, inside the same box or not: a polynomial
 * of degree p is reproduced exactly, so grid-to-grid transfers add rounding only). */
static void transfer(double s[3][P1MAX], double w[3][P1MAX], double x[3][P1MAX], int p1,
                     double A[3][P1MAX * P1MAX])
{
    int d, i;
    for (d = 0; d < 3; d++)
        for (i = 0; i < p1; i++)
            lagrange(s[d], w[d], p1, x[d][i], A[d] + i * p1);
}

/* out[i0 i1 i2] += sum_j W0(j0, i0) W1(j1, i1) W2(j2, i2) in[j0 j1 j2] on p1^3 grids (x
 * slowest), W_d(j, i) = A[d][j * p1 + i] (trans = 0: upward, input = child grid) or
 * A[d][i * p1 + j] (trans = 1: downward, input = parent grid): the weight of input index j on
 * output index i. Three passes of p1^4 each; every innermost loop is elementwise over a
 * contiguous row and every sum runs in increasing j. */
static void tensor_apply(double A[3][P1MAX * P1MAX], int trans, int p1, const double *in,
                         double *out)
{
    double t1[P1MAX * P1MAX * P1MAX], t2[P1MAX * P1MAX * P1MAX];
    double M[3][P1MAX * P1MAX];
    const int p2 = p1 * p1;
    int d, i, j, r, k;
    /* M[d][j][i]: row j holds the weights of input index j on every output index i */
    for (d = 0; d < 3; d++)
        for (j = 0; j < p1; j++)
            for (i = 0; i < p1; i++)
                M[d][j * p1 + i] = trans ? A[d][i * p1 + j] : A[d][j * p1 + i];
    /* z: t1[j0 j1][i2] */
    for (r = 0; r < p2; r++) {
        double *restrict o = t1 + r * p1;
        for (i = 0; i < p1; i++)
            o[i] = 0.0;
        for (j = 0; j < p1; j++) {
            const double v = in[r * p1 + j];
            for (i = 0; i < p1; i++)
                o[i] += M[2][j * p1 + i] * v;
        }
    }
    /* y: t2[j0][i1][i2] */
    for (r = 0; r < p1; r++)
        for (i = 0; i < p1; i++) {
            double *restrict o = t2 + (r * p1 + i) * p1;
            for (k = 0; k < p1; k++)
                o[k] = 0.0;
            for (j = 0; j < p1; j++) {
                const double a = M[1][j * p1 + i];
                const double *restrict v = t1 + (r * p1 + j) * p1;
                for (k = 0; k < p1; k++)
                    o[k] += a * v[k];
            }
        }
    /* x: out[i0][i1 i2] */
    for (i = 0; i < p1; i++) {
        double *restrict o = out + i * p2;
        for (j = 0; j < p1; j++) {
            const double a = M[0][j * p1 + i];
            const double *restrict v = t2 + j * p2;
            for (k = 0; k < p2; k++)
                o[k] += a * v[k];
        }
    }
}

/* Upward pass, one source cluster: proxy coordinates, then its charges from each child's
 * proxies (exact polynomial transfer, cheap: 3 p1^4 per charge) or, for a child without
 * proxies (or a leaf cluster), from the points themselves. Children are done first (the
 * levels run deepest first), and the order of the additions is fixed by the tree. */
static void up_node(const plan *P, const tnode *nd)
{
    double s[3][P1MAX], w[3][P1MAX], sc[3][P1MAX], wc[3][P1MAX], A[3][P1MAX * P1MAX];
    const int p1 = P->p1, nch = P->kind == K_STOKESLET ? 3 : NCH;
    const size_t p3 = P->p3;
    double *blk = P->proxy + nd->proxy, *ch = blk + 3 * p3;
    int k, m;
    node_grid(nd, p1, s, w);
    grid_coords(s, p1, p3, blk);
    memset(ch, 0, (size_t)nch * p3 * sizeof *ch);
    if (nd->kid[0] == NO_PROXY) {
        p2m(P, s, w, nd->b, nd->e, ch);
        return;
    }
    for (k = 0; k < 2; k++) {
        const tnode *c = &P->s.node[nd->kid[k]];
        if (c->proxy == NO_PROXY) {
            p2m(P, s, w, c->b, c->e, ch);
            continue;
        }
        node_grid(c, p1, sc, wc);
        transfer(s, w, sc, p1, A);
        /* parent charge i gets sum over child proxies j of L_i(x_j) Q_j */
        for (m = 0; m < nch; m++)
            tensor_apply(A, 0, p1, P->proxy + c->proxy + (size_t)(3 + m) * p3,
                         ch + (size_t)m * p3);
    }
}

typedef struct level_ctx {
    plan *P;
    const size_t *list;
} level_ctx;

static void up_range(void *ctx, size_t b, size_t e, int worker)
{
    const level_ctx *c = (const level_ctx *)ctx;
    size_t i;
    (void)worker;
    for (i = b; i < e; i++)
        up_node(c->P, &c->P->s.node[c->list[i]]);
}

/* ---- evaluation -------------------------------------------------------------------------- */

/* Far field of a stresslet cluster through its proxies: the interpolated q n^T and n with
 * the target's subtracted density c applied exactly, T : (q - c) n = T : (q n^T) - T : c n^T. */
static void stresslet_proxy(const plan *P, const tnode *bt, const tnode *nd)
{
    const size_t p3 = P->p3;
    const double *restrict px = P->proxy + nd->proxy, *restrict py = px + p3,
                           *restrict pz = py + p3, *restrict D = pz + p3;
    size_t i, k;
    for (i = bt->b; i < bt->e; i++) {
        const double x = P->tx[i], y = P->ty[i], z = P->tz[i];
        const double c0 = P->tc[0] ? P->tc[0][i] : 0.0, c1 = P->tc[1] ? P->tc[1][i] : 0.0,
                     c2 = P->tc[2] ? P->tc[2][i] : 0.0;
        double vx = 0, vy = 0, vz = 0;
        /* a plain in-order sum: a simd reduction would let the vector width pick the
           summation order (the determinism contract across builds, core/base/lanes.h) */
        for (k = 0; k < p3; k++) {
            const double dx = x - px[k], dy = y - py[k], dz = z - pz[k];
            const double r2 = dx * dx + dy * dy + dz * dz;
            const double inv = r2 > 0.0 ? 1.0 / sqrt(r2) : 0.0, inv2 = inv * inv;
            const double rDx = D[k] * dx + D[p3 + k] * dy + D[2 * p3 + k] * dz;
            const double rDy = D[3 * p3 + k] * dx + D[4 * p3 + k] * dy + D[5 * p3 + k] * dz;
            const double rDz = D[6 * p3 + k] * dx + D[7 * p3 + k] * dy + D[8 * p3 + k] * dz;
            const double rN = D[9 * p3 + k] * dx + D[10 * p3 + k] * dy + D[11 * p3 + k] * dz;
            const double rc = dx * c0 + dy * c1 + dz * c2;
            const double sc = (dx * rDx + dy * rDy + dz * rDz - rc * rN) * (inv2 * inv2 * inv);
            vx += dx * sc;
            vy += dy * sc;
            vz += dz * sc;
        }
        P->vx[i] += -3.0 / (4.0 * SK_PI) * vx;
        P->vy[i] += -3.0 / (4.0 * SK_PI) * vy;
        P->vz[i] += -3.0 / (4.0 * SK_PI) * vz;
    }
}

/* Target node T against source node S. T with proxies (accepted pairs only) collects at
 * its proxy points, from S's proxies or points; otherwise T's own targets receive S's
 * proxies (far) or points. */
static skein_status interact(const plan *P, const tnode *T, const tnode *S, int far)
{
    const size_t p3 = P->p3, nsrc = S->e - S->b;
    const int sprox = far && S->proxy != NO_PROXY;
    const double *src = sprox ? P->proxy + S->proxy : NULL;
    const double *sx, *sy, *sz, *f0, *f1, *f2;
    const double *tx, *ty, *tz;
    double *vx, *vy, *vz;
    size_t ns, nt;
    if (P->kind == K_STRESSLET) {
        size_t b = T->b;
        double *const *cc = P->tc;
        if (sprox) {
            stresslet_proxy(P, T, S);
            return SKEIN_OK;
        }
        return skein_stresslet_sum(T->e - b, P->tx + b, P->ty + b, P->tz + b, nsrc,
                                   P->sx + S->b, P->sy + S->b, P->sz + S->b, P->d[0] + S->b,
                                   P->d[1] + S->b, P->d[2] + S->b, P->d[3] + S->b,
                                   P->d[4] + S->b, P->d[5] + S->b, cc[0] ? cc[0] + b : NULL,
                                   cc[1] ? cc[1] + b : NULL, cc[2] ? cc[2] + b : NULL,
                                   P->vx + b, P->vy + b, P->vz + b);
    }
    if (sprox) {
        ns = p3;
        sx = src; sy = src + p3; sz = src + 2 * p3;
        f0 = src + 3 * p3; f1 = src + 4 * p3; f2 = src + 5 * p3;
    } else {
        ns = nsrc;
        sx = P->sx + S->b; sy = P->sy + S->b; sz = P->sz + S->b;
        f0 = P->d[0] + S->b; f1 = P->d[1] + S->b; f2 = P->d[2] + S->b;
    }
    if (far && T->proxy != NO_PROXY) {
        double *blk = P->tproxy + T->proxy;
        nt = p3;
        tx = blk; ty = blk + p3; tz = blk + 2 * p3;
        vx = blk + 3 * p3; vy = blk + 4 * p3; vz = blk + 5 * p3;
    } else {
        nt = T->e - T->b;
        tx = P->tx + T->b; ty = P->ty + T->b; tz = P->tz + T->b;
        vx = P->vx + T->b; vy = P->vy + T->b; vz = P->vz + T->b;
    }
    return skein_stokeslet_sum(nt, tx, ty, tz, ns, sx, sy, sz, f0, f1, f2, P->mu, vx, vy, vz);
}

static int is_leaf(const tnode *nd)
{
    return nd->kid[0] == NO_PROXY;
}

static int well_separated(const plan *P, const tnode *A, const tnode *S)
{
    double dx = A->c[0] - S->c[0], dy = A->c[1] - S->c[1], dz = A->c[2] - S->c[2];
    return A->r + S->r < P->theta * sqrt(dx * dx + dy * dy + dz * dz);
}

/* The dual traversal restricted to one target node T = path[depth]: it replays the
 * pairing of T's ancestors with the source tree (a pair is accepted when well separated
 * and the target side can take it: it has proxies or is a leaf; otherwise the larger side
 * is split) and evaluates only the pairs whose target side is T. Every target node thus
 * does its own part with no shared output, and the order of its sums is fixed by the
 * trees alone. */
static skein_status pair_walk(const plan *P, const size_t *path, int depth, int lvl,
                              const tnode *S)
{
    const tnode *A = &P->t.node[path[lvl]];
    skein_status st;
    if (well_separated(P, A, S) && (A->proxy != NO_PROXY || is_leaf(A)))
        return lvl == depth ? interact(P, A, S, 1) : SKEIN_OK;
    if (is_leaf(A) && is_leaf(S))
        return interact(P, A, S, 0);
    if (!is_leaf(A) && (is_leaf(S) || A->r >= S->r))
        return lvl == depth ? SKEIN_OK : pair_walk(P, path, depth, lvl + 1, S);
    st = pair_walk(P, path, depth, lvl, &P->s.node[S->kid[0]]);
    return st != SKEIN_OK ? st : pair_walk(P, path, depth, lvl, &P->s.node[S->kid[1]]);
}

static skein_status task_one(const plan *P, size_t id)
{
    size_t path[MAX_DEPTH + 2], rev[MAX_DEPTH + 2], k = id;
    int depth = 0, i;
    while (k != NO_PROXY) {
        rev[depth++] = k;
        k = P->t.node[k].parent;
    }
    for (i = 0; i < depth; i++)
        path[i] = rev[depth - 1 - i];
    return pair_walk(P, path, depth - 1, 0, &P->s.node[0]);
}

static void task_range(void *ctx, size_t b, size_t e, int worker)
{
    plan *P = (plan *)ctx;
    size_t i;
    for (i = b; i < e; i++) {
        skein_status st = task_one(P, P->task[i]);
        if (st != SKEIN_OK && P->st[worker] == SKEIN_OK)
            P->st[worker] = st;
    }
}

/* Velocities at T's proxy points interpolated to its targets [b, e) and added to v. */
static void l2p(const plan *P, const tnode *T, size_t b, size_t e)
{
    double s[3][P1MAX], w[3][P1MAX], L[3][P1MAX];
    const int p1 = P->p1;
    const size_t p3 = P->p3;
    const double *U = P->tproxy + T->proxy + 3 * p3;
    size_t i, k;
    int a, bb, c;
    node_grid(T, p1, s, w);
    for (i = b; i < e; i++) {
        double vx = 0, vy = 0, vz = 0;
        lagrange(s[0], w[0], p1, P->tx[i], L[0]);
        lagrange(s[1], w[1], p1, P->ty[i], L[1]);
        lagrange(s[2], w[2], p1, P->tz[i], L[2]);
        for (a = 0, k = 0; a < p1; a++)
            for (bb = 0; bb < p1; bb++) {
                const double lab = L[0][a] * L[1][bb];
                for (c = 0; c < p1; c++, k++) {
                    const double l = lab * L[2][c];
                    vx += l * U[k];
                    vy += l * U[p3 + k];
                    vz += l * U[2 * p3 + k];
                }
            }
        P->vx[i] += vx;
        P->vy[i] += vy;
        P->vz[i] += vz;
    }
}

/* Downward pass, one target node with proxies (levels run root first, so its velocities
 * are complete): passed on to each child's proxies (exact polynomial transfer) or, for a
 * child without proxies (or a leaf node), interpolated to the targets. */
static void down_node(const plan *P, const tnode *T)
{
    double s[3][P1MAX], w[3][P1MAX], sc[3][P1MAX], wc[3][P1MAX], A[3][P1MAX * P1MAX];
    const int p1 = P->p1;
    const size_t p3 = P->p3;
    int k, m;
    if (T->kid[0] == NO_PROXY) {
        l2p(P, T, T->b, T->e);
        return;
    }
    node_grid(T, p1, s, w);
    for (k = 0; k < 2; k++) {
        const tnode *c = &P->t.node[T->kid[k]];
        if (c->proxy == NO_PROXY) {
            l2p(P, T, c->b, c->e);
            continue;
        }
        node_grid(c, p1, sc, wc);
        transfer(s, w, sc, p1, A);
        for (m = 0; m < 3; m++)
            tensor_apply(A, 1, p1, P->tproxy + T->proxy + (size_t)(3 + m) * p3,
                         P->tproxy + c->proxy + (size_t)(3 + m) * p3);
    }
}

static void down_range(void *ctx, size_t b, size_t e, int worker)
{
    const level_ctx *c = (const level_ctx *)ctx;
    size_t i;
    (void)worker;
    for (i = b; i < e; i++)
        down_node(c->P, &c->P->t.node[c->list[i]]);
}

/* Every target's total into the caller's u (original order). */
static void scatter_range(void *ctx, size_t b, size_t e, int worker)
{
    const plan *P = (const plan *)ctx;
    size_t i;
    (void)worker;
    for (i = b; i < e; i++) {
        size_t o = P->t.perm[i];
        P->ux[o] += P->vx[i];
        P->uy[o] += P->vy[i];
        P->uz[o] += P->vz[i];
    }
}

/* ---- driver ------------------------------------------------------------------------------ */

typedef struct sum_args {
    int kind;
    size_t nt, ns;
    const double *t[3], *s[3], *a[3], *n[3], *c[3];
    double mu;
    double *u[3];
} sum_args;

#define NULL3(a) (!(a)[0] || !(a)[1] || !(a)[2])

/* Carve the caller's memory (layout_of's order) and copy the permuted points in. */
static void carve(plan *P, const layout *L, char *m)
{
    double *x;
    int d;
    P->s.node = (tnode *)(void *)m;
    P->t.node = P->s.node + L->nodes_s;
    m += round16((L->nodes_s + L->nodes_t) * sizeof(tnode));
    P->s.perm = (size_t *)(void *)m;
    P->t.perm = P->s.perm + P->ns;
    m += round16((P->ns + P->nt) * sizeof(size_t));
    P->plist = (size_t *)(void *)m;
    P->task = P->plist + L->nodes_s;
    P->sorder = P->task + L->nodes_t;
    P->torder = P->sorder + L->nodes_s;
    m += round16(2 * (L->nodes_s + L->nodes_t) * sizeof(size_t));
    x = (double *)(void *)m;
    P->sx = x; P->sy = x + P->ns; P->sz = x + 2 * P->ns;
    for (d = 0; d < 6; d++)
        P->d[d] = x + (size_t)(3 + d) * P->ns;
    x += 9 * P->ns;
    P->tx = x; P->ty = x + P->nt; P->tz = x + 2 * P->nt;
    P->vx = x + 3 * P->nt; P->vy = x + 4 * P->nt; P->vz = x + 5 * P->nt;
    for (d = 0; d < 3; d++)
        P->tc[d] = x + (size_t)(6 + d) * P->nt;
    x += 9 * P->nt;
    P->proxy = x;
    P->tproxy = x + PROXY_STRIDE * L->proxies;
}

/* The n nodes of list sorted by depth (stable: build order within a level) into order;
 * level d is order[lvl[d], lvl[d + 1]). */
static void level_order(const tree *t, const size_t *list, size_t n, size_t *order,
                        size_t *lvl)
{
    size_t i;
    int d;
    for (d = 0; d < MAX_DEPTH + 2; d++)
        lvl[d] = 0;
    for (i = 0; i < n; i++)
        lvl[t->node[list[i]].depth + 1]++;
    for (d = 0; d < MAX_DEPTH + 1; d++)
        lvl[d + 1] += lvl[d];
    for (i = 0; i < n; i++)
        order[lvl[t->node[list[i]].depth]++] = list[i];
    for (d = MAX_DEPTH + 1; d > 0; d--)
        lvl[d] = lvl[d - 1];
    lvl[0] = 0;
}

/* One parallel pass per level of order, deepest first (up) or root first (down). */
static skein_status level_passes(plan *P, const size_t *order, const size_t *lvl, int up,
                                 skein_port_range_fn fn)
{
    level_ctx c;
    int k;
    skein_status st = SKEIN_OK;
    c.P = P;
    for (k = 0; k <= MAX_DEPTH && st == SKEIN_OK; k++) {
        const int d = up ? MAX_DEPTH - k : k;
        c.list = order + lvl[d];
        if (lvl[d + 1] > lvl[d])
            st = skein_port_parallel_for(lvl[d + 1] - lvl[d], fn, &c);
    }
    return st;
}

static void build_trees(plan *P, const sum_args *A, const skein_tree_params *p)
{
    build_ctx bc;
    size_t i;
    int d;
    for (i = 0; i < A->ns; i++)
        P->s.perm[i] = i;
    for (i = 0; i < A->nt; i++)
        P->t.perm[i] = i;
    /* source tree, with the proxy blocks assigned in build order */
    bc.t = &P->s;
    for (d = 0; d < 3; d++)
        bc.x[d] = A->s[d];
    bc.leaf = (size_t)p->leaf;
    bc.p3 = P->p3;
    bc.next_proxy = 0;
    bc.stride = PROXY_STRIDE;
    bc.plist = P->plist;
    bc.nplist = 0;
    build(&bc, 0, A->ns, NO_PROXY, 0);
    P->nplist = bc.nplist;
    /* target tree: leaves are the batches; Stokeslet target nodes with more targets than
       proxies collect the far field at their own proxy points */
    bc.t = &P->t;
    for (d = 0; d < 3; d++)
        bc.x[d] = A->t[d];
    bc.leaf = (size_t)p->batch;
    bc.next_proxy = 0;
    bc.stride = 6;
    bc.plist = A->kind == K_STOKESLET ? P->task : NULL;
    bc.nplist = 0;
    build(&bc, 0, A->nt, NO_PROXY, 0);
    P->ntask = bc.nplist;
    level_order(&P->s, P->plist, P->nplist, P->sorder, P->slvl);
    level_order(&P->t, P->task, P->ntask, P->torder, P->tlvl);
    for (i = 0; i < P->t.nnode; i++)
        if (is_leaf(&P->t.node[i]) && P->t.node[i].proxy == NO_PROXY)
            P->task[P->ntask++] = i;
    for (i = 0; i < A->ns; i++) {
        size_t o = P->s.perm[i];
        P->sx[i] = A->s[0][o]; P->sy[i] = A->s[1][o]; P->sz[i] = A->s[2][o];
        for (d = 0; d < 3; d++)
            P->d[d][i] = A->a[d][o];
        if (A->kind == K_STRESSLET)
            for (d = 0; d < 3; d++)
                P->d[3 + d][i] = A->n[d][o];
    }
    for (i = 0; i < A->nt; i++) {
        size_t o = P->t.perm[i];
        P->tx[i] = A->t[0][o]; P->ty[i] = A->t[1][o]; P->tz[i] = A->t[2][o];
        P->vx[i] = P->vy[i] = P->vz[i] = 0.0;
        if (A->c[0])
            for (d = 0; d < 3; d++)
                P->tc[d][i] = A->c[d][o];
    }
    if (!A->c[0])
        P->tc[0] = P->tc[1] = P->tc[2] = NULL;
    for (i = 0; i < P->t.nnode; i++) {
        const tnode *T = &P->t.node[i];
        if (T->proxy != NO_PROXY) {
            double s[3][P1MAX], w[3][P1MAX], *blk = P->tproxy + T->proxy;
            node_grid(T, P->p1, s, w);
            grid_coords(s, P->p1, P->p3, blk);
            memset(blk + 3 * P->p3, 0, 3 * P->p3 * sizeof *blk);
        }
    }
}

static skein_status tree_sum(const skein_tree_params *p, void *mem, size_t bytes,
                             const sum_args *A)
{
    static const plan zero;
    plan P = zero;
    layout L;
    int w;
    skein_status st;
    if (!params_ok(p) || (A->kind == K_STOKESLET && !(A->mu > 0.0)))
        return SKEIN_ERR_ARG;
    if (A->nt == 0 || A->ns == 0)
        return SKEIN_OK;
    if (!mem || NULL3(A->t) || NULL3(A->s) || NULL3(A->a) || NULL3(A->u) ||
        (A->kind == K_STRESSLET && NULL3(A->n)) ||
        (A->kind == K_STRESSLET && (A->c[0] || A->c[1] || A->c[2]) && NULL3(A->c)))
        return SKEIN_ERR_ARG;
    L = layout_of(A->nt, A->ns, p);
    if (bytes < L.bytes)
        return SKEIN_ERR_LIMIT;
    P.kind = A->kind;
    P.p1 = p->degree + 1;
    P.p3 = (size_t)P.p1 * P.p1 * P.p1;
    P.theta = p->theta;
    P.mu = A->mu;
    P.ns = A->ns;
    P.nt = A->nt;
    P.ux = A->u[0]; P.uy = A->u[1]; P.uz = A->u[2];
    carve(&P, &L, (char *)mem);
    build_trees(&P, A, p);
    st = level_passes(&P, P.sorder, P.slvl, 1, up_range);
    if (st == SKEIN_OK)
        st = skein_port_parallel_for(P.ntask, task_range, &P);
    for (w = 0; w < SKEIN_MAX_THREADS && st == SKEIN_OK; w++)
        st = P.st[w];
    if (st == SKEIN_OK && A->kind == K_STOKESLET)
        st = level_passes(&P, P.torder, P.tlvl, 0, down_range);
    if (st == SKEIN_OK)
        st = skein_port_parallel_for(P.nt, scatter_range, &P);
    return st;
}

skein_status skein_tree_stokeslet_sum(const skein_tree_params *p, void *mem, size_t bytes,
                                      size_t nt, const double *tx, const double *ty,
                                      const double *tz, size_t ns, const double *sx,
                                      const double *sy, const double *sz, const double *fx,
                                      const double *fy, const double *fz, double mu,
                                      double *ux, double *uy, double *uz)
{
    sum_args A;
    skein_status st;
    memset(&A, 0, sizeof A);
    A.kind = K_STOKESLET;
    A.nt = nt; A.ns = ns;
    A.t[0] = tx; A.t[1] = ty; A.t[2] = tz;
    A.s[0] = sx; A.s[1] = sy; A.s[2] = sz;
    A.a[0] = fx; A.a[1] = fy; A.a[2] = fz;
    A.mu = mu;
    A.u[0] = ux; A.u[1] = uy; A.u[2] = uz;
    skein_port_trace("tree_stokeslet", 1);
    st = tree_sum(p, mem, bytes, &A);
    skein_port_trace("tree_stokeslet", 0);
    return st;
}

skein_status skein_tree_stresslet_sum(const skein_tree_params *p, void *mem, size_t bytes,
                                      size_t nt, const double *tx, const double *ty,
                                      const double *tz, size_t ns, const double *sx,
                                      const double *sy, const double *sz, const double *qx,
                                      const double *qy, const double *qz, const double *nwx,
                                      const double *nwy, const double *nwz, const double *cx,
                                      const double *cy, const double *cz, double *ux,
                                      double *uy, double *uz)
{
    sum_args A;
    skein_status st;
    memset(&A, 0, sizeof A);
    A.kind = K_STRESSLET;
    A.nt = nt; A.ns = ns;
    A.t[0] = tx; A.t[1] = ty; A.t[2] = tz;
    A.s[0] = sx; A.s[1] = sy; A.s[2] = sz;
    A.a[0] = qx; A.a[1] = qy; A.a[2] = qz;
    A.n[0] = nwx; A.n[1] = nwy; A.n[2] = nwz;
    A.c[0] = cx; A.c[1] = cy; A.c[2] = cz;
    A.u[0] = ux; A.u[1] = uy; A.u[2] = uz;
    skein_port_trace("tree_stresslet", 1);
    st = tree_sum(p, mem, bytes, &A);
    skein_port_trace("tree_stresslet", 0);
    return st;
}
