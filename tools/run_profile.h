/* run_profile.h: `skein run --profile`. A trace hook (port/skein_port.h) that charges the
 * wall time between consecutive trace events to the innermost open region (exclusive time:
 * a GMRES row excludes the Stokeslet sums its matrix-vector products call), so the rows,
 * with "rest" for time outside every region, add up to the run's wall time. */
#ifndef SKEIN_RUN_PROFILE_H
#define SKEIN_RUN_PROFILE_H

#include <stdio.h>

/* Install the hook and start the clock (CLOCK_MONOTONIC; the port's cycle counter is kept
 * alongside). Call from the thread that runs the model. */
void skein_tool_profile_start(void);

/* Remove the hook; write DIR/profile.csv (region,calls,seconds,share,cycles,work,work_unit;
 * rows by exclusive time, then rest and total) and, unless table is NULL, a short table.
 * Returns 0, or -1 if the file cannot be written (message in err). */
int skein_tool_profile_finish(const char *dir, FILE *table, char *err, size_t errn);

#endif
