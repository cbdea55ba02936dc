/// \file
/// Nominal torsional stress of shaft sections (models/section_stress.hpp).

#include "models/section_stress.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "models/core/units.hpp"

namespace torsim::engine {

double section_modulus(double outer_diameter, double inner_diameter) {
  const double d4 = std::pow(outer_diameter, 4) - std::pow(inner_diameter, 4);
  return units::kPi * d4 / (16.0 * outer_diameter);
}

double nominal_shear_stress(double torque, double outer_diameter, double inner_diameter) {
  return torque / section_modulus(outer_diameter, inner_diameter);
}

std::vector<StressSection> stress_sections(const models::Model& model, int shaft) {
  const models::ShaftData& s = model.shafts[static_cast<std::size_t>(shaft)];
  std::vector<StressSection> out;
  for (std::size_t i = 0; i < s.sections.size(); ++i) {
    const models::ShaftSection& sec = s.sections[i];
    const std::string bore =
        sec.inner_diameter > 0 ? fmt::format(", d {:g} mm", sec.inner_diameter * 1e3) : "";
    out.push_back({fmt::format("section {} (D {:g} mm{})", i + 1, sec.outer_diameter * 1e3, bore),
                   sec.outer_diameter, sec.inner_diameter, static_cast<int>(i)});
  }
  return out;
}

StressSection limit_section(double outer_diameter, double inner_diameter) {
  StressSection s;
  const std::string bore =
      inner_diameter > 0 ? fmt::format(", d {:g} mm", inner_diameter * 1e3) : "";
  s.label = fmt::format("limits diameter_mm (D {:g} mm{})", outer_diameter * 1e3, bore);
  s.outer_diameter = outer_diameter;
  s.inner_diameter = inner_diameter;
  s.section = -1;
  return s;
}

bool element_spans_section(const models::Model& model, int element, int section) {
  const models::Element& el = model.elements[static_cast<std::size_t>(element)];
  return el.section < 0 || el.section == section;
}

std::vector<double> element_stress_factors(const models::Model& model) {
  std::vector<double> out(model.elements.size(), 0.0);
  for (std::size_t e = 0; e < model.elements.size(); ++e) {
    const models::Element& el = model.elements[e];
    for (const StressSection& s : stress_sections(model, el.shaft)) {
      if (!element_spans_section(model, static_cast<int>(e), s.section)) continue;
      out[e] = std::max(out[e], 1.0 / section_modulus(s.outer_diameter, s.inner_diameter));
    }
  }
  return out;
}

}  // namespace torsim::engine
