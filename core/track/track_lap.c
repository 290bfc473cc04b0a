/* LAP linking as TrackMate's SparseLAPTracker (frame-to-frame, then segment gap closing,
 * splitting and merging), the greedy nearest-neighbour linker, and the track filter.
 *
 * The assignment problem. TrackMate completes the sparse candidate matrix C (rows: sources
 * with a candidate, columns: targets with one) with a diagonal "no link" block for rows and
 * for columns (cost alt each) and a bottom-right block C^T filled with alt (JaqamanLinker:
 * the minimum of the alternative costs, all equal here). For a chosen set L of links the
 * total cost is sum_L (c_ij + alt) + alt (nr - |L|) + alt (nc - |L|), i.e. a constant plus
 * sum_L (c_ij - alt): the optimum is the matching of the candidate graph minimising
 * sum (c_ij - alt). We solve exactly that rectangular problem (each row may also take its
 * own zero-cost dummy column), component by component, with the shortest augmenting path
 * Hungarian method, which gives the same optimum as TrackMate's LAPJV whenever the optimum
 * is unique (it is for real-valued positions in general position). */
#include <limits.h>
#include <math.h>
#include <string.h>
#include "skein_track.h"

void skein_track_link_params_default(skein_track_link_params *p)
{
    if (!p)
        return;
    p->max_link = 15.0;
    p->gap_closing = 0;
    p->max_gap_frames = 2;
    p->max_gap_distance = 15.0;
    p->splitting = 0;
    p->splitting_distance = 15.0;
    p->merging = 0;
    p->merging_distance = 15.0;
    p->alt_factor = 1.05;
    p->percentile = 0.9;
    p->min_spots = 0;
    p->min_frames = 0;
}

/* ---- sorting (heap sort of index arrays; keys are unique where order matters) --------- */

typedef int (*cmp_fn)(const void *ctx, long a, long b);

static void sift(long *v, long start, long end, cmp_fn cmp, const void *ctx)
{
    long root = start;
    while (2 * root + 1 <= end) {
        long child = 2 * root + 1, sw = root;
        if (cmp(ctx, v[sw], v[child]) < 0)
            sw = child;
        if (child + 1 <= end && cmp(ctx, v[sw], v[child + 1]) < 0)
            sw = child + 1;
        if (sw == root)
            return;
        {
            long t = v[root];
            v[root] = v[sw];
            v[sw] = t;
        }
        root = sw;
    }
}

static void heapsort_idx(long *v, long n, cmp_fn cmp, const void *ctx)
{
    long start, end;
    if (n < 2)
        return;
    for (start = (n - 2) / 2; start >= 0; start--)
        sift(v, start, n - 1, cmp, ctx);
    for (end = n - 1; end > 0; end--) {
        long t = v[end];
        v[end] = v[0];
        v[0] = t;
        sift(v, 0, end - 1, cmp, ctx);
    }
}

static void heapsort_dbl(double *v, long n)
{
    long start, end, root;
    if (n < 2)
        return;
    for (start = (n - 2) / 2;; start--) {
        for (root = start; 2 * root + 1 <= n - 1;) {
            long c = 2 * root + 1, sw = root;
            if (v[sw] < v[c]) sw = c;
            if (c + 1 <= n - 1 && v[sw] < v[c + 1]) sw = c + 1;
            if (sw == root) break;
            { double t = v[root]; v[root] = v[sw]; v[sw] = t; }
            root = sw;
        }
        if (start == 0)
            break;
    }
    for (end = n - 1; end > 0; end--) {
        double t = v[end];
        v[end] = v[0];
        v[0] = t;
        for (root = 0; 2 * root + 1 <= end - 1;) {
            long c = 2 * root + 1, sw = root;
            if (v[sw] < v[c]) sw = c;
            if (c + 1 <= end - 1 && v[sw] < v[c + 1]) sw = c + 1;
            if (sw == root) break;
            { double t2 = v[root]; v[root] = v[sw]; v[sw] = t2; }
            root = sw;
        }
    }
}

