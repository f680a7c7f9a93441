// A progress line for long work (loading, building, many frames). It draws only when stderr is a
// terminal, so logs and pipes stay clean. Debian has no small progress-bar library; this is the
// known hand-written piece.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <string>

namespace octrace::cli {

class Progress {
 public:
  explicit Progress(std::string label, std::size_t total = 0)
      : label_(std::move(label)), total_(total), active_(::isatty(STDERR_FILENO) != 0) {
    draw(0);
  }
  ~Progress() { done(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(std::size_t current) { draw(current); }
  void done() {
    if (active_) std::fprintf(stderr, "\r\033[K");
    active_ = false;
  }

 private:
  void draw(std::size_t current) {
    if (!active_) return;
    if (total_ == 0) {
      std::fprintf(stderr, "\r\033[K%s ...", label_.c_str());
    } else {
      const int width = 30;
      const int filled = static_cast<int>(width * current / total_);
      std::fprintf(stderr, "\r\033[K%s [%.*s%*s] %zu/%zu", label_.c_str(), filled,
                   "##############################", width - filled, "", current, total_);
    }
    std::fflush(stderr);
  }
  std::string label_;
  std::size_t total_;
  bool active_;
};

}  // namespace octrace::cli
