/// Singular and ill-conditioned systems through the command: a model that is wrong is
/// an InputError (exit 2) naming the key, a solve that is singular is a NumericalError (exit 3)
/// saying where and why, and no command ever prints inf or NaN, in its text or its JSON.

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/sample_models.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;

using testing::CommandResult;

fs::path work_dir() {
  // Unique per process: test runs of several builds may share the temporary directory.
  const fs::path dir =
      fs::temp_directory_path() / ("torsim_singular_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

CommandResult run(const std::string& args) {
  return testing::run_torsim(args);
}

std::string write_scenario(const std::string& name, const std::string& text) {
  const fs::path path = work_dir() / name;
  std::ofstream(path) << text;
  return path.string();
}

/// "inf", "nan" (any case, signed) or a JSON NaN spelling as a token in `text`.
bool has_non_finite(const std::string& text) {
  static const std::regex token(R"((^|[^A-Za-z_])[-+]?(inf|infinity|nan)([^A-Za-z_]|$))",
                                std::regex::icase);
  return std::regex_search(text, token);
}

/// Runs `args`; expects `exit_code`, `message` in stderr, nothing on stdout when it fails and
/// no inf/NaN anywhere.
void expect_outcome(const std::string& args, int exit_code, const std::string& message) {
  const CommandResult r = run(args);
  EXPECT_EQ(r.exit_code, exit_code) << args << "\n" << r.err << r.out;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\nstderr: " << r.err;
  if (exit_code != 0) {
    EXPECT_TRUE(r.out.empty()) << args << "\nstdout: " << r.out;
  }
  EXPECT_FALSE(has_non_finite(r.out)) << args << "\nstdout: " << r.out;
  EXPECT_FALSE(has_non_finite(r.err)) << args << "\nstderr: " << r.err;
}

TEST(NonFiniteToken, RecognisesWhatPrintfAndFmtWrite) {
  // The detector itself: the spellings of printf/fmt/iostream ("inf", "-nan", "INF") are found,
  // words that merely contain the letters are not.
  for (const char* s : {"x inf", "-inf", "ω² = -nan rad", "INF", "1 NaN 2", "[inf]"})
    EXPECT_TRUE(has_non_finite(s)) << s;
  for (const char* s : {"information", "infinite loop", "finance", "nano", "1e+300"})
    EXPECT_FALSE(has_non_finite(s)) << s;
}

// Three discs where the last has no inertia and nothing elastic beyond it: its motion is
// undefined (a zero row in M and a free end), so the model is wrong.
TEST(Singular, UnsupportedFreeEndWithZeroInertiaIsBadInput) {
  const std::string file = write_scenario("free_end.json", R"({
    "torsim": 1, "name": "free end",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 0}],
    "shafts": [{"id": "s1", "from": "a", "to": "b", "stiffness": 1e5},
               {"id": "s2", "from": "b", "to": "c", "stiffness": 0, "damping": 10}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 10}],
    "operating": {"speed_min_rpm": 300, "speed_max_rpm": 600, "rated_speed_rpm": 500}})");
  const std::string expected =
      file +
      ": /discs/2/inertia: expected an inertia > 0, or an elastic connection (stiffness > 0) to a "
      "disc with inertia or to ground, found \"c\" with zero inertia and nothing elastic holding "
      "it";
  for (const char* command : {"check", "modes", "forced", "campbell", "simulate"})
    expect_outcome(fmt::format("{} {}", command, file), 2, expected);
  expect_outcome("modes --json " + file, 2, expected);
}

// A zero-stiffness (and undamped) shaft between b and c splits the line into two: no physical
// coupling, a second rigid-body mode that nothing defines.
TEST(Singular, ZeroStiffnessShaftSplittingTheLineIsBadInput) {
  const std::string file = write_scenario("split.json", R"({
    "torsim": 1, "name": "split",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 1}, {"id": "c", "inertia": 1}],
    "shafts": [{"id": "s1", "from": "a", "to": "b", "stiffness": 1e5},
               {"id": "s2", "from": "b", "to": "c", "stiffness": 0}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 10}],
    "operating": {"speed_min_rpm": 300, "speed_max_rpm": 600, "rated_speed_rpm": 500}})");
  const std::string expected =
      file +
      ": /shafts/1/stiffness: expected a stiffness > 0, or a damping > 0 for a viscous "
      "coupling, found 0";
  for (const char* command : {"check", "modes", "forced", "campbell"})
    expect_outcome(fmt::format("{} {}", command, file), 2, expected);
}

