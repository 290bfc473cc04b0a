#!/usr/bin/env python3
"""Issue 14 (session 14): how accurate is the double layer's far field through this FMM's
Chebyshev P2M? (docs/performance.md, "A design for the point-source part"). Standard library.

One source box [-1/2, 1/2]^3 with n Chebyshev nodes (first kind) per axis; targets on the
nearest box of the interaction list, [1.5, 2.5] x [-1/2, 1/2]^2 (a 3^3 lattice); sources at 8
random points of the box. G = I / r + r r^T / r^3 (unnormalised, as in the docs). For each order
n the largest error over targets and sources, relative to the largest exact value:
  stokeslet   G(x, y) f      against  sum_m S_m(y) G(x, y_m) f            (the FMM's P2M now)
  dipole      d/dy_k G_ij a_j b_k  against  sum_m d_k S_m(y) G(x, y_m) a b  (the force dipole)
  source-rest K(x, y) - K(x, 0), K = (x - y) / |x - y|^3, against
              -(1/2) y_j sum_m [int_0^1 lap S_m(t y) dt] G(x, y_m) e_j    (the Laplacian identity)
so the orders the two new P2Ms need for a given tolerance can be read off. The interpolation
here is the plain tensor Chebyshev one, before the FMM's skeleton compression.
usage: python3 docs/data/fmm_double_layer_interp.py > docs/data/fmm_double_layer_interp.txt
"""
import math
import random


def nodes(n):
    return [0.5 * math.cos((2 * k + 1) * math.pi / (2 * n)) for k in range(n)]


def lagrange_all(xs, x):
    """l_k(x), l_k'(x), l_k''(x) for the nodes xs (direct product form; n <= 14 is fine)."""
    n = len(xs)
    out = []
    for k in range(n):
        others = [xs[j] for j in range(n) if j != k]
        den = 1.0
        for o in others:
            den *= xs[k] - o
        # l = prod (x - o) / den; derivatives by the product rule
        f = [x - o for o in others]
        l0 = 1.0
        for v in f:
            l0 *= v
        l1 = 0.0
        l2 = 0.0
        for a in range(len(f)):
            pa = 1.0
            for b in range(len(f)):
                if b != a:
                    pa *= f[b]
            l1 += pa
            for b in range(len(f)):
                if b == a:
                    continue
                pab = 1.0
                for c in range(len(f)):
                    if c != a and c != b:
                        pab *= f[c]
                l2 += pab
        out.append((l0 / den, l1 / den, l2 / den))
    return out


def G(x, y):
    r = [x[i] - y[i] for i in range(3)]
    r2 = sum(v * v for v in r)
    ir = 1.0 / math.sqrt(r2)
    ir3 = ir / r2
    return [[(ir if i == j else 0.0) + r[i] * r[j] * ir3 for j in range(3)] for i in range(3)]


def dG_dy(x, y, k):
    """d/dy_k G_ij (= -d/dx_k)."""
    r = [x[i] - y[i] for i in range(3)]
    r2 = sum(v * v for v in r)
    ir3 = 1.0 / (r2 * math.sqrt(r2))
    ir5 = ir3 / r2
    d = lambda i, j: 1.0 if i == j else 0.0
    return [[-(-d(i, j) * r[k] * ir3 + (d(i, k) * r[j] + d(j, k) * r[i]) * ir3
               - 3 * r[i] * r[j] * r[k] * ir5) for j in range(3)] for i in range(3)]


def gauss_legendre(p):
    """Nodes and weights on [0, 1] (Newton on P_p)."""
    xs, ws = [], []
    for i in range(p):
        z = math.cos(math.pi * (i + 0.75) / (p + 0.5))
        for _ in range(100):
            p0, p1 = 1.0, z
            for k in range(2, p + 1):
                p0, p1 = p1, ((2 * k - 1) * z * p1 - (k - 1) * p0) / k
            dp = p * (z * p1 - p0) / (z * z - 1)
            dz = p1 / dp
            z -= dz
            if abs(dz) < 1e-15:
                break
        xs.append(0.5 * (1 - z))
        ws.append(1.0 / ((1 - z * z) * dp * dp))
    return xs, ws


