// The tests' smallest DEM intrusion, written once: ~600 spheres of quartz sand 2 coarse-grained x3 in a
// 25 mm x 25 mm box 16 mm deep, a 1/10-scale circular foot pressed `max_depth_m` [m] at 0.1 m/s in 0.5 mm steps,
// one thread. A few seconds of CPU per run; tests change what they test on a copy.
#pragma once

#include "terrafit/dem/scenario.h"

namespace terrafit::test {

inline dem::Scenario tiny_dem_scenario(double max_depth_m) {
  dem::Scenario s = dem::Scenario::preset("circular", "quartz-sand-2");
  s.shape = dem::ShapeMix::kSpheres;
  s.sand.size_scale = 3.0;
  s.bed.box_x_m = s.bed.box_y_m = 0.025;
  s.bed.bed_depth_m = 0.016;
  s.bed.min_settle_time_s = 0.03;
  s.intrusion.foot_scale = 0.1;
  s.intrusion.max_depth_m = max_depth_m;
  s.intrusion.depth_step_m = 0.0005;
  s.intrusion.speed_m_per_s = 0.1;
  s.numerics.threads = 1;
  return s;
}

}  // namespace terrafit::test
