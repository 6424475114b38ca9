// IDL <-> Eigen conversions, in one place. Algorithm libraries never see IDL types: each
// process converts at its DDS edge with these functions.
#pragma once

#include "rimp/dds/topics.hpp"
#include "rimp/geometry/polygon.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace rimp::dds {

msg::Point2 toMsg(const geometry::Vec2& p);
geometry::Vec2 fromMsg(const msg::Point2& p);

msg::Pose2 toMsg(const geometry::Pose2& pose);
geometry::Pose2 fromMsg(const msg::Pose2& pose);

/// 2x2 matrix <-> row-major double[4] (the contract's covariance layout).
std::array<double, 4> toRowMajor(const Eigen::Matrix2d& m);
Eigen::Matrix2d fromRowMajor(const std::array<double, 4>& a);

msg::Polygon toMsg(const geometry::Polygon& polygon, const std::string& name = "");
geometry::Polygon fromMsg(const msg::Polygon& polygon);

msg::Disk toMsg(const geometry::Disk& disk, const std::string& name = "");
geometry::Disk fromMsg(const msg::Disk& disk);

/// Every number finite (for rejecting malformed messages from other processes).
bool allFinite(const msg::Point2& p);
bool allFinite(const std::array<double, 4>& a);

}  // namespace rimp::dds
