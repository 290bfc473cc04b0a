/* Tracking pipeline, linking: TrackMate 6.0.1 golden link sets (exact), TrackMate 3.4.2
 * FakeTracks links, crossing particles, a closed one-frame gap, TrackMate's segment rules
 * (splitting, merging, the "no link" cost), the nearest-neighbour linker, bad input. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_track.h"
#include "skein_test.h"
#include "track_io.h"
#include "trackmate_xml.h"

static skein_track_link_ws ws;
static skein_track_link links[4096];
static skein_track_spot spots[4096];

#define DATA "../shared/data/trackmate-golden/"

static int file_exists(const char *p)
{
    FILE *f = fopen(p, "r");
    if (f)
        fclose(f);
    return f != NULL;
}

/* Golden edges as (source id, target id) pairs; returns count. */
static long read_edges(const char *path, long *src, long *dst, long max)
{
    skein_tool_tcsv t;
    char err[512];
    long i, n = 0;
    int cs, ct;
    skein_test_allow_heap(1);
    assert_int_equal(skein_tool_tcsv_read(path, &t, err, sizeof err), 0);
    cs = skein_tool_tcsv_col(&t, "spot_source_id|SPOT_SOURCE_ID|source_id");
    ct = skein_tool_tcsv_col(&t, "spot_target_id|SPOT_TARGET_ID|target_id");
    assert_true(cs >= 0 && ct >= 0);
    for (i = 0; i < t.nrow && n < max; i++, n++) {
        src[n] = (long)t.v[i * t.ncol + cs];
        dst[n] = (long)t.v[i * t.ncol + ct];
    }
    skein_tool_tcsv_free(&t);
    skein_test_allow_heap(0);
    return n;
}

static long load_spots(const char *path)
{
    skein_track_spot *s;
    long n;
    char err[512];
    skein_test_allow_heap(1);
    assert_int_equal(skein_tool_read_spots(path, &s, &n, NULL, NULL, err, sizeof err), 0);
    assert_true(n <= 4096);
    memcpy(spots, s, (size_t)n * sizeof *s);
    free(s);
    skein_test_allow_heap(0);
    return n;
}

/* Number of golden edges found among ours (either orientation is not accepted: TrackMate
 * edges go forward in time, as ours). */
static long count_matches(const long *gs, const long *gt, long ng, long nl)
{
    long i, k, m = 0;
    for (i = 0; i < ng; i++)
        for (k = 0; k < nl; k++)
            if (spots[links[k].source].id == gs[i] && spots[links[k].target].id == gt[i]) {
                m++;
                break;
            }
    return m;
}

static void golden_case(const char *name, int gap, int split, int merge)
{
    char sp[512], ep[512];
    static long gs[4096], gt[4096];
    long n, ng, nl, m;
    skein_track_link_params p;
    snprintf(sp, sizeof sp, DATA "trackmate_tracks_%s_spots.csv", name);
    snprintf(ep, sizeof ep, DATA "trackmate_tracks_%s_edges.csv", name);
    n = load_spots(sp);
    ng = read_edges(ep, gs, gt, 4096);
    skein_track_link_params_default(&p);
    p.max_link = 15;
    p.gap_closing = gap;
    p.max_gap_frames = 2;
    p.max_gap_distance = 15;
    p.splitting = split;
    p.splitting_distance = 15;
    p.merging = merge;
    p.merging_distance = 15;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    m = count_matches(gs, gt, ng, nl);
    print_message("golden %-22s spots %ld  TrackMate edges %ld  ours %ld  common %ld\n", name, n,
                  ng, nl, m);
    assert_int_equal(nl, ng);
    assert_int_equal(m, ng);
}

static void golden_trackmate6_link_sets(void **state)
{
    (void)state;
    if (!file_exists(DATA "trackmate_tracks_with_gap_closing_spots.csv")) {
        print_message("SKIP: ../shared/data/trackmate-golden not found (run from the repo root "
                      "with shared/ beside it)\n");
        skip();
    }
    golden_case("without_gap_closing", 0, 0, 0);
    golden_case("with_gap_closing", 1, 0, 0);
    golden_case("with_splitting", 1, 1, 0);
    golden_case("with_merging", 1, 0, 1);
    golden_case("with_splitting_merging", 1, 1, 1);
}


/* TrackMate 3.4.2 on the FakeTracks movie: spots and edges of its XML files, our LAP with
 * the same settings; edges compared as unordered pairs of ids. */
