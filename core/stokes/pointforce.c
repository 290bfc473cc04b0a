/* Point forces and torques: singular Stokeslets and rotlets with time windows. */
#include "skein_config.h"
#include "skein_stokes.h"

int skein_point_force_active(const skein_point_force *pf, double t)
{
    return pf && t >= pf->t_start && t < pf->t_end;
}

skein_status skein_point_force_velocity(size_t npf, const skein_point_force *pf, double t,
                                        double mu, size_t nt, const double *tx,
                                        const double *ty, const double *tz, double *ux,
                                        double *uy, double *uz)
{
    size_t k;
    if (npf > (size_t)SKEIN_MAX_POINT_FORCES)
        return SKEIN_ERR_LIMIT;
    if (!(mu > 0.0) || (npf > 0 && !pf))
        return SKEIN_ERR_ARG;
    if (nt > 0 && (!tx || !ty || !tz || !ux || !uy || !uz))
        return SKEIN_ERR_ARG;
    for (k = 0; k < npf; k++) {
        const skein_point_force *p = &pf[k];
        skein_status st;
        if (!skein_point_force_active(p, t))
            continue;
        if (p->force[0] != 0.0 || p->force[1] != 0.0 || p->force[2] != 0.0) {
            st = skein_stokeslet_sum(nt, tx, ty, tz, 1, &p->position[0], &p->position[1],
                                     &p->position[2], &p->force[0], &p->force[1],
                                     &p->force[2], mu, ux, uy, uz);
            if (st != SKEIN_OK)
                return st;
        }
        if (p->torque[0] != 0.0 || p->torque[1] != 0.0 || p->torque[2] != 0.0) {
            st = skein_rotlet_sum(nt, tx, ty, tz, 1, &p->position[0], &p->position[1],
                                  &p->position[2], &p->torque[0], &p->torque[1],
                                  &p->torque[2], mu, ux, uy, uz);
            if (st != SKEIN_OK)
                return st;
        }
    }
    return SKEIN_OK;
}

skein_status skein_point_force_total(size_t npf, const skein_point_force *pf, double t,
                                     double total_force[3])
{
    size_t k;
    if (!total_force || (npf > 0 && !pf))
        return SKEIN_ERR_ARG;
    if (npf > (size_t)SKEIN_MAX_POINT_FORCES)
        return SKEIN_ERR_LIMIT;
    total_force[0] = total_force[1] = total_force[2] = 0.0;
    for (k = 0; k < npf; k++)
        if (skein_point_force_active(&pf[k], t)) {
            total_force[0] += pf[k].force[0];
            total_force[1] += pf[k].force[1];
            total_force[2] += pf[k].force[2];
        }
    return SKEIN_OK;
}
