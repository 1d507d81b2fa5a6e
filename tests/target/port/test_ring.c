/* SPSC ring of the port (ring.h): order, full/empty, wrap-around of the free-running indices. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "ring.h"

int main(void);

static void test_ring_rejects_bad_geometry(void **state)
{
    (void)state;
    ring_t r;
    uint32_t storage[8];
    assert_int_equal(ring_init(&r, storage, 4u, 6u), RING_EARG);   /* not a power of two */
    assert_int_equal(ring_init(&r, storage, 4u, 1u), RING_EARG);   /* too small */
    assert_int_equal(ring_init(&r, storage, 0u, 8u), RING_EARG);   /* no element size */
    assert_int_equal(ring_init(NULL, storage, 4u, 8u), RING_EARG);
    assert_int_equal(ring_init(&r, NULL, 4u, 8u), RING_EARG);
    assert_int_equal(ring_init(&r, storage, 4u, 8u), RING_OK);
}

static void test_ring_keeps_order_and_counts_drops_when_full(void **state)
{
    (void)state;
    ring_t r;
    uint32_t storage[4];
    assert_int_equal(ring_init(&r, storage, 4u, 4u), RING_OK);
    for (uint32_t i = 0; i < 4u; ++i) {
        assert_true(ring_push(&r, &i));
    }
    const uint32_t extra = 99u;
    assert_false(ring_push(&r, &extra));
    assert_int_equal(r.dropped, 1);
    assert_int_equal(ring_count(&r), 4);
    for (uint32_t i = 0; i < 4u; ++i) {
        uint32_t v = 0u;
        assert_true(ring_pop(&r, &v));
        assert_int_equal(v, i);
    }
    uint32_t v = 0u;
    assert_false(ring_pop(&r, &v));
}

static void test_ring_survives_index_wrap_around(void **state)
{
    (void)state;
    ring_t r;
    uint8_t storage[8];
    assert_int_equal(ring_init(&r, storage, 1u, 8u), RING_OK);
    /* Start just below the 32-bit wrap of the free-running counters. */
    r.head = 0xFFFFFFFCu;
    r.tail = 0xFFFFFFFCu;
    for (uint32_t round = 0; round < 5u; ++round) {
        for (uint8_t i = 0; i < 6u; ++i) {
            const uint8_t c = (uint8_t)(round * 10u + i);
            assert_true(ring_push(&r, &c));
        }
        assert_int_equal(ring_count(&r), 6);
        for (uint8_t i = 0; i < 6u; ++i) {
            uint8_t c = 0u;
            assert_true(ring_pop(&r, &c));
            assert_int_equal(c, round * 10u + i);
        }
    }
    assert_int_equal(r.dropped, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ring_rejects_bad_geometry),
        cmocka_unit_test(test_ring_keeps_order_and_counts_drops_when_full),
        cmocka_unit_test(test_ring_survives_index_wrap_around),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
