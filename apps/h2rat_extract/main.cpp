// h2rat_extract: encodes every distinct frame of a dataset directory with the engine's own FrameEncoder and
// caches the VGG16 pool5 features as fp16 (docs/dataset-format.md, "Features cache"), so that training sees
// exactly what inference sees.
//
//   h2rat_extract DIR [--backend auto|opencv|onednn] [--precision auto|fp32|bf16|int8] [--threads N]
//                     [--trunk T.onnx] [--rebuild] [--limit N]
//
// Resumable: a row counts once its line is in <tag>.frames.tsv (written after its data), so an interrupted run
// is continued by running the same command again. A cache made with another trunk is refused (--rebuild).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>

#include "cli_support.h"
#include "dataset.h"
#include "encoder_cli.h"
#include "h2rat/h2rat.h"
#include "h2rat/vision.h"
#include "progress.h"

namespace {

using h2rat::Status;
using h2rat::StatusCode;
using namespace h2rat_data;

struct Options {
  std::string dir;
  h2rat_cli::EncoderFlags encoder;
  bool rebuild = false;
  long limit = -1;
};

// 2: the input is wrong (fix the data or the command); 1: anything else.
int fail(const Status& s) { return h2rat_cli::report_failure("h2rat_extract", s); }

struct Listed {
  std::string frame, sha;
};

// The finished rows of an existing cache: complete lines of frames.tsv, cut to the rows the .f16 holds.
Status read_listed(const std::string& base, std::vector<Listed>& out) {
  out.clear();
  std::ifstream in(base + ".frames.tsv", std::ios::binary);
  if (!in) return Status::Ok();
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 0;
  for (std::size_t nl; (nl = text.find('\n', pos)) != std::string::npos; pos = nl + 1) {
    const std::string line = text.substr(pos, nl - pos);
    const auto t = line.find('\t');
    if (t == std::string::npos || line.size() - t - 1 != 64)
      return Status::Error(StatusCode::io_error, "%s.frames.tsv line %zu is damaged: use --rebuild", base.c_str(),
                           out.size() + 1);
    out.push_back(Listed{line.substr(0, t), line.substr(t + 1)});
  }
  struct stat st {};
  const std::size_t rows = ::stat((base + ".f16").c_str(), &st) == 0 ? static_cast<std::size_t>(st.st_size) / kRowBytes : 0;
  if (out.size() > rows) out.resize(rows);  // a line without its data cannot happen, but never trust it
  return Status::Ok();
}

Status rewrite_list(const std::string& base, const std::vector<Listed>& rows) {
  const std::string tmp = base + ".frames.tsv.tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    for (const Listed& r : rows) out << r.frame << '\t' << r.sha << '\n';
    if (!out) return Status::Error(StatusCode::io_error, "%s: cannot write", tmp.c_str());
  }
  if (std::rename(tmp.c_str(), (base + ".frames.tsv").c_str()) != 0)
    return Status::Error(StatusCode::io_error, "%s.frames.tsv: cannot rename into place", base.c_str());
  if (::truncate((base + ".f16").c_str(), static_cast<off_t>(rows.size() * kRowBytes)) != 0 && !rows.empty())
    return Status::Error(StatusCode::io_error, "%s.f16: cannot truncate to %zu rows", base.c_str(), rows.size());
  return Status::Ok();
}

Status encode_frame(h2rat::FrameEncoder& encoder, const std::string& path, std::vector<float>& features,
                    std::vector<std::uint16_t>& half) {
  cv::Mat image;
  if (Status s = h2rat_cli::read_frame(path, image); !s) return s;
  if (Status s = encoder.encode(image, features.data()); !s)
    return Status::Error(s.code(), "%s: %s", path.c_str(), s.message());
  for (std::size_t i = 0; i < features.size(); ++i) {
    const float v = features[i];
    if (!std::isfinite(v) || std::fabs(v) > 65504.f)
      return Status::Error(StatusCode::internal, "%s: feature %zu = %g does not fit fp16", path.c_str(), i, v);
    half[i] = float_to_half(v);
  }
  return Status::Ok();
}

