/* port_cycles.h: the cycle counter both ports share (skein_port_cycles in skein_port.h says
 * which counter each CPU gives). Included by exactly one .c file per port build. */
#ifndef SKEIN_PORT_CYCLES_H
#define SKEIN_PORT_CYCLES_H

#include <stdint.h>

#if defined(__GNUC__) && (defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__) || \
                          defined(__ARM_ARCH_8M_MAIN__) || defined(__ARM_ARCH_8_1M_MAIN__))
/* Cortex-M with the DWT unit (ARMv7-M Architecture Reference Manual, C1.8): bare metal only,
 * so only the null port is built for it. */
#define SKEIN_DEMCR (*(volatile uint32_t *)0xE000EDFCu)
#define SKEIN_DWT_CTRL (*(volatile uint32_t *)0xE0001000u)
#define SKEIN_DWT_CYCCNT (*(volatile uint32_t *)0xE0001004u)
#define SKEIN_DWT_LAR (*(volatile uint32_t *)0xE0001FB0u)
static uint64_t port_cycles(void)
{
    static int enabled;
    static uint32_t last;
    static uint64_t high;
    uint32_t now;
    if (!enabled) {
        SKEIN_DEMCR |= 1u << 24;    /* TRCENA: power the DWT */
        SKEIN_DWT_LAR = 0xC5ACCE55u; /* unlock software access (Cortex-M7) */
        SKEIN_DWT_CYCCNT = 0;
        SKEIN_DWT_CTRL |= 1u;       /* CYCCNTENA */
        enabled = 1;
    }
    now = SKEIN_DWT_CYCCNT;
    if (now < last)
        high += (uint64_t)1 << 32;
    last = now;
    return high | now;
}
#elif defined(__GNUC__) && defined(__x86_64__)
static uint64_t port_cycles(void)
{
    uint32_t lo, hi;
    __asm__ __volatile__("rdtsc" : "=a"(lo), "=d"(hi));
    return ((uint64_t)hi << 32) | lo;
}
#elif defined(__GNUC__) && defined(__aarch64__)
static uint64_t port_cycles(void)
{
    uint64_t v;
    __asm__ __volatile__("mrs %0, cntvct_el0" : "=r"(v));
    return v;
}
#else
static uint64_t port_cycles(void) { return 0; }
#endif

#endif
