#pragma once
/// \file
/// The assembled shaft-line model: what the installation *is* (STYLE.md 1). Built once by
/// build_model(), then passed as `const Model&` to every analysis.
///
/// Equation of motion in reduced coordinates q (docs/notation.md):
///
///   M q̈ + C q̇ + (K + i·H) q = T(t)        (H only in the frequency domain)
///
/// Physical station angles follow from θ_s = f_s · q_{dof(s)}: a rigid gear mesh
/// eliminates the angle of every wheel but one per gear-connected group (the constraint
/// transformation of the notes' geared element, Tiwari eqs. 132-137, generalised to trees).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "models/coupling_tables.hpp"
#include "models/engine_cylinders.hpp"
#include "models/scenario.hpp"

namespace torsim::models {

/// Marks the fixed end (ground) in element and shaft end indices.
inline constexpr int kGround = -1;

/// A disc as used by the analyses (inertia derived where the engine data define it).
struct DiscData {
  std::string id;
  double inertia = 0;     ///< [kg·m²]; >= 0.
  double damping = 0;     ///< absolute viscous damping to ground [N·m·s/rad]; >= 0.
  bool is_throw = false;  ///< a crank throw of the engine.
  /// The generator's electromagnetic spring k_e [N·m/rad] and damper c_e [N·m·s/rad] to the
  /// rotating frame (GeneratorSpec; not part of `damping`, not a damper); >= 0.
  double electromagnetic_stiffness = 0, electromagnetic_damping = 0;
};

/// A disc's propeller damping that follows the load line (DiscSpec::propeller_damping;
/// models/load_line.hpp computes c(n) from it). The assembled Model::damping holds an explicit 0
/// at its coordinate's diagonal (the pattern every solver sees); the analyses add f²·c(n) there.
struct LoadLineDamping {
  int disc = 0;                    ///< the load disc.
  int dof = 0;                     ///< its reduced coordinate.
  double dof_factor_squared = 1;   ///< f² of θ_disc = f·q_dof.
  double factor = 2;               ///< K of c = K·Q̄/ω [-].
  double torque_per_pressure = 0;  ///< Q̄_L/p_mi = Σ_cyl |s_j|·V_s/Θ / |s_L| [m³ = N·m/Pa].
  double speed_factor = 1;         ///< |s_L|: ω_L = |s_L|·n.
};

/// A shaft, coupling or crank-throw spring between two discs (or a disc and ground).
struct ShaftData {
  std::string id;
  int from = 0;            ///< disc index.
  int to = kGround;        ///< disc index or kGround.
  double stiffness = 0;    ///< total series stiffness [N·m/rad]; >= 0.
  double damping = 0;      ///< relative viscous damping [N·m·s/rad]; >= 0.
  double loss_factor = 0;  ///< hysteretic η [-], relative_damping ψ included as ψ/2π.
  double inertia = 0;      ///< distributed inertia ρ·I_p·L [kg·m²] (FE shafts), else 0.
  std::vector<ShaftSection> sections;  ///< geometry, from "from" to "to" (empty: none).
  double shear_modulus = 0;            ///< [Pa] (with sections).
  int first_element = 0;               ///< into Model::elements.
  double backlash = 0;                 ///< total free play [rad] (time domain), ShaftSpec.
  std::optional<TorqueCharacteristic> characteristic;  ///< time domain, ShaftSpec.
  int element_count = 1;
  /// Catalogue data of an elastic coupling (frequency and temperature curves); then
  /// `stiffness` and `loss_factor` are their nominal values at kCouplingReferenceFrequency and
  /// nominal_temperature() (models/coupling_tables.hpp). Lumped shafts only.
  std::optional<CouplingData> coupling;

  bool has_geometry() const { return !sections.empty(); }
  /// Total length [m] (with sections).
  double length() const;
  /// Position from the "from" end [m] where the cumulative flexibility (compliance) from
  /// "from" reaches the fraction `flexibility` in [0, 1] of the total. Needs sections.
  double position_at_flexibility(double flexibility) const;
};

struct GearData {
  std::string id;
  int from = 0;            ///< disc index.
  int to = 0;              ///< disc index.
  double speed_ratio = 1;  ///< |ω_to/ω_from| > 0.
  bool reverses = true;    ///< s_to = −speed_ratio·s_from (true) or +speed_ratio·s_from.
};

/// A point of the model with one angle: a disc, or an inner node of an FE shaft.
struct Station {
  int disc = -1;            ///< disc index, or -1 for an FE inner node.
  int shaft = -1;           ///< for FE inner nodes: the shaft.
  int node = 0;             ///< for FE inner nodes: 1..elements-1 from the "from" end.
  double speed_factor = 1;  ///< signed speed relative to the reference disc, ω_s/ω_ref.
  int dof = 0;              ///< reduced coordinate this station moves with.
  double dof_factor = 1;    ///< θ_s = dof_factor · q_dof.
};

/// Two-node torsional element between stations a and b (b may be kGround):
///   K_e = k·[1 −1; −1 1] (Tiwari eq. 108), M_e = m·[2 1; 1 2] with m = ρ·I_p·l/6
///   (consistent mass, Tiwari eq. 106), C_e = c·[1 −1; −1 1], H_e = η·K_e.
struct Element {
  int shaft = 0;
  int a = 0;
  int b = kGround;
  double k = 0;       ///< [N·m/rad]
  double m = 0;       ///< consistent-mass coefficient ρ·I_p·l/6 [kg·m²]
  double c = 0;       ///< [N·m·s/rad]
  double eta = 0;     ///< [-]
  int section = -1;   ///< FE element: index of its section in the shaft; -1: the whole shaft.
  double flex_a = 0;  ///< cumulative flexibility fraction of the shaft at end a, in [0, 1].
  double flex_b = 1;  ///< ... at end b.
};

struct Model {
  std::string name;
  std::string source_file;
  std::string description;  ///< the scenario's free text (reports).

