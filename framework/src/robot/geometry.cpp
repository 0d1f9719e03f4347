// Link geometry: inside tests, voxels, mesh files, mesh URIs and the inertia-fit verdict (issue 13).
#include "memory.hpp"

#include <cfw/error.hpp>
#include <cfw/geometry.hpp>
#include <cfw/io.hpp>
#include <cfw/least_squares.hpp>
#include <cfw/robot.hpp>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>

namespace cfw {

namespace {

namespace fs = std::filesystem;

// ---- Inside test of a closed mesh: signed crossings of a vertical ray ----------------------------
//
// The ray {(x, y, z') : z' < z} meets each triangle whose projection onto the xy plane holds (x, y).
// Points on a projected edge or vertex are given to exactly one of the triangles sharing it (the
// rasteriser's top-left rule, with each edge's value computed in one canonical order so that both
// triangles see the same number), so a closed surface is crossed consistently on every ray.

// Twice the signed area of (a, b, (x, y)) projected, computed from the endpoints in canonical order.
double edge_value(const Vector3& a, const Vector3& b, double x, double y) {
  const bool swap = a.x() > b.x() || (a.x() == b.x() && a.y() > b.y());
  const Vector3& u = swap ? b : a;
  const Vector3& v = swap ? a : b;
  const double value = (v.x() - u.x()) * (y - u.y()) - (v.y() - u.y()) * (x - u.x());
  return swap ? -value : value;
}

// Edge u -> v of a counter-clockwise (projected) triangle owns the points on it when it is a
// left edge or a top edge; the neighbour traverses it the other way and does not.
bool owns_edge(const Vector3& u, const Vector3& v) {
  const double dx = v.x() - u.x(), dy = v.y() - u.y();
  return dy < 0 || (dy == 0 && dx < 0);
}

struct Crossing {
  double z;
  int sign;  // +1: the surface faces up there (leaving the inside going up), -1: faces down
};

// The crossing of the vertical line through (x, y) with triangle (a, b, c), if any.
bool cross(const Vector3& a, const Vector3& b, const Vector3& c, double x, double y, Crossing& out) {
  const double area = edge_value(a, b, c.x(), c.y());
  if (area == 0) return false;  // seen edge-on: its neighbours own the line
  const double s = area > 0 ? 1 : -1;
  // Weights of a, b, c: the edge opposite each vertex, made positive inside.
  const double wa = s * edge_value(b, c, x, y), wb = s * edge_value(c, a, x, y), wc = s * edge_value(a, b, x, y);
  const auto inside = [&](double w, const Vector3& u, const Vector3& v) {
    return w > 0 || (w == 0 && (s > 0 ? owns_edge(u, v) : owns_edge(v, u)));
  };
  if (!inside(wa, b, c) || !inside(wb, c, a) || !inside(wc, a, b)) return false;
  out = {(wa * a.z() + wb * b.z() + wc * c.z()) / (wa + wb + wc), static_cast<int>(s)};
  return true;
}

// Non-zero winding (outward or inward oriented meshes alike) below height z.
bool inside_by_crossings(int crossings_sum) { return crossings_sum != 0; }

// ---- Open meshes: the generalized winding number (Jacobson, Kavan & Sorkine-Hornung 2013) ------

// Solid angle of triangle (a, b, c) seen from p (Van Oosterom & Strackee 1983), over 4 pi.
double winding_number(const std::vector<Vector3>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                      const Vector3& p) {
  double total = 0;
  for (const Eigen::Vector3i& t : triangles) {
    const Vector3 a = vertices[t[0]] - p, b = vertices[t[1]] - p, c = vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2 * std::atan2(numerator, denominator);
  }
  return total / (4 * std::numbers::pi);
}

bool mesh_contains(const Shape& mesh, const Vector3& p) {  // p in the shape frame
  if (!mesh.closed) return std::abs(winding_number(mesh.vertices, mesh.triangles, p)) >= 0.5;
  int sum = 0;
  Crossing crossing{};
  for (const Eigen::Vector3i& t : mesh.triangles)
    if (cross(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], p.x(), p.y(), crossing) &&
        crossing.z < p.z())
      sum += crossing.sign;
  return inside_by_crossings(sum);
}

// Points whose convex hull holds the shape, in L_i (for bounds and the bounding ellipsoid).
std::vector<Vector3> hull_points(const Shape& shape) {
  std::vector<Vector3> local;
  const Vector3 half = 0.5 * shape.size;
  switch (shape.kind) {
    case Shape::Kind::box:
      for (int k = 0; k < 8; ++k)
        local.emplace_back((k & 1 ? 1 : -1) * half.x(), (k & 2 ? 1 : -1) * half.y(), (k & 4 ? 1 : -1) * half.z());
      break;
    case Shape::Kind::cylinder:
    case Shape::Kind::sphere: {
      // A regular 32-gon prism around the circle (radius r / cos(pi/32)); a sphere sits in the
      // cylinder of its diameter.
      constexpr int kSides = 32;
      const double r = shape.size.x() / std::cos(std::numbers::pi / kSides);
      const double h = shape.kind == Shape::Kind::cylinder ? 0.5 * shape.size.z() : shape.size.x();
      for (int k = 0; k < kSides; ++k) {
        const double angle = 2 * std::numbers::pi * k / kSides;
        for (const double z : {-h, h}) local.emplace_back(r * std::cos(angle), r * std::sin(angle), z);
      }
      break;
    }
    case Shape::Kind::mesh: local = shape.vertices; break;
  }
  for (Vector3& p : local) p = shape.placement * p;
  return local;
}

}  // namespace

