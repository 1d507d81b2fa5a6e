#include "sim_port.h"

void sim_port_push_sensors(app_t *app, unsigned mask, const rovplant_sensors *s)
{
    const float t = (float)s->t_s;
    if (mask & ROVPLANT_SENS_IMU) {
        ins_imu_sample imu;
        for (int i = 0; i < 3; ++i) {
            imu.gyro_rps[i] = (float)s->gyro_rps[i];
            imu.accel_mps2[i] = (float)s->accel_mps2[i];
        }
        app_push_imu(app, &imu, t);
    }
    if (mask & ROVPLANT_SENS_DVL) {
        const float v[3] = {(float)s->dvl_mps[0], (float)s->dvl_mps[1], (float)s->dvl_mps[2]};
        app_push_dvl(app, v, s->dvl_valid != 0, t);
    }
    if (mask & ROVPLANT_SENS_DEPTH) {
        app_push_depth(app, (float)s->depth_m, t);
    }
    if (mask & ROVPLANT_SENS_HEADING) {
        app_push_heading(app, (float)s->heading_rad, t);
    }
}
