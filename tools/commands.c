/* The command table and dispatcher of the `skein` driver. */
#include <stdio.h>
#include <string.h>
#include "skein_tools.h"
#include "config.h"
#include "skein.h"

static const char info_usage[] =
    "usage: skein info\n"
    "  Prints the version, the size preset, port and algebra backend this binary was built\n"
    "  with, every compile-time size and the memory footprint of the main objects.\n";
static const char help_usage[] =
    "usage: skein help [COMMAND | config]\n"
    "  Without argument: list the commands. `skein help config` lists every configuration\n"
    "  key with its type, default and allowed range.\n";

static const char run_usage[] =
    "usage: skein run CONFIG.ini [-o DIR] [-t THREADS] [--resume | --force] [--quiet] [--profile]\n"
    "  Runs the simulation CONFIG describes (fibers, point forces or the active carpet) and\n"
    "  writes DIR (default CONFIG without .ini plus .out): run.ini (resolved config),\n"
    "  series.csv (one row per output interval, step 0 first), frames/*.vtp, wall.vtp,\n"
    "  checkpoint.skc (from step 0 on) and log.txt. Ctrl-C writes a checkpoint; --resume\n"
    "  continues from it after checking it and series.csv (a run killed before its first\n"
    "  checkpoint starts over). DIR must be new or empty unless --resume or --force (which\n"
    "  first removes the files skein writes there).\n"
    "  -t THREADS overrides [run] threads (0 = all cores); results do not depend on it.\n"
    "  --profile writes DIR/profile.csv (region,calls,seconds,share,cycles,work,work_unit:\n"
    "  exclusive wall time of the Stokeslet sums, stresslet, wall solve, block build + LU,\n"
    "  GMRES, the step's own fiber work, I/O and the rest) and prints it as a table at the end.\n"
    "  Exit: 0 done, 1 numerical or I/O failure, 2 bad input, 128+signal when interrupted.\n";

static const char sample_usage[] =
    "usage: skein sample (CONFIG.ini | DIR) --points FILE.csv [-o OUT.csv]\n"
    "  Flow velocity at the points of FILE.csv (header x,y,z) for the t = 0 state of CONFIG,\n"
    "  or for the latest checkpoint of a run directory DIR (with DIR/run.ini): the fibers'\n"
    "  forces, point forces and torques (exact singular Stokeslets/rotlets) and the no-slip\n"
    "  wall's response; carpet configs give the carpet's flow. Writes x,y,z,ux,uy,uz (%.17g).\n"
    "  Every point must lie strictly inside the wall surface (offset x [periphery] surface);\n"
    "  a point outside is an error naming its line (exit 2).\n";

static const char track_usage[] =
    "usage: skein track detect STACK --radius R --threshold Q [--median] [--3d] [--channel C]\n"
    "                   [--pixel-size P] [--z-step Z] [--frame-interval T] -o spots.csv\n"
    "       skein track link spots.csv [--max-link D] [--gap-closing --max-gap-frames G\n"
    "                   --max-gap-distance D2] [--splitting D] [--merging D] [--linker lap|nn]\n"
    "                   [--alt-factor 1.05] [--percentile 0.9] [--min-spots N] [--min-frames N]\n"
    "                   [--frame-interval T] -o links.csv\n"
    "       skein track flow links.csv [--boundary points.csv --posterior X,Y] [--grid 5]\n"
    "                   [--min-vectors 30] [--grid-rule boxes|grow] [--interp-radius 5]\n"
    "                   [--window 0.75] [--bins 10] [--slab-side +1|-1] [--max-curl C]\n"
    "                   [--frame-interval T] -o DIR\n"
    "       skein track STACK [all of the above] [-t THREADS] -o DIR\n"
    "  The experimental pipeline (docs/tracking.md). STACK: an ImageJ TIFF (hyperstack XYCZT,\n"
    "  8/16/32-bit, either byte order) or a folder of TIFFs, one per frame, sorted by name;\n"
    "  calibration from the ImageJ metadata unless given. detect: TrackMate's DoG detector\n"
    "  (radius in physical units) on the max projection over z (--3d: in 3D), sub-pixel.\n"
    "  link: TrackMate's LAP tracker (max link 15 if not given, with a warning); spots from\n"
    "  any CSV with id, frame, x,y[,z] or position_x,... columns, or a TrackMate XML (expat;\n"
    "  invisible spots dropped). The frame interval travels as a '# frame_interval' line of\n"
    "  spots.csv and links.csv (or POSITION_T, or the XML's timeinterval). flow: the paper's\n"
    "  grid rule (boxes of --grid um kept with >= --min-vectors vectors; --grid-rule grow:\n"
    "  growing radius), the cell frame from an ellipse fit of the boundary (posterior end\n"
    "  given), theta per long-axis bin, handedness (sign of the rotation about the\n"
    "  posterior-pointing axis; slab on the +z or -z side; 0 if not resolved), max curl.\n"
    "  STACK: everything: spots, links, tracks, grid, bins CSV, summary.txt, tracks.xml\n"
    "  (TrackMate), projection.png, tracks.svg, field.svg. Exit 2 on bad input (message\n"
    "  names the file), 1 on runtime failure. -t: worker threads (0 = all cores); results do\n"
    "  not depend on it.\n";

