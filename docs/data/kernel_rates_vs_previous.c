#include <stdio.h>
#include <time.h>
#include "skein.h"
#include "skein_stokes.h"
#include "skein_port.h"
skein_status old_stokeslet_sum(size_t, const double *, const double *, const double *, size_t, const double *, const double *, const double *, const double *, const double *, const double *, double, double *, double *, double *);
skein_status old_stresslet_sum(size_t, const double *, const double *, const double *, size_t, const double *, const double *, const double *, const double *, const double *, const double *, const double *, const double *, const double *, const double *, const double *, const double *, double *, double *, double *);
#define NS 2048
static double sx[NS], sy[NS], sz[NS], fx[NS], fy[NS], fz[NS], nx[NS], ny[NS], nz[NS], ux[NS], uy[NS], uz[NS];
static double now(void){struct timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID,&t); return t.tv_sec+1e-9*t.tv_nsec;}
int main(void){
  unsigned long s=1; int i, r; double best[4]={0,0,0,0};
  for(i=0;i<NS;i++){double *a[9]={sx,sy,sz,fx,fy,fz,nx,ny,nz}; int k; for(k=0;k<9;k++){s=s*6364136223846793005UL+1442695040888963407UL; a[k][i]=(double)(s>>11)/9007199254740992.0;}}
  skein_port_set_threads(1);
  for(r=0;r<60;r++){ int k; for(k=0;k<4;k++){ double t=now(), rate;
      if(k==0) old_stokeslet_sum(NS,sx,sy,sz,NS,sx,sy,sz,fx,fy,fz,1.0,ux,uy,uz);
      if(k==1) skein_stokeslet_sum(NS,sx,sy,sz,NS,sx,sy,sz,fx,fy,fz,1.0,ux,uy,uz);
      if(k==2) old_stresslet_sum(NS,sx,sy,sz,NS,sx,sy,sz,fx,fy,fz,nx,ny,nz,NULL,NULL,NULL,ux,uy,uz);
      if(k==3) skein_stresslet_sum(NS,sx,sy,sz,NS,sx,sy,sz,fx,fy,fz,nx,ny,nz,NULL,NULL,NULL,ux,uy,uz);
      rate=(double)NS*NS/(now()-t); if(rate>best[k]) best[k]=rate; } }
  printf("stokeslet old %.3e new %.3e new/old %.3f\nstresslet old %.3e new %.3e new/old %.3f\n",best[0],best[1],best[1]/best[0],best[2],best[3],best[3]/best[2]);
  return 0; }
