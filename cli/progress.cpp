#include "cli/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace kinedex::cli {

namespace {
double delay_seconds() {
    const char* v = std::getenv("KINEDEX_PROGRESS_DELAY");
    return v && *v ? std::atof(v) : 1.0;
}
}  // namespace

Progress::Progress(std::string what, std::size_t total)
    : what_(std::move(what)),
      total_(total),
      tty_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      delay_(delay_seconds()) {}

void Progress::update(std::size_t done) {
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < delay_ || (shown_ && now - drawn_ < std::chrono::milliseconds(100))) return;
    const int width = 40;
    const int filled = total_ ? static_cast<int>(width * done / total_) : width;
    std::fprintf(stderr, "\r[%s%s] %zu/%zu %s", std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), done, total_, what_.c_str());
    std::fflush(stderr);
    shown_ = true;
    drawn_ = now;
}

Progress::~Progress() {
    if (shown_) std::fprintf(stderr, "\r%*s\r", 72, "");
}

}  // namespace kinedex::cli
