// Breaks the rule that stream/ uses core/runtime alone: a motion file's set-up is offline's.
#pragma once
#include "kinedex/core/offline/poses.hpp"
