#include "FMM_C"
#include <stdio.h>
#include <time.h>
static double now(void){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+1e-9*t.tv_nsec;}
#define NA 600
static double ax[NA],ay[NA],az[NA],fa[3][NA],bx[NA],by[NA],bz[NA],fb[3][NA],ua[3][NA],ub[3][NA],part[64*24];
int main(void){
  int i,rep; double t0,t1,t2;
  for(i=0;i<NA;i++){ax[i]=(i%17)*0.07;ay[i]=(i%23)*0.05;az[i]=i*0.001;bx[i]=1.3+(i%19)*0.06;by[i]=(i%13)*0.08;bz[i]=i*0.0012;
   fa[0][i]=fa[1][i]=fa[2][i]=1.0/(i+1); fb[0][i]=fb[1][i]=fb[2][i]=0.5/(i+2);}
  t0=now();
  for(rep=0;rep<200;rep++){
    skein_stokeslet_sum(NA,ax,ay,az,NA,bx,by,bz,fb[0],fb[1],fb[2],1.0,ua[0],ua[1],ua[2]);
    skein_stokeslet_sum(NA,bx,by,bz,NA,ax,ay,az,fa[0],fa[1],fa[2],1.0,ub[0],ub[1],ub[2]);
  }
  t1=now();
  for(rep=0;rep<200;rep++){
    size_t i0,j0,j; 
    for(i0=0;i0<NA;i0+=64){ size_t i1=i0+64<NA?i0+64:NA; memset(part,0,sizeof part);
      for(j0=0;j0<NA;j0+=SYM_CHUNK){ size_t j1=j0+SYM_CHUNK<NA?j0+SYM_CHUNK:NA;
        for(j=i0;j<i1;j++){ double a[3]={ax[j],ay[j],az[j]}, g[3]={fa[0][j],fa[1][j],fa[2][j]};
          sym_part(a,g,j0,j1,NA,bx,by,bz,fb[0],fb[1],fb[2],ub[0],ub[1],ub[2],part+(j-i0)*24);}}
      for(j=i0;j<i1;j++) ua[0][j]+=skein_lanes_total(part+(j-i0)*24);
    }
  }
  t2=now();
  printf("two directions: %.3f ns/pair-direction; sym: %.3f ns/pair  ratio %.2f\n",(t1-t0)/(200.0*2*NA*NA)*1e9,(t2-t1)/(200.0*NA*NA)*1e9,(t1-t0)/(t2-t1));
  return (int)ua[0][3]&1;
}
