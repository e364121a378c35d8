/* STM32F446RE (NUCLEO-F446RE): 512 KiB flash at 0x08000000 (aliased at 0 when booting from
   flash), 128 KiB SRAM (SRAM1 112 KiB + SRAM2 16 KiB, contiguous) at 0x20000000. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 512K
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
__stack_size__ = 4K;
INCLUDE sections.ld
