/// \file
/// build_model(): the one place that knows every element kind (STYLE.md 2).

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <utility>

#include <fmt/format.h>

#include "models/core/errors.hpp"
#include "models/core/json_path.hpp"
#include "models/core/units.hpp"
#include "models/load_line.hpp"
#include "models/model.hpp"
#include "models/shaft_geometry.hpp"

namespace torsim::models {

double ShaftData::length() const {
  double l = 0.0;
  for (const ShaftSection& s : sections) l += s.length;
  return l;
}

double ShaftData::position_at_flexibility(double flexibility) const {
  TORSIM_ASSERT(has_geometry());
  std::vector<double> compliance;
  double total = 0.0;
  for (const ShaftSection& s : sections) {
    compliance.push_back(1.0 / section_stiffness(s, shear_modulus));
    total += compliance.back();
  }
  double target = std::clamp(flexibility, 0.0, 1.0) * total;
  double x = 0.0;
  for (std::size_t i = 0; i < sections.size(); ++i) {
    if (target <= compliance[i] || i + 1 == sections.size()) {
      return x + sections[i].length * std::min(1.0, target / compliance[i]);
    }
    target -= compliance[i];
    x += sections[i].length;
  }
  return x;
}

bool Model::has_modal_damping() const {
  return std::any_of(modal_damping_ratios.begin(), modal_damping_ratios.end(),
                     [](double z) { return z > 0; });
}

double Model::modal_damping_ratio(std::size_t elastic_mode) const {
  if (modal_damping_ratios.empty()) return 0.0;
  return modal_damping_ratios[std::min(elastic_mode, modal_damping_ratios.size() - 1)];
}

double Model::total_inertia() const {
  double j = 0.0;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const double s = stations[i].speed_factor;
    j += discs[i].inertia * s * s;
  }
  for (const Element& e : elements) {
    const double s = stations[static_cast<std::size_t>(e.a)].speed_factor;
    j += 6.0 * e.m * s * s;  // element inertia ρ·I_p·l = 6m
  }
  return j;
}

std::string Model::station_label(int station) const {
  const Station& s = stations[static_cast<std::size_t>(station)];
  if (s.disc >= 0) return discs[static_cast<std::size_t>(s.disc)].id;
  return fmt::format("{}#{}", shafts[static_cast<std::size_t>(s.shaft)].id, s.node);
}

double Model::load_line_damping_at(std::size_t i, double reference_speed) const {
  TORSIM_ASSERT(i < load_line_damping.size() && engine && engine->load_line);
  return propeller_damping(load_line_damping[i], *engine->load_line, reference_speed);
}

double Model::disc_damping(std::size_t disc, double reference_speed) const {
  for (std::size_t i = 0; i < load_line_damping.size(); ++i) {
    if (static_cast<std::size_t>(load_line_damping[i].disc) == disc)
      return load_line_damping_at(i, reference_speed);
  }
  return discs[disc].damping;
}

Eigen::SparseMatrix<double> Model::damping_at(double reference_speed) const {
  Eigen::SparseMatrix<double> c = damping;
  for (std::size_t i = 0; i < load_line_damping.size(); ++i) {
    const LoadLineDamping& d = load_line_damping[i];
    // The entry exists (an explicit 0 from the assembly), so this inserts nothing.
    c.coeffRef(d.dof, d.dof) += d.dof_factor_squared * load_line_damping_at(i, reference_speed);
  }
  return c;
}

