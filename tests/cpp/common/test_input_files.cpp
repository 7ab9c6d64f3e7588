// common/input_files.hpp: JSON depth, regular input files (a FIFO never blocks), output paths.
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "rapidadapt/common/input_files.hpp"

using namespace rapidadapt;

namespace {

// A fresh folder under $TMPDIR (or /tmp), removed with its files at the end.
struct TempDir {
  std::string path;
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/rapidadapt-input-XXXXXX";
    path = ::mkdtemp(pattern.data());
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

}  // namespace

TEST_CASE("json_nesting_depth counts arrays and objects, not brackets inside strings") {
  CHECK(json_nesting_depth("1") == 0);
  CHECK(json_nesting_depth(R"({"a": [1, {"b": []}]})") == 4);
  CHECK(json_nesting_depth(R"([[1], [2], [[3]]])") == 3);
  CHECK(json_nesting_depth(R"({"a": "[[[[[[\"[[[["})") == 1);
  CHECK(json_nesting_depth(std::string(64, '[') + std::string(64, ']')) == 64);
  CHECK(json_depth_problem(std::string(64, '[') + std::string(64, ']')).empty());
  CHECK(json_nesting_depth(std::string(1000000, '[')) == kMaxJsonDepth + 1);  // stops counting past the limit
  CHECK(json_depth_problem(std::string(65, '{')).find("deeper than 64 levels") != std::string::npos);
}

TEST_CASE("read_input_file reads regular files only; a FIFO is refused without blocking") {
  TempDir dir;
  const std::string file = dir.path + "/a.json", fifo = dir.path + "/fifo";
  std::ofstream(file) << "{\"x\": 1}";
  const InputFile ok = read_input_file(file, 1000);
  CHECK(ok.error.empty());
  CHECK(ok.text == "{\"x\": 1}");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const InputFile pipe = read_input_file(fifo, 1000);  // would block forever with an ifstream
  CHECK(pipe.error == "is a FIFO, not a regular file");
  CHECK(!is_regular_file(fifo));
  CHECK(read_input_file(dir.path, 1000).error.find("a folder") != std::string::npos);
  const InputFile missing = read_input_file(dir.path + "/none.json", 1000);
  CHECK(missing.missing);
  CHECK(read_input_file(file, 3).error.find("more than the 3 allowed") != std::string::npos);
  CHECK(read_input_file(std::string("a\0b", 3), 10).error == "the path contains a NUL byte");
}

TEST_CASE("output paths: a regular file or a new name in a writable folder, never a device; sameness by inode") {
  TempDir dir;
  const std::string file = dir.path + "/log.csv", fifo = dir.path + "/fifo";
  std::ofstream(file) << "x";
  CHECK(output_path_problem(file).empty());
  CHECK(output_path_problem(dir.path + "/new.csv").empty());
  CHECK(output_path_problem(dir.path + "/no/such/x.csv").find("does not exist") != std::string::npos);
  CHECK(output_path_problem("/dev/null") == "is a character device, not a regular file");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(output_path_problem(fifo) == "is a FIFO, not a regular file");
  CHECK(output_path_problem(dir.path) == "is a folder, not a regular file");
  CHECK(same_output_file(file, dir.path + "/./log.csv"));
  CHECK(same_output_file(dir.path + "/n.csv", dir.path + "/./n.csv"));
  CHECK(!same_output_file(file, dir.path + "/n.csv"));
  CHECK(!same_output_file(dir.path + "/a", dir.path + "/b"));
}
