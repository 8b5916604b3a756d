#pragma once
// What orbvo's tracking decided on, frame by frame, in the columns of the ORB-SLAM2 server
// adapter's trace (ORBSLAM2_SERVER_TRACE, adapters/orbslam2/orbslam2_server.cc), so that the two
// can be read side by side where their runs part (docs/orbslam2.md, "Frame by frame"). Recorded
// only when asked for (RunOrbvo's `trace`); a run without one does no extra work.

#include <vector>

namespace maskfarm {

struct TrackingTraceFrame {
  int frame = 0;
  int keypoints = 0;        // features selected (ORB-SLAM2: keypoints extracted)
  int inliers = 0;          // map points tracked (mnMatchesInliers); 0 on a frame not tracked
  int tracked_close = 0;    // NeedNewKeyFrame's close features (depth under ThDepth), tracked
  int untracked_close = 0;  // and not; both 0 where no decision was made
  int points_made = 0;      // points a keyframe made on this frame (the map's, on its first)
  int keyframes_made = 0;   // since the map started
  int state = 1;            // ORB-SLAM2's eTrackingState: 1 not initialised, 2 OK, 3 lost
  int reference = -1;       // reference keyframe (orbvo's: the newest), -1 without a map
  int ref_matches = 0;      // nRefMatches: the reference's points the decision compared with
  int ref_points = 0;       // all the points the reference observes
};

using TrackingTrace = std::vector<TrackingTraceFrame>;

}  // namespace maskfarm
