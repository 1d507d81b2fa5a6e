/* SPSC ring: see ring.h. */
#include "ring.h"

#include <string.h>

/* The element copy must land before the index that publishes it; on one core a compiler
 * barrier is enough (the M4 does not reorder its own stores as seen by its own ISRs). */
#if defined(__GNUC__)
#define RING_BARRIER() __asm__ volatile("" ::: "memory")
#else
#define RING_BARRIER() ((void)0)
#endif

int ring_init(ring_t *r, void *storage, uint32_t elem_size, uint32_t cap)
{
    if (r == NULL || storage == NULL || elem_size == 0u || cap < 2u || cap > 65536u ||
        (cap & (cap - 1u)) != 0u) {
        return RING_EARG;
    }
    r->buf = (uint8_t *)storage;
    r->elem_size = elem_size;
    r->mask = cap - 1u;
    r->head = 0u;
    r->tail = 0u;
    r->dropped = 0u;
    return RING_OK;
}

bool ring_push(ring_t *r, const void *elem)
{
    const uint32_t head = r->head;
    if (head - r->tail > r->mask) {
        r->dropped = r->dropped + 1u;
        return false;
    }
    memcpy(&r->buf[(head & r->mask) * r->elem_size], elem, r->elem_size);
    RING_BARRIER();
    r->head = head + 1u;
    return true;
}

bool ring_pop(ring_t *r, void *elem)
{
    const uint32_t tail = r->tail;
    if (r->head == tail) {
        return false;
    }
    RING_BARRIER();
    memcpy(elem, &r->buf[(tail & r->mask) * r->elem_size], r->elem_size);
    RING_BARRIER();
    r->tail = tail + 1u;
    return true;
}

uint32_t ring_count(const ring_t *r)
{
    return r->head - r->tail;
}
