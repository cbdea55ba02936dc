#include "engine/results_json.hpp"

#include "models/units.hpp"

namespace torsim::engine {

using models::Model;

Json check_to_json(const Model& model) {
  Json j;
  j["name"] = model.name;
  Json discs = Json::object();
  for (std::size_t i = 0; i < model.discs.size(); ++i) {
    const models::DiscData& d = model.discs[i];
    discs[d.id] = {{"inertia", d.inertia},
                   {"damping", d.damping},
                   {"speed_factor", model.stations[i].speed_factor}};
  }
  j["discs"] = discs;
  Json shafts = Json::object();
  for (const models::ShaftData& s : model.shafts) {
    Json e = {{"stiffness", s.stiffness},
              {"from", model.discs[static_cast<std::size_t>(s.from)].id},
              {"to", s.to == models::kGround ? std::string(models::kGroundId)
                                             : model.discs[static_cast<std::size_t>(s.to)].id},
              {"damping", s.damping},
              {"loss_factor", s.loss_factor}};
    if (s.inertia > 0) {
      e["inertia"] = s.inertia;
      e["elements"] = s.element_count;
    }
    if (s.has_geometry()) e["length_m"] = s.length();
    shafts[s.id] = e;
  }
  j["shafts"] = shafts;
  Json gears = Json::object();
  for (const models::GearData& g : model.gears) {
    gears[g.id] = {{"from", model.discs[static_cast<std::size_t>(g.from)].id},
                   {"to", model.discs[static_cast<std::size_t>(g.to)].id},
                   {"speed_ratio", g.speed_ratio}};
  }
  j["gears"] = gears;
  j["dofs"] = model.dynamic_dofs.size();
  j["condensed_dofs"] = model.massless_dofs.size();
  j["rigid_body_modes"] = model.rigid_body_modes;
  j["total_inertia"] = model.total_inertia();
  j["reference_disc"] = model.discs[static_cast<std::size_t>(model.reference_disc)].id;
  j["load_disc"] = model.discs[static_cast<std::size_t>(model.load_disc)].id;
  return j;
}

Json modes_to_json(const Model& model, const ModesResult& result) {
  Json j;
  j["name"] = model.name;
  j["method"] = result.method == ModesMethod::kEigen ? "eigen" : "holzer";
  Json modes = Json::array();
  for (std::size_t i = 0; i < result.modes.size(); ++i) {
    const Mode& m = result.modes[i];
    Json e;
    e["mode"] = i + 1;
    e["frequency_hz"] = units::rad_per_s_to_hz(m.omega);
    e["omega_rad_s"] = m.omega;
    e["rigid_body"] = m.rigid_body;
    Json shape = Json::object();
    for (std::size_t d = 0; d < model.discs.size(); ++d)
      shape[model.discs[d].id] = m.shape[static_cast<Eigen::Index>(d)];
    e["shape"] = shape;
    // Inner nodes of distributed-inertia shafts, from "from" to "to".
    Json inner = Json::object();
    for (std::size_t s = model.discs.size(); s < model.stations.size(); ++s) {
      const models::Station& st = model.stations[s];
      inner[model.shafts[static_cast<std::size_t>(st.shaft)].id].push_back(
          m.shape[static_cast<Eigen::Index>(s)]);
    }
    if (!inner.empty()) e["shaft_inner_shape"] = inner;
    Json nodes = Json::array();
    for (const ModeNode& n : m.nodes) {
      Json node = {{"shaft", model.shafts[static_cast<std::size_t>(n.shaft)].id},
                   {"flexibility_fraction", n.flexibility_fraction}};
      if (n.position >= 0) node["position_m"] = n.position;
      nodes.push_back(node);
    }
    e["nodes"] = nodes;
    modes.push_back(e);
  }
  j["modes"] = modes;
  return j;
}

}  // namespace torsim::engine
