#pragma once
// The order in which a stage's runs go to the workers. orbvo's workers share the work of runs of
// one seed whose masks begin alike (orbvo/shared_prefixes.h), and each keeps only what its own
// runs left. So the runs are dealt into one lane per worker by seed, and each lane is sorted by
// seed and then by mask, frame by frame: consecutive runs of a lane share the longest prefix there
// is (the lane walks the tree of its masks' prefixes depth first). Other backends run in this
// order too; it changes when a run is done, never what it records.

#include "annotator/planned_run.h"

#include <cstddef>
#include <deque>
#include <vector>

namespace maskfarm {

// Indices into `runs`, one lane per worker. Seeds are spread over the lanes in turn, so lanes get
// as many seeds each as can be.
std::vector<std::deque<size_t>> RunLanes(const std::vector<PlannedRun>& runs, size_t workers);

// An empty lane takes the back half of the longest one (a worker whose runs are done takes work
// from one that still has many, from the end its owner would reach last). False when no lane has
// two runs to give.
bool StealHalf(std::vector<std::deque<size_t>>& lanes, size_t empty);

}  // namespace maskfarm
