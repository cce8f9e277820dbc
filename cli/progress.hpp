#pragma once
// A one-line progress bar on stderr, shown only when stderr is a terminal.
#include <string>

namespace relsafe::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  void update(int done, int total);
  void finish();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
};

bool stderr_is_terminal();

}  // namespace relsafe::cli
