/* ARM semihosting (bkpt 0xAB): text out and exit, enough for a PIL run under QEMU. */
#ifndef PIL_SEMIHOST_H
#define PIL_SEMIHOST_H

/* Write a NUL-terminated string to the host's stdout (SYS_WRITE0). */
void sh_write0(const char *text);

/* Stop the emulator: status 0 is a normal exit, anything else an error (SYS_EXIT). */
void sh_exit(int status) __attribute__((noreturn));

#endif