int Model::disc_index(const std::string& id) const {
  for (std::size_t i = 0; i < discs.size(); ++i) {
    if (discs[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

namespace {

/// Union-find over integer nodes.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[static_cast<std::size_t>(x)] != x) {
      auto& p = parent_[static_cast<std::size_t>(x)];
      p = parent_[static_cast<std::size_t>(p)];
      x = p;
    }
    return x;
  }
  /// Returns false when a and b were already joined.
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (b < a) std::swap(a, b);
    parent_[static_cast<std::size_t>(b)] = a;  // the smaller index stays the root
    return true;
  }

 private:
  std::vector<int> parent_;
};

std::string shaft_path(std::size_t i) {
  return json::child_path("/shafts", i);
}
std::string gear_path(std::size_t i) {
  return json::child_path("/gears", i);
}
std::string disc_path(std::size_t i) {
  return json::child_path("/discs", i);
}

/// Splits `count` FE elements over sections in proportion to their lengths, at least one
/// each (largest-remainder rounding, so that the result is deterministic).
std::vector<int> elements_per_section(const std::vector<ShaftSection>& sections, int count) {
  const std::size_t n = sections.size();
  double total = 0.0;
  for (const ShaftSection& s : sections) total += s.length;
  std::vector<double> share(n);
  std::vector<int> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    share[i] = count * sections[i].length / total;
    out[i] = std::max(1, static_cast<int>(std::floor(share[i])));
  }
  int left = count - std::accumulate(out.begin(), out.end(), 0);
  while (left != 0) {
    // Give to the section furthest below its share, or take from the one furthest above.
    std::size_t pick = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (left < 0 && out[i] <= 1) continue;
      const double gap = (share[i] - out[i]) * (left > 0 ? 1.0 : -1.0);
      if (pick == n || gap > (share[pick] - out[pick]) * (left > 0 ? 1.0 : -1.0)) pick = i;
    }
    out[pick] += left > 0 ? 1 : -1;
    left += left > 0 ? -1 : 1;
  }
  return out;
}

/// Disc index by id (ids are unique and every reference resolved by the loader).
using DiscIndex = std::map<std::string, int>;

DiscIndex index_discs(const Scenario& sc) {
  DiscIndex disc_of;
  for (std::size_t i = 0; i < sc.discs.size(); ++i) disc_of[sc.discs[i].id] = static_cast<int>(i);
  return disc_of;
}

/// Discs, with the throw inertias derived from the engine data.
void add_discs(Model& m, const Scenario& sc, const DiscIndex& disc_of) {
  // Discs; throw inertia from engine data: J = J_crank + Σ over the throw's cylinders of
  // (m_rot·r² + ½·m_rec·r²) (Tiwari, "Modelling of reciprocating machine systems":
  // I = I_rot + ½·m_rec·r² per cylinder; a V-engine throw carries one con-rod per bank).
  for (const DiscSpec& d : sc.discs)
    m.discs.push_back(DiscData{d.id, d.inertia.value_or(0.0), d.damping, false});
  if (sc.engine) {
    const double r = 0.5 * sc.engine->stroke;
    m.cylinders = engine_cylinders(*sc.engine);
    for (const std::string& id : sc.engine->throws) {
      m.discs[static_cast<std::size_t>(disc_of.at(id))].is_throw = true;
      m.throw_discs.push_back(disc_of.at(id));
    }
    if (sc.engine->crank_inertia) {
      for (int disc : m.throw_discs)
        m.discs[static_cast<std::size_t>(disc)].inertia = *sc.engine->crank_inertia;
      for (const CylinderData& c : m.cylinders) {
        // Added term by term: one cylinder per throw gives J_crank + m_rot·r² + ½·m_rec·r²
        // evaluated left to right, as before V-engines (bit for bit).
        double& j = m.discs[static_cast<std::size_t>(
                                m.throw_discs[static_cast<std::size_t>(c.throw_index)])]
                        .inertia;
        j += sc.engine->rotating_mass * r * r;
        j += 0.5 * sc.engine->reciprocating_mass * r * r;
      }
    }
  }
}