static void faketracks_case(const char *xml, int gap, int split, int merge)
{
    skein_track_spot *tm;
    long *es, *ed, ntm, ne, nl, i, k, common = 0;
    char err[512];
    skein_track_link_params p;
    skein_test_allow_heap(1);
    assert_int_equal(skein_tool_read_trackmate_xml(xml, &tm, &ntm, &es, &ed, &ne, NULL, err, sizeof err), 0);
    skein_test_allow_heap(0);
    assert_true(ntm <= 4096);
    memcpy(spots, tm, (size_t)ntm * sizeof *tm);
    skein_track_link_params_default(&p);
    p.gap_closing = gap;
    p.splitting = split;
    p.merging = merge;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, ntm, &ws, links, 4096, &nl));
    for (i = 0; i < ne; i++)
        for (k = 0; k < nl; k++) {
            long a = spots[links[k].source].id, b = spots[links[k].target].id;
            if ((a == es[i] && b == ed[i]) || (a == ed[i] && b == es[i])) {
                common++;
                break;
            }
        }
    print_message("TrackMate 3.4.2 %s: %ld spots, TrackMate %ld edges, ours %ld, common %ld\n",
                  strrchr(xml, '/') + 1, ntm, ne, nl, common);
    assert_int_equal(nl, ne);
    assert_int_equal(common, ne);
    skein_test_allow_heap(1);
    free(tm);
    free(es);
    free(ed);
    skein_test_allow_heap(0);
}

static void faketracks_trackmate342_links(void **state)
{
    (void)state;
    if (!file_exists("../shared/data/faketracks/trackmate_dog_r5_t5_simplelap.xml")) {
        print_message("SKIP: ../shared/data/faketracks not found\n");
        skip();
    }
    faketracks_case("../shared/data/faketracks/trackmate_dog_r5_t5_simplelap.xml", 1, 0, 0);
    faketracks_case("../shared/data/faketracks/trackmate_dog_r2.5_t4_lap_splitmerge.xml", 1, 1, 1);
}

static long add_spot(long n, long id, int frame, double x, double y)
{
    spots[n].id = id;
    spots[n].frame = frame;
    spots[n].x = x;
    spots[n].y = y;
    spots[n].z = 0;
    spots[n].quality = 1;
    return n + 1;
}

static int has_link(long nl, long a, long b)
{
    long k;
    for (k = 0; k < nl; k++)
        if (spots[links[k].source].id == a && spots[links[k].target].id == b)
            return 1;
    return 0;
}

/* Two particles cross in an X, 0.3 apart at the crossing. The global assignment keeps both
 * identities (total cost 4 against 4.18 for the swap); the greedy nearest-neighbour linker
 * takes the cheapest pair first (1.49) and swaps them. */
static void crossing_particles(void **state)
{
    long n = 0, nl, f;
    skein_track_link_params p;
    (void)state;
    for (f = 0; f <= 10; f++) {
        n = add_spot(n, 100 + f, (int)f, (double)f, (double)f);
        n = add_spot(n, 200 + f, (int)f, f + 0.3, 10.0 - f);
    }
    skein_track_link_params_default(&p);
    p.max_link = 3;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 20);
    for (f = 0; f < 10; f++) {
        assert_true(has_link(nl, 100 + f, 101 + f));
        assert_true(has_link(nl, 200 + f, 201 + f));
    }
    assert_int_equal(links[0].track, 0);
    for (f = 0; f < nl; f++)
        assert_int_equal(links[f].track, spots[links[f].source].id < 200 ? 0 : 1);
    SKEIN_ASSERT_OK(skein_track_nn_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 20);
    assert_true(has_link(nl, 205, 106)); /* the swap at the crossing */
    assert_true(has_link(nl, 105, 206));
}

