// Where h2rat_infer finds the H2R-AT model when --model is not given.
#pragma once

#include <string>
#include <vector>

namespace h2rat_infer {

// The shipped model's file name (tools/train/train.py --out models/h2rat-jaco.safetensors).
constexpr const char* kDefaultModelName = "h2rat-jaco.safetensors";

// Candidates in order: ./models/, <source tree>/models/, <install prefix>/share/h2rat/models/,
// <binary>/../share/h2rat/models/; only $H2RAT_MODEL when it is set.
std::vector<std::string> default_model_candidates();

// The first existing candidate, or "" (then `searched` lists what was tried, for the error message).
std::string find_default_model(std::string& searched);

}  // namespace h2rat_infer
