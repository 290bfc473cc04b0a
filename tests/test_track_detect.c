/* Tracking pipeline, detection: TrackMate 3.4.2 DoG spots on the FakeTracks movie (radius 5
 * threshold 5: 133 spots; radius 2.5 threshold 4: 243), synthetic Gaussian blobs at known
 * sub-pixel positions (2D noise-free, 2D noisy, 3D), the sigma/kernel rules, the median
 * prefilter, the sub-pixel histogram, bad arguments, and TIFF reading (both byte orders,
 * 8/16/32-bit, hyperstack metadata, truncated and unsupported files). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_track.h"
#include "skein_test.h"
#include "skein_port.h"
#include "tiff.h"
#include "track_io.h"
#include "trackmate_xml.h"

static skein_track_detect_ws dws;
static skein_track_spot found[8192];
static float img[SKEIN_TRACK_MAX_VOXELS];

#define FT "../shared/data/faketracks/"

static unsigned long rng_state = 12345;
static double urand(void)
{
    rng_state = rng_state * 6364136223846793005UL + 1442695040888963407UL;
    return ((double)(rng_state >> 11) + 0.5) / 9007199254740992.0;
}
static double nrand(void)
{
    double u = urand(), v = urand();
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

static int file_exists(const char *p)
{
    FILE *f = fopen(p, "r");
    if (f)
        fclose(f);
    return f != NULL;
}

static void compare_faketracks(double radius, double threshold, const char *xml, long expect)
{
    skein_tool_stack st;
    skein_track_spot *tm;
    long ntm, i, ours = 0, matched = 0, t;
    char err[512];
    double maxd = 0, maxdq = 0, sumd = 0;
    skein_track_detect_params p;
    static skein_track_spot all[8192];
    static unsigned char used[8192];
    skein_test_allow_heap(1);
    assert_int_equal(skein_tool_stack_read(FT "frames", 0, &st, err, sizeof err), 0);
    assert_int_equal(skein_tool_read_trackmate_xml(xml, &tm, &ntm, NULL, NULL, NULL, NULL, err, sizeof err), 0);
    skein_test_allow_heap(0);
    assert_int_equal(st.nt, 50);
    assert_int_equal(st.nx, 128);
    assert_int_equal(st.bits, 8);
    assert_int_equal(ntm, expect);
    skein_track_detect_params_default(&p);
    p.radius = radius;
    p.threshold = threshold;
    for (t = 0; t < st.nt; t++) {
        long n;
        SKEIN_ASSERT_OK(skein_track_detect(&p, skein_tool_stack_plane(&st, (int)t, 0), st.nx, st.ny,
                                           1, (int)t, ours, &dws, all + ours, 8192 - ours, &n));
        ours += n;
    }
    memset(used, 0, sizeof used);
    for (i = 0; i < ntm; i++) {
        long k, best = -1;
        double bd = 1e300;
        for (k = 0; k < ours; k++) {
            double dx, dy, d;
            if (used[k] || all[k].frame != tm[i].frame)
                continue;
            dx = all[k].x - tm[i].x;
            dy = all[k].y - tm[i].y;
            d = sqrt(dx * dx + dy * dy);
            if (d < bd) {
                bd = d;
                best = k;
            }
        }
        if (best >= 0 && bd < 0.5) {
            double dq = fabs(all[best].quality - tm[i].quality) / fabs(tm[i].quality);
            used[best] = 1;
            matched++;
            sumd += bd;
            if (bd > maxd)
                maxd = bd;
            if (dq > maxdq)
                maxdq = dq;
            if (bd > 1e-3)
                print_message("  frame %d: TrackMate (%.6f, %.6f) q %.6f, ours (%.6f, %.6f) q %.6f\n",
                              tm[i].frame, tm[i].x, tm[i].y, tm[i].quality, all[best].x, all[best].y,
                              all[best].quality);
        }
    }
    print_message("FakeTracks DoG r=%g t=%g: TrackMate %ld spots, ours %ld, matched %ld; position "
                  "diff max %.3g mean %.3g px; quality rel diff max %.3g\n", radius, threshold, ntm,
                  ours, matched, maxd, matched ? sumd / matched : 0.0, maxdq);
    assert_int_equal(ours, expect);
    assert_int_equal(matched, expect);
    assert_true(maxd < 1e-3);
    assert_true(maxdq < 1e-4);
    skein_test_allow_heap(1);
    free(tm);
    skein_tool_stack_free(&st);
    skein_test_allow_heap(0);
}

static void faketracks_dog_matches_trackmate(void **state)
{
    (void)state;
    if (!file_exists(FT "frames/FakeTracks0000.tif")) {
        print_message("SKIP: ../shared/data/faketracks not found\n");
        skip();
    }
    compare_faketracks(5.0, 5.0, FT "trackmate_dog_r5_t5_simplelap.xml", 133);
    compare_faketracks(2.5, 4.0, FT "trackmate_dog_r2.5_t4_lap_splitmerge.xml", 243);
}

/* Renders Gaussian blobs (sigma sb px, amplitude amp) at given positions, + background. */
static void render(float *im, int nx, int ny, int nz, const double *pos, int nb, double sb,
                   double amp, double noise)
{
    int x, y, z, b;
    for (z = 0; z < nz; z++)
        for (y = 0; y < ny; y++)
            for (x = 0; x < nx; x++) {
                double v = 10.0;
                for (b = 0; b < nb; b++) {
                    double dx = x - pos[3 * b], dy = y - pos[3 * b + 1], dz = nz > 1 ? z - pos[3 * b + 2] : 0;
                    v += amp * exp(-(dx * dx + dy * dy + dz * dz) / (2 * sb * sb));
                }
                if (noise > 0)
                    v += noise * nrand();
                im[((long)z * ny + y) * nx + x] = (float)v;
            }
}

