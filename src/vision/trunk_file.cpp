// h2rat::find_trunk_file (include/h2rat/vision.h): which trunk a default open would load, for --version.
#include "h2rat/vision.h"
#include "vision/trunk_manifest.h"

namespace h2rat {

Status find_trunk_file(const std::string& requested, std::string& path) noexcept { return find_trunk(requested, path); }

}  // namespace h2rat
