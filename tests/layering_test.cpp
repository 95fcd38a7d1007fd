// The layers include one way (design.md Sec. 2): kernels/ includes nothing from engine/, io/ or
// scenes/, nor xsimd, TBB or the standard containers; engine/ includes nothing from io/.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace {

namespace fs = std::filesystem;

std::vector<std::string> offending_includes(const std::string& dir, const std::regex& bad) {
  std::vector<std::string> out;
  const std::regex include(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
  for (const auto& f :
       fs::recursive_directory_iterator(std::string(BLUNT_SOURCE_DIR) + "/" + dir)) {
    if (!f.is_regular_file()) continue;
    std::ifstream in(f.path());
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::smatch m;
      if (std::regex_search(line, m, include) && std::regex_search(m[1].str(), bad))
        out.push_back(f.path().string() + ":" + std::to_string(n) + ": " + line);
    }
  }
  return out;
}

TEST(Layering, KernelsArePure) {
  const auto bad = offending_includes(
      "kernels", std::regex(R"(^(engine|io|scenes)/|xsimd|tbb|^vector$|^string$|^map$|^memory$)"));
  EXPECT_TRUE(bad.empty()) << bad.front();
  // and the check itself can fail: engine/ does include xsimd
  EXPECT_FALSE(offending_includes("engine", std::regex("xsimd")).empty());
}

TEST(Layering, EngineDoesNotIncludeIo) {
  const auto bad = offending_includes("engine", std::regex(R"(^(io|scenes)/)"));
  EXPECT_TRUE(bad.empty()) << bad.front();
}

}  // namespace
