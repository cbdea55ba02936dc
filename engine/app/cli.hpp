#pragma once
/// \file
/// The torsim command line (docs/cli.md).

#include "engine/app/commands/command.hpp"  // the exit codes kExitOk ... kExitNumerical

namespace torsim::engine {

/// Parses the command line and runs the command; returns the exit code. Input and
/// numerical errors are thrown (InputError, NumericalError) for main() to report.
int run_cli(int argc, char** argv);

}  // namespace torsim::engine
