/* Coarse rings (skein_wall_velocity_rings) against the full wall sum: docs/validation.md,
 * "Coarse rings". A spheroid of semi-axes a x 1 x 1 (wall at 1.04x) on the ring grid of
 * `nodes` nodes, a density sin 2x, cos(y + z), x y plus `rough` x (uniform - 1/2) per node (every
 * azimuthal mode), 3000 targets 0.01..0.31 inside the unscaled spheroid (a shell, as the fiber
 * nodes of a bed); for tol 1e-5 .. 1e-9: levels, pairs kept, 2-norm and largest error.
 * Build (the margin and K of core/wall/wall_rings.c can be overridden by compiling it too):
 *   cc -std=gnu99 -O2 -DSKEIN_PRESET_OOCYTE -Iinclude -Iport docs/data/wall_rings_calibration.c \
 *      build/obj/oocyte-posix-openblas/libskein.a -lm -lpthread -o cal
 *   ./cal 2.0 8000 0.3; ./cal 1.0 8000 0.3
 * (with -DSKEIN_WALL_RING_MARGIN=M -DRING_K=K core/wall/wall_rings.c compiled to an object
 * and linked before the library for other margins) */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <string.h>
#include "skein.h"
#define MAXN SKEIN_MAX_WALL_NODES
static skein_wall_geom g; static skein_wall_rings r;
static double qx[MAXN],qy[MAXN],qz[MAXN];
#define NT 3000
static double px[NT],py[NT],pz[NT],ux[NT],uy[NT],uz[NT],vx[NT],vy[NT],vz[NT];
static unsigned long s=5; static double ur(void){s=s*6364136223846793005UL+1442695040888963407UL;return (double)(s>>11)/9007199254740992.0;}
int main(int argc,char**argv){
  double a=atof(argv[1]), b=1.0, rough=atof(argv[3]); long nodes=atol(argv[2]); int nr,na,i;
  double ratio = a>1? skein_wall_meridian_ratio_spheroid(a,b):2.0;
  skein_wall_ring_grid_ratio(nodes,ratio,&nr,&na);
  skein_wall_geom_spheroid(&g,1.04*a,1.04*b,nr,na);
  for(i=0;i<(int)g.n;i++){qx[i]=sin(2*g.x[i])+rough*(ur()-.5);qy[i]=cos(g.y[i]+g.z[i])+rough*(ur()-.5);qz[i]=g.x[i]*g.y[i]+rough*(ur()-.5);}
  for(i=0;i<NT;i++){ /* shell: depth 0.04..1 (in units of b=1 scaled 0.3) */
    double th=acos(2*ur()-1), ph=2*M_PI*ur(), d=0.01+0.3*ur();
    px[i]=(a-d)*cos(th); py[i]=(b-d)*sin(th)*cos(ph); pz[i]=(b-d)*sin(th)*sin(ph);}
  memset(ux,0,sizeof ux);memset(uy,0,sizeof uy);memset(uz,0,sizeof uz);
  skein_wall_velocity(&g,qx,qy,qz,NT,px,py,pz,ux,uy,uz);
  for (double tol=1e-5; tol>=1e-9; tol/=10){
    double e2=0,m2=0,em=0,um=0;
    memset(vx,0,sizeof vx);memset(vy,0,sizeof vy);memset(vz,0,sizeof vz);
    skein_wall_rings_setup(&g,tol,&r);
    skein_wall_velocity_rings(&g,&r,qx,qy,qz,NT,px,py,pz,vx,vy,vz);
    for(i=0;i<NT;i++){double dx=vx[i]-ux[i],dy=vy[i]-uy[i],dz=vz[i]-uz[i],d2=dx*dx+dy*dy+dz*dz,u2=ux[i]*ux[i]+uy[i]*uy[i]+uz[i]*uz[i];e2+=d2;m2+=u2;if(sqrt(d2)>em)em=sqrt(d2);if(sqrt(u2)>um)um=sqrt(u2);}
    printf("a=%g %dx%d rough=%g tol %.0e: levels %d pairs %.3f err2 %.2e errmax %.2e\n",a,nr,na,rough,tol,r.levels,r.pairs/((double)NT*g.n),sqrt(e2/m2),em/um);
  }
  return 0;}
