// Model "scaled_links" (SDK example): one design variable per link, a factor s_i that scales all
// ten of the link's original inertial parameters,
//     phi_i(s) = s_i * phi_i^0,        min_scale <= s_i <= max_scale,
// i.e. the link made denser or lighter as it is: the mass and the inertia scale, the centre of
// mass stays. Every design with s_i > 0 is a real body, so every optimum is realizable. The start
// s = 1 is the robot as given. There are no linear constraints, so solvers that take bounds only
// (e.g. the gradient_descent example) take this model.
//
// | option    | type | default | meaning                          |
// |-----------|------|---------|----------------------------------|
// | min_scale | real | 0.5     | lower bound of every s_i (> 0)   |
// | max_scale | real | 2       | upper bound of every s_i (>= min)|
#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <string>

namespace {

class ScaledLinks final : public cfw::Model {
 public:
  explicit ScaledLinks(const cfw::Options& options)
      : min_scale_(options.real("min_scale")), max_scale_(options.real("max_scale")) {
    if (!(min_scale_ > 0 && min_scale_ <= max_scale_))
      throw cfw::OptionError("model scaled_links: need 0 < min_scale <= max_scale, got min_scale=" +
                             options.text("min_scale") + ", max_scale=" + options.text("max_scale"));
  }

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::model,
            "scaled_links",
            "1.0.0",
            "one factor per link scaling its original mass, first moment and inertia (COM kept)",
            {{"min_scale", OptionType::real, "0.5", "lower bound of every link's scale factor (> 0)", {}},
             {"max_scale", OptionType::real, "2", "upper bound of every link's scale factor (>= min_scale)", {}}},
            ""};
  }

  cfw::Parametrisation parametrise(const cfw::Robot& robot) override {
    const cfw::Index n = robot.joint_count();
    const cfw::Vector original = robot.inertial_parameters();
    cfw::Parametrisation p;
    // phi = map * s: column i holds link i's original parameters in its ten rows.
    cfw::Matrix map = cfw::Matrix::Zero(n * cfw::kLinkParameters, n);
    for (cfw::Index i = 0; i < n; ++i)
      map.block(i * cfw::kLinkParameters, i, cfw::kLinkParameters, 1) =
          original.segment(i * cfw::kLinkParameters, cfw::kLinkParameters);
    p.map = map.sparseView();
    p.offset = cfw::Vector::Zero(n * cfw::kLinkParameters);
    p.lower = cfw::Vector::Constant(n, min_scale_);
    p.upper = cfw::Vector::Constant(n, max_scale_);
    p.linear.matrix = cfw::Matrix(0, n);  // no linear constraints: zero rows, one column per variable
    p.start = cfw::Vector::Ones(n);
    for (const cfw::Link& link : robot.links) p.variable_names.push_back(link.name + ".scale");
    return p;
  }

  // Not a point-mass model.
  std::vector<cfw::PointMass> point_masses(const cfw::VectorRef&, cfw::Index) const override { return {}; }

 private:
  double min_scale_, max_scale_;
};

}  // namespace

CFW_EXPORT_MODEL(ScaledLinks)
