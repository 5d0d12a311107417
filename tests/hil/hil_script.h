/* hil_script.h - the scripted master and plant stand-in of the HIL tests (see hil_script.c). */
#ifndef HIL_SCRIPT_H
#define HIL_SCRIPT_H

#include "wb_bus.h"

/* Called while the script waits, when the boards live in the same thread (in-process bus). */
typedef void (*hil_pump)(void *ctx);

/* Runs the whole script on the two buses; prints a summary; returns 0 when every check passed.
 * The robot-bus endpoint must receive its own frames (the script waits for them to loop back). */
int hil_script_run(wb_bus *robot_bus, wb_bus *plant_bus, hil_pump pump, void *pump_ctx);

#endif
