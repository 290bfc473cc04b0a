/* stresslet_term.h (internal to libskein): one double-layer term of skein_stresslet_sum, so
 * that every sum of this kernel (the direct one, the wall's coarse rings) performs the same
 * operations: r = (dx, dy, dz) = target - source, q the source's density less the target's
 * subtracted one, n its normal times weight; adds r (r.q)(r.n) / |r|^5 into lane k of the
 * partials v (the caller scales the totals by -3 / (4 pi)). r = 0 adds 0 (lanes.h). */
#ifndef SKEIN_STRESSLET_TERM_H
#define SKEIN_STRESSLET_TERM_H

#include <math.h>
#include "../base/lanes.h"

#define SKEIN_STRESSLET_SCALE (-3.0 / (4.0 * 3.14159265358979323846))

static inline void skein_stresslet_term(double dx, double dy, double dz, double qx, double qy,
                                        double qz, double nx, double ny, double nz, int k,
                                        double *vx, double *vy, double *vz)
{
    const double inv = skein_lanes_inv_r(fma(dz, dz, fma(dy, dy, dx * dx)));
    const double inv2 = inv * inv;
    const double rq = fma(dz, qz, fma(dy, qy, dx * qx));
    const double rn = fma(dz, nz, fma(dy, ny, dx * nx));
    const double s = rq * rn * (inv2 * inv2 * inv);
    vx[k] = fma(dx, s, vx[k]);
    vy[k] = fma(dy, s, vy[k]);
    vz[k] = fma(dz, s, vz[k]);
}

#endif
