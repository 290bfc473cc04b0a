/* skein_status: every fallible call in skein returns one of these.
 * 0 is success, every error is negative. The list is an X-macro so the enum and
 * skein_status_str() can never drift apart. Append new codes at the end of a
 * group; never renumber (checkpoints and scripts may record the numbers). */
#ifndef SKEIN_STATUS_H
#define SKEIN_STATUS_H

#define SKEIN_STATUS_LIST(X)                                                          \
    X(SKEIN_OK,               0,  "ok")                                               \
    X(SKEIN_ERR_ARG,         -1,  "invalid argument (NULL pointer or bad value)")     \
    X(SKEIN_ERR_LIMIT,       -2,  "count exceeds a compile-time maximum (see skein info)") \
    X(SKEIN_ERR_STATE,       -3,  "object used in the wrong lifecycle state")         \
    X(SKEIN_ERR_UNSUPPORTED, -4,  "feature not supported by this build or shape")     \
    X(SKEIN_ERR_SINGULAR,    -10, "singular or ill-conditioned matrix")               \
    X(SKEIN_ERR_NO_CONVERGENCE, -11, "iterative solver did not converge")            \
    X(SKEIN_ERR_NAN,         -12, "non-finite value (NaN or Inf) in the state")        \
    X(SKEIN_ERR_DT_MIN,      -13, "time step fell below dt_min")                      \
    X(SKEIN_ERR_GEOMETRY,    -20, "geometry error (point outside the cell, anchors do not fit, bad surface)") \
    X(SKEIN_ERR_IO,          -30, "input/output error")                               \
    X(SKEIN_ERR_FORMAT,      -31, "malformed or incompatible data format")            \
    X(SKEIN_ERR_CHECKSUM,    -32, "checksum mismatch (corrupt data)")                 \
    X(SKEIN_ERR_PORT,        -40, "platform layer failure (threads)")

typedef enum skein_status {
#define SKEIN_STATUS_ENUM_(name, value, text) name = value,
    SKEIN_STATUS_LIST(SKEIN_STATUS_ENUM_)
#undef SKEIN_STATUS_ENUM_
    SKEIN_STATUS_END_ = 1
} skein_status;

/* Human-readable text for a status; never NULL (unknown codes give a generic text). */
const char *skein_status_str(skein_status s);

/* The enum identifier as a string ("SKEIN_ERR_ARG"); never NULL. */
const char *skein_status_name(skein_status s);

#endif
