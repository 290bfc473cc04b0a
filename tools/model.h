/* A model that `skein run` can drive (tools/run.c owns the loop, output directory,
 * series.csv, frames numbering, progress, signals and checkpoints; a model owns physics).
 * Models: tools/model_cell.c (discrete fibers coupled by the flow; also point forces only) and
 * tools/model_carpet.c (active carpet). All functions return 0 on success; create returns
 * 2 for bad input (message in err) and 1 for runtime failure. step returns a skein_status;
 * on failure err says what and where ("step 120, t = 1.2, fiber 17: tension is NaN"). */
#ifndef SKEIN_TOOLS_MODEL_H
#define SKEIN_TOOLS_MODEL_H

#include <stddef.h>
#include "skein.h"
#include "config.h"

/* Columns every model's series begins with (after step,t,dt written by run.c): the model's
 * energy, named for what it is (fibers: `energy`, the elastic bending energy; carpet:
 * `kinetic_energy`), then SKEIN_SERIES_FLOW; a model writes nan for those that do not apply,
 * then may append its own columns (docs/outputs.md lists them all with units). */
#define SKEIN_SERIES_FLOW "omega_x,omega_y,omega_z,phi_deg,max_speed,length_error,gmres_iters"
#define SKEIN_SERIES_COMMON "energy," SKEIN_SERIES_FLOW

typedef struct skein_model_ops {
    const char *name;
    int (*create)(const skein_cfg *cfg, void **self, char *err, size_t errlen);
    void (*destroy)(void *self);                                   /* accepts NULL */
    skein_status (*step)(void *self, double t_stop, char *err, size_t errlen); /* one accepted step, never past t_stop */
    double (*time)(const void *self);
    double (*dt)(const void *self);                                /* dt of the next step */
    long (*steps)(const void *self);                               /* accepted steps so far */
    const char *(*series_header)(const void *self);                /* SKEIN_SERIES_COMMON[,extra...] */
    int (*series_row)(void *self, char *buf, size_t len);          /* values for the header, %.17g, comma-separated */
    int (*write_frame)(void *self, const char *frames_dir, long index, char *err, size_t errlen);
    int (*write_static)(void *self, const char *dir, char *err, size_t errlen); /* wall.vtp etc. once per run; may be NULL */
    size_t (*state_bytes)(const void *self);                       /* checkpoint payload size */
    int (*save_state)(const void *self, unsigned char *buf, size_t len);
    int (*load_state)(void *self, const unsigned char *buf, size_t len);
    /* velocity of the current state's flow at n points (may be NULL: `sample` unsupported).
     * Returns 0, 2 for a point outside the cell (*bad = its index, message in err), 1 on
     * failure. */
    int (*sample)(void *self, size_t n, const double *x, const double *y, const double *z,
                  double *ux, double *uy, double *uz, long *bad, char *err, size_t errlen);
} skein_model_ops;

/* The model that runs cfg (tools/models.c). */
const skein_model_ops *skein_tool_model_for(const skein_cfg *cfg);

extern const skein_model_ops skein_model_cell;   /* fibers + point forces + wall (model_cell.c) */
extern const skein_model_ops skein_model_carpet;

/* The kernel parameters of a [carpet] config (tools/model_carpet.c): [periphery] shape and
 * axes, [fluid] viscosity, the [carpet] and [nucleus] keys, [run] dt and seed. Node counts
 * go to the nearest ring grid (2 r^2 nodes). 0, or 2 with a message (no closed wall, a count
 * above the build's maximum, restoring x dt >= 2). */
int skein_tool_carpet_params(const skein_cfg *cfg, skein_carpet_params *p, char *err, size_t errlen);

#endif