static const char synth_usage[] =
    "usage: skein synth -o movie.tif [--boundary outline.csv] [--flow rotation|csv:FILE]\n"
    "                   [--phi DEG] [--omega W] [--cell A,B,C] [--slab D] [--slab-side +1|-1]\n"
    "                   [--tracers N] [--frames T] [--dt S] [--pixel-size P] [--psf-sigma S]\n"
    "                   [--noise SD] [--background B] [--amplitude A] [--z-slices NZ] [--seed N]\n"
    "  Synthetic microscopy: tracers advected in a cortical slab (depth D at the +z or -z\n"
    "  side) of an ellipsoidal cell (semi-axes um, x = long axis) by a rigid rotation w (rad/s)\n"
    "  about an axis in the x-y plane at phi degrees to the long axis (expected theta =\n"
    "  90 - phi) or by the sampled flow of a `skein sample` CSV (x,y,z,ux,uy,uz relative to the\n"
    "  cell centre); Gaussian PSF, background and noise; a 16-bit ImageJ hyperstack with pixel\n"
    "  size and frame interval. Defaults: cell 60,30,30, slab 12, 150 tracers, 20 frames,\n"
    "  dt 4 s, pixel 0.5 um, PSF sigma 0.7 um, w 0.005. --boundary writes the cell outline\n"
    "  for `skein track --boundary` (its first line names the posterior point).\n";

static const char analyze_usage[] =
    "usage: skein analyze DIR [--grid NT NP] [--width W] [--threshold F] [--fd-points M]\n"
    "                     [--fit-from T | --fit-below DEG] [--fit-offset] [--fit-defects]\n"
    "                     [--plateau-window W]\n"
    "                     [--plateau-rtol R] [--slab-normal X Y Z] [--slab-thickness T]\n"
    "                     [--slab-depth D] [--slab-window F] [--no-vtp] [--quiet] [-o OUTDIR]\n"
    "       skein analyze DIR --flow-csv FLOW.csv [slab options]\n"
    "  Reads a fiber run directory (run.ini, series.csv, frames/fibers_*.vtp, frames/flow_*.vtp)\n"
    "  and writes DIR/analysis.csv (per frame: energy spectral and 2nd-order FD, phi from the\n"
    "  defect pair and from the flow, defects and their indices, |p| statistics, Hodge split,\n"
    "  cortical-slab mean |v_x| |v_y| |v_z|), DIR/analysis_summary.txt (steady state, fit of\n"
    "  phi(t) = phi0 exp(-(t - T)/lambda) [+ offset] with standard errors, handedness),\n"
    "  DIR/frames/polarity_*.vtp and energy.svg (pN um), phi.svg (deg), omega.svg (rad/s); -o\n"
    "  OUTDIR writes all of these there instead of into DIR. Defaults: grid 32 x 64,\n"
    "  width 1.5 x the mean anchor spacing, threshold 0.5 (x max |p|), 33 FD points, plateau\n"
    "  window 1/4 of the run with rtol 0.01, slab normal z, thickness 0.2 c, window 0.75.\n"
    "  --flow-csv: only the rigid fit and the slab statistics of the samples in FLOW.csv\n"
    "  (x,y,z,ux,uy,uz as skein sample writes), printed as key = value; the shape from DIR.\n"
    "  See docs/analysis.md. Exit: 0 ok, 1 write failure, 2 bad directory or files.\n";

