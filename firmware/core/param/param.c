#include "param/param.h"

#include <math.h>
#include <string.h>

static float *param_ptr(void *base, const param_desc *d)
{
    return (float *)(void *)((char *)base + d->offset);
}

static float param_read(const void *base, const param_desc *d)
{
    float v;
    memcpy(&v, (const char *)base + d->offset, sizeof v);
    return v;
}

int param_find(const param_table *t, const char *name)
{
    if (t == NULL || name == NULL) {
        return PARAM_ENOTFOUND;
    }
    for (size_t i = 0; i < t->count; ++i) {
        if (strcmp(t->desc[i].name, name) == 0) {
            return (int)i;
        }
    }
    return PARAM_ENOTFOUND;
}

int param_set(const param_table *t, void *base, const char *name, float value)
{
    if (base == NULL) {
        return PARAM_EARG;
    }
    const int i = param_find(t, name);
    if (i < 0) {
        return i;
    }
    const param_desc *d = &t->desc[i];
    if (!isfinite(value) || value < d->min || value > d->max) {
        return PARAM_ERANGE;
    }
    *param_ptr(base, d) = value;
    return PARAM_OK;
}

int param_get(const param_table *t, const void *base, const char *name, float *value)
{
    if (base == NULL || value == NULL) {
        return PARAM_EARG;
    }
    const int i = param_find(t, name);
    if (i < 0) {
        return i;
    }
    *value = param_read(base, &t->desc[i]);
    return PARAM_OK;
}

int param_validate(const param_table *t, const void *base, size_t *bad_index)
{
    if (t == NULL || base == NULL) {
        return PARAM_EARG;
    }
    for (size_t i = 0; i < t->count; ++i) {
        const float v = param_read(base, &t->desc[i]);
        if (!isfinite(v) || v < t->desc[i].min || v > t->desc[i].max) {
            if (bad_index != NULL) {
                *bad_index = i;
            }
            return PARAM_ERANGE;
        }
    }
    return PARAM_OK;
}
