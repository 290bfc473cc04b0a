/* VTK XML PolyData writer (see vtk.h). Binary arrays are one base64 stream of the UInt64
 * byte count followed by the raw values, the layout VTK's inline "binary" reader expects. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include "fileio.h"
#include "vtk.h"

void skein_vtk_interleave(size_t n, const double *x, const double *y, const double *z, double *out)
{
    size_t k;
    for (k = 0; k < n; k++) {
        out[3 * k] = x[k];
        out[3 * k + 1] = y[k];
        out[3 * k + 2] = z[k];
    }
}

long skein_vtk_ring_polys(long nr, long na, long *conn, long *off)
{
    long r, a, c = 0, o = 0;
    for (r = 0; r + 1 < nr; r++)
        for (a = 0; a < na; a++) {
            long a1 = (a + 1) % na;
            conn[c++] = r * na + a;
            conn[c++] = r * na + a1;
            conn[c++] = (r + 1) * na + a1;
            conn[c++] = (r + 1) * na + a;
            off[o++] = c;
        }
    for (a = 0; a < na; a++)
        conn[c++] = a;
    off[o++] = c;
    for (a = na - 1; a >= 0; a--)
        conn[c++] = (nr - 1) * na + a;
    off[o++] = c;
    return o;
}

static double frame_time = NAN; /* see skein_vtk_set_frame_time */

void skein_vtk_set_frame_time(double t)
{
    frame_time = t;
}

void skein_vtk_poly_init(skein_vtk_poly *p)
{
    memset(p, 0, sizeof *p);
}

static int add_array(skein_vtk_array *arr, int *count, const char *name, int components, const double *data)
{
    if (*count >= SKEIN_VTK_MAX_ARRAYS || (components != 1 && components != 3) || !name)
        return -1;
    arr[*count].name = name;
    arr[*count].components = components;
    arr[*count].data = data;
    (*count)++;
    return 0;
}

int skein_vtk_add_point_data(skein_vtk_poly *p, const char *name, int components, const double *data)
{
    return add_array(p->point_data, &p->n_point_data, name, components, data);
}

int skein_vtk_add_cell_data(skein_vtk_poly *p, const char *name, int components, const double *data)
{
    return add_array(p->cell_data, &p->n_cell_data, name, components, data);
}

/* ---- base64 stream ---------------------------------------------------------------------- */
typedef struct b64 {
    FILE *f;
    unsigned char in[3];
    int n_in;
} b64;

static const char b64_tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

static void b64_flush3(b64 *s)
{
    unsigned v = ((unsigned)s->in[0] << 16) | ((unsigned)s->in[1] << 8) | s->in[2];
    char out[4];
    out[0] = b64_tab[(v >> 18) & 63];
    out[1] = b64_tab[(v >> 12) & 63];
    out[2] = s->n_in > 1 ? b64_tab[(v >> 6) & 63] : '=';
    out[3] = s->n_in > 2 ? b64_tab[v & 63] : '=';
    fwrite(out, 1, 4, s->f);
    s->n_in = 0;
    s->in[0] = s->in[1] = s->in[2] = 0;
}

static void b64_put(b64 *s, const void *data, size_t len)
{
    const unsigned char *c = (const unsigned char *)data;
    size_t i;
    for (i = 0; i < len; i++) {
        s->in[s->n_in++] = c[i];
        if (s->n_in == 3)
            b64_flush3(s);
    }
}

/* a VTK binary DataArray: a uint64 byte count, then the data, as one base64 stream */
static void b64_begin(b64 *s, FILE *f, uint64_t nbytes)
{
    s->f = f;
    s->n_in = 0;
    memset(s->in, 0, sizeof s->in);
    b64_put(s, &nbytes, sizeof nbytes);
}

static void b64_end(b64 *s)
{
    if (s->n_in > 0)
        b64_flush3(s);
    fputc('\n', s->f);
}

/* ---- arrays ------------------------------------------------------------------------------ */
static void write_doubles(FILE *f, const double *v, long count, int binary)
{
    long i;
    if (binary) {
        b64 s;
        b64_begin(&s, f, (uint64_t)count * sizeof(double));
        b64_put(&s, v, (size_t)count * sizeof(double));
        b64_end(&s);
        return;
    }
    for (i = 0; i < count; i++)
        fprintf(f, "%.17g%c", v[i], (i % 9 == 8 || i == count - 1) ? '\n' : ' ');
    if (count == 0)
        fputc('\n', f);
}

/* v[i], or first + i when v is NULL (the implicit vertex cells) */
static void write_longs(FILE *f, const long *v, long first, long count, int binary)
{
    long i;
    if (binary) {
        b64 s;
        b64_begin(&s, f, (uint64_t)count * sizeof(int64_t));
        for (i = 0; i < count; i++) {
            int64_t x = (int64_t)(v ? v[i] : first + i);
            b64_put(&s, &x, sizeof x);
        }
        b64_end(&s);
        return;
    }
    for (i = 0; i < count; i++)
        fprintf(f, "%ld%c", v ? v[i] : first + i, (i % 12 == 11 || i == count - 1) ? '\n' : ' ');
    if (count == 0)
        fputc('\n', f);
}

static const char *fmt_name(int binary)
{
    return binary ? "binary" : "ascii";
}

static void write_data_array(FILE *f, const skein_vtk_array *a, long count, int binary)
{
    fprintf(f, "<DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"%s\">\n", a->name,
            a->components, fmt_name(binary));
    write_doubles(f, a->data, count * a->components, binary);
    fputs("</DataArray>\n", f);
}

