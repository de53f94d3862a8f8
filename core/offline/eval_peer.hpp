// A method `kinedex eval` sets beside the motion templates in its table: learned per class
// and fold from the training clips (the class's as examples, the others as negatives), it
// says which held-out clips it finds. Today's peer is GRT's DTW classifier (grt_dtw_peer);
// another is one more implementation of this interface.
#pragma once
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kinedex/core/offline/eval_clips.hpp"
#include "kinedex/core/offline/jobs.hpp"

namespace kinedex {

class EvalPeer {
public:
    virtual ~EvalPeer() = default;
    // The column's heading ("DTW").
    virtual std::string name() const = 0;
    // Once, before any `found`: whatever the peer keeps of each clip (from its poses).
    virtual void prepare(std::span<const EvalClip> clips, const RunJobs& run_jobs) = 0;
    // Which of `test` (indices into the prepared clips) the peer finds as `cls`, learned
    // from `train`. Called from several threads at once.
    virtual std::vector<bool> found(const std::string& cls, std::span<const std::size_t> train,
                                    std::span<const std::size_t> test) const = 0;
};

// The Gesture Recognition Toolkit's DTW classifier (dtw_classifier.hpp) on joint positions
// prepared as its users prepare them (dtw_poses.hpp): trained on every class of the
// training clips, each held-out clip given the class of its closest template or none; a
// clip is found as `cls` when it is given `cls`. The peer of eval's table.
std::unique_ptr<EvalPeer> grt_dtw_peer();

}  // namespace kinedex
