// Counterweight model, for an existing robot: the links stay as they are and each link i gets up
// to k_i added point masses w_ij >= 0 at user-given mounting positions p_ij in its frame L_i
// (option mounts=FILE, the point-file format of the cloud model; a link may have none), within an
// added-mass budget B_i (option budget, kg):
//     phi_i = phi_i^original + sum_j w_ij u(p_ij),   0 <= w_ij <= B_i,   sum_j w_ij <= B_i,
// u(p) being a unit point mass's ten parameters. The design variables are the added masses; the
// start point is w = 0, the original robot exactly. Every design is realizable (a rigid body plus
// non-negative point masses), so the model has no nonnegative option.
#include "../cloud/point_set.hpp"
#include "../cloud/points_file.hpp"

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;

class CounterweightModel final : public cfw::Model {
 public:
  explicit CounterweightModel(const cfw::Options& options) : options_(options) {
    if (!options.is_given("budget"))
      throw cfw::OptionError("model counterweight: option budget is required: the added mass allowed per link, kg "
                             "(one value for every link, or one per link: --model-opt budget=2 or budget=0,3,2,0,0,0)");
    if (options.text("mounts").empty())
      throw cfw::OptionError("model counterweight: option mounts is required: a YAML file of each link's mounting "
                             "positions (--model-opt mounts=FILE)");
    file_ = cfw::point_set::read_points_file("counterweight", options.text("mounts"));
  }

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::model,
            "counterweight",
            "1.0.0",
            "the original links plus non-negative point masses at user-given mounting positions, within a per-link "
            "budget; starts from the original robot",
            {{"mounts", OptionType::text, "",
              "YAML file of each link's mounting positions in its frame L_i, m (required; the cloud model's format, "
              "a link may have none)",
              {},
              {},
              cfw::FileRole::input},
             {"budget", OptionType::real_list, "",
              "added mass allowed per link, kg, >= 0 (required): one value for every link or one per link", {},
              cfw::at_least(0, 1e6)}},
            ""};
  }

  cfw::Parametrisation parametrise(const cfw::Robot& robot) override {
    const Index n = robot.joint_count();
    file_.check_against(robot, "counterweight");
    const std::vector<double> budget = options_.real_list("budget", static_cast<std::size_t>(n), "link");
    first_.assign(n + 1, 0);
    for (Index i = 0; i < n; ++i) first_[i + 1] = first_[i] + static_cast<Index>(file_.links[i].points.size());
    const Index nx = first_[n];

    cfw::Parametrisation p;
    Matrix map = Matrix::Zero(n * cfw::kLinkParameters, nx);
    p.offset = robot.inertial_parameters();
    p.lower = Vector::Zero(nx);
    p.upper.resize(nx);
    p.start = Vector::Zero(nx);
    std::vector<Index> constrained;
    for (Index i = 0; i < n; ++i) {
      const Index k = first_[i + 1] - first_[i];
            map.block(i * cfw::kLinkParameters, first_[i], cfw::kLinkParameters, k) =
          cfw::point_set::parameter_matrix(file_.links[i].points);
      p.upper.segment(first_[i], k).setConstant(budget[static_cast<std::size_t>(i)]);
      for (Index j = 0; j < k; ++j) p.variable_names.push_back(fmt::format("{}.w{}", robot.links[i].name, j + 1));
      if (k > 0) constrained.push_back(i);
    }
    // The budget on each link's sum (the bounds alone allow k_i B_i).
    const Index rows = static_cast<Index>(constrained.size());
    p.linear.matrix = Matrix::Zero(rows, nx);
    p.linear.lower = Vector::Constant(rows, -std::numeric_limits<double>::infinity());
    p.linear.upper.resize(rows);
    for (Index r = 0; r < rows; ++r) {
      const Index i = constrained[r];
      p.linear.matrix.block(r, first_[i], 1, first_[i + 1] - first_[i]).setOnes();
      p.linear.upper[r] = budget[static_cast<std::size_t>(i)];
      p.linear.names.push_back(fmt::format("{} added mass budget", robot.links[i].name));
    }
    p.map = map.sparseView();
    return p;
  }

  // The added masses only (the original link is not a point set): their ten parameters are the
  // link's minus the original's.
  std::vector<cfw::PointMass> point_masses(const cfw::VectorRef& x, Index link) const override {
    std::vector<cfw::PointMass> points;
    const auto& positions = file_.links.at(static_cast<std::size_t>(link)).points;
    for (std::size_t j = 0; j < positions.size(); ++j)
      points.push_back({x[first_.at(link) + static_cast<Index>(j)], positions[j]});
    return points;
  }

 private:
  cfw::Options options_;
  cfw::point_set::PointsFile file_;
  std::vector<Index> first_;
};

}  // namespace

CFW_EXPORT_MODEL(CounterweightModel)
