#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace relsafe::cli {

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

ProgressBar::ProgressBar(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled) {}

void ProgressBar::update(int done, int total) {
  if (!enabled_ || total <= 1) return;
  constexpr int width = 30;
  const int filled = total > 0 ? done * width / total : width;
  std::fprintf(stderr, "\r%-24s [", label_.c_str());
  for (int i = 0; i < width; ++i) std::fputc(i < filled ? '#' : '.', stderr);
  std::fprintf(stderr, "] %d/%d", done, total);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

}  // namespace relsafe::cli