static double blob_error(int nx, int ny, int nz, double noise, double *worst)
{
    double pos[3 * 6];
    int b, nb = 6;
    long n, k;
    skein_track_detect_params p;
    double sum = 0;
    *worst = 0;
    for (b = 0; b < nb; b++) {
        pos[3 * b] = 8.0 + (b % 3) * (nx - 16) / 2.0 + 0.37 * b - 0.9;
        pos[3 * b + 1] = 8.0 + (b / 3) * (ny - 16) + 0.23 * b - 0.4;
        pos[3 * b + 2] = nz > 1 ? nz / 2.0 - 0.31 + 0.13 * b : 0;
    }
    render(img, nx, ny, nz, pos, nb, 2.0, 100.0, noise);
    skein_track_detect_params_default(&p);
    p.radius = 2.0 * sqrt(nz > 1 ? 3.0 : 2.0); /* sigma = r / sqrt(ndim) = blob sigma */
    p.threshold = 5.0;
    SKEIN_ASSERT_OK(skein_track_detect(&p, img, nx, ny, nz, 0, 0, &dws, found, 8192, &n));
    assert_int_equal(n, nb);
    for (b = 0; b < nb; b++) {
        double bd = 1e300;
        for (k = 0; k < n; k++) {
            double dx = found[k].x - pos[3 * b], dy = found[k].y - pos[3 * b + 1];
            double dz = nz > 1 ? found[k].z - pos[3 * b + 2] : 0;
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            if (d < bd)
                bd = d;
        }
        sum += bd;
        if (bd > *worst)
            *worst = bd;
    }
    return sum / nb;
}

static void subpixel_blobs_2d_3d(void **state)
{
    double worst, mean;
    (void)state;
    mean = blob_error(64, 48, 1, 0.0, &worst);
    print_message("2D noise-free blobs: mean error %.3g px, max %.3g px\n", mean, worst);
    assert_true(worst < 0.05);
    rng_state = 99;
    mean = blob_error(64, 48, 1, 3.0, &worst);
    print_message("2D noisy blobs (noise sd 3, peak 100): mean error %.3g px, max %.3g px\n", mean, worst);
    assert_true(worst < 0.3);
    mean = blob_error(40, 40, 20, 0.0, &worst);
    print_message("3D noise-free blobs: mean error %.3g px, max %.3g px\n", mean, worst);
    assert_true(worst < 0.08);
}

