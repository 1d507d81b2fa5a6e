/**
 * @file sim_port.h
 * @brief The simulation port: what a board's drivers do, done against the C plant.
 *
 * Converts the plant's sensor samples (double, rovplant.h) into the firmware's inputs (float)
 * and pushes them into the app as they come due, exactly as the board's drivers would on
 * arrival of a frame. The app itself is the same core code as on the board.
 */
#ifndef ROV_PORT_SIM_H
#define ROV_PORT_SIM_H

#include "app/app.h"
#include "rovplant.h"

/** Pushes the samples named in mask (ROVPLANT_SENS_* bits) from s into the app. */
void sim_port_push_sensors(app_t *app, unsigned mask, const rovplant_sensors *s);

#endif /* ROV_PORT_SIM_H */
