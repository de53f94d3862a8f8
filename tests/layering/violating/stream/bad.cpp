// Breaks the rule that stream/ uses core only.
#include "drivers/file_replay.hpp"
