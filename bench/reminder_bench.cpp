// reminder_bench: the reminder path (tokenize -> LSTM -> two attention layers -> answer, on a frame already
// encoded) in microseconds, with what it costs in FLOPs and bytes and how close it runs to the machine's
// streaming bandwidth for a buffer the size of the recurrent weights. Google Benchmark; each benchmark also
// times every call on its own and reports the median and p90 in microseconds (counters median_us, p90_us),
// because the targets are medians and a shared machine's preemptions inflate means.
//
//   build-perf/bench/reminder_bench --model M.safetensors [--features F.f32] [--reminder "..."] [--json]
//                                   [--recurrent fp32|fp16|bf16|int8|auto] [any --benchmark_* flag]
//
// --features: kFeatureCount float32 values (region-major pool5, as h2rat_infer --dump-features writes them
// or bench/reminder_peers.py writes them for both engines); default: seeded random ReLU features.
// Benchmarks:
//   Assess            Workspace::assess, the public path, with the kernel this CPU gets (kernel in context) and
//                     W_hh in the --recurrent form (default auto; the one it resolved to is `recurrent` in context)
//   Assess/<form>     the same with W_hh in fp32, fp16, bf16 and int8 (a model loaded in each form)
//   Lstm/<kernel>/<form> nn::run_lstm on the reminder's ids, every kernel this CPU has (avx512, avx2, generic)
//                     and every form
//   Lstm/<kernel>     the same in fp32 (the name the peers script reads for the split below)
//   LstmWords/<kernel>[/<form>]/<n> the same on the first n = 1, 2 words (no W_hh product yet: see LstmWords),
//                     fp32 without the form
//   Attention/<kernel> both attention layers and the answer softmax
//   Encode            Workspace::encode (the frame half: V and W_I V; per frame, not per reminder)
//   StreamRead/<KiB>  reading a buffer of W_hh's size (and of everything the reminder path reads) with AVX2
//                     loads, repeatedly: the bandwidth the LSTM's weight traffic is compared with
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "api/model_impl.h"
#include "h2rat/h2rat.h"
#include "nn/network.h"
#include "trunk_bench_support.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

// A model loaded with one form of W_hh, with its workspace and the frame encoded for it.
struct Variant {
  std::shared_ptr<const h2rat::Model> model;
  std::unique_ptr<h2rat::Workspace> workspace;
  std::unique_ptr<h2rat::EncodedFrame> frame;
};

struct Setup {
  std::shared_ptr<const h2rat::Model> model;  // the --recurrent one (Assess)
  std::unique_ptr<h2rat::Workspace> workspace;
  std::unique_ptr<h2rat::EncodedFrame> frame;
  std::vector<float> features;
  std::string reminder;
  std::vector<std::int32_t> ids;
  std::vector<std::pair<h2rat::Recurrent, Variant>> forms;  // fp32, fp16, bf16, int8
};
Setup g;

constexpr h2rat::Recurrent kForms[] = {h2rat::Recurrent::fp32, h2rat::Recurrent::fp16, h2rat::Recurrent::bf16,
                                      h2rat::Recurrent::int8};

// This thread's CPU time: on a shared machine a call preempted half-way counts its wait in wall time but
// not here, so the CPU-time median is the fairer figure when the load is high (both are reported).
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Per-call latencies (wall and thread CPU time), preallocated so timing allocates nothing inside the loop.
class Latencies {
 public:
  Latencies() {
    wall_.reserve(1 << 20);
    cpu_.reserve(1 << 20);
  }
  void start() {
    cpu0_ = thread_cpu_us();
    t0_ = Clock::now();
  }
  void stop() {
    const auto t1 = Clock::now();
    const double c1 = thread_cpu_us();
    if (wall_.size() < wall_.capacity()) {
      wall_.push_back(std::chrono::duration<double, std::micro>(t1 - t0_).count());
      cpu_.push_back(c1 - cpu0_);
    }
  }
  void report(benchmark::State& state) {
    if (wall_.empty()) return;
    std::sort(wall_.begin(), wall_.end());
    std::sort(cpu_.begin(), cpu_.end());
    auto q = [](const std::vector<double>& v, double p) {
      return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
    };
    state.counters["median_us"] = q(wall_, 0.5);
    state.counters["p10_us"] = q(wall_, 0.1);
    state.counters["p90_us"] = q(wall_, 0.9);
    state.counters["cpu_median_us"] = q(cpu_, 0.5);
  }

 private:
  std::vector<double> wall_, cpu_;
  Clock::time_point t0_;
  double cpu0_ = 0;
};

