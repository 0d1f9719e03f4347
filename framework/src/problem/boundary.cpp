// The kernel's boundary with plugins (cfw/boundary.hpp).
#include <cfw/boundary.hpp>
#include <cfw/io.hpp>

#include <fmt/format.h>

#include <cxxabi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <typeinfo>

namespace cfw {

namespace {
std::mutex running_mutex;
std::vector<const RunningCall*> running;  // in start order
}  // namespace

std::string plugin_label(PluginKind kind, const std::string& name, const std::string& file) {
  return to_string(kind) + " " + name + (file.empty() ? "" : " (" + file + ")");
}

std::string exception_type(const std::exception& error) {
  const char* mangled = typeid(error).name();
  int status = 0;
  const std::unique_ptr<char, void (*)(void*)> demangled(abi::__cxa_demangle(mangled, nullptr, nullptr, &status),
                                                         std::free);
  return status == 0 && demangled ? demangled.get() : mangled;
}

RunningCall::RunningCall(const std::string& plugin, const char* call) : plugin(plugin), call(call) {
  const std::lock_guard lock(running_mutex);
  running.push_back(this);
}

RunningCall::~RunningCall() {
  const std::lock_guard lock(running_mutex);
  running.erase(std::find(running.rbegin(), running.rend(), this).base() - 1);
}

std::vector<std::string> running_plugin_calls() {
  const auto now = std::chrono::steady_clock::now();
  const std::lock_guard lock(running_mutex);
  std::vector<std::string> calls;
  for (const RunningCall* call : running)
    calls.push_back(fmt::format("{}: {} (running for {:.1f} s)", call->plugin, call->call,
                                std::chrono::duration<double>(now - call->start).count()));
  return calls;
}

std::chrono::steady_clock::time_point deadline_after(std::chrono::steady_clock::time_point start, double seconds) {
  using Clock = std::chrono::steady_clock;
  if (!(seconds < kUnlimitedSeconds) || start == Clock::time_point::max()) return Clock::time_point::max();
  const auto duration = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::max(seconds, 0.0)));
  return start > Clock::time_point::max() - duration ? Clock::time_point::max() : start + duration;
}

Watchdog::Watchdog(double seconds, int exit_code, std::string what) {
  const auto deadline = deadline_after(std::chrono::steady_clock::now(), seconds);
  thread_ = std::thread([this, deadline, exit_code, what = std::move(what)] {
    std::unique_lock lock(mutex_);
    const auto disarmed = [this] { return done_; };
    if (deadline == std::chrono::steady_clock::time_point::max()) return disarmed_.wait(lock, disarmed);
    if (disarmed_.wait_until(lock, deadline, disarmed)) return;
    std::string message = "error: " + what + "\n";
    const std::vector<std::string> calls = running_plugin_calls();
    if (calls.empty()) message += "  no plugin call is running (the kernel itself is slow)\n";
    for (const std::string& call : calls) message += "  still running: " + call + "\n";
    message += "no output written\n";
    std::fputs(message.c_str(), stderr);
    std::fflush(stderr);
    remove_temporaries();   // the outputs' temporaries, prepared before the solve
    std::_Exit(exit_code);  // the stuck call cannot be interrupted; nothing has been written yet
  });
}

Watchdog::~Watchdog() {
  {
    const std::lock_guard lock(mutex_);
    done_ = true;
  }
  disarmed_.notify_one();
  thread_.join();
}

}  // namespace cfw
