#include "bench/cluster.hpp"

#include "exit_codes.hpp"

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <fmt/format.h>

#ifdef CFW_WITH_MPI
#include <mpi.h>
#endif

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace cfw::bench {

namespace fs = std::filesystem;

namespace {

#ifdef CFW_WITH_MPI
// Started by mpirun (Open MPI, MPICH/Hydra, PMIx launchers)?
bool launched_by_mpi() {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(variable) != nullptr) return true;
  return false;
}
#endif

// FNV-1a over what a rank read, to tell whether two ranks read the same (a consistency check
// between ranks of one run, not a defence against anyone).
class Fingerprint {
 public:
  void add(const std::string& bytes) {
    for (const unsigned char c : std::to_string(bytes.size()) + ":" + bytes) value_ = (value_ ^ c) * 1099511628211ull;
  }
  void add_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream contents;
    contents << in.rdbuf();
    add(in ? contents.str() : "(unreadable)");
  }
  void add_matrix(const Matrix& m) {
    add(std::string(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double)));
  }
  std::uint64_t value() const { return value_; }

 private:
  std::uint64_t value_ = 14695981039346656037ull;
};

// The case file, the robot and trajectory files it names, the samples loaded (which include what
// task sets and CSV files hold) and every file an option names (points=FILE, mounts=FILE).
std::uint64_t case_set_fingerprint(const Plan& plan) {
  Fingerprint f;
  f.add_file(plan.file);
  for (const Case& c : plan.cases) {
    for (const std::string& file : {c.robot_file, c.trajectory_file})
      if (!file.empty()) f.add_file(file);
    const Trajectory& t = c.request.trajectory;
    f.add_matrix(t.time);
    for (const Matrix* m : {&t.q, &t.qd, &t.qdd}) f.add_matrix(*m);
    for (const OptionAssignments* options : {&c.request.model_options, &c.request.objective_options})
      for (const auto& [key, value] : *options) {
        std::error_code error;
        f.add(key + "=" + value);
        if (fs::is_regular_file(value, error)) f.add_file(value);
      }
  }
  return f.value();
}

// Each plugin the plan uses: its name, version and file contents.
std::uint64_t plugin_set_fingerprint(const Plan& plan, const PluginRegistry& registry) {
  std::set<std::pair<PluginKind, std::string>> used;
  for (const Case& c : plan.cases) {
    used.emplace(PluginKind::model, c.model);
    used.emplace(PluginKind::objective, c.objective);
  }
  for (const SolverSpec& s : plan.solvers) used.emplace(PluginKind::solver, s.plugin);
  Fingerprint f;
  for (const auto& [kind, name] : used) {
    const PluginEntry entry = registry.find(kind, name);
    f.add(to_string(kind) + " " + name + " " + entry.info.version);
    f.add_file(entry.file);
  }
  return f.value();
}

}  // namespace

int launcher_size() {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* value = std::getenv(variable)) return std::max(1, std::atoi(value));
  return 1;
}

Cluster::Cluster() {
#ifdef CFW_WITH_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);  // MPI calls from the main thread only
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &node_size_);
  MPI_Comm_free(&node);
#else
  if (launcher_size() > 1)
    throw InputError(fmt::format(
        "started by mpirun with {} processes, but this cfw was built without MPI (CFW_WITH_MPI=OFF): every process "
        "would run the whole bench; rebuild with libopenmpi-dev installed, or run cfw bench without mpirun",
        launcher_size()));
#endif
}

Cluster::~Cluster() {
#ifdef CFW_WITH_MPI
  if (active_) MPI_Finalize();
#endif
}

std::vector<int> Cluster::all_gather(int value) const {
  std::vector<int> values(static_cast<std::size_t>(size_), value);
#ifdef CFW_WITH_MPI
  if (active_) MPI_Allgather(&value, 1, MPI_INT, values.data(), 1, MPI_INT, MPI_COMM_WORLD);
#endif
  return values;
}

int Cluster::broadcast(int value) const {
#ifdef CFW_WITH_MPI
  if (active_) MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  return value;
}

std::uint64_t Cluster::broadcast(std::uint64_t value) const {
#ifdef CFW_WITH_MPI
  if (active_) MPI_Bcast(&value, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
#endif
  return value;
}

std::vector<std::string> Cluster::gather(const std::string& mine) const {
#ifdef CFW_WITH_MPI
  if (active_) {
    int length = static_cast<int>(mine.size());
    std::vector<int> lengths(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
    MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    long total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += lengths[static_cast<std::size_t>(r)];
    }
    if (total > std::numeric_limits<int>::max()) throw Error("cfw bench: results too large to gather over MPI");
    std::string all(rank_ == 0 ? static_cast<std::size_t>(total) : 0, '\0');
    MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0,
                MPI_COMM_WORLD);
    std::vector<std::string> parts;
    if (rank_ == 0)
      for (int r = 0; r < size_; ++r)
        parts.push_back(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                                   static_cast<std::size_t>(lengths[static_cast<std::size_t>(r)])));
    return parts;
  }
#endif
  return {mine};
}

int agree(const Cluster& cluster, const std::exception_ptr& failure) {
  const int code = failure ? cli::exit_code(failure) : cli::exit_success;
  const std::vector<int> codes = cluster.all_gather(code);
  const auto first = std::find_if(codes.begin(), codes.end(), [](int c) { return c != cli::exit_success; });
  if (first == codes.end()) return cli::exit_success;
  const int failing = static_cast<int>(first - codes.begin());
  if (failing == cluster.rank()) {
    if (cluster.rank() == 0) std::rethrow_exception(failure);
    std::fputs(cli::error_line(failure).c_str(), stderr);
  }
  return *first;
}

std::exception_ptr same_inputs_as_root(const Cluster& cluster, const Plan& plan, const PluginRegistry& registry) {
  if (cluster.size() == 1) return nullptr;
  const char* const what[] = {"case set (the case file, and the robot, trajectory and option files it names)",
                              "plugin set (the plugin files the cases use)"};
  std::uint64_t mine[] = {0, 0};
  std::exception_ptr failure;
  try {
    mine[0] = case_set_fingerprint(plan);
    mine[1] = plugin_set_fingerprint(plan, registry);
  } catch (...) {
    failure = std::current_exception();
  }
  for (int k = 0; k < 2; ++k)  // every rank takes part in both broadcasts, failed or not
    if (cluster.broadcast(mine[k]) != mine[k] && !failure)
      failure = std::make_exception_ptr(InputError(fmt::format(
          "cfw bench under MPI: rank {} of {} read another {} than rank 0: every rank must read the same files",
          cluster.rank(), cluster.size(), what[k])));
  return failure;
}

}  // namespace cfw::bench