// ---- cost model of one reminder ----------------------------------------------------------------------------
struct Cost {
  double flops = 0;          // multiply-adds count 2; exp/tanh/sigmoid not counted (see transcendentals)
  double transcendentals = 0;
  double weight_bytes = 0;   // weights read per reminder (W_hh once per word after the first)
  double frame_bytes = 0;    // the encoded frame read per reminder (see reminder_cost)
  double recurrent_bytes = 0;  // the W_hh part of weight_bytes
};

// W_hh passes per reminder: one per word after the first, one fewer with the first-word table (the second
// word's W_hh h_1 comes from it).
int recurrent_passes(int tokens) {
  const bool table = h2rat::impl_of(*g.model).weights.first_word.size() > 0;
  return std::max(0, tokens - (table ? 2 : 1));
}

Cost reminder_cost(const h2rat::ModelDims& m, int tokens, double pass_bytes) {
  const double d = m.hidden_dim, k = m.attention_dim, T = tokens, R = h2rat::kNumRegions;
  const double passes = recurrent_passes(tokens);
  const double steps = h2rat::impl_of(*g.model).weights.first_word.size() > 0 ? T - 1 : T;  // element-wise steps
  Cost c;
  c.flops += passes * 2 * 4 * d * d + steps * 4 * d * 4;  // W_hh h, gates and c, h
  c.transcendentals += steps * 5 * d;                     // 3 sigmoids, 2 tanh per unit and step
  // The SIMD kernels' attention (network.cpp's attend): q = W_Q u_0 + (W_Q V) sum p + b_Q, h per region and
  // feature, its dot with W_P and the K*K context rows; the answer from W_u u_0 and (W_u V) sum p. V is not read.
  const double rows = 1 + m.context_kernel * m.context_kernel;
  for (int l = 0; l < 2; ++l) {
    c.flops += 2 * k * d + (l > 0 ? 2 * k * R : 0) + R * k * (3 + 2 * rows) + 4 * R;
    c.transcendentals += R * k + R;
  }
  c.flops += 2 * 4 * d + 2 * 2 * 4 * R;
  c.recurrent_bytes = passes * pass_bytes;
  const bool half_query = h2rat::impl_of(*g.model).weights.precision != h2rat::Recurrent::fp32;  // W_Q in fp16
  c.weight_bytes = c.recurrent_bytes + (T - 1) * 4 * d * 8 /* P columns, double */ + 6 * d * 8 /* first word */ +
                   2 * k * d * (half_query ? 2 : 4) + 2 * (rows + 1) * k * 4 + 4 * d * 4;
  c.frame_bytes = (2 * k * R + k * R + 4 * R) * 4;  // e^(2 W_I V) per layer, W_Q V (layer 2), W_u V
  return c;
}

void add_cost_counters(benchmark::State& state, const Cost& c, double seconds_per_call) {
  state.counters["flops"] = c.flops;
  state.counters["weight_bytes"] = c.weight_bytes;
  state.counters["frame_bytes"] = c.frame_bytes;
  if (seconds_per_call > 0) {
    state.counters["GFLOP_per_s"] = c.flops / seconds_per_call * 1e-9;
    state.counters["weight_GB_per_s"] = c.weight_bytes / seconds_per_call * 1e-9;
  }
}

// ---- benchmarks --------------------------------------------------------------------------------------------

double pass_bytes(const h2rat::Model& model) { return h2rat::nn::recurrent_pass_bytes(h2rat::impl_of(model).weights); }

void time_assess(benchmark::State& state, const h2rat::Model& model, h2rat::Workspace& workspace,
                 const h2rat::EncodedFrame& frame) {
  h2rat::Assessment a;
  Latencies lat;
  for (auto _ : state) {
    lat.start();
    const h2rat::Status s = workspace.assess(frame, g.reminder, a);
    lat.stop();
    if (!s) state.SkipWithError(s.message());
    benchmark::DoNotOptimize(a.probabilities.data());
  }
  lat.report(state);
  add_cost_counters(state, reminder_cost(model.dims(), a.token_count, pass_bytes(model)),
                    state.counters["median_us"] * 1e-6);
  state.counters["tokens"] = a.token_count;
  state.counters["recurrent_pass_bytes"] = pass_bytes(model);
}

void Assess(benchmark::State& state) { time_assess(state, *g.model, *g.workspace, *g.frame); }

void AssessForm(benchmark::State& state, const Variant& v) { time_assess(state, *v.model, *v.workspace, *v.frame); }

