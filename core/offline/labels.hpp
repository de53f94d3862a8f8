// Labels files: which clips of which files show which action. Three layouts, told apart
// by their header row (tab-separated):
// - `kinedex record --marks`: file, start, end, label;
// - `kinedex sim`: action, start, end, ... (the clips of the motion beside the labels file,
//   NAME.labels.tsv labelling NAME.bvh or NAME.amc);
// - HDM05's labels.tsv: path, ..., class, ... (whole files).
// Any layout may have an actor (or performer) column: who performed the clip.
// Files are relative to the labels file's folder.
#pragma once
#include <string>
#include <vector>

namespace kinedex {

struct LabelledClip {
    std::string clip;  // FILE or FILE@START:END, as the commands take clips
    std::string label;
    std::string performer;  // an "actor" or "performer" column's (HDM05's actor); else empty
};

// Throws InputError naming the file and line of anything it cannot read.
std::vector<LabelledClip> read_labels(const std::string& path);

}  // namespace kinedex
