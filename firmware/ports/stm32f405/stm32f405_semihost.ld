/* Test and benchmark images (tests/target, tools/target): the same memory as stm32f405.ld, but
 * laid out for newlib + rdimon semihosting, which needs a heap for stdio buffers:
 * [ .data | .bss | heap (from `end`) ... stack ] with the stack at the top of SRAM. rdimon's
 * _sbrk grows the heap from `end` and refuses to pass SP or __heap_limit (set by the start-up
 * code to _heap_limit). The firmware image keeps no heap; only these separate images do.
 */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_stack_size = DEFINED(_stack_size) ? _stack_size : 0x8000;
_estack = ORIGIN(RAM) + LENGTH(RAM);
_sstack = _estack - _stack_size;

SECTIONS
{
  .isr_vector : { . = ALIGN(512); KEEP(*(.isr_vector)) } > FLASH

  .text : {
    *(.text*)
    *(.rodata*)
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  _sidata = LOADADDR(.data);
  .data : {
    . = ALIGN(4);
    _sdata = .;
    *(.data*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) : {
    . = ALIGN(4);
    _sbss = .;
    *(.bss*) *(COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM

  .noinit (NOLOAD) : { . = ALIGN(4); *(.noinit*) . = ALIGN(8); } > RAM

  end = .;            /* rdimon's _sbrk starts the heap here */
  _heap_limit = _sstack;
}

ASSERT(end + 0x4000 <= _sstack, "RAM overflow: less than 16 KiB of heap left for stdio")
