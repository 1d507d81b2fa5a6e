#include "math/angle.h"

#include <math.h>

float angle_wrap_pi(float a_rad)
{
    if (!isfinite(a_rad)) {
        return a_rad;
    }
    if (a_rad >= -ROV_PI_F && a_rad < ROV_PI_F) {
        return a_rad;
    }
    float r = fmodf(a_rad + ROV_PI_F, ROV_TWO_PI_F);
    if (r < 0.0f) {
        r += ROV_TWO_PI_F;
    }
    r -= ROV_PI_F;
    /* Rounding of r - pi can land exactly on +pi; keep the interval half-open. */
    if (r >= ROV_PI_F) {
        r -= ROV_TWO_PI_F;
    }
    return r;
}
