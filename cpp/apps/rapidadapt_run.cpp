// rapidadapt-run: the embedded-style executable. For now it reports its version and usage;
// scenarios, logs and checkpoints arrive with the control loop.
#include <cstdio>
#include <cstring>

#include "rapidadapt/version.hpp"

namespace {
void print_help(std::FILE* out) {
  std::fprintf(out,
               "usage: rapidadapt-run [--help] [--version]\n"
               "\n"
               "Runs rapidadapt scenarios in a fixed-rate control loop.\n"
               "\n"
               "options:\n"
               "  --help      show this message and exit\n"
               "  --version   print the version and exit\n");
}
}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      print_help(stdout);
      return 0;
    }
    if (std::strcmp(argv[i], "--version") == 0) {
      std::printf("rapidadapt-run %s\n", rapidadapt::version());
      return 0;
    }
    std::fprintf(stderr, "rapidadapt-run: unknown option '%s'\n", argv[i]);
    print_help(stderr);
    return 2;
  }
  print_help(stdout);
  return 0;
}