/* Lexicographic order of the key pairs (a1, a2) and (b1, b2). */
static int cmp_pair(long a1, long a2, long b1, long b2)
{
    if (a1 != b1)
        return a1 < b1 ? -1 : 1;
    if (a2 != b2)
        return a2 < b2 ? -1 : 1;
    return 0;
}

static int cmp_frame_id(const void *ctx, long a, long b)
{
    const skein_track_spot *s = (const skein_track_spot *)ctx;
    return cmp_pair(s[a].frame, s[a].id, s[b].frame, s[b].id);
}

typedef struct cand_ctx {
    const skein_track_spot *s;
    const skein_track_link_ws *ws;
} cand_ctx;

static int cmp_cand(const void *ctx, long a, long b)
{
    const cand_ctx *c = (const cand_ctx *)ctx;
    return cmp_pair(c->s[c->ws->csrc[a]].id, c->s[c->ws->cdst[a]].id, c->s[c->ws->csrc[b]].id,
                    c->s[c->ws->cdst[b]].id);
}

static int cmp_nn(const void *ctx, long a, long b)
{
    const cand_ctx *c = (const cand_ctx *)ctx;
    double ca = c->ws->ccost[a], cb = c->ws->ccost[b];
    if (ca != cb)
        return ca < cb ? -1 : 1;
    return cmp_cand(ctx, a, b);
}

static int cmp_link(const void *ctx, long a, long b)
{
    const skein_track_link *l = (const skein_track_link *)ctx;
    return cmp_pair(l[a].source, l[a].target, l[b].source, l[b].target);
}

static long uf_find(long *uf, long a)
{
    while (uf[a] != a) {
        uf[a] = uf[uf[a]];
        a = uf[a];
    }
    return a;
}

static void uf_union(long *uf, long a, long b)
{
    a = uf_find(uf, a);
    b = uf_find(uf, b);
    if (a == b)
        return;
    if (a < b)
        uf[b] = a; /* the root is the smallest index: components come out in a fixed order */
    else
        uf[a] = b;
}

static double sqdist(const skein_track_spot *a, const skein_track_spot *b)
{
    double dx = a->x - b->x, dy = a->y - b->y, dz = a->z - b->z;
    return dx * dx + dy * dy + dz * dz;
}

/* Within each frame the spots are kept sorted by x so that candidate searches sweep only
 * the targets with |dx| <= the maximum distance (a superset of the candidates: the
 * candidate set, and so the result, is the same as an all-pairs search). */
static int cmp_x_id(const void *ctx, long a, long b)
{
    const skein_track_spot *s = (const skein_track_spot *)ctx;
    if (s[a].x != s[b].x)
        return s[a].x < s[b].x ? -1 : 1;
    return s[a].id < s[b].id ? -1 : s[a].id > s[b].id ? 1 : 0;
}

static void sort_frames_by_x(const skein_track_spot *s, skein_track_link_ws *ws, int fmax)
{
    int f;
    for (f = 0; f <= fmax; f++)
        heapsort_idx(ws->order + ws->first[f], ws->first[f + 1] - ws->first[f], cmp_x_id, s);
}

