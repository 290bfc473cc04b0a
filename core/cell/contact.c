/* Fibers in contact: node cells, RPY-regularised close pairs, steric repulsion (contact.h). */
#include <math.h>
#include <string.h>
#include "contact.h"

#define PI_ 3.14159265358979323846

/* Cell coordinate, clamped so the conversion is defined for any finite position (cells that
 * far out only share buckets: the distance test keeps the sum exact). */
static long long cell_of(double x, double rc)
{
    double c = floor(x / rc);
    if (c > 1e15)
        c = 1e15;
    if (c < -1e15)
        c = -1e15;
    return (long long)c;
}

static unsigned bucket_of(long long ix, long long iy, long long iz, size_t nb)
{
    /* the spatial hash of Teschner et al. (2003) on the unsigned bits: wraps, never overflows */
    unsigned long long h = ((unsigned long long)ix * 73856093ull) ^ ((unsigned long long)iy * 19349663ull) ^
                           ((unsigned long long)iz * 83492791ull);
    return (unsigned)(h % (unsigned long long)nb);
}

void skein_contact_bucket(skein_contact_grid *g)
{
    size_t N = g->N, q, b;
    int *start = g->start;
    memset(start, 0, (N + 1) * sizeof *start);
    for (q = 0; q < N; q++) {
        unsigned k = bucket_of(cell_of(g->x[q], g->h), cell_of(g->y[q], g->h), cell_of(g->z[q], g->h), N);
        g->key[q] = k;
        start[k + 1]++;
    }
    for (b = 0; b < N; b++)
        start[b + 1] += start[b];
    /* place in ascending node order; start[b] walks up to the next bucket's start and is
     * moved back afterwards */
    for (q = 0; q < N; q++)
        g->order[start[g->key[q]]++] = (int)q;
    for (b = N; b > 0; b--)
        start[b] = start[b - 1];
    start[0] = 0;
}

/* The nodes of other fibers within sqrt(r2max) of node p, in the fixed order of contact.h:
 * visit(ctx, p, q, ex, ey, ez, r2) with e = x_p - x_q; returns the pairs visit counted (it
 * returns 1 for a pair that acts). */
typedef int (*pair_fn)(void *ctx, size_t p, size_t q, double ex, double ey, double ez, double r2);

static size_t near_nodes(const skein_contact_grid *g, size_t p, double r2max, pair_fn visit, void *ctx)
{
    size_t pairs = 0, n = (size_t)g->n, i = p / n;
    double xp = g->x[p], yp = g->y[p], zp = g->z[p], h = g->h;
    long long cx = cell_of(xp, h), cy = cell_of(yp, h), cz = cell_of(zp, h);
    unsigned seen[27];
    int dx, dy, dz, a, m, seen_n = 0;
    for (dz = -1; dz <= 1; dz++)
        for (dy = -1; dy <= 1; dy++)
            for (dx = -1; dx <= 1; dx++) {
                unsigned b = bucket_of(cx + dx, cy + dy, cz + dz, g->N);
                for (a = 0; a < seen_n && seen[a] != b; a++)
                    ;
                if (a < seen_n)
                    continue; /* two cells in one bucket: its nodes are visited once */
                seen[seen_n++] = b;
                for (m = g->start[b]; m < g->start[b + 1]; m++) {
                    size_t q = (size_t)g->order[m];
                    double ex = xp - g->x[q], ey = yp - g->y[q], ez = zp - g->z[q];
                    double r2 = ex * ex + ey * ey + ez * ez;
                    if (q / n == i || !(r2 < r2max))
                        continue;
                    pairs += (size_t)visit(ctx, p, q, ex, ey, ez, r2);
                }
            }
    return pairs;
}

typedef struct steric_acc {
    double k, rc, f[3];
    const double *w;
    int n;
} steric_acc;

static int steric_pair(void *ctx, size_t p, size_t q, double ex, double ey, double ez, double r2)
{
    steric_acc *a = ctx;
    double r, c;
    (void)p;
    if (r2 == 0)
        return 0;
    r = sqrt(r2);
    c = 1.0 - r / a->rc;
    c = a->k * c * c * a->w[q % (size_t)a->n] / r;
    a->f[0] += c * ex;
    a->f[1] += c * ey;
    a->f[2] += c * ez;
    return 1;
}

