#include "core/pattern.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/lane_geometry.hpp"
#include "core/segment_pattern_json.hpp"
#include "core/template_features.hpp"

namespace kinedex {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
// Symmetric pairs of the combined 31-feature code (left/right exchanged by a mirror).
constexpr int kMirrorPairs[][2] = {{0, 1},   {2, 3},   {4, 5},   {6, 7},   {8, 9},   {11, 12}, {13, 14},
                                   {15, 16}, {17, 18}, {19, 20}, {23, 24}, {25, 26}, {27, 28}};

// The feature each feature of a set becomes in the mirror image.
std::array<int, kMaxPatternFeatures> mirror_permutation(PatternFeatures set) {
    std::array<int, kMaxPatternFeatures> to{};
    for (int f = 0; f < kMaxPatternFeatures; ++f) to[f] = f;
    if (set == PatternFeatures::templates39) {
        for (int f = 0; f < kTemplateFeatureCount; ++f) to[f] = kTemplateMirror[f] - 1;
    } else {
        for (const auto& p : kMirrorPairs) to[p[0]] = p[1], to[p[1]] = p[0];
    }
    return to;
}
}  // namespace

int feature_count(PatternFeatures set) {
    return set == PatternFeatures::templates39 ? kTemplateFeatureCount : 31;
}

std::string_view feature_set_name(PatternFeatures set) {
    return set == PatternFeatures::templates39 ? "templates39" : "relational31";
}

std::optional<PatternFeatures> parse_pattern_features(std::string_view name) {
    if (name == "relational31") return PatternFeatures::relational31;
    if (name == "templates39") return PatternFeatures::templates39;
    return std::nullopt;
}

std::string_view pattern_feature_name(PatternFeatures set, int f) {
    if (set == PatternFeatures::templates39) return kTemplateFeatureNames[f];
    for (int s = 0; s < kSetCount; ++s) {
        if (f < kSetSize[s]) return feature_name(static_cast<FeatureSet>(s), f);
        f -= kSetSize[s];
    }
    return {};
}

std::uint32_t combined_code(const FrameCodes& c) {
    return static_cast<std::uint32_t>(c[0]) | static_cast<std::uint32_t>(c[1]) << 11 |
           static_cast<std::uint32_t>(c[2]) << 23;
}

PatternCode mirror_code(PatternFeatures set, PatternCode code) {
    const auto to = mirror_permutation(set);
    PatternCode out = 0;
    for (int f = 0; f < feature_count(set); ++f) out |= ((code >> f) & 1) << to[f];
    return out;
}

int decimation_for(double fps) {
    return std::max(1, static_cast<int>(std::lround(fps / kTemplateRate)));
}

std::vector<PatternCode> decimate(std::span<const PatternCode> frames, int k) {
    std::vector<PatternCode> out;
    out.reserve(frames.size() / k + 1);
    for (std::size_t f = 0; f < frames.size(); f += k) out.push_back(frames[f]);
    return out;
}

std::vector<PatternCode> decimate(std::span<const FrameCodes> frames, int k) {
    std::vector<PatternCode> out;
    out.reserve(frames.size() / k + 1);
    for (std::size_t f = 0; f < frames.size(); f += k) out.push_back(combined_code(frames[f]));
    return out;
}

std::vector<PatternCode> relational_codes(std::span<const FrameCodes> frames) {
    std::vector<PatternCode> out(frames.size());
    for (std::size_t f = 0; f < frames.size(); ++f) out[f] = combined_code(frames[f]);
    return out;
}

std::vector<PatternCode> pattern_codes(PatternFeatures set, const Poses& poses, const BodyUnits& units) {
    if (set == PatternFeatures::templates39) return compute_template_features(poses, units);
    return relational_codes(compute_features(poses, units));
}

