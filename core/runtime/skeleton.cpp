#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

int Skeleton::find(const std::string& name) const {
    for (std::size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].name == name) return static_cast<int>(i);
    return -1;
}

}  // namespace kinedex