/// Shafts (stiffness as given, from sections in series or from crank-throw geometry) and gears.
void add_shafts_and_gears(Model& m, const Scenario& sc, const DiscIndex& disc_of) {
  // Shafts: stiffness as given, from sections in series, or from crank-throw geometry.
  for (const ShaftSpec& s : sc.shafts) {
    ShaftData d;
    d.id = s.id;
    d.from = disc_of.at(s.from);
    d.to = s.to == kGroundId ? kGround : disc_of.at(s.to);
    d.damping = s.damping;
    d.loss_factor = s.loss_factor + s.relative_damping / (2.0 * units::kPi);  // η = ψ/2π
    d.sections = s.sections;
    d.shear_modulus = s.shear_modulus;
    d.backlash = s.backlash;
    d.characteristic = s.characteristic;
    if (!s.dynamic_stiffness_vs_frequency.x.empty() || !s.relative_damping_vs_frequency.x.empty() ||
        s.thermal) {
      // A catalogue coupling: its nominal values at 10 Hz and ambient (models/coupling_tables.hpp).
      CouplingData c;
      c.dynamic_stiffness = s.dynamic_stiffness_vs_frequency;
      c.stiffness = s.stiffness.value_or(0.0);
      c.relative_damping = s.relative_damping_vs_frequency;
      c.loss_factor = d.loss_factor;
      c.thermal = s.thermal;
      const CouplingState nominal =
          coupling_state(c, kCouplingReferenceFrequency, nominal_temperature(c));
      d.stiffness = nominal.stiffness;
      d.loss_factor = nominal.loss_factor;
      d.coupling = std::move(c);
    } else if (s.stiffness) {
      d.stiffness = *s.stiffness;
    } else if (!s.sections.empty()) {
      d.stiffness = series_stiffness(s.sections, s.shear_modulus);
    } else {
      d.stiffness = crank_throw_stiffness(*s.crank_throw, s.shear_modulus);
    }
    if (s.distributed_inertia) {
      d.inertia = shaft_inertia(s.sections, s.density);
      d.element_count = s.elements;
    }
    m.shafts.push_back(d);
  }
  for (const GearSpec& g : sc.gears)
    m.gears.push_back(
        GearData{g.id, disc_of.at(g.from), disc_of.at(g.to), g.speed_ratio, g.reverses});
}

/// The FE elements of shaft `si` (distributed inertia) and the stations at its inner nodes.
void add_fe_elements(Model& m, const ShaftSpec& spec, std::size_t si) {
  ShaftData& shaft = m.shafts[si];
  // Consistent-mass FE elements (Tiwari eqs. 105-108); the shaft's relative damping is
  // spread in proportion to element stiffness, c_e = c·k_e/k, so that c_e/k_e = c/k.
  const std::vector<int> per_section = elements_per_section(spec.sections, spec.elements);
  const double total_compliance = 1.0 / shaft.stiffness;
  double flex = 0.0;
  int previous = shaft.from;
  int node = 0;
  for (std::size_t k = 0; k < spec.sections.size(); ++k) {
    const ShaftSection& sec = spec.sections[k];
    const double ip = polar_moment(sec.outer_diameter, sec.inner_diameter);
    const double le = sec.length / per_section[k];
    const double ke = spec.shear_modulus * ip / le;
    const double me = spec.density * ip * le / 6.0;
    for (int e = 0; e < per_section[k]; ++e) {
      ++node;
      const bool last = node == spec.elements;
      int next = shaft.to;
      if (!last) {
        m.stations.push_back(Station{-1, static_cast<int>(si), node});
        next = static_cast<int>(m.stations.size()) - 1;
      }
      const double flex_next = last ? 1.0 : flex + (1.0 / ke) / total_compliance;
      m.elements.push_back(Element{static_cast<int>(si), previous, next, ke, me,
                                   shaft.damping * ke / shaft.stiffness, shaft.loss_factor,
                                   static_cast<int>(k), flex, flex_next});
      flex = flex_next;
      previous = next;
    }
  }
  shaft.element_count = spec.elements;
}

/// Stations (the discs, then the inner nodes of FE shafts) and the elements along each shaft.
void add_stations_and_elements(Model& m, const Scenario& sc) {
  // Stations: the discs, then the inner nodes of FE shafts; elements along each shaft.
  for (std::size_t i = 0; i < m.discs.size(); ++i)
    m.stations.push_back(Station{static_cast<int>(i)});
  for (std::size_t si = 0; si < sc.shafts.size(); ++si) {
    const ShaftSpec& spec = sc.shafts[si];
    ShaftData& shaft = m.shafts[si];
    shaft.first_element = static_cast<int>(m.elements.size());
    if (!spec.distributed_inertia) {
      m.elements.push_back(Element{static_cast<int>(si), shaft.from, shaft.to, shaft.stiffness, 0.0,
                                   shaft.damping, shaft.loss_factor, -1, 0.0, 1.0});
      continue;
    }
    add_fe_elements(m, spec, si);
  }
}

