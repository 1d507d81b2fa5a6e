/*
 * Board bring-up and the CAN transport switch: bxCAN1, or SLCAN over USART1 when built with
 * ROV_CAN_OVER_UART (the emulator has no bxCAN; benches without a transceiver).
 */
#include <stdint.h>
#include <string.h>

#include "board_internal.h"
#include "stm32f405_regs.h"

#ifdef ROV_CAN_OVER_UART
#include "ring.h"
#include "slcan_link.h"
#endif

static uint32_t s_reset_cause;

void board_config_default(board_config *cfg)
{
    cfg->uart_baud = 115200u;
    cfg->can_bitrate = 1000000u;
    cfg->can_loopback = false;
    cfg->slcan_start_open = false;
}

static uint32_t capture_reset_cause(void)
{
    const uint32_t csr = RCC_CSR;
    uint32_t c = 0u;
    c |= ((csr & RCC_CSR_PINRSTF) != 0u) ? BOARD_RESET_PIN : 0u;
    c |= ((csr & RCC_CSR_PORRSTF) != 0u) ? BOARD_RESET_POR : 0u;
    c |= ((csr & RCC_CSR_SFTRSTF) != 0u) ? BOARD_RESET_SOFTWARE : 0u;
    c |= ((csr & RCC_CSR_IWDGRSTF) != 0u) ? BOARD_RESET_IWDG : 0u;
    c |= ((csr & RCC_CSR_WWDGRSTF) != 0u) ? BOARD_RESET_WWDG : 0u;
    c |= ((csr & RCC_CSR_LPWRRSTF) != 0u) ? BOARD_RESET_LOWPOWER : 0u;
    c |= ((csr & RCC_CSR_BORRSTF) != 0u) ? BOARD_RESET_BROWNOUT : 0u;
    RCC_CSR = csr | RCC_CSR_RMVF;
    return c;
}

uint32_t board_reset_cause(void)
{
    return s_reset_cause;
}

#ifdef ROV_CAN_OVER_UART
#define SLINK_RX_RING 32u
static slink_t s_link;
static slcan_frame s_link_rx_storage[SLINK_RX_RING];
static ring_t s_link_rx;
static uint32_t s_link_rx_dropped;

static void link_write(void *user, const char *buf, size_t len)
{
    (void)user;
    usart1_write(buf, len);
}

static void to_slcan(const board_can_frame *f, slcan_frame *s)
{
    s->id = f->id;
    s->dlc = f->dlc;
    s->extended = f->extended;
    s->rtr = f->rtr;
    memcpy(s->data, f->data, sizeof s->data);
}

static void from_slcan(const slcan_frame *s, board_can_frame *f)
{
    f->id = s->id;
    f->dlc = s->dlc;
    f->extended = s->extended;
    f->rtr = s->rtr;
    memcpy(f->data, s->data, sizeof f->data);
}

static int link_send(const board_can_frame *f)
{
    if (f == NULL || f->dlc > 8u || f->id > (f->extended ? 0x1FFFFFFFu : 0x7FFu)) {
        return BOARD_EARG;
    }
    slcan_frame s;
    to_slcan(f, &s);
    const int rc = slink_send(&s_link, &s);
    return (rc == SLINK_OK) ? BOARD_OK : (rc == SLINK_ECLOSED) ? BOARD_ECLOSED : BOARD_EARG;
}

/* Drains the UART ring through the SLCAN reader into the frame ring (bounded by the UART
 * ring's size per call). */
static void link_poll(void)
{
    uint8_t buf[32];
    size_t n;
    while ((n = usart1_read(buf, sizeof buf)) > 0u) {
        for (size_t i = 0; i < n; ++i) {
            slcan_frame s;
            if (slink_push(&s_link, (char)buf[i], &s) == 1 && !ring_push(&s_link_rx, &s)) {
                ++s_link_rx_dropped;
            }
        }
    }
}
#endif

int board_init(const board_config *cfg)
{
    if (cfg == NULL) {
        return BOARD_EARG;
    }
    board_fault_boot_capture();
    s_reset_cause = capture_reset_cause();
    board_clock_init();
    const board_clock_info *clk = board_clock();
    int rc = usart1_init(clk->pclk2_hz, cfg->uart_baud);
    if (rc != BOARD_OK) {
        return rc;
    }
#ifdef ROV_CAN_OVER_UART
    (void)ring_init(&s_link_rx, s_link_rx_storage, (uint32_t)sizeof(slcan_frame), SLINK_RX_RING);
    (void)slink_init(&s_link, link_write, NULL, cfg->slcan_start_open);
#else
    rc = bxcan_init(clk->pclk1_hz, cfg->can_bitrate, cfg->can_loopback);
#endif
    __asm volatile("cpsie i" ::: "memory");
    return rc;
}

int board_can_send(const board_can_frame *f)
{
#ifdef ROV_CAN_OVER_UART
    return link_send(f);
#else
    return bxcan_send(f);
#endif
}

int board_can_send_polled(const board_can_frame *f)
{
#ifdef ROV_CAN_OVER_UART
    return link_send(f); /* the UART side is polled already */
#else
    return bxcan_send_polled(f);
#endif
}

int board_can_receive(board_can_frame *f)
{
    if (f == NULL) {
        return BOARD_EARG;
    }
#ifdef ROV_CAN_OVER_UART
    link_poll();
    slcan_frame s;
    if (!ring_pop(&s_link_rx, &s)) {
        return 0;
    }
    from_slcan(&s, f);
    return 1;
#else
    return bxcan_receive(f);
#endif
}

void board_can_stats_get(board_can_stats *s)
{
#ifdef ROV_CAN_OVER_UART
    memset(s, 0, sizeof *s);
    s->rx_frames = s_link.stats.rx_frames;
    s->rx_overruns = s_link_rx_dropped + usart1_rx_overruns();
    s->rx_errors = s_link.stats.rx_errors;
    s->tx_frames = s_link.stats.tx_frames;
    s->tx_dropped = s_link.stats.tx_closed;
#else
    bxcan_stats(s);
#endif
}

void board_uart_write(const void *buf, size_t len)
{
    usart1_write(buf, len);
}

size_t board_uart_read(uint8_t *buf, size_t cap)
{
    return usart1_read(buf, cap);
}

uint32_t board_uart_rx_overruns(void)
{
    return usart1_rx_overruns();
}
