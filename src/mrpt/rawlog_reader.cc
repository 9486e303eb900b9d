// MRPT rawlog -> sensor::LaserScan / sensor::OdometryReading (see rawlog_reader.h).
#include "lifelong_mapping/mrpt/rawlog_reader.h"
#include "lifelong_mapping/sensor/laser_mount.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <mrpt/core/Clock.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CRawlog.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/obs/registerAllClasses.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/serialization/CArchive.h>

namespace lifelong_mapping {
namespace io {
namespace {

using ::mrpt::obs::CActionCollection;
using ::mrpt::obs::CActionRobotMovement2D;
using ::mrpt::obs::CObservation;
using ::mrpt::obs::CObservation2DRangeScan;
using ::mrpt::obs::CObservationOdometry;
using ::mrpt::obs::CRawlog;
using ::mrpt::obs::CSensoryFrame;

geometry::Pose2 ToPose2(const ::mrpt::poses::CPose2D& p) { return geometry::Pose2(p.x(), p.y(), p.phi()); }

// The laser's mount (sensor::PlanarMount): an upside-down laser is mirrored, a tilted one refused.
sensor::LaserMount MountOf(const ::mrpt::poses::CPose3D& p, const std::string& label) {
  const Eigen::Matrix3d rotation = p.getRotationMatrix().asEigen();
  return sensor::PlanarMount(rotation, Eigen::Vector3d(p.x(), p.y(), p.z()), label.empty() ? "laser" : label);
}

double StampOf(const CObservation& obs) {
  return obs.timestamp == ::mrpt::Clock::time_point() ? 0.0 : ::mrpt::Clock::toDouble(obs.timestamp);
}

sensor::LaserScan ConvertScan(const CObservation2DRangeScan& obs) {
  sensor::LaserScan scan;
  scan.stamp = StampOf(obs);
  const size_t n = obs.getScanSize();
  scan.range_min = 0.0f;
  scan.range_max = obs.maxRange;
  scan.angle_min = -0.5f * obs.aperture;
  scan.angle_increment = n > 1 ? obs.aperture / static_cast<float>(n - 1) : 0.0f;
  scan.ranges.resize(n);
  const float no_return = obs.maxRange + 1.0f;
  for (size_t i = 0; i < n; ++i) {
    // MRPT's ray i is at -aperture/2 + i*inc when rightToLeft, else at +aperture/2 - i*inc: reverse
    // a left-to-right scan so that the returned scan always turns counter-clockwise (REP-103).
    const size_t src = obs.rightToLeft ? i : n - 1 - i;
    const float r = obs.getScanRange(src);
    scan.ranges[i] = (obs.getScanRangeValidity(src) && std::isfinite(r)) ? r : no_return;
  }
  sensor::ApplyMount(MountOf(obs.sensorPose, obs.sensorLabel), &scan);
  return scan;
}

// Odometry pose at `t` from readings sorted by stamp: linear interpolation of x, y and of the
// shortest angle difference; held constant before the first and after the last reading.
geometry::Pose2 InterpolateOdometry(const std::vector<sensor::OdometryReading>& sorted, double t) {
  if (t <= sorted.front().stamp) return sorted.front().pose;
  if (t >= sorted.back().stamp) return sorted.back().pose;
  const auto it = std::upper_bound(sorted.begin(), sorted.end(), t,
                                   [](double s, const sensor::OdometryReading& r) { return s < r.stamp; });
  const sensor::OdometryReading& b = *it;
  const sensor::OdometryReading& a = *(it - 1);
  const double dt = b.stamp - a.stamp;
  if (dt <= 0.0) return b.pose;
  const double f = (t - a.stamp) / dt;
  const double dth = geometry::NormalizeAngle(b.pose.theta - a.pose.theta);
  return geometry::Pose2(a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
                         geometry::NormalizeAngle(a.pose.theta + f * dth));
}

class Reader {
 public:
  Reader(const std::string& path, size_t max_scans) : path_(path), max_scans_(max_scans) {}

