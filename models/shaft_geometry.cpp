#include "models/shaft_geometry.hpp"

#include <cmath>

#include "models/core/units.hpp"

namespace torsim::models {

namespace {
double pow4(double x) {
  return (x * x) * (x * x);
}
}  // namespace

double polar_moment(double outer_diameter, double inner_diameter) {
  return units::kPi * (pow4(outer_diameter) - pow4(inner_diameter)) / 32.0;
}

double section_stiffness(const ShaftSection& s, double shear_modulus) {
  return shear_modulus * polar_moment(s.outer_diameter, s.inner_diameter) / s.length;
}

double series_stiffness(const std::vector<ShaftSection>& sections, double shear_modulus) {
  double compliance = 0.0;
  for (const ShaftSection& s : sections) compliance += 1.0 / section_stiffness(s, shear_modulus);
  return 1.0 / compliance;
}

double shaft_inertia(const std::vector<ShaftSection>& sections, double density) {
  double j = 0.0;
  for (const ShaftSection& s : sections) {
    j += density * polar_moment(s.outer_diameter, s.inner_diameter) * s.length;
  }
  return j;
}

double crank_throw_equivalent_length(const CrankThrowGeometry& g) {
  const double dj4 = pow4(g.journal_diameter);
  const double journal = pow4(g.journal_diameter) - pow4(g.journal_bore);
  const double pin = pow4(g.pin_diameter) - pow4(g.pin_bore);
  const double web = g.web_thickness * g.web_width * g.web_width * g.web_width;
  if (g.formula == CrankThrowFormula::kCarter) {
    return dj4 * ((g.journal_length + 0.8 * g.web_thickness) / journal + 0.75 * g.pin_length / pin +
                  1.5 * g.crank_radius / web);
  }
  return dj4 * ((g.journal_length + 0.4 * g.journal_diameter) / journal +
                (g.pin_length + 0.4 * g.pin_diameter) / pin +
                (g.crank_radius - 0.2 * (g.journal_diameter + g.pin_diameter)) / web);
}

double crank_throw_stiffness(const CrankThrowGeometry& g, double shear_modulus) {
  return shear_modulus * units::kPi * pow4(g.journal_diameter) /
         (32.0 * crank_throw_equivalent_length(g));
}

}  // namespace torsim::models
