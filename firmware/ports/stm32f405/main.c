/*
 * Firmware entry for the STM32F405 board: bring-up, then the fixed-rate control loop.
 *
 *   board_init -> safe hook -> port_app_init -> watchdog -> scheduler
 *   every tick: received frames -> port_app_on_frame; port_app_cycle; watchdog kick
 *
 * QEMU test images only (tests/target/CMakeLists.txt), never in rov_fw:
 *   ROV_RUN_TICKS       leave after that many ticks with exit code 0, or 0x2n when a check
 *                       failed, so CTest can run the image as a test;
 *   ROV_FAULT_AT_TICK   write to a reserved address at that tick: the BusFault path must send
 *                       the zero command through the safe hook and exit with 0x43.
 */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "port_app.h"

#ifndef ROV_WATCHDOG_MS
#define ROV_WATCHDOG_MS 100u /* 20 control periods at 200 Hz */
#endif
#ifndef ROV_RUN_TICKS
#define ROV_RUN_TICKS 0u
#endif
/* Frames taken per cycle: bounds the cycle time under a flood (the ring holds 32). */
#define RX_BUDGET 64u

int main(void);

/* The ready banner starts with a character no SLCAN reader takes for a frame (python-can reads
 * T t R r x d D b B as frames): hosts may wait for it, adapters ignore it. It carries the clock
 * flags, the reset cause and the previous boot's fault (kind and PC), all in hex:
 * "#ROV_FW ready clk=XX rst=XX fault=K@XXXXXXXX\r". */
static size_t put_hex(char *out, uint32_t v, unsigned digits)
{
    static const char k_hex[] = "0123456789ABCDEF";
    for (unsigned i = 0; i < digits; ++i) {
        out[i] = k_hex[(v >> (4u * (digits - 1u - i))) & 0xFu];
    }
    return digits;
}

static size_t put_str(char *out, const char *s)
{
    size_t n = 0;
    while (s[n] != '\0') {
        out[n] = s[n];
        ++n;
    }
    return n;
}

/* noinline: its 64-byte buffer must not stay in main's frame for the whole control loop
 * (it counted towards the worst-case stack of every cycle). */
static __attribute__((noinline)) void send_banner(void)
{
    char b[64];
    size_t n = put_str(b, "\r#ROV_FW ready clk=");
    n += put_hex(&b[n], board_clock()->flags, 2u);
    n += put_str(&b[n], " rst=");
    n += put_hex(&b[n], board_reset_cause(), 2u);
    n += put_str(&b[n], " fault=");
    const board_fault_record *f = board_last_fault();
    n += put_hex(&b[n], (f != NULL) ? f->kind : 0u, 1u);
    b[n++] = '@';
    n += put_hex(&b[n], (f != NULL) ? f->pc : 0u, 8u);
    b[n++] = '\r';
    board_uart_write(b, n);
}

int main(void)
{
    board_config cfg;
    board_config_default(&cfg);
#ifdef ROV_SLCAN_START_OPEN
    cfg.slcan_start_open = true;
#endif
    /* BOARD_EHW (CAN did not start) is not fatal: the loop runs, the app sees no frames and
     * its sends fail, so the thrusters stay at 0 V; the stats say why. */
    const int init_rc = board_init(&cfg);
    (void)init_rc; /* checked by the smoke run; the real loop runs regardless */
    board_set_safe_hook(port_app_safe_outputs);
    (void)port_app_init();
    send_banner();
    (void)board_watchdog_start(ROV_WATCHDOG_MS);
    if (board_sched_start(port_app_rate_hz()) != BOARD_OK) {
        board_reset(0x21);
    }
    const float period_s = board_sched_period_s();
    const bool lockstep = port_app_lockstep();
    for (;;) {
        uint32_t tick;
        if (lockstep) {
            /* The host's HilTick frames are the clock: look at the receive path on every
             * wake-up (UART/CAN interrupt, or SysTick at the latest). */
            board_idle();
            tick = board_sched_ticks();
        } else {
            tick = board_sched_wait();
        }
        const float t_s = (float)tick * period_s;
        board_can_frame f;
        for (uint32_t n = 0; n < RX_BUDGET && board_can_receive(&f) == 1; ++n) {
            port_app_on_frame(&f, t_s);
        }
        if (!lockstep) {
            port_app_cycle(t_s);
        }
        board_watchdog_kick();
#ifdef ROV_FAULT_AT_TICK
        if (tick == ROV_FAULT_AT_TICK) {
            *(volatile uint32_t *)(uintptr_t)0x1FFFFFF0u = 1u; /* reserved: BusFault */
        }
#endif
#if ROV_RUN_TICKS > 0
        if (tick >= ROV_RUN_TICKS) {
            /* Smoke-run checks: scheduler kept its rate, nothing overran. */
            const uint64_t us = board_time_us();
            const uint64_t expect_us = (uint64_t)tick * (1000000u / port_app_rate_hz());
            const int bad_time = (us < expect_us || us > expect_us + 1000000u / 200u);
            const int rc = (init_rc < 0 && init_rc != BOARD_EHW) ? 0x22 : bad_time ? 0x23 : 0;
            board_reset(rc);
        }
#endif
    }
}
