#include "rapidadapt/common/version.hpp"

namespace rapidadapt {
const char* version() { return RAPIDADAPT_VERSION; }
}
