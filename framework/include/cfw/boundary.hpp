// The kernel's boundary with plugins. Every call the kernel makes into a plugin goes through
// call_plugin, so that whatever the plugin throws becomes a PluginError naming the plugin and the
// call, and so that a call that never returns can be named by the watchdog (docs/errors.md,
// "Misbehaving plugins"). Problem checks the results of the objective's evaluations.
#pragma once

#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace cfw {

// "objective max (/path/cfw_objective_max.so)"; just "objective max" when the file is empty.
std::string plugin_label(PluginKind kind, const std::string& name, const std::string& file = "");

// The demangled dynamic type of an exception, e.g. "std::runtime_error".
std::string exception_type(const std::exception& error);

// Marks one plugin call as running while it lives (thread-safe; for running_plugin_calls).
class RunningCall {
 public:
  RunningCall(const std::string& plugin, const char* call);
  ~RunningCall();
  RunningCall(const RunningCall&) = delete;
  RunningCall& operator=(const RunningCall&) = delete;

  const std::string& plugin;
  const char* const call;
  const std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

// The plugin calls running now, outermost first, e.g. "solver ipopt: solve (running for 3.1 s)".
std::vector<std::string> running_plugin_calls();

// Runs `body`, the call `call` into `plugin` (a plugin_label). What it throws passes unchanged
// when it is an InputError (bad input or options, exit 2), a PluginError (already names its
// plugin, e.g. an objective's fault inside a solver's solve) or TimeLimitReached; anything else
// becomes "<plugin>: <call> threw <type>: <what>".
template <class Body>
decltype(auto) call_plugin(const std::string& plugin, const char* call, Body&& body) {
  const RunningCall running(plugin, call);
  try {
    return body();
  } catch (const InputError&) {
    throw;
  } catch (const PluginError&) {
    throw;
  } catch (const TimeLimitReached&) {
    throw;
  } catch (const std::exception& error) {
    throw PluginError(plugin + ": " + call + " threw " + exception_type(error) + ": " + error.what());
  } catch (...) {
    throw PluginError(plugin + ": " + call + " threw an exception not derived from std::exception");
  }
}

// Time limits at or beyond this many seconds (about 31 years), and infinite ones, mean no limit:
// chrono's integer nanoseconds would overflow a little past 292 years and wrap into the past.
inline constexpr double kUnlimitedSeconds = 1e9;

// `seconds` (> 0) after `start`, saturated at time_point::max() (no deadline) so that no limit,
// however large, overflows. Every conversion of a time limit to a deadline goes through it.
std::chrono::steady_clock::time_point deadline_after(std::chrono::steady_clock::time_point start, double seconds);

// Ends the process with `exit_code` if it is still alive `seconds` after its construction,
// after printing `what` and the plugin calls still running to stderr. For a plugin call that
// never returns: the CLI arms one past --time-limit, before any output is written.
class Watchdog {
 public:
  Watchdog(double seconds, int exit_code, std::string what);
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable disarmed_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace cfw
