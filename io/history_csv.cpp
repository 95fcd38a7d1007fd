#include "io/history_csv.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace blunt {

void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << text;
    if (!out) throw std::runtime_error("error while writing " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

void write_history_csv(const HistoryRecorder& h, const std::string& path) {
  std::string s;
  const auto& cols = h.columns();
  for (std::size_t c = 0; c < cols.size(); ++c)
    s += fmt::format("{}{} [{}]", c ? "," : "", cols[c].name, cols[c].unit);
  s += "\n";
  for (std::size_t r = 0; r < h.num_rows(); ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (c) s += ",";
      s += (cols[c].name == "cycle" || cols[c].name == "eroded")
               ? fmt::format("{}", static_cast<long long>(h.at(r, c)))
               : fmt::format("{:.12g}", h.at(r, c));
    }
    s += "\n";
  }
  write_text_file(path, s);
}

}  // namespace blunt