static void sigma_rules_and_errors(void **state)
{
    skein_track_detect_params p;
    double ss[3], sl[3];
    int hs[3], hl[3];
    long n;
    (void)state;
    skein_track_detect_params_default(&p);
    p.radius = 5.0;
    SKEIN_ASSERT_OK(skein_track_dog_sigmas(&p, 2, ss, sl, hs, hl));
    /* sigma = 5/sqrt2 = 3.5355; 0.9 sigma = 3.18198, blur-corrected sqrt(s^2 - 0.25) */
    SKEIN_ASSERT_NEAR(ss[0], sqrt(pow(0.9 * 5 / sqrt(2.0), 2) - 0.25), 1e-12);
    SKEIN_ASSERT_NEAR(sl[0], sqrt(pow(1.1 * 5 / sqrt(2.0), 2) - 0.25), 1e-12);
    assert_int_equal(hs[0], (int)(3 * ss[0] + 0.5) + 1);
    /* tiny radius: the smaller sigma is clamped to 1 px and the ratio 11/9 kept */
    p.radius = 0.5;
    SKEIN_ASSERT_OK(skein_track_dog_sigmas(&p, 2, ss, sl, hs, hl));
    SKEIN_ASSERT_NEAR(ss[0], sqrt(0.75), 1e-12);
    SKEIN_ASSERT_NEAR(sl[0], sqrt(pow(11.0 / 9.0, 2) - 0.25), 1e-12);
    assert_int_equal(hs[0], 2 > (int)(3 * ss[0] + 0.5) + 1 ? 2 : (int)(3 * ss[0] + 0.5) + 1);
    p.radius = -1;
    assert_int_equal(skein_track_dog_sigmas(&p, 2, ss, sl, hs, hl), SKEIN_ERR_ARG);
    p.radius = 2;
    assert_int_equal(skein_track_detect(&p, img, 2, 10, 1, 0, 0, &dws, found, 10, &n), SKEIN_ERR_ARG);
    assert_int_equal(skein_track_detect(&p, img, SKEIN_TRACK_MAX_VOXELS, 2, 1, 0, 0, &dws, found, 10, &n),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_track_detect(&p, img, 4096, 4096, 1, 0, 0, &dws, found, 10, &n), SKEIN_ERR_LIMIT);
    memset(img, 0, 16 * 16 * sizeof(float));
    img[5] = NAN;
    assert_int_equal(skein_track_detect(&p, img, 16, 16, 1, 0, 0, &dws, found, 10, &n), SKEIN_ERR_NAN);
    /* more peaks than room: LIMIT and the first max_out kept */
    {
        double pos[3 * 4] = {5, 5, 0, 20, 5, 0, 5, 20, 0, 20, 20, 0};
        render(img, 28, 28, 1, pos, 4, 1.5, 100, 0);
        p.threshold = 1;
        assert_int_equal(skein_track_detect(&p, img, 28, 28, 1, 0, 0, &dws, found, 2, &n), SKEIN_ERR_LIMIT);
        assert_int_equal(n, 2);
        SKEIN_ASSERT_OK(skein_track_detect(&p, img, 28, 28, 1, 3, 100, &dws, found, 10, &n));
        assert_int_equal(n, 4);
        assert_int_equal(found[0].id, 100);
        assert_int_equal(found[3].frame, 3);
    }
}

