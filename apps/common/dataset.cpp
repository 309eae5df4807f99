// Reading the dataset layout of docs/dataset-format.md; the Python twin is tools/train/dataset.py.
#include "dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

namespace h2rat_data {

using h2rat::StatusCode;
using json = nlohmann::json;

namespace {

bool is_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

Status bad(const std::string& where, const std::string& what) {
  return Status::Error(StatusCode::invalid_argument, "%s: %s", where.c_str(), what.c_str());
}

bool relative_inside(const std::string& p) {
  if (p.empty() || p[0] == '/') return false;
  std::stringstream ss(p);
  std::string part;
  while (std::getline(ss, part, '/'))
    if (part == "..") return false;
  return true;
}

Status parse_boxes(const json& j, const std::string& where, const char* key, std::vector<Box>& out) {
  out.clear();
  if (!j.is_array()) return bad(where, std::string("'") + key + "' must be an array");
  for (const json& b : j) {
    Box box;
    const json* coords = &b;
    if (b.is_object()) {
      if (b.contains("name") && b["name"].is_string()) box.name = b["name"].get<std::string>();
      if (!b.contains("box")) return bad(where, std::string("each entry of '") + key + "' needs a 'box'");
      coords = &b["box"];
    }
    if (!coords->is_array() || coords->size() != 4)
      return bad(where, std::string("a box of '") + key + "' must be [x0, y0, x1, y1]");
    for (int k = 0; k < 4; ++k) {
      if (!(*coords)[k].is_number()) return bad(where, "box coordinates must be numbers");
      const double v = (*coords)[k].get<double>();
      if (!std::isfinite(v) || v < -1e6 || v > 1e6) return bad(where, "box coordinate out of range");
      box.box[k] = static_cast<int>(std::lround(v));
    }
    out.push_back(box);
  }
  return Status::Ok();
}

Status parse_attention(const json& j, const std::string& where, std::vector<float>& out) {
  if (!j.is_array() || j.size() != static_cast<std::size_t>(h2rat::kNumRegions))
    return bad(where, "'attention' must be a list of 196 numbers");
  out.assign(h2rat::kNumRegions, 0.f);
  bool positive = false;
  for (int i = 0; i < h2rat::kNumRegions; ++i) {
    if (!j[i].is_number() || j[i].is_boolean()) return bad(where, "'attention' must hold numbers only");
    const double v = j[i].get<double>();
    if (!std::isfinite(v) || v < 0) return bad(where, "'attention' values must be finite and >= 0");
    out[i] = static_cast<float>(v);
    positive = positive || v > 0;
  }
  if (!positive) return bad(where, "'attention' needs at least one value above 0");
  return Status::Ok();
}

Status parse_truth_extras(const json& j, const std::string& where, Sample& s) {
  if (j.contains("boxes"))
    if (Status st = parse_boxes(j["boxes"], where, "boxes", s.boxes); !st) return st;
  if (j.contains("objects") && !j["objects"].is_null()) {
    if (Status st = parse_boxes(j["objects"], where, "objects", s.objects); !st) return st;
    s.has_objects = true;
  }
  return Status::Ok();
}

Status parse_sample(const json& j, const std::string& where, Sample& s) {
  if (!j.is_object()) return bad(where, "each line must be a JSON object");
  for (const char* key : {"id", "case", "type", "split", "frame"})
    if (!j.contains(key) || !j[key].is_string()) return bad(where, std::string("missing string key '") + key + "'");
  static const std::regex id_rule("^[A-Za-z0-9._-]+$");
  s.id = j["id"].get<std::string>();
  if (!std::regex_match(s.id, id_rule)) return bad(where, "'id' must match [A-Za-z0-9._-]+");
  s.case_id = j["case"].get<std::string>();
  if (s.case_id.empty() || s.case_id.find('\t') != std::string::npos) return bad(where, "bad 'case'");
  if (!h2rat::parse_type(j["type"].get<std::string>(), s.type))
    return bad(where, "'type' must be wrong_action, wrong_pose, wrong_region or wrong_spatial_relation");
  s.split = j["split"].get<std::string>();
  if (s.split != "train" && s.split != "test") return bad(where, "'split' must be train or test");
  s.frame = j["frame"].get<std::string>();
  if (!relative_inside(s.frame)) return bad(where, "'frame' must be a path inside the dataset directory");
  if (j.contains("truth") == j.contains("attention"))
    return bad(where, "give exactly one of 'truth' (a path) and 'attention' (196 numbers)");
  if (j.contains("truth")) {
    if (!j["truth"].is_string() || !relative_inside(j["truth"].get<std::string>()))
      return bad(where, "'truth' must be a path inside the dataset directory");
    s.truth_path = j["truth"].get<std::string>();
  } else {
    s.inline_truth = true;
    if (Status st = parse_attention(j["attention"], where, s.attention); !st) return st;
    if (Status st = parse_truth_extras(j, where, s); !st) return st;
  }
  if (j.contains("scenario") && j["scenario"].is_string()) s.scenario = j["scenario"].get<std::string>();
  if (j.contains("seed")) {
    if (!j["seed"].is_number_integer()) return bad(where, "'seed' must be an integer");
    s.has_seed = true;
    s.seed = j["seed"].get<std::int64_t>();
  }
  if (j.contains("reminders")) {
    if (!j["reminders"].is_array()) return bad(where, "'reminders' must be a list of strings");
    for (const json& r : j["reminders"]) {
      if (!r.is_string() || r.get<std::string>().empty()) return bad(where, "'reminders' must be non-empty strings");
      s.reminders.push_back(r.get<std::string>());
    }
  }
  return Status::Ok();
}

}  // namespace

Status load_index(const std::string& dir, std::vector<Sample>& out) {
  out.clear();
  const std::string path = dir + "/index.jsonl";
  std::ifstream in(path);
  if (!in)
    return Status::Error(StatusCode::not_found, "%s: no index.jsonl (not a dataset directory? see "
                         "docs/dataset-format.md)", dir.c_str());
  std::string line;
  std::map<std::string, int> seen;
  std::map<std::pair<std::string, std::int64_t>, std::string> seed_split;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number);
    json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return bad(where, "not valid JSON");
    Sample s;
    if (Status st = parse_sample(j, where, s); !st) return st;
    if (!seen.emplace(s.id, number).second)
      return bad(where, "sample id '" + s.id + "' already used on line " + std::to_string(seen[s.id]));
    if (s.has_seed) {
      auto [it, fresh] = seed_split.emplace(std::make_pair(s.scenario, s.seed), s.split);
      if (!fresh && it->second != s.split)
        return bad(where, "scene seed " + std::to_string(s.seed) + " is in both the train and the test split");
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) return bad(path, "no samples");
  return Status::Ok();
}

