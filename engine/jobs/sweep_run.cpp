#include "engine/jobs/sweep_run.hpp"
#include "engine/jobs/transient_cases.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/analysis/frequency/analyses.hpp"
#include "engine/assessment/assessment.hpp"
#include "engine/jobs/interrupt.hpp"
#include "engine/jobs/load_case.hpp"
#include "engine/jobs/run_job.hpp"
#include "excitation/engine_excitation.hpp"
#include "models/core/errors.hpp"

namespace torsim::engine {

namespace fs = std::filesystem;

namespace {

/// First line of a checkpoint file.
constexpr const char* kCheckpointMagic = "torsim-sweep-checkpoint 1";
/// Record marker in the checkpoint.
constexpr char kRecordMarker = 'R';

// ---- binary records ----

void put_u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s += static_cast<char>((v >> (8 * i)) & 0xffU);
}
void put_f64(std::string& s, double v) {
  put_u64(s, std::bit_cast<std::uint64_t>(v));
}
void put_str(std::string& s, const std::string& v) {
  put_u64(s, v.size());
  s += v;
}

struct Reader {
  const std::string& s;
  std::size_t at = 0;
  bool ok = true;
  std::uint64_t u64() {
    if (at + 8 > s.size()) {
      ok = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<std::uint64_t>(
               static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]))
           << (8 * i);
    at += 8;
    return v;
  }
  double f64() { return std::bit_cast<double>(u64()); }
  std::string str() {
    const std::uint64_t n = u64();
    if (!ok || n > s.size() - at) {
      ok = false;
      return {};
    }
    std::string v = s.substr(at, n);
    at += n;
    return v;
  }
  /// A count of items of at least `item_bytes` bytes each that the rest can hold.
  std::size_t count(std::size_t item_bytes) {
    const std::uint64_t n = u64();
    if (!ok || n > (s.size() - at) / item_bytes) {
      ok = false;
      return 0;
    }
    return static_cast<std::size_t>(n);
  }
};

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace

bool CaseResult::pass() const {
  return std::all_of(checks.begin(), checks.end(), [](const CaseCheck& c) { return c.pass; });
}

double CaseResult::worst_ratio() const {
  double w = 0;
  for (const CaseCheck& c : checks) w = std::max(w, c.worst_ratio);
  return w;
}

std::string serialize_case(const CaseResult& r) {
  std::string s;
  put_u64(s, r.index);
  put_u64(s, r.checks.size());
  for (const CaseCheck& c : r.checks) {
    put_str(s, c.kind);
    put_str(s, c.element);
    put_f64(s, c.worst_ratio);
    put_f64(s, c.at_speed);
    put_u64(s, c.pass ? 1 : 0);
  }
  for (const auto* curves : {&r.torque, &r.stress}) {
    put_u64(s, curves->size());
    for (const std::vector<double>& v : *curves) {
      put_u64(s, v.size());
      for (double x : v) put_f64(s, x);
    }
  }
  return s;
}

bool deserialize_case(const std::string& bytes, CaseResult& r) {
  Reader in{bytes};
  r = CaseResult{};
  r.index = static_cast<std::size_t>(in.u64());
  const std::size_t nc = in.count(40);
  for (std::size_t i = 0; in.ok && i < nc; ++i) {
    CaseCheck c;
    c.kind = in.str();
    c.element = in.str();
    c.worst_ratio = in.f64();
    c.at_speed = in.f64();
    c.pass = in.u64() != 0;
    r.checks.push_back(std::move(c));
  }
  for (auto* curves : {&r.torque, &r.stress}) {
    const std::size_t n = in.count(8);
    for (std::size_t i = 0; in.ok && i < n; ++i) {
      const std::size_t m = in.count(8);
      std::vector<double> v;
      v.reserve(m);
      for (std::size_t k = 0; in.ok && k < m; ++k) v.push_back(in.f64());
      curves->push_back(std::move(v));
    }
  }
  return in.ok && in.at == bytes.size();
}

SweepLayout sweep_layout(const SweepCaseModel& base_case) {
  const models::Model& base = base_case.model;
  const models::LimitsSpec& limits = base_case.study.limits;
  SweepLayout l;
  l.speeds = default_speed_grid(base_case.study, "sweep").speeds();
  l.rated_speed = rated_speed(base_case.study, "sweep");
  for (const models::ShaftData& s : base.shafts) l.shafts.push_back(s.id);
  const auto limited = [&](std::size_t s) {
    const auto it = limits.shafts.find(base.shafts[s].id);
    return it != limits.shafts.end() && (it->second.diameter > 0 || base.shafts[s].has_geometry())
               ? &it->second
               : nullptr;
  };
  for (std::size_t s = 0; s < base.shafts.size(); ++s) {
    if (const models::ShaftLimit* lim = limited(s)) {
      l.stress_shafts.push_back(s);
      l.stress_section.push_back(sweep_section(base, static_cast<int>(s), *lim));
    }
  }
  for (std::size_t s = 0; s < base.shafts.size(); ++s) {
    if (limited(s) == nullptr && base.shafts[s].has_geometry()) {
      l.stress_shafts.push_back(s);
      l.stress_section.push_back({"largest over the sections", 0, 0, -2});
    }
  }
  return l;
}

