// bench/bench_main.cpp -- entry point of blunt_bench. Records the build's ISA and SIMD width in
// the JSON context (results depend on them, notes-debian12.md trap 8/9), then runs the suites.
//
// Names: UseRealTime() makes Google Benchmark append "/real_time" to every name. The reporters
// below clear that field (BenchmarkName exists so that fields can be cleared), so the console,
// the JSON "name" and "run_name" read BM_WholeCycle/37000/2, the names dashboards and CI look
// up. --benchmark_filter still matches the internal name, which ends in "/real_time": do not
// anchor filters with '$' after the thread count.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_common.hpp"
#include "engine/simd.hpp"

#ifndef BLUNT_ARCH_NAME
#define BLUNT_ARCH_NAME "unknown"
#endif

namespace {

std::string isa_name() {
#if defined(__AVX512F__)
  return "AVX-512";
#elif defined(__AVX2__)
  return "AVX2";
#elif defined(__SSE2__)
  return "SSE2";
#else
  return "scalar";
#endif
}

// "model name (family F, model M)" from /proc/cpuinfo: Google Benchmark's context has the CPU
// count and clock but not the model, and results are only comparable on the same CPU.
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, name, family, model;
  auto value = [](const std::string& l) {
    const auto p = l.find(':');
    if (p == std::string::npos) return std::string();
    const auto b = l.find_first_not_of(" \t", p + 1);
    return b == std::string::npos ? std::string() : l.substr(b);
  };
  while (std::getline(in, line) && !line.empty()) {
    if (line.rfind("model name", 0) == 0)
      name = value(line);
    else if (line.rfind("cpu family", 0) == 0)
      family = value(line);
    else if (line.rfind("model", 0) == 0 && line.rfind("model name", 0) != 0)
      model = value(line);
  }
  if (name.empty()) return "unknown";
  if (!family.empty() && !model.empty()) name += " (family " + family + ", model " + model + ")";
  return name;
}

// Forwards to Base with the "/real_time" name suffix removed.
template <class Base>
class PlainNameReporter : public Base {
 public:
  using Base::Base;
  void ReportRuns(const std::vector<benchmark::BenchmarkReporter::Run>& reports) override {
    std::vector<benchmark::BenchmarkReporter::Run> plain = reports;
    for (auto& r : plain) r.run_name.time_type.clear();
    Base::ReportRuns(plain);
  }
};

// Value of --name=value in argv (before benchmark::Initialize consumes it), or "".
std::string flag_value(int argc, char** argv, const char* name) {
  const std::string prefix = std::string("--") + name + "=";
  std::string v;
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], prefix.c_str(), prefix.size()) == 0) v = argv[i] + prefix.size();
  return v;
}

std::unique_ptr<benchmark::BenchmarkReporter> display_reporter(int argc, char** argv) {
  const std::string format = flag_value(argc, argv, "benchmark_format");
  if (format == "json") return std::make_unique<PlainNameReporter<benchmark::JSONReporter>>();
  if (!format.empty() && format != "console") return nullptr;  // csv (deprecated): library default
  const std::string color = flag_value(argc, argv, "benchmark_color");
  const bool use_color = color == "true" || color == "yes" || color == "1" ||
                         ((color.empty() || color == "auto") && isatty(STDOUT_FILENO));
  const auto opts = use_color ? benchmark::ConsoleReporter::OO_ColorTabular
                              : benchmark::ConsoleReporter::OO_Tabular;
  return std::make_unique<PlainNameReporter<benchmark::ConsoleReporter>>(opts);
}

}  // namespace

int main(int argc, char** argv) {
  auto display = display_reporter(argc, argv);
  // Only the JSON file format is renamed; other --benchmark_out_format values keep the suffix.
  const std::string out_format = flag_value(argc, argv, "benchmark_out_format");
  // why: 1.7.1 rejects a file reporter without --benchmark_out; read it before Initialize()
  // removes the flags from argv
  const bool has_out = !flag_value(argc, argv, "benchmark_out").empty();
  std::unique_ptr<benchmark::BenchmarkReporter> file;
  if (has_out && (out_format.empty() || out_format == "json"))
    file = std::make_unique<PlainNameReporter<benchmark::JSONReporter>>();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("cpu_model", cpu_model());
  std::string blocks;
  for (const std::int64_t n : blunt::bench::element_counts()) {
    const auto d = blunt::bench::block_divisions(n);
    blocks += (blocks.empty() ? "" : ", ") + std::to_string(n) + "=" + std::to_string(d[0]) + "x" +
              std::to_string(d[1]) + "x" + std::to_string(d[2]);
  }
  benchmark::AddCustomContext("blunt_blocks", blocks + " (cubic elements, edge 10 mm, steel)");
  benchmark::AddCustomContext("blunt_arch", BLUNT_ARCH_NAME);
  benchmark::AddCustomContext("blunt_isa", isa_name());
  benchmark::AddCustomContext("blunt_simd_lanes", std::to_string(blunt::simd::kLanes));
  benchmark::AddCustomContext("blunt_simd", BLUNT_ENABLE_SIMD ? "on" : "off");
#ifdef NDEBUG
  benchmark::AddCustomContext("blunt_build", "release");
#else
  benchmark::AddCustomContext("blunt_build", "debug (assertions on)");
#endif
  // A null reporter makes the library use its default one for the flags given.
  benchmark::RunSpecifiedBenchmarks(display.get(), file.get());
  benchmark::Shutdown();
  return 0;
}
