// h2rat_sim avoid-clip --case ID --seed N --out CLIP.mp4 [--correction NAME] [--sheet SHEET.png]
// A before/after clip of one failure-avoidance episode: left, the case left alone; right, the same run
// corrected at the reminder moment (the oracle correction unless --correction names another). Both start 2 s
// before the moment (they are the same run up to it) and go on to the end of the task. --sheet writes a PNG
// of eight frames of each side, for a quick look without a video player.
#include <deque>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "command.h"
#include "sim/avoid/episode.h"
#include "sim/scene/scene_view.h"

namespace {

using namespace h2rat::sim;

struct ClipArgs {
  std::string case_id, out, correction, sheet;
  long long seed = 0;
  int size = 240;
  double fps = 12.0, before = 2.0;
};

void label(cv::Mat& f, const std::string& text, const cv::Scalar& colour) {
  cv::rectangle(f, cv::Point(0, 0), cv::Point(f.cols, 18), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(f, text, cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
}

// Frames of one run: the last `before` seconds up to the moment, then everything after it.
std::vector<cv::Mat> record(avoid::Episode& ep, int correction, render::OffscreenRenderer& renderer, const ClipArgs& a,
                            avoid::Outcome& outcome) {
  std::deque<cv::Mat> before;
  std::vector<cv::Mat> after;
  const size_t keep = static_cast<size_t>(a.before * a.fps);
  scene::SceneLayout layout = scene::make_scene(ep.info().scenario, ep.seed());
  auto hook = [&](const World& w, bool past) {
    cv::Mat f = scene::render_view(w, layout, renderer, a.size, a.size).color.clone();
    if (past) {
      after.push_back(f);
    } else {
      before.push_back(f);
      if (before.size() > keep) before.pop_front();
    }
  };
  outcome = ep.corrected(correction, hook, 1.0 / a.fps);
  std::vector<cv::Mat> frames(before.begin(), before.end());
  frames.insert(frames.end(), after.begin(), after.end());
  return frames;
}

int run_clip(const ClipArgs& a) {
  if (a.seed < 0 || a.seed > 0xffffffffLL) return std::cerr << "h2rat_sim avoid-clip: --seed must be in 0..4294967295\n", 2;
  if (a.size < 64 || a.size > 896 || a.size % 2) return std::cerr << "h2rat_sim avoid-clip: --size must be even, 64..896\n", 2;
  const cases::CaseInfo* info = nullptr;
  try {
    info = &cases::find_case(a.case_id);
  } catch (const std::invalid_argument& e) {
    return std::cerr << "h2rat_sim avoid-clip: --case: " << e.what() << "\n", 2;
  }
  const int correction = a.correction.empty() ? avoid::oracle_correction(info->id) : avoid::correction_index(a.correction);
  if (correction < 0) {
    std::string known;
    for (const std::string& c : avoid::correction_names()) known += " " + c;
    return std::cerr << "h2rat_sim avoid-clip: unknown --correction '" << a.correction << "' (known:" << known << ")\n", 2;
  }
  try {
    render::OffscreenRenderer renderer;
    avoid::Episode ep(*info, static_cast<std::uint32_t>(a.seed));
    avoid::Outcome none, fixed;
    std::vector<cv::Mat> left = record(ep, -1, renderer, a, none);
    std::vector<cv::Mat> right = record(ep, correction, renderer, a, fixed);
    const size_t n = std::max(left.size(), right.size());
    const std::string name = avoid::correction_names()[static_cast<size_t>(correction)];
    const size_t moment = static_cast<size_t>(a.before * a.fps);
    cv::VideoWriter writer(a.out, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), a.fps, cv::Size(2 * a.size, a.size));
    if (!writer.isOpened()) return std::cerr << "h2rat_sim avoid-clip: cannot open a video writer for '" << a.out << "'\n", 1;
    std::vector<cv::Mat> sheet_rows[2];
    for (size_t k = 0; k < n; ++k) {
      cv::Mat l = (k < left.size() ? left[k] : left.back()).clone(), r = (k < right.size() ? right[k] : right.back()).clone();
      const bool past = k >= moment;
      const bool end_l = k + 1 >= left.size(), end_r = k + 1 >= right.size();
      label(l, info->id + " no correction" + (end_l ? (none.judgement.success ? ": done" : ": FAILED") : ""),
            end_l && !none.judgement.success ? cv::Scalar(80, 80, 255) : cv::Scalar(255, 255, 255));
      label(r, (past ? name : std::string("before the reminder")) + (end_r ? (fixed.judgement.success ? ": done" : ": FAILED") : ""),
            end_r ? (fixed.judgement.success ? cv::Scalar(80, 255, 80) : cv::Scalar(80, 80, 255)) : cv::Scalar(255, 255, 255));
      cv::Mat both;
      cv::hconcat(l, r, both);
      writer.write(both);
      if (!a.sheet.empty() && (k % std::max<size_t>(1, n / 8) == 0 || k + 1 == n) && sheet_rows[0].size() < 9) {
        sheet_rows[0].push_back(l);
        sheet_rows[1].push_back(r);
      }
    }
    if (!a.sheet.empty()) {
      cv::Mat top, bottom, sheet;
      cv::hconcat(sheet_rows[0], top);
      cv::hconcat(sheet_rows[1], bottom);
      cv::vconcat(top, bottom, sheet);
      if (!cv::imwrite(a.sheet, sheet)) return std::cerr << "h2rat_sim avoid-clip: cannot write '" << a.sheet << "'\n", 1;
    }
    std::cout << nlohmann::json{{"case", info->id}, {"seed", a.seed}, {"correction", name},
                                {"none", none.judgement.reason}, {"corrected", fixed.judgement.reason},
                                {"corrected_steps", fixed.steps}, {"frames", n}}
                     .dump()
              << "\n";
  } catch (const std::exception& e) {
    return std::cerr << "h2rat_sim avoid-clip: " << e.what() << "\n", 1;
  }
  return 0;
}

void add_clip(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("avoid-clip", "Before/after clip of one failure-avoidance episode");
  auto args = std::make_shared<ClipArgs>();
  cmd->add_option("--case", args->case_id, "case id, K-A1 ... F-S2")->required();
  cmd->add_option("--seed", args->seed, "scene seed")->required();
  cmd->add_option("--out", args->out, "side-by-side clip, MP4")->required();
  cmd->add_option("--correction", args->correction, "correction name (default: the case's oracle correction)");
  cmd->add_option("--sheet", args->sheet, "PNG of frames from both sides");
  cmd->add_option("--size", args->size, "side of each half in pixels (default 240)");
  cmd->add_option("--fps", args->fps, "frames per simulated second (default 12)");
  cmd->add_option("--before", args->before, "seconds before the moment (default 2)");
  cmd->callback([args, &exit_code] { exit_code = run_clip(*args); });
}

const h2rat::sim_cli::Registrar registrar(add_clip);

}  // namespace
