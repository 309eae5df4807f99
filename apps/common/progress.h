// A one-line progress bar on stderr: "encoding [#######.....] 120/600 frames  3.1/s  ETA 2m35s".
// Redrawn at most 5 times a second; on a non-terminal stderr (a log file) it prints a line every 10%.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace h2rat_progress {

class Bar {
 public:
  Bar(std::string label, std::size_t total, std::string unit)
      : label_(std::move(label)), unit_(std::move(unit)), total_(total), tty_(::isatty(2) != 0),
        start_(std::chrono::steady_clock::now()), last_(start_) {}

  void update(std::size_t done) {
    done_ = done;
    const auto now = std::chrono::steady_clock::now();
    const bool tick = tty_ ? now - last_ > std::chrono::milliseconds(200)
                           : total_ > 0 && done * 10 / total_ != printed_decile_;
    if (tick || done == total_) draw(now);
  }
  void finish() {
    if (drawn_ && tty_) std::fputc('\n', stderr);
    drawn_ = false;
  }
  std::size_t count() const { return done_; }

 private:
  void draw(std::chrono::steady_clock::time_point now) {
    last_ = now;
    printed_decile_ = total_ ? done_ * 10 / total_ : 0;
    const double s = std::chrono::duration<double>(now - start_).count();
    const double rate = s > 0 ? static_cast<double>(done_) / s : 0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0;
    constexpr int kWidth = 30;
    const int fill = total_ ? static_cast<int>(kWidth * done_ / total_) : kWidth;
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "%s%s [%s] %zu/%zu %s  %.2f/s  ETA %dm%02ds%s", tty_ ? "\r" : "", label_.c_str(),
                 bar.c_str(), done_, total_, unit_.c_str(), rate, static_cast<int>(eta) / 60,
                 static_cast<int>(eta) % 60, tty_ ? "   " : "\n");
    std::fflush(stderr);
    drawn_ = true;
  }

  std::string label_, unit_;
  std::size_t total_ = 0, done_ = 0, printed_decile_ = 0;
  bool tty_ = false, drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace h2rat_progress
