// Point cloud model: per link, point masses at positions the user gives in the link frame L_i
// (option points=FILE, format in points_file.hpp and docs/plugins.md). The design variables are the
// masses, k_i per link. The start point is the least-norm equimomental solution: of all masses m
// with A m = phi (A the 10 x k matrix of the points' unit parameters, phi the link's ten inertial
// parameters), the one of least |m|, from a complete orthogonal decomposition of A. When A m = phi
// has no solution (rank A < 10 and phi outside its range, e.g. all points on one line) the link
// cannot be represented and the error names it, with the rank and the residual.
#include "point_set.hpp"
#include "points_file.hpp"

namespace {

class CloudModel final : public cfw::point_set::PointSetModel {
 public:
  explicit CloudModel(const cfw::Options& options) : PointSetModel("cloud", options), file_(read(options)) {}

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    std::vector<cfw::OptionSpec> options{
        {"points", OptionType::text, "",
         "YAML file of each link's point positions in its frame L_i, m (required; format in docs/plugins.md, Models)", {},
         {}, cfw::FileRole::input}};
    for (auto& spec : cfw::point_set::mass_options()) options.push_back(spec);
    return {cfw::PluginKind::model, "cloud", "1.0.0",
            "point masses at user-given positions per link (points=FILE); starts from the least-norm equimomental masses",
            options, ""};
  }

 private:
  static cfw::point_set::PointsFile read(const cfw::Options& options) {
    if (options.text("points").empty())
      throw cfw::OptionError("model cloud: option points is required: a YAML file of each link's point positions "
                             "(--model-opt points=FILE)");
    return cfw::point_set::read_points_file("cloud", options.text("points"));
  }

  std::vector<std::vector<cfw::Vector3>> positions(const cfw::Robot& robot) override {
    file_.check_against(robot, "cloud");
    std::vector<std::vector<cfw::Vector3>> points;
    for (const auto& entry : file_.links) points.push_back(entry.points);
    return points;
  }

  std::string describe_points(cfw::Index link) const override {
    return fmt::format("its {} points ({})", file_.links.at(static_cast<std::size_t>(link)).points.size(),
                       file_.where(link));
  }

  cfw::point_set::PointsFile file_;
};

}  // namespace

CFW_EXPORT_MODEL(CloudModel)