int run(const Options& o) {
  std::vector<Sample> samples;
  if (Status s = load_index(o.dir, samples); !s) return fail(s);
  const std::vector<std::string> frames = distinct_frames(samples);

  std::unique_ptr<h2rat::FrameEncoder> encoder;
  if (Status s = h2rat_cli::open_encoder(o.encoder, encoder); !s) return fail(s);
  const h2rat::EncoderInfo& ei = encoder->info();

  CacheInfo info;
  info.backend = h2rat::backend_name(ei.backend);
  info.precision = h2rat::precision_name(ei.precision);
  info.tag = h2rat_cli::cache_tag(ei);
  info.isa = ei.isa;
  info.trunk_sha256 = ei.trunk_sha256;
  ::mkdir((o.dir + "/features").c_str(), 0777);
  const std::string base = cache_base(o.dir, info.tag);

  std::vector<Listed> listed;
  CacheInfo old;
  if (!o.rebuild && read_cache_info(o.dir, info.tag, old)) {
    if (old.trunk_sha256 != info.trunk_sha256)
      return fail(Status::Error(StatusCode::trunk_mismatch, "%s.json was made with trunk %.12s..., this trunk is "
                                "%.12s...: the cache is stale, rerun with --rebuild", base.c_str(),
                                old.trunk_sha256.c_str(), info.trunk_sha256.c_str()));
    if (Status s = read_listed(base, listed); !s) return fail(s);
  }
  // A frame that changed since it was encoded makes the cache stale, like a new trunk.
  for (const Listed& r : listed) {
    std::string sha;
    if (Status s = h2rat::sha256_file(o.dir + "/" + r.frame, sha); !s || sha != r.sha)
      return fail(Status::Error(StatusCode::invalid_argument, "%s changed (or vanished) since it was encoded: the "
                                "cache is stale, rerun with --rebuild", r.frame.c_str()));
  }
  if (Status s = rewrite_list(base, listed); !s) return fail(s);
  info.frames = listed.size();
  if (Status s = write_cache_info(o.dir, info); !s) return fail(s);

  std::map<std::string, bool> done;
  for (const Listed& r : listed) done[r.frame] = true;
  std::vector<std::string> todo;
  for (const std::string& f : frames)
    if (!done.count(f)) todo.push_back(f);
  if (o.limit >= 0 && static_cast<std::size_t>(o.limit) < todo.size()) todo.resize(static_cast<std::size_t>(o.limit));

  std::fprintf(stderr, "h2rat_extract: %zu frames, %zu cached, %zu to encode with %s %s (%s) -> %s.f16\n",
               frames.size(), listed.size(), todo.size(), info.backend.c_str(), info.precision.c_str(),
               info.isa.c_str(), base.c_str());
  std::FILE* data = std::fopen((base + ".f16").c_str(), "ab");
  std::FILE* list = std::fopen((base + ".frames.tsv").c_str(), "ab");
  if (!data || !list) {
    if (data) std::fclose(data);
    if (list) std::fclose(list);
    return fail(Status::Error(StatusCode::io_error, "%s: cannot open the cache files for appending", base.c_str()));
  }
  std::vector<float> features(h2rat::kFeatureCount);
  std::vector<std::uint16_t> half(h2rat::kFeatureCount);
  h2rat_progress::Bar bar("encoding", todo.size(), "frames");
  const auto start = std::chrono::steady_clock::now();
  Status status;
  for (std::size_t k = 0; k < todo.size() && status; ++k) {
    const std::string path = o.dir + "/" + todo[k];
    std::string sha;
    status = h2rat::sha256_file(path, sha);
    if (status) status = encode_frame(*encoder, path, features, half);
    if (!status) break;
    // Data first, then the line that makes the row count: an interruption between them loses only this row.
    if (std::fwrite(half.data(), 2, half.size(), data) != half.size() || std::fflush(data) != 0) {
      status = Status::Error(StatusCode::io_error, "%s.f16: write failed (disk full?)", base.c_str());
      break;
    }
    std::fprintf(list, "%s\t%s\n", todo[k].c_str(), sha.c_str());
    if (std::fflush(list) != 0) status = Status::Error(StatusCode::io_error, "%s.frames.tsv: write failed", base.c_str());
    bar.update(k + 1);
  }
  std::fclose(data);
  std::fclose(list);
  bar.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t encoded = bar.count();
  if (Status s = read_listed(base, listed); !s) return fail(s);
  info.frames = listed.size();
  std::map<std::string, bool> have;
  for (const Listed& r : listed) have[r.frame] = true;
  info.complete = std::all_of(frames.begin(), frames.end(), [&](const std::string& f) { return have.count(f) > 0; });
  info.frames_per_second = encoded > 0 && seconds > 0 ? static_cast<double>(encoded) / seconds : old.frames_per_second;
  if (Status s = write_cache_info(o.dir, info); !s) return fail(s);
  if (!status) return fail(status);
  std::printf("%s: %zu of %zu frames cached (%s); encoded %zu in %.1f s = %.2f frames/s (%s %s, %s)\n",
              base.c_str(), info.frames, frames.size(), info.complete ? "complete" : "partial", encoded, seconds,
              seconds > 0 ? static_cast<double>(encoded) / seconds : 0.0, info.backend.c_str(),
              info.precision.c_str(), info.isa.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"Encodes every frame of a dataset directory into a cached fp16 feature file (resumable)"};
  h2rat_cli::setup_help(app, "h2rat_sim generate --out data/sim --per-case 20 --seed 1000   # a dataset to encode\n"
                             "h2rat_extract data/sim --backend onednn --precision bf16");
  Options o;
  app.add_option("DIR", o.dir, "Dataset directory (docs/dataset-format.md)")->required();
  h2rat_cli::add_encoder_flags(app, o.encoder);
  app.add_flag("--rebuild", o.rebuild, "Discard an existing cache of this backend and precision and start over");
  app.add_option("--limit", o.limit, "Encode at most N more frames (then stop; run again to go on)")
      ->check(CLI::NonNegativeNumber);
  app.set_version_flag("--version", std::string("h2rat_extract ") + h2rat::version());
  if (const int rc = h2rat_cli::parse(app, argc, argv, "h2rat_extract"); rc >= 0) return rc;
  return run(o);
}