static void median_removes_salt_noise(void **state)
{
    skein_track_detect_params p;
    long n_raw, n_med, i;
    double pos[3] = {20.3, 18.6, 0};
    (void)state;
    render(img, 40, 40, 1, pos, 1, 2.0, 100, 0);
    for (i = 0; i < 30; i++) /* isolated hot pixels */
        img[(long)(urand() * 40 * 40)] = 2000.0f;
    skein_track_detect_params_default(&p);
    p.radius = 2.0 * sqrt(2.0);
    p.threshold = 3.0;
    SKEIN_ASSERT_OK(skein_track_detect(&p, img, 40, 40, 1, 0, 0, &dws, found, 8192, &n_raw));
    p.median = 1;
    SKEIN_ASSERT_OK(skein_track_detect(&p, img, 40, 40, 1, 0, 0, &dws, found, 8192, &n_med));
    print_message("salt noise: %ld spots without median, %ld with\n", n_raw, n_med);
    assert_true(n_raw > 5);
    assert_int_equal(n_med, 1);
    assert_true(fabs(found[0].x - 20.3) < 0.1 && fabs(found[0].y - 18.6) < 0.1);
}

static void subpixel_histogram_counts(void **state)
{
    skein_track_spot s[4];
    long hx[4], hy[4];
    double cal[3] = {0.5, 0.5, 1};
    (void)state;
    memset(s, 0, sizeof s);
    s[0].x = 0.5 * 3.1; s[0].y = 0.5 * 7.9;
    s[1].x = 0.5 * 4.3; s[1].y = 0.5 * 2.6;
    s[2].x = 0.5 * 5.6; s[2].y = 0.5 * 1.4;
    s[3].x = 0.5 * 6.8; s[3].y = 0.5 * 9.1;
    SKEIN_ASSERT_OK(skein_track_subpixel_histogram(s, 4, cal, 4, hx, hy));
    assert_int_equal(hx[0], 1); assert_int_equal(hx[1], 1); assert_int_equal(hx[2], 1); assert_int_equal(hx[3], 1);
    assert_int_equal(hy[0], 1); assert_int_equal(hy[1], 1); assert_int_equal(hy[2], 1); assert_int_equal(hy[3], 1);
    assert_int_equal(skein_track_subpixel_histogram(s, 4, cal, 0, hx, hy), SKEIN_ERR_ARG);
}

/* Writes a TIFF by hand (both byte orders, one page, 8/16/32-bit) to test the reader
 * independently of libtiff's writer. */
static void put16(unsigned char *b, int be, unsigned v)
{
    if (be) { b[0] = (unsigned char)(v >> 8); b[1] = (unsigned char)v; }
    else { b[0] = (unsigned char)v; b[1] = (unsigned char)(v >> 8); }
}
static void put32(unsigned char *b, int be, unsigned long v)
{
    if (be) { b[0] = (unsigned char)(v >> 24); b[1] = (unsigned char)(v >> 16); b[2] = (unsigned char)(v >> 8); b[3] = (unsigned char)v; }
    else { b[0] = (unsigned char)v; b[1] = (unsigned char)(v >> 8); b[2] = (unsigned char)(v >> 16); b[3] = (unsigned char)(v >> 24); }
}

static long hand_tiff(unsigned char *buf, int be, int bits, int fmt, int w, int h, int spp)
{
    long off = 8, data = 8, nent = 9, ifd, i;
    int bpp = bits / 8 * spp;
    memcpy(buf, be ? "MM" : "II", 2);
    put16(buf + 2, be, 42);
    for (i = 0; i < (long)w * h * spp; i++) {
        unsigned long v = (unsigned long)(i % 200 + 1);
        if (bits == 8) buf[data + i] = (unsigned char)v;
        else if (bits == 16) put16(buf + data + 2 * i, be, (unsigned)(v * 300));
        else if (fmt == 3) { float f = (float)v * 0.5f; unsigned long u; memcpy(&u, &f, 4); put32(buf + data + 4 * i, be, u); }
        else put32(buf + data + 4 * i, be, v * 70000UL);
    }
    ifd = data + (long)w * h * bpp;
    if (ifd & 1) ifd++;
    put32(buf + 4, be, (unsigned long)ifd);
    put16(buf + ifd, be, (unsigned)nent);
    off = ifd + 2;
#define ENT(tag, type, val) do { put16(buf + off, be, tag); put16(buf + off + 2, be, type); put32(buf + off + 4, be, 1); \
        if (type == 3) { put16(buf + off + 8, be, (unsigned)(val)); put16(buf + off + 10, be, 0); } else put32(buf + off + 8, be, (unsigned long)(val)); off += 12; } while (0)
    ENT(256, 4, w);
    ENT(257, 4, h);
    ENT(258, 3, bits);
    ENT(259, 3, 1);
    ENT(262, 3, 1);
    ENT(273, 4, data);
    ENT(277, 3, spp);
    ENT(279, 4, (long)w * h * bpp);
    ENT(339, 3, fmt);
