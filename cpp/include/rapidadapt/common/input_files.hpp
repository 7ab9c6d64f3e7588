#pragma once
// Input hygiene shared by every loader (design.md §5.4, issue 19): files are read only when they
// are regular files (a FIFO, a device or a folder is refused without blocking), JSON documents
// are refused before parsing when they nest deeper than kMaxJsonDepth, and output paths are
// checked before a run starts.
#include <cstddef>
#include <string>
#include <string_view>

namespace rapidadapt {

// Arrays and objects nested deeper than this are refused (the built-in files nest 5 deep).
inline constexpr int kMaxJsonDepth = 64;

// The deepest nesting of arrays and objects in a JSON text (strings are skipped), counted only
// up to kMaxJsonDepth + 1: linear, no recursion, whatever the text.
int json_nesting_depth(std::string_view text);
// "" when json_nesting_depth(text) <= kMaxJsonDepth, else a message "nests arrays/objects deeper
// than 64 levels" for the caller to throw with its own type and origin.
std::string json_depth_problem(std::string_view text);

// What is wrong with a path given to a loader: "" when it is fine, else e.g. "contains a NUL byte".
std::string path_text_problem(const std::string& path);

struct InputFile {
  std::string text;   // the contents, when error is empty
  std::string error;  // why it was not read: "no such file or directory", "is a FIFO, not a regular file", ...
  bool missing = false;  // the path does not exist
};
// Reads a whole regular file of at most max_bytes. The file is opened non-blocking and checked
// with fstat before anything is read, so a FIFO or a device never blocks.
InputFile read_input_file(const std::string& path, std::size_t max_bytes);
// True when path names an existing regular file (stat, no open: a FIFO does not block).
bool is_regular_file(const std::string& path);

// What is wrong with an output path: "" when it is an existing regular file that may be written,
// or a new name in an existing folder that may be written; else why not ("is a character device,
// not a regular file", "the folder 'x' does not exist", ...). Nothing is created.
std::string output_path_problem(const std::string& path);
// True when both paths name the same file (the same inode, or the same new name).
bool same_output_file(const std::string& a, const std::string& b);

}  // namespace rapidadapt
