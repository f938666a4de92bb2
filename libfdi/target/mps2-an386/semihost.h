/* semihost.h - the two Arm semihosting calls the target images need: text
 * to the host's stdout and the exit status (QEMU: -semihosting-config
 * enable=on,target=native). No libc stdio, so no heap and no syscalls. */
#ifndef SEMIHOST_H
#define SEMIHOST_H

/* SYS_WRITE0: a NUL-terminated string to the debug console. */
void semi_write0(const char *text);

/* SYS_EXIT: stop the machine. QEMU exits 0 for ADP_Stopped_ApplicationExit
 * (pass != 0) and 1 for any other reason (pass == 0). */
void semi_exit(int pass);

#endif
