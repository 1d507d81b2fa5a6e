/*
 * SysTick fixed-rate scheduler (PM0214 4.5): SysTick interrupts at the control rate from the
 * processor clock; the main loop sleeps in board_sched_wait() until the next tick. Time between
 * ticks is interpolated from the SysTick down-counter, so board_time_us() has 1 us resolution.
 */
#include <stdint.h>

#include "board_internal.h"
#include "stm32f405_regs.h"

void SysTick_Handler(void);

#define SYSTICK_PRIO 4u /* above CAN (5) and UART (6): the time base never waits on them */

static volatile uint32_t s_ticks;
static uint32_t s_consumed;
static uint32_t s_overruns;
static uint32_t s_reload;
static uint32_t s_period_us;
static uint32_t s_cycles_per_us;
static float s_period_s;

int board_sched_start(uint32_t rate_hz)
{
    const uint32_t hz = board_clock()->sysclk_hz;
    if (rate_hz == 0u || rate_hz > 1000u || hz / rate_hz - 1u > SYST_RVR_MAX ||
        1000000u % rate_hz != 0u) {
        return BOARD_EARG;
    }
    s_reload = hz / rate_hz - 1u;
    s_period_us = 1000000u / rate_hz;
    s_cycles_per_us = hz / 1000000u;
    s_period_s = 1.0f / (float)rate_hz;
    s_ticks = 0u;
    s_consumed = 0u;
    s_overruns = 0u;
    SYST_CSR = 0u;
    SYST_RVR = s_reload;
    SYST_CVR = 0u;
    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | ((SYSTICK_PRIO << (8u - NVIC_PRIO_BITS)) << 24);
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
    return BOARD_OK;
}

void SysTick_Handler(void)
{
    s_ticks = s_ticks + 1u;
}

uint32_t board_sched_wait(void)
{
    while (s_ticks == s_consumed) {
        __asm volatile("wfi" ::: "memory");
    }
    const uint32_t now = s_ticks;
    s_overruns += now - s_consumed - 1u;
    s_consumed = now;
    return now;
}

void board_idle(void)
{
    __asm volatile("wfi" ::: "memory");
}

uint32_t board_sched_ticks(void)
{
    return s_ticks;
}

uint32_t board_sched_overruns(void)
{
    return s_overruns;
}

float board_sched_period_s(void)
{
    return s_period_s;
}

uint64_t board_time_us(void)
{
    uint32_t t1;
    uint32_t t2;
    uint32_t cvr;
    do { /* a tick between the two reads: try again */
        t1 = s_ticks;
        cvr = SYST_CVR;
        t2 = s_ticks;
    } while (t1 != t2);
    const uint32_t sub = (s_cycles_per_us != 0u) ? (s_reload - cvr) / s_cycles_per_us : 0u;
    return (uint64_t)t1 * s_period_us + sub;
}
