/**
 * @file ring.h
 * @brief Single-producer single-consumer ring of fixed-size elements: an ISR pushes, the main
 *        loop pops (or the other way round), no lock needed on a single-core Cortex-M.
 *
 * The caller owns the storage: cap elements of elem_size bytes, cap a power of two (2..65536).
 * One slot is never wasted: head and tail are free-running 32-bit counters.
 * Portable C99 (no MCU dependency): the on-target tests exercise it directly.
 * push and pop are O(elem_size); neither blocks nor allocates.
 */
#ifndef ROV_RING_H
#define ROV_RING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint8_t *buf;
    uint32_t elem_size;
    uint32_t mask;             /**< cap - 1 */
    volatile uint32_t head;    /**< written by the producer only */
    volatile uint32_t tail;    /**< written by the consumer only */
    volatile uint32_t dropped; /**< pushes refused because the ring was full (producer) */
} ring_t;

#define RING_OK 0
#define RING_EARG (-2)

/** Sets up r over storage (cap * elem_size bytes). RING_EARG: NULL, elem_size 0, cap not a
 *  power of two in 2..65536. */
int ring_init(ring_t *r, void *storage, uint32_t elem_size, uint32_t cap);
/** Copies one element in. false (and dropped counted) when full. Producer side only. */
bool ring_push(ring_t *r, const void *elem);
/** Copies the oldest element out. false when empty. Consumer side only. */
bool ring_pop(ring_t *r, void *elem);
/** Elements waiting (a snapshot: either side may call it). */
uint32_t ring_count(const ring_t *r);

#endif /* ROV_RING_H */
