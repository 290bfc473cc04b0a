/* Fibers in contact (kernel-internal; the sim's contract is in include/skein_sim.h): the
 * frozen nodes bucketed in cells, and two short-range terms between nodes of different fibers.
 *
 * 1. Close pairs, RPY-regularised. The flow between fibers is a sum of point Stokeslets at
 *    the nodes, G_S = (I + r^ r^) / (8 pi mu r). Nodes of two fibers closer than the fiber
 *    diameter 2a would be closer than the fibers' own surfaces, and there G_S exceeds the
 *    fibers' own (local) mobility: the coupled mobility loses positive definiteness and the
 *    step can grow instead of damp (a fiber crossing another moved at ~7 L per unit time,
 *    700 times the bed's speed, and stopped the stepper: docs/fibers.md). Below r_t = 8a the
 *    pair's kernel is blended to the Rotne-Prager-Yamakawa tensor of two spheres of radius a,
 *      r >= 2a: [(1 + 2a^2 / 3r^2) I + (1 - 2a^2 / r^2) r^ r^] / (8 pi mu r),
 *      r <  2a: [(1 - 9r / 32a) I + (3r / 32a) r^ r^] / (6 pi mu a)   (Rotne & Prager 1969,
 *               Yamakawa 1970; positive definite for any configuration, bounded at r = 0),
 *    G = G_S + chi(r) (G_RPY - G_S), chi = 1 up to 2a, then the smooth step down to 0 at 8a
 *    (C^1). Pairs farther than 8a (8 a_pq below) are untouched, bit for bit. The blend must be that wide: over
 *    2a..4a the grand mobility of 40 spheres packed at spacings 1.5-3a was indefinite in 191
 *    of 200 random packings (the plain Stokeslet: 200), over 2a..8a in none of 1800 packings
 *    at mean spacings 0.6a to 6a (tests/test_contact.c checks 20). For fibers, a is the
 *    pair's radius a_pq below (the fibers' own mobility bounds it from below).
 *
 * 2. Soft steric repulsion (steric_strength k > 0): the line elements w_p (at node p) and w_q
 *    (node q) at distance r < r_c repel with w_p w_q k (1 - r / r_c)^2 along the line between
 *    them; the force density on p is the sum over q of w_q k (1 - r / r_c)^2 (x_p - x_q) / r.
 *    Equal and opposite and central: no net force or torque on the fiber set; the potential
 *    (k r_c / 3) (1 - r / r_c)^3 is C^1 at r_c. Nodes at one point exert nothing (no direction). */
#ifndef SKEIN_CONTACT_H
#define SKEIN_CONTACT_H

#include <stddef.h>

/* Nodes bucketed by a hash of their cell of side h. Caller memory: key [N], order [N],
 * start [N + 1]; N >= 1 buckets (one per node). */
typedef struct skein_contact_grid {
    size_t N;                 /* nodes, fiber-major: fiber of node q = q / n */
    int n;                    /* nodes per fiber */
    double h;                 /* cell side > 0: the ranges below must not exceed it */
    const double *x, *y, *z;  /* node positions (finite) */
    unsigned *key;            /* bucket of each node */
    int *order;               /* nodes by bucket, ascending index within a bucket */
    int *start;               /* bucket b holds order[start[b] .. start[b + 1]) */
} skein_contact_grid;

/* Fill key, order and start (counting sort: O(N), deterministic). */
void skein_contact_bucket(skein_contact_grid *g);

/* Term 2: force density f3 [3 n] at the nodes of fiber i (strength k, range rc <= h, node
 * weights w [n]). Returns the pairs within range. */
size_t skein_contact_steric(const skein_contact_grid *g, int i, double k, double rc, const double *w,
                            double *f3);

/* The pair's sphere radius: the fiber radius a, raised for nodes of large weight so that the
 * blended kernel of two coincident nodes, I / (6 pi mu a_pq), stays below either node's own
 * mobility per point force, mself / w (mself: the smallest eigenvalue of the local mobility per
 * force density, w: the node's quadrature weight):
 *   a_pq = max(a, SKEIN_CONTACT_SELF_MARGIN max(w_p, w_q) / (6 pi mu mself)).
 * With a alone, coincident nodes of 16-node fibers (w = 0.098 at the centre, mself / w = 3.98
 * against 1 / (6 pi a) = 4.24 for a = 0.0125) made the fibers' grand mobility indefinite;
 * a margin of 1.5 left two parallel fibers up to 1a apart indefinite at 16-32 nodes, 2 at
 * 24-32 nodes; 3 keeps them definite from 8 to 32 nodes and 0 to 4a apart (tests/test_contact.c).
 * For L = 1, a = 0.0125 that is a_pq = 0.040 at 16 nodes, 0.020 at 32: a blob about the node
 * spacing, the scale below which point Stokeslets at the nodes resolve nothing anyway.
 * skein_contact_radius returns the largest a_pq of fibers with weights w [n]: the grid's cells
 * must be at least 8 times that. */
#define SKEIN_CONTACT_SELF_MARGIN 3.0
double skein_contact_radius(double a, double mu, double mself, const double *w, int n);

/* Term 1: add to the flow (u*) at the nodes of fiber i the correction G - G_S of every node
 * of another fiber within 8 a_pq (<= h) with point force (fx, fy, fz); fiber radius a,
 * viscosity mu, mself and the node weights w [n] as above. Returns the pairs corrected. */
size_t skein_contact_rpy(const skein_contact_grid *g, int i, double a, double mu, double mself, const double *w,
                         const double *fx, const double *fy, const double *fz, double *ux, double *uy,
                         double *uz);

/* Both read only g (and the sources), so fibers may be done in parallel; each node's sum runs
 * in a fixed order (the 27 cells in turn, a bucket in index order), the same for any thread
 * count. */

#endif
