// Ipopt (interior point, COIN-OR) as a cfw solver: a TNLP over cfw::Problem, in the model's
// variables (dense linear rows and Hessian) or lifted (the inertial parameters as variables too:
// sparse, for models with many variables), with the exact Hessian when the objective has one.
#include <cfw/error.hpp>
#include <cfw/io.hpp>
#include <cfw/plugin.hpp>

// Ipopt 3.11's headers refuse to compile without it; pkg-config adds it, a bare compiler does not.
#ifndef HAVE_CSTDDEF
#define HAVE_CSTDDEF
#endif
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

using Ipopt::Number;
using IpoptIndex = Ipopt::Index;  // int, unlike cfw::Index

const std::string kOwner = "solver ipopt";
// From this many model variables on, the lifted form solves over a working set (working_set=auto).
constexpr cfw::Index kWorkingSet = 10000;

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// What Ipopt's own return status means for cfw, with Ipopt's EXIT wording.
struct StatusMeaning {
  cfw::SolverStatus status;
  const char* name;
  const char* message;
};

StatusMeaning meaning(Ipopt::ApplicationReturnStatus status) {
  using S = cfw::SolverStatus;
  switch (status) {
    case Ipopt::Solve_Succeeded: return {S::converged, "Solve_Succeeded", "Optimal solution found."};
    case Ipopt::Solved_To_Acceptable_Level:
      return {S::acceptable, "Solved_To_Acceptable_Level", "Solved to an acceptable level."};
    case Ipopt::Infeasible_Problem_Detected:
      return {S::infeasible, "Infeasible_Problem_Detected",
              "Converged to a point of local infeasibility; the problem may be infeasible."};
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return {S::failed, "Search_Direction_Becomes_Too_Small", "Search direction became too small."};
    case Ipopt::Diverging_Iterates:
      return {S::failed, "Diverging_Iterates", "Iterates diverging; the problem may be unbounded."};
    case Ipopt::User_Requested_Stop:
      return {S::failed, "User_Requested_Stop", "Stopped at the current point as requested."};
    case Ipopt::Feasible_Point_Found:
      return {S::failed, "Feasible_Point_Found", "Feasible point found (square problem)."};
    case Ipopt::Maximum_Iterations_Exceeded:
      return {S::iteration_limit, "Maximum_Iterations_Exceeded", "Maximum number of iterations exceeded."};
    case Ipopt::Restoration_Failed:
      return {S::numerical_failure, "Restoration_Failed", "Restoration phase failed."};
    case Ipopt::Error_In_Step_Computation:
      return {S::numerical_failure, "Error_In_Step_Computation",
              "Error in step computation (regularisation became too large?)."};
    case Ipopt::Maximum_CpuTime_Exceeded:
      return {S::time_limit, "Maximum_CpuTime_Exceeded", "Maximum CPU time exceeded."};
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return {S::failed, "Not_Enough_Degrees_Of_Freedom", "The problem has too few degrees of freedom."};
    case Ipopt::Invalid_Problem_Definition:
      return {S::failed, "Invalid_Problem_Definition", "Ipopt rejected the problem definition."};
    case Ipopt::Invalid_Option:
      return {S::failed, "Invalid_Option", "Ipopt rejected an option combination."};
    case Ipopt::Invalid_Number_Detected:
      return {S::numerical_failure, "Invalid_Number_Detected",
              "Invalid number in a function or derivative value."};
    case Ipopt::Unrecoverable_Exception:
      return {S::failed, "Unrecoverable_Exception", "Ipopt raised an unrecoverable exception."};
    case Ipopt::NonIpopt_Exception_Thrown:
      return {S::failed, "NonIpopt_Exception_Thrown", "An exception was thrown inside Ipopt."};
    case Ipopt::Insufficient_Memory: return {S::failed, "Insufficient_Memory", "Not enough memory."};
    case Ipopt::Internal_Error: return {S::failed, "Internal_Error", "Ipopt internal error."};
  }
  return {S::failed, "Unknown", "Ipopt returned an unknown status."};
}

// Keeps what Ipopt reports at error level (e.g. why it refused an option when it solved), which
// the console journal at print_level 0 does not show.
class ErrorJournal : public Ipopt::Journal {
 public:
  ErrorJournal() : Journal("cfw_errors", Ipopt::J_ERROR) {}
  std::string take() { return std::exchange(text_, std::string()); }

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* text) override { text_ += text; }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* format, va_list arguments) override {
    char buffer[4096];
    std::vsnprintf(buffer, sizeof buffer, format, arguments);
    text_ += buffer;
  }
  void FlushBufferImpl() override {}

 private:
  std::string text_;
};

// The problem as Ipopt sees it: constraints are the linear rows followed by the nonlinear ones.
class ProblemAdapter : public Ipopt::TNLP {
 public:
  ProblemAdapter(const cfw::Problem& problem, double lower_infinity, double upper_infinity)
      : problem_(problem), lower_infinity_(lower_infinity), upper_infinity_(upper_infinity) {}