#undef ENT
    put32(buf + off, be, 0);
    return off + 4;
}

static void tiff_reader_formats_and_errors(void **state)
{
    static unsigned char buf[65536];
    char path[256];
    skein_tool_stack st;
    char err[600];
    int be, k;
    const int bits[4] = {8, 16, 32, 32}, fmts[4] = {1, 1, 1, 3};
    (void)state;
    snprintf(path, sizeof path, "/tmp/skein-test-track-%ld.tif", (long)getpid());
    skein_test_allow_heap(1);
    for (be = 0; be < 2; be++)
        for (k = 0; k < 4; k++) {
            long len = hand_tiff(buf, be, bits[k], fmts[k], 13, 7, 1);
            FILE *f = fopen(path, "wb");
            fwrite(buf, 1, (size_t)len, f);
            fclose(f);
            assert_int_equal(skein_tool_stack_read(path, 0, &st, err, sizeof err), 0);
            assert_int_equal(st.nx, 13);
            assert_int_equal(st.ny, 7);
            assert_int_equal(st.nt, 1);
            assert_int_equal(st.big_endian, be);
            {
                double v = (double)(20 % 200 + 1);
                double expect = bits[k] == 8 ? v : bits[k] == 16 ? v * 300 : fmts[k] == 3 ? v * 0.5 : v * 70000;
                SKEIN_ASSERT_NEAR(st.data[20], expect, 1e-6 * expect);
            }
            skein_tool_stack_free(&st);
        }
    /* truncated: (a) the file cut before its directory; (b) the directory intact but the
     * strip running past the end of the file */
    {
        long len = hand_tiff(buf, 1, 16, 1, 40, 40, 1), ifd = 8 + 40 * 40 * 2;
        FILE *f = fopen(path, "wb");
        fwrite(buf, 1, (size_t)(8 + 40 * 20 * 2), f);
        fclose(f);
        assert_int_equal(skein_tool_stack_read(path, 0, &st, err, sizeof err), 2);
        print_message("truncated (a): %s\n", err);
        assert_non_null(strstr(err, path));
        put32(buf + ifd + 2 + 5 * 12 + 8, 1, (unsigned long)(len - 100)); /* StripOffsets */
        f = fopen(path, "wb");
        fwrite(buf, 1, (size_t)len, f);
        fclose(f);
        assert_int_equal(skein_tool_stack_read(path, 0, &st, err, sizeof err), 2);
        print_message("truncated (b): %s\n", err);
        assert_non_null(strstr(err, path));
        assert_non_null(strstr(err, "truncated or corrupt"));
    }
    /* unsupported: RGB (3 samples per pixel) and 64-bit */
    {
        long len = hand_tiff(buf, 0, 8, 1, 8, 8, 3);
        FILE *f = fopen(path, "wb");
        fwrite(buf, 1, (size_t)len, f);
        fclose(f);
        assert_int_equal(skein_tool_stack_read(path, 0, &st, err, sizeof err), 2);
        print_message("rgb: %s\n", err);
        assert_non_null(strstr(err, "unsupported sample format"));
    }
    {
        FILE *f = fopen(path, "wb");
        fputs("this is not a tiff", f);
        fclose(f);
        assert_int_equal(skein_tool_stack_read(path, 0, &st, err, sizeof err), 2);
        assert_non_null(strstr(err, path));
        assert_int_equal(skein_tool_stack_read("no/such/file.tif", 0, &st, err, sizeof err), 2);
        assert_non_null(strstr(err, "no/such/file.tif"));
    }
    /* our writer -> reader round trip: hyperstack order, calibration, frame interval */
    {
        static float data[2 * 3 * 12 * 10];
        double cal[3] = {0.25, 0.25, 1.5};
        int i;
        for (i = 0; i < 2 * 3 * 12 * 10; i++)
            data[i] = (float)(i % 251);
        assert_int_equal(skein_tool_tiff_write(path, data, 12, 10, 3, 2, 16, cal, 2.5, "um", err, sizeof err), 0);
        assert_int_equal(skein_tool_stack_read(path, 0, &st, err, sizeof err), 0);
        assert_int_equal(st.nz, 3);
        assert_int_equal(st.nt, 2);
        SKEIN_ASSERT_NEAR(st.cal[0], 0.25, 1e-6);
        SKEIN_ASSERT_NEAR(st.cal[2], 1.5, 1e-9);
        SKEIN_ASSERT_NEAR(st.dt, 2.5, 1e-9);
        for (i = 0; i < 2 * 3 * 12 * 10; i++)
            assert_true(st.data[i] == data[i]);
        {
            float mp[120];
            skein_tool_stack_maxproj(&st, 1, mp);
            for (i = 0; i < 120; i++) {
                float m = data[(3 + 0) * 120 + i];
                if (data[4 * 120 + i] > m) m = data[4 * 120 + i];
                if (data[5 * 120 + i] > m) m = data[5 * 120 + i];
                assert_true(mp[i] == m);
            }
        }
        skein_tool_stack_free(&st);
    }
    remove(path);
    skein_test_allow_heap(0);
}

