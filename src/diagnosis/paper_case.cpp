// The paper's case SIM (constant-area model curve, Han et al. 2020 Table 4). docs/diagnosis.md.
#include "terrafit/diagnosis/paper_case.h"

#include <string>

#include "terrafit/diagnosis/rig_evidence.h"
#include "terrafit/error.h"
#include "terrafit/models/han2020.h"
#include "terrafit/models/models.h"

namespace terrafit::diagnosis {

Curve paper_constant_area_curve(geometry::FootShape shape, int sand) {
  const auto row = models::han2020::table4(shape, sand);
  if (!row) throw InputError("paper case: expected sand 1, 2 or 3, found " + std::to_string(sand));
  const geometry::Foot foot = geometry::Foot::paper(shape);
  Curve c;
  for (int i = 1; i <= 240; ++i) {
    const double z = 0.00025 * i;
    c.depth_m.push_back(z);
    c.force_N.push_back(models::constant_area_force(z, row->K_Pa(), row->n, foot.full_area_m2()));
  }
  c.meta.foot = foot.name();
  c.meta.medium = "quartz-sand-" + std::to_string(sand);
  c.meta.speed_m_per_s = 0.002;
  c.meta.source = "constant-area Bernstein-Goriatchkin model F = K A_full Z^n, Han et al. 2020 Table 4 (K, n)";
  return c;
}

std::vector<JointEntry> paper_joint_entries(const std::string& data_dir, const io::ReadOptions& read) {
  std::vector<JointEntry> out;
  for (geometry::FootShape shape : {geometry::FootShape::kHemispherical, geometry::FootShape::kSemicylindrical,
                                    geometry::FootShape::kRectangular, geometry::FootShape::kCircular})
    for (int sand = 1; sand <= 3; ++sand) {
      const std::string name = std::string(geometry::to_string(shape)) + "_quartz-sand-" + std::to_string(sand);
      const Recording real = io::read_curve_csv(data_dir + "/han2020/" + name + ".csv", read);
      JointEntry e;
      e.label = name;
      e.sim = paper_constant_area_curve(shape, sand);
      e.real = real.combined;
      if (e.real.meta.foot.empty() && !real.replicates.empty()) e.real.meta = real.replicates.front().meta;
      e.replicates = ReplicateCurves{{e.sim}, real.replicates, {}, rig_evidence(real)};
      e.foot = geometry::Foot::paper(shape);
      e.material = "quartz-sand-" + std::to_string(sand);
      e.rig = "Han et al. 2020 test bench";
      out.push_back(std::move(e));
    }
  return out;
}

}  // namespace terrafit::diagnosis