Status load_truth(const std::string& dir, Sample& s) {
  if (s.inline_truth) return Status::Ok();
  const std::string path = dir + "/" + s.truth_path;
  std::ifstream in(path);
  if (!in) return Status::Error(StatusCode::not_found, "%s: cannot read the truth of sample %s", path.c_str(),
                                s.id.c_str());
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("attention"))
    return bad(path, "truth must be a JSON object with 'attention'");
  if (j.contains("case") && j["case"] != s.case_id) return bad(path, "'case' disagrees with the index");
  if (j.contains("type") && j["type"] != h2rat::type_name(s.type)) return bad(path, "'type' disagrees with the index");
  if (Status st = parse_attention(j["attention"], path, s.attention); !st) return st;
  return parse_truth_extras(j, path, s);
}

namespace {

Status read_pairs_file(const std::string& path, const std::vector<Sample>& samples, std::vector<Pair>& out) {
  std::ifstream in(path);
  if (!in) return Status::Error(StatusCode::not_found, "%s: cannot open", path.c_str());
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < samples.size(); ++i) index[samples[i].id] = i;
  std::string line;
  if (!std::getline(in, line) || line != "id\tsource\treminder")
    return bad(path + ":1", "the header must be 'id<TAB>source<TAB>reminder'");
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const auto t1 = line.find('\t');
    const auto t2 = t1 == std::string::npos ? t1 : line.find('\t', t1 + 1);
    if (t2 == std::string::npos || line.find('\t', t2 + 1) != std::string::npos || t2 + 1 >= line.size())
      return bad(path + ":" + std::to_string(number), "expected 'id<TAB>source<TAB>reminder'");
    const auto it = index.find(line.substr(0, t1));
    if (it == index.end())
      return bad(path + ":" + std::to_string(number), "sample not in index.jsonl (stale pairs.tsv? delete it)");
    out.push_back(Pair{it->second, line.substr(t1 + 1, t2 - t1 - 1), line.substr(t2 + 1)});
  }
  return Status::Ok();
}

}  // namespace

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Status load_pairs(const std::string& dir, const std::vector<Sample>& samples, const std::string& python_tools,
                  std::vector<Pair>& out) {
  out.clear();
  const std::string path = dir + "/pairs.tsv";
  if (!is_file(path)) {
    if (python_tools.empty() || !is_file(python_tools + "/train/make_pairs.py"))
      return Status::Error(StatusCode::not_found, "%s is missing: resolve the reminders first with "
                           "/usr/bin/python3 tools/train/make_pairs.py %s", path.c_str(), dir.c_str());
    const std::string cmd = "/usr/bin/python3 " + shell_quote(python_tools + "/train/make_pairs.py") + " " +
                            shell_quote(dir) + " 1>&2";
    std::fprintf(stderr, "h2rat: %s is missing; running %s\n", path.c_str(), cmd.c_str());
    if (std::system(cmd.c_str()) != 0 || !is_file(path))
      return Status::Error(StatusCode::io_error, "make_pairs.py failed for %s (see its message above)", dir.c_str());
  }
  return read_pairs_file(path, samples, out);
}