size_t skein_contact_steric(const skein_contact_grid *g, int i, double k, double rc, const double *w,
                            double *f3)
{
    size_t pairs = 0;
    int j;
    steric_acc a;
    a.k = k;
    a.rc = rc;
    a.w = w;
    a.n = g->n;
    for (j = 0; j < g->n; j++) {
        a.f[0] = a.f[1] = a.f[2] = 0;
        pairs += near_nodes(g, (size_t)i * (size_t)g->n + (size_t)j, rc * rc, steric_pair, &a);
        f3[3 * j] = a.f[0];
        f3[3 * j + 1] = a.f[1];
        f3[3 * j + 2] = a.f[2];
    }
    return pairs;
}

typedef struct rpy_acc {
    double a, mu, u[3], radius_per_weight;
    const double *fx, *fy, *fz, *w;
    int n;
} rpy_acc;

static int rpy_pair(void *ctx, size_t p, size_t q, double ex, double ey, double ez, double r2)
{
    rpy_acc *c = ctx;
    double a = c->a, f[3], A, B, fe, wp = c->w[p % (size_t)c->n], wq = c->w[q % (size_t)c->n];
    if (c->radius_per_weight * (wp > wq ? wp : wq) > a)
        a = c->radius_per_weight * (wp > wq ? wp : wq); /* see contact.h: the pair's radius */
    f[0] = c->fx[q];
    f[1] = c->fy[q];
    f[2] = c->fz[q];
    if (r2 == 0) { /* the Stokeslet sums leave a coincident pair out; RPY at r = 0 is I / (6 pi mu a) */
        A = 1.0 / (6.0 * PI_ * c->mu * a);
        c->u[0] += A * f[0];
        c->u[1] += A * f[1];
        c->u[2] += A * f[2];
        return 1;
    } else {
        double r = sqrt(r2), s = 1.0 / (8.0 * PI_ * c->mu * r), chi = 1.0, ar;
        if (r < 2.0 * a) {
            double m = 1.0 / (6.0 * PI_ * c->mu * a);
            A = m * (1.0 - 9.0 * r / (32.0 * a)) - s;
            B = m * (3.0 * r / (32.0 * a)) - s; /* coefficient of r^ r^ */
        } else {
            double t = (r - 2.0 * a) / (6.0 * a);
            if (!(t < 1.0))
                return 0; /* beyond 8 a_pq (the search reaches 8 max a_pq): the plain kernel */
            ar = a * a / r2;
            A = s * (2.0 / 3.0) * ar;
            B = -s * 2.0 * ar;
            chi = 1.0 - t * t * (3.0 - 2.0 * t);
        }
        fe = (f[0] * ex + f[1] * ey + f[2] * ez) / r2;
        c->u[0] += chi * (A * f[0] + B * fe * ex);
        c->u[1] += chi * (A * f[1] + B * fe * ey);
        c->u[2] += chi * (A * f[2] + B * fe * ez);
    }
    return 1;
}

double skein_contact_radius(double a, double mu, double mself, const double *w, int n)
{
    double wmax = 0;
    int j;
    for (j = 0; j < n; j++)
        if (w[j] > wmax)
            wmax = w[j];
    return fmax(a, SKEIN_CONTACT_SELF_MARGIN * wmax / (6.0 * PI_ * mu * mself));
}

size_t skein_contact_rpy(const skein_contact_grid *g, int i, double a, double mu, double mself, const double *w,
                         const double *fx, const double *fy, const double *fz, double *ux, double *uy,
                         double *uz)
{
    size_t pairs = 0, o = (size_t)i * (size_t)g->n;
    double rmax = skein_contact_radius(a, mu, mself, w, g->n);
    int j;
    rpy_acc c;
    c.a = a;
    c.mu = mu;
    c.w = w;
    c.n = g->n;
    c.radius_per_weight = SKEIN_CONTACT_SELF_MARGIN / (6.0 * PI_ * mu * mself);
    c.fx = fx;
    c.fy = fy;
    c.fz = fz;
    for (j = 0; j < g->n; j++) {
        size_t np;
        c.u[0] = c.u[1] = c.u[2] = 0;
        np = near_nodes(g, o + (size_t)j, 64.0 * rmax * rmax, rpy_pair, &c);
        if (np) {
            ux[o + (size_t)j] += c.u[0];
            uy[o + (size_t)j] += c.u[1];
            uz[o + (size_t)j] += c.u[2];
        }
        pairs += np;
    }
    return pairs;
}