// ---- Shape and LinkGeometry ----------------------------------------------------------------------

bool Shape::contains(const Vector3& point) const {
  const Vector3 p = placement.inverse() * point;
  switch (kind) {
    case Kind::box: return (p.cwiseAbs().array() <= 0.5 * size.array()).all();
    case Kind::cylinder: return p.head<2>().norm() <= size.x() && std::abs(p.z()) <= 0.5 * size.z();
    case Kind::sphere: return p.norm() <= size.x();
    case Kind::mesh: return mesh_contains(*this, p);
  }
  return false;
}

Eigen::AlignedBox3d Shape::bounds() const {
  Eigen::AlignedBox3d box;
  if (kind == Kind::sphere) {
    box.extend(placement.translation - Vector3::Constant(size.x()));
    box.extend(placement.translation + Vector3::Constant(size.x()));
    return box;
  }
  if (kind == Kind::cylinder) {  // exact: the end discs' extents along each axis
    const Vector3 axis = placement.rotation.col(2);
    const Vector3 radial = size.x() * (Vector3::Ones() - axis.cwiseProduct(axis)).cwiseMax(0).cwiseSqrt();
    for (const double end : {-0.5, 0.5}) {
      const Vector3 centre = placement.translation + end * size.z() * axis;
      box.extend(centre - radial);
      box.extend(centre + radial);
    }
    return box;
  }
  for (const Vector3& p : hull_points(*this)) box.extend(p);
  return box;
}

double Shape::volume() const {
  switch (kind) {
    case Kind::box: return size.prod();
    case Kind::cylinder: return std::numbers::pi * size.x() * size.x() * size.z();
    case Kind::sphere: return 4.0 / 3.0 * std::numbers::pi * std::pow(size.x(), 3);
    case Kind::mesh: {
      if (!closed) return std::numeric_limits<double>::quiet_NaN();
      double six_volume = 0;  // divergence theorem: sum of signed tetrahedra from the origin
      for (const Eigen::Vector3i& t : triangles)
        six_volume += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
      return std::abs(six_volume) / 6;
    }
  }
  return 0;
}

