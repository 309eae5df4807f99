// Rendering the robot's camera: a 448x448 colour frame plus its id buffer (the target: under 50 ms on one
// core), per scenario, with the arm at its start pose; the colour pass and the id pass alone; the 1280x720 view.
// Mesa's llvmpipe runs single-threaded here (the renderer sets LP_NUM_THREADS=0 unless it is set); run pinned
// to one core for the figure in the README:  taskset -c 0 build/bench/sim_render_bench
#include <fstream>
#include <string>

#include <benchmark/benchmark.h>

#include "sim/render/renderer.h"
#include "sim/scene/scene_view.h"

namespace {

using namespace h2rat::sim;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

enum Pass { kColorAndIds, kColorOnly, kIdsOnly };

void render_scene(benchmark::State& state, scene::Scenario scenario, int width, int height, Pass pass,
                  int supersample) {
  scene::SceneWorld s = scene::make_scene_world(scenario, 7);
  render::OffscreenRenderer renderer(render::RenderOptions{supersample});
  const render::Camera camera = s.layout.camera.resized(width, height);
  const render::Shadows shadows = scene::scene_shadows(*s.world, s.layout);
  std::vector<VisualInstance> visuals;
  s.world->visuals(visuals);
  renderer.render_color(visuals, camera, s.layout.lighting, &shadows);  // first use loads meshes: not timed
  renderer.render_ids(visuals, camera);
  for (auto _ : state) {
    // Gathering the visuals from the world is part of every frame.
    visuals.clear();
    s.world->visuals(visuals);
    if (pass != kIdsOnly) benchmark::DoNotOptimize(renderer.render_color(visuals, camera, s.layout.lighting, &shadows));
    if (pass != kColorOnly) benchmark::DoNotOptimize(renderer.render_ids(visuals, camera));
  }
  state.counters["visuals"] = static_cast<double>(visuals.size());
}

void BM_Kitchen448ColorAndIds(benchmark::State& s) { render_scene(s, scene::Scenario::kitchen, 448, 448, kColorAndIds, 2); }
void BM_Factory448ColorAndIds(benchmark::State& s) { render_scene(s, scene::Scenario::factory, 448, 448, kColorAndIds, 2); }
void BM_Kitchen448ColorOnly(benchmark::State& s) { render_scene(s, scene::Scenario::kitchen, 448, 448, kColorOnly, 2); }
void BM_Kitchen448IdsOnly(benchmark::State& s) { render_scene(s, scene::Scenario::kitchen, 448, 448, kIdsOnly, 2); }
void BM_Kitchen448ColorNoAA(benchmark::State& s) { render_scene(s, scene::Scenario::kitchen, 448, 448, kColorOnly, 1); }
void BM_Kitchen1280x720ColorAndIds(benchmark::State& s) { render_scene(s, scene::Scenario::kitchen, 1280, 720, kColorAndIds, 2); }

BENCHMARK(BM_Kitchen448ColorAndIds)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Factory448ColorAndIds)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Kitchen448ColorOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kitchen448IdsOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kitchen448ColorNoAA)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kitchen1280x720ColorAndIds)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("cpu_model", cpu_model());
  benchmark::AddCustomContext("target", "448x448 colour + id buffer < 50 ms on one core");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