/// Reference disc: as given, else the first throw (else disc 0, the Model default).
void choose_reference_disc(Model& m, const Scenario& sc, const DiscIndex& disc_of) {
  if (sc.operating && !sc.operating->reference_disc.empty()) {
    m.reference_disc = disc_of.at(sc.operating->reference_disc);
  } else if (!m.throw_discs.empty()) {
    m.reference_disc = m.throw_discs.front();
  }
}

/// One edge of the disc graph for the speed factors.
struct SpeedLink {
  int other;
  double factor;  // s_other = factor · s_this
  bool is_gear;
  std::size_t index;
};

/// Adjacency over discs: shafts (same speed) and gears (ω_to = −ratio·ω_from).
std::vector<std::vector<SpeedLink>> speed_links(const Model& m) {
  std::vector<std::vector<SpeedLink>> links(m.discs.size());
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const ShaftData& s = m.shafts[i];
    if (s.to == kGround) continue;
    links[static_cast<std::size_t>(s.from)].push_back({s.to, 1.0, false, i});
    links[static_cast<std::size_t>(s.to)].push_back({s.from, 1.0, false, i});
  }
  for (std::size_t i = 0; i < m.gears.size(); ++i) {
    const GearData& g = m.gears[i];
    // s_to = ∓speed_ratio·s_from: an external mesh reverses the sense, an idler or planetary
    // stage (reverses: false) keeps it.
    const double sense = g.reverses ? -1.0 : 1.0;
    links[static_cast<std::size_t>(g.from)].push_back({g.to, sense * g.speed_ratio, true, i});
    links[static_cast<std::size_t>(g.to)].push_back({g.from, sense / g.speed_ratio, true, i});
  }
  return links;
}

/// The signed speed of every disc (and FE node) relative to the reference disc; rejects
/// inconsistent loops and discs not connected to the reference disc.
void assign_speed_factors(Model& m, const std::string& file) {
  const std::size_t nd = m.discs.size();
  const std::vector<std::vector<SpeedLink>> links = speed_links(m);
  std::vector<double> s(nd, 0.0);
  std::vector<bool> seen(nd, false);
  std::deque<int> queue{m.reference_disc};
  s[static_cast<std::size_t>(m.reference_disc)] = 1.0;
  seen[static_cast<std::size_t>(m.reference_disc)] = true;
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (const SpeedLink& l : links[static_cast<std::size_t>(v)]) {
      const double expect = l.factor * s[static_cast<std::size_t>(v)];
      const auto o = static_cast<std::size_t>(l.other);
      if (!seen[o]) {
        seen[o] = true;
        s[o] = expect;
        queue.push_back(l.other);
      } else if (std::abs(s[o] - expect) > 1e-12 * std::abs(expect)) {
        const std::string a = m.discs[static_cast<std::size_t>(v)].id;
        const std::string b = m.discs[o].id;
        if (l.is_gear) {
          throw InputError(file, json::child_path(gear_path(l.index), "speed_ratio"),
                           "a gear consistent with the rest of the gear train",
                           fmt::format("a gear that would turn \"{}\" at {:.6g}× the reference "
                                       "speed where the rest of the line turns it at {:.6g}×",
                                       b, expect, s[o]),
                           "the shafts and gears between these discs form an inconsistent loop");
        }
        throw InputError(file, shaft_path(l.index),
                         "a shaft between discs that turn at the same speed",
                         fmt::format("\"{}\" at {:.6g}× and \"{}\" at {:.6g}× the reference speed",
                                     a, s[static_cast<std::size_t>(v)], b, s[o]),
                         "discs at different speeds are joined by a gear, not a shaft");
      }
    }
  }
  for (std::size_t i = 0; i < nd; ++i) {
    if (!seen[i]) {
      throw InputError(
          file, disc_path(i), "a disc connected to the rest of the line by shafts or gears",
          fmt::format("\"{}\", not connected to the reference disc \"{}\"", m.discs[i].id,
                      m.discs[static_cast<std::size_t>(m.reference_disc)].id),
          "every disc must belong to one shaft line; ground does not connect");
    }
    m.stations[i].speed_factor = s[i];
  }
  for (Station& st : m.stations) {
    if (st.disc < 0)
      st.speed_factor =
          s[static_cast<std::size_t>(m.shafts[static_cast<std::size_t>(st.shaft)].from)];
  }
}