  bool get_nlp_info(IpoptIndex& n, IpoptIndex& m, IpoptIndex& nnz_jac_g, IpoptIndex& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = variables();
    m = constraints();
    nnz_jac_g = n * linear_rows() + problem_.nonlinear_jacobian_nonzeros();
    nnz_h_lag = problem_.has_hessian() ? n * (n + 1) / 2 : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(IpoptIndex n, Number* x_l, Number* x_u, IpoptIndex /*m*/, Number* g_l,
                       Number* g_u) override {
    for (IpoptIndex i = 0; i < n; ++i) {
      x_l[i] = lower_side(problem_.lower()[i]);
      x_u[i] = upper_side(problem_.upper()[i]);
    }
    const IpoptIndex linear = linear_rows();
    for (IpoptIndex r = 0; r < linear; ++r) {
      g_l[r] = lower_side(problem_.linear_lower()[r]);
      g_u[r] = upper_side(problem_.linear_upper()[r]);
    }
    for (IpoptIndex r = 0; r < nonlinear_rows(); ++r) {
      g_l[linear + r] = lower_side(problem_.nonlinear_lower()[r]);
      g_u[linear + r] = upper_side(problem_.nonlinear_upper()[r]);
    }
    return true;
  }

  bool get_starting_point(IpoptIndex n, bool init_x, Number* x, bool init_z, Number* /*z_L*/,
                          Number* /*z_U*/, IpoptIndex /*m*/, bool init_lambda,
                          Number* /*lambda*/) override {
    // Only a primal start exists; a warm start of the multipliers cannot be honoured.
    if (init_z || init_lambda) return false;
    if (init_x) Eigen::Map<cfw::Vector>(x, n) = problem_.start();
    return true;
  }

  bool eval_f(IpoptIndex n, const Number* x, bool /*new_x*/, Number& obj_value) override {
    return guarded([&] { obj_value = problem_.objective(point(x, n)); });
  }

  bool eval_grad_f(IpoptIndex n, const Number* x, bool /*new_x*/, Number* grad_f) override {
    return guarded([&] { Eigen::Map<cfw::Vector>(grad_f, n) = problem_.gradient(point(x, n)); });
  }

  bool eval_g(IpoptIndex n, const Number* x, bool /*new_x*/, IpoptIndex m, Number* g) override {
    return guarded([&] {
      Eigen::Map<cfw::Vector> values(g, m);
      values.head(linear_rows()) = problem_.linear_matrix() * point(x, n);
      if (nonlinear_rows() > 0) values.tail(nonlinear_rows()) = problem_.nonlinear(point(x, n));
    });
  }

  bool eval_jac_g(IpoptIndex n, const Number* x, bool /*new_x*/, IpoptIndex /*m*/, IpoptIndex /*nele_jac*/,
                  IpoptIndex* iRow, IpoptIndex* jCol, Number* values) override {
    // Linear rows dense and row-major, then the nonlinear rows in the objective's sparse pattern
    // (fixed at the start point; epigraph objectives have one row per sample).
    return guarded([&] { jacobian(n, x, iRow, jCol, values); });
  }

  void jacobian(IpoptIndex n, const Number* x, IpoptIndex* iRow, IpoptIndex* jCol, Number* values) {
    const IpoptIndex linear = linear_rows(), dense = n * linear;
    if (values == nullptr) {
      for (IpoptIndex r = 0, k = 0; r < linear; ++r)
        for (IpoptIndex c = 0; c < n; ++c, ++k) {
          iRow[k] = r;
          jCol[k] = c;
        }
      // From the pattern Problem keeps: Ipopt 3.11 reads the structure even when this fails.
      const std::vector<int>& starts = problem_.nonlinear_jacobian_row_starts();
      const std::vector<int>& columns = problem_.nonlinear_jacobian_columns();
      for (IpoptIndex r = 0; r < nonlinear_rows(); ++r)
        for (int k = starts[r]; k < starts[r + 1]; ++k) {
          iRow[dense + k] = linear + r;
          jCol[dense + k] = columns[k];
        }
      return;
    }
    Eigen::Map<cfw::RowMatrix>(values, linear, n) = problem_.linear_matrix();
    if (nonlinear_rows() > 0) {
      const cfw::SparseRowMatrix jacobian = problem_.nonlinear_jacobian_sparse(point(x, n));
      std::copy(jacobian.valuePtr(), jacobian.valuePtr() + jacobian.nonZeros(), values + dense);
    }
  }

  bool eval_h(IpoptIndex n, const Number* x, bool /*new_x*/, Number obj_factor, IpoptIndex /*m*/,
              const Number* lambda, bool /*new_lambda*/, IpoptIndex /*nele_hess*/, IpoptIndex* iRow,
              IpoptIndex* jCol, Number* values) override {
    if (!problem_.has_hessian()) return false;
    if (values == nullptr) {  // structure: dense lower triangle, row by row
      for (IpoptIndex r = 0, k = 0; r < n; ++r)
        for (IpoptIndex c = 0; c <= r; ++c, ++k) {
          iRow[k] = r;
          jCol[k] = c;
        }
      return true;
    }
    // Linear rows have no curvature: only the nonlinear multipliers enter the Hessian.
    return guarded([&] {
      const Eigen::Map<const cfw::Vector> multipliers(lambda + linear_rows(), nonlinear_rows());
      const cfw::Matrix hessian = problem_.hessian(point(x, n), obj_factor, multipliers);
      for (IpoptIndex r = 0, k = 0; r < n; ++r)
        for (IpoptIndex c = 0; c <= r; ++c, ++k) values[k] = hessian(r, c);
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode /*mode*/, IpoptIndex iter, Number obj_value,
                             Number inf_pr, Number /*inf_du*/, Number /*mu*/, Number /*d_norm*/,
                             Number /*regularization_size*/, Number /*alpha_du*/, Number /*alpha_pr*/,
                             IpoptIndex /*ls_trials*/, const Ipopt::IpoptData* /*ip_data*/,
                             Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    history_.push_back({iteration_offset_ + iter, obj_value, inf_pr});
    // Ipopt 3.11 has no wall-clock limit (max_wall_time came with 3.14): stop here at cfw's.
    if (problem_.seconds_left() <= 0) timed_out_ = true;
    return !error_ && !timed_out_;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, IpoptIndex n, const Number* x,
                         const Number* /*z_L*/, const Number* /*z_U*/, IpoptIndex /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number /*obj_value*/,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    solution_ = point(x, n);
    finalized_ = true;
  }

  bool finalized() const { return finalized_; }
  bool timed_out() const { return timed_out_; }
  // The first exception of an evaluation, or null.
  const std::exception_ptr& error() const { return error_; }
  const cfw::Vector& solution() const { return solution_; }
  std::vector<cfw::IterationRecord>& history() { return history_; }

 protected:
  // Nothing may unwind through Ipopt: the first exception of an evaluation is kept (rethrown by
  // solve() once Ipopt returns) and this and every later evaluation report failure, so that
  // Ipopt gives up (intermediate_callback stops it at the next iteration at the latest).
  template <class Body>
  bool guarded(Body&& body) {
    if (error_) return false;
    try {
      body();
      return true;
    } catch (...) {
      error_ = std::current_exception();
      return false;
    }
  }

  static Eigen::Map<const cfw::Vector> point(const Number* x, IpoptIndex n) {
    return Eigen::Map<const cfw::Vector>(x, n);
  }
  IpoptIndex variables() const { return static_cast<IpoptIndex>(problem_.variable_count()); }
  IpoptIndex linear_rows() const { return static_cast<IpoptIndex>(problem_.linear_count()); }
  IpoptIndex nonlinear_rows() const { return static_cast<IpoptIndex>(problem_.nonlinear_count()); }
  IpoptIndex constraints() const { return linear_rows() + nonlinear_rows(); }
  // Ipopt marks a missing side by a value at or beyond nlp_{lower,upper}_bound_inf.
  double lower_side(double value) const { return std::isinf(value) ? lower_infinity_ : value; }
  double upper_side(double value) const { return std::isinf(value) ? upper_infinity_ : value; }

  const cfw::Problem& problem_;
  const double lower_infinity_, upper_infinity_;
  cfw::Vector solution_;
  bool finalized_ = false, timed_out_ = false;
  std::exception_ptr error_;
  std::vector<cfw::IterationRecord> history_;
  IpoptIndex iteration_offset_ = 0;  // the iterations of earlier rounds (working set)
};

// The lifted form (cfw::Problem::lifted_objective ...): variables w = [x; phi; auxiliaries], the
// model's linear rows, the equalities phi - map x = offset, then the objective's rows over
// v = [phi; auxiliaries]. The Hessian lives in the v block alone and every Jacobian keeps the
// sparsity of the map, so a model with 10^5 variables costs O(map's non-zeros) per iteration.
class LiftedAdapter : public ProblemAdapter {
 public:
  LiftedAdapter(const cfw::Problem& problem, double lower_infinity, double upper_infinity)
      : ProblemAdapter(problem, lower_infinity, upper_infinity),
        nx_(problem.model_variable_count()),
        np_(problem.parameter_count()),
        na_(problem.variable_count() - problem.model_variable_count()),
        linear_(problem.linear_matrix().sparseView()),
        map_(problem.map()),
        start_(nx_ + np_ + na_) {
    linear_.makeCompressed();
    start_ << problem.start().head(nx_), problem.lift(problem.start());
  }

  // The working set (docs/plugins.md, ipopt's working_set): the model's variables that start on a
  // bound are held there; rounds then free those whose reduced cost at the restricted optimum says
  // the full problem would move them, until none does. Returns the number held (0: no working set,
  // when more than a quarter of the variables start off their bounds).
  cfw::Index hold_variables_on_bounds(double most_free_share) {
    held_.assign(static_cast<std::size_t>(nx_), 0);
    for (cfw::Index j = 0; j < nx_; ++j) held_[j] = start_[j] == problem_.lower()[j] || start_[j] == problem_.upper()[j];
    if (static_cast<double>(free_count()) > most_free_share * static_cast<double>(nx_)) held_.clear();
    return nx_ - free_count();
  }

  void free_all() { held_.clear(); }
  void restart_from_problem_start() {
    start_ << problem_.start().head(nx_), problem_.lift(problem_.start());
    iteration_offset_ = history_.empty() ? 0 : history_.back().iteration;
  }

  // After a round, from the reduced costs d = (J^T lambda)_j (Ipopt's stationarity gives
  // z_L - z_U = d, the objective not depending on x in this form): the held variables whose d has
  // the wrong sign for the bound they are held on, by more than `tolerance`, are freed, at most
  // `per_link` of each link's (the link of the variable's first inertial parameter), the worst
  // first; free variables back on a bound that d keeps there are held again, so the working set
  // stays near the optimum's support. The next round starts from this round's solution. Returns
  // how many were freed (0: the solution is optimal over all the variables).
  cfw::Index reprice(double tolerance, cfw::Index per_link) {
    const cfw::Vector d = linear_.leftCols(nx_).transpose() * lambda_.head(linear_.rows()) -
                          map_.transpose() * lambda_.segment(linear_.rows(), np_);
    std::vector<std::vector<std::pair<double, cfw::Index>>> priced(static_cast<std::size_t>(np_ / cfw::kLinkParameters + 1));
    for (cfw::Index j = 0; j < nx_; ++j) {
      const double lower = problem_.lower()[j], upper = problem_.upper()[j];
      if (lower == upper) continue;
      const double slack = 1e-9 * std::max(1.0, std::abs(lower));
      if (!held_[j]) {
        if (w_[j] - lower <= slack && d[j] > tolerance) held_[j] = 1, w_[j] = lower;
        else if (upper - w_[j] <= slack && -d[j] > tolerance) held_[j] = 1, w_[j] = upper;
        continue;
      }
      const double violation = w_[j] == lower ? -d[j] : d[j];  // held on a bound
      const cfw::Index link = map_.col(j).nonZeros() > 0 ? cfw::SparseMatrix::InnerIterator(map_, j).row() / cfw::kLinkParameters : 0;
      if (violation > tolerance) priced[static_cast<std::size_t>(link)].emplace_back(violation, j);
    }
    cfw::Index freed = 0;
    for (auto& candidates : priced) {
      const auto take = std::min<cfw::Index>(per_link, static_cast<cfw::Index>(candidates.size()));
      std::partial_sort(candidates.begin(), candidates.begin() + take, candidates.end(), std::greater<>());
      for (cfw::Index k = 0; k < take; ++k) held_[candidates[k].second] = 0;
      freed += take;
    }
    start_ = w_;
    start_.segment(nx_, np_) = map_ * w_.head(nx_) + problem_.offset();
    iteration_offset_ = history_.empty() ? 0 : history_.back().iteration;
    return freed;
  }

  cfw::Index free_count() const {
    return held_.empty() ? nx_ : static_cast<cfw::Index>(std::count(held_.begin(), held_.end(), 0));
  }

  bool get_nlp_info(IpoptIndex& n, IpoptIndex& m, IpoptIndex& nnz_jac_g, IpoptIndex& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<IpoptIndex>(nx_ + np_ + na_);
    m = static_cast<IpoptIndex>(linear_.rows() + np_ + nonlinear_rows());
    nnz_jac_g = static_cast<IpoptIndex>(linear_.nonZeros() + map_.nonZeros() + np_ +
                                        static_cast<cfw::Index>(problem_.lifted_jacobian_columns().size()));
    const cfw::Index v = np_ + na_;
    nnz_h_lag = problem_.has_hessian() ? static_cast<IpoptIndex>(v * (v + 1) / 2) : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(IpoptIndex /*n*/, Number* x_l, Number* x_u, IpoptIndex /*m*/, Number* g_l,
                       Number* g_u) override {
    for (cfw::Index i = 0; i < nx_ + np_ + na_; ++i) {
      const cfw::Index k = i < nx_ ? i : i - np_;  // the Problem's index of x or an auxiliary
      const bool phi = i >= nx_ && i < nx_ + np_;
      x_l[i] = phi ? lower_infinity_ : lower_side(problem_.lower()[k]);
      x_u[i] = phi ? upper_infinity_ : upper_side(problem_.upper()[k]);
      // A variable outside the working set is fixed where it is: Ipopt (fixed_variable_treatment
      // make_parameter, its default) leaves it out of the KKT system.
      if (i < nx_ && !held_.empty() && held_[i]) x_l[i] = x_u[i] = start_[i];
    }
    const cfw::Index linear = linear_.rows();
    for (cfw::Index r = 0; r < linear; ++r) {
      g_l[r] = lower_side(problem_.linear_lower()[r]);
      g_u[r] = upper_side(problem_.linear_upper()[r]);
    }
    for (cfw::Index r = 0; r < np_; ++r) g_l[linear + r] = g_u[linear + r] = problem_.offset()[r];
    for (IpoptIndex r = 0; r < nonlinear_rows(); ++r) {
      g_l[linear + np_ + r] = lower_side(problem_.nonlinear_lower()[r]);
      g_u[linear + np_ + r] = upper_side(problem_.nonlinear_upper()[r]);
    }
    return true;
  }

  bool get_starting_point(IpoptIndex n, bool init_x, Number* x, bool init_z, Number* /*z_L*/,
                          Number* /*z_U*/, IpoptIndex /*m*/, bool init_lambda,
                          Number* /*lambda*/) override {
    if (init_z || init_lambda) return false;
    if (init_x) Eigen::Map<cfw::Vector>(x, n) = start_;
    return true;
  }

  bool eval_f(IpoptIndex n, const Number* x, bool /*new_x*/, Number& obj_value) override {
    return guarded([&] { obj_value = problem_.lifted_objective(lifted(x, n)); });
  }

  bool eval_grad_f(IpoptIndex n, const Number* x, bool /*new_x*/, Number* grad_f) override {
    return guarded([&] {
      Eigen::Map<cfw::Vector> g(grad_f, n);
      g.head(nx_).setZero();
      g.tail(np_ + na_) = problem_.lifted_gradient(lifted(x, n));
    });
  }

  bool eval_g(IpoptIndex n, const Number* x, bool /*new_x*/, IpoptIndex m, Number* g) override {
    return guarded([&] {
      const Eigen::Map<const cfw::Vector> w(x, n);
      Eigen::Map<cfw::Vector> values(g, m);
      const cfw::Index linear = linear_.rows();
      cfw::Vector problem_x(nx_ + na_);  // the Problem's variables: x and the auxiliaries
      problem_x << w.head(nx_), w.tail(na_);
      values.head(linear) = linear_ * problem_x;
      values.segment(linear, np_) = w.segment(nx_, np_) - map_ * w.head(nx_);
      if (nonlinear_rows() > 0) values.tail(nonlinear_rows()) = problem_.lifted_nonlinear(lifted(x, n));
    });
  }

  bool eval_jac_g(IpoptIndex n, const Number* x, bool /*new_x*/, IpoptIndex /*m*/, IpoptIndex /*nele_jac*/,
                  IpoptIndex* iRow, IpoptIndex* jCol, Number* values) override {
    return guarded([&] { lifted_jacobian(n, x, iRow, jCol, values); });
  }

  bool eval_h(IpoptIndex n, const Number* x, bool /*new_x*/, Number obj_factor, IpoptIndex /*m*/,
              const Number* lambda, bool /*new_lambda*/, IpoptIndex /*nele_hess*/, IpoptIndex* iRow,
              IpoptIndex* jCol, Number* values) override {
    if (!problem_.has_hessian()) return false;
    const cfw::Index v = np_ + na_;
    if (values == nullptr) {  // the v block's lower triangle, row by row
      for (cfw::Index r = 0, k = 0; r < v; ++r)
        for (cfw::Index c = 0; c <= r; ++c, ++k) {
          iRow[k] = static_cast<IpoptIndex>(nx_ + r);
          jCol[k] = static_cast<IpoptIndex>(nx_ + c);
        }
      return true;
    }
    return guarded([&] {
      const Eigen::Map<const cfw::Vector> multipliers(lambda + linear_.rows() + np_, nonlinear_rows());
      const cfw::Matrix hessian = problem_.lifted_hessian(lifted(x, n), obj_factor, multipliers);
      for (cfw::Index r = 0, k = 0; r < v; ++r)
        for (cfw::Index c = 0; c <= r; ++c, ++k) values[k] = hessian(r, c);
    });
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, IpoptIndex n, const Number* x, const Number* /*z_L*/,
                         const Number* /*z_U*/, IpoptIndex m, const Number* /*g*/, const Number* lambda,
                         Number /*obj_value*/, const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    const Eigen::Map<const cfw::Vector> w(x, n);
    w_ = w;
    lambda_ = Eigen::Map<const cfw::Vector>(lambda, m);
    solution_.resize(nx_ + na_);
    solution_ << w.head(nx_), w.tail(na_);  // the Problem's variables; phi follows from x
    finalized_ = true;
  }

 private:
  Eigen::Map<const cfw::Vector> lifted(const Number* x, IpoptIndex n) const {
    return Eigen::Map<const cfw::Vector>(x + nx_, n - nx_);
  }

  // Rows: the model's linear rows (their non-zeros), the lifting rows (-map, then the identity on
  // phi, column by column of the map), the objective's rows in its pattern over v.
  void lifted_jacobian(IpoptIndex n, const Number* x, IpoptIndex* iRow, IpoptIndex* jCol, Number* values) {
    const cfw::Index linear = linear_.rows();
    cfw::Index k = 0;
    const auto entry = [&](cfw::Index row, cfw::Index column, double value) {
      if (values == nullptr) {
        iRow[k] = static_cast<IpoptIndex>(row);
        jCol[k] = static_cast<IpoptIndex>(column);
      } else {
        values[k] = value;
      }
      ++k;
    };
    for (cfw::Index r = 0; r < linear; ++r)
      for (cfw::SparseRowMatrix::InnerIterator it(linear_, r); it; ++it)
        entry(r, it.col() < nx_ ? it.col() : it.col() + np_, it.value());
    for (cfw::Index c = 0; c < map_.outerSize(); ++c)
      for (cfw::SparseMatrix::InnerIterator it(map_, c); it; ++it) entry(linear + it.row(), c, -it.value());
    for (cfw::Index r = 0; r < np_; ++r) entry(linear + r, nx_ + r, 1.0);
    if (nonlinear_rows() == 0) return;
    if (values == nullptr) {
      const std::vector<int>& starts = problem_.lifted_jacobian_row_starts();
      const std::vector<int>& columns = problem_.lifted_jacobian_columns();
      for (IpoptIndex r = 0; r < nonlinear_rows(); ++r)
        for (int e = starts[r]; e < starts[r + 1]; ++e) entry(linear + np_ + r, nx_ + columns[e], 0);
      return;
    }
    const cfw::SparseRowMatrix jacobian = problem_.lifted_jacobian_sparse(lifted(x, n));
    std::copy(jacobian.valuePtr(), jacobian.valuePtr() + jacobian.nonZeros(), values + k);
  }

  const cfw::Index nx_, np_, na_;
  cfw::SparseRowMatrix linear_;  // the model's rows over the Problem's variables (x, auxiliaries)
  const cfw::SparseMatrix& map_;
  cfw::Vector start_;             // where the next round starts, over [x; phi; auxiliaries]
  std::vector<char> held_;        // per model variable: outside the working set (empty: none held)
  cfw::Vector w_, lambda_;        // the last round's solution and constraint multipliers
};

}  // namespace

class IpoptSolver : public cfw::Solver {
 public:
  static cfw::PluginInfo info() {
    using cfw::OptionType;
    return {cfw::PluginKind::solver,
            "ipopt",
            "1.0.0",
            "Interior-point NLP solver Ipopt with exact or limited-memory Hessian",
            {{"tol", OptionType::real, "1e-10", "Ipopt's relative convergence tolerance (tol)", {}, cfw::above(0)},
             {"max_iter", OptionType::integer, "3000", "maximum number of Ipopt iterations", {}, cfw::at_least(0)},
             {"print_level", OptionType::integer, "0",
              "Ipopt's output verbosity on stdout, 0 (silent) to 12", {}, cfw::at_least(0, 12)},
             {"max_cpu_time", OptionType::real, "1e6", "CPU-time limit in seconds", {}, cfw::above(0)},
             {"mu_strategy", OptionType::choice, "adaptive",
              "barrier-parameter update; with the small bound_push below, adaptive takes the fewest iterations",
              {"adaptive", "monotone"}},
             // The equimomental start lies on the lower mass bounds (eq. 29b). Ipopt's default push of
             // 1e-2 into the interior creates an infeasibility that its filter then trades for large
             // objective increases along the nearly flat directions of redundant point-mass designs,
             // and the iterates can diverge; a small push keeps the start where it is.
             {"bound_push", OptionType::real, "1e-6", "how far Ipopt moves the start inside its bounds (absolute)", {},
              cfw::above(0)},
             {"bound_frac", OptionType::real, "1e-6", "how far Ipopt moves the start inside its bounds (relative)", {},
              cfw::above(0, 0.5)},
             {"formulation", OptionType::choice, "auto",
              "lifted: the inertial parameters phi as variables with phi = map x + offset as equalities (Hessian "
              "over phi only, sparse Jacobians: for models with many variables); variables: the model's variables "
              "only (dense Hessian over them); auto: lifted when the model has more variables than phi",
              {"auto", "lifted", "variables"}},
             {"working_set", OptionType::choice, "auto",
              "lifted form: hold the variables that start on a bound there and free them in rounds as their "
              "reduced costs ask (Ipopt's KKT system then has the free ones only); auto: from 10000 variables on, "
              "when at most a quarter start off their bounds",
              {"auto", "on", "off"}}},
            "ipopt",
            // Ipopt's pass-through options that name files: it truncates output_file when it starts.
            {{"output_file", cfw::FileRole::output}, {"option_file_name", cfw::FileRole::input}}};
  }

  // Every option is checked against Ipopt's registry here, so that a bad one fails before solving.
  explicit IpoptSolver(const cfw::Options& options) : application_(new Ipopt::IpoptApplication()) {
    // Evaluations do not throw through Ipopt (ProblemAdapter::guarded); anything else that
    // escapes Ipopt's own code reaches solve()'s handlers instead of NonIpopt_Exception_Thrown.
    application_->RethrowNonIpoptException(true);
    application_->Jnlst()->AddJournal(Ipopt::GetRawPtr(errors_));
    set("sb", "yes", "sb");  // the banner would break silent runs; ipopt.sb=no restores it
    formulation_ = options.text("formulation");
    working_set_ = options.text("working_set");
    for (const auto& spec : info().options)
      if (spec.name != "formulation" && spec.name != "working_set") set(spec.name, options.text(spec.name), spec.name);
    std::string option_file;
    for (const auto& [name, value] : options.native()) {
      const std::string key = "ipopt." + name;
      for (const auto& spec : info().options)
        if (spec.name == name && options.is_given(name))
          throw cfw::OptionError(kOwner + ": option " + name + " is given twice, as " + name + " and " + key);
      set(name, value, key);
      native_.push_back({key, value});
      if (name == "option_file_name") option_file = value;
      if (name == "hessian_approximation") hessian_approximation_given_ = true;
    }
    // Initialize("") skips Ipopt's implicit read of ./ipopt.opt, which would make results depend
    // on the working directory; ipopt.option_file_name asks for a file explicitly, and Ipopt
    // would silently skip one it cannot open.
    // Read as every input file is (a regular file of at most 64 MiB), before Ipopt reads it again.
    if (!option_file.empty()) {
      try {
        cfw::read_text_file(option_file, "Ipopt options");
      } catch (const cfw::InputError& e) {
        throw cfw::OptionError(kOwner + ": cannot read ipopt.option_file_name=" + option_file + ": " + e.what());
      }
    }
    // Until Initialize applies print_level, Ipopt's console prints everything, e.g. its complaints
    // about an options file.
    IpoptIndex print_level = 0;
    application_->Options()->GetIntegerValue("print_level", print_level, "");
    if (const auto console = application_->Jnlst()->GetJournal("console"); Ipopt::IsValid(console))
      console->SetAllPrintLevels(static_cast<Ipopt::EJournalLevel>(print_level));
    const auto status = application_->Initialize(option_file);
    IpoptIndex pivot_order = 0;  // given on the command line or in the option file
    pivot_order_given_ = application_->Options()->GetIntegerValue("mumps_pivot_order", pivot_order, "");
    Number relax = 0;
    bound_relax_given_ = application_->Options()->GetNumericValue("bound_relax_factor", relax, "");
    if (status != Ipopt::Solve_Succeeded)
      throw cfw::OptionError(kOwner + ": Ipopt could not initialise (" + meaning(status).name +
                             "); check ipopt.option_file_name and ipopt.output_file (print_level=5 shows why)");
  }

  // Ipopt's linear solvers keep global state (two overlapping MUMPS solves crash, also when
  // another plugin runs the second one): solves with the same linear solver never overlap.
  cfw::SolverCapabilities capabilities() const override {
    cfw::SolverCapabilities can;
    std::string linear_solver = "mumps";
    application_->Options()->GetStringValue("linear_solver", linear_solver, "");
    can.shared_state = linear_solver;
    can.log_option = {"print_level", "5"};
    return can;
  }

  cfw::SolverResult solve(const cfw::Problem& problem) override {
    if (!hessian_approximation_given_) {
      application_->Options()->SetStringValue("hessian_approximation",
                                              problem.has_hessian() ? "exact" : "limited-memory");
    } else if (!problem.has_hessian()) {
      std::string approximation;
      application_->Options()->GetStringValue("hessian_approximation", approximation, "");
      if (approximation == "exact")
        throw cfw::OptionError(kOwner + ": ipopt.hessian_approximation=exact, but the objective has no Hessian");
    }

    cfw::SolverResult summary;
    summary.solver = "ipopt";
    summary.x = problem.start();
    Number lower_infinity = -1e19, upper_infinity = 1e19;
    application_->Options()->GetNumericValue("nlp_lower_bound_inf", lower_infinity, "");
    application_->Options()->GetNumericValue("nlp_upper_bound_inf", upper_infinity, "");
    if (formulation_ == "lifted" && !problem.liftable())
      throw cfw::OptionError(kOwner + ": formulation=lifted needs an objective composed with a model's map (cfw run "
                                      "gives one)");
    const bool lifted = formulation_ == "lifted" || (formulation_ == "auto" && problem.prefers_lifted());
    // The lifted KKT system has a few dense rows (phi's, each over a link's variables): MUMPS's
    // automatic choice (SCOTCH or METIS here) makes it 50-100x slower than QAMD, which orders
    // quasi-dense rows last (measured on 12 000 variables: 98 s and 77 s against 0.9 s for five
    // iterations; docs/performance.md).
    if (!pivot_order_given_) application_->Options()->SetIntegerValue("mumps_pivot_order", lifted ? 6 : 7);
    // Ipopt relaxes every bound by 1e-8 and moves the result back inside: with 10^4+ non-negative
    // variables the points pushed back sum to a suboptimal design (about 2e-7 of z per variable;
    // gap 4.3e-6 at 12 000 variables, 2.8e-10 without the relaxation). The lifted form keeps the
    // bounds exact; the other form keeps Ipopt's default (the paper's job unchanged).
    if (!bound_relax_given_) application_->Options()->SetNumericValue("bound_relax_factor", lifted ? 0.0 : 1e-8);
    auto* lifted_adapter = lifted ? new LiftedAdapter(problem, lower_infinity, upper_infinity) : nullptr;
    ProblemAdapter* adapter = lifted ? lifted_adapter : new ProblemAdapter(problem, lower_infinity, upper_infinity);
    const Ipopt::SmartPtr<Ipopt::TNLP> owner = adapter;  // Ipopt's reference count owns it
    const bool working_set =
        lifted && (working_set_ == "on" || (working_set_ == "auto" && problem.model_variable_count() >= kWorkingSet)) &&
        lifted_adapter->hold_variables_on_bounds(working_set_ == "on" ? 1.0 : 0.25) > 0;

    std::string note;  // how the working set ended
    try {
      errors_->take();
      const Ipopt::ApplicationReturnStatus status =
          working_set ? solve_over_working_set(owner, *lifted_adapter, problem, note) : application_->OptimizeTNLP(owner);
      if (adapter->error()) std::rethrow_exception(adapter->error());
      if (status == Ipopt::Invalid_Option) throw refused_option(errors_->take());
      StatusMeaning outcome = meaning(status);
      if (adapter->timed_out())
        outcome = {cfw::SolverStatus::time_limit, outcome.name, "Stopped at the time limit (--time-limit)."};
      summary.status = outcome.status;
      summary.backend_status = outcome.name;
      summary.message = outcome.message + note;
    } catch (const cfw::Error&) {
      throw;  // a set-up fault (e.g. an objective returning the wrong size), not a numerical outcome
    } catch (const Ipopt::IpoptException& error) {
      summary.status = cfw::SolverStatus::failed;
      summary.backend_status = "IpoptException";
      summary.message = "Ipopt threw an exception: " + error.Message();
    } catch (const std::exception& error) {
      summary.status = cfw::SolverStatus::failed;
      summary.backend_status = "NonIpopt_Exception_Thrown";
      summary.message = std::string("exception during the solve: ") + error.what();
    }

    if (adapter->finalized()) summary.x = adapter->solution();
    summary.history = std::move(adapter->history());
    // Iteration 0 is the starting point, so the last index is the number of iterations taken.
    if (!summary.history.empty()) summary.iterations = summary.history.back().iteration;
    return summary;
  }

 private:
  // The lifted form over a working set (LiftedAdapter::hold_variables_on_bounds): rounds until no
  // held variable prices out. A round that fails (a restricted problem can be infeasible) ends
  // the working set: the problem is then solved in full from the original start.
  Ipopt::ApplicationReturnStatus solve_over_working_set(const Ipopt::SmartPtr<Ipopt::TNLP>& owner, LiftedAdapter& adapter,
                                                        const cfw::Problem& problem, std::string& note) {
    const auto solved = [](Ipopt::ApplicationReturnStatus s) {
      return s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level;
    };
    for (cfw::Index rounds = 1;; ++rounds) {
      const Ipopt::ApplicationReturnStatus status = application_->OptimizeTNLP(owner);
      if (adapter.error() || adapter.timed_out()) return status;
      if (!solved(status)) {
        note = " Working set: round " + std::to_string(rounds) + " ended " + meaning(status).name +
               "; solved over all the variables instead.";
        adapter.free_all();
        adapter.restart_from_problem_start();
        return application_->OptimizeTNLP(owner);
      }
      // Reduced costs are in objective units per unit of a variable: relative to z.
      const double tolerance = 1e-9 * std::max(1.0, std::abs(problem.objective(adapter.solution())));
      if (adapter.reprice(tolerance, 100) == 0) {
        note = " Working set: " + std::to_string(rounds) + " rounds; " + std::to_string(adapter.free_count()) +
               " of the " + std::to_string(problem.model_variable_count()) + " variables free.";
        return status;
      }
    }
  }

  // Sets an Ipopt option from text with the setter its registered type needs; `key` is how the
  // user wrote it. Values are checked first because Ipopt's own setters print their complaints.
  void set(const std::string& name, const std::string& value, const std::string& key) {
    const auto registered = application_->RegOptions()->GetOption(name);
    if (Ipopt::IsNull(registered)) {
      std::vector<std::string> names;
      for (const auto& entry : application_->RegOptions()->RegisteredOptionsList()) names.push_back(entry.first);
      const std::string suggestion = cfw::closest_match(name, names);
      throw cfw::OptionError(kOwner + ": Ipopt has no option '" + name + "' (from " + key + ")" +
                             (suggestion.empty() ? "" : "; did you mean 'ipopt." + suggestion + "'?"));
    }
    const auto invalid = [&](const std::string& reason) {
      return cfw::OptionError(kOwner + ": option " + key + "=" + value + " is invalid: " + reason);
    };
    const char* begin = value.data();
    const char* end = begin + value.size();
    bool accepted = false;
    switch (registered->Type()) {
      case Ipopt::OT_Number: {
        double number = 0;
        const auto [stop, error] = std::from_chars(begin, end, number);
        if (error != std::errc() || stop != end || std::isnan(number)) throw invalid("expected a number");
        if (!registered->IsValidNumberSetting(number)) throw invalid("out of Ipopt's range" + range(*registered));
        accepted = application_->Options()->SetNumericValue(name, number);
        break;
      }
      case Ipopt::OT_Integer: {
        long integer = 0;
        const auto [stop, error] = std::from_chars(begin, end, integer);
        if (error != std::errc() || stop != end || integer < std::numeric_limits<IpoptIndex>::min() ||
            integer > std::numeric_limits<IpoptIndex>::max())
          throw invalid("expected an integer");
        if (!registered->IsValidIntegerSetting(static_cast<IpoptIndex>(integer)))
          throw invalid("out of Ipopt's range" + range(*registered));
        accepted = application_->Options()->SetIntegerValue(name, static_cast<IpoptIndex>(integer));
        break;
      }
      case Ipopt::OT_String: {
        if (!registered->IsValidStringSetting(value)) {
          std::string settings;
          for (const auto& setting : registered->GetValidStrings())
            settings += (settings.empty() ? "" : ", ") + setting.value_;
          throw invalid("expected one of " + settings);
        }
        accepted = application_->Options()->SetStringValue(name, registered->MapStringSetting(value));
        break;
      }
      case Ipopt::OT_Unknown: break;
    }
    if (!accepted) throw invalid("Ipopt refused it");
  }

  // Ipopt accepted an option when it was set but refused it when solving (e.g. linear_solver=ma57
  // without the HSL library): bad input naming the option, not "did not converge". Ipopt's
  // message does not name the key, so the options given whose name or value it mentions are
  // named (all of them when it mentions none).
  cfw::OptionError refused_option(const std::string& report) const {
    const auto at = report.find("Exception message: ");
    std::string reason = at == std::string::npos ? report : report.substr(at + 19);
    for (char& c : reason)
      if (c == '\n') c = ' ';
    while (!reason.empty() && reason.back() == ' ') reason.pop_back();
    const auto lower = [](std::string text) {
      for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return text;
    };
    std::string named, all;
    for (const auto& [key, value] : native_) {
      const std::string option = key + "=" + value;
      all += (all.empty() ? "" : ", ") + option;
      if (lower(reason).find(lower(value)) != std::string::npos ||
          lower(reason).find(lower(key.substr(6))) != std::string::npos)
        named += (named.empty() ? "" : ", ") + option;
    }
    if (named.empty()) named = all.empty() ? "(no ipopt.* option given)" : all;
    return cfw::OptionError(kOwner + ": Ipopt refused option " + named + " when solving" +
                            (reason.empty() ? "" : ": " + reason));
  }

  static std::string range(const Ipopt::RegisteredOption& option) {
    const bool integer = option.Type() == Ipopt::OT_Integer;
    std::string text;
    if (option.HasLower())
      text += (!integer && option.LowerStrict() ? " > " : " >= ") +
              (integer ? std::to_string(option.LowerInteger()) : format_number(option.LowerNumber()));
    if (option.HasUpper())
      text += std::string(text.empty() ? "" : " and") + (!integer && option.UpperStrict() ? " < " : " <= ") +
              (integer ? std::to_string(option.UpperInteger()) : format_number(option.UpperNumber()));
    return text.empty() ? "" : " (must be" + text + ")";
  }

  Ipopt::SmartPtr<Ipopt::IpoptApplication> application_;
  Ipopt::SmartPtr<ErrorJournal> errors_ = new ErrorJournal();
  std::vector<std::pair<std::string, std::string>> native_;  // the ipopt.* options given, as written
  bool hessian_approximation_given_ = false;
  std::string formulation_;  // auto, lifted or variables (the formulation option)
  std::string working_set_;  // auto, on or off (the working_set option)
  bool pivot_order_given_ = false;  // ipopt.mumps_pivot_order (or the option file) chose MUMPS's ordering
  bool bound_relax_given_ = false;  // ipopt.bound_relax_factor (or the option file) was set
};

CFW_EXPORT_SOLVER(IpoptSolver)