std::string Shape::describe() const {
  switch (kind) {
    case Kind::box: return fmt::format("box {:.4g} x {:.4g} x {:.4g} m", size.x(), size.y(), size.z());
    case Kind::cylinder: return fmt::format("cylinder r {:.4g} m, length {:.4g} m", size.x(), size.z());
    case Kind::sphere: return fmt::format("sphere r {:.4g} m", size.x());
    case Kind::mesh:
      return fmt::format("mesh {} ({} triangles, {})", source, triangles.size(),
                         closed ? "closed" : "open: inside by winding number >= 1/2");
  }
  return "";
}

bool LinkGeometry::contains(const Vector3& point) const {
  return std::any_of(shapes.begin(), shapes.end(), [&](const Shape& shape) { return shape.contains(point); });
}

Eigen::AlignedBox3d LinkGeometry::bounds() const {
  Eigen::AlignedBox3d box;
  for (const Shape& shape : shapes) box.extend(shape.bounds());
  return box;
}

// ---- Voxels --------------------------------------------------------------------------------------

namespace {

struct Grid {
  Vector3 origin;  // centre of cell (0, 0, 0)
  double size = 0;
  std::array<Index, 3> count{};
  Index index(Index i, Index j, Index k) const { return (k * count[1] + j) * count[0] + i; }
  Vector3 centre(Index i, Index j, Index k) const {
    return origin + size * Vector3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
  }
  // Cells whose centre coordinate along `axis` lies in [low, high].
  std::pair<Index, Index> range(int axis, double low, double high) const {
    const Index first = std::max<Index>(0, static_cast<Index>(std::ceil((low - origin[axis]) / size)));
    const Index last = std::min<Index>(count[axis] - 1, static_cast<Index>(std::floor((high - origin[axis]) / size)));
    return {first, last};
  }
};

// A closed mesh by columns: every triangle adds its crossing to the columns it covers, then each
// column is swept upwards once.
void fill_closed_mesh(const Shape& mesh, const Grid& grid, std::vector<char>& inside) {
  std::vector<Vector3> vertices;  // in L_i
  for (const Vector3& v : mesh.vertices) vertices.push_back(mesh.placement * v);
  std::vector<std::vector<Crossing>> columns(static_cast<std::size_t>(grid.count[0] * grid.count[1]));
  Crossing crossing{};
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vector3 &a = vertices[t[0]], &b = vertices[t[1]], &c = vertices[t[2]];
    const auto [i0, i1] = grid.range(0, std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}));
    const auto [j0, j1] = grid.range(1, std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()}));
    for (Index j = j0; j <= j1; ++j)
      for (Index i = i0; i <= i1; ++i) {
        const Vector3 centre = grid.centre(i, j, 0);
        if (cross(a, b, c, centre.x(), centre.y(), crossing))
          columns[static_cast<std::size_t>(j * grid.count[0] + i)].push_back(crossing);
      }
  }
  for (Index j = 0; j < grid.count[1]; ++j)
    for (Index i = 0; i < grid.count[0]; ++i) {
      std::vector<Crossing>& column = columns[static_cast<std::size_t>(j * grid.count[0] + i)];
      if (column.empty()) continue;
      std::sort(column.begin(), column.end(), [](const Crossing& x, const Crossing& y) { return x.z < y.z; });
      std::size_t next = 0;
      int sum = 0;
      for (Index k = 0; k < grid.count[2]; ++k) {
        const double z = grid.centre(i, j, k).z();
        for (; next < column.size() && column[next].z < z; ++next) sum += column[next].sign;
        if (inside_by_crossings(sum)) inside[static_cast<std::size_t>(grid.index(i, j, k))] = 1;
      }
    }
}

