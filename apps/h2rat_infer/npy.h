// Writing float32 .npy files (NumPy format 1.0), so anyone can check dumped features with numpy.load.
#pragma once

#include <string>
#include <vector>

#include "h2rat/status.h"

namespace h2rat_infer {

// Writes shape-many float32 values, C order, little-endian (this machine's order is checked).
h2rat::Status write_npy_float32(const std::string& path, const std::vector<int>& shape, const float* data);

}  // namespace h2rat_infer