/* First index in [lo, hi) of ws->order whose spot has x >= x0. */
static long first_x(const skein_track_spot *s, const long *ord, long lo, long hi, double x0)
{
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2;
        if (s[ord[mid]].x < x0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* ---- exact assignment of one component ------------------------------------------------- */

/* Rows 0..nr-1, real columns 0..nc-1 with dense costs cell[r*nc+c] (INFINITY = no
 * candidate), dummy column nc+r reserved for row r at cost 0. Writes the real column of
 * each row (or -1) into res[r]. */
static void hungarian(skein_track_link_ws *ws, long nr, long nc, long *res)
{
    long m = nc + nr, i, j;
    double *u = ws->u, *v = ws->v, *minv = ws->minv;
    long *p = ws->p, *way = ws->way;
    unsigned char *used = ws->used;
    for (j = 0; j <= m; j++) {
        v[j] = 0.0;
        p[j] = 0;
        way[j] = 0;
    }
    for (i = 0; i <= nr; i++)
        u[i] = 0.0;
    for (i = 1; i <= nr; i++) {
        long j0 = 0;
        p[0] = i;
        for (j = 0; j <= m; j++) {
            minv[j] = INFINITY;
            used[j] = 0;
        }
        do {
            long i0 = p[j0], j1 = -1;
            double delta = INFINITY;
            used[j0] = 1;
            for (j = 1; j <= m; j++)
                if (!used[j]) {
                    double c;
                    if (j <= nc)
                        c = ws->cell[(i0 - 1) * nc + (j - 1)];
                    else
                        c = (j - 1 - nc == i0 - 1) ? 0.0 : INFINITY;
                    if (c < INFINITY) {
                        double cur = c - u[i0] - v[j];
                        if (cur < minv[j]) {
                            minv[j] = cur;
                            way[j] = j0;
                        }
                    }
                    if (minv[j] < delta) {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            /* j1 always exists: the row's own dummy column is reachable with finite cost. */
            for (j = 0; j <= m; j++)
                if (used[j]) {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else if (minv[j] < INFINITY) {
                    minv[j] -= delta;
                }
            j0 = j1;
        } while (p[j0] != 0);
        do {
            long j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
        } while (j0);
    }
    for (i = 0; i < nr; i++)
        res[i] = -1;
    for (j = 1; j <= nc; j++)
        if (p[j] != 0)
            res[p[j] - 1] = j - 1;
}

/* Solves the assignment of the candidates ws->c*[0..ncand) with "no link" cost alt and
 * appends the chosen links. rowmap/colmap must be -1 on entry; they are reset on exit. */
static skein_status solve_candidates(const skein_track_spot *s, skein_track_link_ws *ws,
                                     long ncand, double alt, skein_track_link *links,
                                     long max_links, long *nl)
{
    long k, R = 0, C = 0, nodes, ncomp = 0, c;
    cand_ctx ctx;
    skein_status st = SKEIN_OK;
    if (ncand == 0)
        return SKEIN_OK;
    ctx.s = s;
    ctx.ws = ws;
    for (k = 0; k < ncand; k++)
        ws->cperm[k] = k;
    heapsort_idx(ws->cperm, ncand, cmp_cand, &ctx);
    for (k = 0; k < ncand; k++) {
        long q = ws->cperm[k], a = ws->csrc[q], b = ws->cdst[q];
        if (ws->rowmap[a] < 0) {
            ws->rowmap[a] = R;
            ws->rowspot[R++] = a;
        }
        if (ws->colmap[b] < 0) {
            ws->colmap[b] = C;
            ws->colspot[C++] = b;
        }
    }
    nodes = R + C;
    for (k = 0; k < nodes; k++)
        ws->cuf[k] = k;
    for (k = 0; k < ncand; k++)
        uf_union(ws->cuf, ws->rowmap[ws->csrc[k]], R + ws->colmap[ws->cdst[k]]);
    for (k = 0; k < nodes; k++) {
        ws->nodeord[k] = uf_find(ws->cuf, k);
        ws->loc[k] = -1;
    }
    /* Components numbered by their smallest node: rows come first, in source-id order. */
    for (k = 0; k < nodes; k++)
        if (ws->loc[ws->nodeord[k]] < 0)
            ws->loc[ws->nodeord[k]] = ncomp++;
    for (k = 0; k < nodes; k++)
        ws->cuf[k] = ws->loc[ws->nodeord[k]]; /* cuf now holds the component of each node */
    for (c = 0; c <= ncomp; c++) {
        ws->ncr[c] = 0;
        ws->ncc[c] = 0;
        ws->coff[c] = 0;
    }
    ws->coff[ncomp + 1] = 0;
    for (k = 0; k < nodes; k++) {
        c = ws->cuf[k];
        ws->loc[k] = k < R ? ws->ncr[c]++ : ws->ncc[c]++; /* local index inside component */
    }
    /* Candidates grouped by component, keeping the sorted order inside each group. */
    for (k = 0; k < ncand; k++)
        ws->coff[ws->cuf[ws->rowmap[ws->csrc[k]]] + 1]++;
    for (c = 0; c < ncomp; c++)
        ws->coff[c + 1] += ws->coff[c];
    for (k = 0; k < ncand; k++) {
        long q = ws->cperm[k];
        c = ws->cuf[ws->rowmap[ws->csrc[q]]];
        ws->cperm2[ws->coff[c]++] = q;
    }
    for (c = ncomp; c > 0; c--)
        ws->coff[c] = ws->coff[c - 1];
    ws->coff[0] = 0;
    for (c = 0; c < ncomp && st == SKEIN_OK; c++) {
        long nr = ws->ncr[c], ncol = ws->ncc[c], i, j;
        if (nr > SKEIN_TRACK_LAP_MAX_ROWS || ncol > SKEIN_TRACK_LAP_MAX_COLS ||
            (double)nr * (double)ncol > (double)SKEIN_TRACK_LAP_MAX_CELLS) {
            st = SKEIN_ERR_LIMIT;
            break;
        }
        for (i = 0; i < nr * ncol; i++)
            ws->cell[i] = INFINITY;
        for (k = ws->coff[c]; k < ws->coff[c + 1]; k++) {
            long q = ws->cperm2[k];
            long rn = ws->rowmap[ws->csrc[q]], cn = R + ws->colmap[ws->cdst[q]];
            i = ws->loc[rn];
            j = ws->loc[cn];
            ws->crow[i] = ws->csrc[q];
            ws->ccol[j] = ws->cdst[q];
            ws->cell[i * ncol + j] = ws->ccost[q] - alt;
        }
        if (nr == 1 && ncol == 1) {
            ws->res[0] = ws->cell[0] < 0.0 ? 0 : -1;
        } else {
            hungarian(ws, nr, ncol, ws->res);
        }
        for (i = 0; i < nr; i++) {
            j = ws->res[i];
            if (j < 0)
                continue;
            if (*nl >= max_links) {
                st = SKEIN_ERR_LIMIT;
                break;
            }
            links[*nl].source = ws->crow[i];
            links[*nl].target = ws->ccol[j];
            links[*nl].cost = ws->cell[i * ncol + j] + alt;
            links[*nl].track = -1;
            (*nl)++;
        }
    }
    for (k = 0; k < R; k++)
        ws->rowmap[ws->rowspot[k]] = -1;
    for (k = 0; k < C; k++)
        ws->colmap[ws->colspot[k]] = -1;
    return st;
}

/* The cost of the chosen link must be the exact candidate cost (TrackMate's LINK_COST),
 * not (c - alt) + alt: recompute it from the positions. */
static void exact_costs(const skein_track_spot *s, skein_track_link *links, long from, long to)
{
    long k;
    for (k = from; k < to; k++)
        links[k].cost = sqdist(&s[links[k].source], &s[links[k].target]);
}

static int cmp_id(const void *ctx, long a, long b)
{
    const skein_track_spot *s = (const skein_track_spot *)ctx;
    return s[a].id < s[b].id ? -1 : s[a].id > s[b].id ? 1 : 0;
}

static skein_status unique_ids(const skein_track_spot *s, long n, skein_track_link_ws *ws)
{
    long i;
    for (i = 0; i < n; i++)
        ws->head[i] = i;
    heapsort_idx(ws->head, n, cmp_id, s);
    for (i = 1; i < n; i++)
        if (s[ws->head[i]].id == s[ws->head[i - 1]].id)
            return SKEIN_ERR_ARG;
    return SKEIN_OK;
}

/* Shared by both linkers: checks the arguments, indexes the spots by frame (ws->first), refuses
 * duplicate ids, sorts each frame by x. */
static skein_status prepare(const skein_track_link_params *p, const skein_track_spot *s, long n,
                            skein_track_link_ws *ws, skein_track_link *links, long max_links,
                            long *n_links, int *max_frame)
{
    long i;
    int f, fmax = -1;
    if (!p || (!s && n > 0) || n < 0 || !ws || !n_links || (!links && max_links > 0) ||
        max_links < 0)
        return SKEIN_ERR_ARG;
    *n_links = 0;
    if (!(p->max_link > 0) || !(p->alt_factor > 0) || !(p->percentile >= 0) ||
        !(p->percentile <= 1) || (p->gap_closing && (p->max_gap_frames < 1 ||
        !(p->max_gap_distance > 0))) || (p->splitting && !(p->splitting_distance > 0)) ||
        (p->merging && !(p->merging_distance > 0)))
        return SKEIN_ERR_ARG;
    if (n > SKEIN_TRACK_MAX_SPOTS)
        return SKEIN_ERR_LIMIT;
    for (i = 0; i < n; i++) {
        if (s[i].frame < 0 || !isfinite(s[i].x) || !isfinite(s[i].y) || !isfinite(s[i].z))
            return SKEIN_ERR_ARG;
        if (s[i].frame >= SKEIN_TRACK_MAX_FRAMES)
            return SKEIN_ERR_LIMIT;
        if (s[i].frame > fmax)
            fmax = s[i].frame;
    }
    for (i = 0; i < n; i++) {
        ws->order[i] = i;
        ws->rowmap[i] = -1;
        ws->colmap[i] = -1;
        ws->next[i] = -1;
        ws->prev[i] = -1;
        ws->role[i] = 0;
    }
    heapsort_idx(ws->order, n, cmp_frame_id, s);
    for (i = 1; i < n; i++)
        if (s[ws->order[i]].frame == s[ws->order[i - 1]].frame &&
            s[ws->order[i]].id == s[ws->order[i - 1]].id)
            return SKEIN_ERR_ARG;
    for (f = 0; f <= fmax + 1; f++)
        ws->first[f] = 0;
    for (i = 0; i < n; i++)
        ws->first[s[i].frame + 1]++;
    for (f = 0; f <= fmax; f++)
        ws->first[f + 1] += ws->first[f];
    *max_frame = fmax;
    if (unique_ids(s, n, ws) != SKEIN_OK)
        return SKEIN_ERR_ARG;
    sort_frames_by_x(s, ws, fmax);
    return SKEIN_OK;
}

/* Track numbering and the track filter; sorts the links by (source, target). */
static skein_status finish(const skein_track_link_params *p, const skein_track_spot *s, long n,
                           skein_track_link_ws *ws, skein_track_link *links, long *n_links)
{
    long i, k, nl = *n_links, kept = 0, ntr = 0;
    for (i = 0; i < n; i++) {
        ws->uf[i] = i;
        ws->ctrack[i] = -1;
        ws->head[i] = 0;       /* spots per root */
        ws->next[i] = INT_MAX; /* first frame per root */
        ws->prev[i] = -1;      /* last frame per root */
        ws->role[i] = 0;
    }
    for (k = 0; k < nl; k++)
        uf_union(ws->uf, links[k].source, links[k].target);
    for (k = 0; k < nl; k++) {
        ws->role[links[k].source] = 1;
        ws->role[links[k].target] = 1;
    }
    for (i = 0; i < n; i++) {
        long r;
        if (!ws->role[i])
            continue;
        r = uf_find(ws->uf, i);
        ws->head[r]++;
        if (s[i].frame < ws->next[r])
            ws->next[r] = s[i].frame;
        if (s[i].frame > ws->prev[r])
            ws->prev[r] = s[i].frame;
    }
    for (i = 0; i < n; i++) {
        long r;
        if (!ws->role[i])
            continue;
        r = uf_find(ws->uf, i);
        if (r != i)
            continue;
        if (ws->head[r] < p->min_spots || ws->prev[r] - ws->next[r] + 1 < p->min_frames)
            continue;
        ws->ctrack[r] = ntr++; /* roots are the lowest spot index: tracks in index order */
    }
    for (k = 0; k < nl; k++) {
        long t = ws->ctrack[uf_find(ws->uf, links[k].source)];
        if (t < 0)
            continue;
        links[kept] = links[k];
        links[kept].track = t;
        kept++;
    }
    if (kept > SKEIN_TRACK_MAX_CANDIDATES)
        return SKEIN_ERR_LIMIT; /* the sort permutation lives in the candidate scratch */
    for (k = 0; k < kept; k++)
        ws->cperm[k] = k;
    heapsort_idx(ws->cperm, kept, cmp_link, links);
    /* apply the permutation in place by cycles */
    for (k = 0; k < kept; k++) {
        long j = k;
        skein_track_link tmp;
        if (ws->cperm[k] < 0)
            continue;
        tmp = links[k];
        for (;;) {
            long src = ws->cperm[j];
            ws->cperm[j] = -1;
            if (src == k) {
                links[j] = tmp;
                break;
            }
            links[j] = links[src];
            j = src;
        }
    }
    *n_links = kept;
    return SKEIN_OK;
}

/* Frame-to-frame candidates: every pair (spot of frame f, spot of frame f + 1) closer than
 * max_link (strictly), cost = squared distance, from the x-sorted windows; *cmax gets the
 * largest candidate cost. Used by the LAP and the nearest-neighbour linkers alike. */
static skein_status frame_candidates(const skein_track_spot *s, skein_track_link_ws *ws, long f,
                                     double max_link, long *nc, double *cmax)
{
    long a0 = ws->first[f], a1 = ws->first[f + 1], b1 = ws->first[f + 2], a, b;
    double thr = max_link * max_link;
    for (a = a0; a < a1; a++) {
        long sa = ws->order[a];
        double xa = s[sa].x;
        for (b = first_x(s, ws->order, a1, b1, xa - max_link); b < b1 && s[ws->order[b]].x <= xa + max_link;
             b++) {
            long sb = ws->order[b];
            double c = sqdist(&s[sa], &s[sb]);
            if (!(c < thr))
                continue;
            if (*nc >= SKEIN_TRACK_MAX_CANDIDATES)
                return SKEIN_ERR_LIMIT;
            ws->csrc[*nc] = sa;
            ws->cdst[*nc] = sb;
            ws->ccost[(*nc)++] = c;
            if (c > *cmax)
                *cmax = c;
        }
    }
    return SKEIN_OK;
}

/* Segment-joining candidates: links from spot e to the spots of role `role` in frame g whose
 * squared distance is within thr (x-sorted window of half width d); cost = squared distance. */
static skein_status add_candidates(const skein_track_spot *s, skein_track_link_ws *ws, long e, long g,
                                   double d, double thr, int role, long *nc)
{
    long b;
    for (b = first_x(s, ws->order, ws->first[g], ws->first[g + 1], s[e].x - d);
         b < ws->first[g + 1] && s[ws->order[b]].x <= s[e].x + d; b++) {
        long t = ws->order[b];
        double c;
        if (ws->role[t] != role)
            continue;
        c = sqdist(&s[e], &s[t]);
        if (c > thr)
            continue;
        if (*nc >= SKEIN_TRACK_MAX_CANDIDATES)
            return SKEIN_ERR_LIMIT;
        ws->csrc[*nc] = e;
        ws->cdst[*nc] = t;
        ws->ccost[(*nc)++] = c;
    }
    return SKEIN_OK;
}

skein_status skein_track_lap_link(const skein_track_link_params *p, const skein_track_spot *s,
                                  long n, skein_track_link_ws *ws, skein_track_link *links,
                                  long max_links, long *n_links)
{
    int fmax = -1, f;
    long nl = 0, i, k;
    skein_status st = prepare(p, s, n, ws, links, max_links, n_links, &fmax);
    if (st != SKEIN_OK)
        return st;
    /* Frame to frame. */
    for (f = 0; f < fmax; f++) {
        long nc = 0, before = nl;
        double cmax = 0.0;
        if (frame_candidates(s, ws, f, p->max_link, &nc, &cmax) != SKEIN_OK)
            return SKEIN_ERR_LIMIT;
        st = solve_candidates(s, ws, nc, p->alt_factor * cmax, links, max_links, &nl);
        if (st != SKEIN_OK)
            return st;
        exact_costs(s, links, before, nl);
    }
    if (p->gap_closing || p->splitting || p->merging) {
        long nc = 0, before = nl;
        double alt;
        for (k = 0; k < nl; k++) {
            ws->next[links[k].source] = links[k].target;
            ws->prev[links[k].target] = links[k].source;
        }
        /* Segments: chains of the frame-to-frame graph with >= 2 spots. */
        for (i = 0; i < n; i++) {
            long j;
            if (ws->prev[i] >= 0 || ws->next[i] < 0)
                continue;
            ws->role[i] = 1;
            for (j = ws->next[i]; ws->next[j] >= 0; j = ws->next[j])
                ws->role[j] = 4;
            ws->role[j] = 2;
        }
        for (k = 0; k < n; k++) {
            long e = ws->order[k], fe = s[e].frame;
            if (ws->role[e] == 2) {
                if (p->gap_closing) {
                    double thr = p->max_gap_distance * p->max_gap_distance;
                    long flast = fe + p->max_gap_frames;
                    if (flast > fmax)
                        flast = fmax;
                    long g;
                    for (g = fe + 1; g <= flast; g++)
                        if (add_candidates(s, ws, e, g, p->max_gap_distance, thr, 1, &nc) != SKEIN_OK)
                            return SKEIN_ERR_LIMIT;
                }
                if (p->merging && fe + 1 <= fmax) {
                    double thr = p->merging_distance * p->merging_distance;
                    if (add_candidates(s, ws, e, fe + 1, p->merging_distance, thr, 4, &nc) != SKEIN_OK)
                        return SKEIN_ERR_LIMIT;
                }
            } else if (ws->role[e] == 4 && p->splitting && fe + 1 <= fmax) {
                double thr = p->splitting_distance * p->splitting_distance;
                if (add_candidates(s, ws, e, fe + 1, p->splitting_distance, thr, 1, &nc) != SKEIN_OK)
                    return SKEIN_ERR_LIMIT;
            }
        }
        if (nc > 0) {
            long pos;
            for (k = 0; k < nc; k++)
                ws->csort[k] = ws->ccost[k];
            heapsort_dbl(ws->csort, nc);
            /* imglib2 Util.percentile: index round((n - 1) x percentile), clamped. */
            pos = (long)floor((double)(nc - 1) * p->percentile + 0.5);
            if (pos < 0)
                pos = 0;
            if (pos > nc - 1)
                pos = nc - 1;
            alt = p->alt_factor * ws->csort[pos];
            if (p->percentile == 1.0)
                alt = p->alt_factor * ws->csort[nc - 1];
            st = solve_candidates(s, ws, nc, alt, links, max_links, &nl);
            if (st != SKEIN_OK)
                return st;
            exact_costs(s, links, before, nl);
        }
    }
    *n_links = nl;
    return finish(p, s, n, ws, links, n_links);
}

skein_status skein_track_nn_link(const skein_track_link_params *p, const skein_track_spot *s,
                                 long n, skein_track_link_ws *ws, skein_track_link *links,
                                 long max_links, long *n_links)
{
    int fmax = -1, f;
    long nl = 0, k;
    cand_ctx ctx;
    skein_status st = prepare(p, s, n, ws, links, max_links, n_links, &fmax);
    if (st != SKEIN_OK)
        return st;
    ctx.s = s;
    ctx.ws = ws;
    for (f = 0; f < fmax; f++) {
        long nc = 0;
        double cmax = 0.0;
        if (frame_candidates(s, ws, f, p->max_link, &nc, &cmax) != SKEIN_OK)
            return SKEIN_ERR_LIMIT;
        for (k = 0; k < nc; k++)
            ws->cperm[k] = k;
        heapsort_idx(ws->cperm, nc, cmp_nn, &ctx);
        for (k = 0; k < nc; k++) {
            long q = ws->cperm[k], sa = ws->csrc[q], sb = ws->cdst[q];
            if (ws->next[sa] >= 0 || ws->prev[sb] >= 0)
                continue;
            if (nl >= max_links)
                return SKEIN_ERR_LIMIT;
            ws->next[sa] = sb;
            ws->prev[sb] = sa;
            links[nl].source = sa;
            links[nl].target = sb;
            links[nl].cost = ws->ccost[q];
            links[nl].track = -1;
            nl++;
        }
    }
    *n_links = nl;
    return finish(p, s, n, ws, links, n_links);
}
