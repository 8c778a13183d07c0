/* QEMU's mps2-an386 board (Cortex-M4): 4 MiB of code RAM at 0x00000000, where the vector
   table is read at reset, and 4 MiB of data RAM at 0x20000000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