/// Constraint elimination: gear groups share one reduced coordinate; rejects loops of meshes
/// and shafts inside a gear group; sets each station's dof and dof_factor.
void assign_reduced_coordinates(Model& m, const std::string& file) {
  // Gear groups: discs locked together by meshes share one reduced coordinate.
  DisjointSets groups(m.stations.size());
  for (std::size_t i = 0; i < m.gears.size(); ++i) {
    if (!groups.unite(m.gears[i].from, m.gears[i].to)) {
      throw InputError(
          file, gear_path(i), "a gear train without loops (a tree of meshes)",
          fmt::format("gear \"{}\" closing a loop of meshes between \"{}\" and \"{}\"",
                      m.gears[i].id, m.discs[static_cast<std::size_t>(m.gears[i].from)].id,
                      m.discs[static_cast<std::size_t>(m.gears[i].to)].id),
          "a circular gear train is over-constrained");
    }
  }
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const ShaftData& s = m.shafts[i];
    if (s.to != kGround && groups.find(s.from) == groups.find(s.to)) {
      throw InputError(
          file, shaft_path(i), "a shaft between discs free to twist relative to each other",
          fmt::format("shaft \"{}\" between \"{}\" and \"{}\", which gears already lock "
                      "together",
                      s.id, m.discs[static_cast<std::size_t>(s.from)].id,
                      m.discs[static_cast<std::size_t>(s.to)].id),
          "the shaft and the gear train form an over-constrained loop");
    }
  }
  std::vector<int> dof_of_root(m.stations.size(), -1);
  for (std::size_t i = 0; i < m.stations.size(); ++i) {
    const int root = groups.find(static_cast<int>(i));
    int& d = dof_of_root[static_cast<std::size_t>(root)];
    if (d < 0) d = m.dof_count++;
    Station& st = m.stations[i];
    st.dof = d;
    st.dof_factor = st.speed_factor / m.stations[static_cast<std::size_t>(root)].speed_factor;
  }
}

/// M, K, C and H in reduced coordinates.
void assemble_matrices(Model& m) {
  // Assembly in reduced coordinates: with θ_s = f_s·q_d, an element contributes
  // f_a·f_b·(element matrix entry) to (d_a, d_b) (notes' geared element, eq. 137).
  using Triplet = Eigen::Triplet<double>;
  std::vector<Triplet> tm, tk, tc, th;
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    const Station& st = m.stations[i];
    const double f2 = st.dof_factor * st.dof_factor;
    if (m.discs[i].inertia > 0) tm.emplace_back(st.dof, st.dof, f2 * m.discs[i].inertia);
    if (m.discs[i].damping > 0) tc.emplace_back(st.dof, st.dof, f2 * m.discs[i].damping);
    // The generator's electromagnetic spring and damper to the rotating frame (GeneratorSpec).
    if (m.discs[i].electromagnetic_stiffness > 0)
      tk.emplace_back(st.dof, st.dof, f2 * m.discs[i].electromagnetic_stiffness);
    if (m.discs[i].electromagnetic_damping > 0)
      tc.emplace_back(st.dof, st.dof, f2 * m.discs[i].electromagnetic_damping);
  }
  for (const Element& e : m.elements) {
    const Station& sa = m.stations[static_cast<std::size_t>(e.a)];
    const int da = sa.dof;
    const double fa = sa.dof_factor;
    auto add = [&](std::vector<Triplet>& t, double diag, double off) {
      if (diag == 0.0 && off == 0.0) return;
      t.emplace_back(da, da, fa * fa * diag);
      if (e.b == kGround) return;
      const Station& sb = m.stations[static_cast<std::size_t>(e.b)];
      t.emplace_back(sb.dof, sb.dof, sb.dof_factor * sb.dof_factor * diag);
      t.emplace_back(da, sb.dof, fa * sb.dof_factor * off);
      t.emplace_back(sb.dof, da, fa * sb.dof_factor * off);
    };
    add(tk, e.k, -e.k);
    add(tm, 2.0 * e.m, e.m);
    add(tc, e.c, -e.c);
    add(th, e.eta * e.k, -e.eta * e.k);
  }
  const auto n = static_cast<Eigen::Index>(m.dof_count);
  for (auto* p : {&m.mass, &m.stiffness, &m.damping, &m.hysteretic}) p->resize(n, n);
  m.mass.setFromTriplets(tm.begin(), tm.end());
  m.stiffness.setFromTriplets(tk.begin(), tk.end());
  m.damping.setFromTriplets(tc.begin(), tc.end());
  m.hysteretic.setFromTriplets(th.begin(), th.end());
}