StressSection sweep_section(const models::Model& model, int shaft,
                            const models::ShaftLimit& limit) {
  if (limit.diameter > 0) return limit_section(limit.diameter, limit.inner_diameter);
  const std::vector<StressSection> sections = stress_sections(model, shaft);
  const auto weight = [&](const StressSection& x) {
    const double w = section_modulus(x.outer_diameter, x.inner_diameter);
    return limit.rule == models::ShaftRule::kIacsM68 ? w * m68_size_factor(x.outer_diameter) : w;
  };
  return *std::min_element(
      sections.begin(), sections.end(),
      [&](const StressSection& a, const StressSection& b) { return weight(a) < weight(b); });
}

CaseResult compute_case(const SweepPlan& plan, const SweepLayout& layout, std::size_t index) {
  const SweepCase c = sweep_case(plan, index);
  const SweepCaseModel loaded = sweep_case_model(plan, c);
  std::optional<std::vector<int>> misfiring;
  if (c.misfire_cylinder > 0) misfiring = std::vector<int>{c.misfire_cylinder};
  const std::vector<double>& speeds = layout.speeds;
  // One thread per case: the cases are the parallel tasks. Assessed as `torsim run` assesses
  // its cases (engine/jobs/load_case.hpp), a misfire case against the misfire limits.
  const LoadCaseResult lc = compute_load_case(loaded.model, loaded.study, speeds, misfiring, 1);
  const ForcedResult& forced = lc.forced;
  const Assessment& a = lc.assessment;

  CaseResult r;
  r.index = index;
  for (const Check& k : a.checks) {
    r.checks.push_back({k.kind, k.element, k.worst_ratio, k.at_speed, k.pass});
  }
  if (plan.transient_cases) {
    // The scenario's transient cases on this worker (engine/jobs/transient_cases.hpp), their
    // checks named "CASE/SHAFT".
    for (const models::TransientCaseSpec& tc : loaded.study.analyses.transient_cases) {
      const TransientCaseResult t = run_transient_case(loaded.model, loaded.study, tc);
      for (const Check& k : t.assessment.checks) {
        r.checks.push_back({k.kind, tc.name + "/" + k.element, k.worst_ratio, k.at_speed, k.pass});
      }
    }
  }
  for (const ShaftResponse& s : forced.shafts) r.torque.push_back(to_vector(s.vibratory_torque));
  for (std::size_t k = 0; k < layout.stress_shafts.size(); ++k) {
    const std::size_t s = layout.stress_shafts[k];
    const StressSection& where = layout.stress_section[k];
    if (where.section == -2) {
      r.stress.push_back(to_vector(forced.shafts[s].stress));
      continue;
    }
    // The stress of the shown section: its torque (the limit's diameter: the shaft's torque).
    const Eigen::VectorXd& torque =
        where.section >= 0 ? Eigen::VectorXd(forced.shafts[s].section_torque.col(where.section))
                           : forced.shafts[s].vibratory_torque;
    std::vector<double> tau;
    for (Eigen::Index v = 0; v < torque.size(); ++v)
      tau.push_back(nominal_shear_stress(torque[v], where.outer_diameter, where.inner_diameter));
    r.stress.push_back(std::move(tau));
  }
  return r;
}

// ---- store and checkpoint ----

