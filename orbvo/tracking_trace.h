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
  // Of the reference's points, those it made itself, those of them ref_matches counts, and those
  // of the counted beyond ThDepth (ORB-SLAM2: local mapping's triangulated far points).
  int ref_own = 0;
  int ref_own_counted = 0;
  int ref_own_far = 0;
  // The local map TrackLocalMap searched: its keyframes and points, the points the local search
  // projected into the image (the first stage's matches are not searched again), and of the pose's
  // matches the inliers the first stage found, the inliers the local search added, and the
  // outliers. All 0 on a frame the local map was not searched for.
  int local_keyframes = 0;
  int local_points = 0;
  int in_view = 0;
  int first_stage_inliers = 0;
  int local_search_inliers = 0;
  int outliers = 0;
};

using TrackingTrace = std::vector<TrackingTraceFrame>;

}  // namespace maskfarm
