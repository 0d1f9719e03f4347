// cfw bench over MPI: the ranks of a run started by mpirun (a single process otherwise), how they
// agree on a phase's outcome, and the check that they all read the same inputs.
#pragma once

#include "bench/plan.hpp"

#include <cstdint>
#include <exception>
#include <string>
#include <vector>

namespace cfw::bench {

// The number of processes the launcher's environment announces (1 when not under mpirun).
int launcher_size();

// The ranks of an MPI run, or a single process. MPI is initialised only under mpirun, so a plain
// `cfw bench` never touches it. Without MPI support, started by mpirun with more than one process
// is an InputError (every process would run the whole bench).
class Cluster {
 public:
  Cluster();
  ~Cluster();
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  int node_size() const { return node_size_; }

  std::vector<int> all_gather(int value) const;
  int broadcast(int value) const;
  std::uint64_t broadcast(std::uint64_t value) const;
  // Every rank's string, on rank 0 (empty elsewhere).
  std::vector<std::string> gather(const std::string& mine) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1, node_size_ = 1;
};

// Every rank reports its outcome of a phase; all continue only if all succeeded. Otherwise the
// lowest failing rank's error is the run's: rank 0 throws it (main prints it), another rank prints
// it itself; every rank returns its exit code (0 when all succeeded).
int agree(const Cluster& cluster, const std::exception_ptr& failure);

// Under MPI every rank must have read the same case set and loaded the same plugins, or the
// gathered results would mix problems: each rank compares its fingerprints with rank 0's.
std::exception_ptr same_inputs_as_root(const Cluster& cluster, const Plan& plan, const PluginRegistry& registry);

}  // namespace cfw::bench