Status load_reminders_by_case(const std::string& path, std::vector<std::pair<std::string, std::string>>& out) {
  out.clear();
  std::ifstream in(path);
  if (!in) return Status::Error(StatusCode::not_found, "%s: cannot open", path.c_str());
  std::string line;
  if (!std::getline(in, line) || (line.rfind("case\t", 0) != 0 && line.rfind("key\t", 0) != 0))
    return bad(path + ":1", "the header must be 'case<TAB>reminder'");
  for (int number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto t = line.find('\t');
    if (t == std::string::npos || t == 0 || t + 1 >= line.size() || line.find('\t', t + 1) != std::string::npos)
      return bad(path + ":" + std::to_string(number), "expected 'case<TAB>reminder'");
    out.emplace_back(line.substr(0, t), line.substr(t + 1));
  }
  if (out.empty()) return bad(path, "no reminders");
  return Status::Ok();
}

std::vector<std::string> distinct_frames(const std::vector<Sample>& samples) {
  std::vector<std::string> frames;
  std::set<std::string> seen;
  for (const Sample& s : samples)
    if (seen.insert(s.frame).second) frames.push_back(s.frame);
  return frames;
}

// ---- fp16 -------------------------------------------------------------------------------------------------

std::uint16_t float_to_half(float f) noexcept {
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const std::uint32_t mag = x & 0x7fffffffu;
  if (mag >= 0x7f800000u) return static_cast<std::uint16_t>(sign | 0x7c00u | (mag > 0x7f800000u ? 0x200u : 0));
  if (mag >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // rounds above 65504: inf
  if (mag < 0x38800000u) {  // subnormal half (or zero): value = mag_float / 2^-24, rounded to nearest even
    if (mag < 0x33000000u) return static_cast<std::uint16_t>(sign);  // below half the smallest subnormal
    const std::uint32_t mant = (mag & 0x7fffffu) | 0x800000u;
    const int shift = 126 - static_cast<int>(mag >> 23);  // 14..24 places
    const std::uint32_t q = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1);
    const std::uint32_t half = 1u << (shift - 1);
    const std::uint32_t r = q + ((rem > half || (rem == half && (q & 1))) ? 1 : 0);
    return static_cast<std::uint16_t>(sign | r);
  }
  const std::uint32_t exp = ((mag >> 23) - 112) << 10;
  const std::uint32_t mant = mag & 0x7fffffu;
  std::uint32_t h = exp | (mant >> 13);
  const std::uint32_t rem = mant & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1))) ++h;  // carries into the exponent correctly
  return static_cast<std::uint16_t>(sign | h);
}

float half_to_float(std::uint16_t h) noexcept {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1f;
  std::uint32_t mant = h & 0x3ffu;
  std::uint32_t x;
  if (exp == 0x1f) {
    x = sign | 0x7f800000u | (mant << 13);
  } else if (exp != 0) {
    x = sign | ((exp + 112) << 23) | (mant << 13);
  } else if (mant == 0) {
    x = sign;
  } else {  // subnormal: normalise
    int e = -1;
    do {
      mant <<= 1;
      ++e;
    } while ((mant & 0x400u) == 0);
    x = sign | static_cast<std::uint32_t>(112 - e) << 23 | ((mant & 0x3ffu) << 13);
  }
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

// ---- cache ------------------------------------------------------------------------------------------------

std::string cache_base(const std::string& dir, const std::string& tag) { return dir + "/features/" + tag; }

std::vector<std::string> cache_tags(const std::string& dir) {
  // Every DIR/features/<tag>.json: the tags name backend, precision and, for some, the convolution algorithm
  // (onednn-fp32-winograd), so they are read from the directory rather than spelled out here.
  std::vector<std::string> tags;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/features", error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0 && is_file(entry.path().string()))
      tags.push_back(name.substr(0, name.size() - 5));
  }
  std::sort(tags.begin(), tags.end());
  return tags;
}

