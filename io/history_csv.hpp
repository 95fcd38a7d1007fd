// io/history_csv.hpp -- writes time histories as CSV; the header names every column with its
// unit ("time [s]", "E_kinetic [J]", "tip.ux [m]").
#pragma once

#include <string>

#include "engine/history.hpp"

namespace blunt {

// Writes to path atomically (a temporary file, then a rename). Throws std::runtime_error.
void write_history_csv(const HistoryRecorder& h, const std::string& path);

// Writes text to path atomically.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace blunt
