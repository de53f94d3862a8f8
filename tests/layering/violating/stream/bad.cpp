// Breaks the rule that stream/ uses core only.
#include "kinedex/drivers/file_replay.hpp"
// Names a library header by its folder, not by its installed name.
#include "core/offline/index.hpp"
