// A serial chain. Each link i carries a frame L_i; the joint that moves it has a frame J_i fixed
// to the parent (L_{i-1}, or the base frame for the first link) whose z axis is the joint axis:
//   L_{i-1} -> L_i  =  joint_placement * Motion(q_i) * link_placement,
// with Motion a rotation about (revolute) or a translation along (prismatic) J_i's z. Link data
// (COM, inertia) are given in L_i; reactions are taken at J_i's origin, in J_i's axes.
//   standard DH (the paper's appendix): J_i = F_i, L_i = F_{i+1}, joint_placement = identity,
//     link_placement = Rz(theta) Tz(b) Tx(a) Rx(alpha).
//   modified DH (Craig): J_i = L_i at q = 0, joint_placement = Rx(alpha) Tx(a) Rz(theta) Tz(b)
//     (a, alpha of the previous link, as Craig tabulates them), link_placement = identity.
//   URDF: joint_placement = <origin> then a rotation taking z onto <axis>; L_i is the URDF link frame.
#pragma once

#include <cfw/geometry.hpp>
#include <cfw/placement.hpp>
#include <cfw/types.hpp>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cfw {

enum class JointType { revolute, prismatic };

enum class DhConvention { standard, modified };
struct DhParameters {
  DhConvention convention = DhConvention::standard;
  double a = 0, b = 0, alpha = 0, theta = 0;  // metres and radians; b (prismatic) or theta
                                              // (revolute) is the offset added to q_i
};

// What the robot file says about the joint that moves a link: shown in the joint table, and the
// limits the trajectory is checked against (none in the native YAML format).
struct JointLimits {
  double lower = -std::numeric_limits<double>::infinity();  // rad or m
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();  // rad/s or m/s, a bound on |qd|
  bool bounded() const { return lower > -std::numeric_limits<double>::infinity() && upper < std::numeric_limits<double>::infinity(); }
};
struct FileJoint {
  std::string name;                   // the joint's name in the file (empty for the native format)
  std::string type;                   // as the file says: revolute, continuous, prismatic, hinge, slide
  Vector3 axis = Vector3::UnitZ();    // in the frame of the link it leaves
  JointLimits limits;
  std::vector<std::string> merged;    // links of the file fixed or locked to the moved link
};

// A joint of the chain that follows another (URDF <mimic>): q = multiplier * q_leader + offset.
struct Mimic {
  Index leader = 0;  // index of the leading link in Robot::links (always an earlier or later chain link)
  double multiplier = 1, offset = 0;
};

struct Link {
  std::string name;
  JointType joint = JointType::revolute;
  FileJoint file_joint;
  std::optional<Mimic> mimic;
  Placement joint_placement;       // J_i in L_{i-1}
  Placement link_placement;        // L_i in J_i moved by q_i
  std::optional<DhParameters> dh;  // when the link was described by DH parameters
  double mass = 0;
  Vector3 com = Vector3::Zero();          // from L_i's origin, in L_i
  Matrix3 inertia_com = Matrix3::Zero();  // about the COM, in L_i axes (tensor)
  LinkGeometry geometry;                  // where its material may be (empty when the file gives none)
};

// Sets a link's placements (and `dh`) from DH parameters of either convention.
void set_dh_parameters(Link& link, const DhParameters& dh);

struct UrdfOrigin;

// A joint of the file off the chosen chain, held at a value (--lock JOINT=VALUE, or the default).
struct LockedJoint {
  std::string name;
  double value = 0;     // rad or m
  std::string reason;   // "--lock", "default 0 clamped into its limits", "mimics 'j'", "--fixed-base"
};

struct Robot {
  std::string name;
  std::string source;  // file it was read from, or "<built-in>"
  Vector3 gravity{0, 0, -9.81};  // in the base frame
  std::vector<Link> links;
  std::shared_ptr<const UrdfOrigin> urdf;  // set when read from URDF (cfw/urdf.hpp)
  std::vector<LockedJoint> locked;         // joints of the file off the chain, in file order
  std::vector<std::string> warnings;       // what the loader accepted but the user should know

