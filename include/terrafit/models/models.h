// Terramechanics models: every model's one definition (its equation templated on the scalar so Ceres can
// differentiate it automatically, its parameters with units, bounds and start rule), one header each, and
// the registry that lists them (registry.h). Every equation, its units and its source: docs/models.md.
// SI units: Z [m], P [Pa], F [N].
#pragma once

#include "terrafit/models/area.h"
#include "terrafit/models/bekker.h"
#include "terrafit/models/feet_joint.h"
#include "terrafit/models/power_law.h"
#include "terrafit/models/pressure_sinkage.h"
#include "terrafit/models/registry.h"
#include "terrafit/models/revised.h"