// Any other shape: its inside test at every cell centre within its bounds.
void fill_by_test(const Shape& shape, const Grid& grid, std::vector<char>& inside) {
  const Eigen::AlignedBox3d box = shape.bounds();
  const auto [i0, i1] = grid.range(0, box.min().x(), box.max().x());
  const auto [j0, j1] = grid.range(1, box.min().y(), box.max().y());
  const auto [k0, k1] = grid.range(2, box.min().z(), box.max().z());
  for (Index k = k0; k <= k1; ++k)
    for (Index j = j0; j <= j1; ++j)
      for (Index i = i0; i <= i1; ++i) {
        char& cell = inside[static_cast<std::size_t>(grid.index(i, j, k))];
        if (!cell && shape.contains(grid.centre(i, j, k))) cell = 1;
      }
}

}  // namespace

VoxelGrid voxelize(const LinkGeometry& geometry, double resolution, const std::string& what) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    throw InputError(fmt::format("{}: voxel resolution must be a positive number of metres, got {}", what, resolution));
  if (geometry.empty())
    throw InputError(fmt::format("{}: has no geometry to voxelize (URDF: <collision> or <visual> elements, see "
                                 "--geometry; native YAML: a geometry: list)", what));
  const Eigen::AlignedBox3d box = geometry.bounds();
  Grid grid;
  grid.size = resolution;
  double cells = 1;
  for (int axis = 0; axis < 3; ++axis) {
    const double extent = box.max()[axis] - box.min()[axis];
    // Round-off must not add a layer of cells whose centres lie on the faces (0.1 / 0.01 is
    // 10.000000000000002; meshes are read in single precision): 1e-6 of a cell is given up.
    const double count = std::max(1.0, std::ceil(extent / resolution * (1 - 1e-6)));
    cells *= count;
    // Centred on the bounding box, so that a symmetric geometry gets a symmetric grid.
    grid.origin[axis] = 0.5 * (box.min()[axis] + box.max()[axis]) - 0.5 * (count - 1) * resolution;
    grid.count[static_cast<std::size_t>(axis)] = static_cast<Index>(std::min(count, 1e15));
  }
  // A flag per cell, a centre per cell inside (at most all), a column of crossings per xy cell.
  const double bytes = cells * (1 + sizeof(Vector3)) +
                       static_cast<double>(grid.count[0]) * static_cast<double>(grid.count[1]) * 64;
  require_memory(bytes, fmt::format("{}: voxels of {} m ({:.3g} cells in the {:.3g} x {:.3g} x {:.3g} m bounding box)",
                                    what, resolution, cells, box.sizes().x(), box.sizes().y(), box.sizes().z()));
  std::vector<char> inside(static_cast<std::size_t>(cells), 0);
  for (const Shape& shape : geometry.shapes) {
    if (shape.kind == Shape::Kind::mesh && shape.closed) fill_closed_mesh(shape, grid, inside);
    else fill_by_test(shape, grid, inside);
  }
  VoxelGrid voxels;
  voxels.size = resolution;
  for (Index k = 0; k < grid.count[2]; ++k)
    for (Index j = 0; j < grid.count[1]; ++j)
      for (Index i = 0; i < grid.count[0]; ++i)
        if (inside[static_cast<std::size_t>(grid.index(i, j, k))]) voxels.centres.push_back(grid.centre(i, j, k));
  return voxels;
}

// ---- Mesh files ----------------------------------------------------------------------------------