// One disc J = 1 kg·m² on a grounded spring k: ω_n = √(k/J). With k the double nearest to
// (600 rpm · π/30)² the order-1 line of a 500:100:700 rpm scan hits ω_n on its 600 rpm point
// exactly; without damping Z(ω) = k − ω²J is zero there (to rounding), and the response is
// unbounded, not a number to print.
std::string resonant_disc(double k) {
  return fmt::format(R"({{
    "torsim": 1, "name": "resonant",
    "discs": [{{"id": "a", "inertia": 1}}],
    "shafts": [{{"id": "g", "from": "a", "to": "ground", "stiffness": {:.17g}}}],
    "excitations": [{{"disc": "a", "order": 1, "amplitude": 10}}],
    "operating": {{"speed_min_rpm": 500, "speed_max_rpm": 700, "rated_speed_rpm": 550}},
    "analyses": {{"speed_step_rpm": 100, "time_domain": false}}}})",
                     k);
}

TEST(Singular, UndampedResonanceExactlyOnAScanPointIsANumericalError) {
  const double omega = 600.0 * M_PI / 30.0;  // the 600 rpm scan point, order 1 [rad/s]
  const std::string expected =
      "forced: the dynamic stiffness is singular at 600 rpm, order 1 (10 Hz): an undamped natural "
      "frequency";
  // Exactly on it, and one ulp either side (rounding of the stiffness the user typed): all
  // are singular to working precision (|k − ω²J| <= n·ε·max|Z_ij| with n = 1).
  const double k = omega * omega;
  for (const double stiffness : {k, std::nextafter(k, 0.0), std::nextafter(k, 2 * k)}) {
    const std::string file = write_scenario("resonant.json", resonant_disc(stiffness));
    expect_outcome("forced " + file, 3, expected);
    expect_outcome("forced --json " + file, 3, expected);
    // The main job: exit 3, and results.json keeps what was finished, marked incomplete, with
    // no non-finite number in it.
    const fs::path out = work_dir() / "resonant_run";
    fs::remove_all(out);
    expect_outcome(fmt::format("run {} --out {} --no-plots", file, out.string()), 3, expected);
    const std::string results = testing::read_file((out / "results.json").string());
    const auto j = nlohmann::json::parse(results);
    EXPECT_FALSE(j["complete"].get<bool>());
    EXPECT_TRUE(j.contains("modes"));
    EXPECT_FALSE(has_non_finite(results));
  }
  // The modes and the Campbell diagram are regular there: ω_n = 20π rad/s = 10 Hz (closed form).
  const std::string file = write_scenario("resonant.json", resonant_disc(k));
  const CommandResult modes = run("modes --json " + file);
  ASSERT_EQ(modes.exit_code, 0) << modes.err;
  EXPECT_NEAR(nlohmann::json::parse(modes.out)["modes"][0]["frequency_hz"].get<double>(), 10.0,
              1e-12);
  // 1 % off the resonance the undamped response is finite and given: the static deflection
  // T/k amplified by 1/(1 − (ω/ω_n)²) (closed form of the undamped one-disc oscillator).
  const std::string off = write_scenario("off.json", resonant_disc(k * 1.0201));  // ω_n·1.01
  const CommandResult forced = run("forced --json --speeds 600:600:1 " + off);
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  const auto jf = nlohmann::json::parse(forced.out);
  const double amplitude = jf["discs"]["a"]["amplitude_rad"][0].get<double>();
  EXPECT_NEAR(amplitude, 10.0 / (k * 1.0201) / (1 - 1 / 1.0201), 1e-9 * amplitude);
}

TEST(Singular, UndampedResonanceAtTheSimulatedSpeedIsANumericalError) {
  // `simulate` starts from the frequency-domain steady state: at 600 rpm, order 1, on the
  // undamped 10 Hz disc (k = (20π)² N·m/rad, J = 1 kg·m²: ω_n = 20π rad/s, closed form) that
  // state does not exist. Before, the pivot 1 ulp from zero gave a vibratory torque of 3.9e18
  // N·m and exit 0.
  const double k = std::pow(600.0 * M_PI / 30.0, 2);
  for (const double stiffness : {k, std::nextafter(k, 0.0), std::nextafter(k, 2 * k)}) {
    const std::string file = write_scenario("resonant_td.json", resonant_disc(stiffness));
    expect_outcome("simulate " + file + " --speed-rpm 600", 3,
                   "time domain: the steady state at 600 rpm is singular at order 1");
  }
  // From rest too: the steady amplitudes scale the absolute tolerances, and the resonance
  // never settles, so the command refuses rather than integrate with tolerances of 1e18.
  const std::string file = write_scenario("resonant_td.json", resonant_disc(k));
  expect_outcome("simulate " + file + " --speed-rpm 600 --from-rest --duration 0.2", 3,
                 "add damping or choose another speed");
}

