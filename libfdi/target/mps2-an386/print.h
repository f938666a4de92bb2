/* print.h - numbers to text for the target images, without printf (newlib's
 * printf would bring the heap, locale tables and its own syscalls). */
#ifndef PRINT_H
#define PRINT_H

#include <stdint.h>

void print_str(const char *s);
void print_u32(uint32_t v);
void print_i32(int32_t v);
/* v / 10 with one decimal, e.g. 12345 -> "1234.5" */
void print_tenths(uint32_t v);
/* Nine significant digits, "-1.23456789e+02" (diagnostics, not exact). */
void print_real(double x);

#endif