SweepStore::SweepStore(const SweepPlan& plan, const std::string& out_dir, bool fresh) {
  results_.resize(plan.case_count());
  const std::string path = (fs::path(out_dir) / "sweep.checkpoint").string();
  const std::string header =
      fmt::format("{} {} {}\n", kCheckpointMagic, plan.hash, plan.case_count());
  std::string text;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char buf[65536];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
  }
  std::size_t valid = 0;  // bytes of the file that hold whole records of this sweep
  if (!text.empty()) {
    if (text.compare(0, header.size(), header) != 0) {
      const std::size_t eol = text.find('\n');
      const std::string found = text.substr(0, std::min<std::size_t>(eol, 80));
      if (!fresh) {
        throw InputError(path, "",
                         fmt::format("the checkpoint of this sweep (\"{}\")",
                                     header.substr(0, header.size() - 1)),
                         fmt::format("\"{}\", the checkpoint of another sweep or version", found),
                         "use another --out directory, or --fresh to discard it");
      }
      notes.push_back("the checkpoint of another sweep was discarded (--fresh)");
    } else {
      valid = header.size();
      std::size_t at = valid;
      // Record: 'R', u64 length, payload, u64 FNV-1a of the payload.
      while (at + 17 <= text.size() && text[at] == kRecordMarker) {
        Reader len{text, at + 1};
        const std::uint64_t n = len.u64();
        if (n > text.size() - at - 17) break;
        const std::string payload = text.substr(at + 9, n);
        Reader sum{text, at + 9 + n};
        if (sum.u64() != fnv1a64(payload)) break;
        CaseResult r;
        if (!deserialize_case(payload, r) || r.index >= results_.size()) break;
        if (!results_[r.index]) {
          results_[r.index] = std::move(r);
          ++resumed_;
        }
        at += 17 + n;
        valid = at;
      }
      if (valid < text.size()) {
        notes.push_back(
            fmt::format("the checkpoint ended in an incomplete record ({} bytes dropped)",
                        text.size() - valid));
      }
    }
  }
  if (valid == 0) {
    file_ = std::fopen(path.c_str(), "wb");
    if (file_) std::fwrite(header.data(), 1, header.size(), file_);
  } else {
    std::error_code ec;
    fs::resize_file(path, valid, ec);  // drop a record cut short by a kill
    file_ = ec ? nullptr : std::fopen(path.c_str(), "ab");
  }
  if (!file_ || std::fflush(file_) != 0) {
    throw InputError(path, "", "a writable checkpoint file", "it cannot be written",
                     "check the --out directory and the free disk space");
  }
}

SweepStore::~SweepStore() {
  if (file_) std::fclose(file_);
}

bool SweepStore::done(std::size_t index) const {
  const std::lock_guard lock(mutex_);
  return results_[index].has_value();
}

std::size_t SweepStore::finished() const {
  const std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(
      std::count_if(results_.begin(), results_.end(), [](const auto& r) { return r.has_value(); }));
}

void SweepStore::append(std::size_t index, const std::string& bytes) {
  std::string rec(1, kRecordMarker);
  put_u64(rec, bytes.size());
  rec += bytes;
  put_u64(rec, fnv1a64(bytes));
  if (std::fwrite(rec.data(), 1, rec.size(), file_) != rec.size() || std::fflush(file_) != 0) {
    throw InputError("sweep.checkpoint", "", "a writable checkpoint file",
                     fmt::format("a write error at case {}", index), "check the free disk space");
  }
}

void SweepStore::add(CaseResult r) {
  const std::string bytes = serialize_case(r);
  const std::lock_guard lock(mutex_);
  append(r.index, bytes);
  const std::size_t i = r.index;
  results_[i] = std::move(r);
}

void SweepStore::add_serialized(std::size_t index, const std::string& bytes) {
  CaseResult r;
  if (!deserialize_case(bytes, r) || r.index != index || index >= results_.size()) {
    throw NumericalError(fmt::format("sweep: the result message of case {} is damaged", index));
  }
  const std::lock_guard lock(mutex_);
  append(index, bytes);
  results_[index] = std::move(r);
}

// ---- dispenser ----

CaseDispenser::CaseDispenser(const SweepStore& store, std::size_t cases, std::size_t stop_after)
    : store_(store), cases_(cases), stop_after_(stop_after) {}

std::optional<std::size_t> CaseDispenser::next() {
  const std::lock_guard lock(mutex_);
  if (failed_index_ || interrupt_signal() != 0) return std::nullopt;
  if (stop_after_ > 0 && computed_ >= stop_after_) return std::nullopt;
  while (next_ < cases_ && store_.done(next_)) ++next_;
  if (next_ >= cases_) return std::nullopt;
  return next_++;
}

void CaseDispenser::finished() {
  const std::lock_guard lock(mutex_);
  ++computed_;
}

void CaseDispenser::fail(std::size_t index, bool input, const std::string& what) {
  const std::lock_guard lock(mutex_);
  if (!failed_index_ || index < *failed_index_) {
    failed_index_ = index;
    failure_input_ = input;
    failure_ = what;
  }
}

bool CaseDispenser::failure_is_input() const {
  const std::lock_guard lock(mutex_);
  return failure_input_;
}

bool CaseDispenser::failed() const {
  const std::lock_guard lock(mutex_);
  return failed_index_.has_value();
}

std::string CaseDispenser::failure() const {
  const std::lock_guard lock(mutex_);
  return failure_;
}

std::size_t CaseDispenser::computed() const {
  const std::lock_guard lock(mutex_);
  return computed_;
}

bool CaseDispenser::stopped_by_hook() const {
  const std::lock_guard lock(mutex_);
  return stop_after_ > 0 && computed_ >= stop_after_;
}

// ---- the run ----