h2rat::nn::Weights weights_with(h2rat::nn::Kernel kernel, const h2rat::Model& model) {
  h2rat::nn::Weights w = h2rat::impl_of(model).weights;
  w.kernel = kernel;
  return w;
}

const h2rat::Model& fp32_model() { return *g.forms.front().second.model; }

// Times the LSTM alone on the first `words` words of the reminder (its median goes to the counters).
void time_lstm(benchmark::State& state, const h2rat::nn::Weights& w, int words) {
  h2rat::nn::Scratch s;
  s.resize(w.dims);
  Latencies lat;
  for (auto _ : state) {
    lat.start();
    h2rat::nn::run_lstm(w, g.ids.data(), words, s);
    lat.stop();
    benchmark::DoNotOptimize(s.u.data());
  }
  lat.report(state);
}

// The LSTM on the first `words` words only. With the first-word table, one word is a table lookup and two
// add one element-wise step (the second word's W_hh h_1 is in the table); without it, one word is one
// element-wise step. From these the script splits Lstm into W_hh products and element-wise work.
void LstmWords(benchmark::State& state, h2rat::nn::Kernel kernel, const h2rat::Model& model, int words) {
  time_lstm(state, weights_with(kernel, model), std::min(words, static_cast<int>(g.ids.size())));
}

void Lstm(benchmark::State& state, h2rat::nn::Kernel kernel, const h2rat::Model& model) {
  const h2rat::nn::Weights w = weights_with(kernel, model);
  const int tokens = static_cast<int>(g.ids.size());
  time_lstm(state, w, tokens);
  const Cost c = reminder_cost(w.dims, tokens, h2rat::nn::recurrent_pass_bytes(w));
  state.counters["recurrent_passes"] = recurrent_passes(tokens);
  const double seconds = state.counters["median_us"] * 1e-6;
  state.counters["recurrent_bytes"] = c.recurrent_bytes;
  if (seconds > 0) state.counters["recurrent_GB_per_s"] = c.recurrent_bytes / seconds * 1e-9;
}

void Attention(benchmark::State& state, h2rat::nn::Kernel kernel) {
  const h2rat::nn::Weights w = weights_with(kernel, fp32_model());
  h2rat::nn::Scratch s;
  s.resize(w.dims);
  h2rat::nn::run_lstm(w, g.ids.data(), static_cast<int>(g.ids.size()), s);
  const h2rat::nn::Vector R = s.u;
  std::array<float, h2rat::kNumRegions> p1{}, p2{};
  std::array<float, h2rat::kNumTypes> probabilities{};
  const h2rat::nn::FrameFeatures& f = h2rat::data_of(*g.frame).features;
  Latencies lat;
  for (auto _ : state) {
    lat.start();
    s.u = R;
    h2rat::nn::attend(w, f, 0, 0, p1.data(), s);
    h2rat::nn::attend(w, f, 1, 0, p2.data(), s);
    h2rat::nn::answer(w, f, s, probabilities.data());
    lat.stop();
    benchmark::DoNotOptimize(probabilities.data());
  }
  lat.report(state);
}

void Encode(benchmark::State& state) {
  h2rat::EncodedFrame frame(g.model);
  Latencies lat;
  for (auto _ : state) {
    lat.start();
    const h2rat::Status s = g.workspace->encode(g.features.data(), g.features.size(), frame);
    lat.stop();
    if (!s) state.SkipWithError(s.message());
  }
  lat.report(state);
}

#if defined(__x86_64__)
__attribute__((target("avx2"))) float read_all(const float* p, std::size_t n) {
  __m256 a0 = _mm256_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
  for (std::size_t i = 0; i + 32 <= n; i += 32) {
    a0 = _mm256_add_ps(a0, _mm256_load_ps(p + i));
    a1 = _mm256_add_ps(a1, _mm256_load_ps(p + i + 8));
    a2 = _mm256_add_ps(a2, _mm256_load_ps(p + i + 16));
    a3 = _mm256_add_ps(a3, _mm256_load_ps(p + i + 24));
  }
  alignas(32) float out[8];
  _mm256_store_ps(out, _mm256_add_ps(_mm256_add_ps(a0, a1), _mm256_add_ps(a2, a3)));
  return out[0] + out[7];
}
#else
float read_all(const float* p, std::size_t n) {
  float s = 0;
  for (std::size_t i = 0; i < n; ++i) s += p[i];
  return s;
}
#endif

void StreamRead(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)) * 1024 / sizeof(float);
  h2rat::nn::AlignedFloats buffer(n);
  std::fill(buffer.data(), buffer.data() + n, 1.0f);
  for (auto _ : state) benchmark::DoNotOptimize(read_all(buffer.data(), n));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n * sizeof(float)));
}

