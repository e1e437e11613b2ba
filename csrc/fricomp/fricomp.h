/**
 * @file fricomp.h
 * @brief Umbrella header of the fricomp core (C99, no heap, no I/O, no clock).
 */
#ifndef FRICOMP_H
#define FRICOMP_H
#include "fc_types.h"
#include "fc_rng.h"
#include "fc_friction.h"
#include "fc_plant.h"
#include "fc_sensor.h"
#include "fc_pi.h"
#include "fc_nni.h"
#include "fc_nfn.h"
#include "fc_baselines.h"
#include "fc_controller.h"
#include "fc_recommended.h"
#include "fc_sim.h"
#include "fc_env.h"
#endif