  Index joint_count() const { return static_cast<Index>(links.size()); }
  // The ten inertial parameters of every link stacked (see types.hpp for their order).
  Vector inertial_parameters() const;
  // A copy whose links carry the given stacked inertial parameters (must describe positive masses).
  Robot with_inertial_parameters(const Vector& parameters) const;
};

// Ten inertial parameters about L_i's origin from mass, COM and inertia about the COM, and back.
Eigen::Matrix<double, 10, 1> link_parameters(double mass, const Vector3& com, const Matrix3& inertia_com);
struct MassProperties {
  double mass = 0;
  Vector3 com = Vector3::Zero();
  Matrix3 inertia_com = Matrix3::Zero();
};
MassProperties mass_properties(const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>& parameters);
// Inertia tensor about L_i's origin from the parameter vector.
Matrix3 inertia_about_origin(const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>& parameters);

// Physical realizability of one link's inertial parameters (NOTES.md 5). Round-off is allowed on
// the link's own scale, kRealizabilityTolerance x mass x size^2 (kg m^2), with size the larger of
// the mass's RMS distance from L_i's origin and `size` (the link's geometry, when it has one): a
// point mass's zero principal moments (about 1e-18 after round-off) are then exactly "degenerate",
// never "not realizable", and a solid link's moments are far above the allowance.
inline constexpr double kRealizabilityTolerance = 1e-9;
struct Realizability {
  // How many dimensions the mass spans about its COM: 3 a solid body; 2 a lamina (all mass in a
  // plane), 1 a line (a thin rod), 0 a point: these are realizable only as idealisations.
  enum class Extent { point = 0, line = 1, plane = 2, solid = 3 };
  bool positive_mass = false;
  bool inertia_positive_definite = false;  // inertia about the COM (a zero moment within the allowance passes)
  bool triangle_inequality = false;        // principal moments: each <= sum of the other two
  bool pseudo_inertia_psd = false;         // 4x4 pseudo-inertia about L_i's origin
  Extent extent = Extent::solid;           // meaningful when realizable()
  Vector3 principal_moments = Vector3::Zero();
  double tolerance = 0;                    // the allowance used, kg m^2
  bool realizable() const { return positive_mass && inertia_positive_definite && triangle_inequality; }
  bool degenerate() const { return realizable() && extent != Extent::solid; }
  std::string describe() const;  // one line in plain words
};
// `size` (m): the link's extent from L_i's origin when its geometry is known, else 0.
Realizability check_realizability(const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>& parameters, double size = 0);
// The size check_realizability uses for a link: its geometry's farthest point from L_i's origin (0: none).
double realizability_size(const Link& link);

// Which serial chain of a robot file whose joints form a tree (URDF, MJCF): --base, --tip, --lock,
// --fixed-base. Empty: the file's root, and the one chain its moving joints form.
struct ChainSelection {
  std::string base, tip;                              // link (MJCF: body) names
  std::vector<std::pair<std::string, double>> locks;  // joint name, value (rad or m)
  bool fixed_base = false;                            // weld floating and planar joints at their origin
  bool empty() const { return base.empty() && tip.empty() && locks.empty() && !fixed_base; }
};

// Reads a robot file: URDF (.urdf), MJCF (.xml, <mujoco>) or the native YAML format (documented in
// docs/formats.md). Throws InputError naming file, line, field; a selection for a YAML robot is an error.
// `geometry` chooses the URDF elements read as link geometry (YAML robots: their geometry: lists).
Robot load_robot(const std::string& path, const ChainSelection& selection = {}, const GeometryOptions& geometry = {});
// A link's `geometry:` list is always read; `geometry` gives its package paths.
Robot parse_robot(const std::string& text, const std::string& source_name, const GeometryOptions& geometry = {});
// The paper's PUMA 560 (data/robots/puma560.yaml, embedded at build time).
Robot default_robot();
const std::string& default_robot_text();

}  // namespace cfw