/// Splits the coordinates into dynamic and massless ones and checks that the massless ones can
/// be condensed.
void classify_massless_dofs(Model& m, const std::string& file) {
  // Zero-inertia coordinates are condensed statically; that needs each group of them to
  // hang elastically on something with inertia or on ground.
  std::vector<bool> massless(m.dof_count, false);
  for (int d = 0; d < m.dof_count; ++d) {
    massless[static_cast<std::size_t>(d)] = m.mass.coeff(d, d) == 0.0;
    (massless[static_cast<std::size_t>(d)] ? m.massless_dofs : m.dynamic_dofs).push_back(d);
  }
  if (m.dynamic_dofs.empty()) {
    throw InputError(file, "/discs", "at least one disc (or FE shaft) with inertia > 0",
                     "every inertia 0");
  }
  DisjointSets elastic(static_cast<std::size_t>(m.dof_count));
  for (const Element& e : m.elements) {
    if (e.k > 0 && e.b != kGround) {
      const int da = m.stations[static_cast<std::size_t>(e.a)].dof;
      const int db = m.stations[static_cast<std::size_t>(e.b)].dof;
      if (massless[static_cast<std::size_t>(da)] && massless[static_cast<std::size_t>(db)]) {
        elastic.unite(da, db);
      }
    }
  }
  std::vector<bool> held(static_cast<std::size_t>(m.dof_count), false);
  for (std::size_t i = 0; i < m.discs.size(); ++i) {  // the generator's spring to ground
    const int d = m.stations[i].dof;
    if (m.discs[i].electromagnetic_stiffness > 0)
      held[static_cast<std::size_t>(elastic.find(d))] = true;
  }
  for (const Element& e : m.elements) {
    if (e.k <= 0) continue;
    const int da = m.stations[static_cast<std::size_t>(e.a)].dof;
    const int db = e.b == kGround ? -1 : m.stations[static_cast<std::size_t>(e.b)].dof;
    if (massless[static_cast<std::size_t>(da)] &&
        (db < 0 || !massless[static_cast<std::size_t>(db)])) {
      held[static_cast<std::size_t>(elastic.find(da))] = true;
    }
    if (db >= 0 && massless[static_cast<std::size_t>(db)] &&
        !massless[static_cast<std::size_t>(da)]) {
      held[static_cast<std::size_t>(elastic.find(db))] = true;
    }
  }
  for (std::size_t i = 0; i < m.discs.size(); ++i) {
    const int d = m.stations[i].dof;
    if (massless[static_cast<std::size_t>(d)] && !held[static_cast<std::size_t>(elastic.find(d))]) {
      throw InputError(
          file, json::child_path(disc_path(i), "inertia"),
          "an inertia > 0, or an elastic connection (stiffness > 0) to a disc with "
          "inertia or to ground",
          fmt::format("\"{}\" with zero inertia and nothing elastic holding it", m.discs[i].id),
          "a zero-inertia disc at a free end, or on a damper only, has no defined "
          "motion");
    }
  }
}

