#pragma once
// The built-in arenas compiled into the library (cmake/EmbedArenas.cmake writes the table).
#include <string>
#include <vector>

namespace rapidadapt::detail {

struct EmbeddedArena {
  std::string name;  // file name without .json
  std::string json;  // the file's text
};

// Sorted by name.
const std::vector<EmbeddedArena>& embedded_arenas();

}  // namespace rapidadapt::detail
