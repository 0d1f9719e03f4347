// Objective "peak_moment" (SDK example): a smooth measure of the peak reaction moment of one
// joint over the trajectory, the duty-cycle p-norm of its magnitude,
//     z(x) = ( sum_t w_t |n_j(t)|^p )^(1/p),
// with w_t the trajectory's sample weights (summing to 1). z is at most the peak max_t |n_j(t)|,
// tends to it as p grows (p = 2 is the RMS), and unlike the peak it is differentiable. With
// moment=constraint, |n_j| is the moment the joint's bearing carries (about a revolute axis the
// drive torque is left out); with full (the default, as for rms and max, and what the report
// tables show), all three components.
//
// The moment rows of joint j at sample t are affine in x: v_t = A_t [x; 1]
// (ReactionModel::affine_rows). With s_t = |v_t|^2, r_t = s_t / max s, S = sum_t w_t r_t^(p/2)
// (the scaling by max s keeps r^(p/2) from overflowing), z = sqrt(max s) S^(1/p) and, b_t being
// the x part of A_t^T v_t (so grad s_t = 2 b_t),
//     grad z = z / (max s * S) * sum_t w_t r_t^(p/2-1) b_t
//     hess z = (z/p) [ p/(max s S) sum_t w_t r_t^(p/2-1) A_t^T A_t
//                      + p(p-2)/((max s)^2 S) sum_t w_t r_t^(p/2-2) b_t b_t^T + (1/p - 1) g g^T ],
// with g = p/(max s S) sum_t w_t r_t^(p/2-1) b_t (= p grad z / z): exact, checked against finite
// differences by cfw's conformance checks.
//
// | option | type   | default | meaning                                                          |
// |--------|--------|---------|------------------------------------------------------------------|
// | joint  | int    | 1       | the joint, 1 (base) to n                                         |
// | moment | choice | full    | full: all three components; constraint: what the bearing carries |
// | power  | real   | 16      | p >= 2; larger is closer to the peak, and stiffer                |
#include <cfw/error.hpp>
#include <cfw/plugin.hpp>

#include <cmath>
#include <string>

namespace {

using cfw::Index;
using cfw::Matrix;
using cfw::Vector;

class PeakMoment final : public cfw::Objective {
 public:
  explicit PeakMoment(const cfw::Options& options)
      : joint_(options.integer("joint")),
        mode_(options.text("moment") == "constraint" ? cfw::MomentMode::constraint : cfw::MomentMode::full),
        power_(options.real("power")) {
    if (!(power_ >= 2))
      throw cfw::OptionError("objective peak_moment: option power=" + options.text("power") + " is invalid: need p >= 2");
  }

  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::objective,
            "peak_moment",
            "1.0.0",
            "smooth peak (duty-cycle p-norm) of one joint's reaction moment magnitude",
            {{"joint", OptionType::integer, "1", "the joint whose moment is minimised, 1 (base) to n", {}},
             {"moment", OptionType::choice, "full",
              "full: all three components (the drive torque too); constraint: the moment the bearing carries",
              {"full", "constraint"}},
             {"power", OptionType::real, "16", "the norm's p >= 2: larger is closer to the peak, and stiffer", {}}},
            ""};
  }

  void prepare(const cfw::ReactionModel& reactions) override {
    if (joint_ < 1 || joint_ > reactions.joint_count())
      throw cfw::OptionError("objective peak_moment: option joint=" + std::to_string(joint_) + " is invalid: the robot has " +
                             std::to_string(reactions.joint_count()) + " joints");
    const Index j = joint_ - 1;
    rows_ = static_cast<Index>(cfw::wrench_rows(reactions.joint_type(j), cfw::Quantity::moment, mode_).size());
    affine_ = reactions.affine_rows(j, cfw::wrench_rows(reactions.joint_type(j), cfw::Quantity::moment, mode_));
    weights_ = reactions.trajectory().sample_weights();
    variables_ = reactions.variable_count();
  }

  double value(const cfw::VectorRef& x) const override { return evaluate(x).z; }

  Vector gradient(const cfw::VectorRef& x) const override {
    const State s = evaluate(x);
    Vector g = Vector::Zero(x.size());
    if (s.z > 0) g.head(variables_) = s.z / (s.max * s.sum) * (s.b.transpose() * s.c);
    return g;
  }

  bool has_hessian() const override { return true; }
  std::optional<cfw::MomentMode> moment_mode() const override { return mode_; }

  Matrix hessian(const cfw::VectorRef& x) const override {
    const State s = evaluate(x);
    Matrix h = Matrix::Zero(x.size(), x.size());
    if (!(s.z > 0)) return h;
    const double p = power_;
    const Index n = weights_.size();
    Matrix curvature = Matrix::Zero(variables_, variables_);
    for (Index k = 0; k < rows_; ++k) {
      const auto a = affine_.block(k * n, 0, n, variables_);
      curvature.noalias() += a.transpose() * s.c.asDiagonal() * a;
    }
    Vector d = Vector::Zero(n);  // w_t r_t^(p/2-2), zero where s_t = 0 (there b_t = 0 too)
    for (Index t = 0; t < n; ++t)
      if (s.r[t] > 0) d[t] = weights_[t] * std::pow(s.r[t], p / 2 - 2);
    const Vector g = p / (s.max * s.sum) * (s.b.transpose() * s.c);
    h.topLeftCorner(variables_, variables_) =
        s.z / p *
        (p / (s.max * s.sum) * curvature +
         p * (p - 2) / (s.max * s.max * s.sum) * (s.b.transpose() * d.asDiagonal() * s.b) + (1 / p - 1) * g * g.transpose());
    return h;
  }

 private:
  struct State {
    double z = 0, max = 0, sum = 0;
    Vector r, c;  // r_t = s_t / max s; c_t = w_t r_t^(p/2-1)
    Matrix b;     // samples x variables: row t is b_t^T
  };

  State evaluate(const cfw::VectorRef& x) const {
    const Index n = weights_.size();
    Vector y(variables_ + 1);
    y << x.head(variables_), 1.0;
    const Vector v = affine_ * y;  // row k*n + t: moment row k at sample t
    Vector squares = Vector::Zero(n);
    for (Index k = 0; k < rows_; ++k) squares += v.segment(k * n, n).cwiseAbs2();
    State s;
    s.max = squares.maxCoeff();
    if (!(s.max > 0)) return s;  // no moment at all: z = 0, and 0 is its minimum
    s.r = squares / s.max;
    s.c = weights_.cwiseProduct(s.r.array().pow(power_ / 2 - 1).matrix());
    s.sum = weights_.dot(s.r.array().pow(power_ / 2).matrix());
    s.z = std::sqrt(s.max) * std::pow(s.sum, 1 / power_);
    s.b = Matrix::Zero(n, variables_);
    for (Index k = 0; k < rows_; ++k)
      s.b.noalias() += v.segment(k * n, n).asDiagonal() * affine_.block(k * n, 0, n, variables_);
    return s;
  }

  long joint_;
  cfw::MomentMode mode_;
  double power_;
  Index rows_ = 0, variables_ = 0;
  Matrix affine_;   // (rows * samples) x (variables + 1)
  Vector weights_;  // per sample, summing to 1
};

}  // namespace

CFW_EXPORT_OBJECTIVE(PeakMoment)
