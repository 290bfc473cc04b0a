#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_test.h"

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

static unsigned long violations;
static int heap_allowed;

void skein_test_allow_heap(int allow) { heap_allowed = allow; }

static void violation(const char *what, size_t n)
{
    violations++;
    fail_msg("forbidden allocation: %s(%lu) inside skein (core/tools/tests must not allocate)",
             what, (unsigned long)n);
}

void *__wrap_malloc(size_t n)
{
    if (heap_allowed)
        return __real_malloc(n);
    violation("malloc", n);
    return 0;
}
void *__wrap_calloc(size_t n, size_t m)
{
    if (heap_allowed)
        return __real_calloc(n, m);
    violation("calloc", n * m);
    return 0;
}
void *__wrap_realloc(void *p, size_t n)
{
    if (heap_allowed)
        return __real_realloc(p, n);
    violation("realloc", n);
    return 0;
}
void __wrap_free(void *p)
{
    if (heap_allowed)
        __real_free(p);
    else if (p)
        violation("free", 0);
}

unsigned long skein_test_alloc_violations(void) { return violations; }

void *skein_test_alloc(size_t bytes)
{
    void *p = __real_calloc(1, bytes ? bytes : 1);
    if (!p)
        fail_msg("test could not get %lu bytes", (unsigned long)bytes);
    return p;
}

void skein_test_free(void *p) { __real_free(p); }

double skein_test_relerr(double a, double b, double floor_)
{
    double d = fabs(b) > floor_ ? fabs(b) : floor_;
    return fabs(a - b) / d;
}

void skein_test_interleave(size_t n, const double *x, const double *y, const double *z, double *xyz)
{
    size_t k;
    for (k = 0; k < n; k++) {
        xyz[3 * k] = x[k];
        xyz[3 * k + 1] = y[k];
        xyz[3 * k + 2] = z[k];
    }
}

void skein_test_bed30_params(skein_cell_params *p)
{
    skein_cell_params_default(p);
    p->sim.fiber.nodes = 12;
    p->sim.fiber.motor_force = 0.05;
    p->sim.gmres_tol = 1e-9;
    p->sim.stepper.length_tol = 1e-3;
    p->sim.stepper.dt_max = 2.0;
    p->dt = 0.5;
    p->radius = 2;
    p->wall_nodes = 600;
    p->count = 30;
    p->min_spacing = 0.0;
    p->perturbation = 0.0;
}
