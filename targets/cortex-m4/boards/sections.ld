/* Output sections shared by the boards; the board script defines MEMORY (FLASH, RAM) and
   __stack_size__, then INCLUDEs this. .text and .rodata stay apart so that tools/size-report
   shows code and tables separately. */
ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text .text.* .gnu.linkonce.t.*) *(.glue_7) *(.glue_7t) . = ALIGN(4); } > FLASH
  .rodata : { *(.rodata .rodata.* .gnu.linkonce.r.*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .init_array : {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH
  .data : {
    . = ALIGN(4);
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);
  .bss (NOLOAD) : {
    . = ALIGN(4);
    __bss_start__ = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM
  .stack (NOLOAD) : {
    . = ALIGN(8);
    __stack_bottom__ = .;
    . += __stack_size__;
    __stack_top__ = .;
  } > RAM
  /* picolibc's errno is thread-local: the firmware links nothing that sets it (-fno-math-errno),
     and the post-link check fails if anything reads the thread pointer. */
  .tdata : { *(.tdata .tdata.*) } > RAM
  .tbss : { *(.tbss .tbss.*) } > RAM
  /DISCARD/ : { *(.ARM.attributes.discard) }
}
