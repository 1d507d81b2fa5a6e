/*
 * Clock tree (RM0090 6.2, 7.3): SYSCLK 168 MHz from the PLL, AHB 168, APB1 42, APB2 84 MHz,
 * 48 MHz for USB/SDIO. PLL from the 8 MHz HSE: M = 8 (1 MHz VCO input), N = 336 (336 MHz VCO),
 * P = 2, Q = 7. Flash 5 wait states at 2.7-3.6 V (RM0090 Table 10) with prefetch and caches.
 *
 * Every wait has a time-out (QEMU's RCC is a stub that reads 0: waiting for a ready bit there
 * would hang). Fallbacks, each recorded in board_clock()->flags:
 *   HSE not ready -> the PLL from HSI (16 MHz, M = 16: same VCO, same 168 MHz);
 *   PLL not locked -> SYSCLK stays on HSI 16 MHz, buses undivided;
 *   RCC reads all-zero (QEMU): nominal 168 MHz figures, which is the clock QEMU's
 *   netduinoplus2 runs SysTick from whatever RCC says.
 */
#include <stdint.h>

#include "board_internal.h"
#include "stm32f405_regs.h"

/* About 10 ms at 16 MHz, a few ms at 168 MHz: HSE start-up is specified at 2 ms typical
 * (STM32F405 datasheet, 6.3.7), PLL lock at 100-200 us. */
#define CLOCK_TIMEOUT_LOOPS 40000u

#define HSI_HZ 16000000u
#define HSE_HZ 8000000u
#define SYSCLK_HZ 168000000u

static board_clock_info s_clock = {HSI_HZ, HSI_HZ, HSI_HZ, HSI_HZ, 0u};

const board_clock_info *board_clock(void)
{
    return &s_clock;
}

static bool wait_set(const volatile uint32_t *reg, uint32_t mask, uint32_t value)
{
    for (uint32_t i = 0; i < CLOCK_TIMEOUT_LOOPS; ++i) {
        if ((*reg & mask) == value) {
            return true;
        }
    }
    return false;
}

void board_clock_init(void)
{
    uint32_t flags = 0u;
    /* After reset HSI is on and ready (RCC_CR reset value 0x0000 XX83); an RCC reading 0 is
     * not a real one. */
    if (RCC_CR == 0u) {
        s_clock.sysclk_hz = SYSCLK_HZ;
        s_clock.hclk_hz = SYSCLK_HZ;
        s_clock.pclk1_hz = SYSCLK_HZ / 4u;
        s_clock.pclk2_hz = SYSCLK_HZ / 2u;
        s_clock.flags = BOARD_CLK_RCC_STUB;
        return;
    }
    /* Scale 1 regulator for 168 MHz (RM0090 5.1.4); PWR needs its clock for the write. */
    RCC_APB1ENR |= RCC_APB1ENR_PWREN;
    (void)RCC_APB1ENR; /* RM0090 7.3.13 errata-style read-back: the clock is on before use */
    PWR_CR |= PWR_CR_VOS;

    uint32_t pllcfgr;
    RCC_CR |= RCC_CR_HSEON;
    if (wait_set(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY)) {
        flags |= BOARD_CLK_HSE;
        pllcfgr = RCC_PLLCFGR_PLLSRC_HSE | ((HSE_HZ / 1000000u) << RCC_PLLCFGR_PLLM_POS);
    } else {
        RCC_CR &= ~RCC_CR_HSEON;
        flags |= BOARD_CLK_HSE_TIMEOUT;
        pllcfgr = (HSI_HZ / 1000000u) << RCC_PLLCFGR_PLLM_POS;
    }
    pllcfgr |= (336u << RCC_PLLCFGR_PLLN_POS) | (7u << RCC_PLLCFGR_PLLQ_POS); /* PLLP = 0: /2 */
    RCC_CR &= ~RCC_CR_PLLON;
    (void)wait_set(&RCC_CR, RCC_CR_PLLRDY, 0u);
    RCC_PLLCFGR = pllcfgr;
    RCC_CR |= RCC_CR_PLLON;
    if (!wait_set(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY)) {
        RCC_CR &= ~RCC_CR_PLLON;
        s_clock.flags = flags | BOARD_CLK_PLL_TIMEOUT;
        return; /* HSI, undivided buses: the reset state */
    }
    /* Wait states before raising the clock (RM0090 3.5.1), read back to confirm. */
    FLASH_ACR = FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN | 5u;
    if ((FLASH_ACR & FLASH_ACR_LATENCY_MASK) != 5u) {
        s_clock.flags = flags | BOARD_CLK_SWITCH_TIMEOUT;
        return;
    }
    RCC_CFGR = (RCC_CFGR & ~((0xFu << RCC_CFGR_HPRE_POS) | (0x7u << RCC_CFGR_PPRE1_POS) |
                             (0x7u << RCC_CFGR_PPRE2_POS))) |
               (RCC_CFGR_PPRE_DIV4 << RCC_CFGR_PPRE1_POS) |
               (RCC_CFGR_PPRE_DIV2 << RCC_CFGR_PPRE2_POS);
    RCC_CFGR = (RCC_CFGR & ~RCC_CFGR_SW_MASK) | RCC_CFGR_SW_PLL;
    if (!wait_set(&RCC_CFGR, RCC_CFGR_SW_MASK << RCC_CFGR_SWS_POS,
                  RCC_CFGR_SW_PLL << RCC_CFGR_SWS_POS)) {
        /* Back to HSI with undivided buses, so the figures below stay true. */
        RCC_CFGR = RCC_CFGR_SW_HSI;
        s_clock.flags = flags | BOARD_CLK_SWITCH_TIMEOUT;
        return;
    }
    s_clock.sysclk_hz = SYSCLK_HZ;
    s_clock.hclk_hz = SYSCLK_HZ;
    s_clock.pclk1_hz = SYSCLK_HZ / 4u;
    s_clock.pclk2_hz = SYSCLK_HZ / 2u;
    s_clock.flags = flags | BOARD_CLK_PLL;
}