/// Counts the rigid-body modes.
void count_rigid_body_modes(Model& m) {
  // Rigid-body modes: components joined by elastic elements and gears with no elastic
  // element to ground.
  DisjointSets elastic(static_cast<std::size_t>(m.dof_count));
  std::vector<bool> grounded(static_cast<std::size_t>(m.dof_count), false);
  for (const Element& e : m.elements) {
    if (e.k <= 0) continue;
    const int da = m.stations[static_cast<std::size_t>(e.a)].dof;
    if (e.b == kGround) {
      grounded[static_cast<std::size_t>(da)] = true;
    } else {
      elastic.unite(da, m.stations[static_cast<std::size_t>(e.b)].dof);
    }
  }
  for (std::size_t i = 0; i < m.discs.size(); ++i) {  // the generator's spring to ground
    if (m.discs[i].electromagnetic_stiffness > 0)
      grounded[static_cast<std::size_t>(m.stations[i].dof)] = true;
  }
  std::vector<bool> root_grounded(static_cast<std::size_t>(m.dof_count), false);
  for (int d = 0; d < m.dof_count; ++d) {
    if (grounded[static_cast<std::size_t>(d)])
      root_grounded[static_cast<std::size_t>(elastic.find(d))] = true;
  }
  for (int d = 0; d < m.dof_count; ++d) {
    if (elastic.find(d) == d && !root_grounded[static_cast<std::size_t>(d)]) ++m.rigid_body_modes;
  }
}

/// The load disc.
void choose_load_disc(Model& m, const Scenario& sc, const DiscIndex& disc_of) {
  // Load disc: as given, or the disc farthest (in shafts and gears) from the engine
  // (from the reference disc without one); ties go to the larger inertia, then the first.
  if (sc.operating && !sc.operating->load_disc.empty()) {
    m.load_disc = disc_of.at(sc.operating->load_disc);
    return;
  }
  const std::size_t nd = m.discs.size();
  std::vector<int> dist(nd, -1);
  std::deque<int> queue;
  const std::vector<int> sources =
      m.throw_discs.empty() ? std::vector<int>{m.reference_disc} : m.throw_discs;
  for (int s : sources) {
    dist[static_cast<std::size_t>(s)] = 0;
    queue.push_back(s);
  }
  std::vector<std::vector<int>> adj(nd);
  for (const ShaftData& s : m.shafts) {
    if (s.to == kGround) continue;
    adj[static_cast<std::size_t>(s.from)].push_back(s.to);
    adj[static_cast<std::size_t>(s.to)].push_back(s.from);
  }
  for (const GearData& g : m.gears) {
    adj[static_cast<std::size_t>(g.from)].push_back(g.to);
    adj[static_cast<std::size_t>(g.to)].push_back(g.from);
  }
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (int w : adj[static_cast<std::size_t>(v)]) {
      if (dist[static_cast<std::size_t>(w)] < 0) {
        dist[static_cast<std::size_t>(w)] = dist[static_cast<std::size_t>(v)] + 1;
        queue.push_back(w);
      }
    }
  }
  int best = 0;
  for (std::size_t i = 1; i < nd; ++i) {
    const auto b = static_cast<std::size_t>(best);
    if (dist[i] > dist[b] || (dist[i] == dist[b] && m.discs[i].inertia > m.discs[b].inertia)) {
      best = static_cast<int>(i);
    }
  }
  m.load_disc = best;
}

