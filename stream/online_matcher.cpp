#include "stream/online_matcher.hpp"

namespace kinedex::stream {

OnlineMatcher::OnlineMatcher(const std::vector<Pattern>& patterns, double fps) {
    trackers_.reserve(patterns.size());
    for (const Pattern& p : patterns) trackers_.emplace_back(p, fps);
}

}  // namespace kinedex::stream
