/*
 * cmocka 1.1.5's config.h for arm-none-eabi + newlib (rdimon semihosting), written by hand:
 * cmocka's own ConfigureChecks.cmake cannot link test programs on bare metal. What is off and
 * why: no siglongjmp (newlib has setjmp/longjmp only), no clock_gettime/timespec (no clock on
 * bare metal; cmocka then reports no timings), no thread-local storage (one thread), no
 * strsignal. signal.h stays on: cmocka's exception handler compiles against newlib's signal()
 * (never raised here: a fault goes to the board's fault handler, which exits non-zero).
 */
#define PACKAGE "cmocka"
#define VERSION "1.1.5"
#define HAVE_ASSERT_H 1
#define HAVE_INTTYPES_H 1
#define HAVE_MALLOC_H 1
#define HAVE_MEMORY_H 1
#define HAVE_SETJMP_H 1
#define HAVE_SIGNAL_H 1
#define HAVE_STDARG_H 1
#define HAVE_STDDEF_H 1
#define HAVE_STDINT_H 1
#define HAVE_STDIO_H 1
#define HAVE_STDLIB_H 1
#define HAVE_STRINGS_H 1
#define HAVE_STRING_H 1
#define HAVE_SYS_STAT_H 1
#define HAVE_SYS_TYPES_H 1
#define HAVE_TIME_H 1
#define HAVE_UNISTD_H 1
#define HAVE_CALLOC 1
#define HAVE_EXIT 1
#define HAVE_FPRINTF 1
#define HAVE_SNPRINTF 1
#define HAVE_VSNPRINTF 1
#define HAVE_FREE 1
#define HAVE_LONGJMP 1
#define HAVE_MALLOC 1
#define HAVE_MEMCPY 1
#define HAVE_MEMSET 1
#define HAVE_PRINTF 1
#define HAVE_SETJMP 1
#define HAVE_SIGNAL 1
#define HAVE_STRCMP 1
#define HAVE_STRCPY 1
#define WORDS_SIZEOF_VOID_P 4
/* Debian's newlib is built without C99 printf formats: "%zd" would print "zd". size_t is
 * unsigned int on arm-none-eabi, and cmocka's counts are small. */
#define PRIdS "d"
