// Pictures like the H2R-AT paper's Figure 3: per type, the frame, the robot's layer-2 attention over it and the
// human attention (truth) over it, side by side, with the reminder written under the row.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "h2rat/h2rat.h"
#include "h2rat/status.h"

namespace h2rat_eval {

struct FigureRow {
  std::string frame_path, label, reminder;
  std::array<float, h2rat::kNumRegions> robot{}, human{};
};

h2rat::Status draw_attention_figure(const std::string& path, const std::vector<FigureRow>& rows);

}  // namespace h2rat_eval
