/// \file
/// The torsim command (docs/cli.md). Exceptions are caught here and nowhere else outside
/// the CVODE boundary (STYLE.md 9): InputError -> exit 2, NumericalError -> exit 3.

#include <cstdio>
#include <exception>

#include "engine/app/cli.hpp"
#include "engine/jobs/interrupt.hpp"
#include "models/core/errors.hpp"

int main(int argc, char** argv) {
  try {
    return torsim::engine::run_cli(argc, argv);
  } catch (const torsim::engine::Interrupted& e) {
    std::fprintf(stderr, "torsim: %s\n", e.what());
    return torsim::engine::kExitInterrupted;
  } catch (const torsim::InputError& e) {
    std::fprintf(stderr, "torsim: error: %s\n", e.what());
    return torsim::engine::kExitBadInput;
  } catch (const torsim::NumericalError& e) {
    std::fprintf(stderr, "torsim: numerical failure: %s\n", e.what());
    return torsim::engine::kExitNumerical;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torsim: internal error: %s\n", e.what());
    return torsim::engine::kExitNumerical;
  }
}
