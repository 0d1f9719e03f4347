// The paper's seven point-mass model (section II): per link, point masses at seven vertices of a
// box centred at the link frame origin O_{i+1}, with half-sides from eqs. (11)-(13) applied to
// the inertia about O_{i+1} (point_set.hpp, box_half_sides). The design variables are the 7n point
// masses; the start solves conditions (1)-(10) exactly ((8)-(10) hold by the choice of h).
#include "../cloud/point_set.hpp"

#include <fmt/format.h>

#include <array>

namespace {

// Vertex signs of the table under eq. (24): the vertex (-,-,-) is the one left out.
constexpr std::array<std::array<int, 3>, 7> kVertexSigns{
    {{+1, +1, +1}, {+1, +1, -1}, {-1, +1, -1}, {-1, +1, +1}, {-1, -1, +1}, {+1, -1, +1}, {+1, -1, -1}}};

class SevenPointModel final : public cfw::point_set::PointSetModel {
 public:
  explicit SevenPointModel(const cfw::Options& options) : PointSetModel("sevenpoint", options) {}

  static cfw::PluginInfo info() {
    return {cfw::PluginKind::model,
            "sevenpoint",
            "1.0.0",
            "the paper's seven equimomental point masses per link, at box vertices centred at O_{i+1}",
            cfw::point_set::mass_options(),
            ""};
  }

 private:
  std::vector<std::vector<cfw::Vector3>> positions(const cfw::Robot& robot) override {
    return cfw::point_set::box_vertices("sevenpoint", robot, kVertexSigns);
  }
  // The paper's name of the constraint, in every report of the paper's model.
  std::string total_mass_name(const cfw::Link& link) const override {
    return fmt::format("{} total mass (eq. 23b)", link.name);
  }
};

}  // namespace

CFW_EXPORT_MODEL(SevenPointModel)
