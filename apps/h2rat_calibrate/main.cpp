// h2rat_calibrate: picks the static int8 scales of the oneDNN trunk from a set of frames and writes them
// beside the trunk ("<trunk>.int8-calibration.json"), where --precision int8 finds them.
//
//   h2rat_calibrate [--trunk third_party_weights/vgg16-trunk.onnx] [--threads 2] [--frames TEXT] IMAGE_OR_FOLDER...
//   h2rat_calibrate [--trunk ...] [--threads 2] [--frames TEXT] --dataset DIR [--split train] [--per-case 2]
//
// The frames should be what the encoder will see: the simulator's camera frames. --dataset takes them from a
// dataset directory (docs/dataset-format.md, e.g. one made by h2rat_sim generate): per case, --per-case
// frames of the split spread evenly over that case's seeds, so every case is seen; the file names them as
// the index does (relative to DIR). --frames says in words where the frames come from (kept in the file).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include "cli_support.h"
#include "dataset.h"
#include "h2rat/vision.h"

namespace {

namespace fs = std::filesystem;

bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

// Files as given; folders contribute their images, sorted, so the calibration is reproducible.
bool expand_inputs(const std::vector<std::string>& inputs, std::vector<std::string>& images) {
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(in, ec))
        if (e.is_regular_file() && is_image(e.path())) found.push_back(e.path().string());
      std::sort(found.begin(), found.end());
      if (found.empty()) {
        std::fprintf(stderr, "h2rat_calibrate: %s holds no images\n", in.c_str());
        return false;
      }
      images.insert(images.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(in, ec)) {
      images.push_back(in);
    } else {
      std::fprintf(stderr, "h2rat_calibrate: %s: no such file or folder\n", in.c_str());
      return false;
    }
  }
  return true;
}

// Per case (in case order), `per_case` samples of `split` at evenly spaced places in seed order (the lowest
// seed first), their frames once each. `names` are as the index writes them, `paths` DIR/name.
h2rat::Status pick_dataset_frames(const std::string& dir, const std::string& split, int per_case,
                                  std::vector<std::string>& paths, std::vector<std::string>& names,
                                  std::size_t& cases) {
  std::vector<h2rat_data::Sample> samples;
  if (h2rat::Status st = h2rat_data::load_index(dir, samples); !st) return st;
  std::map<std::string, std::vector<const h2rat_data::Sample*>> by_case;
  for (const h2rat_data::Sample& s : samples)
    if (s.split == split) by_case[s.case_id].push_back(&s);
  if (by_case.empty())
    return h2rat::Status::Error(h2rat::StatusCode::invalid_argument, "%s: no samples in split %s", dir.c_str(),
                                split.c_str());
  std::set<std::string> taken;
  for (auto& [case_id, list] : by_case) {
    std::stable_sort(list.begin(), list.end(),
                     [](const h2rat_data::Sample* a, const h2rat_data::Sample* b) { return a->seed < b->seed; });
    const std::size_t k = std::min(list.size(), static_cast<std::size_t>(per_case));
    for (std::size_t i = 0; i < k; ++i) {
      const std::string& frame = list[i * list.size() / k]->frame;
      if (!taken.insert(frame).second) continue;
      names.push_back(frame);
      paths.push_back((fs::path(dir) / frame).string());
    }
  }
  cases = by_case.size();
  return h2rat::Status::Ok();
}

void draw_progress(int done, int total) {
  constexpr int kWidth = 30;
  const int fill = total > 0 ? kWidth * done / total : kWidth;
  std::string bar(static_cast<size_t>(fill), '#');
  bar.resize(kWidth, '.');
  const bool tty = ::isatty(2) != 0;
  std::fprintf(stderr, "%scalibrating [%s] %d/%d trunk runs%s", tty ? "\r" : "", bar.c_str(), done, total,
               tty && done < total ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Chooses the int8 scales of h2rat's oneDNN trunk from a set of frames."};
  h2rat_cli::setup_help(app, "h2rat_calibrate --dataset data/sim --split train --per-case 2\n"
                             "h2rat_calibrate frames/ --frames \"our lab camera, 2026-12\"");
  std::string trunk, output;
  std::string frames, dataset, split = "train";
  int threads = 0, per_case = 2;
  std::vector<std::string> inputs;
  app.add_option("--trunk", trunk, "trunk ONNX (default: the usual search, as h2rat_infer)");
  app.add_option("--output", output, "calibration file (default: <trunk>.int8-calibration.json)");
  app.add_option("--frames", frames, "where the frames come from, in words (recorded in the file)");
  app.add_option("--threads", threads, "threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  auto* dataset_opt = app.add_option("--dataset", dataset, "take the frames from this dataset directory");
  app.add_option("--split", split, "with --dataset: the split to take them from (never calibrate on test)")
      ->check(CLI::IsMember({"train", "test"}))->needs(dataset_opt);
  app.add_option("--per-case", per_case, "with --dataset: frames per case")->check(CLI::Range(1, 100000))
      ->needs(dataset_opt);
  app.add_option("images", inputs, "image files or folders of images")->excludes(dataset_opt);
  if (const int rc = h2rat_cli::parse(app, argc, argv, "h2rat_calibrate"); rc >= 0) return rc;

  std::vector<std::string> images, names;
  if (!dataset.empty()) {
    std::size_t cases = 0;
    if (h2rat::Status st = pick_dataset_frames(dataset, split, per_case, images, names, cases); !st) {
      std::fprintf(stderr, "h2rat_calibrate: %s\n", st.message());
      return 2;
    }
    frames = (frames.empty() ? "dataset " + dataset : frames) + "; split " + split + ", " +
             std::to_string(per_case) + " frame(s) per case of its " + std::to_string(cases) +
             " cases, evenly spread over each case's seeds (the lowest first); paths relative to the dataset";
  } else {
    if (inputs.empty()) {
      std::fprintf(stderr, "h2rat_calibrate: give images or folders of images, or --dataset DIR (see --help)\n");
      return 2;
    }
    if (!expand_inputs(inputs, images)) return 2;
    if (frames.empty()) frames = "user-supplied frames";
  }
  h2rat::Int8CalibrationRequest request;
  request.encoder.trunk_path = trunk;
  request.encoder.threads = threads;
  request.image_paths = images;
  request.image_names = names;
  request.frames_description = frames;
  request.output_path = output;
  request.progress = draw_progress;
  std::fprintf(stderr, "h2rat_calibrate: %zu frames\n", images.size());
  h2rat::Int8CalibrationReport report;
  if (const h2rat::Status st = h2rat::calibrate_int8(request, report); !st) {
    std::fprintf(stderr, "h2rat_calibrate: %s\n", st.message());
    switch (st.code()) {
      case h2rat::StatusCode::bad_image: return 2;
      case h2rat::StatusCode::io_error: return 4;
      default: return 3;
    }
  }
  std::printf("%-8s %10s %12s\n", "conv", "clip", "largest seen");
  for (size_t i = 0; i < report.layers.size(); ++i)
    std::printf("%-8s %10.2f %12.2f\n", report.layers[i].c_str(), report.clip[i], report.observed_max[i]);
  std::printf("wrote %s\n", report.output_path.c_str());
  return 0;
}
