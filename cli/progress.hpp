// A progress line on stderr for long work: shown only on a terminal, and only once the
// work has run longer than a second (KINEDEX_PROGRESS_DELAY, in seconds, changes that),
// redrawn at most ten times a second, and wiped when done.
#pragma once
#include <chrono>
#include <cstddef>
#include <string>

namespace kinedex::cli {

class Progress {
public:
    // `what` names the items ("files", "folds", "clips").
    Progress(std::string what, std::size_t total);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    void update(std::size_t done);

private:
    std::string what_;
    std::size_t total_;
    bool tty_, shown_ = false;
    std::chrono::steady_clock::time_point start_, drawn_{};
    std::chrono::duration<double> delay_;
};

}  // namespace kinedex::cli
