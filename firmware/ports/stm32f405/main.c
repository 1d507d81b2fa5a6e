/*
 * Firmware entry for the STM32F405 board. Until the application and board support arrive
 * this exercises the core's math so the image links the same sources the native build tests.
 */
#include "math/kin6.h"

int main(void);

static volatile float g_sink[6];

int main(void)
{
    const float eta[6] = {0.0f, 0.0f, 1.0f, 0.05f, -0.02f, 0.3f};
    const float nu[6] = {0.5f, 0.0f, 0.1f, 0.0f, 0.0f, 0.05f};
    float d[6];
    (void)kin6_j_mul(eta, nu, d);
    for (int i = 0; i < 6; ++i) {
        g_sink[i] = d[i];
    }
    return 0;
}