/* A particle missing in frame 5: two segments without gap closing, one track with it. */
static void one_frame_gap_closed(void **state)
{
    long n = 0, nl, f;
    skein_track_link_params p;
    (void)state;
    for (f = 0; f < 10; f++)
        if (f != 5)
            n = add_spot(n, f, (int)f, 2.0 * f, 1.0 + 0.1 * f);
    n = add_spot(n, 50, 0, 80, 80); /* a distant lone spot */
    skein_track_link_params_default(&p);
    p.max_link = 5;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 7);
    assert_false(has_link(nl, 4, 6));
    p.gap_closing = 1;
    p.max_gap_frames = 2;
    p.max_gap_distance = 5;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 8);
    assert_true(has_link(nl, 4, 6));
    for (f = 0; f < nl; f++) {
        assert_int_equal(links[f].track, 0);
        if (spots[links[f].source].id == 4)
            SKEIN_ASSERT_NEAR(links[f].cost, 16.0 + 0.04, 1e-12);
    }
    /* two missing frames: frame difference 3 (distance 6) exceeds max_gap_frames = 2
     * (TrackMate's MAX_FRAME_GAP bounds the frame difference, 1 missing frame per unit - 1) */
    p.max_gap_frames = 2;
    p.max_gap_distance = 7;
    n = 0;
    for (f = 0; f < 10; f++)
        if (f != 5 && f != 6)
            n = add_spot(n, f, (int)f, 2.0 * f, 1.0);
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_false(has_link(nl, 4, 7));
    p.max_gap_frames = 3;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_true(has_link(nl, 4, 7));
}

/* TrackMate's segment rules: splitting links a middle point to a segment start one frame
 * later, merging a segment end to a middle point one frame later; the segment "no link"
 * cost is 1.05 x the 90th percentile of all segment candidate costs. */
static void segment_rules(void **state)
{
    long n = 0, nl, f;
    skein_track_link_params p;
    (void)state;
    /* main segment 0..8 along x; a branch starting at frame 4 next to the frame-3 spot */
    for (f = 0; f < 9; f++)
        n = add_spot(n, f, (int)f, 3.0 * f, 0.0);
    for (f = 4; f < 9; f++)
        n = add_spot(n, 100 + f, (int)f, 9.0 + 0.5 * (f - 3), 4.0 + 3.0 * (f - 4));
    skein_track_link_params_default(&p);
    p.max_link = 3.5;
    p.gap_closing = 1;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 12);
    assert_false(has_link(nl, 3, 104));
    p.splitting = 1;
    p.splitting_distance = 5;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 13);
    assert_true(has_link(nl, 3, 104));
    /* reversed in time: the branch ends at frame 4 next to the frame-5 spot -> merging */
    n = 0;
    for (f = 0; f < 9; f++)
        n = add_spot(n, f, (int)f, 3.0 * f, 0.0);
    for (f = 0; f < 5; f++)
        n = add_spot(n, 100 + f, (int)f, 15.0 - 0.5 * (4 - f), 4.0 + 3.0 * (4 - f));
    p.splitting = 0;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_false(has_link(nl, 104, 5));
    p.merging = 1;
    p.merging_distance = 5;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_true(has_link(nl, 104, 5));
    for (f = 0; f < nl; f++)
        assert_int_equal(links[f].track, 0);
    /* percentile rule: ten gaps of cost 1 and one of cost 12.25 (within the max distance):
     * alt = 1.05 x p90 = 1.05, so the expensive gap stays open. */
    n = 0;
    for (f = 0; f < 11; f++) {
        double y = 100.0 * f, jump = f < 10 ? 1.0 : 3.5;
        n = add_spot(n, 1000 + 10 * f, 0, 0.0, y);
        n = add_spot(n, 1001 + 10 * f, 1, 0.5, y);
        n = add_spot(n, 1002 + 10 * f, 3, 0.5 + jump, y);
        n = add_spot(n, 1003 + 10 * f, 4, 1.0 + jump, y);
    }
    skein_track_link_params_default(&p);
    p.max_link = 2;
    p.gap_closing = 1;
    p.max_gap_distance = 15;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    for (f = 0; f < 10; f++)
        assert_true(has_link(nl, 1001 + 10 * f, 1002 + 10 * f));
    assert_false(has_link(nl, 1101, 1102));
    assert_int_equal(nl, 22 + 10);
    /* with percentile 1 the alternative cost is 1.05 x 12.25 and it closes too */
    p.percentile = 1.0;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_true(has_link(nl, 1101, 1102));
}