static const char perturb_usage[] =
    "usage: skein perturb DIR --aspect AR -o NEW.ini\n"
    "  From the last checkpoint of a sphere run DIR (checkpoint.skc, run.ini, series.csv):\n"
    "  the prolate spheroid with the sphere's surface area and a/b = AR (AR >= 1), its long axis\n"
    "  perpendicular to the current rotation axis (last omega of series.csv), every anchor\n"
    "  moved by the equal-area map, every fiber rotated rigidly so it is clamped along the new\n"
    "  inward normal, everything in the frame where x is the long axis and the rotation axis\n"
    "  is z (phi = 90 deg). Writes NEW.ini (the run's config with [periphery] shape = spheroid,\n"
    "  axes, [fibers] count = 0 and initial_state) and NEW.skc next to it. Prints the closest\n"
    "  approach of two fibers (node to node: a crossing between nodes can be missed by up to\n"
    "  half the node spacing) when below 4 fiber diameters, and warns when they overlap (below\n"
    "  one diameter: the flow between them is then the RPY-regularised close-pair kernel, and\n"
    "  [fibers] steric_strength can push them apart).\n"
    "  See docs/analysis.md.\n"
    "  Exit: 0 ok, 1 write failure, 2 bad arguments or run directory.\n";

const skein_cmd skein_tool_commands[] = {
    {"run", skein_cmd_run, "run a simulation from a config file", run_usage},
    {"sample", skein_cmd_sample, "flow velocity at given points (t = 0 or a run's checkpoint)", sample_usage},
    {"track", skein_cmd_track, "tracer tracking pipeline: detect, link, flow statistics", track_usage},
    {"synth", skein_cmd_synth, "synthetic tracer movie from a known flow", synth_usage},
    {"analyze", skein_cmd_analyze, "measures of a fiber run: energy, polarity defects, phi, slab flow, fits", analyze_usage},
    {"perturb", skein_cmd_perturb, "sphere run -> equal-area prolate spheroid start (the paper's protocol)", perturb_usage},
    {"info", skein_cmd_info, "build info, compile-time sizes and memory footprint", info_usage},
    {"help", skein_cmd_help, "help on commands and configuration keys", help_usage},
    {0, 0, 0, 0}
};

int skein_tool_wants_help(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help"))
            return 1;
    return 0;
}

int skein_tool_print_usage(const char *command, FILE *to)
{
    const skein_cmd *c;
    for (c = skein_tool_commands; c->name; c++)
        if (!strcmp(c->name, command)) {
            fputs(c->usage, to);
            return 0;
        }
    return -1;
}

static void list_commands(FILE *to)
{
    const skein_cmd *c;
    fputs("usage: skein COMMAND [options]   (skein help COMMAND, or COMMAND --help)\n\ncommands:\n", to);
    for (c = skein_tool_commands; c->name; c++)
        fprintf(to, "  %-10s %s\n", c->name, c->summary);
}

int skein_cmd_help(int argc, char **argv)
{
    if (argc < 2) {
        list_commands(stdout);
        return SKEIN_EXIT_OK;
    }
    if (!strcmp(argv[1], "config")) {
        skein_cfg_print_keys(stdout);
        return SKEIN_EXIT_OK;
    }
    if (skein_tool_print_usage(argv[1], stdout) == 0)
        return SKEIN_EXIT_OK;
    fprintf(stderr, "skein help: unknown topic '%s'\n", argv[1]);
    list_commands(stderr);
    return SKEIN_EXIT_USAGE;
}

int skein_tool_main(int argc, char **argv)
{
    const skein_cmd *c;
    if (argc < 2) {
        list_commands(stderr);
        return SKEIN_EXIT_USAGE;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
        list_commands(stdout);
        return SKEIN_EXIT_OK;
    }
    if (!strcmp(argv[1], "--version")) {
        /* one line, as scripts expect; `skein info` has the sizes and footprint */
        const skein_build_info_t *b = skein_build_info();
        printf("skein %s (preset %s, port %s, algebra %s)\n", b->version, b->preset, b->port, b->linalg);
        return SKEIN_EXIT_OK;
    }
    for (c = skein_tool_commands; c->name; c++)
        if (!strcmp(c->name, argv[1])) {
            if (skein_tool_wants_help(argc - 1, argv + 1)) {
                fputs(c->usage, stdout);
                return SKEIN_EXIT_OK;
            }
            return c->fn(argc - 1, argv + 1);
        }
    fprintf(stderr, "skein: unknown command '%s'\n", argv[1]);
    list_commands(stderr);
    return SKEIN_EXIT_USAGE;
}
