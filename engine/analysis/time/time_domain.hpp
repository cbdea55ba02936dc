#pragma once
/// \file
/// Time-domain simulation (CVODE, integrators/cvode_integrator.hpp): steady state at constant
/// speed (`torsim simulate`, simulate.hpp) and speed ramps (`torsim runup`, runup.hpp) of the
/// shaft line as a first-order system (shaft_line_system.hpp: formulation (1)–(3) and the
/// options; craig_bampton.hpp: reduced FE shafts). The public header of the time domain: the
/// rest of torsim includes this one.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/analysis/modes/damping_representation.hpp"
#include "engine/analysis/time/run_common.hpp"
#include "engine/analysis/time/runup.hpp"
#include "engine/analysis/time/shaft_line_system.hpp"
#include "engine/analysis/time/simulate.hpp"
#include "excitation/engine_excitation.hpp"
#include "integrators/cvode_integrator.hpp"
#include "models/model.hpp"