// A free line (no ground) without any damping has K u = 0 for the rigid-body mode u: at a speed
// near zero Z(ω) = K − ω²M is singular to working precision.
TEST(Singular, RigidBodyModeWithoutDampingAtZeroSpeedIsANumericalError) {
  const std::string file = write_scenario("free.json", R"({
    "torsim": 1, "name": "free undamped",
    "discs": [{"id": "a", "inertia": 1}, {"id": "b", "inertia": 2}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 1e5}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 10}],
    "operating": {"speed_min_rpm": 300, "speed_max_rpm": 600, "rated_speed_rpm": 500}})");
  for (const char* rpm : {"1e-10", "1e-300"}) {
    expect_outcome(
        fmt::format("forced {} --speeds {}:{}:1", file, rpm, rpm), 3,
        fmt::format("forced: the dynamic stiffness is singular at {} rpm, order 1", rpm));
    expect_outcome(fmt::format("forced {} --speeds {}:{}:1", file, rpm, rpm), 3,
                   "(or, near 0 Hz, the rigid-body mode of a free line) lies exactly on this scan "
                   "point; add damping or shift the speed grid");
  }
  // The modes are regular: a rigid-body mode at 0 and ω² = k(J_a + J_b)/(J_a·J_b) = 1.5e5 s⁻²
  // (closed form of the free two-disc system).
  const CommandResult modes = run("modes --json " + file);
  ASSERT_EQ(modes.exit_code, 0) << modes.err;
  const auto j = nlohmann::json::parse(modes.out);
  EXPECT_TRUE(j["modes"][0]["rigid_body"].get<bool>());
  EXPECT_NEAR(j["modes"][1]["omega_rad_s"].get<double>(), std::sqrt(1.5e5), 1e-9);
  // At a low but resolvable speed (1 rpm, ω² = 0.011 s⁻²) the free line's response is large but
  // finite and computed: no error.
  const CommandResult low = run("forced --json --speeds 1:1:1 " + file);
  EXPECT_EQ(low.exit_code, 0) << low.err;
  EXPECT_FALSE(has_non_finite(low.out));
}

// Numbers that are finite in the file but not as physics: a subnormal inertia is refused at the
// boundary; an inertia of 1e-300 against a stiffness of 1e300 overflows ω² = k/J = 1e600 (and
// T = 1e300 N·m the response), which every analysis must refuse rather than print.
TEST(Singular, SubnormalNumbersAreBadInput) {
  const std::string file = write_scenario("subnormal.json", R"({
    "torsim": 1, "name": "subnormal",
    "discs": [{"id": "a", "inertia": 5e-324}, {"id": "b", "inertia": 1}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 1e5}]})");
  expect_outcome("modes " + file, 2,
                 file +
                     ": /discs/0/inertia: expected a number >= 0 of magnitude 0 or >= "
                     "2.2e-308 (not subnormal), found 5e-324");
}

TEST(Singular, OverflowingModelNeverPrintsInfOrNan) {
  const std::string file = write_scenario("overflow.json", R"({
    "torsim": 1, "name": "overflow",
    "discs": [{"id": "a", "inertia": 1e-300}, {"id": "b", "inertia": 1}],
    "shafts": [{"id": "s", "from": "a", "to": "b", "stiffness": 1e300}],
    "excitations": [{"disc": "a", "order": 1, "amplitude": 1e300}],
    "operating": {"speed_min_rpm": 300, "speed_max_rpm": 600, "rated_speed_rpm": 500}})");
  for (const char* command :
       {"modes", "modes --method holzer", "forced", "campbell", "simulate", "excitation"}) {
    for (const char* json : {"", " --json"}) {
      const std::string args = fmt::format("{} {}{}", command, file, json);
      const CommandResult r = run(args);
      EXPECT_TRUE(r.exit_code == 2 || r.exit_code == 3) << args << ": " << r.exit_code << r.out;
      EXPECT_TRUE(r.out.empty()) << args << "\n" << r.out;
      EXPECT_FALSE(has_non_finite(r.err)) << args << "\n" << r.err;
    }
  }
}

}  // namespace
}  // namespace torsim
