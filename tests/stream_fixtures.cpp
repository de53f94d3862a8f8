#include "tests/stream_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "kinedex/core/offline/index.hpp"
#include "kinedex/core/offline/pattern_json.hpp"
#include "kinedex/core/offline/pattern_search.hpp"
#include "kinedex/core/offline/poses.hpp"
#include "kinedex/core/offline/rig_map.hpp"
#include "kinedex/core/offline/segment_pattern_search.hpp"
#include "kinedex/drivers/file_replay.hpp"
#include "kinedex/sim/humanoid.hpp"
#include "kinedex/stream/pipeline.hpp"
#include "tests/test_support.hpp"

namespace kinedex::test {

std::vector<PatternCode> offline_codes(const Motion& m, PatternFeatures set) {
    RigMap rig = map_rig(m.skeleton, m.path);
    return pattern_codes(set, compute_poses(m, rig), rest_body_units(m.skeleton, rig));
}

LearnOptions in_set(PatternFeatures set) {
    LearnOptions o;
    o.features = set;
    return o;
}

void sort_fires(std::vector<Fire>& f) {
    std::sort(f.begin(), f.end(),
              [](const Fire& a, const Fire& b) { return std::tie(a.second, a.first) < std::tie(b.second, b.first); });
}

std::vector<Fire> offline_fires(const std::vector<Pattern>& ps, const Motion& m, TemplateGating gating) {
    RigMap rig = map_rig(m.skeleton, m.path);
    const Poses poses = compute_poses(m, rig);
    const BodyUnits units = rest_body_units(m.skeleton, rig);
    // Segment patterns are searched in an index of the motion, as `search` does.
    const bool any_segments = std::any_of(ps.begin(), ps.end(), [](const Pattern& p) { return p.segment_pattern(); });
    const Index index =
        any_segments ? build_index({{{m.path, m.frames, m.fps}, compute_features(poses, units), {}, {}}}) : Index{};
    std::vector<Fire> out;
    for (std::size_t p = 0; p < ps.size(); ++p) {
        if (ps[p].segment_pattern()) {
            for (const Hit& h : search_segment_pattern(index, segs(ps[p])))
                out.emplace_back(static_cast<int>(p), h.fire);
            continue;
        }
        for (const auto& h :
             search_pattern(tmpl(ps[p]), pattern_codes(tmpl(ps[p]).features, poses, units), m.fps, gating))
            out.emplace_back(static_cast<int>(p), h.fire);
    }
    sort_fires(out);
    return out;
}

std::vector<Fire> replay_fires(const std::vector<Pattern>& ps, Motion m, TemplateGating gating) {
    CaptureSink sink;
    stream::PipelineOptions options;
    options.gating = gating;
    stream::Pipeline pipeline(ps, {&sink}, options);
    drivers::FileReplaySource source(std::move(m), 0);
    stream::Summary s = pipeline.run(source);
    EXPECT_EQ(s.dropped, 0);
    sort_fires(sink.fired);
    return sink.fired;
}

Pattern learn_sim_action(const std::string& name, const std::vector<sim::Session>& sessions, sim::Action action,
                         PatternFeatures set) {
    std::vector<std::vector<PatternCode>> ex, neg;
    for (const sim::Session& s : sessions) {
        const auto codes = offline_codes(s.motion, set);
        for (const sim::Label& l : s.labels)
            (l.action == action ? ex : neg).push_back(decimate(std::span(codes).subspan(l.start, l.end - l.start), 4));
    }
    return learn_pattern(name, ex, neg, in_set(set));
}

void expect_same_through_file(const Pattern& p, PatternFeatures set) {
    ASSERT_TRUE(p.motion_template());
    const Pattern back = pattern_from_json(p.name + ".json", pattern_to_json(p));
    ASSERT_TRUE(back.motion_template());
    EXPECT_EQ(back.motion_template()->features, set);
    EXPECT_EQ(back.motion_template()->quantized, p.motion_template()->quantized);
}

std::vector<sim::Label>::const_iterator label_of_fire(const sim::Session& s, std::int64_t frame) {
    return std::find_if(s.labels.begin(), s.labels.end(),
                        [&](const sim::Label& l) { return frame >= l.start && frame < l.end + 30; });
}

// Patterns learned from sim performers 1-3, with their other actions as negatives: five
// actions in the 31-feature set, then the same five in the 39-feature set ("squat39").
const std::vector<Pattern>& sim_patterns() {
    static std::vector<Pattern> patterns = [] {
        const sim::Action actions[] = {sim::Action::squat, sim::Action::wave, sim::Action::kick_left, sim::Action::clap,
                                       sim::Action::jump};
        std::vector<Pattern> out;
        for (PatternFeatures set : {PatternFeatures::relational31, PatternFeatures::templates39}) {
            std::vector<std::vector<std::vector<PatternCode>>> ex(std::size(actions)), neg(std::size(actions));
            for (std::uint64_t seed = 1; seed <= 3; ++seed) {
                sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 30, seed));
                auto codes = offline_codes(s.motion, set);
                for (const auto& l : s.labels) {
                    auto cols = decimate(std::span(codes).subspan(l.start, l.end - l.start), 4);
                    for (std::size_t a = 0; a < std::size(actions); ++a)
                        (l.action == actions[a] ? ex[a] : neg[a]).push_back(cols);
                }
            }
            for (std::size_t a = 0; a < std::size(actions); ++a)
                out.push_back(learn_pattern(
                    std::string(sim::action_name(actions[a])) + (set == PatternFeatures::templates39 ? "39" : ""),
                    ex[a], neg[a], in_set(set)));
        }
        return out;
    }();
    return patterns;
}

