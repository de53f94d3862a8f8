#include "kinedex/core/runtime/keyframes.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#include "kinedex/core/runtime/mt_matcher.hpp"

namespace kinedex {

namespace {

// 1 in the middle, rising as half a Hann window over the first `border` of the columns
// and falling over the last.
float taper(int row, int rows, float border) {
    if (rows <= 1 || border <= 0) return 1.0f;
    const float x = static_cast<float>(row) / static_cast<float>(rows - 1), edge = std::min(x, 1.0f - x);
    if (edge >= border) return 1.0f;
    return 0.5f * (1.0f - std::cos(std::numbers::pi_v<float> * edge / border));
}

}  // namespace

std::vector<Keyframe> choose_keyframes(const MotionTemplate& t, const KeyframeRule& rule) {
    const int rows = t.columns(), features = feature_count(t.features);
    // Stable entries: the same firm value in the column and both neighbours (outside the
    // template counts as gray).
    std::vector<PatternCode> care(static_cast<std::size_t>(rows)), value(care.size());
    for (int r = 1; r + 1 < rows; ++r)
        for (int f = 0; f < features; ++f) {
            const std::uint8_t q = t.quantized[r][f];
            if (q != 2 && t.quantized[r - 1][f] == q && t.quantized[r + 1][f] == q) {
                care[r] |= PatternCode{1} << f;
                if (q == 1) value[r] |= PatternCode{1} << f;
            }
        }
    PatternCode groups[kSetCount];
    for (int g = 0; g < kSetCount; ++g) groups[g] = region_mask(t.features, static_cast<FeatureSet>(g));
    constexpr int group_count = kSetCount;
    std::vector<float> score(static_cast<std::size_t>(rows * group_count));
    for (int r = 0; r < rows; ++r)
        for (int g = 0; g < group_count; ++g) {
            const int ones = std::popcount(care[r] & value[r] & groups[g]),
                      zeros = std::popcount(care[r] & ~value[r] & groups[g]);
            score[r * group_count + g] = (2.0f * static_cast<float>(ones) + 1.2f * static_cast<float>(zeros)) /
                                         static_cast<float>(std::popcount(groups[g])) * taper(r, rows, rule.border);
        }
    // The mismatches one cell may have for a path through it to stay within the threshold.
    const int budget = mismatches_within(mismatch_cost(t), t.threshold);
    const auto tolerance = [&](int key_entries) {
        if (rule.full_budget) return std::max(0, budget);
        const int share =
            static_cast<int>(std::lround(rule.threshold_share * t.threshold * static_cast<float>(key_entries)));
        return std::max(key_entries >= rule.tolerant_from ? 1 : 0, share);
    };
    std::vector<Keyframe> keys;
    while (static_cast<int>(keys.size()) < rule.max_keyframes) {
        const auto best = std::max_element(score.begin(), score.end());
        if (best == score.end() || !(*best > 0)) break;
        if (*best < rule.min_score && !keys.empty())
            break;  // below the bar: only the single best, when nothing reached it
        const int at = static_cast<int>(best - score.begin()), r = at / group_count, g = at % group_count;
        const PatternCode c = care[r] & groups[g];
        keys.push_back({r, g, c, value[r] & c, tolerance(std::popcount(c))});
        if (*best < rule.min_score) break;
        for (int s = std::max(0, r - rule.min_separation); s <= std::min(rows - 1, r + rule.min_separation); ++s)
            for (int h = 0; h < group_count; ++h) score[s * group_count + h] = 0;
    }
    std::sort(keys.begin(), keys.end(), [](const Keyframe& a, const Keyframe& b) { return a.row < b.row; });
    return keys;
}

}  // namespace kinedex
