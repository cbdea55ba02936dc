/// \file
/// A program on the installed torsim package (examples/cpp-consumer/CMakeLists.txt): loads the
/// scenario named on the command line, prints its natural frequencies (as `torsim modes`) and
/// the largest vibratory torque of the forced scan over the operating range (as
/// `torsim forced`), with the shaft and speed where it occurs.

#include <cstdio>
#include <exception>
#include <string>

#include <torsim/torsim.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cpp_consumer SCENARIO.json\n");
    return 2;
  }
  try {
    const torsim::LoadedScenario s = torsim::load(argv[1]);
    for (const std::string& w : s.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    std::printf("torsim %s: %s\n", torsim::kVersion, s.model.name.c_str());

    const torsim::engine::ModesResult modes = torsim::modes(s);
    for (std::size_t i = 0; i < modes.modes.size(); ++i) {
      // %.17g: every digit of the double, so that the test compares it exactly.
      std::printf("mode %zu: %.17g Hz\n", i + 1,
                  torsim::units::rad_per_s_to_hz(modes.modes[i].omega));
    }

    const torsim::engine::ForcedResult forced = torsim::forced(s);
    double peak = -1;
    std::size_t shaft = 0, speed = 0;
    for (std::size_t j = 0; j < forced.shafts.size(); ++j) {
      const Eigen::VectorXd& t = forced.shafts[j].vibratory_torque;  // per speed [N·m]
      for (Eigen::Index k = 0; k < t.size(); ++k) {
        if (t[k] > peak) {
          peak = t[k];
          shaft = j;
          speed = static_cast<std::size_t>(k);
        }
      }
    }
    std::printf("peak vibratory torque: %.17g N·m in shaft %s at %.17g rpm\n", peak,
                s.model.shafts[shaft].id.c_str(),
                torsim::units::rad_per_s_to_rpm(forced.speeds[speed]));
    return 0;
  } catch (const torsim::InputError& e) {
    std::fprintf(stderr, "input error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  }
}