def run(n, rng):
    xs = nodes(n)
    grid = [(a, b, c) for a in range(n) for b in range(n) for c in range(n)]
    ynode = [(xs[a], xs[b], xs[c]) for (a, b, c) in grid]
    targets = [(1.5 + i / 2.0, -0.5 + j / 2.0, -0.5 + k / 2.0)
               for i in range(3) for j in range(3) for k in range(3)]
    Gt = [[G(x, ym) for ym in ynode] for x in targets]
    srcs = [tuple(rng.uniform(-0.5, 0.5) for _ in range(3)) for _ in range(8)]
    gx, gw = gauss_legendre(int(math.ceil((3 * n - 4) / 2.0)) + 1)
    err = {"stokeslet": [0.0, 0.0], "dipole": [0.0, 0.0], "source-rest": [0.0, 0.0]}
    f, a, b = (0.3, -0.7, 0.5), (0.6, 0.2, -0.4), (-0.1, 0.8, 0.3)
    for y in srcs:
        L = [lagrange_all(xs, y[q]) for q in range(3)]
        S = [L[0][i][0] * L[1][j][0] * L[2][k][0] for (i, j, k) in grid]
        dS = [[L[0][i][1] * L[1][j][0] * L[2][k][0], L[0][i][0] * L[1][j][1] * L[2][k][0],
               L[0][i][0] * L[1][j][0] * L[2][k][1]] for (i, j, k) in grid]
        A = [0.0] * len(grid)
        for t, w in zip(gx, gw):
            Lt = [lagrange_all(xs, t * y[q]) for q in range(3)]
            for m, (i, j, k) in enumerate(grid):
                A[m] += w * (Lt[0][i][2] * Lt[1][j][0] * Lt[2][k][0] + Lt[0][i][0] * Lt[1][j][2] * Lt[2][k][0]
                             + Lt[0][i][0] * Lt[1][j][0] * Lt[2][k][2])
        for ti, x in enumerate(targets):
            g = G(x, y)
            ex = [sum(g[i][j] * f[j] for j in range(3)) for i in range(3)]
            ap = [sum(S[m] * sum(Gt[ti][m][i][j] * f[j] for j in range(3)) for m in range(len(grid)))
                  for i in range(3)]
            e = err["stokeslet"]
            e[0] = max(e[0], max(abs(ex[i] - ap[i]) for i in range(3)))
            e[1] = max(e[1], max(abs(v) for v in ex))
            ex = [sum(sum(dG_dy(x, y, k)[i][j] * a[j] * b[k] for j in range(3)) for k in range(3))
                  for i in range(3)]
            ap = [sum(sum(dS[m][k] * b[k] for k in range(3)) * sum(Gt[ti][m][i][j] * a[j] for j in range(3))
                      for m in range(len(grid))) for i in range(3)]
            e = err["dipole"]
            e[0] = max(e[0], max(abs(ex[i] - ap[i]) for i in range(3)))
            e[1] = max(e[1], max(abs(v) for v in ex))
            r = [x[i] - y[i] for i in range(3)]
            r0 = list(x)
            ex = [r[i] / sum(v * v for v in r) ** 1.5 - r0[i] / sum(v * v for v in r0) ** 1.5 for i in range(3)]
            ap = [sum(-0.5 * A[m] * sum(Gt[ti][m][i][j] * y[j] for j in range(3)) for m in range(len(grid)))
                  for i in range(3)]
            e = err["source-rest"]
            e[0] = max(e[0], max(abs(ex[i] - ap[i]) for i in range(3)))
            e[1] = max(e[1], max(abs(v) for v in ex))
    return {k: v[0] / v[1] for k, v in err.items()}


def main():
    rng = random.Random(1)
    print("# docs/data/fmm_double_layer_interp.py: largest error / largest exact value, "
          "targets on the nearest far box, 8 sources")
    print("order,stokeslet,dipole,source_rest")
    for n in (5, 6, 7, 8, 10, 12, 14):
        e = run(n, rng)
        print("%d,%.3g,%.3g,%.3g" % (n, e["stokeslet"], e["dipole"], e["source-rest"]))


if __name__ == "__main__":
    main()
