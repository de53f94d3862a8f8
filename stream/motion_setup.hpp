// The stream attributes of a motion file replayed through the pipeline: its skeleton, rig
// map, up axis, rate and rest-pose body units, as the offline path uses them.
#pragma once
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/stream/frame.hpp"

namespace kinedex::stream {

StreamSetup setup_for(const Motion& m, UpAxis up = UpAxis::automatic);

}  // namespace kinedex::stream
