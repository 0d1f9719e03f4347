// Eight point-mass model: the paper's box (section II, as in the sevenpoint plugin) with all eight
// vertices. Per link, point masses at (+-h_x, +-h_y, +-h_z) of a box centred at the link frame
// origin O_{i+1}, whose half-sides come from eqs. (11)-(13) applied to the inertia about O_{i+1}
// (point_set.hpp, box_half_sides). Masses 1-7 are sevenpoint's vertices in its order; mass 8 is
// the vertex (-,-,-) that the paper leaves out.
//
// The eight unit-parameter columns have rank 7: on the vertices x^2, y^2 and z^2 are constants,
// so eqs. (8)-(10) only repeat the total mass, and the functions 1, x, y, z, xy, yz, zx span the
// same space on eight vertices as on seven. The eighth mass is therefore redundant: the direction
// +1 on the even vertices (sign product +) and -1 on the odd ones changes neither the total mass
// nor any inertial parameter, and the kernel pins it (it changes no reaction). The reachable
// parameters, and so the signed optimum, are sevenpoint's; with nonnegative=true the eighth
// vertex enlarges the cone of reachable parameters, so the realizable optimum can only improve.
// The start point is the least-norm equimomental masses (the eight-vertex solution of least |m|).
#include "../cloud/point_set.hpp"

namespace {

// Vertex signs: the seven of the table under eq. (24), then (-,-,-).
constexpr std::array<std::array<int, 3>, 8> kVertexSigns{{{+1, +1, +1},
                                                          {+1, +1, -1},
                                                          {-1, +1, -1},
                                                          {-1, +1, +1},
                                                          {-1, -1, +1},
                                                          {+1, -1, +1},
                                                          {+1, -1, -1},
                                                          {-1, -1, -1}}};

class EightPointModel final : public cfw::point_set::PointSetModel {
 public:
  explicit EightPointModel(const cfw::Options& options) : PointSetModel("eightpoint", options) {}

  static cfw::PluginInfo info() {
    return {cfw::PluginKind::model, "eightpoint", "1.0.0",
            "eight point masses per link at all vertices of the paper's box centred at O_{i+1} (one redundant)",
            cfw::point_set::mass_options(), ""};
  }

 private:
  std::vector<std::vector<cfw::Vector3>> positions(const cfw::Robot& robot) override {
    return cfw::point_set::box_vertices("eightpoint", robot, kVertexSigns);
  }
};

}  // namespace

CFW_EXPORT_MODEL(EightPointModel)