  RawlogData Read() {
    {
      std::error_code error;
      if (std::filesystem::is_directory(path_, error)) throw std::runtime_error("ReadRawlog: '" + path_ + "' is a directory, not a file");
      std::ifstream probe(path_, std::ios::binary);
      if (!probe) throw std::runtime_error("ReadRawlog: cannot open '" + path_ + "' (missing or unreadable)");
      char c;
      if (!probe.get(c)) throw std::runtime_error("ReadRawlog: '" + path_ + "' is empty");
    }
    ::mrpt::obs::registerAllClasses_mrpt_obs();
    ::mrpt::io::CFileGZInputStream in;
    if (!in.open(path_)) throw std::runtime_error("ReadRawlog: cannot open '" + path_ + "'");
    auto archive = ::mrpt::serialization::archiveFrom(in);

    size_t objects = 0;
    while (!Full()) {
      const uint64_t before = in.getPosition();
      ::mrpt::serialization::CSerializable::Ptr obj;
      try {
        obj = archive.ReadObject();
      } catch (const ::mrpt::serialization::CExceptionEOF&) {
        if (in.getPosition() != before) {
          Fail("truncated: the file ends inside object #" + std::to_string(objects + 1) + " (at byte " +
               std::to_string(before) + " of the uncompressed stream)");
        }
        break;
      } catch (const std::exception& e) {
        // MRPT reports the end of the stream inside an object so, not as CExceptionEOF.
        if (std::string(e.what()).find("Cannot read requested number of bytes") != std::string::npos) {
          Fail("truncated: the file ends inside object #" + std::to_string(objects + 1) + " (at byte " +
               std::to_string(before) + " of the uncompressed stream)");
        }
        Fail("corrupt or not an MRPT rawlog: cannot read object #" + std::to_string(objects + 1) + " at byte " +
             std::to_string(before) + " of the uncompressed stream: " + Brief(e.what()));
      }
      ++objects;
      Dispatch(obj);
    }
    if (objects == 0) Fail("contains no MRPT objects (not a rawlog?)");
    Finish();
    return std::move(data_);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error("ReadRawlog: '" + path_ + "': " + what);
  }

  // MRPT exceptions are nested reports with backtraces; keep the innermost "Message:" line.
  static std::string Brief(const std::string& s) {
    std::istringstream lines(s);
    std::string line, message;
    while (std::getline(lines, line)) {
      const size_t at = line.find("Message:");
      if (at != std::string::npos) message = line.substr(line.find_first_not_of(' ', at + 8));
    }
    if (!message.empty()) return message;
    const size_t nl = s.find('\n');
    return nl == std::string::npos ? s : s.substr(0, nl);
  }

  bool Full() const { return max_scans_ > 0 && data_.scans.size() >= max_scans_; }

  void Dispatch(const ::mrpt::serialization::CSerializable::Ptr& obj) {
    if (!obj) return;
    if (auto raw = std::dynamic_pointer_cast<CRawlog>(obj)) {  // a whole CRawlog object serialized at once
      for (size_t i = 0; i < raw->size() && !Full(); ++i) Dispatch(raw->getAsGeneric(i));
      return;
    }
    if (auto acts = std::dynamic_pointer_cast<CActionCollection>(obj)) {
      OnActions(*acts);
      return;
    }
    if (auto sf = std::dynamic_pointer_cast<CSensoryFrame>(obj)) {
      ++sensory_frames_;
      for (const auto& o : *sf) {
        if (Full()) break;
        OnObservation(o);
      }
      return;
    }
    if (auto o = std::dynamic_pointer_cast<CObservation>(obj)) {
      ++bare_observations_;
      OnObservation(o);
      return;
    }
    ++ignored_[obj->GetRuntimeClass()->className];
  }

  void OnActions(const CActionCollection& acts) {
    bool found = false;
    for (const auto& a : acts) {
      const auto* mov = dynamic_cast<const CActionRobotMovement2D*>(a.get());
      if (!mov || found) continue;  // one 2D movement per collection; the first one wins
      found = true;
      ::mrpt::poses::CPose2D delta;
      mov->poseChange->getMean(delta);
      action_pose_ = geometry::Compose(action_pose_, ToPose2(delta));
      ++actions_2d_;
      sensor::OdometryReading r;
      r.stamp = mov->timestamp == ::mrpt::Clock::time_point() ? 0.0 : ::mrpt::Clock::toDouble(mov->timestamp);
      r.pose = action_pose_;
      action_readings_.push_back(r);
      pending_action_stamp_ = action_readings_.size() - 1;
    }
    if (!found) ++action_collections_without_2d_;
  }

