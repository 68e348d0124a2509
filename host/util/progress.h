// progress.h: a one-line progress report on stderr, redrawn in place. Silent when stderr is not
// a terminal or when the user asked for --quiet.
#pragma once

#include <chrono>
#include <string>

namespace mltedit {

class Progress {
  public:
    Progress(std::string label, bool quiet);
    void update(double fraction, const std::string& detail);
    void done(); // ends the line
    double elapsed() const;

  private:
    std::string label_;
    bool enabled_;
    bool drawn_ = false;
    std::chrono::steady_clock::time_point start_;
};

} // namespace mltedit