Status read_cache_info(const std::string& dir, const std::string& tag, CacheInfo& out) {
  const std::string path = cache_base(dir, tag) + ".json";
  std::ifstream in(path);
  if (!in) return Status::Error(StatusCode::not_found, "%s: no such feature cache", path.c_str());
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "h2rat-features" || j.value("version", 0) != 1 ||
      j.value("dtype", "") != "F16" || j.value("regions", 0) != h2rat::kNumRegions ||
      j.value("channels", 0) != h2rat::kFeatureChannels || !j.contains("trunk_sha256") ||
      !j["trunk_sha256"].is_string())
    return bad(path, "not an h2rat-features v1 F16 196x512 cache description");
  out.tag = tag;
  out.backend = j.value("backend", "");
  out.precision = j.value("precision", "");
  out.isa = j.value("isa", "");
  out.trunk_sha256 = j["trunk_sha256"].get<std::string>();
  out.frames = j.value("frames", static_cast<std::size_t>(0));
  out.complete = j.value("complete", false);
  out.frames_per_second = j.value("frames_per_second", 0.0);
  return Status::Ok();
}

Status write_cache_info(const std::string& dir, const CacheInfo& info) {
  json j = {{"format", "h2rat-features"}, {"version", 1}, {"backend", info.backend},
            {"precision", info.precision}, {"isa", info.isa}, {"trunk_sha256", info.trunk_sha256},
            {"dtype", "F16"}, {"regions", h2rat::kNumRegions}, {"channels", h2rat::kFeatureChannels},
            {"frames", info.frames}, {"complete", info.complete},
            {"frames_per_second", std::round(info.frames_per_second * 1000) / 1000}};
  const std::string path = cache_base(dir, info.tag) + ".json";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump(1) << "\n";
    if (!out) return Status::Error(StatusCode::io_error, "%s: cannot write", tmp.c_str());
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    return Status::Error(StatusCode::io_error, "%s: cannot rename into place", path.c_str());
  return Status::Ok();
}

Status FeatureCacheReader::open(const std::string& dir, const std::string& tag) {
  row_of_.clear();
  if (Status s = read_cache_info(dir, tag, info_); !s) return s;
  const std::string base = cache_base(dir, tag);
  std::ifstream list(base + ".frames.tsv");
  if (!list) return Status::Error(StatusCode::not_found, "%s.frames.tsv: missing", base.c_str());
  std::string line;
  for (std::size_t row = 0; std::getline(list, line); ++row) {
    const auto t = line.find('\t');
    if (t == std::string::npos || t == 0) return bad(base + ".frames.tsv:" + std::to_string(row + 1), "bad line");
    row_of_[line.substr(0, t)] = row;
  }
  path_ = base + ".f16";
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0)
    return Status::Error(StatusCode::not_found, "%s: missing", path_.c_str());
  if (static_cast<std::size_t>(st.st_size) < row_of_.size() * kRowBytes)
    return Status::Error(StatusCode::io_error, "%s: %lld bytes for %zu rows: truncated, rerun h2rat_extract",
                         path_.c_str(), static_cast<long long>(st.st_size), row_of_.size());
  buffer_.resize(h2rat::kFeatureCount);
  return Status::Ok();
}

Status FeatureCacheReader::read(const std::string& frame, float* features) {
  const auto it = row_of_.find(frame);
  if (it == row_of_.end())
    return Status::Error(StatusCode::not_found, "feature cache %s lacks frame %s: run h2rat_extract again",
                         info_.tag.c_str(), frame.c_str());
  std::FILE* f = std::fopen(path_.c_str(), "rb");
  if (!f) return Status::Error(StatusCode::io_error, "%s: cannot open", path_.c_str());
  const bool ok = std::fseek(f, static_cast<long>(it->second * kRowBytes), SEEK_SET) == 0 &&
                  std::fread(buffer_.data(), 2, buffer_.size(), f) == buffer_.size();
  std::fclose(f);
  if (!ok) return Status::Error(StatusCode::io_error, "%s: short read at row %zu", path_.c_str(), it->second);
  for (std::size_t i = 0; i < buffer_.size(); ++i) features[i] = half_to_float(buffer_[i]);
  return Status::Ok();
}

}  // namespace h2rat_data
