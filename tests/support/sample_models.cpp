#include "tests/support/sample_models.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "models/input/scenario_loader.hpp"

namespace torsim::testing {

models::Scenario scenario_from_json(const std::string& text) {
  return models::parse_scenario(text, "test.json");
}

models::Model model_from_json(const std::string& text) {
  return models::build_model(scenario_from_json(text));
}

models::Study study_from_json(const std::string& text) {
  return models::study_of(scenario_from_json(text));
}

std::string two_disc(double j1, double j2, double k) {
  return fmt::format(R"({{"torsim": 1, "name": "two discs",
    "discs": [{{"id": "a", "inertia": {}}}, {{"id": "b", "inertia": {}}}],
    "shafts": [{{"id": "s", "from": "a", "to": "b", "stiffness": {}}}]}})",
                     j1, j2, k);
}

std::string uniform_chain(int n, double j, double k, bool grounded) {
  std::string discs;
  std::string shafts;
  for (int i = 0; i < n; ++i) {
    discs += fmt::format(R"({}{{"id": "d{}", "inertia": {}}})", i ? ", " : "", i, j);
    if (i > 0) {
      shafts += fmt::format(R"({}{{"id": "s{}", "from": "d{}", "to": "d{}", "stiffness": {}}})",
                            shafts.empty() ? "" : ", ", i, i - 1, i, k);
    }
  }
  if (grounded) {
    shafts += fmt::format(R"({}{{"id": "s0", "from": "d0", "to": "ground", "stiffness": {}}})",
                          shafts.empty() ? "" : ", ", k);
  }
  return fmt::format(R"({{"torsim": 1, "name": "uniform chain", "discs": [{}], "shafts": [{}]}})",
                     discs, shafts);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string source_dir() {
  return TORSIM_SOURCE_DIR;
}

bool have_program(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

std::string torsim_exe() {
  // TORSIM_TEST_EXE points the command-line tests at another build (e.g. main's, to see that a
  // test fails before a fix).
  if (const char* other = std::getenv("TORSIM_TEST_EXE"); other && *other) return other;
  return TORSIM_EXE;
}

CommandResult run_torsim(const std::string& args) {
  const std::string err_file = (std::filesystem::temp_directory_path() /
                                ("torsim_test_stderr_" + std::to_string(::getpid()) + ".txt"))
                                   .string();
  const std::string cmd = torsim_exe() + " " + args + " 2>" + err_file;
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = read_file(err_file);
  std::error_code ec;
  std::filesystem::remove(err_file, ec);
  return r;
}

double one_cylinder_line_shaft_torque(double torque, double omega) {
  const double j1 = 0.5, j2 = 20.0, k = 2e5, c = 50.0;
  const double jr = j1 * j2 / (j1 + j2);
  const std::complex<double> z(k - omega * omega * jr, omega * c);
  return k * (j2 / (j1 + j2)) * torque / std::abs(z);
}

namespace {

/// Writes nothing (run_job_without_files).
class NoFiles : public engine::RunSink {
 public:
  void prepare() override {}
  engine::WrittenFiles write_report(const models::Model&, const models::Study&,
                                    const engine::RunJobResults&) override {
    return {};
  }
  void write_results(const models::Model&, const models::Study&, const engine::RunJobResults&,
                     bool) override {}
};

}  // namespace

engine::RunJobResults run_job_without_files(const std::string& text, bool time_domain) {
  const models::Model m = model_from_json(text);
  const models::Study s = study_from_json(text);
  engine::RunJobOptions o;
  o.time_domain = time_domain;
  o.plots = false;
  o.threads = 1;
  NoFiles sink;
  return engine::run_job(m, s, o, sink);
}

}  // namespace torsim::testing
