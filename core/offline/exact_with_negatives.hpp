// With negatives, several performers: the examples agreeing exactly (docs/design.md, "With
// negatives: the examples agreeing exactly"). The rule from examples alone
// (examples_alone_choice.hpp) with the negatives as a further test: a set whose template
// every left-out example matches exactly, that tells the examples from themselves at rest,
// and whose cut leaves every negative beyond it, replaces the set chosen on F1.
#pragma once
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/offline/examples_alone_choice.hpp"

namespace kinedex {

struct ExactWithNegativesChoice {
    std::size_t chosen = 0;  // index into the candidates
    float threshold = 0;
    std::string why;  // what was chosen and why, in a few words
};

// Of the candidates that agree exactly (agrees_exactly) and whose exact_threshold leaves
// every one of their negatives (`negatives[i]`: candidate i's negatives, and mirror images
// when they are negatives, against its template from every example) beyond it, the one whose
// template specifies the most entries (the earlier on a tie); none when no candidate does.
std::optional<ExactWithNegativesChoice> choose_exact_with_negatives(std::span<const ExamplesAloneCandidate> candidates,
                                                                    std::span<const std::vector<float>> negatives,
                                                                    bool mirror_negatives);

}  // namespace kinedex
