#pragma once
// Known faces: which of the nominal directions (by default the six ±axis faces of a box or
// cube) each detected interval was recorded on, from the readings alone, so that known_pose
// (12 parameters from six faces), two_point and planar_four can run on a hand-held six-face
// procedure in any order and with repeats.
//
// The means are first centred and scaled by the data (normalisation.hpp: the sphere through
// them), then, until the assignment stops changing, each interval goes to the face nearest its
// direction x = (m − c) ./ s and the frame is refitted from the assigned faces: per axis i the
// line m_i = c_i + s_i f_i over the intervals' nominal directions f (least squares; an axis no
// face varies keeps its mean and the common scale). So raw counts with any offset, unit or per-axis
// gain work, and a missing face does not bias the centre as a midrange would.
//
// Threshold: an interval more than max_angle_rad (15°) from every face is not a face pose.
// Hand placement on a table face is within a few degrees, the next directions of common
// schedules (edges, corners) are 45° and more away, and a known direction wrong by more than
// that would bias known_pose by far more than the misalignment it is meant to find. Such an
// interval is an Error naming it, its angle and nearest face (or, with drop_far, left out and
// listed in `unassigned`).
//
// The nominal directions are in sensor axes (the body frame is the sensor's own, up to the
// mounting misalignment known_pose then estimates): +x is the face on which the x reading is +g.
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"

namespace accelbench::calib {

/// +x, −x, +y, −y, +z, −z.
std::vector<Vec3> six_faces();
/// "+x" .. "-z" for a ±axis direction, else its components.
std::string face_name(const Vec3& up_B);

struct FaceOptions {
  std::vector<Vec3> faces = six_faces();  ///< nominal up_B candidates (unit)
  double max_angle_rad = 15.0 * units::kDegToRad;
  bool drop_far = false;  ///< leave far intervals out instead of refusing
};

struct FaceAssignment {
  std::vector<int> face_of_interval;    ///< index into faces, -1 for a dropped far interval
  std::vector<double> angle_rad;        ///< each interval's angle from its nearest face
  std::vector<std::size_t> count;       ///< intervals per face (repeats allowed)
  std::vector<std::size_t> unassigned;  ///< intervals dropped (drop_far)
  std::vector<std::string> missing;     ///< faces without an interval
  Vec3 centre = Vec3::Zero();           ///< c (input units): the zero-g reading per axis
  Vec3 scale = Vec3::Ones();            ///< s: the 1 g response per axis (input units)
  /// One PoseObservation per assigned interval, in interval order, up_B = its face; with
  /// interval_of_pose the interval each came from. CalibInput::poses for known_pose, two_point,
  /// planar_four.
  std::vector<PoseObservation> poses;
  std::vector<std::size_t> interval_of_pose;
  std::string summary;  ///< e.g. "12 intervals on 6 faces: +x 2, -x 2, ..."
};

FaceAssignment assign_faces(const std::vector<StaticInterval>& intervals, const FaceOptions& options = {});
/// The same for a table of means (poses' up_B ignored and replaced).
FaceAssignment assign_faces(const std::vector<PoseObservation>& poses, const FaceOptions& options = {});

/// One observation per face with its repeats pooled as if one interval: n-weighted mean, Σn, and
/// the population sd of all their samples (within-interval variance plus the spread of the
/// means). The closed forms (two_point, planar_four) then use every repeat.
std::vector<PoseObservation> merge_repeats(const FaceAssignment& assignment);

}  // namespace accelbench::calib