/* The Gaussian passes run on the port's workers: spots bit-identical for 1 and 2 threads. */
static void detect_thread_count_independent(void **state)
{
    static skein_track_spot one[64], two[64];
    double pos[3 * 5] = {10.3, 12.7, 3.2, 30.1, 8.4, 5.9, 22.2, 30.6, 8.1, 5.5, 33.3, 2.2, 35.8, 35.1, 6.6};
    skein_track_detect_params p;
    long n1, n2;
    (void)state;
    rng_state = 5;
    render(img, 40, 40, 10, pos, 5, 1.8, 100, 2.0);
    skein_track_detect_params_default(&p);
    p.radius = 1.8 * sqrt(3.0);
    p.threshold = 5;
    SKEIN_ASSERT_OK(skein_port_set_threads(1));
    SKEIN_ASSERT_OK(skein_track_detect(&p, img, 40, 40, 10, 0, 0, &dws, one, 64, &n1));
    if (skein_port_set_threads(2) != SKEIN_OK) /* the null port runs serially only */
        SKEIN_ASSERT_OK(skein_port_set_threads(1));
    SKEIN_ASSERT_OK(skein_track_detect(&p, img, 40, 40, 10, 0, 0, &dws, two, 64, &n2));
    SKEIN_ASSERT_OK(skein_port_set_threads(1));
    assert_int_equal(n1, n2);
    assert_true(n1 >= 5);
    assert_memory_equal(one, two, (size_t)n1 * sizeof one[0]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(faketracks_dog_matches_trackmate),
        cmocka_unit_test(subpixel_blobs_2d_3d),
        cmocka_unit_test(sigma_rules_and_errors),
        cmocka_unit_test(median_removes_salt_noise),
        cmocka_unit_test(subpixel_histogram_counts),
        cmocka_unit_test(tiff_reader_formats_and_errors),
        cmocka_unit_test(detect_thread_count_independent),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