static void track_filter_and_errors(void **state)
{
    long n = 0, nl, f;
    skein_track_link_params p;
    (void)state;
    for (f = 0; f < 6; f++)
        n = add_spot(n, f, (int)f, (double)f, 0);
    for (f = 0; f < 3; f++)
        n = add_spot(n, 10 + f, (int)f, (double)f, 50);
    skein_track_link_params_default(&p);
    p.max_link = 2;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 7);
    p.min_spots = 4;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 5);
    p.min_spots = 0;
    p.min_frames = 7;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    assert_int_equal(nl, 0);
    p.min_frames = 0;
    assert_int_equal(skein_track_lap_link(&p, spots, n, &ws, links, 3, &nl), SKEIN_ERR_LIMIT);
    spots[1].id = 0; /* duplicate id */
    assert_int_equal(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl), SKEIN_ERR_ARG);
    spots[1].id = 1;
    spots[2].frame = -1;
    assert_int_equal(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl), SKEIN_ERR_ARG);
    spots[2].frame = SKEIN_TRACK_MAX_FRAMES;
    assert_int_equal(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl), SKEIN_ERR_LIMIT);
    spots[2].frame = 2;
    assert_int_equal(skein_track_lap_link(&p, spots, SKEIN_TRACK_MAX_SPOTS + 1, &ws, links, 4096, &nl),
                     SKEIN_ERR_LIMIT);
    p.max_link = 0;
    assert_int_equal(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl), SKEIN_ERR_ARG);
    assert_int_equal(skein_track_lap_link(NULL, spots, n, &ws, links, 4096, &nl), SKEIN_ERR_ARG);
    p.max_link = 2;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, 0, &ws, links, 4096, &nl));
    assert_int_equal(nl, 0);
}

/* Random scene, many frames: the Hungarian solution of every frame pair is optimal: no
 * single swap of two links (or a link against "no link") lowers the TrackMate objective
 * sum (c - alt). Independent brute-force check on small components. */
static void lap_optimal_against_swaps(void **state)
{
    long n = 0, nl, f, i, k, j;
    unsigned long st = 777;
    skein_track_link_params p;
    (void)state;
    for (f = 0; f < 30; f++)
        for (i = 0; i < 40; i++) {
            st = st * 6364136223846793005UL + 1442695040888963407UL;
            {
                double x = (double)(st >> 11) / 9007199254740992.0 * 60;
                st = st * 6364136223846793005UL + 1442695040888963407UL;
                n = add_spot(n, f * 100 + i, (int)f, x, (double)(st >> 11) / 9007199254740992.0 * 60);
            }
        }
    skein_track_link_params_default(&p);
    p.max_link = 6;
    SKEIN_ASSERT_OK(skein_track_lap_link(&p, spots, n, &ws, links, 4096, &nl));
    /* for frame pair f: alt = 1.05 max candidate cost; check pairwise exchanges */
    for (f = 0; f < 29; f++) {
        double cmax = 0, alt;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++)
                if (spots[i].frame == f && spots[j].frame == f + 1) {
                    double dx = spots[i].x - spots[j].x, dy = spots[i].y - spots[j].y;
                    double c = dx * dx + dy * dy;
                    if (c < 36 && c > cmax)
                        cmax = c;
                }
        alt = 1.05 * cmax;
        for (k = 0; k < nl; k++) {
            long a = links[k].source, b = links[k].target;
            if (spots[a].frame != f)
                continue;
            assert_true(links[k].cost < 36);
            assert_true(links[k].cost - alt < 0); /* better than leaving both unlinked */
            for (j = 0; j < nl; j++) {
                long c2 = links[j].source, d2 = links[j].target;
                double dx1, dy1, dx2, dy2, s1, s2;
                if (j == k || spots[c2].frame != f)
                    continue;
                dx1 = spots[a].x - spots[d2].x; dy1 = spots[a].y - spots[d2].y;
                dx2 = spots[c2].x - spots[b].x; dy2 = spots[c2].y - spots[b].y;
                s1 = dx1 * dx1 + dy1 * dy1;
                s2 = dx2 * dx2 + dy2 * dy2;
                if (s1 < 36 && s2 < 36)
                    assert_true(links[k].cost + links[j].cost <= s1 + s2 + 1e-9);
            }
        }
    }
    print_message("random scene: %ld spots, %ld links, pairwise-exchange optimal\n", n, nl);
}
/* The expat reader: invisible spots dropped, edges only of the tracks FilteredTracks lists
 * (and only between kept spots), timeinterval read; malformed XML names its line. */