void prepare_sweep_dir(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw InputError(out_dir, "", "a directory for the results (--out)",
                     ec ? ec.message() : "not a directory");
  }
  // A sweep.json in DIR must belong to this run.
  fs::remove(fs::path(out_dir) / "sweep.json", ec);
}

namespace {

void write_incomplete(const SweepPlan& plan, const SweepStore& store, const std::string& dir,
                      const std::string& why) {
  nlohmann::ordered_json j;
  j["torsim_sweep"] = 1;
  j["name"] = plan.name;
  j["sweep"] = plan.file;
  j["scenario"] = plan.scenario_file;
  j["hash"] = plan.hash;
  j["complete"] = false;
  j["cases"] = plan.case_count();
  j["finished_cases"] = store.finished();
  j["stopped"] = why;
  write_file_atomically((fs::path(dir) / "sweep.json").string(), j.dump(1) + "\n");
}

}  // namespace

SweepRunInfo finish_sweep(const SweepPlan& plan, const SweepLayout& layout, const SweepStore& store,
                          const CaseDispenser& dispenser, const SweepOptions& options) {
  SweepRunInfo info;
  info.cases = plan.case_count();
  info.resumed = store.resumed();
  info.computed = dispenser.computed();
  info.notes = store.notes;
  const std::size_t finished = store.finished();
  if (dispenser.failed()) {
    write_incomplete(plan, store, options.out_dir, dispenser.failure());
    if (dispenser.failure_is_input()) {
      throw InputError(plan.file, "/variations", "cases that the assessment accepts",
                       dispenser.failure());
    }
    throw NumericalError(fmt::format("{} ({} of {} cases finished are kept in {}/sweep.checkpoint)",
                                     dispenser.failure(), finished, info.cases, options.out_dir));
  }
  if (finished < info.cases) {
    const int signal = interrupt_signal();
    const std::string why =
        signal != 0 ? fmt::format("interrupted by signal {}", signal)
                    : fmt::format("stopped after {} cases (test hook)", dispenser.computed());
    write_incomplete(plan, store, options.out_dir, why);
    throw Interrupted(fmt::format(
        "{}: {} of {} cases finished, kept in {}/sweep.checkpoint; the same command again "
        "computes the {} missing ones",
        why, finished, info.cases, options.out_dir, info.cases - finished));
  }
  std::vector<CaseResult> cases;
  cases.reserve(info.cases);
  for (const auto& r : store.results()) cases.push_back(*r);
  for (const CaseResult& r : cases) info.failing += r.pass() ? 0 : 1;
  // Notes of the files only (the checkpoint's notes belong to this run, not to the results).
  std::vector<std::string> file_notes;
  if (!options.write_outputs)
    throw std::logic_error("run_sweep: SweepOptions::write_outputs not set");
  info.files =
      options.write_outputs(plan, layout, cases, options.out_dir, options.plots, file_notes);
  info.notes.insert(info.notes.end(), file_notes.begin(), file_notes.end());
  return info;
}

void compute_cases(const SweepPlan& plan, const SweepLayout& layout, SweepStore& store,
                   CaseDispenser& dispenser, const SweepOptions& options) {
  while (const std::optional<std::size_t> i = dispenser.next()) {
    // A failure is kept with its case (the lowest one wins) and stops the pool; it is
    // reported by finish_sweep after the pool has joined (STYLE.md 9: not caught for good).
    try {
      store.add(compute_case(plan, layout, *i));
      dispenser.finished();
      if (options.progress) options.progress(store.finished(), plan.case_count());
    } catch (const InputError& e) {
      dispenser.fail(*i, true,
                     fmt::format("sweep case {} ({}): {}", *i,
                                 describe_case(plan, sweep_case(plan, *i)), e.what()));
    } catch (const std::exception& e) {
      dispenser.fail(*i, false,
                     fmt::format("sweep case {} ({}): {}", *i,
                                 describe_case(plan, sweep_case(plan, *i)), e.what()));
    }
  }
}

SweepRunInfo run_sweep(const SweepPlan& plan, const SweepOptions& options) {
  validate_sweep_cases(plan);
  const SweepLayout layout = sweep_layout(sweep_case_model(plan, sweep_case(plan, 0)));
  prepare_sweep_dir(options.out_dir);
  SweepStore store(plan, options.out_dir, options.fresh);
  CaseDispenser dispenser(store, plan.case_count(), options.stop_after);
  const int threads =
      std::max(1, options.threads > 0 ? options.threads
                                      : static_cast<int>(std::thread::hardware_concurrency()));
  const auto work = [&] { compute_cases(plan, layout, store, dispenser, options); };
  if (threads == 1) {
    work();
  } else {
    std::vector<std::jthread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  }
  return finish_sweep(plan, layout, store, dispenser, options);
}

}  // namespace torsim::engine
