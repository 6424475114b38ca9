#include "rimp/dds/convert.hpp"

#include <cmath>

namespace rimp::dds {

msg::Point2 toMsg(const geometry::Vec2& p) {
  msg::Point2 m;
  m.x(p.x());
  m.y(p.y());
  return m;
}

geometry::Vec2 fromMsg(const msg::Point2& p) { return {p.x(), p.y()}; }

msg::Pose2 toMsg(const geometry::Pose2& pose) {
  msg::Pose2 m;
  m.x(pose.position.x());
  m.y(pose.position.y());
  m.psi(pose.psi);
  return m;
}

geometry::Pose2 fromMsg(const msg::Pose2& pose) {
  return geometry::Pose2{{pose.x(), pose.y()}, pose.psi()};
}

std::array<double, 4> toRowMajor(const Eigen::Matrix2d& m) {
  return {m(0, 0), m(0, 1), m(1, 0), m(1, 1)};
}

Eigen::Matrix2d fromRowMajor(const std::array<double, 4>& a) {
  Eigen::Matrix2d m;
  m << a[0], a[1], a[2], a[3];
  return m;
}

msg::Polygon toMsg(const geometry::Polygon& polygon, const std::string& name) {
  msg::Polygon m;
  m.name(name);
  m.vertices().reserve(polygon.size());
  for (const auto& v : polygon) m.vertices().push_back(toMsg(v));
  return m;
}

geometry::Polygon fromMsg(const msg::Polygon& polygon) {
  geometry::Polygon out;
  out.reserve(polygon.vertices().size());
  for (const auto& v : polygon.vertices()) out.push_back(fromMsg(v));
  return out;
}

msg::Disk toMsg(const geometry::Disk& disk, const std::string& name) {
  msg::Disk m;
  m.name(name);
  m.center(toMsg(disk.center));
  m.radius(disk.radius);
  return m;
}

geometry::Disk fromMsg(const msg::Disk& disk) { return {fromMsg(disk.center()), disk.radius()}; }

bool allFinite(const msg::Point2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

bool allFinite(const std::array<double, 4>& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace rimp::dds