// Segment patterns from the labelled actions of sim performer 1: each clip's segments over
// the legs' or the hands' features (as `learn --kind segments --only ...` makes them).
const std::vector<Pattern>& sim_segment_patterns() {
    static std::vector<Pattern> patterns = [] {
        const std::pair<FeatureSet, const char*> choices[] = {
            {FeatureSet::lower, "rfoot_raised,lfoot_raised,rknee_bent,lknee_bent"},
            {FeatureSet::upper, "rhand_raised,lhand_raised,hands_touching,rhand_front,lhand_front"}};
        sim::Session s = sim::make_session(sim::spec_for_duration(sim::all_actions(), 30, 1));
        RigMap rig = map_rig(s.motion.skeleton, "sim");
        const auto codes = compute_features(compute_poses(s.motion, rig), rest_body_units(s.motion.skeleton, rig));
        std::vector<Pattern> out;
        for (const auto& l : s.labels)
            for (const auto& [set, names] : choices) {
                FeatureCode mask = 0;
                for (std::string_view rest = names; !rest.empty();) {
                    const std::string_view name = rest.substr(0, rest.find(','));
                    mask |= static_cast<FeatureCode>(1u << find_feature(name)->bit);
                    rest = name.size() < rest.size() ? rest.substr(name.size() + 1) : std::string_view{};
                }
                Pattern p;

                p.name = std::string(sim::action_name(l.action)) + "_" + std::string(kSetNames[static_cast<int>(set)]);
                p.body = segment_pattern_from_example(std::span(codes).subspan(l.start, l.end - l.start), s.motion.fps,
                                                      set, mask, QueryMode::adaptive, 2.0);
                segs(p).refractory_s = 0.5;
                out.push_back(p);
            }
        return out;
    }();
    return patterns;
}

// Motion templates and segment patterns together.
std::vector<Pattern> all_sim_patterns() {
    std::vector<Pattern> ps = sim_patterns();
    ps.insert(ps.end(), sim_segment_patterns().begin(), sim_segment_patterns().end());
    return ps;
}

}  // namespace kinedex::test