Shape read_mesh(const std::string& file, const Vector3& scale, const std::string& what) {
  Assimp::Importer importer;
  // ROS convention: a COLLADA file's axes are the link's, whatever its up_axis says (its unit applies).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Read as every input file is (regular, at most kMaxInputFileBytes, remembered so that no output
  // replaces it), then parsed from memory; the extension tells assimp the format.
  std::string bytes;
  try {
    bytes = read_text_file(file, "mesh");
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", what, e.what()));
  }
  const std::string extension = std::filesystem::path(file).extension().string();
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), aiProcess_Triangulate |
                                                         aiProcess_PreTransformVertices | aiProcess_SortByPType,
                                                     extension.empty() ? "" : extension.c_str() + 1);
  if (scene == nullptr)
    throw InputError(fmt::format("{}: mesh '{}' cannot be read: {}", what, file, importer.GetErrorString()));
  Shape shape;
  shape.kind = Shape::Kind::mesh;
  shape.source = file;
  // Weld vertices by exact position: STL repeats each vertex per triangle.
  std::map<std::array<double, 3>, int> index_of;
  const auto weld = [&](const aiVector3D& v) {
    const Vector3 p = Vector3(v.x, v.y, v.z).cwiseProduct(scale);
    const auto [it, added] = index_of.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, static_cast<int>(shape.vertices.size()));
    if (added) shape.vertices.push_back(p);
    return it->second;
  };
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no volume
      const Eigen::Vector3i t(weld(mesh.mVertices[face.mIndices[0]]), weld(mesh.mVertices[face.mIndices[1]]),
                              weld(mesh.mVertices[face.mIndices[2]]));
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) shape.triangles.push_back(t);
    }
  }
  if (shape.triangles.empty()) throw InputError(fmt::format("{}: mesh '{}' has no triangles", what, file));
  // Closed: every edge used as often in one direction as in the other (a consistently oriented
  // surface without boundary; edges where two parts touch, used twice each way, are fine), so
  // that the winding number, and the crossing test, are defined everywhere off the surface.
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : shape.triangles)
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  shape.closed = std::all_of(directed.begin(), directed.end(), [&](const auto& entry) {
    const auto reverse = directed.find({entry.first.second, entry.first.first});
    return reverse != directed.end() && reverse->second == entry.second;
  });
  const double diagonal = shape.bounds().diagonal().norm();
  if (shape.closed && !(shape.volume() > 1e-9 * std::pow(diagonal, 3)))
    throw InputError(fmt::format("{}: mesh '{}' encloses zero volume ({:.3g} m^3; scale {} {} {})", what, file,
                                 shape.volume(), scale.x(), scale.y(), scale.z()));
  if (!(diagonal > 0)) throw InputError(fmt::format("{}: mesh '{}' has zero extent", what, file));
  return shape;
}

// ---- Mesh URIs -----------------------------------------------------------------------------------

GeometryOptions::Elements geometry_elements(const std::string& name) {
  if (name == "collision") return GeometryOptions::Elements::collision;
  if (name == "visual") return GeometryOptions::Elements::visual;
  if (name == "none") return GeometryOptions::Elements::none;
  throw InputError(fmt::format("--geometry: expected collision, visual or none, got '{}'", name));
}

namespace {

// CFW_PACKAGE_PATH: directories separated by ':', each a package (named by its folder) or a
// folder of packages, as ROS_PACKAGE_PATH.
std::vector<std::string> package_path_variable() {
  std::vector<std::string> directories;
  const char* value = std::getenv("CFW_PACKAGE_PATH");
  std::string rest = value ? value : "";
  for (std::size_t at; !rest.empty(); rest = at == std::string::npos ? "" : rest.substr(at + 1)) {
    at = rest.find(':');
    if (const std::string entry = rest.substr(0, at); !entry.empty()) directories.push_back(entry);
  }
  return directories;
}

std::vector<std::string> package_candidates(const std::string& package, const std::string& rest,
                                            const std::string& base_directory, const GeometryOptions& options) {
  std::vector<std::string> candidates;
  for (const auto& [name, directory] : options.package_paths)
    if (name == package) candidates.push_back((fs::path(directory) / rest).string());
  for (const std::string& directory : package_path_variable()) {
    if (fs::path(directory).filename() == package) candidates.push_back((fs::path(directory) / rest).string());
    candidates.push_back((fs::path(directory) / package / rest).string());
  }
  // A robot file inside its package: the nearest enclosing folder of that name.
  std::error_code error;  // "" is the current directory
  for (fs::path at = fs::absolute(base_directory.empty() ? "." : base_directory, error).lexically_normal();
       !error && !at.empty() && at != at.root_path(); at = at.parent_path())
    if (at.filename() == package) {
      candidates.push_back((at / rest).string());
      break;
    }
  return candidates;
}

}  // namespace