static void trackmate_xml_visibility_filtered(void **state)
{
    static const char xml[] =
        "<?xml version=\"1.0\"?>\n<TrackMate version=\"7.0\">\n"
        "  <Model spatialunits=\"micron\" timeunits=\"sec\">\n    <AllSpots nspots=\"5\">\n"
        "      <SpotsInFrame frame=\"0\">\n"
        "        <Spot ID=\"10\" name=\"a\" FRAME=\"0\" POSITION_X=\"1\" POSITION_Y=\"2\" QUALITY=\"5\" VISIBILITY=\"1\" />\n"
        "        <Spot ID=\"11\" FRAME=\"0\" POSITION_X=\"9\" POSITION_Y=\"9\" VISIBILITY=\"0\">roi text</Spot>\n"
        "        <Spot ID=\"20\" FRAME=\"0\" POSITION_X=\"30\" POSITION_Y=\"30\" />\n"
        "      </SpotsInFrame>\n      <SpotsInFrame frame=\"1\">\n"
        "        <Spot ID=\"12\" FRAME=\"1\" POSITION_X=\"1.5\" POSITION_Y=\"2.5\" POSITION_Z=\"0.5\" VISIBILITY=\"1\" />\n"
        "        <Spot ID=\"21\" FRAME=\"1\" POSITION_X=\"31\" POSITION_Y=\"30\" VISIBILITY=\"1\" />\n"
        "      </SpotsInFrame>\n    </AllSpots>\n    <AllTracks>\n"
        "      <Track name=\"A\" TRACK_ID=\"0\">\n"
        "        <Edge SPOT_SOURCE_ID=\"10\" SPOT_TARGET_ID=\"12\" />\n"
        "        <Edge SPOT_SOURCE_ID=\"11\" SPOT_TARGET_ID=\"12\" />\n      </Track>\n"
        "      <Track name=\"B\" TRACK_ID=\"1\">\n"
        "        <Edge SPOT_SOURCE_ID=\"20\" SPOT_TARGET_ID=\"21\" />\n      </Track>\n"
        "    </AllTracks>\n    <FilteredTracks>\n      <TrackID TRACK_ID=\"0\" />\n    </FilteredTracks>\n"
        "  </Model>\n  <Settings>\n    <ImageData filename=\"m.tif\" folder=\"/data/\" pixelwidth=\"0.25\" "
        "pixelheight=\"0.25\" voxeldepth=\"1\" timeinterval=\"2.5\" />\n  </Settings>\n</TrackMate>\n";
    const char *path = "test_track_tm.xml.tmp";
    skein_track_spot *s;
    long n, *es, *ed, ne;
    skein_tool_tm_info info;
    char err[512];
    FILE *f;
    (void)state;
    skein_test_allow_heap(1);
    f = fopen(path, "w");
    assert_non_null(f);
    fputs(xml, f);
    fclose(f);
    assert_int_equal(skein_tool_read_trackmate_xml(path, &s, &n, &es, &ed, &ne, &info, err, sizeof err), 0);
    assert_int_equal(n, 4); /* spot 11 is invisible */
    assert_int_equal(info.n_invisible, 1);
    assert_int_equal(s[0].id, 10);
    SKEIN_ASSERT_NEAR(s[0].quality, 5.0, 0.0);
    SKEIN_ASSERT_NEAR(s[2].z, 0.5, 0.0);
    /* track 1 is not in FilteredTracks; the edge from the invisible spot is dropped */
    assert_int_equal(ne, 1);
    assert_int_equal(es[0], 10);
    assert_int_equal(ed[0], 12);
    assert_int_equal(info.n_tracks, 2);
    assert_int_equal(info.n_tracks_filtered, 1);
    SKEIN_ASSERT_NEAR(info.dt, 2.5, 0.0);
    SKEIN_ASSERT_NEAR(info.cal[0], 0.25, 0.0);
    assert_string_equal(info.unit, "micron");
    assert_string_equal(info.image, "/data/m.tif");
    free(s);
    free(es);
    free(ed);
    /* truncated: expat reports the error with its line */
    f = fopen(path, "w");
    assert_non_null(f);
    fwrite(xml, 1, 300, f);
    fclose(f);
    assert_int_equal(skein_tool_read_trackmate_xml(path, &s, &n, NULL, NULL, NULL, NULL, err, sizeof err), 2);
    assert_non_null(strstr(err, "malformed XML"));
    remove(path);
    skein_test_allow_heap(0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(golden_trackmate6_link_sets),
        cmocka_unit_test(faketracks_trackmate342_links),
        cmocka_unit_test(crossing_particles),
        cmocka_unit_test(one_frame_gap_closed),
        cmocka_unit_test(segment_rules),
        cmocka_unit_test(track_filter_and_errors),
        cmocka_unit_test(lap_optimal_against_swaps),
        cmocka_unit_test(trackmate_xml_visibility_filtered),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
