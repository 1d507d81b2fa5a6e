/*
 * Instruction counts on the emulated STM32F405 (QEMU netduinoplus2 with -icount shift=0).
 *
 * DWT_CYCCNT is not emulated; with -icount shift=0 every guest instruction advances virtual
 * time by 1 ns, and SysTick (processor clock, nominally 168 MHz) counts virtual time, so SysTick
 * ticks are proportional to instructions (about 5.95 instructions per tick). The ratio is not
 * assumed: a calibration loop with a known instruction count measures it. Each benchmark runs
 * BENCH_REPS times between two SysTick reads, which spreads the tick's quantisation over the
 * repetitions; the empty-loop overhead is subtracted. The timed functions are called through
 * noipa wrappers so the compiler cannot move work across the SysTick reads.
 *
 * Output through semihosting, one "m4_<name>_instr N" line per benchmark (see bench_list.inc).
 */
#include <math.h>
#include <stdint.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

#include "bench_fixtures.h"
#include "math/kin6.h"
#include "math/matn.h"
#include "stm32f405_regs.h"

int main(void);

#define BENCH_REPS 64u
#define CALIB_ITERS 100000u

/* Inputs (filled by init_inputs) and outputs of the benchmarks. */
static float g_eta[6];
static float g_nu[6];
static float g_out6[6];
static float g_a15[15 * 15];
static float g_b15[15 * 15];
static float g_p15[15 * 15];
static float g_c15[15 * 15];
static float g_w15[15 * 15];

static void init_inputs(void)
{
    const float eta[6] = {1.0f, -2.0f, 3.0f, 0.1f, -0.05f, 0.7f};
    const float nu[6] = {0.5f, 0.1f, -0.2f, 0.01f, 0.02f, -0.03f};
    for (unsigned i = 0; i < 6u; ++i) {
        g_eta[i] = eta[i];
        g_nu[i] = nu[i];
    }
    uint32_t s = 12345u;
    for (unsigned i = 0; i < 15u * 15u; ++i) {
        s = s * 1664525u + 1013904223u;
        const float u = (float)(s >> 8) * (1.0f / 16777216.0f) - 0.5f;
        g_a15[i] = u;
        g_b15[i] = 0.5f * u;
        g_p15[i] = 0.01f * u;
    }
    for (unsigned i = 0; i < 15u; ++i) {
        g_p15[i * 15u + i] += 2.0f; /* diagonally dominant: SPD after symmetrising */
    }
}

static void systick_start(void)
{
    SYST_CSR = 0u;
    SYST_RVR = SYST_RVR_MAX;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_ENABLE; /* no interrupt */
}

static inline uint32_t systick_now(void)
{
    return SYST_CVR;
}

/* Down-counter: elapsed = start - end modulo 2^24 (one wrap at most: < 2^24 ticks). */
static inline uint32_t ticks_between(uint32_t start, uint32_t end)
{
    return (start - end) & SYST_RVR_MAX;
}

/* Exactly 2 instructions per iteration (subs + bne), plus a few around it. */
__attribute__((noipa)) static void calib_loop(uint32_t n)
{
    __asm volatile("1: subs %0, %0, #1\n"
                   "   bne 1b\n"
                   : "+r"(n)
                   :
                   : "cc");
}

__attribute__((noipa)) static void empty_call(void)
{
    __asm volatile("" ::: "memory");
}

/* A fixture that could not be set up: the run fails (no figure is better than a wrong one). */
static void bench_require(bool ok)
{
    if (!ok) {
        printf("bench_m4: fixture set-up failed\n");
        exit(3);
    }
}

typedef void (*bench_fn)(void);

static uint32_t time_reps(bench_fn fn)
{
    const uint32_t t0 = systick_now();
    for (uint32_t r = 0; r < BENCH_REPS; ++r) {
        fn();
    }
    const uint32_t t1 = systick_now();
    return ticks_between(t0, t1);
}

#define BENCH(name, call)                                                                      \
    __attribute__((noipa)) static void bench_##name(void) { call; }                            \
    static void setup_##name(void) {}
#define BENCH_SETUP(name, setup, call)                                                         \
    __attribute__((noipa)) static void bench_##name(void) { call; }                            \
    static void setup_##name(void) { setup; }
#include "bench_list.inc"
#undef BENCH
#undef BENCH_SETUP

typedef struct {
    const char *name;
    void (*setup)(void);
    bench_fn run;
} bench_case;

#define BENCH(name, call) {#name, setup_##name, bench_##name},
#define BENCH_SETUP(name, setup, call) {#name, setup_##name, bench_##name},
static const bench_case k_cases[] = {
#include "bench_list.inc"
};
#undef BENCH
#undef BENCH_SETUP

int main(void)
{
    init_inputs();
    systick_start();
    /* Instructions per SysTick tick, from a loop of known length (2 per iteration). */
    const uint32_t c0 = systick_now();
    calib_loop(CALIB_ITERS);
    const uint32_t c1 = systick_now();
    const float instr_per_tick = (2.0f * (float)CALIB_ITERS) / (float)ticks_between(c0, c1);
    const uint32_t overhead = time_reps(empty_call);
    printf("m4_instr_per_systick %.3f\n", (double)instr_per_tick);
    for (size_t i = 0; i < sizeof k_cases / sizeof k_cases[0]; ++i) {
        k_cases[i].setup();
        k_cases[i].run(); /* warm: first-call effects out of the figure */
        const uint32_t ticks = time_reps(k_cases[i].run);
        const uint32_t net = (ticks > overhead) ? ticks - overhead : 0u;
        const float instr = (float)net * instr_per_tick / (float)BENCH_REPS;
        printf("m4_%s_instr %lu\n", k_cases[i].name, (unsigned long)lroundf(instr));
    }
    return 0;
}