std::string resolve_mesh_uri(const std::string& uri, const std::string& base_directory, const GeometryOptions& options,
                             const std::string& what) {
  std::vector<std::string> candidates;
  std::string hint;
  if (uri.starts_with("package://")) {
    const std::string path = uri.substr(10);
    const std::size_t slash = path.find('/');
    if (slash == std::string::npos || slash == 0)
      throw InputError(fmt::format("{}: mesh URI '{}': expected package://PACKAGE/PATH", what, uri));
    candidates = package_candidates(path.substr(0, slash), path.substr(slash + 1), base_directory, options);
    hint = fmt::format(" (give --package-path {}=DIR or set CFW_PACKAGE_PATH)", path.substr(0, slash));
  } else if (uri.starts_with("file://")) {
    candidates.push_back((fs::path(base_directory) / uri.substr(7)).string());
  } else if (uri.find("://") != std::string::npos) {
    throw InputError(fmt::format("{}: mesh URI '{}': cfw reads package://, file:// and plain paths", what, uri));
  } else {
    candidates.push_back((fs::path(base_directory) / uri).string());
  }
  for (const std::string& candidate : candidates) {
    std::error_code error;
    if (fs::is_regular_file(candidate, error)) return candidate;
  }
  throw InputError(fmt::format("{}: mesh '{}' not found; tried: {}{}", what, uri,
                               candidates.empty() ? "nowhere" : fmt::format("{}", fmt::join(candidates, ", ")), hint));
}

// ---- Does the inertia fit? -----------------------------------------------------------------------

namespace {

constexpr double kFitTolerance = 1e-9;  // relative to mass * size^2: the grid fit and the ellipsoid margin

// Pseudo-inertia [[Sigma, h], [h^T, m]] about L_i's origin from the ten parameters.
Eigen::Matrix4d pseudo_inertia(const LinkParameters& p) {
  const Matrix3 inertia = inertia_about_origin(p);
  Eigen::Matrix4d J = Eigen::Matrix4d::Zero();
  J.topLeftCorner<3, 3>() = 0.5 * inertia.trace() * Matrix3::Identity() - inertia;
  J.topRightCorner<3, 1>() = p.segment<3>(inertial::first_moment);
  J.bottomLeftCorner<1, 3>() = p.segment<3>(inertial::first_moment).transpose();
  J(3, 3) = p[inertial::mass];
  return J;
}

Eigen::Matrix<double, 10, 1> upper_triangle(const Eigen::Matrix4d& J) {
  Eigen::Matrix<double, 10, 1> entries;
  int n = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = r; c < 4; ++c) entries[n++] = (r == c ? 1.0 : std::sqrt(2.0)) * J(r, c);  // Frobenius-preserving
  return entries;
}

// Minimum-volume ellipsoid around points (Khachiyan's algorithm), then grown until every point is
// inside, so that containment holds whatever the iteration reached.
void bounding_ellipsoid(const std::vector<Vector3>& points, Vector3& centre, Matrix3& shape) {
  const std::size_t n = points.size();
  Eigen::Matrix<double, 4, Eigen::Dynamic> lifted(4, static_cast<Index>(n));
  for (std::size_t k = 0; k < n; ++k) lifted.col(static_cast<Index>(k)) << points[k], 1;
  Vector weights = Vector::Constant(static_cast<Index>(n), 1.0 / static_cast<double>(n));
  for (int iteration = 0; iteration < 2000; ++iteration) {
    const Eigen::Matrix4d X = lifted * weights.asDiagonal() * lifted.transpose();
    const Eigen::LDLT<Eigen::Matrix4d> solve(X);
    const Vector M = (lifted.array() * solve.solve(lifted).array()).colwise().sum().transpose();
    Index j = 0;
    const double largest = M.maxCoeff(&j);
    const double step = (largest - 4) / (4 * (largest - 1));
    if (!(step > 1e-7)) break;
    weights *= 1 - step;
    weights[j] += step;
  }
  centre = Vector3::Zero();
  for (std::size_t k = 0; k < n; ++k) centre += weights[static_cast<Index>(k)] * points[k];
  Matrix3 scatter = -centre * centre.transpose();
  for (std::size_t k = 0; k < n; ++k) scatter += weights[static_cast<Index>(k)] * points[k] * points[k].transpose();
  // Degenerate point sets (a flat box): thicken so that S stays finite.
  scatter += 1e-12 * std::max(scatter.trace(), 1e-300) * Matrix3::Identity();
  shape = scatter.inverse() / 3;
  double reach = 0;
  for (const Vector3& p : points) reach = std::max(reach, (p - centre).dot(shape * (p - centre)));
  shape /= reach;
}

}  // namespace

