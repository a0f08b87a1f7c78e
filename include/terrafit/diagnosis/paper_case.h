// The paper's own diagnosis case (`terrafit diagnose --paper-case`): the constant-area model curve of
// Han et al. 2020 as SIM, to be diagnosed against the bundled curved-foot curve. docs/diagnosis.md.
#pragma once

#include <string>
#include <vector>

#include "terrafit/diagnosis/joint.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/curve.h"

namespace terrafit::diagnosis {

// The paper's case SIM: the constant-area Bernstein-Goriatchkin model F = K A_full Z^n with Table 4's K, n for
// this foot and sand (1-3), 0.25 mm steps to 60 mm, no noise (a model curve). Throws InputError for a sand
// outside 1-3.
Curve paper_constant_area_curve(geometry::FootShape foot, int sand = 2);

// The paper's own design diagnosed jointly (`terrafit diagnose --paper-case --joint`): its 12 curves, four feet
// in three sands (data_dir/han2020/<foot>_quartz-sand-<s>.csv), each against the constant-area model of its
// foot and sand; material = the sand, one rig for all. Throws InputError for a missing or bad curve.
std::vector<JointEntry> paper_joint_entries(const std::string& data_dir, const io::ReadOptions& read = {});

}  // namespace terrafit::diagnosis