/// The propeller dampings that follow the load line (DiscSpec::propeller_damping,
/// models/load_line.hpp): on the load disc of an engine with a load line.
void add_load_line_damping(Model& m, const Scenario& sc, const std::string& file) {
  for (std::size_t i = 0; i < sc.discs.size(); ++i) {
    if (!sc.discs[i].propeller_damping) continue;
    const std::string path = disc_path(i) + "/propeller_damping";
    if (!sc.engine || !sc.engine->load_line) {
      throw InputError(file, path, "an engine with engine.load_line",
                       sc.engine ? "an engine without load_line" : "no engine",
                       "c(n) = factor·Q(n)/ω(n) follows the load line's mean torque Q(n)");
    }
    if (static_cast<int>(i) != m.load_disc) {
      throw InputError(
          file, path,
          fmt::format("the load disc \"{}\" (operating.load_disc, default the disc farthest "
                      "from the engine)",
                      m.discs[static_cast<std::size_t>(m.load_disc)].id),
          fmt::format("disc \"{}\"", m.discs[i].id),
          "the load line's mean torque is absorbed at the load disc");
    }
    const EngineSpec& e = *sc.engine;
    // Q̄_L/p_mi = Σ_cyl |s_j|·V_s/Θ / |s_L| (models/load_line.hpp).
    const double swept = 0.25 * units::kPi * e.bore * e.bore * e.stroke;
    const double cycle = e.cycle == EngineCycle::kFourStroke ? 4.0 * units::kPi : 2.0 * units::kPi;
    double throws = 0.0;
    for (const CylinderData& c : m.cylinders) {
      throws += std::abs(m.stations[static_cast<std::size_t>(
                                        m.throw_discs[static_cast<std::size_t>(c.throw_index)])]
                             .speed_factor);
    }
    const Station& st = m.stations[i];
    LoadLineDamping d;
    d.disc = static_cast<int>(i);
    d.dof = st.dof;
    d.dof_factor_squared = st.dof_factor * st.dof_factor;
    d.factor = sc.discs[i].propeller_damping->factor;
    d.speed_factor = std::abs(st.speed_factor);
    d.torque_per_pressure = throws * swept / cycle / d.speed_factor;
    m.load_line_damping.push_back(d);
    // An explicit 0 so that the pattern of `damping` holds the entry damping_at() adds to.
    m.damping.coeffRef(d.dof, d.dof) += 0.0;
  }
  m.damping.makeCompressed();
}

/// Checks the initial state (m.initial) against the reduced coordinates.
void check_initial_state(const Model& m, const Scenario& sc) {
  if (!m.initial) return;
  // Discs that turn together through gears share one coordinate: their initial values must be
  // the same coordinate value (θ_disc / f_disc).
  for (const auto& [key, given] :
       {std::pair{"angles_rad", &m.initial->angle}, std::pair{"speeds_rad_s", &m.initial->speed}}) {
    std::map<int, std::pair<std::string, double>> seen;  // dof → (disc, coordinate value)
    for (const auto& [id, value] : *given) {
      const Station& st = m.stations[static_cast<std::size_t>(m.disc_index(id))];
      const double q = value / st.dof_factor;
      const auto [it, fresh] = seen.emplace(st.dof, std::pair{id, q});
      if (!fresh && std::abs(q - it->second.second) > 1e-12 * std::abs(q)) {
        const std::string& other = it->second.first;
        throw InputError(
            sc.source_file, json::child_path(json::child_path("/initial", key), id),
            fmt::format("{:.9g} (\"{}\" turns with \"{}\" through gears: its "
                        "value {:.9g} times their speed ratio)",
                        it->second.second * st.dof_factor, id, other, given->at(other)),
            fmt::format("{:.9g}", value));
      }
    }
  }
}

}  // namespace

Model build_model(const Scenario& sc) {
  Model m;
  m.name = sc.name;
  m.source_file = sc.source_file;
  m.description = sc.description;
  const std::string& file = sc.source_file;
  const DiscIndex disc_of = index_discs(sc);

  add_discs(m, sc, disc_of);
  if (sc.generator) {  // the electromagnetic spring and damper (models/generator.hpp)
    DiscData& g = m.discs[static_cast<std::size_t>(disc_of.at(sc.generator->disc))];
    g.electromagnetic_stiffness = sc.generator->electromagnetic_stiffness;
    g.electromagnetic_damping = sc.generator->electromagnetic_damping;
  }
  add_shafts_and_gears(m, sc, disc_of);
  add_stations_and_elements(m, sc);
  choose_reference_disc(m, sc, disc_of);
  assign_speed_factors(m, file);
  assign_reduced_coordinates(m, file);
  assemble_matrices(m);
  classify_massless_dofs(m, file);
  count_rigid_body_modes(m);
  choose_load_disc(m, sc, disc_of);
  add_load_line_damping(m, sc, file);

  m.modal_damping_ratios = sc.modal_damping_ratio;
  m.engine = sc.engine;
  m.excitations = sc.excitations;
  m.events = sc.events;
  m.initial = sc.initial;
  m.governor = sc.governor;
  m.ice = sc.ice;
  m.clutches = sc.clutches;
  check_initial_state(m, sc);
  return m;
}

}  // namespace torsim::models