std::vector<float> load_or_make_features(const std::string& path) {
  std::vector<float> f(h2rat::kFeatureCount);
  if (!path.empty()) {
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(f.data()), static_cast<std::streamsize>(f.size() * sizeof(float)));
    if (!in) {
      std::fprintf(stderr, "cannot read %d float32 values from %s\n", h2rat::kFeatureCount, path.c_str());
      std::exit(3);
    }
    return f;
  }
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.f, 1.f);
  for (float& v : f) v = std::max(0.f, n(rng)) * 2.f;  // pool5-like: non-negative, half zeros
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  // Our flags first (Google Benchmark keeps the --benchmark_* ones).
  std::string model_path, features_path, reminder = "the gripper is too high, lower the arm a bit";
  h2rat::Recurrent recurrent = h2rat::Recurrent::automatic;
  bool json = false;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) std::fprintf(stderr, "%s needs a value\n", a.c_str()), std::exit(2);
      return argv[++i];
    };
    if (a == "--model") model_path = value();
    else if (a == "--features") features_path = value();
    else if (a == "--reminder") reminder = value();
    else if (a == "--json") json = true;
    else if (a == "--recurrent") {
      const std::string name = value();
      if (!h2rat::parse_recurrent(name, recurrent))
        return std::fprintf(stderr, "--recurrent: fp32, fp16, bf16, int8 or auto, not '%s'\n", name.c_str()), 2;
    }
    else if (a == "--help" || a == "-h") {
      std::printf("reminder_bench --model M.safetensors [--features F.f32] [--reminder TEXT] [--json] "
                  "[--recurrent fp32|fp16|bf16|int8|auto] [--benchmark_*]\n");
      return 0;
    } else rest.push_back(argv[i]);
  }
  if (model_path.empty()) return std::fprintf(stderr, "reminder_bench: --model is required (see --help)\n"), 2;
  static std::string format = "--benchmark_format=json";
  if (json) rest.push_back(format.data());
  int bargc = static_cast<int>(rest.size());
  benchmark::Initialize(&bargc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(bargc, rest.data())) return 2;

  h2rat::LoadOptions options;
  options.recurrent = recurrent;
  if (h2rat::Status s = h2rat::Model::load(model_path, g.model, options); !s)
    return std::fprintf(stderr, "%s\n", s.message()), 4;
  g.features = load_or_make_features(features_path);
  g.reminder = reminder;
  g.workspace = std::make_unique<h2rat::Workspace>(g.model);
  g.frame = std::make_unique<h2rat::EncodedFrame>(g.model);
  if (h2rat::Status s = g.workspace->encode(g.features.data(), g.features.size(), *g.frame); !s)
    return std::fprintf(stderr, "%s\n", s.message()), 5;
  for (h2rat::Recurrent form : kForms) {
    Variant v;
    options.recurrent = form;
    if (h2rat::Status s = h2rat::Model::load(model_path, v.model, options); !s)
      return std::fprintf(stderr, "%s\n", s.message()), 4;
    v.workspace = std::make_unique<h2rat::Workspace>(v.model);
    v.frame = std::make_unique<h2rat::EncodedFrame>(v.model);
    if (h2rat::Status s = v.workspace->encode(g.features.data(), g.features.size(), *v.frame); !s)
      return std::fprintf(stderr, "%s\n", s.message()), 5;
    g.forms.emplace_back(form, std::move(v));
  }
  h2rat::Assessment a;
  if (h2rat::Status s = g.workspace->assess(*g.frame, g.reminder, a); !s)
    return std::fprintf(stderr, "%s\n", s.message()), 5;
  for (int t = 0; t < a.token_count; ++t) g.ids.push_back(a.tokens[t].id);

  const h2rat::bench::Machine machine = h2rat::bench::describe_machine();
  const h2rat::ModelDims& d = g.model->dims();
  const Cost cost = reminder_cost(d, a.token_count, pass_bytes(*g.model));
  benchmark::AddCustomContext("cpu", machine.cpu);
  benchmark::AddCustomContext("simd", machine.simd);
  benchmark::AddCustomContext("load_average_1min", std::to_string(machine.load_average));
  benchmark::AddCustomContext("kernel", h2rat::nn::kernel_name(h2rat::impl_of(*g.model).weights.kernel));
  benchmark::AddCustomContext("recurrent_asked", h2rat::recurrent_name(recurrent));
  benchmark::AddCustomContext("recurrent", h2rat::recurrent_name(g.model->recurrent()));
  benchmark::AddCustomContext("recurrent_choice", g.model->recurrent_choice());
  for (const auto& [form, v] : g.forms)
    benchmark::AddCustomContext(std::string("recurrent_pass_bytes_") + h2rat::recurrent_name(form),
                                std::to_string(pass_bytes(*v.model)));
  benchmark::AddCustomContext("model", model_path);
  char dims[128];
  std::snprintf(dims, sizeof(dims), "vocab %d, embed %d, hidden %d, attention %d", d.vocab_size, d.embed_dim,
                d.hidden_dim, d.attention_dim);
  benchmark::AddCustomContext("dims", dims);
  benchmark::AddCustomContext("reminder", g.reminder);
  benchmark::AddCustomContext("tokens", std::to_string(a.token_count));
  char answer[160];  // so a peer engine run on the same model and features can be checked against ours
  std::snprintf(answer, sizeof(answer), "%.9g %.9g %.9g %.9g", a.probabilities[0], a.probabilities[1],
                a.probabilities[2], a.probabilities[3]);
  benchmark::AddCustomContext("probabilities", answer);
  std::string ids;
  for (int t = 0; t < a.token_count; ++t) ids += (t ? " " : "") + std::to_string(a.tokens[t].id);
  benchmark::AddCustomContext("token_ids", ids);
  benchmark::AddCustomContext("flops_per_reminder", std::to_string(cost.flops));
  benchmark::AddCustomContext("weight_bytes_per_reminder", std::to_string(cost.weight_bytes));
  benchmark::AddCustomContext("recurrent_weight_bytes", std::to_string(pass_bytes(*g.model)));
  benchmark::AddCustomContext("recurrent_passes", std::to_string(recurrent_passes(a.token_count)));
  benchmark::AddCustomContext("first_word_table", h2rat::impl_of(*g.model).weights.first_word.size() > 0 ? "yes" : "no");

  using h2rat::nn::Kernel;
  benchmark::RegisterBenchmark("Assess", Assess)->MinTime(1.0);
  for (const auto& [form, v] : g.forms) {
    const Variant* variant = &v;
    benchmark::RegisterBenchmark((std::string("Assess/") + h2rat::recurrent_name(form)).c_str(),
                                 [variant](benchmark::State& s) { AssessForm(s, *variant); })->MinTime(0.5);
  }
  for (Kernel k : {Kernel::avx512, Kernel::avx2, Kernel::generic}) {
    if (!h2rat::nn::cpu_supports(k)) continue;
    const std::string kname = h2rat::nn::kernel_name(k);
    for (const auto& [form, v] : g.forms) {
      const h2rat::Model* model = v.model.get();
      const std::string name = form == h2rat::Recurrent::fp32 ? "Lstm/" + kname
                                                             : "Lstm/" + kname + "/" + h2rat::recurrent_name(form);
      benchmark::RegisterBenchmark(name.c_str(), [k, model](benchmark::State& s) { Lstm(s, k, *model); })->MinTime(0.3);
    }
    for (const auto& [form, v] : g.forms) {
      const h2rat::Model* model = v.model.get();
      const std::string prefix = form == h2rat::Recurrent::fp32 ? "LstmWords/" + kname + "/"
                                                               : "LstmWords/" + kname + "/" + h2rat::recurrent_name(form) + "/";
      for (int words : {1, 2})
        benchmark::RegisterBenchmark((prefix + std::to_string(words)).c_str(),
                                     [k, model, words](benchmark::State& s) { LstmWords(s, k, *model, words); })->MinTime(0.3);
    }
    benchmark::RegisterBenchmark(("Attention/" + kname).c_str(),
                                 [k](benchmark::State& s) { Attention(s, k); })->MinTime(0.5);
  }
  benchmark::RegisterBenchmark("Encode", Encode)->MinTime(0.5);
  // Buffers of each form's W_hh size (the bandwidth its products are compared with) and of everything the path
  // reads with the chosen form.
  auto* stream = benchmark::RegisterBenchmark("StreamRead", StreamRead);
  std::vector<long> sizes;
  for (const auto& [form, v] : g.forms) sizes.push_back(std::max(4L, static_cast<long>(pass_bytes(*v.model) / 1024)));
  sizes.push_back(static_cast<long>((pass_bytes(*g.model) + cost.frame_bytes + 2.0 * 4 * d.attention_dim * d.hidden_dim) / 1024));
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  for (long kib : sizes) stream->Arg(kib);
  stream->MinTime(0.3);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
