/// The progress line of the long commands (engine/app/commands/progress.hpp, docs/cli.md
/// "Progress"): nothing before kProgressAfter or without a terminal, redrawn at most every
/// kProgressEvery, a shorter line blanks the rest of a longer one, one newline at the end; and the
/// callbacks the commands draw it from are called as documented (simulate, run, sweep).

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/analysis/time/simulate.hpp"
#include "engine/app/commands/progress.hpp"
#include "tests/support/sample_models.hpp"

namespace torsim {
namespace {

using engine::ProgressLine;
using namespace std::chrono_literals;

/// What was written to a memory stream.
struct Captured {
  char* data = nullptr;
  std::size_t size = 0;
  std::FILE* file = open_memstream(&data, &size);
  ~Captured() {
    std::fclose(file);
    std::free(data);
  }
  std::string text() {
    std::fflush(file);
    return std::string(data, size);
  }
};

TEST(ProgressLine, ShownOnATerminalAfterTwoSecondsAndThrottled) {
  Captured out;
  ProgressLine::Clock::time_point now{};
  {
    ProgressLine line(out.file, true, [&] { return now; });
    now += 1999ms;
    line.update([] { return std::string("early"); });  // before kProgressAfter: nothing
    EXPECT_EQ(out.text(), "");
    now += 1ms;
    line.update([] { return std::string("stage one"); });
    EXPECT_EQ(out.text(), "\rstage one");
    now += 249ms;
    line.update([] { return std::string("too soon"); });  // within kProgressEvery
    EXPECT_EQ(out.text(), "\rstage one");
    now += 1ms;
    line.update([] { return std::string("two"); });  // shorter: blanks the 6 letters left over
    EXPECT_EQ(out.text(), "\rstage one\rtwo      ");
    line.finish();
    line.finish();  // once
    now += 1s;
    line.update([] { return std::string("after the end"); });
  }
  EXPECT_EQ(out.text(), "\rstage one\rtwo      \n");
}

TEST(ProgressLine, NothingWithoutATerminal) {
  Captured out;
  ProgressLine::Clock::time_point now{};
  {
    ProgressLine line(out.file, false, [&] { return now; });
    now += 10s;
    bool formatted = false;
    line.update([&] {
      formatted = true;
      return std::string("x");
    });
    EXPECT_FALSE(formatted) << "the text is not even formatted";
  }
  EXPECT_EQ(out.text(), "");
}

TEST(ProgressLine, Durations) {
  EXPECT_EQ(engine::progress_duration(12.4), "12 s");
  EXPECT_EQ(engine::progress_duration(200), "3 min 20 s");
  EXPECT_EQ(engine::progress_duration(3725), "1 h 02 min");
  EXPECT_EQ(engine::progress_duration(-1), "0 s");
}

TEST(ProgressCallbacks, SimulateReportsTimeUpToTheDuration) {
  // Two discs on a spring (tests/support two_disc) driven by a harmonic torque: with a duration
  // the callback gets ascending times that end at the duration; without one, the end of each
  // working cycle sampled (the cycle count of the result).
  const models::Model m = testing::model_from_json(R"({"torsim": 1, "name": "p",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 2}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 1e5, "damping": 5}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 100}]})");
  engine::SimulateOptions o;
  o.speed = 100;
  o.duration = 3.0;
  std::vector<double> times;
  o.progress = [&](double t) { times.push_back(t); };
  (void)engine::run_simulate(m, o);
  ASSERT_GE(times.size(), 2u);
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_GT(times[i], times[i - 1]);
  EXPECT_DOUBLE_EQ(times.back(), 3.0);
  times.clear();
  o.duration = 0;
  const engine::SimulateResult r = engine::run_simulate(m, o);
  ASSERT_EQ(times.size(), static_cast<std::size_t>(r.cycles));
  EXPECT_DOUBLE_EQ(times.back(), r.duration);
}

}  // namespace
}  // namespace torsim