  void OnObservation(const CObservation::Ptr& o) {
    if (!o) return;
    if (auto scan = std::dynamic_pointer_cast<CObservation2DRangeScan>(o)) {
      sensor::LaserScan s = ConvertScan(*scan);
      if (pending_action_stamp_ != kNone) {  // an action without its own stamp takes its frame's stamp
        if (action_readings_[pending_action_stamp_].stamp == 0.0) action_readings_[pending_action_stamp_].stamp = s.stamp;
        pending_action_stamp_ = kNone;
      }
      s.has_odometry = true;
      s.odometry = action_pose_;  // replaced in Finish() when the log has CObservationOdometry instead
      data_.scans.push_back(std::move(s));
      return;
    }
    if (auto odo = std::dynamic_pointer_cast<CObservationOdometry>(o)) {
      sensor::OdometryReading r;
      r.stamp = StampOf(*odo);
      r.pose = ToPose2(odo->odometry);
      if (odo->hasVelocities) {
        r.v = odo->velocityLocal.vx;
        r.w = odo->velocityLocal.omega;
      }
      observed_odometry_.push_back(r);
      return;
    }
    ++ignored_[o->GetRuntimeClass()->className];
  }

  void Finish() {
    if (actions_2d_ > 0) {
      data_.odometry = std::move(action_readings_);
      if (!observed_odometry_.empty()) {
        data_.warnings.push_back("log has both 2D actions and " + std::to_string(observed_odometry_.size()) +
                                 " CObservationOdometry; the scans carry the integrated actions");
      }
    } else if (!observed_odometry_.empty()) {
      std::vector<sensor::OdometryReading> sorted = observed_odometry_;
      std::stable_sort(sorted.begin(), sorted.end(),
                       [](const sensor::OdometryReading& a, const sensor::OdometryReading& b) { return a.stamp < b.stamp; });
      size_t outside = 0;
      for (auto& s : data_.scans) {
        if (s.stamp < sorted.front().stamp || s.stamp > sorted.back().stamp) ++outside;
        s.odometry = InterpolateOdometry(sorted, s.stamp);
      }
      if (outside > 0) {
        data_.warnings.push_back(std::to_string(outside) +
                                 " scans lie outside the odometry's time span; they hold the nearest reading");
      }
      data_.odometry = std::move(observed_odometry_);
    } else if (!data_.scans.empty()) {
      data_.warnings.push_back("log has no odometry (neither CActionRobotMovement2D nor CObservationOdometry); "
                               "every scan carries the origin as odometry");
    }
    if (action_collections_without_2d_ > 0) {
      data_.warnings.push_back(std::to_string(action_collections_without_2d_) +
                               " action collections without a CActionRobotMovement2D (no motion assumed)");
    }
    for (const auto& [name, count] : ignored_) {
      data_.warnings.push_back("ignored " + std::to_string(count) + " objects of class " + name);
    }
    if (data_.scans.empty()) data_.warnings.push_back("no CObservation2DRangeScan in the log");
  }

  static constexpr size_t kNone = std::numeric_limits<size_t>::max();
  const std::string path_;
  const size_t max_scans_;
  RawlogData data_;
  geometry::Pose2 action_pose_;
  std::vector<sensor::OdometryReading> action_readings_;
  std::vector<sensor::OdometryReading> observed_odometry_;
  size_t pending_action_stamp_ = kNone;
  size_t actions_2d_ = 0;
  size_t action_collections_without_2d_ = 0;
  size_t sensory_frames_ = 0;
  size_t bare_observations_ = 0;
  std::map<std::string, size_t> ignored_;
};

}  // namespace

RawlogData ReadRawlog(const std::string& path, size_t max_scans) { return Reader(path, max_scans).Read(); }

}  // namespace io
}  // namespace lifelong_mapping
