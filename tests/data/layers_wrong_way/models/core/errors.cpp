// A core file that includes the command line: the wrong way (tests/CMakeLists.txt).
#include "engine/app/cli.hpp"
