// Frame-encoding time of the VGG16 trunk at 448x448 with OpenCV dnn (fp32), beside PyTorch on the same
// weights in the same run, for each thread count; prints the machine, a table and the ratios.
//
//   build-dir/bench/trunk_opencv_bench [--rounds 5] [--threads 1,2] [--image F] [--trunk T] [--json]
//
// Run from the source root (it finds the trunk and the test image there). Shared machines vary between
// runs: compare engines only within one run; each thread count times OpenCV and then PyTorch back to back.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "h2rat/vision.h"
#include "trunk_bench_support.h"
#include "vision/trunk_manifest.h"

namespace {

using h2rat::bench::Timing;

struct Row {
  std::string engine;
  int threads = 0;
  Timing timing;
};

int run(int rounds, const std::vector<int>& thread_counts, const std::string& image_path,
        const std::string& trunk_request, bool json_output) {
  std::string trunk;
  if (h2rat::Status s = h2rat::find_trunk(trunk_request, trunk); !s) {
    std::fprintf(stderr, "trunk_opencv_bench: %s\n", s.message());
    return 5;
  }
  const cv::Mat image = cv::imread(image_path);
  if (image.empty()) {
    std::fprintf(stderr, "trunk_opencv_bench: cannot read %s\n", image_path.c_str());
    return 3;
  }
  const std::string h5 = trunk.substr(0, trunk.rfind('/') + 1) + "hed_bsds500.weights.h5";
  const h2rat::bench::Machine machine = h2rat::bench::describe_machine();

  std::vector<Row> rows;
  std::vector<float> features(h2rat::kFeatureCount);
  for (int threads : thread_counts) {
    h2rat::EncoderOptions o;
    o.trunk_path = trunk;
    o.backend = h2rat::Backend::opencv;
    o.threads = threads;
    std::unique_ptr<h2rat::FrameEncoder> encoder;
    if (h2rat::Status s = h2rat::FrameEncoder::open(o, encoder); !s) {
      std::fprintf(stderr, "trunk_opencv_bench: %s\n", s.message());
      return 5;
    }
    bool ok = true;
    Row cv_row{"OpenCV dnn " CV_VERSION " fp32", threads, {}};
    cv_row.timing = h2rat::bench::time_rounds("opencv, " + std::to_string(threads) + " thread(s)", rounds, [&] {
      ok = ok && encoder->encode(image, features.data()).ok();
    });
    if (!ok) {
      std::fprintf(stderr, "trunk_opencv_bench: encoding failed\n");
      return 1;
    }
    rows.push_back(cv_row);
    encoder.reset();

    Row torch_row{"", threads, {}};
    std::string error;
    if (h2rat::bench::time_pytorch(h5, trunk + ".manifest.json", threads, rounds, torch_row.timing,
                                   torch_row.engine, error)) {
      torch_row.engine = "PyTorch " + torch_row.engine.substr(torch_row.engine.find(' ') + 1) + " fp32";
      rows.push_back(torch_row);
    } else {
      std::fprintf(stderr, "trunk_opencv_bench: no PyTorch timing: %s\n", error.c_str());
    }
  }

  // Ratios: OpenCV's median over PyTorch's at the same thread count (> 1: OpenCV is slower), wall and CPU.
  auto pytorch_row = [&](int threads) -> const Row* {
    for (const Row& r : rows) {
      if (r.threads == threads && r.engine.rfind("PyTorch", 0) == 0) return &r;
    }
    return nullptr;
  };
  if (json_output) {
    nlohmann::json j;
    h2rat::bench::add_machine_json(j, machine);
    j["frame"] = "448x448";
    j["rounds"] = rounds;
    for (const Row& r : rows) {
      j["results"].push_back({{"engine", r.engine}, {"threads", r.threads}, {"median_s", r.timing.median()},
                              {"min_s", r.timing.min()}, {"max_s", r.timing.max()},
                              {"cpu_median_s", r.timing.cpu_median()}});
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("VGG16 trunk (pool5), one 448x448 frame, %d rounds after a warm-up\n", rounds);
  std::printf("CPU: %s, %d logical CPUs, %s; 1-min load average at start %.1f\n", machine.cpu.c_str(),
              machine.logical_cpus, machine.simd.c_str(), machine.load_average);
  std::printf("\n| engine | threads | wall median s | wall range s | CPU s per frame | OpenCV / PyTorch wall | "
              "OpenCV / PyTorch CPU |\n|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    const Row* torch = pytorch_row(r.threads);
    char wall_ratio[32] = "", cpu_ratio[32] = "";
    if (r.engine.rfind("OpenCV", 0) == 0 && torch && torch->timing.median() > 0) {
      std::snprintf(wall_ratio, sizeof(wall_ratio), "%.2f", r.timing.median() / torch->timing.median());
      std::snprintf(cpu_ratio, sizeof(cpu_ratio), "%.2f", r.timing.cpu_median() / torch->timing.cpu_median());
    }
    std::printf("| %s | %d | %.3f | %.3f-%.3f | %.3f | %s | %s |\n", r.engine.c_str(), r.threads,
                r.timing.median(), r.timing.min(), r.timing.max(), r.timing.cpu_median(), wall_ratio, cpu_ratio);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Time the VGG16 trunk on OpenCV dnn beside PyTorch (same weights, same run)"};
  int rounds = 5;
  std::vector<int> threads{1, 2};
  std::string image = "tests/vision/images/cup_on_table.png";
  std::string trunk;
  bool json_output = false;
  app.add_option("--rounds", rounds, "Timed rounds per engine and thread count")->check(CLI::Range(1, 1000));
  app.add_option("--threads", threads, "Thread counts, e.g. 1,2")->delimiter(',')->check(CLI::PositiveNumber);
  app.add_option("--image", image, "The frame to encode (resized to 448x448 like any frame)");
  app.add_option("--trunk", trunk, "The trunk ONNX (default: the usual search)");
  app.add_flag("--json", json_output, "Print one JSON object instead of the table");
  CLI11_PARSE(app, argc, argv);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  return run(rounds, threads, image, trunk, json_output);
}
