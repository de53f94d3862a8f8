// The stream attributes of a motion file replayed through the pipeline: its skeleton, rig
// map, up axis, rate and rest-pose body units, as the offline path uses them. The offline
// side builds the plain runtime object (core/runtime/stream_setup.hpp); the per-frame path
// only reads it.
#pragma once
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/runtime/stream_setup.hpp"

namespace kinedex {

StreamSetup setup_for(const Motion& m, UpAxis up = UpAxis::automatic);

}  // namespace kinedex
