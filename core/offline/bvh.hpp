// BVH (Biovision hierarchy) motions: any channel order per joint, translation channels on
// any joint, End Sites, any indentation and line ends, `Frames:` checked against the data.
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "kinedex/core/offline/jobs.hpp"
#include "kinedex/core/runtime/skeleton.hpp"

namespace kinedex {

// With run_jobs, the frame lines of a large file are read in two pieces at once; the
// result, and the error for a bad file, are those of the one-piece read.
Motion read_bvh(const std::string& path, const RunJobs& run_jobs = {});
Motion parse_bvh(const std::string& path, std::string_view text, const RunJobs& run_jobs = {});
// The two-piece read alone, whatever the size: nothing for a text that is not all plain
// frame lines with LF line ends (parse_bvh then reads it in one pass and names any error).
std::optional<Motion> parse_bvh_in_two_pieces(const std::string& path, std::string_view text, const RunJobs& run_jobs);

// Writes a motion as BVH (nodes must be BVH-style: origin offsets, not ASF bone ends).
std::string format_bvh(const Motion& motion);

}  // namespace kinedex
