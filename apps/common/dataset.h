// A dataset directory in h2rat's layout (docs/dataset-format.md), read by h2rat_extract and h2rat_eval:
// index.jsonl, truth/*.json, pairs.tsv, and the fp16 feature cache under features/.
// Errors come back as h2rat::Status with the file and line, never as exceptions.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "h2rat/h2rat.h"

namespace h2rat_data {

using h2rat::Status;

struct Box {
  std::string name;
  std::array<int, 4> box{};  // x0, y0, x1, y1 in 448x448 frame pixels, x1/y1 exclusive
};

struct Sample {
  std::string id, case_id, split, scenario, frame, truth_path;
  h2rat::AbnormalType type = h2rat::AbnormalType::wrong_action;
  bool has_seed = false;
  std::int64_t seed = 0;
  bool inline_truth = false;
  // Filled by load_truth (or from the index when inline).
  std::vector<float> attention;  // 196
  std::vector<Box> boxes;        // attention targets
  std::vector<Box> objects;      // every object in the scene
  bool has_objects = false;
  std::vector<std::string> reminders;  // inline reminders of the index, if any
};

struct Pair {
  std::size_t sample = 0;  // index into the sample list
  std::string source;      // index, tsv-id, tsv-case, generator, or reminders-file
  std::string reminder;
};

// Reads and validates DIR/index.jsonl (the rules of tools/train/dataset.py).
Status load_index(const std::string& dir, std::vector<Sample>& out);
// Fills attention/boxes/objects of a sample from its truth file (no-op for inline truth).
Status load_truth(const std::string& dir, Sample& sample);
// Reads DIR/pairs.tsv. When it is missing and python_tools is not empty, runs
// "/usr/bin/python3 <python_tools>/train/make_pairs.py DIR" first (the one implementation of the rules).
Status load_pairs(const std::string& dir, const std::vector<Sample>& samples, const std::string& python_tools,
                  std::vector<Pair>& out);
// Reads a TSV with a header whose first column is case (or key) and second reminder.
Status load_reminders_by_case(const std::string& path, std::vector<std::pair<std::string, std::string>>& out);

// `s` quoted for /bin/sh (single quotes), for the commands the tools run (make_pairs.py, h2rat_sim).
std::string shell_quote(const std::string& s);

// Distinct frame paths in index order.
std::vector<std::string> distinct_frames(const std::vector<Sample>& samples);

// ---- fp16 -----------------------------------------------------------------------------------------------
std::uint16_t float_to_half(float f) noexcept;  // round to nearest even; inf/NaN kept
float half_to_float(std::uint16_t h) noexcept;

// ---- feature cache ----------------------------------------------------------------------------------------
constexpr std::size_t kRowBytes = static_cast<std::size_t>(h2rat::kFeatureCount) * 2;

struct CacheInfo {
  std::string tag, backend, precision, isa, trunk_sha256;
  std::size_t frames = 0;
  bool complete = false;
  double frames_per_second = 0;
};

std::string cache_base(const std::string& dir, const std::string& tag);  // DIR/features/<tag>
// Tags of the caches in DIR/features (names of the .json files), sorted.
std::vector<std::string> cache_tags(const std::string& dir);
Status read_cache_info(const std::string& dir, const std::string& tag, CacheInfo& out);
Status write_cache_info(const std::string& dir, const CacheInfo& info);

// Read access to a finished (or partial) cache: rows by frame path.
class FeatureCacheReader {
 public:
  Status open(const std::string& dir, const std::string& tag);
  const CacheInfo& info() const { return info_; }
  bool has(const std::string& frame) const { return row_of_.count(frame) != 0; }
  // kFeatureCount floats of the frame's row.
  Status read(const std::string& frame, float* features);

 private:
  CacheInfo info_;
  std::string path_;
  std::map<std::string, std::size_t> row_of_;
  std::vector<std::uint16_t> buffer_;
};

}  // namespace h2rat_data
