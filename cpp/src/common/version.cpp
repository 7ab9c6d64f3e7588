#include "rapidadapt/version.hpp"

namespace rapidadapt {
const char* version() { return RAPIDADAPT_VERSION; }
}
