#pragma once
/// \file
/// Nominal torsional stress of shaft sections: the one place where a torque becomes a stress
/// (forced response, time domain, assessment, report and sweep all call these).
///
///   τ = T / W_p,   W_p = π (D⁴ − d⁴) / (16 D)                       (docs/references.md §1.3, §8)
///
/// for a round section of outer diameter D and bore d. Every section of a shaft is evaluated
/// with its own geometry: a lumped shaft (one element) carries the same torque in all its
/// sections, so its largest stress is at the section of smallest W_p, which need not be the one
/// of smallest outer diameter (a hollow section can be weaker than a thinner solid one); an FE
/// shaft's element carries its own torque in its own section.

#include <string>
#include <vector>

#include "models/model.hpp"

namespace torsim::engine {

/// Polar section modulus W_p = π(D⁴ − d⁴)/(16·D) [m³].
/// \param outer_diameter D [m] > 0; \param inner_diameter d [m], 0 <= d < D.
double section_modulus(double outer_diameter, double inner_diameter);

/// Nominal torsional shear stress τ = T/W_p = 16·T·D/(π(D⁴ − d⁴)) [Pa] (docs/references.md
/// §1.3 and §8). \param torque [N·m]; diameters as section_modulus().
double nominal_shear_stress(double torque, double outer_diameter, double inner_diameter);

/// A place of a shaft where its stress is checked: one of its sections, or the diameter that
/// `limits.shafts.<id>.diameter_mm` prescribes.
struct StressSection {
  std::string label;          ///< e.g. "section 2 (D 110 mm, d 80 mm)", for reports.
  double outer_diameter = 0;  ///< D [m]
  double inner_diameter = 0;  ///< d [m]
  int section = -1;           ///< index into ShaftData::sections; -1: the limit's diameter.
};

/// The sections of shaft `shaft` (index into Model::shafts), in order; empty without geometry.
std::vector<StressSection> stress_sections(const models::Model& model, int shaft);

/// The one section a limit prescribes by `diameter_mm` and `inner_diameter_mm` (section −1).
StressSection limit_section(double outer_diameter, double inner_diameter);

/// Whether element `element` (index into Model::elements) carries the torque of section
/// `section` of its shaft: an FE element its own section only, a lumped shaft's single element
/// every section.
bool element_spans_section(const models::Model& model, int element, int section);

/// Per element, the factor from its torque to the largest nominal stress along it,
/// max over the sections it spans of 1/W_p [1/m³]; 0 for elements of shafts without geometry.
std::vector<double> element_stress_factors(const models::Model& model);

}  // namespace torsim::engine
