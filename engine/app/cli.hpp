#pragma once
/// \file
/// The torsim command line (docs/cli.md).

namespace torsim::engine {

inline constexpr int kExitOk = 0;
inline constexpr int kExitLimitExceeded = 1;  ///< with --strict (the assessment)
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNumerical = 3;

/// Parses the command line and runs the command; returns the exit code. Input and
/// numerical errors are thrown (InputError, NumericalError) for main() to report.
int run_cli(int argc, char** argv);

}  // namespace torsim::engine
