#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "wall_cfg.h"
#include "profile.h"

void skein_tool_wall_free(skein_tool_wall *w)
{
    free(w->geom);
    free(w->solver);
    free(w->work);
    free(w->dense);
    free(w->qx);
    free(w->qy);
    free(w->qz);
    memset(w, 0, sizeof *w);
}

int skein_tool_wall_geometry(const skein_cfg *cfg, double scale, skein_wall_geom *g, char *err,
                             size_t errlen)
{
    const skein_cfg_periphery *p = &cfg->periphery;
    double off = scale, ratio = 2.0;
    int nr, na;
    skein_status st;
    long nodes = p->nodes;
    if (p->shape == SKEIN_CFG_SHAPE_SPHERE) {
        ratio = 2.0;
    } else if (p->shape == SKEIN_CFG_SHAPE_SPHEROID) {
        ratio = skein_wall_meridian_ratio_spheroid(p->axes[0], p->axes[1]);
    } else if (p->shape == SKEIN_CFG_SHAPE_ELLIPSOID) {
        ratio = skein_wall_meridian_ratio_spheroid(p->axes[0], sqrt(p->axes[1] * p->axes[2]));
    }
    if (p->shape == SKEIN_CFG_SHAPE_REVOLUTION) {
        static const char *const names[2] = {"x", "r"};
        char path[SKEIN_CFG_PATH_MAX + 64];
        double *cols[2];
        size_t np;
        int rc;
        if (!p->profile[0]) {
            snprintf(err, errlen, "%s: [periphery] shape = revolution needs a profile file", cfg->path);
            return 2;
        }
        skein_cfg_resolve_path(cfg, p->profile, path, sizeof path);
        rc = skein_tool_csv_read(path, 2, names, cols, &np, NULL, err, errlen);
        if (rc)
            return rc;
        ratio = skein_wall_meridian_ratio_profile(np, cols[0], cols[1]);
        st = skein_wall_ring_grid_ratio(nodes, ratio, &nr, &na);
        if (st == SKEIN_OK)
            st = skein_wall_geom_revolution(g, np, cols[0], cols[1], off, nr, na);
        skein_tool_csv_free(2, cols, NULL);
        if (st != SKEIN_OK) {
            snprintf(err, errlen, "%s: profile: %s (needs >= 4 samples from pole to pole, r = 0 at both "
                     "ends and > 0 between, at most %d samples)", path, skein_status_str(st),
                     SKEIN_WALL_MAX_PROFILE);
            return 2;
        }
        return 0;
    }
    st = skein_wall_ring_grid_ratio(nodes, ratio, &nr, &na);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: [periphery] nodes = %ld: %s (ring grid limits: %d rings, %d azimuths, "
                 "%d nodes in this build)", cfg->path, nodes, skein_status_str(st), SKEIN_WALL_MAX_RINGS,
                 SKEIN_WALL_MAX_AZIMUTH, SKEIN_MAX_WALL_NODES);
        return 2;
    }
    if (p->shape == SKEIN_CFG_SHAPE_SPHERE)
        st = skein_wall_geom_sphere(g, off * p->radius, nr, na);
    else if (p->shape == SKEIN_CFG_SHAPE_SPHEROID)
        st = skein_wall_geom_spheroid(g, off * p->axes[0], off * p->axes[1], nr, na);
    else
        st = skein_wall_geom_ellipsoid(g, off * p->axes[0], off * p->axes[1], off * p->axes[2], nr, na);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: [periphery]: %s", cfg->path, skein_status_str(st));
        return 2;
    }
    return 0;
}

int skein_tool_wall_prepare(const skein_cfg *cfg, skein_tool_wall *w, char *err, size_t errlen)
{
    int rc;
    skein_status st;
    int method = SKEIN_WALL_AUTO;
    memset(w, 0, sizeof *w);
    if (cfg->periphery.shape == SKEIN_CFG_SHAPE_NONE)
        return 0;
    w->present = 1;
    w->geom = malloc(sizeof *w->geom);
    w->solver = malloc(sizeof *w->solver);
    w->work = malloc(sizeof *w->work);
    w->qx = malloc(SKEIN_MAX_WALL_NODES * sizeof *w->qx);
    w->qy = malloc(SKEIN_MAX_WALL_NODES * sizeof *w->qy);
    w->qz = malloc(SKEIN_MAX_WALL_NODES * sizeof *w->qz);
    if (!w->geom || !w->solver || !w->work || !w->qx || !w->qy || !w->qz) {
        snprintf(err, errlen, "out of memory for the wall solver");
        return 1;
    }
    rc = skein_tool_wall_geometry(cfg, cfg->periphery.offset, w->geom, err, errlen);
    if (rc)
        return rc;
    if (!w->geom->axisymmetric && w->geom->n <= SKEIN_MAX_DENSE_WALL_NODES) {
        w->dense = malloc(sizeof *w->dense);  /* only the pages of 9 n^2 doubles get touched */
        if (w->dense)
            method = SKEIN_WALL_DENSE;
    }
    st = skein_wall_setup(w->solver, w->geom, method, w->dense, w->work);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: wall solver setup failed: %s", cfg->path, skein_status_str(st));
        return 1;
    }
    return 0;
}

