/* Direct, FMM or treecode per sum (skein_tree.h, [run] summation): the one place that
 * decides. */
#include "skein_tree.h"
#include "skein_stokes.h"

int skein_sum_fmm_pays(size_t nt, size_t ns)
{
    const double pairs = (double)nt * (double)ns;
    return pairs >= SKEIN_FMM_AUTO_PAIRS ||
           (pairs >= SKEIN_FMM_AUTO_PAIRS_FEW && (double)ns >= 4.0 * (double)nt);
}

/* crossover: the FMM's for the Stokeslet sums it serves, the treecode's otherwise */
static int uses_fast(const skein_sum_opts *o, size_t nt, size_t ns, int fmm)
{
    if (!o || o->mode == SKEIN_SUM_DIRECT)
        return 0;
    if (o->mode == SKEIN_SUM_FAST)
        return 1;
    return fmm ? skein_sum_fmm_pays(nt, ns) : (double)nt * (double)ns >= SKEIN_TREE_AUTO_PAIRS;
}

int skein_sum_uses_tree(const skein_sum_opts *o, size_t nt, size_t ns)
{
    return uses_fast(o, nt, ns, o && o->fmm);
}

static skein_status tree_params(const skein_sum_opts *o, skein_tree_params *p)
{
    if (o->mode != SKEIN_SUM_FAST && o->mode != SKEIN_SUM_AUTO)
        return SKEIN_ERR_ARG;
    return skein_tree_params_from_tol(o->tol, p);
}

skein_status skein_sum_stokeslet(const skein_sum_opts *o, size_t nt, const double *tx,
                                 const double *ty, const double *tz, size_t ns,
                                 const double *sx, const double *sy, const double *sz,
                                 const double *fx, const double *fy, const double *fz,
                                 double mu, double *ux, double *uy, double *uz)
{
    skein_tree_params p;
    skein_status st;
    if (!skein_sum_uses_tree(o, nt, ns))
        return skein_stokeslet_sum(nt, tx, ty, tz, ns, sx, sy, sz, fx, fy, fz, mu, ux, uy, uz);
    if (o->fmm)
        return skein_fmm_stokeslet_sum(o->fmm, o->mem, o->bytes, nt, tx, ty, tz, ns, sx, sy, sz,
                                       fx, fy, fz, mu, ux, uy, uz);
    st = tree_params(o, &p);
    if (st != SKEIN_OK)
        return st;
    return skein_tree_stokeslet_sum(&p, o->mem, o->bytes, nt, tx, ty, tz, ns, sx, sy, sz, fx,
                                    fy, fz, mu, ux, uy, uz);
}

int skein_sum_one_fmm_pass(const skein_sum_opts *o, size_t nt1, size_t nt2, size_t ns)
{
    return o && o->fmm && skein_sum_uses_tree(o, nt1, ns) && skein_sum_uses_tree(o, nt2, ns);
}

skein_status skein_sum_stokeslet2(const skein_sum_opts *o, size_t nt1, const double *tx,
                                  const double *ty, const double *tz, size_t nt2,
                                  const double *t2x, const double *t2y, const double *t2z,
                                  size_t ns, const double *sx, const double *sy,
                                  const double *sz, const double *fx, const double *fy,
                                  const double *fz, double mu, double *ux, double *uy,
                                  double *uz, double *u2x, double *u2y, double *u2z)
{
    skein_status st;
    if (skein_sum_one_fmm_pass(o, nt1, nt2, ns))
        return skein_fmm_stokeslet_sum2(o->fmm, o->mem, o->bytes, nt1, tx, ty, tz, nt2, t2x, t2y,
                                        t2z, ns, sx, sy, sz, fx, fy, fz, mu, ux, uy, uz, u2x,
                                        u2y, u2z);
    st = skein_sum_stokeslet(o, nt1, tx, ty, tz, ns, sx, sy, sz, fx, fy, fz, mu, ux, uy, uz);
    if (st == SKEIN_OK && nt2)
        st = skein_sum_stokeslet(o, nt2, t2x, t2y, t2z, ns, sx, sy, sz, fx, fy, fz, mu, u2x, u2y,
                                 u2z);
    return st;
}

skein_status skein_sum_stresslet(const skein_sum_opts *o, size_t nt, const double *tx,
                                 const double *ty, const double *tz, size_t ns,
                                 const double *sx, const double *sy, const double *sz,
                                 const double *qx, const double *qy, const double *qz,
                                 const double *nwx, const double *nwy, const double *nwz,
                                 const double *cx, const double *cy, const double *cz,
                                 double *ux, double *uy, double *uz)
{
    skein_tree_params p;
    skein_status st;
    if (!uses_fast(o, nt, ns, 0))
        return skein_stresslet_sum(nt, tx, ty, tz, ns, sx, sy, sz, qx, qy, qz, nwx, nwy, nwz, cx,
                                   cy, cz, ux, uy, uz);
    st = tree_params(o, &p);
    if (st != SKEIN_OK)
        return st;
    return skein_tree_stresslet_sum(&p, o->mem, o->bytes, nt, tx, ty, tz, ns, sx, sy, sz, qx,
                                    qy, qz, nwx, nwy, nwz, cx, cy, cz, ux, uy, uz);
}
