#include "models/engine_cylinders.hpp"

#include "models/core/errors.hpp"

namespace torsim::models {

namespace {
/// The default bank of an engine without `engine.banks` (docs/scenario-format.md).
const char* const kDefaultBankName = "A";
}  // namespace

std::size_t bank_count(const EngineSpec& engine) {
  return engine.banks.empty() ? 1 : engine.banks.size();
}

std::size_t cylinder_count(const EngineSpec& engine) {
  return bank_count(engine) * engine.throws.size();
}

std::string cylinder_name(const EngineSpec& engine, std::size_t bank, std::size_t throw_index) {
  TORSIM_ASSERT(bank < bank_count(engine) && throw_index < engine.throws.size());
  const std::string position = std::to_string(throw_index + 1);
  return engine.banks.empty() ? position : engine.banks[bank].name + position;
}

namespace {

/// Bank by bank, throw by throw, everything but the firing angle (the order of the file doc).
std::vector<CylinderData> cylinder_list(const EngineSpec& engine) {
  std::vector<CylinderData> out;
  out.reserve(cylinder_count(engine));
  for (std::size_t b = 0; b < bank_count(engine); ++b) {
    for (std::size_t t = 0; t < engine.throws.size(); ++t) {
      CylinderData c;
      c.name = cylinder_name(engine, b, t);
      c.number = static_cast<int>(out.size()) + 1;
      c.bank = static_cast<int>(b);
      c.bank_name = engine.banks.empty() ? kDefaultBankName : engine.banks[b].name;
      c.throw_index = static_cast<int>(t);
      c.bank_angle = engine.banks.empty() ? 0.0 : engine.banks[b].angle;
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> cylinder_names(const EngineSpec& engine) {
  std::vector<std::string> names;
  for (const CylinderData& c : cylinder_list(engine)) names.push_back(c.name);
  return names;
}

std::vector<CylinderData> engine_cylinders(const EngineSpec& engine) {
  TORSIM_ASSERT(engine.firing_angles.size() == cylinder_count(engine));
  std::vector<CylinderData> out = cylinder_list(engine);
  for (std::size_t c = 0; c < out.size(); ++c) out[c].firing_angle = engine.firing_angles[c];
  return out;
}

}  // namespace torsim::models
