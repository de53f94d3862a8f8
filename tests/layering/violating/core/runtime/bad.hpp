// A file that breaks two rules, for the test that the layering check refuses it.
#pragma once
#include <nlohmann/json.hpp>

#include "kinedex/core/offline/index.hpp"
