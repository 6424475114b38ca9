// Validation of every message of the contract at its receiver (the DDS edge).
//
// A message from another process is input like a scenario file: it can hold NaN, a covariance
// that is not one, an enum value the IDL does not define, an object id outside the scenario,
// a sequence of a billion elements, or a header.seq that goes backwards. validate(m, context)
// names the first such problem (field path and why) as a Rejection; Node::subscribe runs it,
// with a SequenceTracker per reader, before any callback sees the sample, so a rejected sample
// is never used. Rejections are counted per topic and reason in NodeStatus and logged through a
// RateLimiter (the first of each reason at once, then at most one line per second with the
// count), so a peer that floods bad samples cannot flood the log.
#pragma once

#include "rimp/dds/topics.hpp"

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace rimp::dds {

/// Why a sample was rejected. `reason` is a short code (one of the kReason* constants), the
/// key of the NodeStatus counters; `message` says which field and why, for people.
struct Rejection {
  std::string reason;
  std::string message;
};

inline constexpr const char* kReasonNonFinite = "non_finite";    ///< NaN or infinity
inline constexpr const char* kReasonNotPsd = "not_psd";          ///< covariance not symmetric PSD
inline constexpr const char* kReasonBadEnum = "bad_enum";        ///< value the IDL does not define
inline constexpr const char* kReasonBadId = "bad_id";            ///< id 0 where invalid, or unknown object
inline constexpr const char* kReasonTooLarge = "too_large";      ///< sequence or string beyond its limit
inline constexpr const char* kReasonOutOfRange = "out_of_range"; ///< e.g. a negative radius, dt <= 0
inline constexpr const char* kReasonBadSeq = "bad_seq";          ///< header.seq 0 or not increasing

/// Upper bounds of sequence and string lengths in messages. Each is far beyond what a run
/// produces (and at least the scenario limit it mirrors, see deploy/scenarios/README.md), so only
/// a broken or hostile writer reaches one; they keep a receiver from working on a sample that
/// would take it minutes or gigabytes.
namespace message_limits {
inline constexpr std::size_t kRays = 10000;          ///< LaserScan.ranges (scenario: sensor.rays)
inline constexpr std::size_t kObjects = 1000;        ///< priors, measurements (scenario: objects)
inline constexpr std::size_t kVertices = 10000;      ///< per polygon (sensed outlines can be finer)
inline constexpr std::size_t kPolygons = 10000;      ///< polygons of a map or a detection
inline constexpr std::size_t kDisks = 100000;        ///< sensed disks of a map
inline constexpr std::size_t kWaypoints = 100000;    ///< waypoints of a bundle
inline constexpr std::size_t kStringBytes = 1 << 20; ///< any string (1 MiB)
inline constexpr std::size_t kRejectionCounters = 1000;  ///< NodeStatus.rejections
}  // namespace message_limits

/// What a receiver knows beyond the message itself.
struct ValidationContext {
  /// Object ids of the scenario are exactly 1..object_count; 0 = not known (a monitor without a
  /// scenario): then any id >= 1 passes.
  int object_count{0};
};

std::optional<Rejection> validate(const msg::RobotState& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::VelocityCommand& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::GripperCommand& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::GripperResult& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::LaserScan& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::ObjectMeasurements& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::ObstacleDetections& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::SimClock& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::SensorBundle& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::SymbolicAction& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::ActionResult& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::TaskStatus& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::PlanRequest& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::WaypointBundle& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::ObjectBelief& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::MapUpdate& m, const ValidationContext& context = {});
std::optional<Rejection> validate(const msg::NodeStatus& m, const ValidationContext& context = {});

/// A 2x2 row-major covariance: finite, symmetric within a relative tolerance, eigenvalues >=
/// -tolerance (positive semi-definite: a localized or held object's block may be singular).
std::optional<Rejection> validateCovariance(const std::array<double, 4>& c, const std::string& field);

/// header.seq per writer: starts at 1 and increases with every sample of one writer (gaps are
/// fine: best-effort samples get lost, keep-last history drops old ones). Keyed by the writer's
/// GUID from SampleInfo, so a second writer, or the same process restarted (a new GUID), has its
/// own count; and by the instance, because a reader hands out the samples of a keyed topic
/// (ObjectBelief) instance by instance, not in the order they were written.
class SequenceTracker {
 public:
  using WriterId = std::array<std::uint8_t, 16>;
  using InstanceId = std::array<std::uint8_t, 16>;
  std::optional<Rejection> check(const WriterId& writer, std::uint64_t seq, const InstanceId& instance = {});
  std::size_t writers() const { return last_.size(); }

 private:
  std::map<std::pair<WriterId, InstanceId>, std::uint64_t> last_;
};

/// Rate limit for log lines of one kind: the first event of a key is let through, later ones at
/// most once per period. admit() returns 0 to stay silent, else how many events this line stands
/// for (1 + those silenced since the last line).
class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit RateLimiter(Clock::duration period = std::chrono::seconds(1)) : period_(period) {}
  std::uint64_t admit(const std::string& key, Clock::time_point now = Clock::now());

 private:
  struct Entry {
    Clock::time_point last;
    std::uint64_t silenced{0};
  };
  Clock::duration period_;
  std::map<std::string, Entry> entries_;
};

}  // namespace rimp::dds
