# egg3000_t60_contacts.py: see egg3000_t60_contacts.txt
import sys, math, bisect
fn, prof = sys.argv[1], sys.argv[2]
lines = open(fn).read().split('\n')
def arr(name):
    for i,l in enumerate(lines):
        if 'Name="%s"'%name in l:
            j=i+1; vals=[]
            while '</DataArray>' not in lines[j]:
                vals += [float(v) for v in lines[j].split()]; j+=1
            return vals
P = arr("Points"); V = arr("velocity")
N = len(P)//3; per = 34; nf = N//per
pts = [(P[3*i],P[3*i+1],P[3*i+2]) for i in range(N)]
# closest inter-fiber pair, sweep on x
cut = 0.1
order = sorted(range(N), key=lambda i: pts[i][0])
best = []
for a in range(N):
    i = order[a]; p = pts[i]
    b = a+1
    while b < N and pts[order[b]][0]-p[0] < cut:
        j = order[b]; q = pts[j]
        if i//per != j//per:
            d = math.dist(p,q)
            if d < cut: best.append((d,i,j))
        b += 1
best.sort()
print("pairs closer than", cut, len(best))
for d,i,j in best[:12]:
    print("d %.4f fibers %d(node %d) %d(node %d) at %.3f %.3f %.3f |v| %.3g %.3g" % (d, i//per, i%per, j//per, j%per, *pts[i], math.dist(V[3*i:3*i+3],[0,0,0]), math.dist(V[3*j:3*j+3],[0,0,0])))
# wall: profile (x, r), distance in the meridian plane of node to polyline
pr = [tuple(map(float,l.split(','))) for l in open(prof).read().split('\n')[1:] if l.strip()]
def dwall(p):
    x = p[0]; r = math.hypot(p[1],p[2]); dm = 1e9
    for k in range(len(pr)-1):
        (x0,r0),(x1,r1) = pr[k],pr[k+1]
        dx,dr = x1-x0, r1-r0; t = max(0,min(1,((x-x0)*dx+(r-r0)*dr)/(dx*dx+dr*dr)))
        dm = min(dm, math.hypot(x-x0-t*dx, r-r0-t*dr))
    return dm
w = sorted((dwall(pts[i]), i) for i in range(N) if i%per >= 4)
print("closest non-base nodes to the profile:")
for d,i in w[:8]: print("d %.4f fiber %d node %d at %.3f %.3f %.3f" % (d, i//per, i%per, *pts[i]))
