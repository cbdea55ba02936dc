#pragma once
/// \file
/// What the torsim binary was built from, for `torsim --version`: generated at every build by
/// cmake/build_info.cmake (engine/app/CMakeLists.txt), so that it names the commit of the
/// sources compiled, not of the last CMake configure.

namespace torsim::engine {

/// `git describe --always --dirty --abbrev=12` of the source tree at build time ("-dirty":
/// tracked files differed from the commit); empty when not built from a git checkout.
extern const char* const kBuildCommit;

}  // namespace torsim::engine
