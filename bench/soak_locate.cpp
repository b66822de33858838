// Soak test of the plane locator: one process locating many synthetic D435 tabletop frames
// in a row, as a robot's control loop would, watching resident memory and time per frame.
//
// Frames: `--distinct` different frames ([PointNetGrasp]'s seven primitives, three per scene on a table, a
// D435 with its noise model, each frame its own scene and camera: synth::FrameGenerator) are made
// first, then located `--frames` times in turn by one PlaneLocator. Even frames reuse one
// LocateResult (the frame-loop overload, which allocates nothing once warm), odd frames take a fresh
// one by value (allocated and freed every frame), so that both paths are soaked.
//
// Every `--every` frames it prints the resident set size (/proc/self/statm) and the mean and maximum
// wall-clock time per frame of the last window, and its mean CPU time per frame (the process's CPU
// clock: the locator runs on one thread here, so this is its own time, whatever else shares the
// machine's cores). Each frame's result is compared with the result of the same
// frame in the first cycle (poses bit for bit): a buffer reused wrongly would show as a difference.
// At the end: RSS after the first window and at the end, its growth, the first and last windows'
// mean times, and one JSON line. Exit status 1 when the poses differ between cycles or the RSS grew
// by more than --max-rss-growth-kb after the first window (0 = do not check; under valgrind or
// heaptrack RSS is the tool's, so scripts/soak.sh checks RSS only in the plain run).
//
// Usage: build-soak/bench/soak_locate [--frames 10000] [--distinct 50] [--every 100] [--seed 1]
//                                     [--preset standard|fast|accurate] [--max-rss-growth-kb 1024]
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "pose6d/core/stopwatch.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"

using namespace pose6d;
using pose6d::estimate::LocatedObject;
using pose6d::estimate::LocateParams;
using pose6d::estimate::LocateResult;
using pose6d::estimate::PlaneLocator;

namespace {

long rss_kb() {
  long pages_total = 0, pages_resident = 0;
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return -1;
  const int got = std::fscanf(f, "%ld %ld", &pages_total, &pages_resident);
  std::fclose(f);
  if (got != 2) return -1;
  return pages_resident * (sysconf(_SC_PAGESIZE) / 1024);
}

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct Frame {
  DepthImage depth;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
};

// What is compared between cycles: the plane, the number of objects and every pose, bit for bit.
struct Signature {
  std::vector<double> values;
  int reason = 0;
};

Signature signature_of(const LocateResult& r) {
  Signature s;
  s.reason = static_cast<int>(r.reason);
  // push_back, not insert of an initializer list: GCC 12 -O3 warns (-Wstringop-overflow, a false
  // positive) on inserting into the empty vector.
  s.values.reserve(6 + 20 * r.objects.size());
  for (double v : {static_cast<double>(r.plane.normal.x()), static_cast<double>(r.plane.normal.y()),
                   static_cast<double>(r.plane.normal.z()), static_cast<double>(r.plane.d),
                   static_cast<double>(r.objects.size()), static_cast<double>(r.plane_indices.size())})
    s.values.push_back(v);
  for (const LocatedObject& o : r.objects) {
    for (int k = 0; k < 16; ++k) s.values.push_back(o.T_cam_obj.matrix().data()[k]);
    for (double v : {static_cast<double>(o.length), static_cast<double>(o.width), static_cast<double>(o.height),
                     static_cast<double>(o.point_count)})
      s.values.push_back(v);
  }
  return s;
}

bool same(const Signature& a, const Signature& b) {
  return a.reason == b.reason && a.values.size() == b.values.size() &&
         std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)) == 0;
}

int usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--frames N] [--distinct M] [--every K] [--seed S] [--preset standard|fast|accurate] "
               "[--max-rss-growth-kb KB]\n",
               argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  long frames = 10000, every = 100;
  int distinct = 50;
  std::uint64_t seed = 1;
  std::string preset = "standard";
  long max_growth_kb = 1024;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(argv[0]);
    if (a == "--frames") frames = std::atol(argv[++i]);
    else if (a == "--distinct") distinct = std::atoi(argv[++i]);
    else if (a == "--every") every = std::atol(argv[++i]);
    else if (a == "--seed") seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--preset") preset = argv[++i];
    else if (a == "--max-rss-growth-kb") max_growth_kb = std::atol(argv[++i]);
    else return usage(argv[0]);
  }
  if (frames < 1 || distinct < 1 || every < 1 || max_growth_kb < 0 ||
      (preset != "standard" && preset != "fast" && preset != "accurate")) {
    return usage(argv[0]);
  }

  // The frames, made before the loop so that only locating is soaked.
  synth::SynthParams sp;
  sp.tabletop.objects = 3;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = false;
  sp.seed = seed;
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(seed);
  std::vector<Frame> made(static_cast<std::size_t>(distinct));
  {
    synth::FrameGenerator generator(models, sp);
    synth::SynthFrame frame;
    for (int f = 0; f < distinct; ++f) {
      generator.make(f, 0, frame, false);
      made[static_cast<std::size_t>(f)].depth = frame.depth;
      made[static_cast<std::size_t>(f)].T_world_cam = frame.T_world_cam;
    }
  }
  const LocateParams params = preset == "fast" ? LocateParams::fast() : preset == "accurate" ? LocateParams::accurate()
                                                                                             : LocateParams::standard();
  std::printf("soak_locate: %ld frames, %d distinct synthetic D435 tabletop frames (3 objects each), preset %s, seed %llu\n",
              frames, distinct, preset.c_str(), static_cast<unsigned long long>(seed));
  std::printf("%8s %10s %12s %12s %12s\n", "frame", "rss kB", "mean ms", "max ms", "cpu ms");
  std::fflush(stdout);

  PlaneLocator locator(params);
  LocateResult reused;
  std::vector<Signature> first(static_cast<std::size_t>(distinct));
  long mismatches = 0, located_objects = 0;
  const long rss_start = rss_kb();
  long rss_first_window = -1, rss_last = -1;
  double window_sum = 0, window_max = 0, first_window_ms = 0, last_window_ms = 0;
  double window_cpu_start = cpu_ms(), first_window_cpu_ms = 0, last_window_cpu_ms = 0;
  long window_count = 0;
  std::vector<long> rss_series;
  for (long f = 0; f < frames; ++f) {
    const Frame& in = made[static_cast<std::size_t>(f % distinct)];
    const pose6d::Stopwatch watch;
    Signature sig;
    if (f % 2 == 0) {
      locator.locate(in.depth, sp.camera, in.T_world_cam, {}, reused);
      sig = signature_of(reused);
      located_objects += static_cast<long>(reused.objects.size());
    } else {
      const LocateResult fresh = locator.locate(in.depth, sp.camera, in.T_world_cam);
      sig = signature_of(fresh);
      located_objects += static_cast<long>(fresh.objects.size());
    }
    const double ms = watch.ms();
    Signature& ref = first[static_cast<std::size_t>(f % distinct)];
    if (f < distinct) {
      ref = std::move(sig);
    } else if (!same(ref, sig)) {
      ++mismatches;
    }
    window_sum += ms;
    window_max = std::max(window_max, ms);
    ++window_count;
    if ((f + 1) % every == 0 || f + 1 == frames) {
      const long rss = rss_kb();
      const double mean = window_sum / static_cast<double>(window_count);
      const double cpu_now = cpu_ms(), cpu = (cpu_now - window_cpu_start) / static_cast<double>(window_count);
      window_cpu_start = cpu_now;
      std::printf("%8ld %10ld %12.3f %12.3f %12.3f\n", f + 1, rss, mean, window_max, cpu);
      std::fflush(stdout);
      if (rss_first_window < 0) {
        rss_first_window = rss;
        first_window_ms = mean;
        first_window_cpu_ms = cpu;
      }
      last_window_cpu_ms = cpu;
      rss_last = rss;
      last_window_ms = mean;
      rss_series.push_back(rss);
      window_sum = window_max = 0;
      window_count = 0;
    }
  }
  const long growth = rss_last - rss_first_window;
  long rss_max_after = rss_first_window;
  for (long r : rss_series) rss_max_after = std::max(rss_max_after, r);
  std::printf("\nRSS: %ld kB before the loop, %ld kB after the first %ld frames, %ld kB at the end (growth %+ld kB, "
              "largest %ld kB)\n",
              rss_start, rss_first_window, std::min(every, frames), rss_last, growth, rss_max_after);
  std::printf("time per frame: %.3f ms in the first window, %.3f ms in the last (CPU: %.3f and %.3f ms)\n",
              first_window_ms, last_window_ms, first_window_cpu_ms, last_window_cpu_ms);
  std::printf("objects located: %ld (%.2f per frame); results differing from the same frame's first cycle: %ld\n",
              located_objects, static_cast<double>(located_objects) / static_cast<double>(frames), mismatches);
  std::printf("{\"frames\": %ld, \"distinct\": %d, \"preset\": \"%s\", \"rss_start_kb\": %ld, \"rss_after_first_window_kb\": %ld, "
              "\"rss_end_kb\": %ld, \"rss_growth_kb\": %ld, \"rss_max_kb\": %ld, \"first_window_ms\": %.4f, "
              "\"last_window_ms\": %.4f, \"first_window_cpu_ms\": %.4f, \"last_window_cpu_ms\": %.4f, \"mismatches\": %ld}\n",
              frames, distinct, preset.c_str(), rss_start, rss_first_window, rss_last, growth, rss_max_after,
              first_window_ms, last_window_ms, first_window_cpu_ms, last_window_cpu_ms, mismatches);
  int status = 0;
  if (mismatches > 0) {
    std::fprintf(stderr, "soak_locate: %ld results differ from the first cycle's\n", mismatches);
    status = 1;
  }
  if (max_growth_kb > 0 && growth > max_growth_kb) {
    std::fprintf(stderr, "soak_locate: RSS grew by %ld kB after the first window (limit %ld kB)\n", growth, max_growth_kb);
    status = 1;
  }
  return status;
}
