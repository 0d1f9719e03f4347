#include "memory.hpp"
#include "regressor.hpp"

#include <cfw/error.hpp>
#include <cfw/reactions.hpp>

#include <fmt/format.h>

namespace cfw {

struct ReactionModel::State {
  std::shared_ptr<const Regressor> regressor;  // owned, or (the kernel's) shared without ownership
};

ReactionModel::ReactionModel(const Robot& robot, const Trajectory& trajectory)
    : state_(std::make_shared<const State>(State{std::make_shared<const Regressor>(robot, trajectory)})) {}
ReactionModel::ReactionModel(const Regressor& regressor)
    : state_(std::make_shared<const State>(State{std::shared_ptr<const Regressor>(std::shared_ptr<void>(), &regressor)})) {}

Index ReactionModel::joint_count() const { return state_->regressor->joint_count(); }
Index ReactionModel::sample_count() const { return state_->regressor->sample_count(); }
const Trajectory& ReactionModel::trajectory() const { return state_->regressor->trajectory(); }
const Robot& ReactionModel::robot() const { return state_->regressor->robot(); }
Index ReactionModel::variable_count() const { return state_->regressor->parameter_count(); }
JointType ReactionModel::joint_type(Index joint) const { return state_->regressor->joint_type(joint); }

namespace {
// Objectives keep one matrix per joint and quantity (force, moment), so each request is checked
// as that many: the first one already refuses a problem too large, before anything is built.
void require_terms_memory(const ReactionModel& reactions, double bytes_per_term, const std::string& what) {
  const Index terms = 2 * reactions.joint_count();
  require_memory(static_cast<double>(terms) * bytes_per_term,
                 fmt::format("the objective's {} ({} of them, one per joint and force or moment, over {} inertial "
                             "parameters)",
                             what, terms, reactions.variable_count()));
}
}  // namespace

// Joint `joint` carries links joint..n: its regressor covers the last 10(n - joint) parameters.
Matrix ReactionModel::mean_square_gram(Index joint, const std::vector<Index>& rows) const {
  const Index size = variable_count() + 1;
  require_terms_memory(*this, static_cast<double>(size) * size * sizeof(double),
                       fmt::format("Gram matrices of {} x {}", size, size));
  const Index columns = kLinkParameters * (joint_count() - joint);
  Matrix gram = Matrix::Zero(size, size);
  auto block = gram.block(variable_count() - columns, variable_count() - columns, columns, columns);
  for (const Index r : rows) block += state_->regressor->row_gram(joint, r);
  return gram;
}

Matrix ReactionModel::affine_rows(Index joint, const std::vector<Index>& rows) const {
  const Index height = static_cast<Index>(rows.size()) * sample_count(), width = variable_count() + 1;
  require_terms_memory(*this, static_cast<double>(height) * static_cast<double>(width) * sizeof(double),
                       fmt::format("per-sample rows, {} x {} ({} rows x {} samples)", height, width, rows.size(),
                                   sample_count()));
  const Index columns = kLinkParameters * (joint_count() - joint);
  Matrix result = Matrix::Zero(height, width);
  result.middleCols(variable_count() - columns, columns) = state_->regressor->rows(joint, rows);
  return result;
}

}  // namespace cfw
