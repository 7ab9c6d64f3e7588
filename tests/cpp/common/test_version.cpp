#include <doctest/doctest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "rapidadapt/common/version.hpp"

TEST_CASE("the library version is the one CMakeLists.txt declares") {
  std::ifstream in(std::string(RAPIDADAPT_SOURCE_DIR) + "/CMakeLists.txt");
  std::stringstream text;
  text << in.rdbuf();
  std::smatch match;
  const std::string s = text.str();
  REQUIRE(std::regex_search(s, match, std::regex(R"(project\(rapidadapt VERSION ([0-9.]+))")));
  CHECK(match[1].str() == rapidadapt::version());
}
