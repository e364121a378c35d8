/* QEMU mps2-an386 (Cortex-M4F): 4 MiB ZBT SSRAM1 at 0x00000000 as flash (the vector table at 0),
   4 MiB SSRAM2/3 at 0x20000000 as RAM. Sized like the STM32F446RE where it matters (RAM use is
   measured, not assumed); the flash is larger so that a replay of recorded inputs fits beside
   the firmware. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
__stack_size__ = 4K;
INCLUDE sections.ld