std::string InertiaFit::describe() const {
  switch (verdict) {
    case Verdict::fits: return "fits";
    case Verdict::cannot_fit: return "cannot fit (outside the bounding ellipsoid)";
    case Verdict::undecided: return "undecided";
  }
  return "";
}

InertiaFit check_inertia_fit(const LinkGeometry& geometry, const LinkParameters& parameters, std::size_t grid_points) {
  InertiaFit fit;
  const double mass = parameters[inertial::mass];
  if (geometry.empty() || !(mass > 0)) return fit;
  // Work about the geometry's centre in units of its half-diagonal: every entry of J is then O(mass).
  const Eigen::AlignedBox3d box = geometry.bounds();
  const Vector3 middle = box.center();
  const double size = std::max(0.5 * box.diagonal().norm(), 1e-12);
  Eigen::Matrix4d to_local = Eigen::Matrix4d::Identity();
  to_local.topLeftCorner<3, 3>() /= size;
  to_local.topRightCorner<3, 1>() = -middle / size;
  const Eigen::Matrix4d J = to_local * pseudo_inertia(parameters) * to_local.transpose() / mass;

  std::vector<Vector3> hull;
  for (const Shape& shape : geometry.shapes)
    for (const Vector3& p : hull_points(shape)) hull.push_back((p - middle) / size);
  Vector3 centre;
  Matrix3 S;
  bounding_ellipsoid(hull, centre, S);
  fit.ellipsoid_centre = middle + size * centre;
  fit.ellipsoid_shape = S / (size * size);
  Eigen::Matrix4d Q;
  Q.topLeftCorner<3, 3>() = -S;
  Q.topRightCorner<3, 1>() = S * centre;
  Q.bottomLeftCorner<1, 3>() = (S * centre).transpose();
  Q(3, 3) = 1 - centre.dot(S * centre);
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(J, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  fit.ellipsoid_margin = std::min(smallest, (Q * J).trace());
  if (fit.ellipsoid_margin < -kFitTolerance) {
    fit.verdict = InertiaFit::Verdict::cannot_fit;
    return fit;
  }

  // Non-negative point masses at voxel centres: a cell about (bounding box volume / grid_points)^(1/3).
  const double cell = std::cbrt(std::max(box.volume(), std::pow(size, 3) * 1e-9) / static_cast<double>(grid_points));
  const VoxelGrid grid = voxelize(geometry, cell, "inertia fit");
  fit.grid_points = grid.centres.size();
  fit.grid_size = grid.size;
  if (grid.centres.empty()) return fit;
  Matrix K(10, static_cast<Index>(grid.centres.size()));
  for (std::size_t k = 0; k < grid.centres.size(); ++k) {
    Eigen::Vector4d q;
    q << (grid.centres[k] - middle) / size, 1;
    K.col(static_cast<Index>(k)) = upper_triangle(q * q.transpose());
  }
  const Vector target = upper_triangle(J);
  const Vector weights = nonnegative_least_squares(K, target);
  fit.residual = (K * weights - target).norm();
  if (fit.residual <= kFitTolerance) fit.verdict = InertiaFit::Verdict::fits;
  return fit;
}

}  // namespace cfw
