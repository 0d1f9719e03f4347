// The plugin ABI: every plugin .so exports one C function, cfw_plugin_descriptor, returning a
// descriptor whose leading fields (API version, sizeof, alignof) the loader checks before it
// reads anything else. Host and plugins share one C++ runtime and libcfw.
#pragma once

#include <cfw/model.hpp>
#include <cfw/objective.hpp>
#include <cfw/options.hpp>
#include <cfw/solver.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace cfw {

// The plugin API version. A plugin built against another version is refused by name (exit 3),
// before anything but the descriptor's first three fields is read. Bump it when a plugin built
// against the previous headers would misbehave with this libcfw:
//  - the descriptor: a field added, removed, reordered or retyped, or the handshake changed;
//  - an interface (Model, Objective, ObjectiveFactory, Solver): a virtual function added,
//    removed, reordered or with another signature (the vtable layout is the ABI);
//  - a value type passed across the boundary changes layout: PluginInfo, OptionSpec, Robot,
//    Link, Trajectory, Parametrisation, LinearConstraints, PointMass, NonlinearConstraintBounds,
//    SolverCapabilities, SolverResult, the exceptions, or the Eigen types of types.hpp;
//  - a member function of an opaque type (Options, ReactionModel, Problem: one pointer to state
//    only libcfw sees) is removed or changes signature; what their state holds is no bump;
//  - a contract changes meaning (the order of the ten inertial parameters, frames, what x holds).
// Not a bump: new free functions or headers in libcfw (e.g. conformance.hpp), new plugins, kernel
// internals. Host and plugins share one C++ runtime and libcfw: build plugins with the compiler,
// standard library and Eigen that cfw was built with (docs/sdk.md).
// Version 2: Objective::use_factory and certificate_terms, Solver::capabilities, and Robot/Link with
// joint placements (URDF, modified DH).
// Version 3: Objective::update_working_set (constraint screening), Problem's warm start, time
// limit, fault and best-point members, SolverSummary::working_set_rows.
// Version 4: OptionSpec::file and PluginInfo::native_file_options (files options name), OptionSpec::range
// (declared option ranges), SolverCapabilities::reentrant and shared_state; Link and Robot
// gained the file's joints (FileJoint, limits, mimic) and locked joints; Model::density_field
// (DensityField) for density models; Objective::moment_mode, Model::realizable_variant,
// SolverCapabilities::log_option (the kernel reads no plugin option by name); Solver::solve returns
// a SolverResult (the kernel's SolverSummary adds what it measures); Options, ReactionModel and
// Problem opaque (docs/sdk.md, "ABI"), the regressor and the reduction private to libcfw.
inline constexpr std::uint32_t kPluginApiVersion = 4;

enum class PluginKind : std::uint32_t { model = 1, objective = 2, solver = 3 };
std::string to_string(PluginKind kind);

struct PluginInfo {
  PluginKind kind = PluginKind::model;
  std::string name, version, summary;
  std::vector<OptionSpec> options;
  std::string native_option_prefix;  // e.g. "ipopt": keys "ipopt.*" pass to the back-end
  // Back-end keys (without the prefix) that name files, with their FileRole: "output_file".
  std::vector<std::pair<std::string, FileRole>> native_file_options{};
};

struct PluginDescriptor {
  std::uint32_t api_version;  // must stay the first three fields
  std::uint32_t descriptor_size;
  std::uint32_t descriptor_alignment;
  PluginKind kind;
  PluginInfo (*info)();
  // Exactly one of these is set, matching kind. Each takes validated options.
  Model* (*create_model)(const Options&);
  Objective* (*create_objective)(const Options&);
  Solver* (*create_solver)(const Options&);
};

inline constexpr const char* kDescriptorSymbol = "cfw_plugin_descriptor";

namespace detail {
template <class Interface, class Impl>
Interface* create(const Options& options) {
  return new Impl(options);
}
template <PluginKind Kind, class Impl>
PluginDescriptor make_descriptor() {
  PluginDescriptor d{kPluginApiVersion, sizeof(PluginDescriptor), alignof(PluginDescriptor), Kind,
                     &Impl::info, nullptr, nullptr, nullptr};
  if constexpr (Kind == PluginKind::model) d.create_model = &create<Model, Impl>;
  if constexpr (Kind == PluginKind::objective) d.create_objective = &create<Objective, Impl>;
  if constexpr (Kind == PluginKind::solver) d.create_solver = &create<Solver, Impl>;
  return d;
}
}  // namespace detail

}  // namespace cfw

// Exports a plugin class `Impl` with `static PluginInfo info()` and a constructor taking
// `const cfw::Options&`. Use once per plugin .so.
#define CFW_PLUGIN_EXPORT_AS(KIND, Impl)                                                      \
  extern "C" __attribute__((visibility("default"))) const ::cfw::PluginDescriptor*            \
  cfw_plugin_descriptor() {                                                                    \
    static const ::cfw::PluginDescriptor descriptor =                                          \
        ::cfw::detail::make_descriptor<::cfw::PluginKind::KIND, Impl>();                 \
    return &descriptor;                                                                        \
  }
#define CFW_EXPORT_MODEL(Impl) CFW_PLUGIN_EXPORT_AS(model, Impl)
#define CFW_EXPORT_OBJECTIVE(Impl) CFW_PLUGIN_EXPORT_AS(objective, Impl)
#define CFW_EXPORT_SOLVER(Impl) CFW_PLUGIN_EXPORT_AS(solver, Impl)
