/*
 * Declarations shared by the port's own files (not part of the platform interface board.h).
 */
#ifndef ROV_BOARD_INTERNAL_H
#define ROV_BOARD_INTERNAL_H

#include <stdbool.h>
#include <stdint.h>

#include "board.h"

/* fault.c: the common fault entry (asm; r0 = board_fault_kind, lr = EXC_RETURN). */
void board_fault_entry(void);
/* fault.c: moves the no-init fault record into board_last_fault(); called by board_init(). */
void board_fault_boot_capture(void);

/* clock.c: the clock tree; fills the record board_clock() returns. */
void board_clock_init(void);

/* semihost.c: ARM semihosting (only meaningful under a debugger or QEMU). */
__attribute__((noreturn)) void semihost_exit(int code);
void semihost_write0(const char *s);

/* can_bxcan.c / uart.c */
int bxcan_init(uint32_t pclk1_hz, uint32_t bitrate, bool loopback);
int bxcan_send(const board_can_frame *f);
int bxcan_send_polled(const board_can_frame *f);
int bxcan_receive(board_can_frame *f);
void bxcan_stats(board_can_stats *s);
int usart1_init(uint32_t pclk2_hz, uint32_t baud);
void usart1_write(const void *buf, size_t len);
size_t usart1_read(uint8_t *buf, size_t cap);
uint32_t usart1_rx_overruns(void);

#endif /* ROV_BOARD_INTERNAL_H */
