/* Replays every input kept under tests/fuzz/regressions/<target>/ through the libFuzzer target
 * code (tests/fuzz/fuzz_*.c, compiled here without their libFuzzer entry point), so a fixed
 * crash stays fixed in every ctest run, ASan build included. A target's invariant violation
 * traps and fails this test. */
#define _POSIX_C_SOURCE 200809L

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <string.h>

#define FUZZ_NO_ENTRY 1
#include "../../fuzz/fuzz_can_decode.c"
#include "../../fuzz/fuzz_slcan.c"

#define MAX_INPUT 65536u

typedef int (*fuzz_fn)(const uint8_t *data, size_t size);

/* tests/c/proto/<this file> -> tests/fuzz/regressions/<target> */
static void regression_dir(const char *target, char *out, size_t cap)
{
    const char *file = __FILE__;
    const char *slash = strrchr(file, '/');
    const int dir_len = (slash != NULL) ? (int)(slash - file) : 1;
    const char *dir = (slash != NULL) ? file : ".";
    const int n = snprintf(out, cap, "%.*s/../../fuzz/regressions/%s", dir_len, dir, target);
    assert_true((n > 0) && ((size_t)n < cap));
}

static size_t replay_dir(const char *target, fuzz_fn fn)
{
    char dir[1024];
    regression_dir(target, dir, sizeof dir);
    DIR *d = opendir(dir);
    if (d == NULL) {
        fail_msg("cannot open %s", dir);
    }
    static uint8_t buf[MAX_INPUT];
    size_t replayed = 0;
    const struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') {
            continue;
        }
        char path[1400];
        const int n = snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        assert_true((n > 0) && ((size_t)n < sizeof path));
        FILE *f = fopen(path, "rb");
        assert_non_null(f);
        const size_t len = fread(buf, 1, sizeof buf, f);
        (void)fclose(f);
        assert_int_equal(fn(buf, len), 0);
        replayed++;
    }
    (void)closedir(d);
    return replayed;
}

static void test_fuzz_regressions_slcan_replay_clean(void **state)
{
    (void)state;
    assert_true(replay_dir("slcan", fuzz_slcan_one) >= 1u);
}

static void test_fuzz_regressions_can_decode_replay_clean(void **state)
{
    (void)state;
    assert_true(replay_dir("can_decode", fuzz_can_decode_one) >= 1u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fuzz_regressions_slcan_replay_clean),
        cmocka_unit_test(test_fuzz_regressions_can_decode_replay_clean),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