namespace {

using Column = std::array<float, kMaxPatternFeatures>;
using Sequence = std::vector<PatternCode>;

// Features past a set's count are 0 in every code and column, so they never cost.
Column to_column(PatternCode code) {
    Column c{};
    for (int f = 0; f < kMaxPatternFeatures; ++f) c[f] = static_cast<float>((code >> f) & 1);
    return c;
}

float column_cost(const Column& t, PatternCode code, int features) {
    float s = 0;
    for (int f = 0; f < features; ++f) s += std::abs(t[f] - static_cast<float>((code >> f) & 1));
    return s / static_cast<float>(features);
}

// Classic DTW (steps (1,0), (0,1), (1,1)) of an example against a real-valued template;
// returns, per template column, the example columns matched to it, and the total cost.
float align(const std::vector<Column>& t, const Sequence& e, int features, std::vector<std::vector<int>>& matched) {
    const std::size_t n = t.size(), m = e.size();
    std::vector<float> d(n * m);
    auto at = [&](std::size_t i, std::size_t j) -> float& { return d[i * m + j]; };
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < m; ++j) {
            const float c = column_cost(t[i], e[j], features);
            float best = i == 0 && j == 0 ? 0 : kInf;
            if (i > 0) best = std::min(best, at(i - 1, j));
            if (j > 0) best = std::min(best, at(i, j - 1));
            if (i > 0 && j > 0) best = std::min(best, at(i - 1, j - 1));
            at(i, j) = best + c;
        }
    matched.assign(n, {});
    std::size_t i = n - 1, j = m - 1;
    while (true) {
        matched[i].push_back(static_cast<int>(j));
        if (i == 0 && j == 0) break;
        if (i == 0)
            --j;
        else if (j == 0)
            --i;
        else {
            const float a = at(i - 1, j - 1), b = at(i - 1, j), c = at(i, j - 1);
            if (a <= b && a <= c)
                --i, --j;
            else if (b <= c)
                --i;
            else
                --j;
        }
    }
    return at(n - 1, m - 1) / static_cast<float>(n + m);
}

std::vector<Column> average_template(const std::vector<Sequence>& examples, int features, int iterations) {
    // Start from the medoid: the example closest (DTW) to all others.
    std::size_t medoid = 0;
    float best = kInf;
    std::vector<std::vector<int>> matched;
    for (std::size_t a = 0; a < examples.size(); ++a) {
        std::vector<Column> ta;
        for (auto c : examples[a]) ta.push_back(to_column(c));
        float total = 0;
        for (std::size_t b = 0; b < examples.size(); ++b)
            if (b != a) total += align(ta, examples[b], features, matched);
        if (total < best) best = total, medoid = a;
    }
    std::vector<Column> t;
    for (auto c : examples[medoid]) t.push_back(to_column(c));
    // Align every example to the template and average what lands on each column.
    for (int it = 0; it < iterations; ++it) {
        std::vector<Column> sum(t.size(), Column{});
        for (const auto& e : examples) {
            align(t, e, features, matched);
            for (std::size_t i = 0; i < t.size(); ++i) {
                Column avg{};
                for (int j : matched[i])
                    for (int f = 0; f < features; ++f) avg[f] += static_cast<float>((e[j] >> f) & 1);
                for (int f = 0; f < features; ++f) sum[i][f] += avg[f] / static_cast<float>(matched[i].size());
            }
        }
        for (std::size_t i = 0; i < t.size(); ++i)
            for (int f = 0; f < features; ++f) t[i][f] = sum[i][f] / static_cast<float>(examples.size());
    }
    return t;
}

void quantize(Pattern& p, float delta) {
    p.quantized.clear();
    for (const Column& c : p.mt) {
        std::array<std::uint8_t, kMaxPatternFeatures> q{};  // past the set's count: required 0
        for (int f = 0; f < feature_count(p.features); ++f) q[f] = c[f] <= delta ? 0 : c[f] >= 1 - delta ? 1 : 2;
        p.quantized.push_back(q);
    }
}

// Drops the steady lead-in and lead-out (columns whose quantized form repeats at the ends,
// keeping two): examples are cut with idle margins of varying length, and a template that
// insists on long margins cannot match a tightly cut or a live occurrence.
void trim_steady_ends(Pattern& p) {
    auto same = [&](std::size_t a, std::size_t b) { return p.quantized[a] == p.quantized[b]; };
    std::size_t lo = 0, hi = p.mt.size();
    while (hi - lo > 4 && same(lo, lo + 2)) ++lo;
    while (hi - lo > 4 && same(hi - 1, hi - 3)) --hi;
    p.mt = std::vector<Column>(p.mt.begin() + static_cast<long>(lo), p.mt.begin() + static_cast<long>(hi));
    p.quantized = {p.quantized.begin() + static_cast<long>(lo), p.quantized.begin() + static_cast<long>(hi)};
}

Pattern template_of(const std::string& name, const std::vector<Sequence>& examples, const LearnOptions& o) {
    Pattern p;
    p.name = name;
    p.features = o.features;
    p.mt = average_template(examples, feature_count(o.features), o.iterations);
    p.gray_delta = o.gray_delta;
    quantize(p, o.gray_delta);
    trim_steady_ends(p);
    return p;
}

}  // namespace

