// A public header that includes a private one (detail/ is not installed).
#pragma once
#include "kinedex/core/offline/detail/decimal_sse.hpp"