static void write_cells(FILE *f, const char *tag, long n, const long *conn, const long *off, int binary)
{
    long total = n > 0 ? off[n - 1] : 0;
    fprintf(f, "<%s>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"%s\">\n", tag, fmt_name(binary));
    write_longs(f, conn, 0, total, binary);
    fprintf(f, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"%s\">\n", fmt_name(binary));
    write_longs(f, off, 0, n, binary);
    fprintf(f, "</DataArray>\n</%s>\n", tag);
}

/* Vertex cell k is point k: connectivity 0..n-1, offsets 1..n. */
static void write_verts(FILE *f, long n, int binary)
{
    fprintf(f, "<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"%s\">\n", fmt_name(binary));
    write_longs(f, 0, 0, n, binary);
    fprintf(f, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"%s\">\n", fmt_name(binary));
    write_longs(f, 0, 1, n, binary);
    fputs("</DataArray>\n</Verts>\n", f);
}

static int check_cells(long n, const long *conn, const long *off, long n_points)
{
    long i, prev = 0;
    if (n < 0)
        return -1;
    if (n == 0)
        return 0;
    if (!conn || !off)
        return -1;
    for (i = 0; i < n; i++) {
        if (off[i] < prev)
            return -1;
        prev = off[i];
    }
    for (i = 0; i < off[n - 1]; i++)
        if (conn[i] < 0 || conn[i] >= n_points)
            return -1;
    return 0;
}

static int host_little_endian(void)
{
    const uint16_t one = 1;
    unsigned char c;
    memcpy(&c, &one, 1);
    return c == 1;
}

int skein_vtk_write(const char *path, const skein_vtk_poly *p, int binary, char *err, size_t errlen)
{
    skein_tool_afile af;
    FILE *f;
    int i;
    long n_cells, n_verts;
    if (!path || !p || p->n_points < 0 || (p->n_points > 0 && !p->points)) {
        if (err)
            snprintf(err, errlen, "%s: bad VTK description", path ? path : "(null)");
        return -1;
    }
    if (check_cells(p->n_lines, p->line_conn, p->line_offsets, p->n_points) ||
        check_cells(p->n_polys, p->poly_conn, p->poly_offsets, p->n_points)) {
        if (err)
            snprintf(err, errlen, "%s: bad cell connectivity or offsets", path);
        return -1;
    }
    for (i = 0; i < p->n_point_data; i++)
        if (!p->point_data[i].data && p->n_points > 0) {
            if (err)
                snprintf(err, errlen, "%s: point array %s has no data", path, p->point_data[i].name);
            return -1;
        }
    /* a bare point set gets one vertex cell per point: ParaView draws it as it is */
    n_verts = p->n_lines == 0 && p->n_polys == 0 ? p->n_points : 0;
    n_cells = p->n_lines + p->n_polys;
    if (n_verts > 0 && p->n_cell_data > 0) {
        if (err)
            snprintf(err, errlen, "%s: cell data on a point set without cells", path);
        return -1;
    }
    for (i = 0; i < p->n_cell_data; i++)
        if (!p->cell_data[i].data && n_cells > 0) {
            if (err)
                snprintf(err, errlen, "%s: cell array %s has no data", path, p->cell_data[i].name);
            return -1;
        }
    f = skein_tool_afile_open(&af, path);
    if (!f) {
        if (err)
            snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"%s\" "
               "header_type=\"UInt64\">\n<PolyData>\n",
            host_little_endian() ? "LittleEndian" : "BigEndian");
    if (!isnan(frame_time))
        fprintf(f, "<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
                   "format=\"ascii\">\n%.17g\n</DataArray>\n</FieldData>\n",
                frame_time);
    fprintf(f, "<Piece NumberOfPoints=\"%ld\" NumberOfVerts=\"%ld\" NumberOfLines=\"%ld\" NumberOfStrips=\"0\" "
               "NumberOfPolys=\"%ld\">\n",
            p->n_points, n_verts, p->n_lines, p->n_polys);
    fputs("<PointData>\n", f);
    for (i = 0; i < p->n_point_data; i++)
        write_data_array(f, &p->point_data[i], p->n_points, binary);
    fputs("</PointData>\n<CellData>\n", f);
    for (i = 0; i < p->n_cell_data; i++)
        write_data_array(f, &p->cell_data[i], n_cells, binary);
    fputs("</CellData>\n<Points>\n", f);
    fprintf(f, "<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"%s\">\n",
            fmt_name(binary));
    write_doubles(f, p->points, 3 * p->n_points, binary);
    fputs("</DataArray>\n</Points>\n", f);
    if (n_verts > 0)
        write_verts(f, n_verts, binary);
    if (p->n_lines > 0)
        write_cells(f, "Lines", p->n_lines, p->line_conn, p->line_offsets, binary);
    if (p->n_polys > 0)
        write_cells(f, "Polys", p->n_polys, p->poly_conn, p->poly_offsets, binary);
    fputs("</Piece>\n</PolyData>\n</VTKFile>\n", f);
    if (ferror(f)) {
        int e = errno; /* set by the write(2) that failed, e.g. ENOSPC: say which */
        skein_tool_afile_abort(&af);
        if (err)
            snprintf(err, errlen, "%s: cannot write: %s", path, e ? strerror(e) : "write error");
        return -1;
    }
    if (skein_tool_afile_commit(&af) != 0) {
        if (err)
            snprintf(err, errlen, "%s: cannot commit: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}
