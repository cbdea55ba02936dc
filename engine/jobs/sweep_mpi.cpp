#include "engine/jobs/sweep_mpi.hpp"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <system_error>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>

#include "models/core/errors.hpp"

#ifdef TORSIM_HAVE_MPI
#include <mpi.h>
#endif

namespace torsim::engine {

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}

void exec_mpi_backend(char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return;
  const std::string backend = (self.parent_path() / "torsim-mpi").string();
  if (::access(backend.c_str(), X_OK) != 0) return;
  ::execv(backend.c_str(), argv);  // returns only on failure
}

#ifndef TORSIM_HAVE_MPI

bool mpi_backend_available() {
  return false;
}

MpiSweepOutcome run_sweep_mpi(const std::string&, const SweepOptions&) {
  throw InputError("command line", "mpirun",
                   "a torsim built with the MPI backend (Debian libopenmpi-dev, cmake "
                   "-DTORSIM_MPI=ON)",
                   "a torsim built without MPI",
                   "run torsim sweep without mpirun (all cores of this machine)");
}

#else

namespace {

// Message tags.
constexpr int kTagRequest = 1;  ///< worker → 0: first request, no payload.
constexpr int kTagResult = 2;   ///< worker → 0: serialize_case bytes; asks for the next case.
constexpr int kTagFailure = 3;  ///< worker → 0: "index\ninput\nmessage"; asks for the next case.
constexpr int kTagAssign = 4;   ///< 0 → worker: u64 case index, kNoCase when there is none.
constexpr unsigned long long kNoCase = std::numeric_limits<unsigned long long>::max();
/// Rank 0 polls for messages (MPI_Iprobe) at this interval instead of a blocking receive,
/// which OpenMPI implements as a busy wait that would take a core from the computing threads.
constexpr auto kPollInterval = std::chrono::microseconds(200);

void check_mpi(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw NumericalError(fmt::format("sweep: {} failed: {}", what,
                                     std::string(text, static_cast<std::size_t>(len))));
  }
}

/// MPI_Init_thread … MPI_Finalize; aborts the job instead when it is left while other ranks
/// may still wait for messages (an exception on rank 0 in the middle of the exchange).
class MpiSession {
 public:
  MpiSession() {
    int provided = 0;
    check_mpi(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiSession() {
    if (!exchange_done_) MPI_Abort(MPI_COMM_WORLD, 3);
    MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  void exchange_done() { exchange_done_ = true; }

 private:
  int rank_ = 0;
  int size_ = 1;
  bool exchange_done_ = false;
};

void send_assign(int to, unsigned long long index) {
  check_mpi(MPI_Send(&index, 1, MPI_UNSIGNED_LONG_LONG, to, kTagAssign, MPI_COMM_WORLD),
            "MPI_Send");
}

void worker(const SweepPlan& plan, const SweepLayout& layout) {
  check_mpi(MPI_Send(nullptr, 0, MPI_BYTE, 0, kTagRequest, MPI_COMM_WORLD), "MPI_Send");
  for (;;) {
    unsigned long long index = 0;
    check_mpi(MPI_Recv(&index, 1, MPI_UNSIGNED_LONG_LONG, 0, kTagAssign, MPI_COMM_WORLD,
                       MPI_STATUS_IGNORE),
              "MPI_Recv");
    if (index == kNoCase) return;
    const auto i = static_cast<std::size_t>(index);
    std::string bytes;
    int tag = kTagResult;
    // The MPI boundary: a failure travels to rank 0 as a message (which reports it as the
    // threaded run does) instead of leaving this rank.
    try {
      bytes = serialize_case(compute_case(plan, layout, i));
    } catch (const InputError& e) {
      tag = kTagFailure;
      bytes = fmt::format("{}\n1\nsweep case {} ({}): {}", i, i,
                          describe_case(plan, sweep_case(plan, i)), e.what());
    } catch (const std::exception& e) {
      tag = kTagFailure;
      bytes = fmt::format("{}\n0\nsweep case {} ({}): {}", i, i,
                          describe_case(plan, sweep_case(plan, i)), e.what());
    }
    check_mpi(
        MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, tag, MPI_COMM_WORLD),
        "MPI_Send");
  }
}

}  // namespace

bool mpi_backend_available() {
  return true;
}

MpiSweepOutcome run_sweep_mpi(const std::string& sweep_file, const SweepOptions& options) {
  MpiSession mpi;
  MpiSweepOutcome out;
  out.root = mpi.rank() == 0;
  out.ranks = mpi.size();

  if (!out.root) {
    int ok = 0;
    MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!ok) {
      mpi.exchange_done();
      return out;  // rank 0 reports the error
    }
    const SweepPlan plan = load_sweep(sweep_file);
    const SweepLayout layout = sweep_layout(sweep_case_model(plan, sweep_case(plan, 0)));
    worker(plan, layout);
    mpi.exchange_done();
    return out;
  }

  // Rank 0: read and validate before the others start; a rejected input stops every rank
  // (the MPI boundary: the error is rethrown after the others were told).
  std::optional<SweepPlan> plan;
  std::optional<SweepLayout> layout;
  std::exception_ptr setup_error;
  try {
    plan.emplace(load_sweep(sweep_file));
    validate_sweep_cases(*plan);
    layout.emplace(sweep_layout(sweep_case_model(*plan, sweep_case(*plan, 0))));
    prepare_sweep_dir(options.out_dir);
  } catch (...) {
    setup_error = std::current_exception();
  }
  int ok = setup_error ? 0 : 1;
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) {
    mpi.exchange_done();
    std::rethrow_exception(setup_error);
  }
  SweepStore store(*plan, options.out_dir, options.fresh);
  CaseDispenser dispenser(store, plan->case_count(), options.stop_after);

  // One computing thread on rank 0; this thread serves the other ranks.
  std::jthread local([&] { compute_cases(*plan, *layout, store, dispenser, options); });

  int active = mpi.size() - 1;
  std::string buffer;
  while (active > 0) {
    int flag = 0;
    MPI_Status status;
    check_mpi(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status),
              "MPI_Iprobe");
    if (!flag) {
      std::this_thread::sleep_for(kPollInterval);
      continue;
    }
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    buffer.assign(static_cast<std::size_t>(count), '\0');
    check_mpi(MPI_Recv(buffer.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG,
                       MPI_COMM_WORLD, MPI_STATUS_IGNORE),
              "MPI_Recv");
    if (status.MPI_TAG == kTagResult) {
      CaseResult r;
      if (!deserialize_case(buffer, r)) {
        throw NumericalError(
            fmt::format("sweep: a damaged result from rank {}", status.MPI_SOURCE));
      }
      store.add_serialized(r.index, buffer);
      dispenser.finished();
      if (options.progress) options.progress(store.finished(), plan->case_count());
    } else if (status.MPI_TAG == kTagFailure) {
      const std::size_t a = buffer.find('\n');
      const std::size_t b = buffer.find('\n', a + 1);
      dispenser.fail(std::stoul(buffer.substr(0, a)), buffer.substr(a + 1, b - a - 1) == "1",
                     buffer.substr(b + 1));
    }
    const std::optional<std::size_t> next = dispenser.next();
    send_assign(status.MPI_SOURCE, next ? static_cast<unsigned long long>(*next) : kNoCase);
    if (!next) --active;
  }
  local.join();
  mpi.exchange_done();
  SweepRunInfo info = finish_sweep(*plan, *layout, store, dispenser, options);
  out.info = std::move(info);
  return out;
}

#endif

}  // namespace torsim::engine