  std::vector<DiscData> discs;
  std::vector<ShaftData> shafts;
  std::vector<GearData> gears;
  std::vector<Station> stations;  ///< discs first (station i is disc i), then FE inner nodes.
  std::vector<Element> elements;

  int reference_disc = 0;        ///< speeds are this disc's speed.
  int load_disc = 0;             ///< absorbs the mean engine torque.
  std::vector<int> throw_discs;  ///< engine throws, throw 1 first (empty without engine).
  /// The engine's cylinders (models/engine_cylinders.hpp; empty without engine): every one on
  /// throw disc throw_discs[throw_index].
  std::vector<CylinderData> cylinders;

  int dof_count = 0;               ///< reduced coordinates (massless ones included).
  std::vector<int> massless_dofs;  ///< zero inertia: condensed out statically.
  std::vector<int> dynamic_dofs;   ///< the others, ascending.
  int rigid_body_modes = 0;        ///< elastically free components (0 when grounded).

  /// Reduced matrices, dof_count × dof_count, symmetric. `damping` without the load-line
  /// propeller damping (load_line_damping), which depends on the speed: damping_at() adds it.
  Eigen::SparseMatrix<double> mass, stiffness, damping, hysteretic;
  /// The discs whose damping follows the load line (models/load_line.hpp); empty: none.
  std::vector<LoadLineDamping> load_line_damping;
  /// c(n) [N·m·s/rad] of load_line_damping[i] at reference-disc speed n [rad/s].
  double load_line_damping_at(std::size_t i, double reference_speed) const;
  /// Disc `disc`'s absolute damping at reference-disc speed n [rad/s]: `damping`, or c(n) of
  /// its propeller damping [N·m·s/rad].
  double disc_damping(std::size_t disc, double reference_speed) const;
  /// The reduced damping matrix at reference-disc speed n: `damping` + f²·c(n) of every
  /// load-line damper (the same pattern as `damping`).
  Eigen::SparseMatrix<double> damping_at(double reference_speed) const;

  /// ζ of the elastic modes (ScenarioSpec::modal_damping_ratio): one value for every mode or one
  /// per elastic mode in ascending order, the last for all higher; empty: none.
  std::vector<double> modal_damping_ratios;
  /// Some mode has modal damping (ζ > 0).
  bool has_modal_damping() const;
  /// ζ of elastic mode `elastic_mode` (0: the lowest elastic mode) [-]; 0 without modal damping.
  double modal_damping_ratio(std::size_t elastic_mode) const;
  std::optional<EngineSpec> engine;
  std::vector<ExcitationSpec> excitations;
  std::vector<EventSpec> events;         ///< transient torques (time domain).
  std::optional<InitialSpec> initial;    ///< time-domain initial state (InitialSpec).
  std::optional<GovernorSpec> governor;  ///< time-domain speed governor (GovernorSpec).
  std::vector<IceSpec> ice;              ///< propeller ice impact sequences (IceSpec).
  std::vector<ClutchSpec> clutches;      ///< friction clutches on shafts (ClutchSpec).
  // The scenario's "operating", "limits" and "analyses" are the study (models/study.hpp).

  /// Moment of inertia of the whole line referred to the reference disc's speed,
  /// Σ J_s·s_s² over discs plus the FE shafts' consistent mass [kg·m²].
  double total_inertia() const;
  /// Display name of a station: the disc id, or "shaft#node" for FE inner nodes.
  std::string station_label(int station) const;
  int disc_index(const std::string& id) const;  ///< -1 when absent.
};

/// Builds the model: derives stiffnesses and inertias from geometry and engine data,
/// checks the topology (connected, consistent speeds, no gear loops, zero-inertia discs
/// held elastically) and assembles the reduced matrices.
/// \throws InputError naming the file and JSON path of the offending element.
Model build_model(const Scenario& scenario);

}  // namespace torsim::models
