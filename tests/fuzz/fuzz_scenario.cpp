/// libFuzzer target: any byte string as a scenario file. The loader and the model
/// builder must either accept it or reject it with an InputError (exit code 2 in the command);
/// any other exception, a crash, a hang, a leak or undefined behaviour is a finding. Built and
/// run by cmake/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "models/core/errors.hpp"
#include "models/input/scenario_loader.hpp"
#include "models/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const torsim::models::Scenario scenario = torsim::models::parse_scenario(text, "fuzz.json");
    const torsim::models::Model model = torsim::models::build_model(scenario);
    (void)model;
  } catch (const torsim::InputError&) {
    // The expected rejection.
  } catch (const torsim::NumericalError&) {
    // A valid file whose model a numerical step refuses (reported with exit 3): allowed.
  }
  return 0;  // anything else propagates and libFuzzer reports it
}