float choose_threshold(std::vector<float> pos, std::vector<float> neg) {
    std::vector<float> all = pos;
    all.insert(all.end(), neg.begin(), neg.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    float best_tau = all.empty() ? 0.1f : all.front();
    double best_f1 = -1;
    for (float tau : all) {
        if (!std::isfinite(tau)) continue;
        const auto tp = std::count_if(pos.begin(), pos.end(), [&](float d) { return d <= tau; });
        const auto fp = std::count_if(neg.begin(), neg.end(), [&](float d) { return d <= tau; });
        const auto fn = static_cast<long>(pos.size()) - tp;
        const double f1 = 2.0 * tp / std::max(1.0, 2.0 * tp + fp + fn);
        if (f1 > best_f1 + 1e-12) best_f1 = f1, best_tau = tau;
    }
    auto next = std::upper_bound(all.begin(), all.end(), best_tau);
    const float upper = next != all.end() && std::isfinite(*next) ? *next : best_tau * 1.25f + 0.005f;
    return 0.5f * (best_tau + upper);
}

Pattern learn_pattern(const std::string& name, const std::vector<std::vector<PatternCode>>& examples,
                      const std::vector<std::vector<PatternCode>>& negatives, const LearnOptions& o) {
    std::vector<Sequence> usable;
    for (const auto& e : examples)
        if (!e.empty()) usable.push_back(e);
    if (usable.empty()) throw InputError("learn: no example with frames");
    Pattern p = template_of(name, usable, o);
    // Leave-one-out distances: how far an unseen example of the action lies from the rest.
    for (std::size_t k = 0; k < usable.size() && usable.size() > 1; ++k) {
        std::vector<Sequence> rest;
        for (std::size_t i = 0; i < usable.size(); ++i)
            if (i != k) rest.push_back(usable[i]);
        p.example_distances.push_back(min_distance(template_of(name, rest, o), usable[k]));
    }
    if (usable.size() == 1) p.example_distances.push_back(min_distance(p, usable[0]));
    std::vector<float> neg;
    for (const auto& n : negatives)
        if (!n.empty()) neg.push_back(min_distance(p, n));
    p.threshold = choose_threshold(p.example_distances, neg);
    double lo = 1e9, hi = 0;
    for (const auto& e : usable) {
        lo = std::min(lo, e.size() / kTemplateRate);
        hi = std::max(hi, e.size() / kTemplateRate);
    }
    p.min_seconds = lo;
    p.max_seconds = hi;
    return p;
}

Pattern mirrored(const Pattern& p) {
    Pattern m = p;
    m.mirrored = !p.mirrored;
    if (p.kind == PatternKind::segments) {
        m.segments = mirrored(p.segments);
        return m;
    }
    const auto to = mirror_permutation(p.features);
    for (std::size_t i = 0; i < p.mt.size(); ++i)
        for (int f = 0; f < kMaxPatternFeatures; ++f) {
            m.mt[i][to[f]] = p.mt[i][f];
            m.quantized[i][to[f]] = p.quantized[i][f];
        }
    return m;
}

MtMatcher::MtMatcher(const Pattern& p, float prune_above) : limit_(prune_above) {
    rows_ = static_cast<int>(p.quantized.size());
    stride_ = kPad + rows_ + kLanes;
    rows_codes_.assign(2 * static_cast<std::size_t>(rows_ + kLanes), 0);
    d_.assign(3 * static_cast<std::size_t>(stride_), kInf);
    s_.assign(d_.size(), 0);
    int total = 0;
    for (int i = 0; i < rows_; ++i) {
        PatternCode care = 0, value = 0;
        for (int f = 0; f < feature_count(p.features); ++f) {
            if (p.quantized[i][f] != 2) care |= PatternCode{1} << f;
            if (p.quantized[i][f] == 1) value |= PatternCode{1} << f;
        }
        rows_codes_[2 * i] = value, rows_codes_[2 * i + 1] = care;
        total += std::popcount(care);
    }
    unit_ = total > 0 ? 1.0f / static_cast<float>(total) : 0.0f;
    reset();
}

void MtMatcher::reset() {
    std::fill(d_.begin(), d_.end(), kInf);
    b0_ = b1_ = b2_ = {rows_, -1};
    slot_ = 0;
    j_ = 0;
}

// One column of the DTW. A cell needs only the two columns before (no cell of its own
// column), so four rows go at once, one per vector lane, in the same float operations as
// one row at a time; the predecessor choice is two compares and selects instead of two
// branches that the data decides (mispredicted about every other row).
float MtMatcher::push(PatternCode code, std::int64_t& start) {
    using F = FloatLanes;
    const int n = rows_;
    const int before = slot_ == 0 ? 2 : slot_ - 1, two_before = before == 0 ? 2 : before - 1;
    float* const d0 = d(slot_);
    const float *const d1 = d(before), *const d2 = d(two_before);
    std::uint32_t* const s0 = s(slot_);
    const std::uint32_t *const s1 = s(before), *const s2 = s(two_before);
    const std::uint64_t* const rows = rows_codes_.data();  // value, care per template column
    // Columns as 32 bits: a match spans at most twice the template, so the start is
    // recovered exactly from the difference however long the stream runs.
    const auto column = static_cast<std::uint32_t>(j_);
    // Rows with a finite predecessor: (1,1) and (1,2) from row i-1, (2,1) from row i-2.
    const int lo = std::max(1, std::min(b1_.lo, b2_.lo) + 1);
    const int hi = std::min(n - 1, std::max(b1_.hi + 2, b2_.hi + 1));
    // The reused slot still holds column j-3's band: what the loop below does not write
    // (it writes whole groups of kLanes rows from lo, row 0 not among them) is cleared.
    // (Clearing the whole stale band first was a tenth of a push.)
    const int written = lo <= hi ? lo + (hi - lo) / kLanes * kLanes + kLanes - 1 : lo - 1;
    for (int i = b0_.lo; i <= std::min(b0_.hi, lo - 1); ++i) d0[i] = kInf;
    for (int i = std::max(b0_.lo, written + 1); i <= b0_.hi; ++i) d0[i] = kInf;
    Band band{n, -1};
    const float first = static_cast<float>(std::popcount((code ^ rows[0]) & rows[1])) * unit_;  // free start
    if (first <= limit_) d0[0] = first, s0[0] = column, band = {0, 0};
    const F limit = F{} + limit_, inf = F{} + kInf, one = F{} + 1.0f, two = F{} + 2.0f, unit = F{} + unit_;
    // The first and last groups with a row kept, and those rows.
    int first_group = -1, last_group = -1;
    unsigned first_bits = 0, last_bits = 0;
    for (int i = lo; i <= hi; i += kLanes) {
        IntLanes mismatches;
        for (int l = 0; l < kLanes; ++l)
            mismatches[l] = std::popcount((code ^ rows[2 * (i + l)]) & rows[2 * (i + l) + 1]);
        const F cost = __builtin_convertvector(mismatches, F) * unit;  // as float(count) * unit_, per lane
        F a, b, c;
        IntLanes sa, sb, sc;
        std::memcpy(&a, d1 + i - 1, sizeof a), std::memcpy(&b, d2 + i - 1, sizeof b);
        std::memcpy(&c, d1 + i - 2, sizeof c);
        std::memcpy(&sa, s1 + i - 1, sizeof sa), std::memcpy(&sb, s2 + i - 1, sizeof sb);
        std::memcpy(&sc, s1 + i - 2, sizeof sc);
        // Predecessors in list order (1,1), (1,2), (2,1); the step weight is added after
        // choosing the cheapest (spec §8.2).
        F best = a, w = one;
        IntLanes s = sa;
        IntLanes m = b < best;
        best = m ? b : best, s = m ? sb : s;
        m = c < best;
        best = m ? c : best, s = m ? sc : s, w = m ? two : w;
        const F dd = best + w * cost;
        const IntLanes keep = (best != inf) & (dd <= limit) & (IntLanes{0, 1, 2, 3} + i < n);
        const F kept = keep ? dd : inf;
        std::memcpy(d0 + i, &kept, sizeof kept), std::memcpy(s0 + i, &s, sizeof s);
        if (const unsigned bits = lanes::lane_bits(keep)) {
            if (first_group < 0) first_group = i, first_bits = bits;
            last_group = i, last_bits = bits;
        }
    }
    if (first_group >= 0) {
        band.lo = std::min(band.lo, first_group + std::countr_zero(first_bits));
        band.hi = std::max(band.hi, last_group + 31 - std::countl_zero(last_bits));
    }
    const float out = d0[n - 1];
    start = j_ - static_cast<std::int64_t>(column - s0[n - 1]);
    slot_ = slot_ == 2 ? 0 : slot_ + 1;  // the slot of column j-2 is written next
    const Band stale = b2_;
    b2_ = b1_, b1_ = band, b0_ = stale;
    ++j_;
    return out;
}

int MtMatcher::row0_mismatch_limit() const {
    // The same float test as push's, so that a skipped column is one push would not keep.
    int m = -1;
    while (m < kMaxPatternFeatures && static_cast<float>(m + 1) * unit_ <= limit_) ++m;
    return m;
}

float min_distance(const Pattern& p, const std::vector<PatternCode>& columns) {
    MtMatcher m(p);
    float best = kInf;
    std::int64_t s;
    for (PatternCode c : columns) best = std::min(best, m.push(c, s));
    return best;
}

std::vector<PatternHit> search_pattern(const Pattern& p, std::span<const PatternCode> frames, double fps) {
    PatternTracker tracker(p, fps);
    std::vector<PatternHit> hits;
    PatternHit h;
    for (std::size_t f = 0; f < frames.size(); ++f)
        if (tracker.push(frames[f], static_cast<std::int64_t>(f), h)) hits.push_back(h);
    return hits;
}

std::string pattern_to_json(const Pattern& p) {
    nlohmann::json j;
    j["format"] = "kinedex-pattern";
    j["version"] = 1;
    j["name"] = p.name;
    if (p.kind == PatternKind::segments) {
        write_segment_fields(p.segments, j);
        j["examples"] = p.examples;
        j["mirrored"] = p.mirrored;
        return j.dump(1) + "\n";
    }
    j["kind"] = "motion_template";
    j["rate_hz"] = kTemplateRate;
    const int count = feature_count(p.features);
    j["feature_set"] = feature_set_name(p.features);
    std::vector<std::string> names;
    for (int f = 0; f < count; ++f) names.emplace_back(pattern_feature_name(p.features, f));
    j["features"] = names;
    j["template"] = nlohmann::json::array();
    for (const auto& c : p.mt) {
        std::vector<double> col;
        for (int f = 0; f < count; ++f) col.push_back(std::round(c[f] * 1000.0) / 1000.0);
        j["template"].push_back(col);
    }
    j["threshold"] = p.threshold;
    j["gray_delta"] = std::round(static_cast<double>(p.gray_delta) * 1e6) / 1e6;  // 0.05, not 0.0500000007
    j["duration_s"] = {p.min_seconds, p.max_seconds};
    j["example_distances"] = p.example_distances;
    j["examples"] = p.examples;
    j["mirrored"] = p.mirrored;
    return j.dump(1) + "\n";
}

Pattern pattern_from_json(const std::string& path, const std::string& text) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        fail_at_byte(path, e.byte, "not valid JSON");
    }
    try {
        if (j.at("format") != "kinedex-pattern") fail_in_file(path, "not a kinedex pattern (format)");
        if (j.at("version") != 1)
            fail_in_file(path, "pattern version " + j.at("version").dump() + ", this kinedex reads 1");
        Pattern p;
        p.name = j.at("name").get<std::string>();
        p.examples = j.value("examples", std::vector<std::string>{});
        p.mirrored = j.value("mirrored", false);
        // Files written before the field hold motion templates.
        const std::string kind = j.value("kind", std::string("motion_template"));
        if (kind == "segments") {
            p.kind = PatternKind::segments;
            p.segments = read_segment_fields(path, j);
            return p;
        }
        if (kind != "motion_template") fail_in_file(path, "unknown kind '" + kind + "' (motion_template or segments)");
        // Files written before the field are in the 31-feature set.
        const std::string set = j.value("feature_set", std::string(feature_set_name(PatternFeatures::relational31)));
        const auto features = parse_pattern_features(set);
        if (!features) fail_in_file(path, "unknown feature_set '" + set + "' (relational31 or templates39)");
        p.features = *features;
        const int count = feature_count(p.features);
        for (const auto& col : j.at("template")) {
            if (static_cast<int>(col.size()) != count)
                fail_in_file(path, "template column without " + std::to_string(count) + " values (" + set + ")");
            std::array<float, kMaxPatternFeatures> c{};
            for (int f = 0; f < count; ++f) c[f] = col[f].get<float>();
            p.mt.push_back(c);
        }
        if (p.mt.empty()) fail_in_file(path, "empty template");
        p.threshold = j.at("threshold").get<float>();
        p.min_seconds = j.at("duration_s")[0].get<double>();
        p.max_seconds = j.at("duration_s")[1].get<double>();
        p.example_distances = j.value("example_distances", std::vector<float>{});
        p.gray_delta = j.value("gray_delta", 0.1f);  // files written before the field used 0.1
        if (!(p.gray_delta >= 0 && p.gray_delta < 0.5f)) fail_in_file(path, "gray_delta must lie in [0, 0.5)");
        quantize(p, p.gray_delta);
        return p;
    } catch (const nlohmann::json::exception& e) {
        fail_in_file(path, std::string("malformed pattern: ") + e.what());
    }
}

}  // namespace kinedex
