#include "skelsym/core/version.h"

namespace skelsym {

const char* version() { return SKELSYM_VERSION; }

}  // namespace skelsym
